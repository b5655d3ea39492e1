//! The native host of [`crate::app::Runner`]: a window of the asked size (`gui --size`,
//! 1280×720 by default), the GPU created at once,
//! screenshots written where the app asks, errors returned to the command line.

use crate::app::{Gfx, GfxError, Host, Runner, UserEvent};
use crate::render::{GpuContext, no_adapter_message};
use crate::ui::scene_view::SceneView;
use crate::ui::{App, Request};
use std::sync::Arc;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowAttributes};

/// The desktop window, of `size` (width, height) in points.
pub struct Native {
    size: (u32, u32),
}

impl Host for Native {
    fn window_attributes(&self, attrs: WindowAttributes) -> WindowAttributes {
        attrs.with_inner_size(winit::dpi::LogicalSize::new(self.size.0, self.size.1))
    }

    fn create_gfx(
        &self,
        event_loop: &ActiveEventLoop,
        window: Arc<Window>,
        ctx: egui::Context,
        proxy: EventLoopProxy<UserEvent>,
    ) {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let gfx = pollster::block_on(Gfx::new(window, instance, ctx));
        let _ = proxy.send_event(UserEvent::Gfx(gfx));
    }

    fn describe(&self, error: &GfxError) -> String {
        match error {
            GfxError::Surface(e) => format!("cannot create a drawing surface: {e}"),
            GfxError::Adapter(e) => no_adapter_message(e),
            GfxError::Other(e) => e.clone(),
        }
    }

    /// Natively the error goes back to the command line ([`run`]).
    fn show_error(&self, _message: &str) {}

    fn after_frame(&mut self, app: &mut App, gpu: &GpuContext, _frames: u64) {
        for request in std::mem::take(&mut app.view.requests) {
            match request {
                Request::Screenshot(path) => {
                    let result = SceneView::screenshot_png(gpu, app).and_then(|png| {
                        if let Some(dir) = path.parent() {
                            std::fs::create_dir_all(dir)?;
                        }
                        std::fs::write(&path, png)?;
                        Ok(())
                    });
                    app.view.notice = Some(match result {
                        Ok(()) => format!("wrote {}", path.display()),
                        Err(e) => format!("screenshot failed: {e}"),
                    });
                }
            }
        }
    }
}

/// Open a window of `size` (points) and run until it is closed. A machine without a display or a graphics
/// adapter gets a one-line error (pointing to `run` and `render`).
///
/// With `exit_after` (wall seconds) it closes by itself then and returns a frame-time report;
/// with `profile_frames` it closes after that many frames (past the first two) and returns
/// where their time went ([`crate::profile::Profile::table`]).
pub fn run(
    app: App,
    size: (u32, u32),
    exit_after: Option<f64>,
    profile_frames: Option<usize>,
) -> Result<Option<String>, String> {
    let hint = "use `safe-lirl run` or `safe-lirl render` for headless runs";
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| format!("no display ({e}); {hint}"))?;
    let mut runner = Runner::new(Native { size }, app, event_loop.create_proxy());
    runner.exit_after = exit_after;
    runner.profile_frames = profile_frames;
    event_loop
        .run_app(&mut runner)
        .map_err(|e| format!("window event loop failed: {e}; {hint}"))?;
    match runner.error {
        Some(e) => Err(format!("{e}; {hint}")),
        None => Ok(match runner.profile_table() {
            Some(table) => Some(table),
            None => runner.report(),
        }),
    }
}
