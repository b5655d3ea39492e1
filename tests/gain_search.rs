//! `train --controller gain-search` and cost-consistent `irl-pi` from the command line
//! (assets/docs/TRAINING.md, METHOD.md 1.11, 1.13): outputs, `run --policy`, `--optimum`, and
//! γ = 0 taken or refused per controller with one-line errors (exit 2).

use crate::common::fixtures::{QUICK_TRAINING, refused, succeeds, tmp};

/// `train --controller gain-search`: its learning.csv has a row per generation with the
/// incumbent's gains, policy.json holds `gains`, `run --policy` runs it as gain-search (and
/// refuses `--controller irl-pi` with it), and `--optimum` takes it while refusing an irl-pi
/// policy. γ = 0 is taken by irl-pi and refused for proposed in one line, by `train` and `run`.
#[test]
fn gain_search_trains_runs_and_measures_irl_pi_and_gamma_zero_is_per_controller() {
    let d = tmp("gs", "gain-search");
    let gs = d.join("gs");
    let quick = [
        "--set",
        "training.eval_length=0.5",
        "--set",
        "training.search_starts=1",
    ];
    let mut args = vec![
        "train",
        "--quiet",
        "--no-figure",
        "--controller",
        "gain-search",
        "--iterations",
        "3",
    ];
    args.extend(quick);
    succeeds(&args, &gs);
    let csv = std::fs::read_to_string(gs.join("learning.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "eval_cost_discounted",
        "k11",
        "k_velocity",
        "train_cost",
        "touched_tube",
    ] {
        assert!(header.split(',').any(|h| h == col), "{col} not in {header}");
    }
    assert_eq!(
        csv.lines().count(),
        1 + 4,
        "a row per generation and the start"
    );
    let policy = std::fs::read_to_string(gs.join("policy.json")).unwrap();
    assert!(
        policy.contains("\"gains\"") && policy.contains("\"k_velocity\""),
        "{policy}"
    );
    let policy_path = gs.join("policy.json");
    let policy_path = policy_path.to_str().unwrap();
    let ran = d.join("ran");
    succeeds(
        &[
            "run",
            "--quiet",
            "--policy",
            policy_path,
            "--set",
            "duration=0.5",
        ],
        &ran,
    );
    let summary = std::fs::read_to_string(ran.join("summary.json")).unwrap();
    assert!(summary.contains("\"gain-search\""), "{summary}");
    let no = d.join("no");
    refused(
        &[
            "run",
            "--policy",
            policy_path,
            "--controller",
            "irl-pi",
            "--out",
            no.to_str().unwrap(),
        ],
        &["--controller irl-pi", "runs gain-search"],
    );
    // irl-pi, undiscounted and with the option, measured against the gain-search law.
    let ip = d.join("ip");
    let mut args = vec![
        "train",
        "--quiet",
        "--no-figure",
        "--iterations",
        "1",
        "--optimum",
        policy_path,
        "--set",
        "step1.gamma=0",
        "--set",
        "step2.gamma=0",
        "--set",
        "training.safety_in_improvement=true",
    ];
    args.extend(QUICK_TRAINING);
    succeeds(&args, &ip);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ip.join("summary.json")).unwrap()).unwrap();
    assert!(summary["final_relative_to_optimum"].is_f64(), "{summary}");
    assert!(summary["final_k_distance_to_optimum"].is_f64(), "{summary}");
    let ip_policy = std::fs::read_to_string(ip.join("policy.json")).unwrap();
    assert!(
        ip_policy.contains("\"safety_in_improvement\": true"),
        "{ip_policy}"
    );
    let ip_policy = ip.join("policy.json");
    refused(
        &[
            "train",
            "--optimum",
            ip_policy.to_str().unwrap(),
            "--out",
            no.to_str().unwrap(),
        ],
        &["--optimum", "not a gain-search policy"],
    );
    for cmd in ["train", "run"] {
        refused(
            &[
                cmd,
                "--controller",
                "proposed",
                "--set",
                "step1.gamma=0",
                "--out",
                no.to_str().unwrap(),
            ],
            &["step1.gamma", "= 0", "greater than 0 for proposed"],
        );
    }
    assert!(!no.exists(), "--out made before the refusal");
}
