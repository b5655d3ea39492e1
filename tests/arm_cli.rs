//! The two-link arm (issue 23) on the command line: `run`, `compare` and `sweep` take
//! `assets/scenarios/arm.toml` and write their usual outputs; the window and `render`, which
//! do not draw the arm yet, refuse it in one line (exit 2).

pub mod common;
use common::fixtures::{refused, succeeds, tmp};

const ARM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/arm.toml");

#[test]
fn run_writes_the_trace_and_a_summary_without_violations() {
    let d = tmp("arm", "run");
    succeeds(
        &["run", "--scenario", ARM, "--set", "duration=10", "--quiet"],
        &d,
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(summary["scenario"], "arm");
    assert_eq!(summary["violations"], 0, "{summary}");
    let trace = std::fs::read_to_string(d.join("trace.csv")).expect("trace.csv");
    assert_eq!(
        trace.lines().count(),
        1 + 1000,
        "a header and 100 Hz for 10 s"
    );
}

#[test]
fn compare_and_sweep_run_on_the_arm() {
    let d = tmp("arm", "compare");
    succeeds(
        &[
            "compare",
            "--scenario",
            ARM,
            "--set",
            "duration=2",
            "--quiet",
        ],
        &d,
    );
    let csv = std::fs::read_to_string(d.join("comparison.csv")).expect("comparison.csv");
    assert_eq!(
        csv.lines().count(),
        1 + 6,
        "one row per compared controller"
    );
    let d = tmp("arm", "sweep");
    succeeds(
        &[
            "sweep",
            "--scenario",
            ARM,
            "--set",
            "duration=2",
            "--controllers",
            "proposed,lit",
            "--random-starts",
            "2",
            "--quiet",
        ],
        &d,
    );
    let runs = std::fs::read_to_string(d.join("runs.csv")).expect("runs.csv");
    assert_eq!(runs.lines().count(), 1 + 4, "2 controllers × 2 starts");
    assert!(d.join("summary.md").exists() && d.join("summary.csv").exists());
}

#[test]
fn the_window_and_render_refuse_the_arm_in_one_line() {
    for args in [
        &["gui", "--scenario", ARM][..],
        &["render", "--scenario", ARM, "--out", "/nonexistent/never"],
    ] {
        refused(args, &["plant.kind", "arm", "not draw the arm yet"]);
    }
}
