//! The layout of tests/: a few test binaries instead of one per file. Every test binary links
//! the whole library and its dependencies, so Cargo.toml turns `autotests` off and lists a
//! handful of harnesses (`[[test]]`, each `tests/NAME.rs` declaring `mod FILE;` for the files of
//! tests/ it runs). With `autotests` off, a new file of tests/ that no harness declares would
//! never be compiled or run: this test fails then, naming the file. It also checks the insta
//! snapshots: a snapshot's file name starts with its module path (`HARNESS__FILE__`), so one named
//! for a binary per file (`FILE__name.snap`) would never be read.

use std::collections::BTreeMap;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The harnesses of Cargo.toml: name -> the modules (files of tests/) its source declares.
fn harnesses(manifest: &str, source: impl Fn(&str) -> String) -> BTreeMap<String, Vec<String>> {
    let toml: toml::Table = toml::from_str(manifest).expect("Cargo.toml parses");
    let package = toml["package"].as_table().expect("[package]");
    assert_eq!(
        package.get("autotests").and_then(|v| v.as_bool()),
        Some(false),
        "Cargo.toml: autotests = false (the harnesses are listed)"
    );
    let mut out = BTreeMap::new();
    for t in toml["test"].as_array().expect("[[test]] entries") {
        let name = t["name"].as_str().expect("[[test]] name");
        let path = t["path"].as_str().expect("[[test]] path");
        assert_eq!(
            path,
            format!("tests/{name}.rs"),
            "harness {name}: its file is tests/NAME.rs (the snapshots' prefix is NAME)"
        );
        out.insert(name.to_string(), declared_modules(&source(path)));
    }
    out
}

/// The `mod NAME;` declarations of a harness (file modules, not inline ones).
fn declared_modules(source: &str) -> Vec<String> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("mod ")?.strip_suffix(';'))
        .map(|m| m.trim().to_string())
        .collect()
}

/// What is wrong with the layout: files of tests/ in no harness or in several, harness files
/// declared as modules; snapshots whose name no module of its harness would read.
fn problems(
    harnesses: &BTreeMap<String, Vec<String>>,
    files: &[String],
    snapshots: &[String],
) -> Vec<String> {
    let mut out = Vec::new();
    for f in files {
        if harnesses.contains_key(f) {
            if harnesses.values().flatten().any(|m| m == f) {
                out.push(format!("tests/{f}.rs is a harness and also a module"));
            }
            continue;
        }
        let owners: Vec<&String> = harnesses
            .iter()
            .filter(|(_, mods)| mods.contains(f))
            .map(|(h, _)| h)
            .collect();
        match owners.len() {
            0 => out.push(format!(
                "tests/{f}.rs is in no test binary: add `mod {f};` to one of tests/{{{}}}.rs",
                harnesses.keys().cloned().collect::<Vec<_>>().join(",")
            )),
            1 => {}
            _ => out.push(format!(
                "tests/{f}.rs is in several test binaries: {owners:?}"
            )),
        }
    }
    for s in snapshots {
        let read = harnesses.iter().any(|(h, mods)| {
            mods.iter()
                .any(|m| s.starts_with(&format!("{h}__{m}__")) && s.ends_with(".snap"))
        });
        if !read {
            let hint = harnesses
                .iter()
                .find_map(|(h, mods)| {
                    mods.iter()
                        .find(|m| s.starts_with(&format!("{m}__")))
                        .map(|_| format!(": rename it to {h}__{s}"))
                })
                .unwrap_or_default();
            out.push(format!(
                "tests/snapshots/{s} is read by no test (a snapshot is HARNESS__FILE__NAME.snap){hint}"
            ));
        }
    }
    out
}

/// The names (without `.rs`) of the files of `dir`, or of its files with extension `ext`.
fn names(dir: &Path, ext: &str) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(ext))
        .collect();
    out.sort();
    out
}

#[test]
fn every_file_of_tests_is_in_exactly_one_test_binary_and_every_snapshot_is_read() {
    let root = Path::new(ROOT);
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let h = harnesses(&manifest, |p| {
        std::fs::read_to_string(root.join(p)).unwrap()
    });
    assert!(h.len() >= 2, "{h:?}");
    let files: Vec<String> = names(&root.join("tests"), ".rs")
        .into_iter()
        .map(|n| n.trim_end_matches(".rs").to_string())
        .collect();
    assert!(files.len() > 40, "{files:?}");
    let snapshots: Vec<String> = names(&root.join("tests/snapshots"), ".snap");
    assert!(!snapshots.is_empty());
    let p = problems(&h, &files, &snapshots);
    assert!(p.is_empty(), "{}", p.join("\n"));
}

/// The check itself catches what it is for: a file no harness declares, a file two declare,
/// a snapshot named for a binary per file.
#[test]
fn the_layout_check_names_a_forgotten_file_a_doubled_one_and_a_stale_snapshot() {
    let manifest = "[package]\nautotests = false\n\
                    [[test]]\nname = \"a\"\npath = \"tests/a.rs\"\n\
                    [[test]]\nname = \"b\"\npath = \"tests/b.rs\"\n";
    let h = harnesses(manifest, |p| match p {
        "tests/a.rs" => "//! a\nmod a_one;\nmod both;\nmod sweep {\n}\n".into(),
        _ => "#[cfg(unix)]\nmod b_one;\nmod both;\n".into(),
    });
    assert_eq!(h["a"], ["a_one", "both"]);
    let files: Vec<String> = ["a", "a_one", "b", "b_one", "both", "new_file"]
        .map(String::from)
        .to_vec();
    let snaps = ["a__a_one__x.snap", "b_one__y.snap"].map(String::from);
    let p = problems(&h, &files, &snaps);
    assert_eq!(p.len(), 3, "{p:#?}");
    assert!(p[0].contains("tests/both.rs is in several"), "{}", p[0]);
    assert!(
        p[1].contains("tests/new_file.rs is in no test binary: add `mod new_file;`"),
        "{}",
        p[1]
    );
    assert!(p[2].contains("rename it to b__b_one__y.snap"), "{}", p[2]);
    let fine = ["a", "a_one", "b", "b_one"].map(String::from).to_vec();
    let h_fine = BTreeMap::from([
        ("a".to_string(), vec!["a_one".to_string()]),
        ("b".to_string(), vec!["b_one".to_string()]),
    ]);
    assert_eq!(
        problems(&h_fine, &fine, &["a__a_one__x.snap".into()]),
        Vec::<String>::new()
    );
}
