//! Renderer tests: golden images, pixel geometry, determinism — headless, on any wgpu adapter
//! (lavapipe, Mesa's software Vulkan, on CI and dev machines without a GPU).
//!
//! Run: `cargo test --release --test integration render::`
//!
//! **Golden images** live in `tests/golden/*.png` and compare through egui_kittest's snapshot
//! options with the per-image thresholds of `tests/golden/thresholds.toml` (module `common`,
//! shared with the UI snapshot; see `assets/docs/TESTING.md`). On a mismatch kittest writes
//! `tests/golden/<name>.new.png` and `<name>.diff.png` and the panic names them.
//!
//! **Updating the references** after an intended visual change:
//!
//! ```text
//! UPDATE_SNAPSHOTS=1 cargo test --release --test integration render::
//! ```
//!
//! rewrites every reference from the current output; look at the new PNGs before committing.
//!
//! Benchmark (ignored by default): `cargo test --release --test integration -- --ignored --nocapture
//! render::bench` (add `WGPU_BACKEND=vulkan` for lavapipe). It prints, for 1280×720 frames, the median
//! render+readback time, then the same split into tessellation, draw + GPU wait and readback,
//! and the PNG encode time on its own. The whole CLI render of the default run is timed with
//! `time safe-lirl render --out DIR --size 1280x720 --fps 30 --quiet` (1500 frames).

use crate::common::gpu::gpu;

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec2;
use safe_lirl::figures::{Figure, FigureRenderer, trace_colour};
use safe_lirl::render::{
    Arrow, Camera, Colour, Constraint, FrameRenderer, GpuContext, Mesh, Robot, Scene, SceneLayout,
    TaskMark, Tube, ViewControl, circle_polyline, decode_png, encode_png, margin_colour,
    tessellate,
};
use safe_lirl::sim::run::trace::{Sample, Trace};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

// ---------------------------------------------------------------------------------------------
// Synthetic inputs (no simulation core needed).

const R: f32 = 2.5;

fn on_circle(a: f32, r: f32) -> Vec2 {
    Vec2::new(a.cos(), a.sin()) * r
}

fn lemniscate(scale: f32, n: usize) -> Vec<Vec2> {
    (0..=n)
        .map(|i| {
            let t = i as f32 / n as f32 * std::f32::consts::TAU;
            let d = 1.0 + t.sin().powi(2);
            Vec2::new(scale * t.cos() / d, scale * t.sin() * t.cos() / d)
        })
        .collect()
}

fn arc(a0: f32, a1: f32, r: impl Fn(f32) -> f32, n: usize) -> Vec<Vec2> {
    (0..=n)
        .map(|i| {
            let a = a0 + (a1 - a0) * i as f32 / n as f32;
            on_circle(a, r(a))
        })
        .collect()
}

/// Frame 1: whole circle, wide tube (κ1 = 0.5), safe margin, both arrows.
fn scene_safe(aspect: f32) -> Scene {
    let reference = circle_polyline(Vec2::ZERO, R, 256);
    let a = 0.6f32;
    let robot = Robot::new(
        on_circle(a, R + 0.15).x,
        on_circle(a, R + 0.15).y,
        a + 1.57,
        0.3,
    );
    let mut s = Scene::new(Camera::fit(&reference, 0.9, aspect));
    s.tube = Some(Tube {
        centreline: reference.clone(),
        kappa1: 0.5,
    });
    s.trail = arc(-0.8, a, |x| R + 0.4 * (-(x + 0.8)).exp() * 0.5, 80);
    s.reference_point = Some(on_circle(a + 0.08, R));
    s.nominal_arrow = Some(Arrow::from_command(
        robot.position(),
        robot.psi,
        0.9,
        0.4,
        1.0,
    ));
    s.safety_arrow = Some(Arrow {
        from: robot.position(),
        vector: -on_circle(a, 0.35),
    });
    s.robot = Some(robot);
    s.reference = reference;
    s
}

/// Frame 2: narrow tube (κ1 = 0.2), the constraint disk amber, other tasks faint, task-switch
/// markers, a past task's trail, the target outline and a ghost outline.
fn scene_amber(aspect: f32) -> Scene {
    let reference = circle_polyline(Vec2::ZERO, R, 256);
    let other = lemniscate(3.2, 200);
    let a = 2.2f32;
    let p = on_circle(a, R + 0.14);
    let robot = Robot::new(p.x, p.y, a + 1.4, 0.3);
    let mut all = reference.clone();
    all.extend_from_slice(&other);
    let mut s = Scene::new(Camera::fit(&all, 0.5, aspect));
    s.other_references = vec![other, circle_polyline(Vec2::new(0.5, 0.0), 1.2, 128)];
    s.tube = Some(Tube {
        centreline: reference.clone(),
        kappa1: 0.2,
    });
    s.trail = arc(0.5, a, |x| R + 0.1 * (3.0 * x).sin(), 120);
    s.task_switches = [(0.5, 5.0), (1.6, 12.0)]
        .iter()
        .enumerate()
        .map(|(k, &(a, t))| TaskMark {
            at: on_circle(a, R),
            t,
            task: k + 1,
        })
        .collect();
    s.reference_point = Some(on_circle(a + 0.05, R));
    s.nominal_arrow = Some(Arrow::from_command(p, robot.psi, 1.0, -0.5, 0.8));
    s.safety_arrow = Some(Arrow {
        from: p,
        vector: -on_circle(a, 0.6),
    });
    // The constraint as it is: the disk about the reference point (ρ = 0.75, amber), the
    // target outline at the reference pose, an earlier task's trail piece and a ghost outline.
    let centre = on_circle(a + 0.05, R);
    s.constraint = Some(Constraint {
        centre,
        heading: a + 0.05 + std::f32::consts::FRAC_PI_2,
        kappa1: 0.2,
        heading_error: Some(0.1),
        point: p,
        rho: 0.75,
    });
    s.target = Some(Robot::new(
        centre.x,
        centre.y,
        a + 0.05 + std::f32::consts::FRAC_PI_2,
        0.3,
    ));
    s.past_trails = vec![arc(-0.6, 0.5, |x| R + 0.25 * (2.0 * x).cos(), 60)];
    let g = on_circle(a - 0.1, R - 0.1);
    s.ghost = Some(Robot::new(
        g.x,
        g.y,
        a - 0.1 + std::f32::consts::FRAC_PI_2,
        0.3,
    ));
    s.ghost_trail = arc(0.5, a - 0.1, |x| R - 0.1 + 0.05 * (4.0 * x).sin(), 80);
    s.robot = Some(robot);
    s.reference = reference;
    s
}

/// Frame 3: follow camera, robot outside its tube (ρ > 1, red; |e3| ≥ κ1: a cross), big safety
/// push.
fn scene_violation(_aspect: f32) -> Scene {
    let reference = circle_polyline(Vec2::ZERO, R, 256);
    let a = -0.9f32;
    let p = on_circle(a, R + 0.3);
    let robot = Robot::new(p.x, p.y, a + 1.2, 0.3);
    let mut s = Scene::new(Camera::following(p, 1.2));
    s.grid = Some(safe_lirl::render::Grid { spacing: 0.25 });
    s.tube = Some(Tube {
        centreline: reference.clone(),
        kappa1: 0.2,
    });
    s.trail = arc(-1.6, a, |x| R + 0.3 * (x + 1.6) / 0.7, 60);
    s.reference_point = Some(on_circle(a + 0.1, R));
    // |e3| ≥ κ1: no position is allowed, the disk is a red cross.
    s.constraint = Some(Constraint {
        centre: on_circle(a + 0.1, R),
        heading: a + 0.1 + std::f32::consts::FRAC_PI_2,
        kappa1: 0.2,
        heading_error: Some(0.3),
        point: p,
        rho: 1.4,
    });
    s.nominal_arrow = Some(Arrow::from_command(p, robot.psi, 0.8, 0.0, 0.7));
    s.safety_arrow = Some(Arrow {
        from: p,
        vector: -on_circle(a, 0.7),
    });
    s.robot = Some(robot);
    s.reference = reference;
    s
}

/// A synthetic trace of `n` samples with sine-wave fields; `k` varies the waveform.
fn synthetic_trace(label: &str, k: f64, n: usize) -> Trace {
    let mut iae = 0.0;
    let mut cost = 0.0;
    let dt = 0.05;
    let samples = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            let decay = (-t / (3.0 * k)).exp();
            let kick = if t > 10.0 {
                (-(t - 10.0) / 1.5).exp()
            } else {
                0.0
            };
            let e1 = 0.3 * k * (decay + 0.6 * kick) * (2.0 * t).sin();
            let e2 = 0.2 * k * (decay + 0.6 * kick) * (1.3 * t).cos();
            let e3 = 0.4 * k * (decay + 0.5 * kick) * (0.9 * t + 0.3).sin();
            let z1 = (e1 * e1 + e2 * e2).sqrt();
            iae += z1 * dt;
            cost += (0.5 + z1 * 4.0) * dt * k;
            let w = 0.3 * t;
            Sample {
                t,
                task: usize::from(t > 10.0),
                x: 2.5 * w.cos() + 0.1 * k * decay,
                y: 2.5 * w.sin() - 0.1 * k * decay,
                x_ref: 2.5 * w.cos(),
                y_ref: 2.5 * w.sin(),
                e1,
                e2,
                e3,
                z1_norm: z1,
                kappa1: 0.5 * (-t / 10.0).exp() + 0.2,
                z2_v: 0.1 * k * (decay + kick) * (3.0 * t).sin(),
                z2_omega: 0.15 * k * (decay + kick) * (2.5 * t).cos(),
                kappa2: 0.3 * (-t / 8.0).exp() + 0.05,
                tau_r: 0.5 + 0.3 * k * (1.1 * t).sin(),
                tau_l: 0.5 - 0.3 * k * (1.1 * t).cos(),
                iae,
                cumulative_cost: cost,
                critic1_norm: 3.0 + (1.0 - decay) * k,
                actor1_norm: 1.0 - 0.5 * decay + 0.2 * kick,
                critic2_norm: 2.0 + 0.5 * (0.2 * t).sin() * k,
                actor2_norm: 0.5 + 0.1 * t.sqrt(),
                ..Default::default()
            }
        })
        .collect();
    Trace {
        label: label.to_owned(),
        samples,
        task_switches: vec![10.0],
        ..Default::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Golden comparison: the one policy of `common` (egui_kittest's snapshot options).

fn write(path: &Path, bytes: &[u8]) {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("create {}: {e}", dir.display()));
    }
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
}

// ---------------------------------------------------------------------------------------------
// Tests.

const FW: u32 = 320;
const FH: u32 = 240;

#[test]
fn golden_frames() {
    let (_g, gpu) = gpu();
    let mut fr = FrameRenderer::new(gpu, FW, FH).expect("frame renderer");
    let aspect = FW as f32 / FH as f32;
    for (name, scene) in [
        ("frame-safe", scene_safe(aspect)),
        ("frame-amber", scene_amber(aspect)),
        ("frame-violation-follow", scene_violation(aspect)),
    ] {
        let rgba = fr.render(gpu, &scene).expect("render");
        crate::common::golden::check_golden(name, FW, FH, &rgba);
    }
}

/// The tolerance that lets lavapipe's CPU code paths through still sees a change a person would:
/// the frame moved by one pixel, and one 6×6 patch of it three levels brighter.
#[test]
fn the_image_tolerance_still_sees_a_one_pixel_shift_and_a_faint_patch() {
    let (_g, gpu) = gpu();
    let mut fr = FrameRenderer::new(gpu, FW, FH).expect("frame renderer");
    let rgba = fr
        .render(gpu, &scene_safe(FW as f32 / FH as f32))
        .expect("render");
    let image = image::RgbaImage::from_raw(FW, FH, rgba).expect("an RGBA frame");
    let within = |img: &image::RgbaImage| {
        let (failing, allowed) =
            crate::common::golden::failing_and_allowed("frame-safe", img).expect("the reference");
        usize::try_from(failing).is_ok_and(|f| f <= allowed)
    };
    assert!(within(&image), "the frame as rendered is within tolerance");
    let shifted =
        image::RgbaImage::from_fn(FW, FH, |x, y| *image.get_pixel(x.saturating_sub(1), y));
    assert!(!within(&shifted), "a one-pixel shift passed");
    let mut patch = image.clone();
    for y in 100..106 {
        for x in 150..156 {
            let p = patch.get_pixel_mut(x, y);
            for c in 0..3 {
                p.0[c] = p.0[c].saturating_add(3);
            }
        }
    }
    assert!(!within(&patch), "a patch three levels brighter passed");
}

#[test]
fn golden_figures() {
    let (_g, gpu) = gpu();
    let a = synthetic_trace("proposed", 1.0, 400);
    let b = synthetic_trace("lit", 1.6, 400);
    let mut fr = FigureRenderer::new(gpu);
    for fig in [Figure::TrackingErrors, Figure::CumulativeCost] {
        let rgba = fr
            .render_rgba(gpu, fig, &[&a, &b], 480, 320)
            .expect("figure");
        crate::common::golden::check_golden(fig.stem(), 480, 320, &rgba);
    }
}

#[test]
fn every_figure_renders_to_png() {
    let (_g, gpu) = gpu();
    let a = synthetic_trace("proposed", 1.0, 300);
    let b = synthetic_trace("lit", 1.6, 300);
    let mut fr = FigureRenderer::new(gpu);
    for fig in Figure::ALL {
        let png = fr
            .render_png(gpu, fig, &[&a, &b], 400, 300)
            .unwrap_or_else(|e| panic!("{}: {e}", fig.stem()));
        let (w, h, rgba) = decode_png(&png).expect("decode");
        assert_eq!((w, h), (400, 300));
        // The first trace's curve (its colour, or its first component's) is drawn across the
        // plot; axes, grid, labels and legend of an empty plot are not that colour.
        let (n, span) = curve_pixels(&rgba, w, trace_colour(0));
        assert!(
            n >= 150 && span >= w / 2,
            "{}: {n} curve pixels spanning {span} px of {w}",
            fig.stem()
        );
    }
    // An empty trace list still gives a (blank) figure, not an error, and no curve.
    let png = fr
        .render_png(gpu, Figure::Path, &[], 200, 150)
        .expect("empty figure");
    let (w, _, rgba) = decode_png(&png).expect("decode");
    let (n, _) = curve_pixels(&rgba, w, trace_colour(0));
    assert!(n < 20, "an empty figure has {n} curve-coloured pixels");
}

/// Pixels within a small distance of `colour` in an RGBA image `w` wide: how many, and the
/// horizontal span (px) they cover.
fn curve_pixels(rgba: &[u8], w: u32, colour: egui::Color32) -> (usize, u32) {
    let c = [colour.r(), colour.g(), colour.b()];
    let xs: Vec<u32> = rgba
        .chunks_exact(4)
        .enumerate()
        .filter(|(_, p)| p[..3].iter().zip(&c).all(|(a, b)| a.abs_diff(*b) <= 40))
        .map(|(k, _)| k as u32 % w)
        .collect();
    let span = match (xs.iter().min(), xs.iter().max()) {
        (Some(lo), Some(hi)) => hi - lo,
        _ => 0,
    };
    (xs.len(), span)
}

fn luma(p: &[u8]) -> f32 {
    0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])
}

/// Half-width (px) of the tube as drawn along the row through the circle's centre, and the
/// centre of the band (px from the image's left edge).
fn measured_tube(rgba: &[u8], w: u32, h: u32, fill_luma: f32) -> (f32, f32) {
    let row = (h / 2) as usize;
    let mut runs: Vec<(f32, f32)> = Vec::new(); // (sum w*x, sum w)
    let mut in_run = false;
    for x in (w / 2) as usize..w as usize {
        let i = (row * w as usize + x) * 4;
        let dark = (fill_luma - luma(&rgba[i..i + 4])).max(0.0);
        if dark > 15.0 {
            if !in_run {
                runs.push((0.0, 0.0));
                in_run = true;
            }
            if let Some(r) = runs.last_mut() {
                r.0 += dark * (x as f32 + 0.5);
                r.1 += dark;
            }
        } else {
            in_run = false;
        }
    }
    assert_eq!(
        runs.len(),
        2,
        "expected two tube edges on the row, got {runs:?}"
    );
    let inner = runs[0].0 / runs[0].1;
    let outer = runs[1].0 / runs[1].1;
    ((outer - inner) * 0.5, (outer + inner) * 0.5)
}

#[test]
fn tube_half_width_matches_kappa_in_pixels() {
    let (_g, gpu) = gpu();
    let (w, h) = (400u32, 400u32);
    let mut fr = FrameRenderer::new(gpu, w, h).expect("frame renderer");
    let cam = Camera::new(Vec2::ZERO, 3.2);
    let ppm = cam.pixels_per_metre(h);
    let mut widths = Vec::new();
    for kappa in [0.5f32, 0.2] {
        let mut s = Scene::new(cam);
        s.grid = None;
        s.tube = Some(Tube {
            centreline: circle_polyline(Vec2::ZERO, R, 512),
            kappa1: kappa,
        });
        let rgba = fr.render(gpu, &s).expect("render");
        // Fill luminance: sample the band at the centreline (x = R).
        let cx = cam.world_to_pixel(Vec2::new(R, 0.0), w, h);
        let i = ((h / 2) as usize * w as usize + cx.x as usize) * 4;
        let fill = luma(&rgba[i..i + 4]);
        let (half, centre) = measured_tube(&rgba, w, h, fill);
        let expect = kappa * ppm;
        assert!(
            (half - expect).abs() <= 2.0,
            "κ1 = {kappa}: drawn half-width {half:.2} px, expected {expect:.2} px (±2)"
        );
        assert!(
            (centre - cx.x).abs() <= 2.0,
            "κ1 = {kappa}: band centre at {centre:.2} px, expected {:.2}",
            cx.x
        );
        widths.push(half);
    }
    assert!(widths[1] < widths[0], "tube did not shrink: {widths:?}");
    // The constraint disk's fill follows the margin ratio (the band is neutral context): green
    // when safe, amber near the edge, red out.
    let fill_at = |fr: &mut FrameRenderer, rho: f32| {
        let mut s = Scene::new(cam);
        s.grid = None;
        let centre = Vec2::new(R, 0.0);
        s.constraint = Some(Constraint {
            centre,
            heading: 0.0,
            kappa1: 0.5,
            heading_error: Some(0.0),
            point: centre + Vec2::new(0.05, 0.0),
            rho,
        });
        let rgba = fr.render(gpu, &s).expect("render");
        let p = cam.world_to_pixel(centre + Vec2::new(0.0, 0.25), w, h);
        let i = (p.y as usize * w as usize + p.x as usize) * 4;
        [rgba[i] as i32, rgba[i + 1] as i32, rgba[i + 2] as i32]
    };
    let [r, g, b] = fill_at(&mut fr, 0.1);
    assert!(
        g > r + 10 && g > b + 10,
        "ρ = 0.1: fill {r},{g},{b} is not green"
    );
    let [r, g, b] = fill_at(&mut fr, 0.7);
    assert!(
        r > b + 10 && g > b + 10 && r >= g,
        "ρ = 0.7: fill {r},{g},{b} is not amber"
    );
    let [r, g, b] = fill_at(&mut fr, 1.2);
    assert!(
        r > g + 10 && r > b + 10,
        "ρ = 1.2: fill {r},{g},{b} is not red"
    );
}

#[test]
fn robot_body_is_drawn_at_its_pose() {
    let (_g, gpu) = gpu();
    let (w, h) = (FW, FH);
    let mut fr = FrameRenderer::new(gpu, w, h).expect("frame renderer");
    let cam = Camera::new(Vec2::new(0.2, -0.1), 2.5);
    for (x, y, psi) in [(0.7f32, -0.4f32, 0.6f32), (-1.3, 0.9, 2.4)] {
        let mut s = Scene::new(cam);
        s.grid = None;
        s.robot = Some(Robot::new(x, y, psi, 0.4));
        // The body opaque and nothing on top (arrows are drawn over the robot), so its pixels
        // are symmetric about the pose.
        s.style.robot_fill_alpha = 255;
        let body = s.style.robot_body.0;
        let rgba = fr.render(gpu, &s).expect("render");
        let (mut sx, mut sy, mut n) = (0.0f64, 0.0f64, 0usize);
        for (k, p) in rgba.chunks_exact(4).enumerate() {
            if p[..3]
                .iter()
                .zip(&body[..3])
                .all(|(a, b)| a.abs_diff(*b) <= 3)
            {
                sx += (k as u32 % w) as f64 + 0.5;
                sy += (k as u32 / w) as f64 + 0.5;
                n += 1;
            }
        }
        assert!(n > 50, "robot body barely visible ({n} px)");
        let c = Vec2::new((sx / n as f64) as f32, (sy / n as f64) as f32);
        let expect = cam.world_to_pixel(Vec2::new(x, y), w, h);
        assert!(
            (c - expect).length() <= 2.0,
            "pose ({x}, {y}, {psi}): body centroid {c:?} px, expected {expect:?} (±2)"
        );
    }
}

#[test]
fn same_scene_twice_gives_identical_bytes() {
    let (_g, gpu) = gpu();
    let mut fr = FrameRenderer::new(gpu, FW, FH).expect("frame renderer");
    let aspect = FW as f32 / FH as f32;
    let s = scene_amber(aspect);
    let first = fr.render(gpu, &s).expect("render");
    // Something else in between, so reuse of buffers is exercised.
    fr.render(gpu, &scene_violation(aspect)).expect("render");
    let second = fr.render(gpu, &s).expect("render");
    assert!(first == second, "rendering the same scene twice differed");
    // A fresh renderer agrees too.
    let mut other = FrameRenderer::new(gpu, FW, FH).expect("frame renderer");
    assert!(other.render(gpu, &s).expect("render") == first);
}

#[test]
fn vertex_buffer_grows_for_long_trails() {
    let (_g, gpu) = gpu();
    let mut fr = FrameRenderer::new(gpu, 160, 120).expect("frame renderer");
    let mut s = scene_safe(4.0 / 3.0);
    // A zig-zag trail whose points are pixels apart (closer ones are thinned away), so every
    // point stays and the mesh outgrows the initial buffer.
    s.trail = (0..40_000)
        .map(|i| Vec2::new(i as f32 * 1e-4 - 2.0, if i % 2 == 0 { 0.0 } else { 0.5 }))
        .collect();
    fr.render(gpu, &s).expect("render long trail");
    assert!(fr.renderer.last_vertex_count() > 64 * 1024);
    let small = scene_safe(4.0 / 3.0);
    fr.render(gpu, &small).expect("render after growth");
}

#[test]
fn zero_size_target_is_an_error() {
    let (_g, gpu) = gpu();
    let e = FrameRenderer::new(gpu, 0, 10)
        .err()
        .expect("zero width must fail");
    assert!(e.to_string().contains("0x10"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// The constraint as it is, on real runs of the paper scenario.

/// `assets/scenarios/<name>.toml` run to the end by `kind`.
fn scenario_run(
    name: &str,
    kind: safe_lirl::scenario::ControllerKind,
) -> safe_lirl::sim::Simulation {
    let path = root().join(format!("assets/scenarios/{name}.toml"));
    let s = safe_lirl::scenario::Scenario::from_file(&path, &[]).expect("a shipped scenario");
    safe_lirl::batch::simulate(&s, kind).0
}

/// The paper scenario run to the end by `kind`.
fn paper_run(kind: safe_lirl::scenario::ControllerKind) -> safe_lirl::sim::Simulation {
    scenario_run("paper", kind)
}

/// Pixels of `rgba` (w×h) within `tol` per channel of `colour`, outside `skip` (min, max px).
fn pixels_of(
    rgba: &[u8],
    w: u32,
    colour: [u8; 3],
    tol: u8,
    skip: Option<(Vec2, Vec2)>,
) -> Vec<Vec2> {
    rgba.chunks_exact(4)
        .enumerate()
        .filter(|(_, p)| {
            p[..3]
                .iter()
                .zip(&colour)
                .all(|(a, b)| a.abs_diff(*b) <= tol)
        })
        .map(|(k, _)| Vec2::new((k as u32 % w) as f32 + 0.5, (k as u32 / w) as f32 + 0.5))
        .filter(|p| skip.is_none_or(|(lo, hi)| !(p.cmpge(lo).all() && p.cmple(hi).all())))
        .collect()
}

fn centroid(ps: &[Vec2]) -> Vec2 {
    ps.iter().copied().sum::<Vec2>() / ps.len().max(1) as f32
}

/// The frame of `sim` at time `t` through a follow camera of `span` metres, its layout, and
/// the sample drawn.
fn run_frame(
    fr: &mut FrameRenderer,
    gpu: &GpuContext,
    sim: &safe_lirl::sim::Simulation,
    t: f64,
    span: f32,
) -> (Vec<u8>, SceneLayout, Sample) {
    use safe_lirl::render::from_trace::{RunScene, nearest_index};
    let (w, h) = fr.size();
    let rs = RunScene::new(&sim.scenario, &sim.trace, w as f32 / h as f32);
    let i = nearest_index(&sim.trace, t).expect("a sample");
    let mut scene = rs.frame(&sim.trace, i, f64::INFINITY);
    let s = sim.trace.samples[i];
    let view = ViewControl {
        follow: true,
        follow_span_m: span,
        ..ViewControl::default()
    };
    scene.camera = view.camera(rs.camera(), Some(Vec2::new(s.x as f32, s.y as f32)));
    let layout = SceneLayout::new(&scene, w, h);
    (fr.render(gpu, &scene).expect("render"), layout, s)
}

/// The disk about the reference point, checked in pixels: the reference point's dot centred
/// on the reference pose's pixel, the disk's edge at √(κ1² − e3²) × pixels per metre in the
/// main view and in the magnifier, in the margin colour of ρ = ‖ζ1‖/κ1. Returns the pixel
/// distance from the reference point to the robot.
fn check_constraint_geometry(name: &str, rgba: &[u8], layout: &SceneLayout, s: &Sample) -> f32 {
    let (w, _) = layout.size;
    let style = safe_lirl::render::Style::default();
    let inset = layout
        .magnifier
        .map(|m| (m.min_px, m.min_px + Vec2::splat(m.side_px as f32)));
    let reference = Vec2::new(s.x_ref as f32, s.y_ref as f32);
    let ref_px = layout.world_to_pixel(reference);
    let dot = style.reference_point.0;
    let dots = pixels_of(rgba, w, [dot[0], dot[1], dot[2]], 3, inset);
    let near: Vec<Vec2> = dots
        .into_iter()
        .filter(|p| p.distance(ref_px) < 12.0)
        .collect();
    assert!(
        near.len() >= 20,
        "{name}: reference dot has {} px",
        near.len()
    );
    let c = centroid(&near);
    assert!(
        c.distance(ref_px) <= 1.0,
        "{name}: reference dot centred at {c:?}, the reference pose is at {ref_px:?} (±1 px)"
    );
    let r_m = ((s.kappa1 * s.kappa1 - s.e3 * s.e3).max(0.0)).sqrt() as f32;
    let rho = (s.z1_norm / s.kappa1) as f32;
    let edge = margin_colour(rho)
        .lerp(Colour::rgb(0, 0, 0), style.constraint_edge_darken)
        .0;
    let edge = [edge[0], edge[1], edge[2]];
    let ring = |pixels: Vec<Vec2>, centre: Vec2, ppm: f32, what: &str| {
        let expect = r_m * ppm;
        let ds: Vec<f32> = pixels
            .iter()
            .map(|p| p.distance(centre))
            .filter(|d| (d - expect).abs() < 6.0)
            .collect();
        assert!(
            ds.len() as f32 > 2.0 * expect,
            "{name} ({what}): only {} disk-edge pixels for a radius of {expect:.1} px",
            ds.len()
        );
        let mean = ds.iter().sum::<f32>() / ds.len() as f32;
        assert!(
            (mean - expect).abs() <= 1.0,
            "{name} ({what}): disk edge at {mean:.2} px from the reference point, expected \
             √(κ1² − e3²) × px/m = {r_m:.4} m × {ppm:.1} = {expect:.2} px (±1)"
        );
    };
    let main: Vec<Vec2> = pixels_of(rgba, w, edge, 4, inset);
    ring(main, ref_px, layout.pixels_per_metre, "main view");
    if let Some(m) = layout.magnifier {
        let all = pixels_of(rgba, w, edge, 4, None);
        let lo = m.min_px;
        let hi = lo + Vec2::splat(m.side_px as f32);
        let inside: Vec<Vec2> = all
            .into_iter()
            .filter(|p| p.cmpge(lo).all() && p.cmple(hi).all())
            .collect();
        let ppm = m.camera.pixels_per_metre(m.side_px);
        ring(inside, m.world_to_pixel(reference), ppm, "magnifier");
    }
    ref_px.distance(layout.world_to_pixel(Vec2::new(s.x as f32, s.y as f32)))
}

/// The constraint as it is, on the paper-literal scenario at t = 5 s, where `no-barrier`
/// lags its reference point by 0.8 m (‖ζ1‖/κ1 ≈ 1.48: outside) and `proposed` stays inside
/// (≈ 0.62); and `proposed` on the default scenario at t = 16 s, where the tube (κ1 ≈ 0.24 m)
/// is thinner than the robot (R = 0.5 m) and the magnifier shows the disk.
#[test]
fn constraint_frames_no_barrier_lagging_and_proposed_inside() {
    use safe_lirl::scenario::ControllerKind;
    let (_g, gpu) = gpu();
    let (w, h) = (480u32, 360u32);
    let mut fr = FrameRenderer::new(gpu, w, h).expect("frame renderer");
    let sim = scenario_run("paper-literal", ControllerKind::NoBarrier);
    let (rgba, layout, s) = run_frame(&mut fr, gpu, &sim, 5.0, 3.0);
    let rho = s.z1_norm / s.kappa1;
    assert!(
        rho > 1.0,
        "no-barrier at 5 s: ρ = {rho:.3}, expected a violation"
    );
    assert!(
        s.e1.abs() > 3.0 * s.e2.abs() && s.e1.abs() > 3.0 * s.e3.abs(),
        "no-barrier at 5 s: the error is lag (e1 = {:.3} m, e2 = {:.3} m, e3 = {:.3} rad)",
        s.e1,
        s.e2,
        s.e3
    );
    let apart = check_constraint_geometry("no-barrier t=5", &rgba, &layout, &s);
    let r_px = ((s.kappa1 * s.kappa1 - s.e3 * s.e3).sqrt() as f32) * layout.pixels_per_metre;
    assert!(
        apart > r_px + 5.0,
        "no-barrier: the robot {apart:.1} px from the reference point, outside the {r_px:.1} px disk"
    );
    crate::common::golden::check_golden("frame-no-barrier-lag-t5", w, h, &rgba);
    let sim = scenario_run("paper-literal", ControllerKind::Proposed);
    let (rgba, layout, s) = run_frame(&mut fr, gpu, &sim, 5.0, 3.0);
    let rho = s.z1_norm / s.kappa1;
    assert!(rho < 0.7, "proposed at 5 s: ρ = {rho:.3}");
    let apart = check_constraint_geometry("proposed t=5", &rgba, &layout, &s);
    let r_px = ((s.kappa1 * s.kappa1 - s.e3 * s.e3).sqrt() as f32) * layout.pixels_per_metre;
    assert!(
        apart < r_px,
        "proposed: the robot {apart:.1} px from the reference point, inside the {r_px:.1} px disk"
    );
    crate::common::golden::check_golden("frame-proposed-inside-t5", w, h, &rgba);
    let sim = paper_run(ControllerKind::Proposed);
    let (rgba, layout, s) = run_frame(&mut fr, gpu, &sim, 16.0, 6.0);
    assert!(
        s.kappa1 < sim.scenario.plant.half_axle,
        "the tube is thinner than the robot"
    );
    assert!(layout.magnifier.is_some(), "the magnifier is shown");
    check_constraint_geometry("proposed t=16 (magnifier)", &rgba, &layout, &s);
    crate::common::golden::check_golden("frame-proposed-magnifier-t16", w, h, &rgba);
}

#[test]
fn task_marks_appear_once_reached_and_the_old_trail_is_faint() {
    use safe_lirl::render::from_trace::RunScene;
    let sim = paper_run(safe_lirl::scenario::ControllerKind::Proposed);
    let tr = &sim.trace;
    let first = *tr
        .task_switches
        .first()
        .expect("the paper run switches task");
    let rs = RunScene::new(&sim.scenario, tr, 4.0 / 3.0);
    let before = tr.samples.partition_point(|s| s.t < first - 1.0);
    let after = tr.samples.partition_point(|s| s.t < first + 5.0);
    let a = rs.frame(tr, before, f64::INFINITY);
    assert!(a.task_switches.is_empty(), "no mark before the switch");
    assert!(a.past_trails.is_empty());
    let b = rs.frame(tr, after, f64::INFINITY);
    assert_eq!(b.task_switches.len(), 1);
    assert!((f64::from(b.task_switches[0].t) - first).abs() < 1e-6);
    assert_eq!(b.task_switches[0].task, tr.samples[after].task);
    assert_eq!(
        b.past_trails.len(),
        1,
        "the first task's trail is a past piece"
    );
    // The pieces share their boundary point and cover the trail once.
    let past = &b.past_trails[0];
    assert_eq!(past.last(), b.trail.first());
    assert_eq!(past.len() + b.trail.len(), after + 2);
    // The fit leaves room for the initial tube: the t = 0 band is inside the view.
    let cam = rs.camera();
    let (lo, hi) = cam.visible(4.0 / 3.0);
    let k0 = tr.samples[0].kappa1 as f32;
    for p in &a.reference {
        assert!(
            p.x - k0 >= lo.x && p.x + k0 <= hi.x && p.y - k0 >= lo.y && p.y + k0 <= hi.y,
            "the initial band around {p:?} is clipped"
        );
    }
}

/// A realistic 1280×720 scene: reference, two other tasks, tube, 1500-point trail, robot,
/// arrows, switch markers, grid.
fn realistic_scene(i: usize) -> Scene {
    let aspect = 1280.0 / 720.0;
    let mut s = scene_amber(aspect);
    let a = 0.3 + i as f32 * 0.004;
    s.trail = arc(a - 5.0, a, |x| R + 0.1 * (5.0 * x).sin(), 1500);
    let p = on_circle(a, R + 0.1 * (5.0 * a).sin());
    let robot = Robot::new(p.x, p.y, a + 1.57, 0.3);
    s.nominal_arrow = Some(Arrow::from_command(p, robot.psi, 1.0, 0.4, 0.8));
    s.safety_arrow = Some(Arrow {
        from: p,
        vector: -on_circle(a, 0.3),
    });
    s.reference_point = Some(on_circle(a + 0.05, R));
    s.robot = Some(robot);
    s.style = safe_lirl::render::Style::scaled(720.0 / 480.0);
    s.tube = Some(Tube {
        centreline: s.reference.clone(),
        kappa1: 0.5 * (-(i as f32) / 200.0).exp() + 0.1,
    });
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Timing of the pieces the CLI's `render` command uses. Run with
/// `cargo test --release --test integration -- --ignored --nocapture render::bench`.
#[test]
#[ignore = "benchmark; run explicitly"]
fn bench_frame_png_and_figures() {
    let (_g, gpu) = gpu();
    eprintln!("adapter: {}", gpu.adapter_summary());
    let (w, h) = (1280u32, 720u32);
    let mut fr = FrameRenderer::new(gpu, w, h).expect("frame renderer");
    let t0 = Instant::now();
    let mut last = fr.render(gpu, &realistic_scene(0)).expect("render");
    eprintln!(
        "first 1280x720 frame: {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let mut frame_ms = Vec::new();
    for i in 1..=100 {
        let s = realistic_scene(i);
        let t = Instant::now();
        last = fr.render(gpu, &s).expect("render");
        frame_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    eprintln!(
        "1280x720 frame render+readback: median {:.1} ms over {} frames ({} vertices)",
        median(frame_ms.clone()),
        frame_ms.len(),
        fr.renderer.last_vertex_count()
    );
    // The same frames split: tessellate + draw + wait for the GPU, then the copy to the
    // readback buffer + map + unpadding on its own.
    let (mut tess_ms, mut draw_ms, mut read_ms) = (Vec::new(), Vec::new(), Vec::new());
    let mut mesh = Mesh::new();
    for i in 1..=100 {
        let s = realistic_scene(i);
        let t = Instant::now();
        tessellate(&mut mesh, &s, w, h);
        tess_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        fr.renderer.draw(
            &gpu.device,
            &gpu.queue,
            &mut enc,
            fr.target.view(),
            (w, h),
            &s,
        );
        gpu.queue.submit([enc.finish()]);
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("poll");
        draw_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        last = fr
            .target
            .submit_and_read(&gpu.device, &gpu.queue, enc, Vec::new())
            .expect("readback");
        read_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    eprintln!(
        "1280x720 split: tessellation alone median {:.2} ms; tessellate+draw+GPU wait median \
         {:.1} ms; readback (copy + map + unpad) median {:.1} ms",
        median(tess_ms),
        median(draw_ms),
        median(read_ms)
    );
    let mut empty_ms = Vec::new();
    let empty = Scene {
        grid: None,
        ..Scene::default()
    };
    for _ in 0..30 {
        let t = Instant::now();
        fr.render(gpu, &empty).expect("render");
        empty_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    eprintln!(
        "1280x720 empty frame (clear + readback): median {:.1} ms",
        median(empty_ms)
    );
    let mut png_ms = Vec::new();
    let mut png_len = 0;
    for _ in 0..20 {
        let t = Instant::now();
        png_len = encode_png(w, h, &last).expect("png").len();
        png_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    eprintln!(
        "1280x720 PNG encode: median {:.1} ms ({} KiB)",
        median(png_ms),
        png_len / 1024
    );
    let a = synthetic_trace("proposed", 1.0, 1000);
    let b = synthetic_trace("lit", 1.6, 1000);
    let mut figr = FigureRenderer::new(gpu);
    for fig in Figure::ALL {
        let mut ms = Vec::new();
        for _ in 0..5 {
            let t = Instant::now();
            figr.render_png(gpu, fig, &[&a, &b], 960, 640)
                .expect("figure");
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        eprintln!(
            "figure {} 960x640 (2 traces x 1000 samples) render+PNG: median {:.1} ms",
            fig.stem(),
            median(ms)
        );
    }
    if std::env::var_os("BENCH_WRITE").is_some() {
        let out = root().join("tests/output");
        write(
            &out.join("bench-frame.png"),
            &encode_png(w, h, &last).expect("png"),
        );
        for fig in Figure::ALL {
            let png = figr
                .render_png(gpu, fig, &[&a, &b], 960, 640)
                .expect("figure");
            write(&out.join(format!("{}.png", fig.stem())), &png);
        }
    }
    let _ = Colour::rgb(0, 0, 0);
}

/// Child half of [`no_adapter_error_names_the_driver_to_install`]: run in a process where
/// the Vulkan loader finds no driver.
#[test]
#[ignore = "run by no_adapter_error_names_the_driver_to_install in a child process"]
fn no_adapter_child() {
    if std::env::var_os("SAFE_LIRL_NO_ADAPTER_CHILD").is_none() {
        return;
    }
    match GpuContext::new_headless() {
        Ok(g) => panic!("expected no adapter, got {}", g.adapter_summary()),
        Err(e) => {
            let msg = e.to_string();
            eprintln!("no-adapter message: {msg}");
            assert!(!msg.contains('\n'), "message is not one line: {msg:?}");
            assert!(
                msg.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
                "{msg}"
            );
        }
    }
}

/// With no Vulkan driver visible (and GL left out), creating the context fails with the
/// one-line install hint instead of panicking.
#[test]
fn no_adapter_error_names_the_driver_to_install() {
    let exe = std::env::current_exe().expect("test binary path");
    let out = std::process::Command::new(exe)
        .args([
            "--exact",
            "render::no_adapter_child",
            "--include-ignored",
            "--nocapture",
        ])
        .env("SAFE_LIRL_NO_ADAPTER_CHILD", "1")
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .expect("spawn child test");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "child failed:\n{text}");
    assert!(
        text.contains("no-adapter message:"),
        "child did not run:\n{text}"
    );
}
