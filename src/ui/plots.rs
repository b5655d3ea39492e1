//! The plot panel: the live plots (the same egui_plot code as the headless figures) in the
//! largest grid in which every plot stays readable, and which of them are shown.

use super::App;
use crate::figures::{self, Figure};
use egui::Color32;

/// The plot panel.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    let shown: Vec<Figure> = app
        .view
        .plots
        .shown
        .iter()
        .filter(|(_, on)| *on)
        .map(|(f, _)| *f)
        .collect();
    if shown.is_empty() {
        header(app, ui, &shown, None);
        return;
    }
    let mut traces = vec![&app.run.shown().trace];
    if let Some(g) = app.run.shown_ghost() {
        traces.push(&g.trace);
    }
    let layouts: Vec<(Figure, figures::draw::Layout)> = shown
        .iter()
        .map(|f| (*f, figures::compact_layout(*f, &traces)))
        .collect();
    let gap = 8.0;
    let title_w: Vec<f32> = shown
        .iter()
        .map(|f| {
            let font = egui::TextStyle::Body.resolve(ui.style());
            ui.fonts_mut(|fo| {
                fo.layout_no_wrap(f.title().to_string(), font, Color32::WHITE)
                    .size()
                    .x
            }) + 12.0
        })
        .collect();
    // A cell's title and the room under it for the panels' top tick labels.
    let title_h = ui.text_style_height(&egui::TextStyle::Body)
        + ui.spacing().item_spacing.y
        + figures::ticks::TOP_TICK_ROOM;
    // The plots' area below the one line of controls (drawn once the grid is known: it holds
    // the chooser when not every plot fits).
    let mut area = ui.available_rect_before_wrap();
    area.min.y += ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
    // The largest grid (at most 4 columns) in which every title fits on one line and every
    // panel's data area is at least PLOT_MIN_DATA_H high, each figure's panels stacked or side
    // by side; failing that, one figure at a time with a chooser (fewer plots, not smaller).
    let grid = |area: egui::Rect, figs: &[usize]| -> Option<(usize, Vec<bool>)> {
        (1..=figs.len().min(4)).rev().find_map(|cols| {
            let rows = figs.len().div_ceil(cols);
            let w = (area.width() - gap * (cols as f32 - 1.0)) / cols as f32;
            let h = (area.height() - gap * (rows as f32 - 1.0)) / rows as f32;
            let arrangement: Option<Vec<bool>> = figs
                .iter()
                .map(|&k| {
                    if title_w[k] > w {
                        return None;
                    }
                    cell_arrangement(&layouts[k].1, w, h - title_h)
                })
                .collect();
            arrangement.map(|a| (cols, a))
        })
    };
    let all: Vec<usize> = (0..shown.len()).collect();
    let (picked, cols, one_row) = match grid(area, &all) {
        Some((cols, one_row)) => {
            header(app, ui, &shown, None);
            (all, cols, one_row)
        }
        None => {
            let mut pick = app.view.plots.single.min(shown.len() - 1);
            header(app, ui, &shown, Some(&mut pick));
            app.view.plots.single = pick;
            // As many plots from the chosen one on as fit (one at the least).
            let area = ui.available_rect_before_wrap();
            (1..shown.len())
                .rev()
                .find_map(|k| {
                    let figs: Vec<usize> = (0..k).map(|i| (pick + i) % shown.len()).collect();
                    grid(area, &figs).map(|(cols, a)| (figs, cols, a))
                })
                .unwrap_or((vec![pick], 1, vec![true]))
        }
    };
    let area = ui.available_rect_before_wrap();
    let rows = picked.len().div_ceil(cols);
    let w = ((area.width() - gap * (cols as f32 - 1.0)) / cols as f32).max(60.0);
    let h = ((area.height() - gap * (rows as f32 - 1.0)) / rows as f32).max(60.0);
    app.view.plot_layout.clear();
    app.view.plot_frames.clear();
    for (i, &k) in picked.iter().enumerate() {
        let (r, c) = (i / cols, i % cols);
        let min = area.min + egui::vec2(c as f32 * (w + gap), r as f32 * (h + gap));
        let cell = egui::Rect::from_min_size(min, egui::vec2(w, h));
        app.view.plot_layout.push((w, title_w[k]));
        let (fig, layout) = &layouts[k];
        let frames = ui
            .scope_builder(egui::UiBuilder::new().max_rect(cell), |ui| {
                figures::show_figure_compact(ui, *fig, layout, one_row[i])
            })
            .inner;
        app.view.plot_frames.extend(frames);
    }
    ui.allocate_rect(area, egui::Sense::hover());
}

/// The plot panel's one line of controls: which plots, the colour key as a tooltip and, with
/// `pick` (when not every ticked plot fits), which one the shown ones start from; one line, so
/// the plots keep the panel's height.
fn header(app: &mut App, ui: &mut egui::Ui, shown: &[Figure], pick: Option<&mut usize>) {
    ui.horizontal(|ui| {
        let n = app.view.plots.shown.iter().filter(|(_, on)| *on).count();
        ui.menu_button(
            format!("Plots ({n} of {})", app.view.plots.shown.len()),
            |ui| {
                for (fig, on) in &mut app.view.plots.shown {
                    ui.checkbox(on, fig.short_name()).on_hover_text(fig.title());
                }
            },
        )
        .response
        .on_hover_text("Which figures the plot panel shows");
        ui.label("colours (?)").on_hover_text(
            "colour = controller, the same in every figure (blue proposed, vermillion lit, \
             purple no-barrier, green no-ll, orange no-svd, sky blue irl-pi, black/white \
             nominal); solid and dashed = the components sharing a panel (e1/e2, τr/τl). Drag, \
             scroll and double-click to pan, zoom and fit.",
        );
        if let Some(pick) = pick
            && shown.len() > 1
        {
            egui::ComboBox::from_label("plot shown")
                .selected_text(shown[*pick].short_name())
                .show_ui(ui, |ui| {
                    for (i, fig) in shown.iter().enumerate() {
                        ui.selectable_value(pick, i, fig.short_name());
                    }
                });
            ui.label(format!("and the next that fit ({} ticked)", shown.len()))
                .on_hover_text(
                    "Too little room to show every plot at a readable height: the chosen one \
                     and as many after it as fit (enlarge the plot panel or the window to see \
                     more)",
                );
        }
    });
}

/// The smallest data area a live plot may get (points): below it tick labels collide.
pub const PLOT_MIN_DATA_H: f32 = 160.0;
/// What a compact panel takes beyond its data area, height (its x-axis ticks) and width (its
/// y-axis ticks), in points.
const PLOT_AXIS_H: f32 = 22.0;
const PLOT_AXIS_W: f32 = 36.0;
/// The narrowest data area a side-by-side panel may get (points).
const PLOT_MIN_DATA_W: f32 = 120.0;

/// How a figure's panels fit a cell of `w` × `h` points below its title: `Some(false)` stacked
/// as laid out, `Some(true)` all side by side, `None` when neither gives every panel a data area
/// [`PLOT_MIN_DATA_H`] high (and [`PLOT_MIN_DATA_W`] wide).
fn cell_arrangement(layout: &figures::draw::Layout, w: f32, h: f32) -> Option<bool> {
    let gap = figures::draw::COMPACT_GAP;
    let rows = layout.rows.len().max(1) as f32;
    let widest_row = layout.rows.iter().map(Vec::len).max().unwrap_or(1) as f32;
    let stacked_h = (h - gap * (rows - 1.0)) / rows - PLOT_AXIS_H;
    let stacked_w = (w - gap * (widest_row - 1.0)) / widest_row - PLOT_AXIS_W;
    if stacked_h >= PLOT_MIN_DATA_H && stacked_w >= PLOT_MIN_DATA_W {
        return Some(false);
    }
    let panels = layout.rows.iter().map(Vec::len).sum::<usize>().max(1) as f32;
    let side_w = (w - gap * (panels - 1.0)) / panels - PLOT_AXIS_W;
    (h - PLOT_AXIS_H >= PLOT_MIN_DATA_H && side_w >= PLOT_MIN_DATA_W).then_some(true)
}
