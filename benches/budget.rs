//! The work budgets: `cargo bench --features bench --bench budget`.
//! Commands: every built-in preset with any single field set (the values below, and
//! `chart.grid`, `trajectory.periods` at their extremes) runs `curves`, `render --size 120x40`,
//! `simulate`, `floquet` and (sleigh presets) `floquet --model full` as a user would (the
//! release binary, or `BUDGET_BIN`, whole process, wall and CPU time of the child): target 0
//! accepted requests over 1 s and every refusal under 100 ms; the last line counts both over
//! all commands. Renders with the full model's layers are included (`BUDGET_FULL=0` skips
//! them); `BUDGET_ONLY=render` (a command name, `floquet-full` for the full model) scans one
//! command. Set
//! `BUDGET_SCAN=charts` or `commands` for one scan only, `BUDGET_STRIDE=k` to run every k-th
//! command case only.
//! Target: every built-in preset with any single field set anywhere in its accepted range
//! finishes a 200 x 100 chart (the stability layer and the preset's layers) in under 1 s on 2
//! cores. Each field is sampled at the extremes of its accepted range and a few interior
//! values; every (preset, field, value) that loads is charted once (the scan, printed with
//! its worst cases and a summary line), then the slowest is measured by criterion.

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::analysis::chart::sweep;
use sleigh_roll::app::axes::Plane;
use sleigh_roll::app::preset;
use sleigh_roll::app::scenario::{Mode, Scenario};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Positive fields without an upper bound: (0, inf).
/// (The extremes, and interior values where the cost peaked in earlier scans: 0.01, 1, 100;
/// 1e-6 and 1e6 were dropped to keep the scan at a few minutes, never among the slowest.)
const POSITIVE: &[&str] = &["1e-300", "0.01", "1", "100", "1e300"];
/// Non-negative fields (damping coefficients): [0, inf). c_psi = 1 and 2 were the slowest.
const NON_NEGATIVE: &[&str] = &["0", "1e-300", "1", "2", "100", "1e300"];
/// Any finite number.
const FINITE: &[&str] = &["-1e300", "-100", "-1", "0", "1", "100", "1e300"];

/// The fields of a preset's mode with the values sampled for each.
fn fields(mode: Mode) -> Vec<(&'static str, &'static [&'static str])> {
    let mut v: Vec<(&str, &[&str])> = vec![
        (
            "chart.delta",
            &[
                "[-1000, 1000]",
                "[-1000, -999]",
                "[999, 1000]",
                "[-0.25, 100]",
            ],
        ),
        (
            "chart.epsilon",
            &["[0, 1000]", "[999, 1000]", "[0, 100]", "[0, 1e-300]"],
        ),
    ];
    match mode {
        Mode::Sleigh => {
            for f in [
                "body.density",
                "body.water_density",
                "body.semi_major",
                "body.semi_minor",
                "body.b",
                "body.h",
                "body.gravity",
            ] {
                v.push((f, POSITIVE));
            }
            for f in ["body.c_u", "body.c_theta", "body.c_psi"] {
                v.push((f, NON_NEGATIVE));
            }
            v.push(("damping.xi_bar", FINITE));
        }
        Mode::Hill => {
            for f in [
                "hill.xi0",
                "hill.xi_cos",
                "hill.xi_sin",
                "hill.gamma",
                "hill.forcing.c1",
            ] {
                v.push((f, FINITE));
            }
        }
    }
    v
}

/// CPU time of the whole process (all threads), for the scan's CPU column: on a shared machine
/// the wall time alone says little.
fn cpu_time() -> Duration {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// The 1-minute load average (/proc/loadavg), for the summary line.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

/// The 200 x 100 chart of `s` as `chart` computes it (any two axes, the preset's layers but the
/// full model's): (wall, CPU) time.
fn chart(s: &Scenario) -> (Duration, Duration) {
    let plane = Plane::new(s).expect("a loaded scenario has a plane");
    let mut spec = s.chart_spec();
    spec.n_delta = 200;
    spec.n_epsilon = 100;
    // The full-model layers have their own budget (issue 11, benches/full.rs).
    spec.layers.full = false;
    let (t, c) = (Instant::now(), cpu_time());
    black_box(sweep(&spec, &plane, &AtomicBool::new(false), None).unwrap());
    (t.elapsed(), cpu_time().saturating_sub(c))
}

struct Case {
    preset: &'static str,
    assignment: String,
    scenario: Scenario,
    wall: Duration,
    cpu: Duration,
}

/// Every (preset, field, value) that loads, charted once; the summary and the ten slowest
/// printed.
fn scan() -> Vec<Case> {
    let mut cases = Vec::new();
    let mut refused = 0usize;
    let load_before = load_average();
    let (t0, c0) = (Instant::now(), cpu_time());
    for name in preset::builtin_names() {
        let base = preset::load(name).unwrap();
        for (field, values) in fields(base.mode) {
            for value in values {
                let assignment = format!("{field}={value}");
                let Ok(s) = preset::apply_set(&base, std::slice::from_ref(&assignment)) else {
                    refused += 1;
                    continue;
                };
                if Plane::new(&s).is_err() {
                    refused += 1;
                    continue;
                }
                let (wall, cpu) = chart(&s);
                if wall >= TARGET {
                    eprintln!(
                        "  over 1 s: {:.3} s wall, {:.3} s CPU  {name} --set {assignment}",
                        wall.as_secs_f64(),
                        cpu.as_secs_f64()
                    );
                }
                cases.push(Case {
                    preset: name,
                    assignment,
                    scenario: s,
                    wall,
                    cpu,
                });
            }
        }
    }
    cases.sort_by_key(|c| std::cmp::Reverse(c.wall));
    let over = cases.iter().filter(|c| c.wall >= TARGET).count();
    let cpu_over = cases.iter().filter(|c| c.cpu >= 2 * TARGET).count();
    eprintln!(
        "budget scan: {} charts of 200x100 ({} assignments refused at load) in {:.1} s wall, {:.1} s CPU, {} threads, load average {} -> {}",
        cases.len(),
        refused,
        t0.elapsed().as_secs_f64(),
        cpu_time().saturating_sub(c0).as_secs_f64(),
        rayon::current_num_threads(),
        load_before,
        load_average(),
    );
    eprintln!("the ten slowest (wall, CPU of all threads):");
    for c in cases.iter().take(10) {
        eprintln!(
            "  {:>8.1} ms  {:>8.1} ms CPU  {} --set {}",
            c.wall.as_secs_f64() * 1e3,
            c.cpu.as_secs_f64() * 1e3,
            c.preset,
            c.assignment
        );
    }
    eprintln!(
        "budget summary: {} charts, {} over 1 s wall ({} over 2 s CPU, the 1 s of 2 cores); worst {:.3} s wall, {:.3} s CPU ({} --set {})",
        cases.len(),
        over,
        cpu_over,
        cases.first().map_or(0.0, |c| c.wall.as_secs_f64()),
        cases.first().map_or(0.0, |c| c.cpu.as_secs_f64()),
        cases.first().map_or("-", |c| c.preset),
        cases.first().map_or("-", |c| c.assignment.as_str()),
    );
    cases
}

/// The target: a 200 x 100 chart in under 1 s (on 2 cores).
const TARGET: Duration = Duration::from_secs(1);

/// CPU time (user + system) of the waited-for children so far.
fn children_cpu() -> Duration {
    // SAFETY: getrusage writes the rusage it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) };
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// How a command run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// Exit 0.
    Accepted,
    /// Refused: a message naming a work budget (before any work, or a run that reached it).
    Refused,
    /// Any other failure (an invalid field, an unreachable point, a frame that shows an
    /// analysis error after all its work): an answer, held to the 1 s target.
    Failed,
}

/// One command run: (wall time, CPU time, outcome).
fn command(args: &[String]) -> (Duration, Duration, Outcome) {
    let (t, c) = (Instant::now(), children_cpu());
    let bin =
        std::env::var("BUDGET_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_sleigh-roll").into());
    let out = std::process::Command::new(bin)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .output()
        .expect("run sleigh-roll");
    let (wall, cpu) = (t.elapsed(), children_cpu().saturating_sub(c));
    let err = String::from_utf8_lossy(&out.stderr);
    let outcome = if out.status.success() {
        Outcome::Accepted
    } else if err.contains("budget") {
        Outcome::Refused
    } else {
        Outcome::Failed
    };
    (wall, cpu, outcome)
}

/// Fields of every preset the command scan also sets (the chart scan fixes the grid and has
/// no trajectory): the grid and the trajectory's length at their extremes.
const COMMAND_FIELDS: &[(&str, &[&str])] = &[
    ("chart.grid", &["[2, 2]", "[2000, 2000]", "[400, 200]"]),
    ("trajectory.periods", &["1", "10000"]),
];

/// The command scan (see the module doc): prints each slow case and a summary per command.
fn command_scan() {
    let stride: usize = std::env::var("BUDGET_STRIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
        .max(1);
    let commands: [(&str, &[&str]); 5] = [
        ("curves", &["curves"]),
        ("render", &["render", "--size", "120x40"]),
        ("simulate", &["simulate"]),
        ("floquet", &["floquet"]),
        ("floquet-full", &["floquet", "--model", "full"]),
    ];
    // Renders with the full model's chart layers are scanned too; BUDGET_FULL=0 skips them.
    let full = std::env::var("BUDGET_FULL").map_or(true, |v| v != "0");
    // BUDGET_ONLY=render (or curves, simulate, floquet): one command only.
    let only = std::env::var("BUDGET_ONLY").ok();
    let load_before = load_average();
    let mut k = 0usize;
    let mut skipped_full = 0usize;
    let mut stats: [Stats; 5] = Default::default();
    for name in preset::builtin_names() {
        let base = preset::load(name).unwrap();
        let mut all = fields(base.mode);
        all.extend(COMMAND_FIELDS.iter().copied());
        for (field, values) in all {
            for value in values {
                let assignment = format!("{field}={value}");
                let with_full = preset::apply_set(&base, std::slice::from_ref(&assignment))
                    .is_ok_and(|s| s.chart.layer.is_full());
                for (i, (cmd, tail)) in commands.iter().enumerate() {
                    if only.as_deref().is_some_and(|o| o != *cmd) {
                        continue;
                    }
                    // The full model analyses the physical sleigh only.
                    if *cmd == "floquet-full" && base.mode != Mode::Sleigh {
                        continue;
                    }
                    k += 1;
                    if !k.is_multiple_of(stride) {
                        continue;
                    }
                    if *cmd == "render" && with_full && !full {
                        skipped_full += 1;
                        continue;
                    }
                    let mut args = vec![
                        "--preset".to_string(),
                        name.to_string(),
                        "--set".to_string(),
                        assignment.clone(),
                    ];
                    args.extend(tail.iter().map(|s| s.to_string()));
                    let (wall, cpu, code) = command(&args);
                    let st = &mut stats[i];
                    let case = format!("{name} --set {assignment} {cmd}");
                    if code != Outcome::Refused {
                        if code == Outcome::Failed {
                            st.failed += 1;
                        }
                        st.accepted += 1;
                        if wall > st.worst_accepted.0 {
                            st.worst_accepted = (wall, cpu, case.clone());
                        }
                        st.worst_accepted_cpu = st.worst_accepted_cpu.max(cpu);
                        if wall >= TARGET {
                            st.accepted_over += 1;
                        }
                        if wall >= TARGET || cpu >= TARGET {
                            eprintln!(
                                "  {code:?} over 1 s: {:.3} s wall, {:.3} s CPU  {case}",
                                wall.as_secs_f64(),
                                cpu.as_secs_f64()
                            );
                        }
                        if cpu >= TARGET {
                            st.accepted_cpu_over += 1;
                        }
                    } else {
                        st.refused += 1;
                        if wall > st.worst_refused.0 {
                            st.worst_refused = (wall, cpu, case.clone());
                        }
                        if wall >= REFUSAL {
                            st.refused_over += 1;
                            eprintln!(
                                "  refusal over 100 ms: {:.3} s wall, {:.3} s CPU  {case}",
                                wall.as_secs_f64(),
                                cpu.as_secs_f64()
                            );
                        }
                    }
                }
            }
        }
    }
    for (i, (cmd, _)) in commands.iter().enumerate() {
        let st = &stats[i];
        eprintln!(
            "command budget {cmd}: {} answered ({} of them failures; {} over 1 s wall, {} over 1 s CPU; worst {:.3} s wall {:.3} s CPU: {}; most CPU {:.3} s), {} refused by a budget ({} over 100 ms; worst {:.3} s: {}); stride {stride}, load average {load_before} -> {}",
            st.accepted,
            st.failed,
            st.accepted_over,
            st.accepted_cpu_over,
            st.worst_accepted.0.as_secs_f64(),
            st.worst_accepted.1.as_secs_f64(),
            st.worst_accepted.2,
            st.worst_accepted_cpu.as_secs_f64(),
            st.refused,
            st.refused_over,
            st.worst_refused.0.as_secs_f64(),
            st.worst_refused.2,
            load_average()
        );
    }
    if skipped_full > 0 {
        eprintln!(
            "command budget: {skipped_full} renders with full-model layers skipped (BUDGET_FULL=0)"
        );
    }
    let accepted: usize = stats.iter().map(|s| s.accepted).sum();
    let refused: usize = stats.iter().map(|s| s.refused).sum();
    eprintln!(
        "command budget counts: {} accepted over 1 s wall ({} over 1 s CPU) of {accepted} answered, {} refusals over 100 ms of {refused}; stride {stride}, load average {load_before} -> {}",
        stats.iter().map(|s| s.accepted_over).sum::<usize>(),
        stats.iter().map(|s| s.accepted_cpu_over).sum::<usize>(),
        stats.iter().map(|s| s.refused_over).sum::<usize>(),
        load_average()
    );
}

/// One command's counts in the command scan.
#[derive(Default, Clone)]
struct Stats {
    /// Answered: exit 0, or a failure other than a budget's.
    accepted: usize,
    failed: usize,
    accepted_over: usize,
    accepted_cpu_over: usize,
    refused: usize,
    refused_over: usize,
    /// (wall, CPU, case) of the slowest accepted request.
    worst_accepted: (Duration, Duration, String),
    worst_accepted_cpu: Duration,
    /// (wall, CPU, case) of the slowest refusal.
    worst_refused: (Duration, Duration, String),
}

/// The refusal target: an over-budget request is refused in under 100 ms.
const REFUSAL: Duration = Duration::from_millis(100);

fn bench_budget(c: &mut Criterion) {
    let which = std::env::var("BUDGET_SCAN").unwrap_or_default();
    if which != "charts" {
        command_scan();
    }
    if which == "commands" {
        return;
    }
    let cases = scan();
    let mut g = c.benchmark_group("budget");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    for case in cases.iter().take(1) {
        let id = format!("{} {}", case.preset, case.assignment);
        g.bench_function(id, |b| b.iter(|| chart(&case.scenario).0));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: criterion's plotters backend panics without a system font.
    config = Criterion::default().without_plots();
    targets = bench_budget
}
criterion_main!(benches);
