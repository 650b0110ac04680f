//! `--set` overrides, atomic saving and the round trip load(save(s)) == s.

use proptest::prelude::*;
use sleigh_roll::analysis::hill::Forcing;
use sleigh_roll::app::preset::{self, PresetError};
use sleigh_roll::app::scenario::{
    Bookmark, ChartParams, CursorParams, DampingTarget, FigureParams, HillParams, LayerName, Mode,
    Overlay, Scenario, TrajectoryModel, TrajectoryParams, TrajectoryView,
};
use sleigh_roll::model::body::{AddedMass, BodyParams};
use std::path::PathBuf;

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sleigh-roll-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn set(s: &Scenario, a: &[&str]) -> Result<Scenario, PresetError> {
    let a: Vec<String> = a.iter().map(|x| x.to_string()).collect();
    preset::apply_set(s, &a)
}

#[test]
fn set_overrides_numbers_strings_arrays_and_new_tables() {
    let base = preset::load("default").unwrap();
    assert_eq!(base.damping, None);
    let s = set(
        &base,
        &[
            "body.added_mass=none",
            "chart.grid=[100,50]",
            "damping.xi_bar=0.2",
            "body.c_psi=0",
            "chart.delta=[-0.5, 1.5]",
            "mode=hill",
            "hill.forcing.c1=-0.25",
            "chart.overlays=[]",
            "trajectory.models=[\"forced\"]",
        ],
    )
    .unwrap();
    assert_eq!(s.body.added_mass, AddedMass::None);
    assert_eq!(s.chart.grid, [100, 50]);
    assert_eq!(s.damping, Some(DampingTarget { xi_bar: 0.2 }));
    assert_eq!(s.body.c_psi, 0.0);
    assert_eq!(s.chart.delta, [-0.5, 1.5]);
    assert_eq!(s.mode, Mode::Hill);
    assert_eq!(s.hill.forcing.c1, -0.25);
    assert!(s.chart.overlays.is_empty());
    assert_eq!(s.trajectory.models, vec![TrajectoryModel::Forced]);
    // Untouched fields keep the preset's values.
    assert_eq!(s.body.density, base.body.density);
    assert_eq!(s.cursor, base.cursor);
    // Explicit added mass as an inline table.
    let s = set(
        &base,
        &["body.added_mass={m11=1.5, m22=3, m44=0, m55=0.01}"],
    )
    .unwrap();
    assert_eq!(
        s.body.added_mass,
        AddedMass::Explicit {
            m11: 1.5,
            m22: 3.0,
            m44: 0.0,
            m55: 0.01
        }
    );
}

#[test]
fn set_errors_name_the_assignment_and_the_field() {
    let base = Scenario::default();
    let cases: &[(&str, &[&str])] = &[
        (
            "body.densty=3",
            &["--set body.densty=3", "unknown field `densty`"],
        ),
        (
            "body.density=-3",
            &["--set body.density=-3", "body.density must be > 0 (got -3)"],
        ),
        (
            "chart.grid=[0,10]",
            &["--set chart.grid=[0,10]", "chart.grid", "2..=2000"],
        ),
        (
            "mode=boat",
            &["--set mode=boat", "mode", "unknown variant `boat`"],
        ),
        (
            "chart.delta.min=1",
            &[
                "--set chart.delta.min=1",
                "chart.delta is not a table (its value is of type array)",
            ],
        ),
        ("nonsense", &["--set nonsense", "FIELD=VALUE"]),
        (
            "body.c_psi=abc",
            &["--set body.c_psi=abc", "body.c_psi", "invalid type"],
        ),
        ("=3", &["is not a field path"]),
        (
            "colour.red=1",
            &["--set colour.red=1", "unknown field `colour`"],
        ),
    ];
    for (a, fragments) in cases {
        let msg = set(&base, &[a]).unwrap_err().to_string();
        for f in *fragments {
            assert!(msg.contains(f), "{a}: {msg:?} lacks {f:?}");
        }
    }
    // Intermediate states may be invalid; only the end result is validated.
    let s = set(&base, &["body.semi_minor=0.2", "body.semi_major=0.3"]).unwrap();
    assert_eq!((s.body.semi_major, s.body.semi_minor), (0.3, 0.2));
    let msg = set(&base, &["body.semi_major=0.3", "body.semi_minor=0.4"])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("body.semi_major must be >= body.semi_minor"),
        "{msg}"
    );
}

#[test]
fn save_is_atomic_refuses_to_overwrite_and_round_trips() {
    let dir = tmp_dir("save");
    let path = dir.join("mine.toml");
    let _ = std::fs::remove_file(&path);
    let s = set(
        &preset::load("fig5b-mean-damping-0.2").unwrap(),
        &["chart.grid=[40,30]"],
    )
    .unwrap();
    preset::save(&s, &path, false).unwrap();
    assert_eq!(preset::load(path.to_str().unwrap()).unwrap(), s);
    // No temp files left behind.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, vec!["mine.toml".to_string()]);
    // Refuses to overwrite, and leaves the old file intact.
    let other = set(&s, &["body.c_psi=0.05"]).unwrap();
    let e = preset::save(&other, &path, false).unwrap_err();
    assert!(matches!(e, PresetError::Exists { .. }), "{e}");
    assert!(e.to_string().contains("already exists"), "{e}");
    assert_eq!(preset::load(path.to_str().unwrap()).unwrap(), s);
    // --force overwrites.
    preset::save(&other, &path, true).unwrap();
    assert_eq!(preset::load(path.to_str().unwrap()).unwrap(), other);
    // A missing directory is an I/O error naming the path, not a panic.
    let e = preset::save(&s, &dir.join("no/such/dir.toml"), false).unwrap_err();
    assert!(e.to_string().contains("no/such/dir.toml"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_builtin_round_trips_through_to_toml() {
    for info in preset::builtin() {
        let s = preset::load(&info.name).unwrap();
        let back = preset::parse(&preset::to_toml(&s), "saved").unwrap();
        assert_eq!(back, s, "{}", info.name);
    }
}

fn finite(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    lo..hi
}

prop_compose! {
    fn body()(
        density in finite(1.0, 5000.0),
        water_density in finite(1.0, 5000.0),
        c in finite(0.001, 1.0),
        extra in finite(0.0, 2.0),
        b in finite(0.001, 1.0),
        h in finite(0.001, 1.0),
        c_u in finite(0.0, 5.0),
        c_theta in finite(0.0, 5.0),
        c_psi in finite(0.0, 1.0),
        gravity in finite(0.1, 30.0),
        am in 0..3u8,
        m in proptest::array::uniform4(finite(0.0, 10.0)),
    ) -> BodyParams {
        BodyParams {
            density, water_density, semi_major: c + extra, semi_minor: c, b, h, c_u, c_theta,
            c_psi, gravity,
            added_mass: match am {
                0 => AddedMass::Lamb,
                1 => AddedMass::None,
                _ => AddedMass::Explicit { m11: m[0], m22: m[1], m44: m[2], m55: m[3] },
            },
        }
    }
}

prop_compose! {
    fn scenario()(
        description in "[ -~]{0,40}",
        hill_mode in any::<bool>(),
        body in body(),
        xi_bar in proptest::option::of(finite(-1.0, 1.0)),
        hill in proptest::array::uniform4(finite(-3.0, 3.0)),
        forcing in proptest::array::uniform4(finite(-3.0, 3.0)),
        d0 in finite(-5.0, 5.0), dw in finite(1e-6, 10.0),
        e0 in finite(0.0, 5.0), ew in finite(1e-6, 10.0),
        grid in proptest::array::uniform2(2usize..=2000),
        layer in 0..4u8,
        overlays in proptest::collection::vec(any::<bool>(), 0..3),
        cursor in proptest::array::uniform2(finite(-10.0, 10.0)),
        periods in 1u32..=10_000,
        models in proptest::collection::vec(0..3u8, 0..4),
        psi in proptest::array::uniform2(finite(-1.0, 1.0)),
        view in 0..3u8,
        log_y in any::<bool>(),
        marks in proptest::collection::vec(("[a-zA-Z]", finite(-10.0, 10.0), finite(0.0, 10.0)), 0..3),
    ) -> Scenario {
        Scenario {
            version: 1,
            description,
            title: String::new(),
            caption: String::new(),
            mode: if hill_mode { Mode::Hill } else { Mode::Sleigh },
            body,
            damping: xi_bar.map(|xi_bar| DampingTarget { xi_bar }),
            hill: HillParams {
                gamma: hill[0], xi0: hill[1], xi_cos: hill[2], xi_sin: hill[3],
                forcing: Forcing { c1: forcing[0], s1: forcing[1], c3: forcing[2], s3: forcing[3] },
            },
            chart: ChartParams {
                delta: [d0, d0 + dw],
                epsilon: [e0, e0 + ew],
                grid,
                layer: [LayerName::Stability, LayerName::XiBar, LayerName::Forcing, LayerName::Amplitude][layer as usize],
                overlays: overlays.into_iter().map(|c| if c { Overlay::Curves } else { Overlay::XiBarZero }).collect(),
                ..ChartParams::default()
            },
            cursor: CursorParams { delta: cursor[0], epsilon: cursor[1] },
            trajectory: TrajectoryParams {
                periods,
                models: models.into_iter().map(|m| [TrajectoryModel::Homogeneous, TrajectoryModel::Forced, TrajectoryModel::Nonlinear][m as usize]).collect(),
                psi0: psi[0],
                psidot0: psi[1],
                view: [TrajectoryView::Time, TrajectoryView::Phase, TrajectoryView::Figure8][view as usize],
            },
            figure: FigureParams { log_y },
            bookmarks: marks.into_iter().map(|(name, delta, epsilon)| Bookmark { name, delta, epsilon }).collect(),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn load_of_save_is_identity(s in scenario()) {
        prop_assert_eq!(s.validate(), Ok(()));
        let dir = tmp_dir("prop");
        let path = dir.join("s.toml");
        preset::save(&s, &path, true).unwrap();
        let back = preset::load(path.to_str().unwrap()).unwrap();
        prop_assert_eq!(back, s);
    }
}

#[test]
fn chart_axes_round_trip_and_stay_optional() {
    use sleigh_roll::app::axes::Axis;
    // The default scenario writes no axis keys (old files and new ones read the same).
    let text = preset::to_toml(&Scenario::default());
    assert!(
        !text.contains("x_range") && !text.contains("\nx ="),
        "{text}"
    );
    let s = set(
        &Scenario::default(),
        &[
            "chart.x=body.c_psi",
            "chart.x_range=[0.0, 0.05]",
            "chart.y=epsilon",
        ],
    )
    .unwrap();
    assert_eq!(
        s.axes(),
        ("body.c_psi".parse::<Axis>().unwrap(), Axis::Epsilon)
    );
    assert_eq!(s.axis_window(0), [0.0, 0.05]);
    assert_eq!(s.axis_window(1), s.chart.epsilon);
    let text = preset::to_toml(&s);
    assert!(text.contains("x = \"body.c_psi\""), "{text}");
    assert_eq!(preset::parse(&text, "t").unwrap(), s);
    let g = preset::load("gait-plane").unwrap();
    assert_eq!(g.axes(), (Axis::Amplitude, Axis::Omega));
    assert_eq!(
        (g.axis_window(0), g.axis_window(1)),
        ([0.02, 1.0], [0.3, 2.0])
    );
}
