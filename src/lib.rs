//! safe-lirl: a visual simulator of safe lifelong integral reinforcement learning.
pub mod figures;
pub mod render;
pub mod sim;
