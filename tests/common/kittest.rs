//! The kittest harness the UI suites share (`tests/ui.rs`, `tests/lessons.rs`): one wgpu device
//! per test binary, egui-wgpu render states on it, the whole app in a harness, the scene drawn
//! into its egui texture as the window does, and the paper scenario with `--set` overrides.

use egui::mutex::RwLock;
use egui_kittest::Harness;
use safe_lirl::render::GpuContext;
use safe_lirl::ui::App;
use safe_lirl::ui::scene_view::SceneView;
use std::sync::Arc;

/// The test binary's one GPU device (lavapipe without a GPU): [`super::gpu::context`].
pub fn gpu() -> &'static GpuContext {
    super::gpu::context()
}

/// A fresh egui-wgpu render state on the shared device.
pub fn render_state() -> egui_wgpu::RenderState {
    let g = gpu();
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let renderer =
        egui_wgpu::Renderer::new(&g.device, format, egui_wgpu::RendererOptions::PREDICTABLE);
    egui_wgpu::RenderState {
        adapter: g.adapter.clone(),
        available_adapters: vec![g.adapter.clone()],
        instance: g.instance.clone(),
        device: g.device.clone(),
        queue: g.queue.clone(),
        target_format: format,
        renderer: Arc::new(RwLock::new(renderer)),
    }
}

/// The app's whole UI in a harness of `size` points (1 pixel per point), and the render state
/// its scene texture lives in.
pub fn harness_sized(
    app: App,
    size: egui::Vec2,
) -> (Harness<'static, App>, egui_wgpu::RenderState) {
    let rs = render_state();
    let h = Harness::builder()
        .with_size(size)
        .with_pixels_per_point(1.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            rs.clone(),
        ))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), app);
    (h, rs)
}

/// The app's whole UI in a 1280×720 harness.
pub fn harness(app: App) -> (Harness<'static, App>, egui_wgpu::RenderState) {
    harness_sized(app, egui::vec2(1280.0, 720.0))
}

/// Draw the app's scene into its egui texture (what the window does each frame).
pub fn draw_scene(
    h: &mut Harness<'static, App>,
    rs: &egui_wgpu::RenderState,
    view: &mut SceneView,
) {
    let mut encoder = rs
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    view.update(
        &rs.device,
        &rs.queue,
        &mut encoder,
        &mut rs.renderer.write(),
        h.state_mut(),
        1.0,
    );
    rs.queue.submit([encoder.finish()]);
}

/// Every overlay box (by name, as the scene view last drew them) inside the scene view
/// `scene`, and none touching another.
pub fn assert_overlay_apart(boxes: &[(&'static str, egui::Rect)], scene: egui::Rect, what: &str) {
    assert!(!boxes.is_empty(), "{what}: no overlay box drawn");
    for (name, r) in boxes {
        assert!(
            scene.contains_rect(*r),
            "{what}: {name} {r:?} outside the scene view {scene:?}"
        );
    }
    for (i, (a, ra)) in boxes.iter().enumerate() {
        for (b, rb) in &boxes[i + 1..] {
            assert!(!ra.intersects(*rb), "{what}: {a} {ra:?} covers {b} {rb:?}");
        }
    }
}

/// No two pieces of text of the harness's last frame overlap
/// ([`safe_lirl::ui::text_readback`]): tick labels, plot titles, the overlay's and the arrows'
/// words alike.
pub fn assert_texts_apart(output: &egui::FullOutput, what: &str) {
    use safe_lirl::ui::text_readback::{overlapping_texts, visible_texts};
    let texts = visible_texts(&output.shapes);
    assert!(texts.len() > 20, "{what}: only {} texts drawn", texts.len());
    let over = overlapping_texts(&texts);
    assert!(over.is_empty(), "{what}: text over text: {over:?}");
}
