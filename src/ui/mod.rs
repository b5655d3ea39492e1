//! The interactive simulator: its state ([`App`]) and its egui panels, shared by the native
//! window, the browser canvas and the headless UI tests (egui_kittest).
//!
//! The app is two halves (as rerun's `App` and `AppState`): the [`RunState`] owns a
//! [`Simulation`] (and optionally a ghost run of a second controller on the same reference)
//! and steps it on its own clock, decoupled from the frame rate; the [`ViewState`] holds what
//! only the views need (plots, camera, notices, textures, requests for the host). Views read
//! the run state and change it only through its methods. Every change a user makes while it
//! runs is a [`LiveEdit`] applied at a step boundary and recorded with its step, so
//! [`RunState::export_scenario`] writes a scenario that `safe-lirl run` replays bit for bit.
//! Changes that need new networks or a new schedule go to a draft and apply at reset.
//!
//! Rooms: [`run`] (the run state), [`panels`] (the window's layout and shortcuts), one file
//! per panel ([`run_panel`], [`readouts`], [`tuning`], [`tasks`], [`export`], [`plots`],
//! [`lessons`], [`learning`] (and [`training`] beside the frame), [`safety_view`], [`value_view`], [`anchors`]), [`scene_view`]
//! (the wgpu scene as an egui texture) and [`hud`] (its overlay).

pub mod anchors;
pub mod arrows;
pub mod export;
pub mod fonts;
pub mod ghost;
pub mod hud;
pub mod learning;
pub mod learning_figures;
pub mod lessons;
pub mod panels;
pub mod picker;
pub mod plots;
pub mod push;
pub mod readouts;
pub mod run;
pub mod run_panel;
pub mod safety_view;
pub mod scene_view;
pub mod state;
pub mod tasks;
pub mod text_readback;
pub mod training;
pub mod tuning;
pub mod value_view;

pub use run::{LIVE_TRACE_CAP, RunState};

use crate::render::from_trace::{FrameView, RunScene};
use crate::render::{Camera, Colour, Scene, ViewControl};
use crate::scenario::{ControllerKind, LiveEdit, Scenario, ScenarioError};
#[cfg(doc)]
use crate::sim::Simulation;

/// The live scene draws the trail of this many recent simulated seconds (a long run's laps
/// would pile up on each other and cost drawing time for nothing).
pub const TRAIL_SECONDS: f64 = 60.0;

/// Something the app asks of the window that holds the GPU or the file system.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// Write the current scene as a PNG of the scene view's size to this path.
    #[cfg(not(target_arch = "wasm32"))]
    Screenshot(std::path::PathBuf),
    /// Offer a file for download (the browser build): name and bytes.
    #[cfg(target_arch = "wasm32")]
    Download(String, Vec<u8>),
}

/// What only the views need: plots, camera, notices, textures and requests for the host.
pub struct ViewState {
    /// The camera (fit or follow with a span, zoom, pan), the robot's drawn size and the
    /// magnifier.
    pub camera: ViewControl,
    /// Draw the ghost's own constraint disk (an outline).
    pub ghost_constraint: bool,
    /// A drag that started on the robot is under way (not a pan: see
    /// [`scene_view::show`]).
    pub robot_drag: bool,
    /// Measured frame time (ms, smoothed), set by the window.
    pub frame_ms: Option<f64>,
    /// The frame-time breakdown shown in the status bar (toggled by clicking the frame time):
    /// the last frame's parts, once one was timed.
    pub frame_breakdown: Option<crate::profile::FrameTimes>,
    /// A one-line message for the user (an applied reset, a refused edit, an export).
    pub notice: Option<String>,
    /// How the scene view's pixels are drawn: none yet, an egui texture, or the window's surface.
    pub scene_image: state::scene::SceneImage,
    /// The scene view's size in pixels, as the last layout wanted it.
    pub scene_size_px: [u32; 2],
    /// Where the scene view was laid out last (egui points), for pointer input and overlays.
    pub scene_rect: Option<egui::Rect>,
    /// Requests for the window (screenshots, downloads).
    pub requests: Vec<Request>,
    /// Where exports go (native).
    pub export_dir: String,
    /// The graphics adapter in use (once the window has one), shown in the Run panel.
    pub adapter: Option<wgpu::AdapterInfo>,
    /// Which live plots are shown.
    pub plots: state::plots::PlotChoice,
    /// The Learning panel's training run and policy file.
    pub learning: state::learning::LearningState,
    /// The lesson being taught and its check's feedback.
    pub lesson: state::lesson::LessonState,
    /// The panels a lesson just asked to show open (the rest fold), for one frame.
    pub open_panels: Option<Vec<crate::lesson::Panel>>,
    /// The value panel's heat maps.
    pub value: state::value::ValueState,
    /// The critics' distances to their task anchors over time.
    pub anchors: state::anchors::AnchorHistory,
    /// Draw the nominal, learned and safety parts of α̂ and τ as arrows over the scene.
    pub control_arrows: bool,
    /// A push drag of the robot in progress.
    pub push: state::push::PushState,
    /// The scenario picker's file field.
    pub picker: state::picker::PickerState,
    /// The plot panel's last layout: each plot cell's width and its title's width (points).
    pub plot_layout: Vec<(f32, f32)>,
    /// The data area of every live plot panel shown, as last drawn (screen points).
    pub plot_frames: Vec<egui::Rect>,
    /// Every overlay box over the scene view, by name, as last drawn (screen points).
    pub overlay_boxes: Vec<(&'static str, egui::Rect)>,
    /// The pieces of text the last frame drew over one another (the browser page's status
    /// reports them; empty where nothing overlaps): [`text_readback::overlapping_texts`].
    pub text_overlaps: Vec<String>,
    /// How much of the overlay the scene view shows (`render`'s `--hud`).
    pub hud: crate::render::overlay::HudLevel,
    /// Where the parts of the scene the view last drew are (the overlay's labels read it).
    pub scene_geometry: Option<crate::render::overlay::FrameGeometry>,
    /// The static part of the scene for a view aspect and a run generation.
    run_scene: Option<(f32, u64, RunScene)>,
}

/// The interactive simulator's whole state: the run and the view.
pub struct App {
    pub run: RunState,
    pub view: ViewState,
}

impl App {
    /// An app running `kind` on `scenario` (validated), paused at t = 0.
    pub fn new(scenario: Scenario, kind: ControllerKind) -> App {
        // The window starts from the scenario itself; its recorded edits are `run`'s to replay.
        let notice = (!scenario.edits.is_empty()).then(|| {
            format!(
                "the scenario's {} recorded edits are not replayed here (`safe-lirl run` replays them)",
                scenario.edits.len()
            )
        });
        App {
            run: RunState::new(scenario, kind),
            view: ViewState {
                camera: ViewControl::default(),
                ghost_constraint: false,
                robot_drag: false,
                frame_ms: None,
                frame_breakdown: None,
                notice,
                scene_image: state::scene::SceneImage::Waiting,
                scene_size_px: [1, 1],
                scene_rect: None,
                requests: Vec::new(),
                export_dir: "safe-lirl-export".into(),
                adapter: None,
                plots: state::plots::PlotChoice::default(),
                learning: state::learning::LearningState::default(),
                lesson: state::lesson::LessonState::default(),
                open_panels: None,
                value: state::value::ValueState::default(),
                anchors: state::anchors::AnchorHistory::default(),
                control_arrows: true,
                push: state::push::PushState::default(),
                picker: state::picker::PickerState::default(),
                plot_layout: Vec::new(),
                plot_frames: Vec::new(),
                overlay_boxes: Vec::new(),
                text_overlaps: Vec::new(),
                hud: crate::render::overlay::HudLevel::Full,
                scene_geometry: None,
                run_scene: None,
            },
        }
    }

    /// Put a new run in place of the current one (a lesson, a picked scenario): the views'
    /// caches of the old run are dropped.
    pub fn replace_run(&mut self, run: RunState) {
        self.swap_run(run);
    }

    /// Put `run` in place of the current one, the views' caches of it dropped; the old run.
    pub fn swap_run(&mut self, run: RunState) -> RunState {
        let old = std::mem::replace(&mut self.run, run);
        self.view.run_scene = None;
        self.view.value = state::value::ValueState::default();
        self.view.anchors = state::anchors::AnchorHistory::default();
        self.view.push = state::push::PushState::default();
        old
    }

    /// Reset the run with the draft ([`RunState::reset`]); the notice says how it went.
    pub fn reset(&mut self) {
        self.view.notice = Some(match self.run.reset() {
            Ok(()) => "reset: t = 0 with the current settings".into(),
            Err(e) => format!("not reset: {e}"),
        });
    }

    /// Change the main controller (restarts the run, with a notice).
    pub fn set_controller(&mut self, kind: ControllerKind) {
        match self.run.set_controller(kind) {
            Ok(true) => {
                self.view.notice = Some(format!("controller {}: restarted at t = 0", kind.name()));
            }
            Ok(false) => {}
            Err(e) => self.view.notice = Some(format!("controller not changed: {e}")),
        }
    }

    /// Apply a live edit ([`RunState::edit`]); a refused edit is reported in the notice.
    pub fn edit(&mut self, edit: &LiveEdit) -> Result<(), ScenarioError> {
        let result = self.run.edit(edit);
        if let Err(e) = &result {
            self.view.notice = Some(format!("edit refused: {e}"));
        }
        result
    }

    /// Switch the reference to task `k` now.
    pub fn switch_task(&mut self, k: usize) -> Result<(), ScenarioError> {
        self.edit(&LiveEdit::switch_task(0, k))
    }

    /// The static part of the scene for a view of `aspect` = width / height, rebuilt when
    /// the run, the aspect or the task switches change.
    fn run_scene(&mut self, aspect: f32) -> &RunScene {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            16.0 / 9.0
        };
        let sim = self.run.sim();
        let generation = self.run.generation();
        let now = sim.time();
        let cached = self.view.run_scene.take().filter(|(a, g, rs)| {
            *a == aspect
                && *g == generation
                && rs.has_switches_of(&sim.trace)
                && now + 1.0 <= rs.covers()
        });
        let entry = cached.unwrap_or_else(|| {
            // Paths cover the scenario and, for a run going on past it, a minute beyond now.
            let mut s = sim.scenario.clone();
            if now + 1.0 > s.duration {
                s.duration = now + 60.0;
            }
            (aspect, generation, RunScene::new(&s, &sim.trace, aspect))
        });
        &self.view.run_scene.insert(entry).2
    }

    /// The camera the scene is drawn with now, for a view of `aspect` = width / height: fit
    /// or follow, then the user's zoom and pan ([`ViewControl`]).
    pub fn camera(&mut self, aspect: f32) -> Camera {
        let robot = self
            .run
            .shown()
            .trace
            .samples
            .last()
            .map(|s| glam::vec2(s.x as f32, s.y as f32));
        let fit = self.run_scene(aspect).camera();
        self.view.camera.camera(fit, robot)
    }

    /// Whether pixel `p` of a scene view of `size` pixels is on the robot as drawn (the arm:
    /// on its tip; a drag that starts there is not a pan: it is reserved for pushing).
    pub fn hit_robot(&mut self, p: glam::Vec2, size: [u32; 2]) -> bool {
        let camera = self.camera(size[0] as f32 / size[1].max(1) as f32);
        let world = camera.pixel_to_world(p, size[0], size[1]);
        let scale = self.view.camera.robot_scale;
        let rs = self.run_scene(size[0] as f32 / size[1].max(1) as f32);
        let half_axle = rs.half_axle() * scale;
        let arm = rs.arm().copied();
        let Some(s) = self.run.shown().trace.samples.last() else {
            return false;
        };
        if let Some(k) = arm {
            // The arm is grabbed by its tip (its drawn disc, with a few pixels to spare).
            use crate::render::from_trace::{arm_joints, arm_pose};
            let pose = arm_pose(&k, &arm_joints(&k, s).0);
            let slack = 6.0 * camera.metres_per_pixel(size[1]);
            return world.distance(pose.tip) <= 0.5 * pose.link_width() + slack;
        }
        let robot = crate::render::Robot::new(s.x as f32, s.y as f32, s.psi as f32, half_axle);
        let (bl, _) = crate::render::robot_body_half_extents(&robot);
        let d = world - robot.position();
        let f = glam::vec2(robot.psi.cos(), robot.psi.sin());
        let (u, v) = (d.dot(f), d.perp_dot(f));
        // The body and the wheels, with a few pixels to spare.
        let slack = 3.0 * camera.metres_per_pixel(size[1]);
        u.abs() <= bl + robot.wheel_radius + slack && v.abs() <= half_axle * 1.16 + slack
    }

    /// The scene to draw now, for a view of `aspect` = width / height.
    pub fn scene(&mut self, aspect: f32) -> Scene {
        let camera = self.camera(aspect);
        let view = FrameView {
            robot_scale: self.view.camera.robot_scale,
            magnifier: self.view.camera.magnifier,
        };
        let show_ghost_disk = self.view.ghost_constraint;
        self.run_scene(aspect);
        let Some((_, _, rs)) = &self.view.run_scene else {
            return Scene::new(camera);
        };
        let sim = self.run.shown();
        let trace = &sim.trace;
        let Some(last) = trace.samples.len().checked_sub(1) else {
            return Scene::new(camera);
        };
        let mut scene = rs.frame_with(trace, last, TRAIL_SECONDS, &view);
        scene.camera = camera;
        let since = trace.samples[last].t - TRAIL_SECONDS;
        if let Some(kind) = self.run.ghost_kind() {
            scene.style.ghost = ghost_colour(kind);
        }
        if let Some(g) = self.run.shown_ghost()
            && let Some(gs) = g.trace.samples.last()
        {
            rs.set_ghost(&mut scene, gs, view.robot_scale);
            scene.ghost_trail = crate::render::from_trace::trail(&g.trace.samples, since);
            if show_ghost_disk && rs.arm().is_none() {
                scene.ghost_constraint = Some(rs.constraint(gs));
            }
        }
        scene
    }

    /// Hand an exported file to the user: written into the export folder natively, offered as
    /// a download in the browser. The notice says what happened.
    pub fn export_file(&mut self, name: &str, bytes: anyhow::Result<Vec<u8>>) {
        let bytes = match bytes {
            Ok(b) => b,
            Err(e) => {
                self.view.notice = Some(format!("export failed: {e}"));
                return;
            }
        };
        #[cfg(not(target_arch = "wasm32"))]
        {
            let dir = std::path::PathBuf::from(&self.view.export_dir);
            let path = dir.join(name);
            let written = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, bytes));
            self.view.notice = Some(match written {
                Ok(()) => format!("wrote {}", path.display()),
                Err(e) => format!("export failed: {}: {e}", path.display()),
            });
        }
        #[cfg(target_arch = "wasm32")]
        self.view
            .requests
            .push(Request::Download(name.to_string(), bytes));
    }
}

/// The ghost's colour in the scene and the readouts: its controller's in every figure.
pub fn ghost_colour(kind: ControllerKind) -> Colour {
    let c = crate::figures::controller_colour(kind.name(), 1);
    Colour::rgb(c.r(), c.g(), c.b())
}
