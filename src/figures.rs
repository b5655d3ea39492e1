//! Figures (placeholder until the renderer lands).
