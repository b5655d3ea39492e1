//! Scene renderer: what a frame shows and how it gets onto a target.
//!
//! Map of this room:
//!
//! - [`scene`] — pure data in world units (metres): [`Scene`], [`Camera`] (fit and follow),
//!   [`Tube`], [`Robot`], [`Arrow`], [`Style`], [`margin_colour`]. No wgpu here: adapters from
//!   the simulation state build a `Scene` each frame.
//! - [`tess`] — CPU tessellation of a `Scene` into a coloured triangle list (thick lines as
//!   quads with round-ish joins, discs, arrows); widths in pixels.
//! - [`gpu`] — [`GpuContext`] (headless instance/adapter/device/queue, accepts lavapipe),
//!   [`SceneRenderer`] (pipeline from `shaders/scene.wgsl`, 4× MSAA resolved into any target
//!   view: window surface, canvas or [`Offscreen`]), [`Offscreen`] (texture + padded readback
//!   to RGBA bytes), [`FrameRenderer`] (the two together), [`encode_png`] / [`decode_png`].
//!
//! Figures (egui_plot, live and headless) live in [`crate::figures`] and reuse [`GpuContext`]
//! and [`Offscreen`].
//!
//! Rendering is deterministic: the same `Scene` on the same adapter gives the same bytes
//! (fixed MSAA, no dithering, no time input).

pub mod gpu;
pub mod scene;
pub mod tess;

pub use gpu::{
    FrameRenderer, GpuContext, MSAA_SAMPLES, Offscreen, RenderError, SCENE_FORMAT, SceneRenderer,
    decode_png, encode_png, no_adapter_message,
};
pub use scene::{
    Arrow, Camera, Colour, Grid, MARGIN_AMBER, MARGIN_AMBER_AT, MARGIN_RED, MARGIN_SAFE, Robot,
    Scene, Style, Tube, circle_polyline, margin_colour,
};
pub use tess::{Mesh, Vertex, robot_body_half_extents, tessellate};
