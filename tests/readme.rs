//! The README stays true: every `$ sleigh-roll ...` sample in an indented block (a command
//! without pipes, redirections or quotes, followed by its output) and every fenced block
//! marked `<!-- readme-test: sleigh-roll ARGS -->` is run with the binary and compared with
//! the README text, character for character (numbers to the digits shown). A stale sample
//! fails with the command and both texts. `README_UPDATE=1 cargo test --release --test cli
//! readme::` rewrites the samples from the current binary (review the diff before committing).
//! The negative case edits one digit of a sample and checks that the comparison sees it.

use std::collections::HashMap;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_sleigh-roll");
const README: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
const MARK: &str = "<!-- readme-test: ";

/// One checked sample: the command (after `sleigh-roll`), the README's text of its output, and
/// where that text is (line range, end exclusive).
#[derive(Debug, Clone)]
struct Sample {
    args: String,
    expected: String,
    lines: (usize, usize),
}

/// The checked samples of a README text.
fn samples(text: &str) -> Vec<Sample> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        if let Some(rest) = l.strip_prefix(MARK) {
            // A marked fenced block: the command in the comment, the block after it.
            let cmd = rest.trim_end_matches("-->").trim();
            let args = cmd
                .strip_prefix("sleigh-roll")
                .unwrap_or(cmd)
                .trim()
                .to_string();
            let start = i + 2;
            assert!(
                lines[i + 1].starts_with("```"),
                "line {}: a fence after {MARK}",
                i + 2
            );
            let end = (start..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .expect("closing fence");
            out.push(Sample {
                args,
                expected: lines[start..end].join("\n"),
                lines: (start, end),
            });
            i = end + 1;
            continue;
        }
        if let Some(cmd) = l.strip_prefix("    $ sleigh-roll ") {
            let start = i + 1;
            let end = (start..lines.len())
                .find(|&k| !lines[k].starts_with("    ") || lines[k].starts_with("    $ "))
                .unwrap_or(lines.len());
            let plain = !cmd.contains(['|', '>', '<', '\'', '"', '#', '$']);
            // Commands that write files or time themselves are shown, not checked.
            let writes = cmd.starts_with("save ") || cmd.contains("--stats");
            if plain && !writes && end > start {
                let body: Vec<&str> = lines[start..end].iter().map(|l| &l[4..]).collect();
                out.push(Sample {
                    args: cmd.trim().to_string(),
                    expected: body.join("\n"),
                    lines: (start, end),
                });
            }
            i = end;
            continue;
        }
        i += 1;
    }
    out
}

/// What the command prints: stdout, or stderr when stdout is empty (the error samples).
fn run(args: &str, dir: &std::path::Path) -> String {
    let o = Command::new(BIN)
        .args(args.split_whitespace())
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .env("LANG", "C.UTF-8")
        .output()
        .expect("run sleigh-roll");
    let text = if o.stdout.is_empty() {
        o.stderr
    } else {
        o.stdout
    };
    String::from_utf8_lossy(&text).trim_end().to_string()
}

/// The samples whose README text differs from the command's output: (sample, actual).
fn stale<'a>(ss: &'a [Sample], actual: &HashMap<String, String>) -> Vec<(&'a Sample, String)> {
    ss.iter()
        .filter_map(|s| {
            let a = &actual[&s.args];
            (a.trim_end() != s.expected.trim_end()).then(|| (s, a.clone()))
        })
        .collect()
}

/// The README with every sample replaced by its command's output.
fn rewrite(text: &str, ss: &[Sample], actual: &HashMap<String, String>) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<String> = Vec::new();
    let mut at = 0;
    for s in ss {
        out.extend(lines[at..s.lines.0].iter().map(|l| l.to_string()));
        let fenced = s.lines.0 > 0 && lines[s.lines.0 - 1].starts_with("```");
        for l in actual[&s.args].lines() {
            out.push(if fenced {
                l.to_string()
            } else {
                format!("    {l}")
            });
        }
        at = s.lines.1;
    }
    out.extend(lines[at..].iter().map(|l| l.to_string()));
    let mut t = out.join("\n");
    t.push('\n');
    t
}

#[test]
fn every_readme_sample_matches_the_program_and_an_edited_one_is_caught() {
    let text = std::fs::read_to_string(README).unwrap();
    let ss = samples(&text);
    assert!(
        ss.iter().any(|s| s.args.starts_with("render"))
            && ss.iter().any(|s| s.args == "presets")
            && ss.len() >= 10,
        "the README's frame, presets listing and CLI samples are checked: {:?}",
        ss.iter().map(|s| &s.args).collect::<Vec<_>>()
    );
    let dir = tempfile::tempdir().unwrap();
    // The error sample about bad.toml reads the file its printf made.
    std::fs::write(
        dir.path().join("bad.toml"),
        "version = 1\n[chart]\ngrid = [0, 50]\n",
    )
    .unwrap();
    let mut actual = HashMap::new();
    for s in &ss {
        actual
            .entry(s.args.clone())
            .or_insert_with(|| run(&s.args, dir.path()));
    }
    // The negative case: the README as the program would write it has no stale sample; with
    // one digit of its frame edited, exactly that sample is stale.
    let fresh = rewrite(&text, &ss, &actual);
    let fresh_ss = samples(&fresh);
    assert!(stale(&fresh_ss, &actual).is_empty(), "the rewrite is clean");
    let i = fresh_ss
        .iter()
        .position(|s| s.args.starts_with("render"))
        .unwrap();
    let frame = &fresh_ss[i].expected;
    let pos = frame.find(|c: char| c.is_ascii_digit()).unwrap();
    let d = frame.as_bytes()[pos];
    let bumped = if d == b'9' { '0' } else { (d + 1) as char };
    let mut edited = frame.clone();
    edited.replace_range(pos..pos + 1, &bumped.to_string());
    let edited_text = fresh.replacen(frame.as_str(), &edited, 1);
    let edited_ss = samples(&edited_text);
    let caught = stale(&edited_ss, &actual);
    if std::env::var_os("README_UPDATE").is_some() {
        std::fs::write(README, rewrite(&text, &ss, &actual)).unwrap();
        eprintln!("README samples rewritten: review `git diff README.md`");
        return;
    }
    let bad = stale(&ss, &actual);
    assert!(
        caught.len() == 1 && caught[0].0.args.starts_with("render"),
        "an edited digit in the README frame is detected"
    );
    let report: Vec<String> = bad
        .iter()
        .map(|(s, a)| {
            format!(
                "README line {}: `sleigh-roll {}`\n--- README\n{}\n--- program\n{}\n",
                s.lines.0, s.args, s.expected, a
            )
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{} stale README sample(s) (README_UPDATE=1 cargo test --release --test cli readme:: rewrites them):\n{}",
        bad.len(),
        report.join("\n")
    );
}
