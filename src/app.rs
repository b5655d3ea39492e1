//! The winit application around [`crate::ui::App`]: a native window here, the canvas in the
//! browser build. Each frame: advance the simulation clock, run the egui panels, draw the scene
//! into its texture, draw egui onto the surface, present.

use crate::render::gpu::{encode_egui, upload_egui_textures};
use crate::render::{GpuContext, no_adapter_message};
use crate::ui::App;
use crate::ui::scene_view::SceneView;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

/// Events the runner sends itself: the GPU is ready (created asynchronously in the browser).
pub enum UserEvent {
    Gfx(Result<Gfx, String>),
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
}

/// The window's event handler.
pub struct Runner {
    app: App,
    ctx: egui::Context,
    gfx: Option<Gfx>,
    proxy: EventLoopProxy<UserEvent>,
    /// The window is being created (in the browser the GPU arrives later as a user event).
    starting: bool,
    /// Why the window could not start (reported after the loop ends).
    pub error: Option<String>,
    last_frame: Option<web_time::Instant>,
    frames: u64,
    /// Close after this many seconds of wall time and report frame times (benchmarks).
    exit_after: Option<f64>,
    opened: Option<web_time::Instant>,
    /// Wall time between frames (ms), once the window is up.
    frame_times: Vec<f64>,
    sim_start: f64,
}

impl Runner {
    pub fn new(app: App, proxy: EventLoopProxy<UserEvent>) -> Runner {
        Runner {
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
        }
    }

    /// Frame-time report of a benchmark run: frames, mean and 95th percentile frame time,
    /// simulated time per wall time.
    #[cfg(not(target_arch = "wasm32"))]
    fn report(&self) -> Option<String> {
        let opened = self.opened?;
        let mut ft = self.frame_times.clone();
        if ft.is_empty() {
            return None;
        }
        ft.sort_by(f64::total_cmp);
        let mean = ft.iter().sum::<f64>() / ft.len() as f64;
        let p95 = ft[((ft.len() as f64 * 0.95) as usize).min(ft.len() - 1)];
        let wall = opened.elapsed().as_secs_f64();
        Some(format!(
            "frames: {} in {wall:.1} s, frame time mean {mean:.1} ms, p95 {p95:.1} ms; simulated {:.1} s → {:.1} s ({:.2}× real time); {}",
            ft.len(),
            self.sim_start,
            self.app.sim.time(),
            (self.app.sim.time() - self.sim_start) / wall,
            self.app
                .adapter
                .as_ref()
                .map(crate::render::gpu::adapter_summary)
                .unwrap_or_default()
        ))
    }

    fn attributes() -> winit::window::WindowAttributes {
        let attrs =
            Window::default_attributes().with_title("safe-lirl — safe lifelong integral RL");
        #[cfg(not(target_arch = "wasm32"))]
        let attrs = attrs.with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0));
        #[cfg(target_arch = "wasm32")]
        let attrs = {
            use winit::platform::web::WindowAttributesExtWebSys;
            attrs.with_canvas(crate::web::canvas())
        };
        attrs
    }

    /// Create the window, then the GPU on it: at once natively, asynchronously in the browser
    /// (the result arrives as [`UserEvent::Gfx`]).
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let window = Arc::new(
            event_loop
                .create_window(Self::attributes())
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let ctx = self.ctx.clone();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let instance =
                wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                    Box::new(event_loop.owned_display_handle()),
                ));
            let gfx = pollster::block_on(Gfx::new(window, instance, ctx));
            let _ = self.proxy.send_event(UserEvent::Gfx(gfx));
        }
        #[cfg(target_arch = "wasm32")]
        {
            let proxy = self.proxy.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
                desc.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
                let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
                let gfx = Gfx::new(window, instance, ctx).await;
                let _ = proxy.send_event(UserEvent::Gfx(gfx));
            });
        }
        Ok(())
    }
}

/// Why there is no adapter, in the platform's terms.
fn adapter_missing(detail: &str) -> String {
    if cfg!(target_arch = "wasm32") {
        format!(
            "this browser offers neither WebGPU nor WebGL2 to draw with (wgpu: {detail}); try \
             a current Chrome, Edge or Firefox with hardware acceleration on"
        )
    } else {
        no_adapter_message(detail)
    }
}

impl Gfx {
    async fn new(
        window: Arc<Window>,
        instance: wgpu::Instance,
        ctx: egui::Context,
    ) -> Result<Gfx, String> {
        let surface = instance.create_surface(window.clone()).map_err(|e| {
            if cfg!(target_arch = "wasm32") {
                adapter_missing(&e.to_string())
            } else {
                format!("cannot create a drawing surface: {e}")
            }
        })?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| adapter_missing(&e.to_string()))?;
        let gpu = GpuContext::request(instance, adapter)
            .await
            .map_err(|e| e.to_string())?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui blends in gamma space: prefer a non-sRGB surface format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| "the surface supports no format on this adapter".to_string())?;
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| "the surface is not supported by this adapter".to_string())?;
        config.format = format;
        config.view_formats = vec![format];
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
        let scene = SceneView::new(&gpu.device);
        Ok(Gfx {
            window,
            surface,
            config,
            gpu,
            egui_renderer,
            egui_state,
            scene,
        })
    }
}

impl Runner {
    fn frame(&mut self) {
        let Some(g) = &mut self.gfx else {
            return;
        };
        let now = web_time::Instant::now();
        let wall_dt = self
            .last_frame
            .map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        if wall_dt > 0.0 {
            let ms = wall_dt * 1e3;
            self.app.frame_ms = Some(self.app.frame_ms.map_or(ms, |m| 0.9 * m + 0.1 * ms));
            if self.exit_after.is_some() && self.frames > 2 {
                self.frame_times.push(ms);
            }
        }
        self.app.advance(wall_dt);

        let input = g.egui_state.take_egui_input(&g.window);
        let app = &mut self.app;
        let output = self.ctx.run_ui(input, |ui| app.ui(ui));
        g.egui_state
            .handle_platform_output(&g.window, output.platform_output);
        let ppp = output.pixels_per_point;
        let prims = self.ctx.tessellate(output.shapes, ppp);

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
        g.scene.update(
            device,
            queue,
            &mut encoder,
            &mut g.egui_renderer,
            &mut self.app,
            ppp,
        );
        upload_egui_textures(&mut g.egui_renderer, device, queue, &output.textures_delta);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [g.config.width, g.config.height],
            pixels_per_point: ppp,
        };
        let user = encode_egui(
            &mut g.egui_renderer,
            device,
            queue,
            &mut encoder,
            &view,
            wgpu::Color::BLACK,
            &prims,
            &screen,
        );
        queue.submit(user.into_iter().chain([encoder.finish()]));
        g.window.pre_present_notify();
        queue.present(frame);
        for id in &output.textures_delta.free {
            g.egui_renderer.free_texture(id);
        }
        self.frames += 1;
        #[cfg(not(target_arch = "wasm32"))]
        for request in std::mem::take(&mut self.app.requests) {
            match request {
                crate::ui::Request::Screenshot(path) => {
                    let result = SceneView::screenshot_png(&g.gpu, &mut self.app).and_then(|png| {
                        if let Some(dir) = path.parent() {
                            std::fs::create_dir_all(dir)?;
                        }
                        std::fs::write(&path, png)?;
                        Ok(())
                    });
                    self.app.notice = Some(match result {
                        Ok(()) => format!("wrote {}", path.display()),
                        Err(e) => format!("screenshot failed: {e}"),
                    });
                }
            }
        }
        #[cfg(target_arch = "wasm32")]
        crate::web::after_frame(&mut self.app, self.frames);
    }
}

impl ApplicationHandler<UserEvent> for Runner {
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
                self.app.adapter = Some(g.gpu.adapter.get_info());
                self.opened = Some(web_time::Instant::now());
                self.sim_start = self.app.sim.time();
                log::info!("window on {}", g.gpu.adapter_summary());
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            UserEvent::Gfx(Err(e)) => self.fail(event_loop, e),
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
                if let Some(g) = &self.gfx {
                    g.window.request_redraw();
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

impl Runner {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: String) {
        #[cfg(target_arch = "wasm32")]
        crate::web::show_error(&e);
        self.error = Some(e);
        event_loop.exit();
    }
}

/// Open the window and run until it is closed. A machine without a display or a graphics
/// adapter gets a one-line error (pointing to `run` and `render`).
///
/// With `exit_after` (wall seconds) it closes by itself then and returns a frame-time report.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(app: App, exit_after: Option<f64>) -> Result<Option<String>, String> {
    let hint = "use `safe-lirl run` or `safe-lirl render` for headless runs";
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| format!("no display ({e}); {hint}"))?;
    let mut runner = Runner::new(app, event_loop.create_proxy());
    runner.exit_after = exit_after;
    event_loop
        .run_app(&mut runner)
        .map_err(|e| format!("window event loop failed: {e}; {hint}"))?;
    match runner.error {
        Some(e) => Err(format!("{e}; {hint}")),
        None => Ok(runner.report()),
    }
}

/// Start the app on the page's canvas (returns at once; the browser drives the loop).
#[cfg(target_arch = "wasm32")]
pub fn run_web(app: App) -> Result<(), String> {
    use winit::platform::web::EventLoopExtWebSys;
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| format!("cannot start the event loop: {e}"))?;
    let runner = Runner::new(app, event_loop.create_proxy());
    event_loop.spawn_app(runner);
    Ok(())
}
