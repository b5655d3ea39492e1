//! Scene renderer: what a frame shows and how it gets onto a target.
//!
//! Map of this room:
//!
//! - [`scene`] — pure data in world units (metres): [`Scene`], [`Tube`], [`Robot`], [`Arrow`],
//!   [`Constraint`], [`Style`], [`margin_colour`]. No wgpu here: adapters from the simulation
//!   state build a `Scene` each frame. [`camera`] — [`Camera`] (fit and follow, world ↔ pixel).
//! - [`mesh`] — [`Mesh`]: coloured triangles in world units and their primitives (thick lines as
//!   mitred strips, discs, arrows, convex polygons), anti-aliased by one-pixel alpha fringes;
//!   widths in pixels.
//! - [`tess`] — scene composition: a `Scene` tessellated into a `Mesh` in drawing order, and the
//!   magnifier's inset.
//! - [`arm`] — the two-link arm (issue 23): links, joints, tip and mount, the reference pose's
//!   outline, and the end-effector region the joint tube allows ([`ArmPose`], [`ArmRegion`]).
//! - [`constraint`] — the step-1 constraint drawn as it is: the disk of radius √(κ1² − e3²)
//!   about the reference point, the heading wedge ψ_r ± κ1, the error vector, the target
//!   outline.
//! - [`layout`] — [`SceneLayout`]: a frame's pixel geometry (world → pixel, scale bar,
//!   magnifier inset, task-switch marks) for the renderer and for overlays that label it.
//! - [`view`] — [`ViewControl`]: fit or follow with a span, zoom about the cursor, pan.
//! - [`from_trace`] — the adapter from a recorded run (trace + scenario) to a `Scene` per frame.
//! - [`gpu`] — [`GpuContext`] (headless instance/adapter/device/queue, accepts lavapipe),
//!   [`SceneRenderer`] (pipeline from `shaders/scene.wgsl`, one sample per pixel into any
//!   target view: window surface, canvas or [`Offscreen`]), [`Offscreen`] (texture + padded readback
//!   to RGBA bytes), [`FrameRenderer`] (the two together). [`png`] — the one PNG codec
//!   ([`encode_png`] / [`decode_png`]; figures record their DPI).
//! - [`solid`] — [`solid::solid_runs`]: egui's solid-colour triangles apart from its textured
//!   ones, drawn by a pipeline that samples no texture (the same pixels, less work per pixel).
//! - [`timestamps`] — [`timestamps::PassTimer`]: the scene pass's and the egui pass's GPU time
//!   from timestamp queries, where the adapter has them (`--profile-frames`).
//! - [`overlay`] — the egui overlay that explains a frame ([`overlay::Hud`]: time, task,
//!   controller, κ, margin gauges, legend, bar and mark labels, error-space insets), painted by
//!   the window over its scene view and by [`hud_frames`] ([`HudFrameRenderer`]: the scene,
//!   then egui-wgpu over it on the same device) into `render`'s frames.
//!
//! Figures (egui_plot, live and headless) live in [`crate::figures`] and reuse [`GpuContext`]
//! and [`Offscreen`].
//!
//! Wiring a frame (what a `Scene::from_*` adapter does, e.g. from a trace sample `s`):
//!
//! ```text
//! let mut scene = Scene::new(Camera::fit(&reference, 0.5, w as f32 / h as f32));
//! scene.reference = reference.clone();                 // current task, Vec<glam::Vec2>
//! scene.other_references = other_tasks;                // faint
//! scene.trail = samples.iter().map(|s| vec2(s.x as f32, s.y as f32)).collect();
//! scene.tube = Some(Tube { centreline: reference, kappa1: s.kappa1 as f32 }); // faint
//! scene.constraint = Some(Constraint { centre: vec2(s.x_ref as f32, s.y_ref as f32),
//!     heading: s.psi_ref as f32, kappa1: s.kappa1 as f32, heading_error: Some(s.e3 as f32),
//!     point: vec2(s.x as f32, s.y as f32), rho: (s.z1_norm / s.kappa1) as f32 });
//! scene.robot = Some(Robot::new(s.x as f32, s.y as f32, s.psi as f32, 0.5)); // R = 0.5 m
//! scene.nominal_arrow = Some(Arrow::from_command(pos, s.psi as f32,
//!     s.v_nominal as f32, s.omega_nominal as f32, 1.0));
//! scene.safety_arrow = Some(Arrow::from_command(pos, s.psi as f32,
//!     s.v_safety as f32, s.omega_safety as f32, 1.0));
//! let mut frames = FrameRenderer::new(&gpu, w, h)?;     // once
//! let rgba = frames.render(&gpu, &scene)?;              // per frame
//! let png = encode_png(w, h, &rgba)?;
//! ```
//!
//! Rendering is deterministic: the same `Scene` on the same adapter gives the same bytes
//! (one sample per pixel, no dithering, no time input).

pub mod arm;
pub mod camera;
pub mod constraint;
pub mod from_trace;
pub mod gpu;
pub mod hud_frames;
pub mod layout;
pub mod mesh;
pub mod offscreen;
pub mod overlay;
pub mod png;
pub mod scene;
pub mod solid;
pub mod tess;
pub mod timestamps;
pub mod view;

pub use gpu::{GpuContext, RenderError, SCENE_FORMAT, SceneRenderer, no_adapter_message};
pub use hud_frames::HudFrameRenderer;
pub use layout::{MagnifierLayout, ScaleBar, SceneLayout};
pub use mesh::{Mesh, Vertex};
pub use offscreen::{FrameRenderer, Offscreen};
pub use png::{decode_png, encode_png};
pub use scene::{
    ArmPose, ArmRegion, Arrow, Camera, Colour, Constraint, Grid, MARGIN_AMBER, MARGIN_AMBER_AT,
    MARGIN_RED, MARGIN_SAFE, Magnifier, Robot, Scene, Style, TaskMark, Tube, circle_polyline,
    margin_colour, robot_body_half_extents,
};
pub use tess::{tessellate, tessellate_magnifier};
pub use view::ViewControl;
