//! The two-link arm through the same method (issue 23): `assets/scenarios/arm.toml` loads and
//! its plant section validates in one-line errors; `proposed` keeps both tubes from the default
//! start and from random admissible starts, learning bounded or not; `no-barrier` with
//! unbounded learning leaves a tube; the trace's tip reference is the path.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use safe_lirl_core::config::{ControllerKind, Scenario};
use safe_lirl_core::reference::{TaskSchedule, eval};
use safe_lirl_core::safety::start::random_admissible_pose;
use safe_lirl_core::{Simulation, Status};

const ARM_TOML: &str = include_str!("../../../assets/scenarios/arm.toml");
const PAPER_TOML: &str = include_str!("../../../assets/scenarios/paper.toml");

fn arm(sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_toml_str(ARM_TOML, &sets).expect("arm.toml is valid")
}

/// The run of `kind` on `s` to its end: (violations, max ‖ζ1‖/κ1, max ‖ζ2‖/κ2, status).
fn run(s: &Scenario, kind: ControllerKind) -> (usize, f64, f64, Status) {
    let mut sim = Simulation::new(s, kind);
    sim.set_recording(false);
    sim.run();
    let m = &sim.metrics.whole.totals;
    (
        m.violations,
        m.max_tube_ratio_1,
        m.max_tube_ratio_2,
        sim.status.clone(),
    )
}

#[test]
fn proposed_keeps_both_tubes_from_the_default_start() {
    for bounded in ["true", "false"] {
        let s = arm(&[&format!("bounds.enabled={bounded}")]);
        let (violations, r1, r2, status) = run(&s, ControllerKind::Proposed);
        assert_eq!(status, Status::Finished, "bounds {bounded}");
        assert_eq!(violations, 0, "bounds {bounded}: ratios {r1}, {r2}");
        assert!(r1 < 1.0 && r2 < 1.0);
    }
}

/// A small fixed set of random admissible starts (the 100 of the documented sweep are in
/// the report of issue 23: `sweep --scenario assets/scenarios/arm.toml --random-starts 100`).
#[test]
fn proposed_keeps_both_tubes_from_random_admissible_starts() {
    let base = arm(&[]);
    for seed in 0..4 {
        let mut s = base.clone();
        s.initial_pose =
            random_admissible_pose(&base, 0.9, &mut ChaCha8Rng::seed_from_u64(seed + 1));
        s.check().expect("the start is admissible");
        let (violations, r1, r2, status) = run(&s, ControllerKind::Proposed);
        assert_eq!(status, Status::Finished, "start {:?}", s.initial_pose);
        assert_eq!(
            violations, 0,
            "start {:?}: ratios {r1}, {r2}",
            s.initial_pose
        );
    }
}

/// Without the barrier and with learning unbounded the joint error leaves its tube.
#[test]
fn no_barrier_with_unbounded_learning_leaves_a_tube() {
    let s = arm(&["bounds.enabled=false"]);
    let (violations, r1, r2, _) = run(&s, ControllerKind::NoBarrier);
    assert!(violations > 0, "ratios {r1}, {r2}");
    assert!(r1.max(r2) > 1.0);
}

/// Every controller runs on the arm to its end (lit, the ablations, nominal, and irl-pi and
/// gain-search untrained: the nominal law).
#[test]
fn every_compared_controller_runs_on_the_arm() {
    let s = arm(&["duration=5"]);
    for kind in ControllerKind::SELECTABLE {
        let (_, _, _, status) = run(&s, kind);
        assert_eq!(status, Status::Finished, "{kind}");
    }
}

/// The trace's tip and tip reference: the reference is the path (inverse then forward
/// kinematics) to 1e-9 m; the tip follows it.
#[test]
fn the_trace_records_the_tip_and_its_path() {
    let s = arm(&["duration=3"]);
    let mut sim = Simulation::new(&s, ControllerKind::Proposed);
    sim.run();
    let schedule = TaskSchedule::of(&s);
    for row in &sim.trace.samples {
        let p = eval(&s.tasks[0].reference, row.t).p;
        assert!(
            (row.x_ref - p.x).hypot(row.y_ref - p.y) < 1e-9,
            "t = {}",
            row.t
        );
        assert!((schedule.path(row.t).p - p).norm() < 1e-12);
    }
    let last = sim.trace.samples.last().expect("samples");
    assert!(
        (last.x - last.x_ref).hypot(last.y - last.y_ref) < 0.05,
        "{last:?}"
    );
}

/// The plant section and its error model validate in one line naming field and value.
#[test]
fn bad_plant_sections_are_refused_in_one_line() {
    let cases: &[(&str, &[&str])] = &[
        ("plant.arm.lengths=[0, 0.8]", &["plant.arm.lengths[0]", "0"]),
        ("plant.arm.masses=[2, -1]", &["plant.arm.masses[1]", "-1"]),
        ("plant.arm.gravity=-9.81", &["plant.arm.gravity", "-9.81"]),
        ("plant.arm.payload=nan", &["plant.arm.payload", "NaN"]),
        ("plant.arm.elbow=0.5", &["plant.arm.elbow", "0.5"]),
        (
            "plant.arm.mass_distribution=\"cloud\"",
            &["mass_distribution", "cloud"],
        ),
        ("plant.mass=10", &["plant.mass", "10", "kind = \"arm\""]),
        (
            "method.error_model=\"robot_frame\"",
            &["method.error_model", "robot_frame", "joint"],
        ),
        ("tasks.1.plant.mass=3", &["tasks[1].plant.mass", "3"]),
        (
            "tasks.1.plant.payload=-1",
            &["tasks[1].plant.payload", "-1"],
        ),
        ("plant.kind=\"crane\"", &["plant.kind", "crane"]),
    ];
    for (set, needles) in cases {
        let e = Scenario::from_toml_str(ARM_TOML, &[set.to_string()])
            .map(|_| ())
            .expect_err(set)
            .to_string();
        assert!(!e.contains('\n'), "{set}: {e}");
        for n in *needles {
            assert!(e.contains(n), "{set}: `{n}` not in {e}");
        }
    }
    // The robot's side: no joint model, no arm table, no payload.
    for (set, needles) in [
        (
            "method.error_model=\"joint\"",
            &["method.error_model", "joint"][..],
        ),
        ("plant.kind=\"arm\"", &["plant.kind", "[plant.arm]"]),
    ] {
        let e = Scenario::from_toml_str(PAPER_TOML, &[set.to_string()])
            .map(|_| ())
            .expect_err(set)
            .to_string();
        assert!(!e.contains('\n'), "{set}: {e}");
        for n in needles {
            assert!(e.contains(n), "{set}: `{n}` not in {e}");
        }
    }
}

/// A start outside the tube is refused as for the robot.
#[test]
fn a_start_outside_the_tube_is_refused() {
    let e = Scenario::from_toml_str(ARM_TOML, &["initial_pose=[0.8, 1.1, 0.0]".into()])
        .map(|_| ())
        .expect_err("outside")
        .to_string();
    assert!(
        e.contains("initial_pose") && e.contains("outside the tube"),
        "{e}"
    );
}
