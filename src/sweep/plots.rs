//! The sweep's figures (`--figures`), drawn with egui_plot through the same off-screen
//! renderer as `render`'s: box and strip plots of the costs and IAE per controller, the rate of
//! leaving a tube against the first varied key (95 % Wilson intervals), and for two varied keys
//! a heat map of the mean feedback cost per controller.

use super::stats;
use super::{Group, Plan, Row, summarise};
use crate::exit::Failure;
use crate::figures::draw::{Dash, LegendEntry, show_legend};
use crate::figures::{FigureRenderer, controller_colour, nice_grid_spacer, tick_label};
use crate::render::{GpuContext, encode_png};
use egui::Color32;
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Heatmap, Line, Plot, PlotPoint, PlotPoints, Points};
use std::path::{Path, PathBuf};

/// Figure size in pixels.
const SIZE: (u32, u32) = (960, 640);

/// One box of a box plot: its label and the values it summarises.
pub struct Series {
    pub label: String,
    /// The controller's colour (the same as in every figure).
    pub colour: Color32,
    pub values: Vec<f64>,
}

/// A metric of a row for the box plots: (file stem, title, axis label, value).
type Metric = (&'static str, &'static str, &'static str, fn(&Row) -> f64);

const BOX_METRICS: [Metric; 3] = [
    (
        "box-cost-feedback",
        "Feedback cost per run",
        "feedback cost (-)",
        |r| r.cost_feedback,
    ),
    (
        "box-cost",
        "Whole-command cost per run",
        "whole-command cost (-)",
        |r| r.cost,
    ),
    ("box-iae", "IAE per run", "IAE of ζ1 (m·s)", |r| r.iae),
];

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + f * (sorted[j] - sorted[i])
}

/// Box (quartiles, Tukey whiskers at 1.5 IQR) and strip (every value, spread sideways by a
/// fixed pattern) plot of `series`, one box per series.
pub fn box_strip(ui: &mut egui::Ui, title: &str, y_label: &str, series: &[Series]) {
    ui.vertical_centered(|ui| ui.heading(title));
    let labels: Vec<String> = series.iter().map(|s| s.label.clone()).collect();
    Plot::new(title)
        .y_axis_label(y_label)
        .y_axis_min_width(44.0)
        .y_grid_spacer(nice_grid_spacer)
        .y_axis_formatter(|m, _| tick_label(m))
        .x_axis_formatter(move |m, _| {
            let i = m.value.round();
            if (m.value - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_grid_spacer(|input| {
            let (lo, hi) = input.bounds;
            (lo.ceil().max(0.0) as i64..=hi.floor() as i64)
                .map(|i| egui_plot::GridMark {
                    value: i as f64,
                    step_size: 1.0,
                })
                .collect()
        })
        .width(ui.available_width())
        .height(ui.available_height())
        .show(ui, |pui| {
            for (i, s) in series.iter().enumerate() {
                let mut v: Vec<f64> = s.values.iter().copied().filter(|x| x.is_finite()).collect();
                if v.is_empty() {
                    continue;
                }
                v.sort_by(f64::total_cmp);
                let (q1, med, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
                let iqr = q3 - q1;
                let lo = v
                    .iter()
                    .copied()
                    .find(|x| *x >= q1 - 1.5 * iqr)
                    .unwrap_or(q1);
                let hi = v
                    .iter()
                    .rev()
                    .copied()
                    .find(|x| *x <= q3 + 1.5 * iqr)
                    .unwrap_or(q3);
                let colour = s.colour;
                let x = i as f64;
                pui.box_plot(
                    BoxPlot::new(
                        s.label.clone(),
                        vec![BoxElem::new(x, BoxSpread::new(lo, q1, med, q3, hi)).box_width(0.5)],
                    )
                    .color(colour),
                );
                let strip: Vec<[f64; 2]> = s
                    .values
                    .iter()
                    .enumerate()
                    .filter(|(_, y)| y.is_finite())
                    .map(|(k, y)| [x + 0.4 * ((k as f64 * 0.618_034).fract() - 0.5), *y])
                    .collect();
                pui.points(
                    Points::new(format!("{} runs", s.label), PlotPoints::from(strip))
                        .color(colour.gamma_multiply(0.45))
                        .radius(1.5),
                );
            }
        });
}

/// A rate against a numeric axis: its label and (x, k of n runs) at each point.
pub struct RateSeries {
    pub label: String,
    pub points: Vec<(f64, usize, usize)>,
}

/// A rate with its 95 % Wilson interval against a numeric axis, one line per series.
pub fn rate_plot(ui: &mut egui::Ui, title: &str, x_label: &str, series: &[RateSeries]) {
    ui.vertical_centered(|ui| ui.heading(title));
    let legend: Vec<LegendEntry> = series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendEntry {
            name: s.label.clone(),
            colour: controller_colour(&s.label, i),
            dash: Dash::Solid,
            marker: None,
        })
        .collect();
    show_legend(ui, &legend);
    Plot::new(title)
        .x_axis_label(x_label)
        .y_axis_label("runs that left a tube (fraction)")
        .y_axis_min_width(44.0)
        .x_grid_spacer(nice_grid_spacer)
        .y_grid_spacer(nice_grid_spacer)
        .x_axis_formatter(|m, _| tick_label(m))
        .y_axis_formatter(|m, _| tick_label(m))
        .include_y(0.0)
        .include_y(1.0)
        .width(ui.available_width())
        .height(ui.available_height())
        .show(ui, |pui| {
            // Reversed, as in every figure: the first controller is drawn on top.
            for (i, RateSeries { label, points: pts }) in series.iter().enumerate().rev() {
                let colour = controller_colour(label, i);
                let xy: Vec<[f64; 2]> = pts
                    .iter()
                    .map(|(x, k, n)| [*x, *k as f64 / (*n).max(1) as f64])
                    .collect();
                pui.line(
                    Line::new(label.clone(), PlotPoints::from(xy.clone()))
                        .color(colour)
                        .width(1.5),
                );
                pui.points(
                    Points::new(label.clone(), PlotPoints::from(xy))
                        .color(colour)
                        .radius(3.0),
                );
                for (x, k, n) in pts {
                    if let Some((lo, hi)) = stats::wilson(*k, *n) {
                        pui.line(
                            Line::new(label.clone(), PlotPoints::from(vec![[*x, lo], [*x, hi]]))
                                .color(colour)
                                .width(1.0),
                        );
                    }
                }
            }
        });
}

/// A heat map of `values` (row by row, `cols` per row) with labelled tiles.
pub fn heat_map(
    ui: &mut egui::Ui,
    title: &str,
    x_label: &str,
    y_label: &str,
    values: &[f64],
    cols: usize,
) {
    ui.vertical_centered(|ui| ui.heading(title));
    Plot::new(title)
        .x_axis_label(x_label)
        .y_axis_label(y_label)
        .show_grid(false)
        .width(ui.available_width())
        .height(ui.available_height())
        .show(ui, |pui| {
            pui.heatmap(
                Heatmap::new(values.to_vec(), cols)
                    .show_labels(true)
                    .at(PlotPoint::new(0.0, 0.0))
                    .name(title),
            );
        });
}

fn numeric(text: &str, fallback: usize) -> f64 {
    text.parse::<f64>().unwrap_or(fallback as f64)
}

/// Write the sweep's figures into `dir` (one PNG each); their paths.
pub fn write_figures(plan: &Plan, rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>, Failure> {
    let gpu = GpuContext::new_headless().map_err(|e| Failure::Failed(e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(|e| Failure::Failed(format!("{}: {e}", dir.display())))?;
    let mut renderer = FigureRenderer::new(&gpu);
    let mut written = Vec::new();
    let mut save = |stem: &str, draw: &dyn Fn(&mut egui::Ui)| -> Result<(), Failure> {
        let (w, h) = SIZE;
        let png = renderer
            .render_ui_rgba(&gpu, w, h, draw)
            .and_then(|rgba| encode_png(w, h, &rgba))
            .map_err(|e| Failure::Failed(format!("figure {stem}: {e}")))?;
        let path = dir.join(format!("{stem}.png"));
        std::fs::write(&path, png)
            .map_err(|e| Failure::Failed(format!("{}: {e}", path.display())))?;
        written.push(path);
        Ok(())
    };
    let n_points = plan.points.len();
    let point_tag = |p: usize| -> String {
        if n_points == 1 {
            String::new()
        } else {
            format!(" @{p}")
        }
    };
    for (stem, title, y_label, f) in BOX_METRICS {
        let mut series = Vec::new();
        for p in 0..n_points {
            for (ci, c) in plan.spec.controllers.iter().enumerate() {
                let values: Vec<f64> = rows
                    .iter()
                    .filter(|r| r.point == p && &r.controller == c && !r.diverged)
                    .map(f)
                    .collect();
                if !values.is_empty() {
                    series.push(Series {
                        label: format!("{c}{}", point_tag(p)),
                        colour: controller_colour(c, ci),
                        values,
                    });
                }
            }
        }
        let title = format!("{title} (runs that did not diverge)");
        save(stem, &|ui| box_strip(ui, &title, y_label, &series))?;
    }
    let groups: Vec<Group> = summarise(plan, rows);
    let axes = &plan.spec.axes;
    if let Some(first) = axes.first() {
        // The rate at each value of the first key, pooled over the other keys.
        let mut series = Vec::new();
        for c in &plan.spec.controllers {
            let mut pts = Vec::new();
            for (vi, v) in first.values.iter().enumerate() {
                let (mut k, mut n) = (0, 0);
                for g in groups
                    .iter()
                    .filter(|g| &g.controller == c && g.values[0] == *v)
                {
                    k += g.left_a_tube;
                    n += g.runs;
                }
                if n > 0 {
                    pts.push((numeric(v, vi), k, n));
                }
            }
            series.push(RateSeries {
                label: c.clone(),
                points: pts,
            });
        }
        let title = format!("Runs that left a tube against {} (95 % Wilson)", first.key);
        save("violation-rate", &|ui| {
            rate_plot(ui, &title, &first.key, &series)
        })?;
    }
    if axes.len() >= 2 {
        let (a, b) = (&axes[0], &axes[1]);
        for c in &plan.spec.controllers {
            // Rows: values of the first key; columns: values of the second (others pooled).
            let mut values = Vec::with_capacity(a.values.len() * b.values.len());
            for va in &a.values {
                for vb in &b.values {
                    let xs: Vec<f64> = groups
                        .iter()
                        .filter(|g| &g.controller == c && g.values[0] == *va && g.values[1] == *vb)
                        .filter_map(|g| g.cost_feedback.map(|s| s.mean))
                        .collect();
                    values.push(stats::spread(&xs).map(|s| s.mean).unwrap_or(f64::NAN));
                }
            }
            let title = format!(
                "Mean feedback cost of {c}: {} (rows) × {} (columns)",
                a.key, b.key
            );
            save(&format!("heatmap-cost-feedback-{c}"), &|ui| {
                heat_map(ui, &title, &b.key, &a.key, &values, b.values.len())
            })?;
        }
    }
    Ok(written)
}
