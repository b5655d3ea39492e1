//! The two-link arm (issue 23) on the command line: `run`, `compare` and `sweep` take
//! `assets/scenarios/arm.toml` and write their usual outputs; `render` draws it (frames,
//! figures, GIF, `--at`) and the window takes it.

pub mod common;
use common::fixtures::{succeeds, tmp};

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
    let out = common::fixtures::bin()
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
