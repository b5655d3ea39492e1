//! The two-link arm (issue 23) on the command line: `run`, `compare`, `sweep` (and its
//! `arm-claims` preset) and `train` (`irl-pi`, `gain-search`, then `run --policy`) take
//! `assets/scenarios/arm.toml` and write their usual outputs; `render` draws it (frames,
//! figures, GIF, `--at`) and the window takes it; `train --landscape` and the robot's `claims`
//! preset refuse it, each in one line (exit 2).

use crate::common::fixtures::{QUICK_TRAINING, fresh_path, refused, succeeds, tmp};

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

/// `render` draws the arm: frames (with the overlay), the figures, the GIF and `--at`
/// instants; the window takes it too (here without a display it gets as far as the display
/// check, exit 4, instead of a refusal of the plant).
#[test]
fn render_and_the_window_take_the_arm() {
    let d = tmp("arm", "render");
    succeeds(
        &[
            "render",
            "--scenario",
            ARM,
            "--set",
            "duration=1",
            "--size",
            "320x240",
            "--frames",
            "2",
            "--gif",
            "--quiet",
        ],
        &d,
    );
    for i in 0..2 {
        let png = std::fs::read(d.join("frames").join(format!("frame_{i:05}.png"))).expect("frame");
        let (w, h, _) = safe_lirl::render::decode_png(&png).expect("a PNG");
        assert_eq!((w, h), (320, 240));
    }
    assert!(d.join("run.gif").exists(), "the GIF");
    for stem in ["fig3a-path", "fig3b-tracking-errors", "tube-ratios"] {
        assert!(
            d.join("figures").join(format!("{stem}.png")).exists(),
            "{stem}"
        );
    }
    let d = tmp("arm", "render-at");
    succeeds(
        &[
            "render",
            "--scenario",
            ARM,
            "--at",
            "0.5,1",
            "--size",
            "320x240",
            "--quiet",
        ],
        &d,
    );
    for t in ["t0.500.png", "t1.000.png"] {
        assert!(d.join("frames").join(t).exists(), "{t}");
    }
    let out = crate::common::fixtures::bin()
        .args(["gui", "--scenario", ARM])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run the binary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(
        err.contains("no display") && !err.contains("plant.kind"),
        "{err}"
    );
}

#[test]
fn train_writes_a_policy_for_each_learner_that_run_takes() {
    for (kind, iterations) in [("irl-pi", "1"), ("gain-search", "2")] {
        let d = tmp("arm", &format!("train-{kind}"));
        let mut args = vec![
            "train",
            "--scenario",
            ARM,
            "--controller",
            kind,
            "--iterations",
            iterations,
            "--quiet",
            "--set",
            "training.search_starts=1",
            "--set",
            "training.warmup=0.25",
        ];
        args.extend_from_slice(&QUICK_TRAINING);
        succeeds(&args, &d);
        let csv = std::fs::read_to_string(d.join("learning.csv")).expect("learning.csv");
        assert!(csv.lines().count() >= 2, "{kind}: {csv}");
        let policy: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join("policy.json")).expect("policy.json"),
        )
        .expect("JSON");
        assert_eq!(policy["scenario"]["name"], "arm", "{kind}: {policy}");
        // No figures for the arm: they draw the robot's nominal family.
        assert!(!d.join("learning-curve.png").exists(), "{kind}");
        let run = tmp("arm", &format!("run-{kind}"));
        let p = d.join("policy.json");
        succeeds(
            &[
                "run",
                "--scenario",
                ARM,
                "--policy",
                p.to_str().expect("a UTF-8 path"),
                "--set",
                "duration=2",
                "--quiet",
            ],
            &run,
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(run.join("summary.json")).expect("summary.json"),
        )
        .expect("JSON");
        assert_eq!(summary["violations"], 0, "{kind}: {summary}");
    }
}

#[test]
fn train_landscape_and_the_robots_preset_refuse_the_arm_in_one_line() {
    let out = fresh_path("arm", "refused");
    let out = out.to_str().expect("a UTF-8 path");
    refused(
        &["train", "--scenario", ARM, "--landscape", "--out", out],
        &["--landscape", "joint"],
    );
    refused(
        &[
            "sweep",
            "--preset",
            "claims",
            "--scenario",
            ARM,
            "--out",
            out,
        ],
        &["--preset `claims`", "arm", "arm-claims"],
    );
    refused(
        &["sweep", "--preset", "arm-claims", "--out", out],
        &["--preset `arm-claims`", "robot"],
    );
}

/// The `arm-claims` preset parses (its controllers, the bounds axis, random starts over the
/// joint tube) and a tiny instance of it runs: 1 seed × 2 starts × 4 controllers × 2 points.
#[test]
fn the_arm_claims_preset_runs_a_tiny_instance() {
    let d = tmp("arm", "arm-claims");
    succeeds(
        &[
            "sweep",
            "--preset",
            "arm-claims",
            "--scenario",
            ARM,
            "--seeds",
            "1",
            "--random-starts",
            "2",
            "--set",
            "duration=1",
            "--quiet",
        ],
        &d,
    );
    let mut reader = csv::Reader::from_path(d.join("runs.csv")).expect("runs.csv");
    let header = reader.headers().expect("a header").clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (controller, bounds, start) = (col("controller"), col("bounds.enabled"), col("start"));
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("a row")).collect();
    assert_eq!(rows.len(), 2 * 4 * 2, "points × controllers × starts");
    for (c, b) in [
        ("proposed", "true"),
        ("no-barrier", "false"),
        ("no-ll", "true"),
        ("lit", "true"),
    ] {
        assert_eq!(
            rows.iter()
                .filter(|r| &r[controller] == c && &r[bounds] == b)
                .count(),
            2,
            "{c} with bounds.enabled={b}"
        );
    }
    assert!(rows.iter().all(|r| &r[start] == "0" || &r[start] == "1"));
    let summary = std::fs::read_to_string(d.join("summary.md")).expect("summary.md");
    assert!(summary.contains("bounds.enabled=false"), "{summary}");
}
