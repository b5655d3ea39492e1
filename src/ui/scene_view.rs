//! The wgpu scene in the scene view: the [`SceneRenderer`] draws the app's [`Scene`] at the
//! view's size either straight into its rectangle of the window's surface, under egui's pass
//! (the native window and the WebGPU canvas, [`SceneView::draw_on_surface`]), or into a
//! texture that egui-wgpu shows as an image (the UI tests and WebGL2, [`SceneView::update`]).
//! [`show`] lays the view out and turns the pointer into camera moves: scroll (or pinch,
//! ctrl-scroll) zooms about the cursor, a drag on empty space pans, a double click goes back to
//! the fit or follow view. A drag that starts on the robot ([`App::hit_robot`]) does not pan: it
//! is reserved for pushing the robot ([`crate::ui::ViewState::robot_drag`] is set while it
//! lasts).
//!
//! [`Scene`]: crate::render::Scene

use super::App;
use super::state::scene::SceneImage;
use crate::render::{FrameRenderer, GpuContext, SCENE_FORMAT, SceneRenderer, encode_png};
use glam::Vec2;

/// Zoom per point of scroll (a mouse wheel's notch is about 50 points: ×1.16).
const ZOOM_PER_POINT: f32 = 0.003;

/// The scene view in the central panel: its rectangle, the scene's texture where it is one
/// (nothing where the scene is on the surface beneath), and its pointer input.
pub fn show(app: &mut App, ui: &mut egui::Ui) {
    let size = ui.available_size();
    let ppp = ui.ctx().pixels_per_point();
    let px = [
        (size.x * ppp).round().max(1.0) as u32,
        (size.y * ppp).round().max(1.0) as u32,
    ];
    app.view.scene_size_px = px;
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    app.view.scene_rect = Some(rect);
    match app.view.scene_image {
        SceneImage::Texture(id) => {
            egui::Image::new(egui::load::SizedTexture::new(id, size)).paint_at(ui, rect);
        }
        SceneImage::Surface => {}
        SceneImage::Waiting => {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "scene: waiting for the renderer",
                egui::FontId::proportional(14.0),
                ui.visuals().text_color(),
            );
        }
    }
    let to_px = |p: egui::Pos2| Vec2::new((p.x - rect.min.x) * ppp, (p.y - rect.min.y) * ppp);
    let aspect = px[0] as f32 / px[1] as f32;
    if response.hovered()
        && let Some(pos) = response.hover_pos()
    {
        let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta().y, i.zoom_delta()));
        let factor = pinch * (scroll * ZOOM_PER_POINT).exp();
        if factor != 1.0 {
            let camera = app.camera(aspect);
            let cursor = camera.pixel_to_world(to_px(pos), px[0], px[1]);
            app.view.camera.zoom_about(camera, cursor, factor);
        }
    }
    if response.drag_started() {
        let origin = ui.input(|i| i.pointer.press_origin());
        app.view.robot_drag = origin.is_some_and(|o| app.hit_robot(to_px(o), px));
    }
    super::push::scene_input(app, ui, &response, rect, px);
    if response.dragged() && !app.view.robot_drag {
        let d = response.drag_delta() * ppp;
        let camera = app.camera(aspect);
        app.view
            .camera
            .pan_pixels(camera, Vec2::new(d.x, d.y), px[1]);
    }
    if response.drag_stopped() {
        app.view.robot_drag = false;
    }
    if response.double_clicked() {
        app.view.camera.reset();
    }
}

struct Target {
    /// The view the scene is drawn through (egui holds the texture's own view).
    draw_view: wgpu::TextureView,
    size: [u32; 2],
    id: egui::TextureId,
}

/// The scene renderer and, drawing into a texture, its egui texture.
pub struct SceneView {
    renderer: SceneRenderer,
    target: Option<Target>,
}

impl SceneView {
    /// A scene view that draws into an egui texture ([`Self::update`]). egui reads a texture's
    /// bytes as sRGB-encoded values, so the texture is stored as `Rgba8Unorm` and, where the
    /// adapter has texture view formats (`DownlevelFlags::VIEW_FORMATS`: all but GL), drawn
    /// through an `Rgba8UnormSrgb` view: blended in linear light and encoded on store, the
    /// pixels of `render`'s frames. On GL (WebGL2) the scene's shader encodes them itself, so
    /// only the translucent shapes blend differently (in gamma space). (An sRGB texture, as
    /// before, was decoded by the sampler and shown as if still encoded: every colour darker.)
    pub fn new(adapter: &wgpu::Adapter, device: &wgpu::Device) -> SceneView {
        let view_formats = adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::VIEW_FORMATS);
        let format = if view_formats {
            SCENE_FORMAT
        } else {
            SCENE_FORMAT.remove_srgb_suffix()
        };
        Self::with_format(device, format)
    }

    /// A scene view that draws through views of `format`: for [`Self::draw_on_surface`], the
    /// sRGB view of the window's surface.
    pub fn with_format(device: &wgpu::Device, format: wgpu::TextureFormat) -> SceneView {
        SceneView {
            renderer: SceneRenderer::new(device, format),
            target: None,
        }
    }

    /// Draw the app's scene into the scene view's rectangle of the window's `surface` (of
    /// `surface_size` pixels) as its last layout placed it, clearing the rest of the surface:
    /// egui's pass then loads the surface and draws the panels around it and the overlay over
    /// it. False (nothing recorded) before the first layout, or when the view lies outside the
    /// surface; egui's pass must clear then.
    #[expect(
        clippy::too_many_arguments,
        reason = "the device, the frame's encoder, the surface and its size, the app and the scale"
    )]
    pub fn draw_on_surface(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        surface: &wgpu::TextureView,
        surface_size: [u32; 2],
        app: &mut App,
        pixels_per_point: f32,
    ) -> bool {
        let Some(rect) = app.view.scene_rect else {
            return false;
        };
        let origin = [
            (rect.min.x * pixels_per_point).round().max(0.0) as u32,
            (rect.min.y * pixels_per_point).round().max(0.0) as u32,
        ];
        let fits = |k: usize| origin[k] < surface_size[k];
        if !fits(0) || !fits(1) {
            return false;
        }
        let size = [
            app.view.scene_size_px[0].clamp(1, surface_size[0] - origin[0]),
            app.view.scene_size_px[1].clamp(1, surface_size[1] - origin[1]),
        ];
        draw(
            &mut self.renderer,
            device,
            queue,
            encoder,
            surface,
            origin,
            size,
            app,
            pixels_per_point,
        );
        app.view.scene_image = SceneImage::Surface;
        true
    }

    /// Draw the app's scene at the size its last layout asked for into `encoder`, (re)register
    /// the texture with egui and hand its id to the app.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        egui_renderer: &mut egui_wgpu::Renderer,
        app: &mut App,
        pixels_per_point: f32,
    ) {
        let max = device.limits().max_texture_dimension_2d;
        let size = [
            app.view.scene_size_px[0].clamp(1, max),
            app.view.scene_size_px[1].clamp(1, max),
        ];
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("scene view"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: SCENE_FORMAT.remove_srgb_suffix(),
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[self.renderer.format()],
            });
            // egui samples the stored bytes; the scene is drawn through a view of its format.
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let draw_view = texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(self.renderer.format()),
                ..Default::default()
            });
            let id = match &self.target {
                Some(old) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        device,
                        &view,
                        wgpu::FilterMode::Linear,
                        old.id,
                    );
                    old.id
                }
                None => {
                    egui_renderer.register_native_texture(device, &view, wgpu::FilterMode::Linear)
                }
            };
            self.target = Some(Target {
                draw_view,
                size,
                id,
            });
        }
        let Some(target) = &self.target else {
            return;
        };
        draw(
            &mut self.renderer,
            device,
            queue,
            encoder,
            &target.draw_view,
            [0, 0],
            size,
            app,
            pixels_per_point,
        );
        app.view.scene_image = SceneImage::Texture(target.id);
    }

    /// Render the app's scene off-screen at the view's size (at least 2×2) as PNG bytes.
    pub fn screenshot_png(gpu: &GpuContext, app: &mut App) -> anyhow::Result<Vec<u8>> {
        let [w, h] = app.view.scene_size_px;
        let (w, h) = (w.max(2), h.max(2));
        let mut frames = FrameRenderer::new(gpu, w, h)?;
        let scene = app.scene(w as f32 / h as f32);
        let rgba = frames.render(gpu, &scene)?;
        Ok(encode_png(w, h, &rgba)?)
    }
}

/// The app's scene, `size` pixels at `origin` of `view`, and the geometry the overlay reads.
#[expect(
    clippy::too_many_arguments,
    reason = "the common part of `SceneView::update` and `SceneView::draw_on_surface`"
)]
fn draw(
    renderer: &mut SceneRenderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    origin: [u32; 2],
    size: [u32; 2],
    app: &mut App,
    pixels_per_point: f32,
) {
    let mut scene = app.scene(size[0] as f32 / size[1] as f32);
    scene.style.scale_widths(pixels_per_point);
    renderer.draw_at(
        device,
        queue,
        encoder,
        view,
        (origin[0], origin[1]),
        (size[0], size[1]),
        &scene,
    );
    app.view.scene_geometry = Some(crate::render::overlay::FrameGeometry::of(
        &scene, size[0], size[1],
    ));
}
