//! The winit application around [`crate::ui::App`], written once for every platform. Each
//! frame: advance the simulation clock, run the egui panels, draw the scene straight into its
//! rectangle of the surface (through an sRGB view; into a texture where there is none), draw
//! egui over it (the panels around, the overlay on top), present.
//!
//! What differs between the native window and the browser canvas is a [`Host`] (as eframe
//! keeps its native and browser runners behind one app trait): the window's attributes, how the
//! GPU is created (at once or asynchronously), how errors read and are shown, and the work
//! after each frame (screenshots and exports natively; the status line, downloads and the link
//! in the browser). The hosts are `crate::native` and the wasm entry module; this runner names
//! neither.

use crate::clock::Instant;
use crate::profile::{FrameTimes, Part, Profile, Stopwatch};
use crate::render::GpuContext;
use crate::render::gpu::{encode_egui, upload_egui_textures};
use crate::render::timestamps::PassTimer;
use crate::ui::App;
use crate::ui::scene_view::SceneView;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoopProxy};
use winit::window::{Window, WindowAttributes, WindowId};

/// What a platform provides to the runner.
pub trait Host {
    /// The window's attributes (a size natively, the page's canvas in the browser), given the
    /// common ones (the title).
    fn window_attributes(&self, attrs: WindowAttributes) -> WindowAttributes;

    /// Create the GPU on `window` with [`Gfx::new`] and send the result through `proxy` as
    /// [`UserEvent::Gfx`], at once or later.
    fn create_gfx(
        &self,
        event_loop: &ActiveEventLoop,
        window: Arc<Window>,
        ctx: egui::Context,
        proxy: EventLoopProxy<UserEvent>,
    );

    /// The user's message for a GPU that could not start, in the platform's terms.
    fn describe(&self, error: &GfxError) -> String;

    /// Show an error that stops the app (the native runner returns it instead).
    fn show_error(&self, message: &str);

    /// Work after each presented frame (`frames` counts them from 1): the app's requests
    /// (screenshots, exports), status for the page.
    fn after_frame(&mut self, app: &mut App, gpu: &GpuContext, frames: u64);
}

/// Events the runner sends itself: the GPU is ready (created asynchronously in the browser).
pub enum UserEvent {
    Gfx(Result<Gfx, GfxError>),
}

/// Why the GPU did not start.
#[derive(Debug)]
pub enum GfxError {
    /// No drawing surface on the window.
    Surface(String),
    /// No adapter for the surface.
    Adapter(String),
    /// Anything else (a device, a surface format), already worded for the user.
    Other(String),
}

/// Everything that needs the window and the GPU.
pub struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    egui_renderer: egui_wgpu::Renderer,
    egui_state: egui_winit::State,
    scene: SceneView,
    /// The sRGB view of the surface the scene is drawn into, under egui's pass; `None` where
    /// the adapter cannot view the surface so (WebGL2), and the scene goes through a texture.
    /// (Drawn into the surface's own, non-sRGB format, the scene's translucent shapes would
    /// blend in gamma space: other colours than the texture's and `render`'s.)
    scene_format: Option<wgpu::TextureFormat>,
    /// The scene view's pass and egui's pass timed on the GPU while profiling, where the
    /// adapter has timestamp queries.
    timer: Option<PassTimer>,
}

/// The window's event handler on a host `H`.
pub struct Runner<H: Host> {
    host: H,
    app: App,
    ctx: egui::Context,
    gfx: Option<Gfx>,
    proxy: EventLoopProxy<UserEvent>,
    /// The window is being created (in the browser the GPU arrives later as a user event).
    starting: bool,
    /// Why the window could not start (reported after the loop ends).
    pub error: Option<String>,
    last_frame: Option<Instant>,
    frames: u64,
    /// Close after this many seconds of wall time and report frame times (benchmarks).
    pub exit_after: Option<f64>,
    opened: Option<Instant>,
    /// Wall time between frames (ms), once the window is up.
    frame_times: Vec<f64>,
    sim_start: f64,
    /// Profile this many frames (after the first two), print the table and close
    /// (`gui --profile-frames N`).
    pub profile_frames: Option<usize>,
    /// The frames profiled so far.
    profile: Profile,
    /// When egui asked to be drawn again (a tooltip, an animation), if it has not been.
    repaint_at: Option<Instant>,
}

impl<H: Host> Runner<H> {
    pub fn new(host: H, app: App, proxy: EventLoopProxy<UserEvent>) -> Runner<H> {
        Runner {
            host,
            app,
            ctx: egui::Context::default(),
            gfx: None,
            proxy,
            starting: false,
            error: None,
            last_frame: None,
            frames: 0,
            exit_after: None,
            opened: None,
            frame_times: Vec::new(),
            sim_start: 0.0,
            profile_frames: None,
            profile: Profile::new(),
            repaint_at: None,
        }
    }

    /// The `--profile-frames` table, once that many frames were drawn.
    pub fn profile_table(&self) -> Option<String> {
        let n = self.profile_frames?;
        (self.profile.len() >= n).then(|| self.profile.table())
    }

    /// Whether the next frame must follow at once: the clock runs (the run moves on every
    /// frame), a benchmark or profile is running, or egui asked for it without delay. Else
    /// the window waits for input (or for egui's requested time).
    fn wants_next_frame(&self) -> bool {
        self.app.run.playing()
            || self.exit_after.is_some()
            || self.profile_frames.is_some()
            || self.repaint_at.is_some_and(|at| at <= Instant::now())
    }

    /// Frame-time report of a benchmark run: frames, mean and 95th percentile frame time,
    /// simulated time per wall time.
    pub fn report(&self) -> Option<String> {
        let opened = self.opened?;
        let mut ft = self.frame_times.clone();
        if ft.is_empty() {
            return None;
        }
        ft.sort_by(f64::total_cmp);
        let mean = ft.iter().sum::<f64>() / ft.len() as f64;
        let at = |q: f64| ft[((ft.len() as f64 * q) as usize).min(ft.len() - 1)];
        let (median, p95) = (at(0.5), at(0.95));
        let wall = opened.elapsed().as_secs_f64();
        Some(format!(
            "frames: {} in {wall:.1} s, frame time median {median:.1} ms, mean {mean:.1} ms, p95 {p95:.1} ms; simulated {:.1} s → {:.1} s ({:.2}× real time); {}",
            ft.len(),
            self.sim_start,
            self.app.run.sim().time(),
            (self.app.run.sim().time() - self.sim_start) / wall,
            self.app
                .view
                .adapter
                .as_ref()
                .map(crate::render::gpu::adapter_summary)
                .unwrap_or_default()
        ))
    }

    /// Create the window, then (through the host) the GPU on it.
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let attrs = self.host.window_attributes(
            Window::default_attributes().with_title("safe-lirl — safe lifelong integral RL"),
        );
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        self.host
            .create_gfx(event_loop, window, self.ctx.clone(), self.proxy.clone());
        Ok(())
    }
}

impl Gfx {
    /// The surface, adapter, device and renderers for `window` on `instance`.
    pub async fn new(
        window: Arc<Window>,
        instance: wgpu::Instance,
        ctx: egui::Context,
    ) -> Result<Gfx, GfxError> {
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GfxError::Surface(e.to_string()))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| GfxError::Adapter(e.to_string()))?;
        let gpu = GpuContext::request(instance, adapter)
            .await
            .map_err(|e| GfxError::Other(e.to_string()))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui blends in gamma space: prefer a non-sRGB surface format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| {
                GfxError::Other("the surface supports no format on this adapter".to_string())
            })?;
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| {
                GfxError::Other("the surface is not supported by this adapter".to_string())
            })?;
        config.format = format;
        let srgb = format.add_srgb_suffix();
        let scene_format = (srgb != format
            && gpu
                .adapter
                .get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::SURFACE_VIEW_FORMATS))
        .then_some(srgb);
        config.view_formats = std::iter::once(format).chain(scene_format).collect();
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let egui_renderer =
            // No dithering: on a software rasterizer it is a per-pixel cost for no visible gain.
            egui_wgpu::Renderer::new(
                &gpu.device,
                format,
                egui_wgpu::RendererOptions {
                    dithering: false,
                    ..Default::default()
                },
            );
        let egui_state = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let scene = match scene_format {
            Some(f) => SceneView::with_format(&gpu.device, f),
            None => SceneView::new(&gpu.adapter, &gpu.device),
        };
        let timer = PassTimer::new(&gpu.device);
        Ok(Gfx {
            window,
            surface,
            config,
            gpu,
            egui_renderer,
            egui_state,
            scene,
            scene_format,
            timer,
        })
    }
}

impl<H: Host> Runner<H> {
    fn frame(&mut self) {
        let Some(g) = &mut self.gfx else {
            return;
        };
        let now = Instant::now();
        let wall_dt = self
            .last_frame
            .map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        if wall_dt > 0.0 {
            let ms = wall_dt * 1e3;
            self.app.view.frame_ms =
                Some(self.app.view.frame_ms.map_or(ms, |m| 0.9 * m + 0.1 * ms));
            if self.exit_after.is_some() && self.frames > 2 {
                self.frame_times.push(ms);
            }
        }
        // The parts are timed (and the GPU waited for) while profiling, or while the status
        // bar shows the breakdown.
        let profiling = self.profile_frames.is_some() || self.app.view.frame_breakdown.is_some();
        let mut times = FrameTimes::default();
        let mut clock = Stopwatch::start();
        self.app.run.advance(wall_dt);
        clock.lap(&mut times, Part::Sim);

        let input = g.egui_state.take_egui_input(&g.window);
        let app = &mut self.app;
        let output = self.ctx.run_ui(input, |ui| app.ui(ui));
        g.egui_state
            .handle_platform_output(&g.window, output.platform_output);
        self.repaint_at = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .and_then(|v| now.checked_add(v.repaint_delay));
        let ppp = output.pixels_per_point;
        // The page's status reports text drawn over text, for its layout test.
        #[cfg(target_arch = "wasm32")]
        {
            use crate::ui::text_readback::{overlapping_texts, visible_texts};
            self.app.view.text_overlaps = overlapping_texts(&visible_texts(&output.shapes));
        }
        clock.lap(&mut times, Part::Layout);
        let prims = self.ctx.tessellate(output.shapes, ppp);
        clock.lap(&mut times, Part::Tessellate);

        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => f,
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => {
                g.surface.configure(&g.gpu.device, &g.config);
                f
            }
            _ => {
                g.surface.configure(&g.gpu.device, &g.config);
                g.window.request_redraw();
                return;
            }
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let device = &g.gpu.device;
        let queue = &g.gpu.queue;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        let mut timer = g.timer.as_mut().filter(|_| profiling);
        if let Some(t) = timer.as_deref_mut() {
            t.mark(&mut encoder);
        }
        let surface_size = [g.config.width, g.config.height];
        let drawn = match g.scene_format {
            Some(format) => {
                let srgb_view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(format),
                    ..Default::default()
                });
                g.scene.draw_on_surface(
                    device,
                    queue,
                    &mut encoder,
                    &srgb_view,
                    surface_size,
                    &mut self.app,
                    ppp,
                )
            }
            None => {
                g.scene.update(
                    device,
                    queue,
                    &mut encoder,
                    &mut g.egui_renderer,
                    &mut self.app,
                    ppp,
                );
                false
            }
        };
        if let Some(t) = timer.as_deref_mut() {
            t.mark(&mut encoder);
        }
        clock.lap(&mut times, Part::Scene);
        upload_egui_textures(&mut g.egui_renderer, device, queue, &output.textures_delta);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: surface_size,
            pixels_per_point: ppp,
        };
        // egui's pass draws over the scene where the scene pass drew (and cleared) the surface.
        let load = if drawn {
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
        };
        let user = encode_egui(
            &mut g.egui_renderer,
            device,
            queue,
            &mut encoder,
            &view,
            load,
            &prims,
            &screen,
        );
        let timed = timer.as_deref_mut().is_some_and(|t| t.finish(&mut encoder));
        clock.lap(&mut times, Part::Upload);
        queue.submit(user.into_iter().chain([encoder.finish()]));
        g.window.pre_present_notify();
        queue.present(frame);
        if profiling {
            // Only while profiling: the frame's GPU work, finished (it overlaps the next
            // frame's CPU work otherwise).
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            if let Some(t) = timer.filter(|_| timed) {
                times.passes = t.read(device, queue);
            }
            clock.lap(&mut times, Part::Gpu);
            if self.app.view.frame_breakdown.is_some() {
                self.app.view.frame_breakdown = Some(times);
            }
            if self.profile_frames.is_some() && self.frames > 2 {
                let interval = (wall_dt > 0.0).then_some(wall_dt * 1e3);
                self.profile.push(times, interval);
            }
        }
        #[expect(
            clippy::iter_over_hash_type,
            reason = "freeing textures does not depend on their order"
        )]
        for id in &output.textures_delta.free {
            g.egui_renderer.free_texture(id);
        }
        self.frames += 1;
        self.host.after_frame(&mut self.app, &g.gpu, self.frames);
    }
}

impl<H: Host> ApplicationHandler<UserEvent> for Runner<H> {
    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // egui asked to be drawn again later (a tooltip's delay, a blinking cursor): wake then.
        match self.repaint_at {
            Some(at) if at <= Instant::now() => {
                self.repaint_at = None;
                if let Some(g) = &self.gfx {
                    g.window.request_redraw();
                }
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(at) => event_loop.set_control_flow(ControlFlow::WaitUntil(at)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }

    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() || self.starting {
            return;
        }
        self.starting = true;
        if let Err(e) = self.start(event_loop) {
            self.fail(event_loop, e);
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::Gfx(Ok(g)) => {
                self.app.view.adapter = Some(g.gpu.adapter.get_info());
                self.opened = Some(Instant::now());
                self.sim_start = self.app.run.sim().time();
                log::info!("window on {}", g.gpu.adapter_summary());
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            UserEvent::Gfx(Err(e)) => {
                let message = self.host.describe(&e);
                self.fail(event_loop, message);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = &mut self.gfx else {
            return;
        };
        let response = g.egui_state.on_window_event(&g.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                g.config.width = size.width.max(1);
                g.config.height = size.height.max(1);
                g.surface.configure(&g.gpu.device, &g.config);
                g.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                self.frame();
                if let (Some(limit), Some(opened)) = (self.exit_after, self.opened)
                    && opened.elapsed().as_secs_f64() > limit
                {
                    event_loop.exit();
                }
                if self.profile_table().is_some() {
                    event_loop.exit();
                }
                if self.wants_next_frame()
                    && let Some(g) = &self.gfx
                {
                    g.window.request_redraw();
                } else {
                    // Paused and idle: a frame costs nothing until something changes.
                    self.last_frame = None;
                }
            }
            _ => {
                if response.repaint {
                    g.window.request_redraw();
                }
            }
        }
    }
}

impl<H: Host> Runner<H> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: String) {
        self.host.show_error(&e);
        self.error = Some(e);
        event_loop.exit();
    }
}
