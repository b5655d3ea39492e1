//! Every integration test of the `safe-lirl` crate, in one test binary (one build and one link
//! instead of one per file; the files stay one subject each). Run one subject with its module
//! name as the filter: `cargo test --release --test integration render::` (or a single test,
//! `cargo test --release --test integration ui::whole_ui`).
//!
//! The tests that use the GPU take the process's one headless device in turn
//! ([`common::gpu`]); the others run beside them on the harness's threads.

mod common;

mod arm_cli;
mod arm_scene;
mod claims;
mod cli;
mod digests;
mod docs;
mod figures;
mod frames;
mod fuzz;
mod gain_search;
mod irl_pi;
mod learning_lessons;
mod lessons;
mod limits;
mod render;
mod safety;
mod sweep;
mod training_figures;
mod training_ui;
mod ui;
