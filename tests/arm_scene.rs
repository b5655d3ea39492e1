//! The two-link arm drawn (issue 23): golden frames of the arm scenario with the tip inside its
//! allowed region and lagging near its edge, the region checked in pixels against the forward
//! kinematics (the core's `ArmKinematics`, independently of the adapter's sampling), the tip's
//! pixel at FK of the trace's q, and the window opening the arm scenario from the picker and
//! drawing it (the tip grabbed, a push of the tip shoving the joints).
//!
//! Run: `cargo test --release --test integration arm_scene::` (lavapipe is enough). Regenerate the goldens
//! after looking at them: `UPDATE_SNAPSHOTS=1 cargo test --release --test integration arm_scene::`.

use crate::common::gpu::gpu;

use glam::Vec2;
use nalgebra::Vector2;
use safe_lirl::render::from_trace::{RunScene, nearest_index};
use safe_lirl::render::{FrameRenderer, Scene, SceneLayout, Style, margin_colour};
use safe_lirl::scenario::{ControllerKind, Scenario};
use safe_lirl::sim::Simulation;
use safe_lirl::sim::reference::ArmKinematics;
use safe_lirl::sim::run::trace::Sample;

const ARM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/arm.toml");

/// The arm scenario with `--set` overrides, run by `proposed`.
fn arm_run(sets: &[&str]) -> Simulation {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_file(std::path::Path::new(ARM), &sets).expect("the arm scenario");
    safe_lirl::batch::simulate(&s, ControllerKind::Proposed).0
}

/// The arm's kinematics of `sim`'s scenario.
fn kinematics(sim: &Simulation) -> ArmKinematics {
    ArmKinematics::of(sim.scenario.plant.arm.as_ref().expect("an arm"))
}

/// q and q_r of sample `s`, from what the trace records: q_r by inverse kinematics of the
/// reference tip (q_r1 = `psi_ref`), q = q_r − (e1, e2) (the joint errors are q_r − q).
fn joints(k: &ArmKinematics, s: &Sample) -> (Vector2<f64>, Vector2<f64>) {
    let q_r = k.inverse(&Vector2::new(s.x_ref, s.y_ref));
    assert!(
        (q_r.x - s.psi_ref).abs() < 1e-9,
        "q_r1 {} vs psi_ref {}",
        q_r.x,
        s.psi_ref
    );
    let q = q_r - Vector2::new(s.e1, s.e2);
    (q, q_r)
}

fn world(p: Vector2<f64>) -> Vec2 {
    Vec2::new(p.x as f32, p.y as f32)
}

fn pixel(rgba: &[u8], w: u32, p: Vec2) -> [u8; 3] {
    let i = (p.y.floor() as usize * w as usize + p.x.floor() as usize) * 4;
    [rgba[i], rgba[i + 1], rgba[i + 2]]
}

fn dist(a: [u8; 3], b: [u8; 3]) -> u32 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| u32::from(x.abs_diff(*y)))
        .sum()
}

/// The frame of `sim` at time `t` through the whole-run fit, with its layout and sample.
fn frame(fr: &mut FrameRenderer, sim: &Simulation, t: f64) -> (Vec<u8>, Scene, Sample) {
    let gpu = crate::common::gpu::context();
    let (w, h) = fr.size();
    let rs = RunScene::new(&sim.scenario, &sim.trace, w as f32 / h as f32);
    let i = nearest_index(&sim.trace, t).expect("a sample");
    let scene = rs.frame(&sim.trace, i, f64::INFINITY);
    (
        fr.render(gpu, &scene).expect("render"),
        scene,
        sim.trace.samples[i],
    )
}

/// The arm's frame checked in pixels: the tip's yellow disc centred on FK(q) of the trace's q
/// (±1 px), and, on the region drawn alone, the image of ‖q − q_r‖ < κ1 under FK: points at
/// 0.75 κ1 in joint space are filled in the margin colour, at 1.25 κ1 the background (where
/// they lie at least 3 px beyond the boundary's outline and in the frame; the boundary itself
/// is always in the frame). Returns the margin ρ.
fn check_arm_geometry(name: &str, fr: &mut FrameRenderer, sim: &Simulation, t: f64) -> f64 {
    let gpu = crate::common::gpu::context();
    let (w, h) = fr.size();
    let k = kinematics(sim);
    let (rgba, scene, s) = frame(fr, sim, t);
    let layout = SceneLayout::new(&scene, w, h);
    let (q, q_r) = joints(&k, &s);
    let tip = k.tip(&q);
    assert!(
        (tip - Vector2::new(s.x, s.y)).norm() < 1e-9,
        "{name}: FK(q) {tip} is the trace's tip ({}, {})",
        s.x,
        s.y
    );
    let style = Style::default();
    let yellow = style.robot_heading.0;
    let tip_px = layout.world_to_pixel(world(tip));
    let link_px = 0.05 * (k.l1 + k.l2) as f32 * layout.pixels_per_metre;
    let (mut sum, mut n) = (Vec2::ZERO, 0usize);
    for (i, p) in rgba.chunks_exact(4).enumerate() {
        let at = Vec2::new((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
        if at.distance(tip_px) < link_px
            && dist([p[0], p[1], p[2]], [yellow[0], yellow[1], yellow[2]]) <= 9
        {
            sum += at;
            n += 1;
        }
    }
    assert!(n > 20, "{name}: the tip's disc has {n} px");
    let c = sum / n as f32;
    assert!(
        c.distance(tip_px) <= 1.0,
        "{name}: the tip drawn at {c:?}, FK(q) projects to {tip_px:?} (±1 px)"
    );
    // The region alone, on the background.
    let region = Scene {
        grid: None,
        arm_region: scene.arm_region.clone(),
        ..Scene::new(scene.camera)
    };
    let alone = fr.render(gpu, &region).expect("render");
    let bg = style.background.0;
    let bg = [bg[0], bg[1], bg[2]];
    let kappa = s.kappa1;
    let rho = s.z1_norm / s.kappa1;
    let base = margin_colour(rho as f32).0;
    let fill_ref = pixel(&alone, w, layout.world_to_pixel(world(k.tip(&q_r))));
    assert!(
        dist(fill_ref, bg) > 30,
        "{name}: the region's fill {fill_ref:?} differs from the background"
    );
    // The fill leans to the margin colour: its strongest channel is the margin colour's.
    let strongest = |c: [u8; 3]| {
        (0..3)
            .max_by_key(|&i| i32::from(c[i]) - i32::from(bg[i]))
            .expect("3")
    };
    assert_eq!(
        strongest(fill_ref),
        strongest([base[0], base[1], base[2]]),
        "{name}: fill {fill_ref:?} in the margin colour {base:?} of ρ = {rho:.3}"
    );
    let mut checked = 0;
    for i in 0..72 {
        let a = std::f64::consts::TAU * f64::from(i) / 72.0;
        let dir = Vector2::new(a.cos(), a.sin());
        let at = |f: f64| layout.world_to_pixel(world(k.tip(&(q_r + dir * (f * kappa)))));
        let (inside, edge, outside) = (at(0.75), at(1.0), at(1.25));
        let on_frame = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x < w as f32 && p.y < h as f32;
        assert!(
            on_frame(edge),
            "{name}: the region's boundary at {a:.2} rad is in the frame ({edge:?})"
        );
        if !on_frame(outside)
            || inside.distance(edge) < 3.0 + style.constraint_edge_width_px
            || outside.distance(edge) < 3.0 + style.constraint_edge_width_px
        {
            continue;
        }
        let (pi, po) = (pixel(&alone, w, inside), pixel(&alone, w, outside));
        assert!(
            dist(pi, fill_ref) <= 6,
            "{name}: FK(q_r + 0.75 κ1 ({a:.2} rad)) at {inside:?} is {pi:?}, the fill is {fill_ref:?}"
        );
        assert!(
            dist(po, bg) <= 3,
            "{name}: FK(q_r + 1.25 κ1 ({a:.2} rad)) at {outside:?} is {po:?}, not the background"
        );
        checked += 1;
    }
    assert!(
        checked >= 60,
        "{name}: only {checked} of 72 directions far enough from the edge"
    );
    crate::common::golden::check_golden(name, w, h, &rgba);
    rho
}

/// The arm scenario's frames: `proposed` with its tip well inside the allowed region at
/// t = 8 s, and from a start far off the reference (ρ = 0.94 at t = 0) lagging near the
/// region's edge at t = 0.05 s (ρ = 0.78; the arm's step 1 closes the gap within 0.3 s).
#[test]
fn arm_frames_show_the_allowed_region_as_the_forward_kinematics_maps_it() {
    let (_g, gpu) = gpu();
    let mut fr = FrameRenderer::new(gpu, 480, 360).expect("frame renderer");
    let sim = arm_run(&["duration=8"]);
    let rho = check_arm_geometry("arm-inside", &mut fr, &sim, 8.0);
    assert!(rho < 0.5, "proposed at 8 s: ρ = {rho:.3}, well inside");
    let sim = arm_run(&["duration=0.1", "initial_pose=[0.2, 0.88, 0.0]"]);
    let rho = check_arm_geometry("arm-lagging", &mut fr, &sim, 0.05);
    assert!(
        rho > 0.7,
        "from the far start at 0.05 s: ρ = {rho:.3}, near the edge"
    );
}

/// The window opens the arm from the scenario picker and draws it: the scene has the arm,
/// the reference pose and the region (no robot, no refusal), the tip is where a drag grabs,
/// and a drag of the tip pushes the joint angles (a push edit in rad).
#[test]
fn the_window_opens_the_arm_from_the_picker_and_pushes_its_tip() {
    use crate::common::kittest::{draw_scene, harness};
    use egui_kittest::kittest::Queryable;
    use safe_lirl::ui::App;
    use safe_lirl::ui::scene_view::SceneView;
    let (mut h, rs) = harness(App::new(Scenario::paper(), ControllerKind::Proposed));
    h.run();
    h.get_by_label("Scenario").click();
    h.run();
    h.get_by_label("arm").click();
    h.run();
    assert_eq!(
        h.state().run.scenario().name,
        "arm",
        "the picker opened the arm"
    );
    let notice = h.state().view.notice.clone().unwrap_or_default();
    assert!(notice.contains("scenario arm"), "{notice}");
    // The Learning panel's LQR is the robot's: refused in one line for the arm, not a panic.
    let lqr = h.state_mut().lqr_now().map(|_| ()).unwrap_err().to_string();
    assert!(lqr.contains("plant.kind") && lqr.contains("arm"), "{lqr}");
    h.state_mut().run.step_n(500);
    let mut view = SceneView::new(&rs.adapter, &rs.device);
    for _ in 0..2 {
        draw_scene(&mut h, &rs, &mut view);
        h.run();
    }
    let [w, hh] = h.state().view.scene_size_px;
    let scene = h.state_mut().scene(w as f32 / hh as f32);
    assert!(
        scene.robot.is_none() && scene.constraint.is_none(),
        "no robot drawn"
    );
    let arm = scene.arm.expect("the arm is drawn");
    assert!(scene.arm_target.is_some() && scene.arm_region.is_some());
    let s = *h.state().run.sim().trace.samples.last().expect("samples");
    assert!((arm.tip - Vec2::new(s.x as f32, s.y as f32)).length() < 1e-5);
    // The scene texture was drawn and the overlay laid out its insets.
    assert!(matches!(
        h.state().view.scene_image,
        safe_lirl::ui::state::scene::SceneImage::Texture(_)
    ));
    let hud = safe_lirl::ui::hud::hud(h.state()).expect("the overlay");
    assert!(hud.arm, "the overlay speaks of joint errors (rad)");
    // The joints' arrow labels, the τ legend and the overlay's words: no text over another.
    crate::common::kittest::assert_texts_apart(h.output(), "the arm at 1280×720");
    // The tip is grabbed; a drag of it shoves the joints.
    let rect = h.state().view.scene_rect.expect("scene laid out");
    let cam = h.state_mut().camera(w as f32 / hh as f32);
    let tip_px = cam.world_to_pixel(arm.tip, w, hh);
    assert!(
        h.state_mut().hit_robot(tip_px, [w, hh]),
        "the tip is grabbed"
    );
    assert!(
        !h.state_mut()
            .hit_robot(tip_px + Vec2::new(60.0, 60.0), [w, hh]),
        "empty space is not"
    );
    let q0 = h.state().run.sim().plant.x1();
    let on_tip = rect.min + egui::vec2(tip_px.x, tip_px.y);
    h.drag_at(on_tip);
    h.run();
    h.hover_at(on_tip + egui::vec2(12.0, -8.0));
    h.run();
    h.drop_at(on_tip + egui::vec2(12.0, -8.0));
    h.run();
    h.state_mut().run.step_n(1);
    let notice = h.state().view.notice.clone().unwrap_or_default();
    assert!(notice.contains("pushed the arm's joints by"), "{notice}");
    let q1 = h.state().run.sim().plant.x1();
    assert!((q1 - q0).norm() > 1e-3, "the joints moved: {q0} → {q1}");
}
