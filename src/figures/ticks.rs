//! The figures' axes: grid marks on a 1-2-5 ladder and tick labels with the decimals each
//! step needs (egui_plot's spacers and formatters).

/// Grid marks on a 1-2-5 ladder: major steps at least ~7× the minimal spacing egui_plot asks
/// for (so every major line gets a tick label), minor steps a fifth of that.
#[expect(
    clippy::needless_pass_by_value,
    reason = "egui_plot's grid spacer signature takes its input by value"
)]
pub fn nice_grid_spacer(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    grid_marks(&input, 7.0)
}

/// [`nice_grid_spacer`] with major steps at least 4× the minimal spacing, for the y axes of
/// short panels (their labels are short and stacked, so they fit denser).
#[expect(
    clippy::needless_pass_by_value,
    reason = "egui_plot's grid spacer signature takes its input by value"
)]
pub fn dense_grid_spacer(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    grid_marks(&input, 4.0)
}

fn grid_marks(input: &egui_plot::GridInput, factor: f64) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite() && input.base_step_size > 0.0) || hi <= lo {
        return Vec::new();
    }
    let want = input.base_step_size * factor;
    let exp = want.log10().floor();
    let base = 10f64.powf(exp);
    let major = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * base)
        .find(|s| *s >= want)
        .unwrap_or(10.0 * base);
    let minor = major / 5.0;
    let first = (lo / minor).floor() as i64;
    let last = (hi / minor).ceil() as i64;
    if last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|i| {
            let step_size = if i % 5 == 0 { major } else { minor };
            egui_plot::GridMark {
                value: i as f64 * minor,
                step_size,
            }
        })
        .collect()
}

/// Tick text with as many decimals as the mark's step needs (never "-0").
pub fn tick_label(mark: egui_plot::GridMark) -> String {
    let decimals = if mark.step_size > 0.0 && mark.step_size.is_finite() {
        (-mark.step_size.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        0
    };
    let v = if mark.value.abs() < mark.step_size * 1e-6 {
        0.0
    } else {
        mark.value
    };
    format!("{v:.decimals$}")
}

/// Room above a figure's panels for their top tick labels, which egui_plot centres on the
/// frame's top edge, half outside it (points): without it they run into the title or legend.
pub const TOP_TICK_ROOM: f32 = 6.0;
/// The margin (points) an x label's half width may not reach into at a compact panel's left or
/// right edge, where a y axis's labels end (about 2 points from the frame) and their lowest
/// one sits at the corner.
const CORNER_PT: f32 = 3.0;
/// A tick label character's width, at most (points; egui_plot's axis font: "0.00" is 25).
const TICK_CHAR_PT: f32 = 6.5;

/// [`tick_label`] of an x mark on an axis showing `range` over `width_pt` points, left out
/// (empty) where its half width would reach the corner at either end: there it runs into a y
/// axis's lowest label (its own panel's on the left, its neighbour's on the right).
pub fn corner_clear_label(
    mark: egui_plot::GridMark,
    range: &std::ops::RangeInclusive<f64>,
    width_pt: f32,
) -> String {
    let text = tick_label(mark);
    let span = range.end() - range.start();
    let from_edge = (mark.value - range.start()).min(range.end() - mark.value) / span;
    let reach = CORNER_PT + TICK_CHAR_PT * 0.5 * text.chars().count() as f32;
    if span > 0.0 && from_edge * f64::from(width_pt) < f64::from(reach) {
        String::new()
    } else {
        text
    }
}
