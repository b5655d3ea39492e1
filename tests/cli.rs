//! The command line as a user meets it: outputs, bad input refused with one-line errors naming
//! field and value (exit 2, no panic), reproducible digests.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("safe-lirl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create the test folder");
    d
}

/// Runs `args --out dir` and expects success.
fn succeeds(args: &[&str], dir: &std::path::Path) {
    let out = bin()
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .expect("run the binary");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs `args`, expects exit code 2 and a one-line error containing every `needle`.
fn refused(args: &[&str], needles: &[&str]) {
    let out = bin().args(args).output().expect("run the binary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
    }
}

fn scenario_file(dir: &std::path::Path, edit: impl Fn(String) -> String) -> String {
    let text = edit(safe_lirl::scenario::PAPER_TOML.to_string());
    let p = dir.join("s.toml");
    std::fs::write(&p, text).expect("write the scenario");
    p.to_string_lossy().into_owned()
}

#[test]
fn run_writes_trace_and_summary_with_the_documented_columns() {
    let d = tmp("run");
    succeeds(
        &[
            "run",
            "--set",
            "duration=2.0",
            "--set",
            "initial_pose=[1.0, 2.0, 0.4]",
            "--seed",
            "7",
        ],
        &d,
    );
    let csv = std::fs::read_to_string(d.join("trace.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "t",
        "task",
        "x",
        "y",
        "psi",
        "x_ref",
        "y_ref",
        "psi_ref",
        "e1",
        "e2",
        "e3",
        "z1_norm",
        "kappa1",
        "z2_norm",
        "kappa2",
        "v",
        "omega",
        "v_cmd",
        "omega_cmd",
        "tau_r",
        "tau_l",
        "alpha_safety_norm",
        "bellman_error_1",
        "bellman_error_2",
        "critic1_norm",
        "actor1_norm",
        "critic2_norm",
        "actor2_norm",
    ] {
        assert!(header.contains(&col), "column {col} missing");
    }
    assert_eq!(
        csv.lines().count(),
        1 + 200,
        "2 s at 1 ms, one row every 10 steps"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    for key in [
        "controller",
        "seed",
        "steps",
        "sim_time_s",
        "wall_time_s",
        "iae",
        "iae_velocity",
        "cumulative_cost",
        "cumulative_cost_feedback",
        "max_tube_ratio_1",
        "max_tube_ratio_2",
        "violations",
        "first_violation_time_s",
        "max_abs_torque",
        "rms_torque",
        "diverged",
        "trace_digest",
        "tasks",
    ] {
        assert!(summary.get(key).is_some(), "summary key {key} missing");
    }
    assert_eq!(summary["seed"], 7);
    assert_eq!(summary["steps"], 2000);
}

#[test]
fn compare_writes_every_controller_and_the_tables() {
    let d = tmp("compare");
    let out = bin()
        .args(["compare", "--quiet", "--set", "duration=1.0", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for c in [
        "proposed",
        "lit",
        "no-barrier",
        "no-ll",
        "no-svd",
        "nominal",
    ] {
        assert!(
            d.join(c).join("trace.csv").exists() && d.join(c).join("summary.json").exists(),
            "{c}"
        );
    }
    let md = std::fs::read_to_string(d.join("comparison.md")).unwrap();
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| controller"))
            .count(),
        6
    );
    assert!(d.join("comparison.csv").exists());
}

#[test]
fn the_same_seed_gives_the_same_digest_through_the_cli() {
    let digest = |seed: &str, dir: &str| {
        let d = tmp(dir);
        succeeds(
            &["run", "--quiet", "--set", "duration=1.0", "--seed", seed],
            &d,
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        s["trace_digest"].as_str().unwrap().to_string()
    };
    assert_eq!(digest("3", "d1"), digest("3", "d2"));
    assert_ne!(digest("3", "d3"), digest("4", "d4"));
}

#[test]
fn scenario_prints_a_file_that_run_accepts() {
    let out = bin().arg("scenario").output().expect("run the binary");
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        safe_lirl::scenario::PAPER_TOML
    );
    for name in ["paper-literal", "forgetting"] {
        let text = bin().args(["scenario", name]).output().unwrap().stdout;
        safe_lirl::scenario::Scenario::from_toml_str(&String::from_utf8_lossy(&text), &[]).unwrap();
    }
}

/// Bad input through the binary: exit 2 and one line, for a scenario value, a flag value and
/// a file (the many bad values and their messages are the in-process table of
/// `src/scenario/tests.rs`).
#[test]
fn bad_input_is_refused_with_field_and_value() {
    let d = tmp("bad");
    refused(
        &["run", "--set", "step1.q=nan"],
        &["step1.q", "NaN", "finite"],
    );
    refused(&["run", "--controller", "magic"], &["magic", "proposed"]);
    let f = scenario_file(&d, |t| t.replace("[plant]", "[plant]\ncolour = \"red\""));
    refused(&["run", "--scenario", &f], &["colour"]);
    // An instruction set the environment names but cannot have: refused before any run.
    let out = bin()
        .env("SAFE_LIRL_ISA", "sse9")
        .args(["run", "--quiet", "--out"])
        .arg(d.join("isa"))
        .output()
        .expect("run the binary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("SAFE_LIRL_ISA") && err.contains("sse9"),
        "{err}"
    );
    assert!(!d.join("isa").exists(), "nothing written");
}

/// `render` writes the frames and the seven figures (lavapipe, no display).
#[test]
fn render_writes_frames_and_the_paper_figures() {
    let d = tmp("render");
    succeeds(
        &[
            "render",
            "--quiet",
            "--set",
            "duration=2.0",
            "--size",
            "320x240",
            "--frames",
            "3",
        ],
        &d,
    );
    for i in 0..3 {
        let png = std::fs::read(d.join("frames").join(format!("frame_{i:05}.png"))).unwrap();
        let (w, h, _) = safe_lirl::render::decode_png(&png).unwrap();
        assert_eq!((w, h), (320, 240));
    }
    for stem in [
        "fig3a-path",
        "fig3b-tracking-errors",
        "fig4a-velocity-errors",
        "fig4b-torques",
        "fig5a-iae",
        "fig5b-cumulative-cost",
        "fig6-weight-norms",
    ] {
        assert!(
            d.join("figures").join(format!("{stem}.png")).exists(),
            "{stem}"
        );
    }
    refused(&["render", "--size", "huge"], &["--size", "huge"]);
}

/// Without a display the window does not open: one line that points to `run` and `render`,
/// exit 4, no panic (the default command is the window).
#[test]
fn the_window_without_a_display_says_what_to_use_instead() {
    for args in [&[][..], &["gui", "--play"][..]] {
        let out = bin()
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{args:?}: {err}");
        let lines: Vec<&str> = err
            .lines()
            .filter(|l| l.starts_with("safe-lirl:"))
            .collect();
        assert_eq!(lines.len(), 1, "{err}");
        assert!(lines[0].contains("safe-lirl run") && lines[0].contains("safe-lirl render"));
        assert!(!err.contains("panicked"), "{err}");
    }
    refused(&["gui", "--controller", "magic"], &["magic", "proposed"]);
    refused(&["gui", "--set", "step1.q=nan"], &["step1.q", "NaN"]);
}
