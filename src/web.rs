//! The browser entry point (wasm32): the scenario from the URL fragment ([`crate::share`]),
//! the same [`App`] and window code on the page's canvas, a status line the page (and its
//! headless-browser test) can read, downloads for exports, and the shareable link kept current
//! in the address bar.

use crate::app::{Gfx, GfxError, Host, Runner, UserEvent};
use crate::render::GpuContext;
use crate::share;
use crate::sim::Status;
use crate::ui::{App, Request};
use std::cell::RefCell;
use std::sync::Arc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::platform::web::{EventLoopExtWebSys, WindowAttributesExtWebSys};
use winit::window::{Window, WindowAttributes};

/// Id of the canvas the page provides.
const CANVAS_ID: &str = "safe-lirl";

thread_local! {
    /// The built-in scenario the page's link derives from (set at start).
    static BASE: RefCell<Option<share::Base>> = const { RefCell::new(None) };
    /// The fragment last written to the address bar.
    static LAST_FRAGMENT: RefCell<String> = const { RefCell::new(String::new()) };
    /// Training the page asked for ([`start_training`]), started after the next frame.
    static TRAIN_REQUEST: RefCell<Option<(crate::scenario::ControllerKind, usize)>> =
        const { RefCell::new(None) };
}

fn document() -> Option<web_sys::Document> {
    web_sys::window()?.document()
}

fn set_text(id: &str, text: &str) {
    if let Some(e) = document().and_then(|d| d.get_element_by_id(id)) {
        e.set_text_content(Some(text));
    }
}

fn hide(id: &str) {
    if let Some(e) = document().and_then(|d| d.get_element_by_id(id)) {
        let _ = e.set_attribute("hidden", "");
    }
}

fn unhide(id: &str) {
    if let Some(e) = document().and_then(|d| d.get_element_by_id(id)) {
        let _ = e.remove_attribute("hidden");
    }
}

/// The page's canvas.
fn canvas() -> Option<web_sys::HtmlCanvasElement> {
    document()?
        .get_element_by_id(CANVAS_ID)?
        .dyn_into::<web_sys::HtmlCanvasElement>()
        .ok()
}

/// Show a readable message instead of the simulator (no WebGPU/WebGL2, a bad link, …).
fn show_error(message: &str) {
    hide("loading");
    set_text(
        "message-text",
        &format!("safe-lirl cannot start: {message}"),
    );
    unhide("message");
    web_sys::console::error_1(&JsValue::from_str(&format!("safe-lirl: error: {message}")));
}

/// A bad link: its error, and the button that opens the default instead.
fn show_bad_link(message: &str) {
    show_error(message);
    unhide("open-default");
}

/// The graphics API in use, or "starting" before the GPU is up.
fn backend(app: &App) -> &'static str {
    app.view
        .adapter
        .as_ref()
        .map_or("starting", |i| crate::render::gpu::graphics_api(i.backend))
}

/// A rectangle as [x0, y0, x1, y1] (points), for the status line.
fn corners(r: egui::Rect) -> [f32; 4] {
    [r.min.x, r.min.y, r.max.x, r.max.y]
}

/// After each frame: training the page asked for, the status line, the first-frame report,
/// downloads, the link.
fn after_frame(app: &mut App, frames: u64) {
    if let Some((kind, iterations)) = TRAIN_REQUEST.with(|r| r.borrow_mut().take()) {
        let _ = app.start_training(kind, iterations);
    }
    if frames == 1 {
        hide("loading");
        web_sys::console::log_1(&JsValue::from_str(&format!(
            "safe-lirl: first frame on {}",
            backend(app)
        )));
    }
    let sim = app.run.sim();
    let task = sim.schedule.current_task();
    let status = serde_json::json!({
        "frame": frames,
        "scenario": sim.scenario.name,
        "t": sim.time(),
        "task": task,
        "task_name": sim.scenario.tasks[task].name,
        "seed": sim.scenario.seed,
        "controller": app.run.kind().name(),
        "lambda1": app.run.live().step1.lambda,
        "running_lambda1": sim.scenario.step1.lambda,
        "playing": app.run.playing(),
        "diverged": matches!(sim.status, Status::Diverged { .. }),
        "violations": sim.metrics.whole.totals.violations,
        "backend": backend(app),
        "adapter": app.view.adapter.as_ref().map(crate::render::gpu::adapter_summary),
        "real_time_factor": app.run.real_time_factor(),
        "lesson": app.view.lesson.current.as_ref().and_then(|(_, n)| *n),
        "lesson_title": app.view.lesson.current.as_ref().map(|(l, _)| l.title.clone()),
        "lesson_fired": app.view.lesson.fired.as_ref().map(|f| f.text.clone()),
        "plot_layout": app.view.plot_layout,
        "plot_frames": app.view.plot_frames.iter().map(|r| corners(*r)).collect::<Vec<_>>(),
        "scene_rect": app.view.scene_rect.map(corners),
        "overlay_boxes": app
            .view
            .overlay_boxes
            .iter()
            .map(|(name, r)| (name, corners(*r)))
            .collect::<Vec<_>>(),
        "text_overlaps": app.view.text_overlaps,
        "training": app.training_progress(),
        "training_iteration": app.training().map(|j| j.iteration),
        "training_frames": app.training().map(|j| j.frames),
        "training_longest_frame_ms": app.training().map(|j| 1e3 * j.longest_frame_s),
        "trained_iterations": app.trained_summary().map(|t| t.iterations),
        "replay": app.replaying().map(|r| r.text()),
        "notice": app.view.notice,
    });
    set_text("status", &status.to_string());
    for request in std::mem::take(&mut app.view.requests) {
        match request {
            Request::Download(name, bytes) => {
                if let Err(e) = download(&name, &bytes) {
                    app.view.notice = Some(format!("download failed: {e:?}"));
                }
            }
        }
    }
    let Some(fragment) = BASE.with(|b| {
        b.borrow()
            .as_ref()
            .map(|base| base.fragment(app.user_run().live(), app.user_run().kind()))
    }) else {
        return;
    };
    let changed = LAST_FRAGMENT.with(|last| {
        let mut last = last.borrow_mut();
        let changed = *last != fragment;
        if changed {
            last.clone_from(&fragment);
        }
        changed
    });
    if changed && let Some(history) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(&format!("#{fragment}")));
    }
}

/// The browser host of [`Runner`]: the page's canvas, the GPU created asynchronously (WebGPU,
/// else WebGL2), errors shown on the page.
struct Web;

impl Host for Web {
    fn window_attributes(&self, attrs: WindowAttributes) -> WindowAttributes {
        attrs.with_canvas(canvas())
    }

    fn create_gfx(
        &self,
        _event_loop: &ActiveEventLoop,
        window: Arc<Window>,
        ctx: egui::Context,
        proxy: EventLoopProxy<UserEvent>,
    ) {
        wasm_bindgen_futures::spawn_local(async move {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
            let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
            let gfx = Gfx::new(window, instance, ctx).await;
            let _ = proxy.send_event(UserEvent::Gfx(gfx));
        });
    }

    fn describe(&self, error: &GfxError) -> String {
        match error {
            GfxError::Surface(detail) | GfxError::Adapter(detail) => format!(
                "this browser offers neither WebGPU nor WebGL2 to draw with (wgpu: {detail}); \
                 try a current Chrome, Edge or Firefox with hardware acceleration on"
            ),
            GfxError::Other(e) => e.clone(),
        }
    }

    fn show_error(&self, message: &str) {
        show_error(message);
    }

    fn after_frame(&mut self, app: &mut App, _gpu: &GpuContext, frames: u64) {
        after_frame(app, frames);
    }
}

/// Start the app on the page's canvas (returns at once; the browser drives the loop).
fn run(app: App) -> Result<(), String> {
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| format!("cannot start the event loop: {e}"))?;
    let runner = Runner::new(Web, app, event_loop.create_proxy());
    event_loop.spawn_app(runner);
    Ok(())
}

/// Offer `bytes` as a file download named `name`.
fn download(name: &str, bytes: &[u8]) -> Result<(), JsValue> {
    let parts = js_sys::Array::new();
    parts.push(&js_sys::Uint8Array::from(bytes));
    let blob = web_sys::Blob::new_with_u8_array_sequence(&parts)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)?;
    let doc = document().ok_or_else(|| JsValue::from_str("no document"))?;
    let a: web_sys::HtmlAnchorElement = doc.create_element("a")?.dyn_into()?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url)
}

/// The wasm entry point: read the link, start the app on the canvas (playing).
#[wasm_bindgen(start)]
pub fn start() {
    let hash = web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .unwrap_or_default();
    let app = match crate::lesson::from_fragment(&hash) {
        // `#lesson=N` (or a built-in lesson's name): the lesson's preset; the address keeps it.
        Some(Ok((lesson, number))) => {
            let mut app = App::new(
                crate::scenario::Scenario::paper(),
                crate::scenario::ControllerKind::Proposed,
            );
            app.open_lesson(lesson, number).map(|()| app)
        }
        Some(Err(e)) => Err(e),
        None => share::parse(&hash).map(|shared| {
            let mut app = App::new(shared.scenario, shared.controller);
            BASE.with(|b| *b.borrow_mut() = Some(shared.base));
            app.run.set_playing(true);
            app
        }),
    };
    match app {
        Ok(app) => {
            if let Err(e) = run(app) {
                show_error(&e);
            }
        }
        Err(e) => show_bad_link(&e.to_string()),
    }
}

/// Simulated seconds per wall second of the core on the built-in paper scenario, `seconds` of
/// simulated time (the browser's counterpart of `cargo bench --bench simulation`).
#[wasm_bindgen]
pub fn benchmark(seconds: f64) -> f64 {
    let mut s = crate::scenario::Scenario::paper();
    s.duration = seconds.clamp(0.1, 50.0);
    let start = web_time::Instant::now();
    let mut sim = crate::sim::Simulation::new(&s, crate::scenario::ControllerKind::Proposed);
    sim.run();
    sim.time() / start.elapsed().as_secs_f64().max(1e-9)
}

/// Train `controller` (`irl-pi`, `gain-search`, `proposed`, …) for `iterations` (1 to 1000) per
/// task on the page's current scenario, as the Learning panel's "Train" does: stepped within
/// the frames, the status line reporting its progress (the browser test's training check).
#[wasm_bindgen]
pub fn start_training(controller: &str, iterations: usize) -> Result<(), JsValue> {
    let kind = crate::scenario::ControllerKind::parse(controller)
        .filter(|k| *k != crate::scenario::ControllerKind::Lit)
        .ok_or_else(|| {
            JsValue::from_str(&format!(
                "controller `{controller}`: one of irl-pi, gain-search, proposed, no-barrier, no-ll, no-svd, nominal"
            ))
        })?;
    if !(1..=1000).contains(&iterations) {
        return Err(JsValue::from_str(&format!(
            "iterations `{iterations}`: must be a whole number 1 to 1000"
        )));
    }
    TRAIN_REQUEST.with(|r| *r.borrow_mut() = Some((kind, iterations)));
    Ok(())
}

/// The whole default run of a built-in scenario (`paper`, `paper-literal`, `forgetting`) with
/// `controller`, headless on the page's core, as JSON: `trace_digest` (to compare with the
/// native one, `tests/golden/digests.tsv`), `sim_s` and `wall_s` (the core alone, as `run`'s
/// `summary.json` times it), `seed`. The browser test's digest and speed check.
#[wasm_bindgen]
pub fn run_headless(scenario: &str, controller: &str) -> Result<String, JsValue> {
    let text = crate::scenario::builtin(scenario).ok_or_else(|| {
        let names = crate::scenario::BUILTIN_NAMES.join(", ");
        JsValue::from_str(&format!(
            "no built-in scenario `{scenario}` (one of {names})"
        ))
    })?;
    let s = crate::scenario::Scenario::from_toml_str(text, &[])
        .map_err(|e| JsValue::from_str(&e.to_string()))?;
    let kind = crate::scenario::ControllerKind::parse(controller).ok_or_else(|| {
        let names = crate::scenario::ControllerKind::selectable_names();
        JsValue::from_str(&format!("no controller `{controller}` (one of {names})"))
    })?;
    let start = web_time::Instant::now();
    let mut sim = crate::sim::Simulation::new(&s, kind);
    sim.run();
    let wall = start.elapsed().as_secs_f64();
    let report = serde_json::json!({
        "scenario": scenario,
        "controller": kind.name(),
        "seed": s.seed,
        "sim_s": sim.time(),
        "wall_s": wall,
        "trace_digest": sim.trace_digest(),
    });
    Ok(report.to_string())
}
