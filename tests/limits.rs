//! Reliability: every exit code driven once, each example class of bad input refused in one
//! line well under a second under a 4 GB address-space limit, output paths checked before the
//! run, `run`'s memory flat in the run's length, divergence reported with reason and step.

use crate::common::fixtures::{QUICK_TRAINING, paper, tmp};
use safe_lirl::batch;
use safe_lirl::output;
use safe_lirl::scenario::ControllerKind;
use safe_lirl::sim::{Simulation, Status, TUBE_RATIO_BOUND};
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_safe-lirl");

/// `safe-lirl ARGS` in `sh -c` with `prelude` (ulimits, traps) run first; output and wall time.
fn spawn(prelude: &str, args: &[&str], no_display: bool) -> (Output, Duration) {
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("{prelude} exec \"$0\" \"$@\""))
        .arg(BIN)
        .args(args);
    if no_display {
        cmd.env_remove("DISPLAY").env_remove("WAYLAND_DISPLAY");
    }
    let start = Instant::now();
    let out = cmd.output().expect("run the binary");
    (out, start.elapsed())
}

/// One `safe-lirl:` line on stderr, no panic; that line.
fn one_line(out: &Output, what: &str) -> String {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{what}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{what}: not one line: {err}");
    lines[0].to_string()
}

const LIMIT_4GB: &str = "ulimit -v 4194304;";

/// Each class of the issue: refused with its exit code and one line naming the option or
/// field, in well under a second, under a 4 GB address-space limit.
#[test]
fn each_example_class_is_refused_at_once_in_one_line() {
    let d = tmp("limits", "classes");
    let file = d.join("a-file");
    std::fs::write(&file, "x").expect("write");
    let out = d.join("out");
    let out = out.to_str().expect("utf-8 path");
    let file = file.to_str().expect("utf-8 path");
    let under_file = format!("{file}/sub");
    let cases: Vec<(Vec<&str>, u8, &[&str])> = vec![
        (
            vec!["run", "--set", "dt=1e-12", "--out", out],
            2,
            &["`dt`", "at most"],
        ),
        (
            vec!["run", "--set", "critic.neurons=100000000", "--out", out],
            2,
            &["`critic.neurons`"],
        ),
        (
            vec!["run", "--set", "method.window=1e6", "--out", out],
            2,
            &["`method.window`"],
        ),
        (
            vec![
                "run",
                "--set",
                "lit.step1.points_per_axis=65536",
                "--out",
                out,
            ],
            2,
            &["points_per_axis"],
        ),
        (
            vec!["run", "--scenario", "/dev/zero", "--out", out],
            2,
            &["/dev/zero", "1 MiB"],
        ),
        (
            vec!["run", "--set", "seed=5\nname=\"x\"", "--out", out],
            2,
            &["`seed`", "one line"],
        ),
        (
            vec!["run", "--set", "duration=49.9995", "--out", out],
            2,
            &["`duration`", "whole number"],
        ),
        (
            vec!["run", "--seed", "-1", "--out", out],
            2,
            &["--seed `-1`"],
        ),
        (vec!["gui", "--ghost", "magic"], 2, &["--ghost `magic`"]),
        (
            vec!["render", "--fps", "1e308", "--out", out],
            2,
            &["--fps"],
        ),
        (
            vec![
                "render",
                "--fps",
                "100",
                "--set",
                "duration=3600",
                "--set",
                "schedule.segments.2.end=3600",
                "--out",
                out,
            ],
            2,
            &["--fps", "at most 100000"],
        ),
        (
            vec!["render", "--frames", "1000000", "--out", out],
            2,
            &["--frames `1000000`", "run's end"],
        ),
        // Output paths: a file, under a file; found before a long run starts.
        (
            vec![
                "run",
                "--set",
                "duration=3600",
                "--set",
                "schedule.segments.2.end=3600",
                "--out",
                file,
            ],
            2,
            &["--out", "not a folder"],
        ),
        (
            vec!["compare", "--out", &under_file],
            2,
            &["--out", "cannot create"],
        ),
        (vec!["sweep", "--out", file], 2, &["--out", "not a folder"]),
        // A start time between two steps is refused, not rounded.
        (
            vec!["gui", "--start-at", "0.0005"],
            2,
            &["--start-at", "whole number of steps"],
        ),
        // No display: said before anything is simulated.
        (
            vec!["gui", "--start-at", "1e6"],
            4,
            &["no display", "safe-lirl run"],
        ),
    ];
    for (args, code, needles) in &cases {
        let (o, took) = spawn(LIMIT_4GB, args, true);
        let line = one_line(&o, &format!("{args:?}"));
        assert_eq!(o.status.code(), Some(i32::from(*code)), "{args:?}: {line}");
        for n in *needles {
            assert!(line.contains(n), "{args:?}: `{n}` not in: {line}");
        }
        assert!(took < Duration::from_secs(1), "{args:?} took {took:?}");
    }
    assert!(
        !Path::new(out).join("trace.csv").exists(),
        "a refused run wrote a trace"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// 0: a completed run; 1: writing an output failed (here: past a file-size limit, with what
/// was written kept); 3: a run that diverged, written up to that step.
#[test]
fn exit_codes_0_1_and_3_are_what_the_readme_says() {
    let d = tmp("limits", "codes");
    let ok = d.join("ok");
    let (o, _) = spawn(
        "",
        &[
            "run",
            "--quiet",
            "--set",
            "duration=1",
            "--seed",
            "18446744073709551615",
            "--out",
            ok.to_str().unwrap(),
        ],
        false,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = std::fs::read_to_string(ok.join("summary.json")).expect("summary");
    assert!(
        summary.contains("\"seed\": 18446744073709551615"),
        "a u64 seed in full"
    );

    let full = d.join("full");
    // 16 blocks of 1 KiB (or 512 B): the trace is cut by the limit; SIGXFSZ ignored, so the
    // write fails with EFBIG instead of killing the process.
    let (o, _) = spawn(
        "trap '' XFSZ; ulimit -f 16;",
        &["run", "--quiet", "--out", full.to_str().unwrap()],
        false,
    );
    let line = one_line(&o, "file-size limit");
    assert_eq!(o.status.code(), Some(1), "{line}");
    assert!(line.contains("trace.csv"), "{line}");
    let kept = std::fs::metadata(full.join("trace.csv"))
        .map(|m| m.len())
        .unwrap_or(0);
    assert!(kept > 0, "the rows written before the failure are kept");

    let div = d.join("div");
    let (o, _) = spawn(
        "",
        &[
            "run",
            "--quiet",
            "--set",
            "method.step2_safety=\"explicit\"",
            "--out",
            div.to_str().unwrap(),
        ],
        false,
    );
    let line = one_line(&o, "diverged");
    assert_eq!(o.status.code(), Some(3), "{line}");
    assert!(
        line.contains("diverged at step") && line.contains("‖ζ2‖/κ2"),
        "{line}"
    );
    let summary = std::fs::read_to_string(div.join("summary.json")).expect("summary written");
    assert!(summary.contains("\"diverged\": true") && summary.contains("times the tube"));
    let _ = std::fs::remove_dir_all(&d);
}

/// The explicit step-2 safety option (unstable at dt = 1 ms once κ2 is small) passes 10× its
/// tube: diverged, with the tube, the ratio and the step; the comparison table says so.
#[test]
fn a_run_past_ten_times_its_tube_is_diverged_with_reason_and_step() {
    let s = paper(&["method.step2_safety=\"explicit\""]);
    let (sim, summary) = batch::simulate(&s, ControllerKind::Proposed);
    let Status::Diverged { step, reason, .. } = &sim.status else {
        panic!("{:?}", sim.status);
    };
    assert!(reason.contains("κ2"), "{reason}");
    assert!(*step < s.steps());
    assert!(summary.totals.max_tube_ratio_2 > TUBE_RATIO_BOUND);
    let (_, fine) = batch::simulate(&paper(&["duration=5"]), ControllerKind::Proposed);
    let rows = output::comparison(&[summary, fine]);
    let md = output::comparison_markdown(&rows, "t");
    let header = md.lines().nth(2).expect("header row");
    assert!(header.ends_with("| diverged |"), "{header}");
    let diverged_row = md.lines().nth(4).expect("first row");
    assert!(
        diverged_row.contains(&format!("(step {step})")),
        "{diverged_row}"
    );
    assert!(md.lines().nth(5).expect("second row").ends_with("| no |"));
}

/// `run` streams its trace: the rows go to disk as they are recorded and the trace held in
/// memory stays at its small initial reserve however long the run (here 200 s: 20 001 rows,
/// more than the reserve), while the digest is the same as a run that keeps every row.
#[test]
fn run_memory_does_not_grow_with_the_run() {
    let s = paper(&["duration=200", "schedule.segments.2.end=200"]);
    let d = tmp("limits", "stream");
    let (sim, summary) =
        batch::run_streaming(Simulation::new(&s, ControllerKind::Nominal), &d).expect("run");
    let rows = s.steps().div_ceil(s.record_every);
    assert!(sim.trace.samples.is_empty());
    assert!(
        sim.trace.samples.capacity() < rows,
        "{} ≥ {rows}",
        sim.trace.samples.capacity()
    );
    let csv = std::fs::read_to_string(d.join("trace.csv")).expect("trace");
    assert_eq!(csv.lines().count(), rows + 1, "header and every row");
    let (kept, _) = batch::simulate(&s, ControllerKind::Nominal);
    assert_eq!(kept.trace.samples.len(), rows);
    assert_eq!(summary.trace_digest, kept.trace_digest());
    let mut whole = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut whole);
        for x in &kept.trace.samples {
            w.serialize(x).expect("row");
        }
    }
    assert_eq!(
        csv.as_bytes(),
        whole.as_slice(),
        "the streamed CSV is the kept trace's"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A file-size limit with SIGXFSZ at its default (which kills with no word, exit 153): the
/// process ignores the signal, so the write fails and says so, exit 1, for `run`, `sweep`
/// and `train`; train's outputs are whole or absent, never cut.
#[test]
fn a_file_size_limit_is_a_failed_write_not_a_signal() {
    let d = tmp("limits", "xfsz");
    let run = d.join("run");
    let (o, _) = spawn(
        "ulimit -f 16;",
        &["run", "--quiet", "--out", run.to_str().unwrap()],
        false,
    );
    let line = one_line(&o, "run under ulimit -f");
    assert_eq!(o.status.code(), Some(1), "{line}");
    assert!(line.contains("trace.csv"), "{line}");

    let sweep = d.join("sweep");
    let (o, _) = spawn(
        "ulimit -f 16;",
        &[
            "sweep",
            "--quiet",
            "--set",
            "duration=2",
            "--controllers",
            "nominal",
            "--seeds",
            "2",
            "--traces",
            "--out",
            sweep.to_str().unwrap(),
        ],
        false,
    );
    let line = one_line(&o, "sweep under ulimit -f");
    assert_eq!(o.status.code(), Some(1), "{line}");
    assert!(line.contains("row_00000"), "{line}");

    // 1 block (512 B or 1 KiB): learning.csv or summary.json is past it.
    let train = d.join("train");
    let mut args = vec!["train", "--quiet", "--no-figure", "--iterations", "1"];
    args.extend(QUICK_TRAINING);
    args.extend(["--out", train.to_str().unwrap()]);
    let (o, _) = spawn("ulimit -f 1;", &args, false);
    let line = one_line(&o, "train under ulimit -f");
    assert_eq!(o.status.code(), Some(1), "{line}");
    assert!(
        line.contains("learning.csv") || line.contains("summary.json"),
        "names the file: {line}"
    );
    for entry in std::fs::read_dir(&train).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "a temporary file left: {name}");
        if name == "summary.json" || name == "policy.json" {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                serde_json::from_str::<serde_json::Value>(&text).is_ok(),
                "{name} cut"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Files that never end or pass 1 MiB (a policy, a lesson) are refused like a scenario file.
#[test]
fn policy_and_lesson_files_are_bounded_like_scenario_files() {
    let d = tmp("limits", "files");
    let out = d.join("out");
    let big = d.join("big.toml");
    std::fs::write(&big, "# padding\n".repeat(210_000)).unwrap();
    for args in [
        vec![
            "run",
            "--policy",
            "/dev/zero",
            "--out",
            out.to_str().unwrap(),
        ],
        vec!["gui", "--lesson", "/dev/zero"],
        vec!["gui", "--lesson", big.to_str().unwrap()],
    ] {
        let (o, took) = spawn(LIMIT_4GB, &args, true);
        let line = one_line(&o, &format!("{args:?}"));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {line}");
        assert!(line.contains("1 MiB"), "{line}");
        assert!(took < Duration::from_secs(1), "{args:?} took {took:?}");
    }
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// `render --at` past the step a run diverged at: the earlier frames are written, the run's
/// divergence is one line and the exit code is 3, as for `render --figures-only`.
#[test]
fn render_at_past_a_divergence_exits_3_in_one_line() {
    let d = tmp("limits", "at-diverged");
    let (o, _) = spawn(
        "",
        &[
            "render",
            "--quiet",
            "--size",
            "160x120",
            "--at",
            "5,49",
            "--set",
            "method.step2_safety=\"explicit\"",
            "--out",
            d.to_str().unwrap(),
        ],
        false,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        lines[0].contains("diverged at step") && lines[0].contains("t49.000.png"),
        "{err}"
    );
    assert!(d.join("frames/t5.000.png").exists());
    assert!(!d.join("frames/t49.000.png").exists());
    let _ = std::fs::remove_dir_all(&d);
}
