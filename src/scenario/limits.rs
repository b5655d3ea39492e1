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
