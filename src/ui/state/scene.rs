//! How the scene view's pixels are drawn, which the view's layout reads (`ui/scene_view.rs`
//! sets it each frame).

/// How the scene view's pixels reach the screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneImage {
    /// No scene drawn yet: the view says it waits for the renderer.
    Waiting,
    /// An egui texture, shown as an image (the UI tests' frames; `SceneView::update`).
    Texture(egui::TextureId),
    /// Drawn straight into the window's surface before egui's pass, which loads it and paints
    /// nothing over the view but the overlay (`SceneView::draw_on_surface`): no texture to
    /// sample and no panel fill beneath it, a layer of the window's pixels fewer.
    Surface,
}
