//! What the overlay shows at one instant, as plain data ([`Hud`], built from a recorded trace
//! up to one sample), and where the scene under it put its parts ([`FrameGeometry`]).

use crate::render::from_trace::{nearest_index, sample_at};
use crate::render::layout::SceneLayout;
use crate::render::scene::{Scene, Style};
use crate::scenario::Scenario;
use crate::sim::run::trace::{Sample, Trace};
use egui::{Pos2, Rect, pos2};
use glam::Vec2;

/// How much the overlay shows (`--hud`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HudLevel {
    /// Nothing: the scene alone.
    None,
    /// Time and the two margin gauges.
    Minimal,
    /// Everything (the default for frames).
    #[default]
    Full,
}

impl HudLevel {
    /// Every level, in the order of `--hud`'s values.
    pub const ALL: [HudLevel; 3] = [HudLevel::None, HudLevel::Minimal, HudLevel::Full];

    /// The level's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            HudLevel::None => "none",
            HudLevel::Minimal => "minimal",
            HudLevel::Full => "full",
        }
    }
}

/// Seconds of error trail the insets draw.
pub const INSET_TRAIL_S: f64 = 5.0;
/// At most this many points of inset trail (older samples are strided).
const INSET_TRAIL_POINTS: usize = 250;

/// A second controller on the same reference: its name and margins at the frame's instant.
#[derive(Clone, Debug, PartialEq)]
pub struct GhostHud {
    /// Controller name.
    pub name: String,
    /// ‖ζ1‖/κ1 of the ghost.
    pub rho1: f64,
    /// ‖ζ2‖/κ2 of the ghost.
    pub rho2: f64,
}

/// Where a drawn scene's parts are, for the overlay over it: its pixel layout, whether it drew
/// its scale bar, and its style (the legend's colours).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameGeometry {
    pub layout: SceneLayout,
    pub scale_bar: bool,
    pub style: Style,
}

impl FrameGeometry {
    /// The geometry of `scene` drawn on a `width`×`height` target.
    pub fn of(scene: &Scene, width: u32, height: u32) -> FrameGeometry {
        FrameGeometry {
            layout: SceneLayout::new(scene, width, height),
            scale_bar: scene.scale_bar,
            style: scene.style.clone(),
        }
    }
}

/// What the overlay shows at one instant (plain data).
#[derive(Clone, Debug, PartialEq)]
pub struct Hud {
    /// Simulated time (s).
    pub t: f64,
    /// Active task (index into `task_names`).
    pub task: usize,
    /// Every task's name, in the scenario's order.
    pub task_names: Vec<String>,
    /// The controller drawn as the robot.
    pub controller: String,
    /// The ghost, if one runs.
    pub ghost: Option<GhostHud>,
    /// Tube radii κ1(t) (m) and κ2(t).
    pub kappa1: f64,
    pub kappa2: f64,
    /// Margins ρ1 = ‖ζ1‖/κ1 and ρ2 = ‖ζ2‖/κ2 (eq. 3's constraints are ρ < 1).
    pub rho1: f64,
    pub rho2: f64,
    /// Robot-frame errors (e1, e2, e3) (eq. 33); the arm's joint errors q_r − q (e3 = 0).
    pub e: [f64; 3],
    /// ‖ζ1‖ beyond (e1, e2): e3 in the robot-frame model; the disk radius is √(κ1² − this²).
    pub z1_rest: f64,
    /// ζ1 is the robot-frame error e (else the look-ahead error and the disk is not drawn).
    pub z1_is_e: bool,
    /// Recent (e1, e2) points, oldest first (m).
    pub e_trail: Vec<[f64; 2]>,
    /// κ1 and κ2 at the oldest trail point (the insets draw them faint: the tube shrinks).
    pub kappa_then: [f64; 2],
    /// ζ2 = (ζ2,v, ζ2,ω) now and its recent points, oldest first.
    pub z2: [f64; 2],
    pub z2_trail: Vec<[f64; 2]>,
    /// The plant is the two-link arm: ζ1 is the joint error (rad), ζ2 the joint-rate error
    /// (rad/s), and the scene draws the arm (the robot's are metres and m/s, rad/s).
    pub arm: bool,
    /// The scene under the overlay.
    pub geometry: FrameGeometry,
}

/// The samples of the last `seconds` up to `index`, at most `budget` of them (strided).
fn recent(trace: &Trace, index: usize, seconds: f64, budget: usize) -> Vec<&Sample> {
    let upto = &trace.samples[..=index];
    let from = upto.partition_point(|s| s.t < upto[index].t - seconds);
    let span = &upto[from..];
    let stride = span.len().div_ceil(budget.max(1)).max(1);
    // Stride from the newest sample back, so the current point is always in.
    let mut out: Vec<&Sample> = span.iter().rev().step_by(stride).collect();
    out.reverse();
    out
}

impl Hud {
    /// The overlay at recorded sample `index` of `trace` (a run of `controller` on `scenario`)
    /// over a scene of `geometry`; the ghost's trace, if any, read at the same time. Reads
    /// nothing after `index`.
    pub fn from_trace(
        scenario: &Scenario,
        controller: &str,
        trace: &Trace,
        index: usize,
        ghost: Option<&Trace>,
        geometry: FrameGeometry,
    ) -> Option<Hud> {
        let s = trace.samples.get(index)?;
        let ghost = ghost.and_then(|g| {
            let gs = sample_at(g, s.t)?;
            Some(GhostHud {
                name: g.label.clone(),
                rho1: gs.z1_norm / gs.kappa1,
                rho2: gs.z2_norm / gs.kappa2,
            })
        });
        let trail = recent(trace, index, INSET_TRAIL_S, INSET_TRAIL_POINTS);
        let e_sq = s.e1 * s.e1 + s.e2 * s.e2 + s.e3 * s.e3;
        let z1_is_e = (s.z1_norm * s.z1_norm - e_sq).abs() <= 1e-9 * e_sq.max(1e-12);
        Some(Hud {
            t: s.t,
            task: s.task,
            task_names: scenario.tasks.iter().map(|t| t.name.clone()).collect(),
            controller: controller.to_string(),
            ghost,
            kappa1: s.kappa1,
            kappa2: s.kappa2,
            rho1: s.z1_norm / s.kappa1,
            rho2: s.z2_norm / s.kappa2,
            e: [s.e1, s.e2, s.e3],
            z1_rest: s.e3.abs(),
            z1_is_e,
            e_trail: trail.iter().map(|p| [p.e1, p.e2]).collect(),
            kappa_then: trail
                .first()
                .map_or([s.kappa1, s.kappa2], |p| [p.kappa1, p.kappa2]),
            z2: [s.z2_v, s.z2_omega],
            z2_trail: trail.iter().map(|p| [p.z2_v, p.z2_omega]).collect(),
            arm: scenario.plant.kind == crate::scenario::PlantKind::Arm,
            geometry,
        })
    }

    /// [`Hud::from_trace`] at the recorded sample nearest to time `t`.
    pub fn at_time(
        scenario: &Scenario,
        controller: &str,
        trace: &Trace,
        t: f64,
        ghost: Option<&Trace>,
        geometry: FrameGeometry,
    ) -> Option<Hud> {
        let i = nearest_index(trace, t)?;
        Self::from_trace(scenario, controller, trace, i, ghost, geometry)
    }

    /// The radius of the position disk the constraint leaves: √(κ1² − e3²) (0 when |e3| ≥ κ1).
    pub fn disk_radius(&self) -> f64 {
        (self.kappa1 * self.kappa1 - self.z1_rest * self.z1_rest)
            .max(0.0)
            .sqrt()
    }

    /// The active task's name.
    pub fn task_name(&self) -> &str {
        self.task_names.get(self.task).map_or("?", String::as_str)
    }

    /// Pixels of the scene → points of a view `rect` it fills.
    pub fn to_points(&self, rect: Rect, px: Vec2) -> Pos2 {
        let (w, h) = self.geometry.layout.size;
        pos2(
            rect.min.x + px.x * rect.width() / w.max(1) as f32,
            rect.min.y + px.y * rect.height() / h.max(1) as f32,
        )
    }

    /// The magnifier's square in a view `rect` (points), if the scene has one.
    pub fn magnifier_rect(&self, rect: Rect) -> Option<Rect> {
        let m = self.geometry.layout.magnifier?;
        let side = Vec2::splat(m.side_px as f32);
        Some(Rect::from_min_max(
            self.to_points(rect, m.min_px),
            self.to_points(rect, m.min_px + side),
        ))
    }
}
