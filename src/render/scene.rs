//! What to draw, in world units (metres): a pure-data [`Scene`] and its [`Camera`].
//! One concept over 600 lines: every drawn thing's data (the robot's and the arm's) and the
//! style that colours it.
//!
//! Nothing here knows about wgpu; [`crate::render::tessellate`] turns a `Scene` into triangles
//! and [`crate::render::SceneRenderer`] draws them.

use glam::Vec2;

pub use super::camera::Camera;

/// An sRGB colour with straight alpha, 8 bits per channel (what you would write in CSS).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Colour(pub [u8; 4]);

impl Colour {
    /// Opaque colour from sRGB bytes.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self([r, g, b, 255])
    }

    /// Colour from sRGB bytes and alpha.
    pub const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Self {
        Self([r, g, b, a])
    }

    /// Same colour with another alpha.
    pub const fn with_alpha(self, a: u8) -> Self {
        Self([self.0[0], self.0[1], self.0[2], a])
    }

    /// Linear blend in sRGB byte space: `t = 0` gives `self`, `t = 1` gives `other`.
    pub fn lerp(self, other: Colour, t: f32) -> Self {
        let t = t.clamp(0.0, 1.0);
        let mut out = [0u8; 4];
        for (i, o) in out.iter_mut().enumerate() {
            let a = f32::from(self.0[i]);
            let b = f32::from(other.0[i]);
            *o = (a + (b - a) * t).round().clamp(0.0, 255.0) as u8;
        }
        Self(out)
    }

    /// Premultiplication is not used; this converts to linear RGB floats (alpha kept linear),
    /// which is what the shaders want when the target is an `*Srgb` format.
    pub fn to_linear(self) -> [f32; 4] {
        fn lin(c: u8) -> f32 {
            let c = f32::from(c) / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        }
        [
            lin(self.0[0]),
            lin(self.0[1]),
            lin(self.0[2]),
            f32::from(self.0[3]) / 255.0,
        ]
    }
}

/// Safe end of the margin scale (ρ = 0).
pub const MARGIN_SAFE: Colour = Colour::rgb(46, 160, 67);
/// Warning colour, reached at ρ = [`MARGIN_AMBER_AT`].
pub const MARGIN_AMBER: Colour = Colour::rgb(230, 160, 20);
/// Violation colour, reached at ρ ≥ 1.
pub const MARGIN_RED: Colour = Colour::rgb(210, 40, 40);
/// The margin ratio at which the tube is fully amber.
pub const MARGIN_AMBER_AT: f32 = 0.7;

/// Colour of the constraint tube for a margin ratio ρ = ‖ζ1‖/κ1.
///
/// Green for ρ ≤ 0.35, blending to amber at ρ = 0.7, then to red at ρ = 1; red beyond.
/// Non-finite ρ (a run outside its tube, a degenerate κ1) is red.
pub fn margin_colour(rho: f32) -> Colour {
    if !rho.is_finite() || rho >= 1.0 {
        return MARGIN_RED;
    }
    let rho = rho.max(0.0);
    let green_until = MARGIN_AMBER_AT * 0.5;
    if rho <= green_until {
        MARGIN_SAFE
    } else if rho <= MARGIN_AMBER_AT {
        MARGIN_SAFE.lerp(
            MARGIN_AMBER,
            (rho - green_until) / (MARGIN_AMBER_AT - green_until),
        )
    } else {
        MARGIN_AMBER.lerp(
            MARGIN_RED,
            (rho - MARGIN_AMBER_AT) / (1.0 - MARGIN_AMBER_AT),
        )
    }
}

/// Faint context: the band of half-width κ1 around the current reference's path (where the
/// constraint disk's edge would sweep if the reference carried it along the path at today's
/// κ1). It is drawn in a neutral colour: the constraint itself is [`Constraint`], the disk
/// about the reference point, which alone carries the margin colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Tube {
    /// Centreline polyline (m); closed if its last point equals its first.
    pub centreline: Vec<Vec2>,
    /// Half-width κ1 (m).
    pub kappa1: f32,
}

/// The step-1 constraint at one instant (eq. 3 with the error of eq. 33), in world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constraint {
    /// The reference point (m): the centre of the allowed disk.
    pub centre: Vec2,
    /// Reference heading ψ_r (rad).
    pub heading: f32,
    /// κ1(t), the bound on ‖ζ1‖ (eq. 3).
    pub kappa1: f32,
    /// Heading error e3 = ψ_r − ψ (rad) when it is part of ζ1 (robot-frame error model);
    /// `None` when ζ1 is positional only (look-ahead).
    pub heading_error: Option<f32>,
    /// The point ζ1 measures (m): the robot's centre, or its look-ahead point.
    pub point: Vec2,
    /// Margin ratio ρ = ‖ζ1‖/κ1; colours the disk and the wedge ([`margin_colour`]).
    pub rho: f32,
}

impl Constraint {
    /// Radius of the allowed position disk (m): √(κ1² − e3²) (κ1 without a heading part);
    /// `None` when |e3| ≥ κ1 (no position is allowed) or κ1 is not positive.
    pub fn disk_radius(&self) -> Option<f32> {
        let e3 = self.heading_error.unwrap_or(0.0);
        let r2 = self.kappa1 * self.kappa1 - e3 * e3;
        (self.kappa1 > 0.0 && r2 > 0.0 && r2.is_finite()).then(|| r2.sqrt())
    }

    /// The error vector from the reference point to the constrained point (m).
    pub fn error(&self) -> Vec2 {
        self.point - self.centre
    }

    /// The magnifier to show when the tube is thinner than `robot` as drawn (κ1 below its
    /// half axle): centred between the reference point and the constrained point, showing both
    /// and the disk with room to spare. `None` when the tube is wide enough to read.
    pub fn magnifier_for(&self, robot: &Robot) -> Option<Magnifier> {
        if !(self.kappa1.is_finite() && self.kappa1 < robot.half_axle) {
            return None;
        }
        let err = self.error();
        let reach = self.kappa1.max(0.5 * err.length()).max(1e-3);
        Some(Magnifier {
            centre: self.centre + 0.5 * err,
            half_height: 1.6 * reach,
        })
    }
}

/// Robot pose and drawing dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    /// Position (m).
    pub x: f32,
    /// Position (m).
    pub y: f32,
    /// Heading ψ (rad, from +x counter-clockwise).
    pub psi: f32,
    /// Half the distance between the wheels as drawn (m): the plant's R (real size) unless the
    /// view exaggerates it.
    pub half_axle: f32,
    /// Wheel radius as drawn (m): half the wheel's drawn length.
    pub wheel_radius: f32,
}

impl Robot {
    /// A robot at `(x, y, ψ)` with the given drawn half axle; wheels sized from it.
    pub fn new(x: f32, y: f32, psi: f32, half_axle: f32) -> Self {
        Self {
            x,
            y,
            psi,
            half_axle,
            wheel_radius: half_axle * 0.45,
        }
    }

    /// Position as a vector (m).
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// The two-link arm as drawn (issue 23): its base (the fixed mount at the origin), elbow and
/// tip, in world metres. The adapter computes them with the core's `ArmKinematics`; the
/// renderer only draws the points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmPose {
    /// The base joint, the fixed mount (m).
    pub base: Vec2,
    /// The elbow: the end of link 1 (m).
    pub elbow: Vec2,
    /// The tip: the end of link 2, the end effector (m).
    pub tip: Vec2,
}

impl ArmPose {
    /// The drawn width of the links (m): a twentieth of the arm's reach.
    pub fn link_width(&self) -> f32 {
        0.05 * (self.elbow.distance(self.base) + self.tip.distance(self.elbow))
    }
}

/// The arm's step-1 constraint as it is: the end-effector positions the joint tube
/// ‖ζ1‖ < κ1 allows, the image of the disk ‖q − q_r‖ < κ1 under the forward kinematics at the
/// reference pose q_r, as a polar grid mapped through it (filled in the margin colour).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmRegion {
    /// `rings[j][i]` = FK(q_r + κ1 · j/(n−1) · (cos θ_i, sin θ_i)) (m), θ_i evenly spaced over a
    /// full turn with the last point equal to the first; `rings[0]` is the reference tip and the
    /// last ring the region's boundary.
    pub rings: Vec<Vec<Vec2>>,
    /// Margin ratio ρ = ‖ζ1‖/κ1; colours the region ([`margin_colour`]).
    pub rho: f32,
}

/// Body geometry of the robot drawing, relative to its pose: `(body_half_length,
/// body_half_width)` in metres. The body is a rectangle centred on the pose.
pub fn robot_body_half_extents(robot: &Robot) -> (f32, f32) {
    (0.9 * robot.half_axle, 0.78 * robot.half_axle)
}

/// An arrow from a point, in world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Tail (m).
    pub from: Vec2,
    /// Tail-to-tip vector (m).
    pub vector: Vec2,
}

impl Arrow {
    /// The displacement a unicycle at heading `psi` would make in `seconds` under the
    /// command `(v, omega)`: the chord of the arc, so ω shows as a turn of the arrow.
    pub fn from_command(from: Vec2, psi: f32, v: f32, omega: f32, seconds: f32) -> Self {
        let turn = omega * seconds;
        let chord = if turn.abs() < 1e-6 {
            v * seconds
        } else {
            2.0 * v / omega * (0.5 * turn).sin()
        };
        let dir = psi + 0.5 * turn;
        Self {
            from,
            vector: Vec2::new(dir.cos(), dir.sin()) * chord,
        }
    }
}

/// Background grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Spacing between grid lines (m); coarsened automatically when lines would be < 8 px apart.
    pub spacing: f32,
}

/// Colours and pixel widths of everything the scene draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Clear colour.
    pub background: Colour,
    /// Minor grid lines.
    pub grid: Colour,
    /// Grid lines through the world origin.
    pub grid_axes: Colour,
    /// Current task's reference path.
    pub reference: Colour,
    /// Other tasks' reference paths (faint; keep opaque so overlaps do not darken).
    pub other_reference: Colour,
    /// Travelled trail since the current task began.
    pub trail: Colour,
    /// Trail travelled under earlier tasks (faint, so an old task's path outside the current
    /// band is not read as a violation).
    pub past_trail: Colour,
    /// The faint κ1 band's fill (neutral: the margin colour belongs to the constraint disk).
    pub tube_fill: Colour,
    /// The faint κ1 band's edges.
    pub tube_edge: Colour,
    /// Alpha of the constraint disk's and the heading wedge's fill (colour: [`margin_colour`]).
    pub constraint_fill_alpha: u8,
    /// How much the constraint disk's edge darkens the margin colour (0 = same, 1 = black).
    pub constraint_edge_darken: f32,
    /// Reference point disc (the centre of the constraint disk).
    pub reference_point: Colour,
    /// The target: the robot's outline at the reference pose.
    pub target: Colour,
    /// The error vector from the reference point to the constrained point.
    pub error_vector: Colour,
    /// The magnifier's frame (and the rectangle it magnifies in the main view).
    pub magnifier_frame: Colour,
    /// The scale bar.
    pub scale_bar: Colour,
    /// Robot body's outline, and its fill at [`Self::robot_fill_alpha`] (keep it unique in the
    /// scene: tests find the robot by this colour).
    pub robot_body: Colour,
    /// Alpha of the robot body's fill: translucent, so the constraint disk, the target and
    /// the path read through a robot drawn at its real size.
    pub robot_fill_alpha: u8,
    /// Robot wheels and axle.
    pub robot_wheels: Colour,
    /// Heading mark (nose) of the robot.
    pub robot_heading: Colour,
    /// Commanded velocity arrow (nominal part).
    pub nominal_arrow: Colour,
    /// Safety term's push arrow.
    pub safety_arrow: Colour,
    /// Task-switch markers.
    pub task_switch: Colour,
    /// Ghost robot (a second controller on the same reference): its outline, trail and
    /// optional constraint disk (the app sets its controller's colour in the plots).
    pub ghost: Colour,
    /// Reference line width (px).
    pub reference_width_px: f32,
    /// Other references' line width (px).
    pub other_reference_width_px: f32,
    /// Trail line width (px).
    pub trail_width_px: f32,
    /// Tube edge line width (px).
    pub tube_edge_width_px: f32,
    /// Grid line width (px).
    pub grid_width_px: f32,
    /// Arrow shaft width (px); heads scale with it.
    pub arrow_width_px: f32,
    /// Reference point radius (px).
    pub reference_point_radius_px: f32,
    /// Task-switch marker radius (px).
    pub task_switch_radius_px: f32,
    /// Constraint disk edge width (px).
    pub constraint_edge_width_px: f32,
    /// Radius of the heading wedge (px).
    pub wedge_radius_px: f32,
    /// Target outline and ghost outline width (px).
    pub outline_width_px: f32,
    /// Robot body outline width (px).
    pub robot_outline_width_px: f32,
    /// Scale bar width (px).
    pub scale_bar_width_px: f32,
    /// Side of the magnifier inset as a fraction of the target's smaller side.
    pub magnifier_fraction: f32,
}

impl Style {
    /// The default style with every pixel width and radius multiplied by `k` (e.g.
    /// `height / 480` so a 1080p video looks like the 480p preview).
    pub fn scaled(k: f32) -> Self {
        let mut s = Self::default();
        s.scale_widths(k);
        s
    }

    /// Multiply every pixel width and radius by `k` (non-positive or non-finite `k` is ignored).
    pub fn scale_widths(&mut self, k: f32) {
        if !(k.is_finite() && k > 0.0) {
            return;
        }
        for w in [
            &mut self.reference_width_px,
            &mut self.other_reference_width_px,
            &mut self.trail_width_px,
            &mut self.tube_edge_width_px,
            &mut self.grid_width_px,
            &mut self.arrow_width_px,
            &mut self.reference_point_radius_px,
            &mut self.task_switch_radius_px,
            &mut self.constraint_edge_width_px,
            &mut self.wedge_radius_px,
            &mut self.outline_width_px,
            &mut self.robot_outline_width_px,
            &mut self.scale_bar_width_px,
        ] {
            *w *= k;
        }
    }
}

impl Default for Style {
    fn default() -> Self {
        Self {
            background: Colour::rgb(250, 250, 247),
            grid: Colour::rgb(226, 228, 232),
            grid_axes: Colour::rgb(190, 194, 202),
            reference: Colour::rgb(30, 30, 35),
            other_reference: Colour::rgb(195, 198, 205),
            trail: Colour::rgb(60, 100, 205),
            past_trail: Colour::rgb(185, 198, 228),
            tube_fill: Colour::rgba(120, 130, 150, 28),
            tube_edge: Colour::rgb(200, 204, 214),
            constraint_fill_alpha: 95,
            constraint_edge_darken: 0.25,
            reference_point: Colour::rgb(230, 30, 120),
            target: Colour::rgb(200, 20, 110),
            error_vector: Colour::rgb(150, 10, 90),
            magnifier_frame: Colour::rgb(60, 60, 70),
            scale_bar: Colour::rgb(40, 40, 45),
            robot_body: Colour::rgb(40, 90, 200),
            robot_fill_alpha: 120,
            robot_wheels: Colour::rgb(25, 25, 30),
            robot_heading: Colour::rgb(250, 200, 40),
            nominal_arrow: Colour::rgb(0, 150, 170),
            safety_arrow: Colour::rgb(125, 55, 185),
            task_switch: Colour::rgb(70, 70, 80),
            ghost: Colour::rgb(230, 110, 20),
            reference_width_px: 2.0,
            other_reference_width_px: 1.5,
            trail_width_px: 2.0,
            tube_edge_width_px: 1.5,
            grid_width_px: 1.0,
            arrow_width_px: 2.5,
            reference_point_radius_px: 4.0,
            task_switch_radius_px: 3.5,
            constraint_edge_width_px: 2.0,
            wedge_radius_px: 34.0,
            outline_width_px: 1.75,
            robot_outline_width_px: 2.5,
            scale_bar_width_px: 3.0,
            magnifier_fraction: 0.4,
        }
    }
}

/// Everything one frame shows, in world units. Build it from the simulation state each frame;
/// every part is optional (an empty polyline draws nothing).
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The view.
    pub camera: Camera,
    /// Colours and widths.
    pub style: Style,
    /// Background grid; `None` draws none.
    pub grid: Option<Grid>,
    /// Reference path of the current task (drawn strong).
    pub reference: Vec<Vec2>,
    /// Reference paths of the other tasks (drawn faint).
    pub other_references: Vec<Vec<Vec2>>,
    /// Travelled trail of the robot since the current task began.
    pub trail: Vec<Vec2>,
    /// Trail pieces travelled under earlier tasks (drawn faint).
    pub past_trails: Vec<Vec<Vec2>>,
    /// Faint κ1 band around the current reference's path (context, not the constraint).
    pub tube: Option<Tube>,
    /// The step-1 constraint as it is: the allowed disk about the reference point, the heading
    /// wedge and the error vector.
    pub constraint: Option<Constraint>,
    /// The reference point the robot is tracking now.
    pub reference_point: Option<Vec2>,
    /// The target: the robot's outline at the reference pose.
    pub target: Option<Robot>,
    /// The robot.
    pub robot: Option<Robot>,
    /// Commanded velocity, nominal part (drawn in `style.nominal_arrow`).
    pub nominal_arrow: Option<Arrow>,
    /// The safety term's push (drawn in `style.safety_arrow`).
    pub safety_arrow: Option<Arrow>,
    /// Task switches reached so far, where the reference was when each happened.
    pub task_switches: Vec<TaskMark>,
    /// A second controller's robot on the same reference (an outline in `style.ghost`).
    pub ghost: Option<Robot>,
    /// The ghost's trail.
    pub ghost_trail: Vec<Vec2>,
    /// The ghost's own constraint disk (an outline in `style.ghost`), if shown.
    pub ghost_constraint: Option<Constraint>,
    /// The two-link arm (drawn instead of the robot; links in `style.robot_body`, the tip in
    /// `style.robot_heading`).
    pub arm: Option<ArmPose>,
    /// The arm at its reference pose q_r (an outline in `style.target`).
    pub arm_target: Option<ArmPose>,
    /// The end-effector positions the joint tube allows (see [`ArmRegion`]).
    pub arm_region: Option<ArmRegion>,
    /// A second controller's arm (a faint outline in `style.ghost`).
    pub ghost_arm: Option<ArmPose>,
    /// A magnified inset of the scene in the bottom-right corner (see [`Magnifier`]).
    pub magnifier: Option<Magnifier>,
    /// Draw a scale bar (bottom left; its geometry is [`crate::render::SceneLayout`]'s).
    pub scale_bar: bool,
}

/// A task switch as the scene marks it: where the reference was, when, and the task it
/// switched to (0-based).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskMark {
    /// Reference point at the switch (m).
    pub at: Vec2,
    /// Time of the switch (s).
    pub t: f32,
    /// The task switched to (0-based index).
    pub task: usize,
}

/// A second view of the scene at higher zoom, drawn in a framed square in the bottom-right
/// corner (for when the tube is thinner than the robot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Magnifier {
    /// World point at the inset's centre (m).
    pub centre: Vec2,
    /// Half of the inset's visible height (m).
    pub half_height: f32,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            style: Style::default(),
            grid: Some(Grid { spacing: 1.0 }),
            reference: Vec::new(),
            other_references: Vec::new(),
            trail: Vec::new(),
            past_trails: Vec::new(),
            tube: None,
            constraint: None,
            reference_point: None,
            target: None,
            robot: None,
            nominal_arrow: None,
            safety_arrow: None,
            task_switches: Vec::new(),
            ghost: None,
            ghost_trail: Vec::new(),
            ghost_constraint: None,
            arm: None,
            arm_target: None,
            arm_region: None,
            ghost_arm: None,
            magnifier: None,
            scale_bar: false,
        }
    }
}

impl Scene {
    /// An empty scene (grid only) seen through `camera`.
    pub fn new(camera: Camera) -> Self {
        Self {
            camera,
            ..Self::default()
        }
    }
}

/// Sample a circle of `radius` about `centre` as a closed polyline of `n` segments (last point
/// equals the first).
pub fn circle_polyline(centre: Vec2, radius: f32, n: usize) -> Vec<Vec2> {
    let n = n.max(3);
    (0..=n)
        .map(|i| {
            let a = if i == n {
                0.0
            } else {
                i as f32 / n as f32 * std::f32::consts::TAU
            };
            centre + Vec2::new(a.cos(), a.sin()) * radius
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn margin_colour_ends() {
        assert_eq!(margin_colour(0.0), MARGIN_SAFE);
        assert_eq!(margin_colour(MARGIN_AMBER_AT), MARGIN_AMBER);
        assert_eq!(margin_colour(1.0), MARGIN_RED);
        assert_eq!(margin_colour(3.0), MARGIN_RED);
        assert_eq!(margin_colour(f32::NAN), MARGIN_RED);
    }

    fn c(kappa1: f32, e3: Option<f32>) -> Constraint {
        Constraint {
            centre: Vec2::ZERO,
            heading: 0.0,
            kappa1,
            heading_error: e3,
            point: Vec2::new(0.1, 0.0),
            rho: 0.5,
        }
    }

    #[test]
    fn disk_radius_is_what_the_heading_error_leaves() {
        let r = c(0.5, Some(0.3)).disk_radius().expect("a disk");
        assert!((r - 0.4).abs() < 1e-6, "{r}");
        assert_eq!(c(0.5, Some(0.5)).disk_radius(), None);
        assert_eq!(c(0.5, Some(-0.7)).disk_radius(), None);
        assert_eq!(c(0.5, None).disk_radius(), Some(0.5));
        assert_eq!(c(0.0, None).disk_radius(), None);
    }

    #[test]
    fn magnifier_only_when_the_tube_is_thinner_than_the_robot() {
        let robot = Robot::new(0.0, 0.0, 0.0, 0.5);
        assert_eq!(c(0.6, Some(0.0)).magnifier_for(&robot), None);
        let m = c(0.1, Some(0.0)).magnifier_for(&robot).expect("magnifier");
        assert!((m.centre - Vec2::new(0.05, 0.0)).length() < 1e-6);
        assert!((m.half_height - 0.16).abs() < 1e-6);
    }
}
