//! Simulation core.
