//! Simulation core: pure Rust on nalgebra, no rendering or UI imports.
pub mod trace;
