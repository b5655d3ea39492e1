//! What the views keep between frames, one file per panel: data and its bookkeeping only. The
//! panels (which take the whole [`crate::ui::App`]) read and write it; nothing here imports a
//! panel or the app, so `ui/mod.rs` can hold these in its `ViewState` without an import circle.

pub mod anchors;
pub mod learning;
pub mod lesson;
pub mod picker;
pub mod plots;
pub mod push;
pub mod scene;
pub mod training;
pub mod value;
