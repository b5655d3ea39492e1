//! Frames that explain themselves: the egui overlay over the scene (golden, geometry in pixels,
//! every glyph present), `--hud none` giving the scene alone, `render --at` frames equal to a
//! whole-run render's, `render --ui` capturing the window's panels, bad `--at` refused.
//!
//! Run: `WGPU_BACKEND=vulkan cargo test --release --test integration frames::` (lavapipe is enough).
//! Regenerate the golden after looking at it: `UPDATE_SNAPSHOTS=1 cargo test --release --test
//! frames`.

use crate::common::fixtures::{bin, tmp};
use crate::common::gpu::gpu;

use glam::Vec2;
use safe_lirl::headless::FrameSource;
use safe_lirl::render::overlay::{self, FrameGeometry, GhostHud, Hud, HudLevel};
use safe_lirl::render::{Camera, FrameRenderer, MARGIN_SAFE, Scene, Style, TaskMark, decode_png};
use safe_lirl::scenario::{ControllerKind, Scenario};
use std::path::Path;

fn run_ok(args: &[&str]) {
    let out = bin().args(args).output().expect("run the binary");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn png(path: &Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    decode_png(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const W: u32 = 1280;
const H: u32 = 720;

/// A made-up instant with every part of the overlay over `scene`: a ghost, trails, a heading
/// error large enough that the position disk is visibly inside the κ1 circle.
fn example_hud(scene: &Scene) -> Hud {
    let e_trail: Vec<[f64; 2]> = (0..50)
        .map(|i| {
            let a = f64::from(i) * 0.08;
            [0.25 - 0.003 * f64::from(i), 0.1 * a.sin()]
        })
        .collect();
    let z2_trail: Vec<[f64; 2]> = (0..50)
        .map(|i| [0.002 * f64::from(i), -0.001 * f64::from(i)])
        .collect();
    let (e, z2) = ([0.1, 0.1, 0.3], [0.2, -0.08]);
    let (kappa1, kappa2) = (0.5, 0.2);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    Hud {
        t: 16.0,
        task: 1,
        task_names: vec!["circle".into(), "weave".into()],
        controller: "no-barrier".into(),
        ghost: Some(GhostHud {
            name: "proposed".into(),
            rho1: 0.31,
            rho2: 0.12,
        }),
        kappa1,
        kappa2,
        rho1: norm(&e) / kappa1,
        rho2: norm(&z2) / kappa2,
        e,
        z1_rest: 0.3,
        z1_is_e: true,
        e_trail,
        kappa_then: [0.5, 0.2],
        z2,
        z2_trail,
        arm: false,
        geometry: FrameGeometry::of(scene, W, H),
    }
}

/// A scene of grid, scale bar and one task-switch mark, so the golden tests the overlay and
/// hardly the scene's drawing.
fn grid_scene(camera: Camera) -> Scene {
    let mut scene = Scene::new(camera);
    scene.scale_bar = true;
    scene.task_switches = vec![TaskMark {
        at: Vec2::new(-1.0, 0.5),
        t: 10.0,
        task: 1,
    }];
    scene
}

fn px(rgba: &[u8], w: u32, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * w + x) * 4) as usize;
    [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
}

fn close(a: [u8; 4], b: [u8; 4], tol: i32) -> bool {
    (0..3).all(|k| (i32::from(a[k]) - i32::from(b[k])).abs() <= tol)
}

/// The full overlay over a plain grid: a golden, plus the scale bar's label centred over the
/// scene's bar and the (e1, e2) disk measured in pixels against what they claim.
#[test]
fn full_hud_golden_and_its_geometry_in_pixels() {
    let (_g, gpu) = gpu();
    let camera = Camera::new(Vec2::ZERO, 2.5);
    let scene = grid_scene(camera);
    let hud = example_hud(&scene);
    let mut fr = safe_lirl::headless::frame_renderer(gpu, (W, H)).expect("renderer");
    let rgba = fr
        .render(gpu, &scene, Some(&hud), HudLevel::Full, None)
        .expect("render");
    crate::common::golden::check_golden("hud-full", W, H, &rgba);
    let placement = fr.placement().expect("the overlay was placed").clone();
    assert_apart(&placement, "hud-full");
    let none = fr
        .render(gpu, &scene, Some(&hud), HudLevel::None, None)
        .expect("render");

    // The scale bar's label: the overlay's pixels in the band just above the scene's bar are
    // centred on the bar (within 3 px).
    let bar = hud.geometry.layout.scale_bar;
    let (mut n, mut sum_x) = (0.0, 0.0);
    for y in (bar.from_px.y - 28.0) as u32..(bar.from_px.y - 6.0) as u32 {
        for x in 0..(bar.to_px.x + 40.0) as u32 {
            if px(&rgba, W, x, y) != px(&none, W, x, y) && px(&rgba, W, x, y)[0] < 200 {
                n += 1.0;
                sum_x += f64::from(x);
            }
        }
    }
    let mid = 0.5 * f64::from(bar.from_px.x + bar.to_px.x);
    assert!(n > 20.0, "no scale bar label ({n} px)");
    assert!(
        (sum_x / n - mid).abs() <= 3.0,
        "label centred at x = {:.1}, the bar's middle is {mid:.1}",
        sum_x / n
    );
    assert_eq!(overlay::length_label(f64::from(bar.metres)), "1 m");

    // The (e1, e2) inset: the disk √(κ1² − e3²) = 0.4 m drawn in the margin colour around the
    // plane's origin at the plane's scale (its outline's outer edges on the row 20 px above).
    assert!((hud.disk_radius() - 0.4).abs() < 1e-12);
    let [step1, _] = placement.insets.expect("the insets were placed");
    let (centre, k) = overlay::step1_plane(step1, &hud);
    let r = hud.disk_radius() * k;
    let dy = 20.0;
    let y = (centre.y - dy as f32).round() as u32;
    let want = safe_lirl::render::margin_colour(hud.rho1 as f32).0;
    let xs: Vec<u32> = (0..W)
        .filter(|&x| (x as f32 - centre.x).abs() < (r as f32 + 10.0))
        .filter(|&x| close(px(&rgba, W, x, y), want, 30))
        .collect();
    let (Some(lo), Some(hi)) = (xs.first(), xs.last()) else {
        panic!("no disk outline on row {y}");
    };
    let chord = 2.0 * (r * r - dy * dy).sqrt();
    let measured = f64::from(hi - lo + 1);
    assert!(
        (measured - chord).abs() <= 4.0,
        "disk chord {measured} px, expected {chord:.1} px (r = {r:.1} px)"
    );
}

/// `--hud none` is the scene alone, byte for byte what the scene renderer gives; `minimal`
/// draws time and gauges (top left) but no insets (bottom right); full draws the insets.
#[test]
fn hud_none_is_the_scene_alone_and_minimal_leaves_out_the_insets() {
    let (_g, gpu) = gpu();
    let scenario = Scenario::from_toml_str(
        safe_lirl::scenario::PAPER_TOML,
        &["duration=4.0".to_string()],
    )
    .expect("scenario");
    let (sim, _) = safe_lirl::batch::simulate(&scenario, ControllerKind::Proposed);
    let frames = FrameSource::new(&sim, None, (W, H));
    let idx = sim.trace.samples.len() - 1;
    let (scene, hud) = frames.frame(idx);
    let hud = hud.expect("a hud");
    let mut plain = FrameRenderer::new(gpu, W, H).expect("renderer");
    let scene_only = plain.render(gpu, &scene).expect("render");
    let mut fr = safe_lirl::headless::frame_renderer(gpu, (W, H)).expect("renderer");
    let none = fr
        .render(gpu, &scene, Some(&hud), HudLevel::None, None)
        .expect("render");
    assert!(
        none == scene_only,
        "--hud none differs from the scene alone"
    );
    let minimal = fr
        .render(gpu, &scene, Some(&hud), HudLevel::Minimal, None)
        .expect("render");
    let full = fr
        .render(gpu, &scene, Some(&hud), HudLevel::Full, None)
        .expect("render");
    let [i1, i2] = fr
        .placement()
        .and_then(|p| p.insets)
        .expect("insets placed");
    let differs = |a: &[u8], b: &[u8], r: egui::Rect| {
        let mut n = 0;
        for y in r.min.y as u32..r.max.y as u32 {
            for x in r.min.x as u32..r.max.x as u32 {
                n += usize::from(px(a, W, x, y) != px(b, W, x, y));
            }
        }
        n
    };
    let top_left = egui::Rect::from_min_max(egui::pos2(8.0, 8.0), egui::pos2(250.0, 60.0));
    let insets = i1.union(i2);
    assert!(differs(&minimal, &none, top_left) > 500, "minimal: no time");
    assert_eq!(differs(&minimal, &none, insets), 0, "minimal draws insets");
    assert!(differs(&full, &none, insets) > 5000, "full: no insets");
}

/// Every box of `placement` inside its view and none touching another (the scene's own parts
/// included).
fn assert_apart(placement: &overlay::Placement, what: &str) {
    let boxes = placement.boxes();
    for (name, r) in &boxes {
        assert!(
            placement.view.contains_rect(*r),
            "{what}: {name} {r:?} outside the view {:?}",
            placement.view
        );
    }
    for (i, (a, ra)) in boxes.iter().enumerate() {
        for (b, rb) in &boxes[i + 1..] {
            assert!(!ra.intersects(*rb), "{what}: {a} {ra:?} covers {b} {rb:?}");
        }
    }
}

/// The overlay laid out with the window's fonts over a scene with a magnifier, a scale bar and
/// a ghost, at window sizes (one pixel per point, with and without the window's τ-arrows
/// legend) and at `render`'s frame sizes (at their pixels per point), every level: the boxes
/// read back are inside the view and none covers another, and at 1280×720 and larger every
/// box is shown.
#[test]
fn no_overlay_box_covers_another_at_any_size() {
    let ctx = egui::Context::default();
    safe_lirl::ui::fonts::install(&ctx);
    let mut scene = grid_scene(Camera::new(Vec2::ZERO, 2.5));
    scene.magnifier = Some(safe_lirl::render::Magnifier {
        centre: Vec2::new(0.5, 0.0),
        half_height: 0.3,
    });
    let sizes = [
        (1280, 720),
        (960, 540),
        (800, 900),
        (1920, 1080),
        (800, 365),
        (640, 360),
        (480, 360),
        (320, 240),
        (200, 150),
        (90, 60),
    ];
    let arrows = egui::vec2(190.0, 170.0);
    for (w, h) in sizes {
        for (ppp, extra) in [
            (1.0, None),
            (1.0, Some(arrows)),
            (safe_lirl::render::hud_frames::hud_pixels_per_point(h), None),
        ] {
            let mut hud = example_hud(&scene);
            hud.geometry = FrameGeometry::of(&scene, w, h);
            let rect = egui::Rect::from_min_size(
                egui::pos2(465.0, 40.0),
                egui::vec2(w as f32 / ppp, h as f32 / ppp),
            );
            for level in [HudLevel::Minimal, HudLevel::Full] {
                let mut placement = None;
                for _ in 0..2 {
                    let _ = ctx.run_ui(egui::RawInput::default(), |ui| {
                        placement = Some(overlay::paint(ui.painter(), rect, &hud, level, extra));
                    });
                }
                let p = placement.expect("placed");
                let what = format!("{w}×{h} at {ppp} px/pt, {level:?}, extra {extra:?}");
                assert_apart(&p, &what);
                if w >= 1280 && level == HudLevel::Full {
                    assert!(
                        p.info.is_some_and(|(_, short)| !short)
                            && p.insets.is_some()
                            && p.legend.is_some()
                            && p.extra.is_some() == extra.is_some(),
                        "{what}: a box left out: {p:?}"
                    );
                }
            }
        }
    }
}

/// Every glyph the overlay writes is in the window's fonts, which the headless frames use too
/// (missing glyphs panic here).
#[test]
fn every_overlay_glyph_renders() {
    let ctx = egui::Context::default();
    safe_lirl::ui::fonts::install(&ctx);
    ctx.set_missing_glyph_policy(egui::MissingGlyphPolicy::Panic);
    let mut hud = example_hud(&grid_scene(Camera::new(Vec2::ZERO, 2.5)));
    hud.rho1 = f64::NAN;
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0));
    for _ in 0..2 {
        let _ = ctx.run_ui(
            egui::RawInput {
                screen_rect: Some(rect),
                ..Default::default()
            },
            |ui| {
                overlay::paint(ui.painter(), rect, &hud, HudLevel::Full, None);
                overlay::paint(ui.painter(), rect.shrink(300.0), &hud, HudLevel::Full, None);
            },
        );
    }
    assert_eq!(
        overlay::legend_entries(&Style::default(), true).len(),
        overlay::legend_entries(&Style::default(), false).len() + 1,
        "the ghost has its legend line"
    );
    assert_eq!(MARGIN_SAFE, safe_lirl::render::margin_colour(0.0));
}

/// `render --at` frames are the whole-run render's frames at the same instants, pixel for
/// pixel (overlay, ghost and a reached task switch included), and are named t<T>.png.
#[test]
fn at_frames_equal_the_whole_run_render() {
    let whole = tmp("frames", "whole");
    let at = tmp("frames", "at");
    let common = [
        "render",
        "--quiet",
        "--set",
        "duration=22",
        "--size",
        "640x360",
        "--controller",
        "no-barrier",
        "--ghost",
        "proposed",
    ];
    let mut args = common.to_vec();
    let out = whole.to_string_lossy().into_owned();
    args.extend(["--fps", "2", "--frames", "44", "--out", &out]);
    run_ok(&args);
    let mut args = common.to_vec();
    let out = at.to_string_lossy().into_owned();
    args.extend(["--at", "0,3.5,21", "--out", &out]);
    run_ok(&args);
    for (t, frame) in [("0.000", 0), ("3.500", 7), ("21.000", 42)] {
        let a = png(&at.join("frames").join(format!("t{t}.png")));
        let b = png(&whole.join("frames").join(format!("frame_{frame:05}.png")));
        assert_eq!((a.0, a.1), (640, 360));
        assert!(a == b, "t = {t}: --at frame differs from frame {frame}");
    }
    assert!(
        !at.join("figures").exists(),
        "--at writes only the instants"
    );
}

/// `render --ui` writes the whole window: the left panel in egui's panel colour, the scene
/// view with the robot, the plots with curves; not blank.
#[test]
fn render_ui_writes_the_window_with_its_panels() {
    let d = tmp("frames", "ui");
    let out = d.to_string_lossy().into_owned();
    run_ok(&["render", "--quiet", "--at", "12", "--ui", "--out", &out]);
    let (w, h, rgba) = png(&d.join("ui").join("t12.000.png"));
    assert_eq!((w, h), (W, H));
    let panel = egui::Visuals::light().panel_fill;
    let panel = [panel.r(), panel.g(), panel.b(), 255];
    let count = |x0: u32, y0: u32, x1: u32, y1: u32, f: &dyn Fn([u8; 4]) -> bool| {
        let mut n = 0;
        for y in y0..y1 {
            for x in x0..x1 {
                n += usize::from(f(px(&rgba, w, x, y)));
            }
        }
        n
    };
    // The left panel (controls): mostly panel colour, with text on it.
    let left = (10, 40, 300, 700);
    let area = ((left.2 - left.0) * (left.3 - left.1)) as usize;
    let fill = count(left.0, left.1, left.2, left.3, &|p| p == panel);
    let ink = count(left.0, left.1, left.2, left.3, &|p| !close(p, panel, 40));
    assert!(
        fill > area / 2,
        "left panel: {fill} of {area} px in {panel:?}"
    );
    assert!(ink > area / 50, "left panel: only {ink} px of content");
    // The scene view holds the robot (its blue body, under the translucent constraint disk).
    let robot = count(380, 30, w, 390, &|p| {
        i32::from(p[2]) > i32::from(p[0]) + 90 && i32::from(p[2]) > i32::from(p[1]) + 60
    });
    assert!(robot > 50, "no robot in the scene view ({robot} px)");
    // The plots (bottom): coloured curves on the plot backgrounds.
    let curves = count(380, 430, w, h, &|p| {
        let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
        (r - g).abs().max((g - b).abs()).max((r - b).abs()) > 80
    });
    assert!(curves > 300, "no curves in the plots ({curves} px)");
}

/// Bad `--at`: negative, past the end, not a number, NaN, the same millisecond twice, and
/// `--ui` without `--at`: one line, exit 2, nothing written.
#[test]
fn bad_instants_are_refused_before_any_work() {
    let d = tmp("frames", "bad");
    let out = d.join("o");
    let out = out.to_string_lossy().into_owned();
    for (at, needle) in [
        ("-1", "--at `-1`"),
        ("51", "--at `51`"),
        ("NaN", "--at `NaN`"),
        ("abc", "--at `abc`"),
        ("3,3.0001", "same millisecond"),
    ] {
        let o = bin()
            .args(["render", "--at", at, "--out", &out])
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--at {at}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "--at {at}: {err}");
        assert!(err.contains(needle), "--at {at}: `{needle}` not in {err}");
        assert!(!Path::new(&out).exists(), "--at {at} wrote {out}");
    }
    let o = bin()
        .args(["render", "--ui", "--out", &out])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--at"));
}

/// Benchmark (ignored by default): median time to render and read back a 1280×720 frame of
/// the paper run at t = 16 s with each overlay level, on this adapter. Run with
/// `WGPU_BACKEND=vulkan cargo test --release --test integration -- --ignored --nocapture
/// frames::bench`.
#[test]
#[ignore = "a benchmark; run it on purpose"]
fn bench_overlay_levels() {
    let (_g, gpu) = gpu();
    let scenario = Scenario::from_toml_str(
        safe_lirl::scenario::PAPER_TOML,
        &["duration=16.0".to_string()],
    )
    .expect("scenario");
    let (sim, _) = safe_lirl::batch::simulate(&scenario, ControllerKind::Proposed);
    let frames = FrameSource::new(&sim, None, (W, H));
    let (scene, hud) = frames.frame(sim.trace.samples.len() - 1);
    let mut fr = safe_lirl::headless::frame_renderer(gpu, (W, H)).expect("renderer");
    for level in overlay::HudLevel::ALL {
        let mut times: Vec<f64> = (0..25)
            .map(|_| {
                let t = std::time::Instant::now();
                let _ = fr
                    .render(gpu, &scene, hud.as_ref(), level, None)
                    .expect("render");
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "--hud {}: median {:.1} ms per 1280x720 frame (render + readback, 25 frames, {})",
            level.name(),
            times[times.len() / 2],
            gpu.adapter_summary()
        );
    }
}

/// The window's overlay selector sets what its scene view draws (the same levels as `--hud`).
#[test]
fn the_window_overlay_selector_sets_the_level() {
    use egui_kittest::kittest::Queryable;
    let scenario = Scenario::from_toml_str(safe_lirl::scenario::PAPER_TOML, &[]).expect("paper");
    let app = safe_lirl::ui::App::new(scenario, ControllerKind::Proposed);
    assert_eq!(app.view.hud, HudLevel::Full, "full by default");
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 720.0))
        .build_ui_state(|ui, app: &mut safe_lirl::ui::App| app.ui(ui), app);
    h.run();
    let button = egui::accesskit::Role::Button;
    h.get_by_role_and_label(button, "minimal").click();
    h.run();
    assert_eq!(h.state().view.hud, HudLevel::Minimal);
    h.get_by_role_and_label(button, "none").click();
    h.run();
    assert_eq!(h.state().view.hud, HudLevel::None);
}
