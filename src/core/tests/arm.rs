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
        (
            "tasks.1.reference.radius=1.0",
            &["tasks[1].reference", "circle", "out of the arm's reach"],
        ),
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

/// `irl-pi` trains on the joint errors (2 × 2 P1 over ζ1 = q − q_r, B = I; `arm.toml`'s
/// `[training]`, 3 iterations of 8 episodes of 4 s, about 0.5 s): every fit is taken, each P1 is
/// within 15 % of the step-1 LQR's, P = p·I with p = r(√(γ²/4 + q/r) − γ/2), and no training or
/// evaluation run leaves a tube. Without the warm-up (`training.warmup = 0`) the first fit reads
/// the identifier's gravity transient and lands more than 20 % off.
#[test]
fn irl_pi_trains_on_the_arm_near_the_joint_lqr() {
    use safe_lirl_core::training;
    let distances = |s: &Scenario| {
        let r = training::train(s, ControllerKind::IrlPi, 3, &mut |_, _| {}).expect("trains");
        let d: Vec<f64> = r.records[1..]
            .iter()
            .map(|x| x.p_distance_to_lqr.unwrap_or(f64::INFINITY))
            .collect();
        (r, d)
    };
    let s = arm(&[]);
    let (r, d) = distances(&s);
    let sum = r.summary(&s);
    assert_eq!(sum.rejected_fits, 0, "{:?}", r.records);
    assert_eq!(sum.violations, 0);
    // The LQR of ζ1' = u: diagonal, the closed form, padded to the robot's 3 × 3.
    let (q, rr, g) = (s.step1.q, s.step1.r, s.step1.gamma);
    let p = rr * ((g * g / 4.0 + q / rr).sqrt() - g / 2.0);
    for (i, row) in r.references[0].lqr_p.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            let want = if i == j && i < 2 { p } else { 0.0 };
            assert!(
                (x - want).abs() < 1e-9,
                "P_LQR[{i}][{j}] = {x}, want {want}"
            );
        }
    }
    assert!(
        d.iter().all(|x| *x < 0.15),
        "‖P − P_LQR‖/‖P_LQR‖ per iteration: {d:?}"
    );
    let policy = r.policy().expect("a policy");
    assert_eq!(policy.p1_dimension(), Some(2));
    policy.check_for(&s).expect("a usable policy for the arm");
    let (_, cold) = distances(&arm(&["training.warmup=0"]));
    assert!(cold[0] > 0.2, "without the warm-up: {cold:?}");
}

/// `gain-search` searches the joint law's gains (K 2 × 2 and k_velocity, 5 numbers) from the
/// nominal k·I: it finds a law cheaper on its own objective (the training starts' cost), never
/// keeps one that touched a tube, and K's unused third column stays 0.
#[test]
fn gain_search_trains_on_the_arm_and_lowers_its_own_objective() {
    use safe_lirl_core::training;
    let s = arm(&["training.search_starts=3"]);
    let r = training::train(&s, ControllerKind::GainSearch, 12, &mut |_, _| {}).expect("trains");
    let gens: Vec<_> = r.records[1..]
        .iter()
        .map(|x| x.search.expect("a generation"))
        .collect();
    let first = gens.first().expect("generations").train_cost;
    let last = gens.last().expect("generations");
    assert!(
        gens.windows(2).all(|w| w[1].train_cost <= w[0].train_cost),
        "the incumbent's cost never rises"
    );
    // The incumbent changes only to a strictly cheaper candidate: a moved law is a lower cost.
    let k = s.nominal.k_look_ahead;
    let start = [[k, 0.0, 0.0], [0.0, k, 0.0]];
    let g = r.gains().expect("a gain-search law");
    assert_ne!(
        g.k, start,
        "no candidate beat the start law (last cost {})",
        last.train_cost
    );
    assert!(r.records.iter().any(|x| x.accepted == Some(true)));
    assert!(last.train_cost <= first && last.train_cost.is_finite());
    assert!(g.k.iter().all(|row| row[2] == 0.0), "{:?}", g.k);
    assert_eq!(r.summary(&s).violations, 0);
    assert!(r.records.iter().all(|x| x.eval.violations == 0));
}

/// The landscape maps the robot's nominal family; on the arm it is refused in one line.
#[test]
fn the_landscape_is_refused_on_the_arm_in_one_line() {
    use safe_lirl_core::training::landscape::LandscapeGrid;
    let e = LandscapeGrid::default()
        .check(&arm(&[]))
        .expect_err("no landscape for the joint model")
        .to_string();
    assert!(
        !e.contains('\n') && e.contains("--landscape") && e.contains("joint"),
        "{e}"
    );
}

/// Task 2 as a figure eight (SCENARIOS.md, "The arm"): a lemniscate of the tip
/// (`kind = "lemniscate"`) is inside the arm's reach with a margin over a whole period, its joint
/// reference (inverse kinematics) is C² (q_r', q_r'' and q_r''' match central differences), and
/// `proposed` runs `arm.toml`'s schedule with it as task 2 (with the payload) inside both tubes.
#[test]
fn a_lemniscate_task_is_reachable_c2_and_tracked_inside_the_tubes() {
    use safe_lirl_core::reference::{ArmKinematics, eval};
    let s = arm(&[LEMNISCATE_TASK_2]);
    let kin = ArmKinematics::of(s.plant.arm.as_ref().expect("an arm"));
    let reference = &s.tasks[1].reference;
    let period = 2.0 * std::f64::consts::PI / 0.4;
    let h = 1e-5;
    for i in 0..=400 {
        let t = 20.0 + period * f64::from(i) / 400.0;
        let p = eval(reference, t);
        let margin = kin.reach_margin(&p.p);
        assert!(margin > 0.3, "t = {t}: margin {margin}");
        let q = kin.joint_jet(&p);
        assert!((kin.tip(&q.p) - p.p).norm() < 1e-12, "t = {t}");
        let (a, b) = (
            kin.joint_jet(&eval(reference, t - h)),
            kin.joint_jet(&eval(reference, t + h)),
        );
        assert!(
            ((b.p - a.p) / (2.0 * h) - q.dp).norm() < 1e-6,
            "q' at t = {t}"
        );
        assert!(
            ((b.dp - a.dp) / (2.0 * h) - q.ddp).norm() < 1e-6,
            "q'' at t = {t}"
        );
        assert!(
            ((b.ddp - a.ddp) / (2.0 * h) - q.dddp).norm() < 1e-5,
            "q''' at t = {t}"
        );
    }
    let (violations, r1, r2, status) = run(&s, ControllerKind::Proposed);
    assert_eq!(status, Status::Finished);
    assert_eq!(violations, 0, "ratios {r1}, {r2}");
}

/// The `--set` of SCENARIOS.md that makes task 2 a figure eight of the tip.
const LEMNISCATE_TASK_2: &str = "tasks.1.reference={ kind = \"lemniscate\", center = [1.0, 0.6], amplitude = 0.35, angular_rate = 0.4, phase = 0.0 }";
