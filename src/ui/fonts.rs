//! The one place the UI's fonts are set up (window, browser, headless frames and the UI tests
//! all go through [`install`]): egui's default fonts, with a subset of DejaVu Sans as the
//! fallback for the math symbols the labels and tooltips use (R1⁻¹g1ᵀ∇b1, ‖ζ1‖/κ1, ε̂_B …),
//! which the defaults lack. The subset and its licence are in `assets/fonts/`.

use egui::epaint::text::{FontInsert, FontPriority, InsertFontFamily};

/// The name the fallback font is registered under.
pub const MATH_FONT: &str = "DejaVuSans-subset";

/// The fallback font's bytes (Latin-1, Greek, combining marks, modifier letters, super- and
/// subscripts, arrows, mathematical operators).
const MATH_FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Add the math fallback to both font families of `ctx` (cheap when it is already there: egui
/// compares the name).
pub fn install(ctx: &egui::Context) {
    ctx.add_font(FontInsert::new(
        MATH_FONT,
        egui::FontData::from_static(MATH_FONT_BYTES),
        vec![
            InsertFontFamily {
                family: egui::FontFamily::Proportional,
                priority: FontPriority::Lowest,
            },
            InsertFontFamily {
                family: egui::FontFamily::Monospace,
                priority: FontPriority::Lowest,
            },
        ],
    ));
}
