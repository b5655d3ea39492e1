//! Scene renderer (placeholder until the renderer lands).
