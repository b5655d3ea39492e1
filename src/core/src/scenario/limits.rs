//! In-process tests of the resource bounds and the exact contracts of loading (issue classes:
//! sizes with no bound, silent changes, TOML reasons, oversized files). Each case is refused
//! in one line naming its field, before anything is allocated.

use super::*;

fn refused(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match Scenario::from_toml_str(PAPER_TOML, &sets) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

fn one_line_with(e: &str, needles: &[&str]) {
    assert!(!e.contains('\n'), "not one line: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}

#[test]
fn sizes_past_their_bound_are_refused_naming_field_value_and_limit() {
    let cases: &[(&str, &[&str])] = &[
        (
            "dt=1e-12",
            &["`dt`", "50000000000000 steps", "at most 1000000000"],
        ),
        (
            "critic.neurons=100000000",
            &["`critic.neurons`", "100000000", "at most 1000000"],
        ),
        ("actor.neurons=18446744073709551615", &["`actor.neurons`"]),
        (
            "identifier.neurons=1000000",
            &["`identifier.neurons`", "at most 1000000"],
        ),
        ("method.window=1e6", &["`method.window`", "at most 100000"]),
        // 65536³ wraps to 0 in a plain usize power: it must be refused, not run with no RBFs.
        (
            "lit.step1.points_per_axis=65536",
            &["`lit.step1.points_per_axis`", "281474976710656"],
        ),
        (
            "lit.step2.points_per_axis=10000000",
            &["`lit.step2.points_per_axis`", "at most 100000"],
        ),
        ("record_every=1", &[]),
        (
            "training.episodes=1000000000",
            &["`training.episodes`", "at most 1000000000"],
        ),
    ];
    for (set, needles) in cases {
        if needles.is_empty() {
            // record_every = 1 at the default duration is well inside the bound.
            let sets = vec![set.to_string()];
            assert!(Scenario::from_toml_str(PAPER_TOML, &sets).is_ok(), "{set}");
            continue;
        }
        one_line_with(&refused(&[set]), needles);
    }
    // Trace rows: 1e9 steps recorded at every step.
    one_line_with(
        &refused(&[
            "dt=0.0001",
            "method.window=0.05",
            "duration=100000",
            "schedule.segments.2.end=100000",
            "record_every=1",
        ]),
        &[
            "`record_every`",
            "1000000000 trace rows",
            "at most 10000000",
        ],
    );
    // The general SVD path is bounded tighter (a dense N × N SVD every step).
    one_line_with(
        &refused(&["svd.path=\"general\"", "critic.neurons=5000"]),
        &["`critic.neurons`", "at most 2000"],
    );
}

#[test]
fn the_builtins_need_a_small_share_of_every_bound() {
    for (name, text) in BUILTINS {
        let s = Scenario::from_toml_str(text, &[]).expect(name);
        let n = Needs::of(&s);
        assert!(
            n.steps.is_some_and(|x| x * 1000 <= MAX_STEPS),
            "{name}: {n:?}"
        );
        assert!(
            n.window_steps.is_some_and(|x| x * 100 <= MAX_WINDOW_STEPS),
            "{name}"
        );
        assert!(
            n.trace_rows.is_some_and(|x| x * 1000 <= MAX_TRACE_ROWS),
            "{name}"
        );
        assert!(
            n.net_params
                .iter()
                .all(|p| p.is_some_and(|x| x * 100 <= MAX_NET_PARAMS))
        );
        assert!(n.rbf.iter().all(|p| p.is_some_and(|x| x * 100 <= MAX_RBF)));
    }
}

#[test]
fn a_duration_that_is_not_a_whole_number_of_steps_is_refused_not_rounded() {
    one_line_with(
        &refused(&["duration=49.9995"]),
        &["`duration`", "49.9995", "whole number of steps", "49999.5"],
    );
    one_line_with(
        &refused(&["duration=50.0001", "schedule.segments.2.end=50.0001"]),
        &["`duration`", "50000.1"],
    );
    // Whole numbers of steps pass, however the division rounds.
    for (dt, duration) in [("0.001", "50.0"), ("0.0001", "50.0"), ("0.0005", "50.0")] {
        let sets = vec![format!("dt={dt}"), format!("duration={duration}")];
        let s = Scenario::from_toml_str(PAPER_TOML, &sets).expect(dt);
        assert_eq!(s.steps() as f64, (50.0 / s.dt).round());
    }
}

#[test]
fn a_set_value_with_a_line_break_is_refused_not_cut() {
    for set in ["seed=5\nname=\"x\"", "seed=5\r\n", "na\nme=x"] {
        let e = refused(&[set]);
        one_line_with(&e, &["one line"]);
    }
    one_line_with(&refused(&["seed=5\nname=\"x\""]), &["`seed`"]);
}

#[test]
fn malformed_toml_keeps_its_reason_on_one_line() {
    let dup = format!("seed = 2\n{PAPER_TOML}");
    let e = Scenario::from_toml_str(&dup, &[]).unwrap_err().to_string();
    one_line_with(&e, &["malformed TOML", "line", "column", "duplicate key"]);
    let big = PAPER_TOML.replacen("seed = 1", "seed = 99999999999999999999", 1);
    let e = Scenario::from_toml_str(&big, &[]).unwrap_err().to_string();
    one_line_with(&e, &["malformed TOML", "line 6", "integer"]);
    let e = Scenario::from_toml_str("a = [1, 2", &[])
        .unwrap_err()
        .to_string();
    one_line_with(&e, &["malformed TOML", "line 1"]);
}

#[test]
fn a_scenario_file_past_1_mib_is_refused_before_it_is_read_whole() {
    let dir = std::env::temp_dir().join(format!("safe-lirl-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("big.toml");
    let mut text = PAPER_TOML.to_string();
    while text.len() as u64 <= MAX_SCENARIO_BYTES {
        text.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&path, &text).expect("write");
    let e = Scenario::from_file(&path, &[]).unwrap_err().to_string();
    one_line_with(&e, &["big.toml", "1 MiB"]);
    // A device that never ends.
    if std::path::Path::new("/dev/zero").exists() {
        let e = Scenario::from_file(std::path::Path::new("/dev/zero"), &[])
            .unwrap_err()
            .to_string();
        one_line_with(&e, &["/dev/zero", "1 MiB"]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn training_strides_and_tasks_are_refused_not_rounded_or_merged() {
    one_line_with(
        &refused(&["training.stride=0.0015"]),
        &[
            "`training.stride`",
            "0.0015",
            "whole number of steps",
            "1.5",
        ],
    );
    assert!(Scenario::from_toml_str(PAPER_TOML, &["training.stride=0.002".into()]).is_ok());
    one_line_with(
        &refused(&["training.tasks=[0,0]"]),
        &["`training.tasks`", "[0, 0]", "twice in a row"],
    );
    // A return to an earlier task is lifelong learning, not a repeat.
    assert!(Scenario::from_toml_str(PAPER_TOML, &["training.tasks=[0,1,0]".into()]).is_ok());
}

#[test]
fn a_whole_training_past_its_bound_is_refused_before_it_runs() {
    use crate::training::check_budget;
    let sets = vec!["training.episodes=1000".to_string()];
    let s = Scenario::from_toml_str(PAPER_TOML, &sets).expect("one iteration is in bounds");
    // 1000 episodes of 4 s and 2 evaluations of 4 s at dt = 1 ms: 1.2e7 steps an iteration.
    let e = check_budget(&s, 1000).unwrap_err().to_string();
    one_line_with(
        &e,
        &[
            "--iterations `1000`",
            "12000000 steps",
            "12000000000 training steps",
            "at most 1000000000",
        ],
    );
    assert!(check_budget(&s, 5).is_ok());
    assert!(check_budget(&Scenario::paper(), 1000).is_ok());
}

#[test]
fn training_starts_outside_the_tube_are_refused_like_the_initial_pose() {
    use crate::training::check_starts;
    let with = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s = Scenario::from_toml_str(PAPER_TOML, &sets).expect("a valid scenario");
        check_starts(&s).map_err(|e| e.to_string())
    };
    let e = with(&["training.eval_starts=[[0.1,0,0],[5,5,0]]"]).unwrap_err();
    one_line_with(
        &e,
        &[
            "`training.eval_starts[1]`",
            "[5.0, 5.0, 0.0]",
            "outside the tube",
            "κ1(0)",
        ],
    );
    let e = with(&["training.start_offset=[0.05,5.0]"]).unwrap_err();
    one_line_with(&e, &["`training.start_offset`", "5", "outside the tube"]);
    let e = with(&["training.start_heading=3.0"]).unwrap_err();
    one_line_with(&e, &["`training.start_offset`", "heading offset"]);
    // The second task of a lifelong run is checked at its own reference.
    assert!(with(&["training.tasks=[0,1]"]).is_ok());
    // The arm does not train (irl-pi and gain-search run it untrained): its `[training]` is the
    // robot's defaults, whose starts are metres and radians of a pose.
    for (name, text) in BUILTINS.iter().filter(|(name, _)| *name != "arm") {
        let s = Scenario::from_toml_str(text, &[]).expect(name);
        assert!(check_starts(&s).is_ok(), "{name}");
    }
}

#[test]
fn a_policy_must_be_symmetric_positive_definite_known_and_of_the_scenarios_tasks() {
    use crate::controller::irl_pi::Policy;
    let s = Scenario::paper();
    let anchor = |task: usize| {
        let normal: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..6).map(|j| f64::from(u8::from(i == j))).collect())
            .collect();
        format!(
            r#"{{"task": {task}, "normal": {}, "weights": [0,0,0,0,0,0]}}"#,
            serde_json::to_string(&normal).expect("json")
        )
    };
    let good = r#"{"p1": [[2,0.1,0],[0.1,1,0],[0,0,1]]}"#;
    let p: Policy = serde_json::from_str(good).expect("parses");
    assert!(p.check_for(&s).is_ok());
    for (text, needle) in [
        (
            r#"{"p1": [[1,0,0],[0,-1,0],[0,0,1]]}"#.to_string(),
            "not positive definite",
        ),
        (
            r#"{"p1": [[0,0,0],[0,0,0],[0,0,0]]}"#.to_string(),
            "not positive definite",
        ),
        (
            r#"{"p1": [[1,0.5,0],[0,1,0],[0,0,1]]}"#.to_string(),
            "not symmetric",
        ),
        (
            format!(
                r#"{{"p1": [[1,0,0],[0,1,0],[0,0,1]], "anchors": [{}]}}"#,
                anchor(99)
            ),
            "anchor of task 99",
        ),
    ] {
        let p: Policy = serde_json::from_str(&text).expect("parses");
        let e = p.check_for(&s).unwrap_err();
        one_line_with(&e, &[needle]);
    }
    let e = serde_json::from_str::<Policy>(r#"{"p1": [[1,0,0],[0,1,0],[0,0,1]], "bogus": 1}"#)
        .unwrap_err()
        .to_string();
    one_line_with(&e, &["unknown field `bogus`"]);
    let p: Policy = serde_json::from_str(&format!(r#"{{"anchors": [{}]}}"#, anchor(1))).unwrap();
    assert!(p.check_for(&s).is_ok(), "paper has tasks 0 and 1");
}
