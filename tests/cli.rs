//! The command line as a user meets it: outputs, bad input refused with one-line errors naming
//! field and value (exit 2, no panic), reproducible digests.

use crate::common::fixtures::{QUICK_TRAINING, bin, refused, succeeds, tmp};

fn scenario_file(dir: &std::path::Path, edit: impl Fn(String) -> String) -> String {
    let text = edit(safe_lirl::scenario::PAPER_TOML.to_string());
    let p = dir.join("s.toml");
    std::fs::write(&p, text).expect("write the scenario");
    p.to_string_lossy().into_owned()
}

#[test]
fn run_writes_trace_and_summary_with_the_documented_columns() {
    let d = tmp("cli", "run");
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
    let d = tmp("cli", "compare");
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
        let d = tmp("cli", dir);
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
/// `src/core/src/scenario/tests.rs`).
#[test]
fn bad_input_is_refused_with_field_and_value() {
    let d = tmp("cli", "bad");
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
    let d = tmp("cli", "render");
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
    refused(&["gui", "--size", "huge"], &["--size", "huge"]);
    refused(
        &["gui", "--size", "9000x720"],
        &["--size", "9000x720", "16..8192"],
    );
    refused(&["gui", "--set", "step1.q=nan"], &["step1.q", "NaN"]);
}

/// `run --policy`: a bad file is refused in one line before `--out` is made; a good one
/// runs, its file and the scenario it was trained on recorded in summary.json; a policy of
/// another scenario runs with a one-line warning.
#[test]
fn run_policy_checks_the_file_first_and_records_which_policy_ran() {
    let d = tmp("cli", "policy");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let eye6 =
        "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]";
    let cases = [
        (
            write("notpd.json", r#"{"p1": [[1,0,0],[0,-1,0],[0,0,1]]}"#),
            "not positive definite",
        ),
        (
            write("zero.json", r#"{"p1": [[0,0,0],[0,0,0],[0,0,0]]}"#),
            "not positive definite",
        ),
        (
            write("asym.json", r#"{"p1": [[1,0.5,0],[0,1,0],[0,0,1]]}"#),
            "not symmetric",
        ),
        (
            write(
                "unknown.json",
                r#"{"p1": [[1,0,0],[0,1,0],[0,0,1]], "bogus": 1}"#,
            ),
            "unknown field `bogus`",
        ),
        (
            write(
                "task99.json",
                &format!(
                    r#"{{"anchors": [{{"task": 99, "normal": {eye6}, "weights": [0,0,0,0,0,0]}}]}}"#
                ),
            ),
            "anchor of task 99",
        ),
        ("/dev/zero".to_string(), "1 MiB"),
    ];
    let out = d.join("out");
    for (file, needle) in &cases {
        refused(
            &["run", "--policy", file, "--out", out.to_str().unwrap()],
            &["--policy", needle],
        );
        assert!(
            !out.exists(),
            "{file}: --out made before the policy was checked"
        );
    }

    // A trained policy: policy.json records its scenario; run under another seed it matches.
    let trained = d.join("trained");
    let mut args = vec!["train", "--quiet", "--no-figure", "--iterations", "1"];
    args.extend(QUICK_TRAINING);
    succeeds(&args, &trained);
    let policy = std::fs::read_to_string(trained.join("policy.json")).unwrap();
    assert!(
        policy.contains("\"scenario\"") && policy.contains("\"digest\""),
        "{policy}"
    );
    let policy_path = trained.join("policy.json");
    let policy_path = policy_path.to_str().unwrap();
    let run = |extra: &[&str], dir: &std::path::Path| {
        bin()
            .args([
                "run",
                "--quiet",
                "--policy",
                policy_path,
                "--set",
                "duration=0.5",
            ])
            .args(extra)
            .arg("--out")
            .arg(dir)
            .output()
            .unwrap()
    };
    let same = d.join("same");
    let o = run(&["--seed", "9"], &same);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(same.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["policy"]["file"], policy_path);
    assert_eq!(summary["policy"]["trained_on"]["name"], "paper");
    assert_eq!(summary["policy"]["same_scenario"], true);
    // Another scenario: run, with one warning line naming both.
    let other = d.join("other");
    let o = run(&["--scenario", "forgetting"], &other);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("warning") && err.contains("`paper`") && err.contains("`forgetting`"),
        "{err}"
    );
    let summary = std::fs::read_to_string(other.join("summary.json")).unwrap();
    assert!(summary.contains("\"same_scenario\": false"), "{summary}");
}

/// `train`: starts outside the tube, a stride between steps, a task twice in a row and a
/// negative count are refused in one line before anything is written; `--help` offers only
/// the controllers it takes.
#[test]
fn train_refuses_bad_starts_strides_and_counts_before_any_work() {
    let d = tmp("cli", "train-bad");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    for (set, needles) in [
        (
            "training.eval_starts=[[5,5,0]]",
            &["`training.eval_starts[0]`", "outside the tube"][..],
        ),
        (
            "training.start_offset=[0.05,5.0]",
            &["`training.start_offset`", "outside the tube"],
        ),
        (
            "training.stride=0.0015",
            &["`training.stride`", "whole number of steps"],
        ),
        (
            "training.tasks=[0,0]",
            &["`training.tasks`", "twice in a row"],
        ),
    ] {
        refused(
            &["train", "--no-figure", "--set", set, "--out", out],
            needles,
        );
    }
    refused(
        &["train", "--iterations", "-1", "--out", out],
        &["--iterations `-1`", "1 to 1000"],
    );
    refused(
        &[
            "train",
            "--iterations",
            "1000",
            "--set",
            "training.episodes=1000",
            "--out",
            out,
        ],
        &["--iterations `1000`", "at most 1000000000"],
    );
    refused(
        &["train", "--controller", "lit", "--out", out],
        &["--controller `lit`", "irl-pi"],
    );
    assert!(!std::path::Path::new(out).exists(), "nothing written");
    let help = bin().args(["train", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    let values = help
        .split("[possible values:")
        .nth(1)
        .and_then(|v| v.split(']').next())
        .expect("the controller's possible values");
    assert!(
        values.contains("irl-pi") && values.contains("nominal"),
        "{values}"
    );
    assert!(!values.contains("lit"), "{values}");
}

/// Negative values given as their own word are one line naming the option, as a flag value
/// (not a usage error about an unknown argument).
#[test]
fn negative_values_name_their_option() {
    for (args, needle) in [
        (&["run", "--seed", "-3"][..], "--seed `-3`"),
        (&["render", "--frames", "-1"], "--frames `-1`"),
        (&["render", "--fps", "-5"], "--fps `-5`"),
        (&["render", "--dpi", "-96"], "--dpi `-96`"),
        (&["gui", "--speed", "-1"], "--speed `-1`"),
        (&["gui", "--start-at", "-1"], "--start-at `-1`"),
        (&["gui", "--exit-after", "-1"], "--exit-after `-1`"),
        (&["render", "--size", "-1x2"], "--size `-1x2`"),
        (&["gui", "--size", "-1x2"], "--size `-1x2`"),
        (
            &["render", "--figure-size", "-6x4in"],
            "--figure-size `-6x4in`",
        ),
        (&["run", "--set", "-x"], "--set"),
        (&["sweep", "--shard", "-1/2"], "--shard `-1/2`"),
        (&["sweep", "--vary", "-1"], "--vary `-1`"),
        (&["sweep", "--controllers", "-x"], "--controllers `-x`"),
        (&["sweep", "--seeds", "-3..5"], "--seeds `-3..5`"),
    ] {
        refused(args, &[needle]);
    }
}
