//! The figures of a training run (assets/docs/TRAINING.md, "The landscape"): the evaluation-cost
//! landscape of the nominal law over k2 × k3 ([`training::landscape`]) with the laws of the run
//! on it, and the learning curve with the reference laws' costs as horizontal lines. Laid out
//! as [`Layout`]s and drawn by [`super::draw`], so the Learning panel, the PNG and the SVG are
//! one figure code.

use egui::Color32;

use super::catalog::{controller_colour, trace_colour};
use super::draw::{self, CellRect, Dash, Layout, LegendEntry, Marker, MarkerShape, Panel, Series};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::controller::irl_pi::linear::LinearGains;
use crate::sim::training::landscape::{self, Landscape, project};
use crate::sim::training::{Evaluation, TrainingResult, p1_gain};

/// A law of the run, at its projection onto the nominal family.
#[derive(Clone, Debug, PartialEq)]
pub struct Law {
    /// (k1, k2, k3) of its projection ([`landscape::project`]).
    pub gains: [f64; 3],
    /// The part of its step-1 gain off the family (0 for a nominal law).
    pub off_family: f64,
    /// Its own evaluation cost (not the projection's).
    pub cost: f64,
}

/// What the two figures show of a training run (the landscape comes apart: it costs seconds).
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingFigures {
    /// `irl-pi`, `gain-search`, or the online learner trained.
    pub controller: String,
    /// The task the landscape and the lines are of (the first trained).
    pub task: usize,
    /// Evaluation cost per iteration, per trained task: (task, [[iteration, cost]]).
    pub curves: Vec<(usize, Vec<[f64; 2]>)>,
    /// `irl-pi`'s iterations whose fit was rejected (the policy kept): [iteration, cost of the
    /// first task].
    pub rejected: Vec<[f64; 2]>,
    /// The law training started from (the scenario's nominal).
    pub start: Law,
    /// The tuned nominal law (`paper`'s gains).
    pub tuned: Law,
    /// The step-1 LQR (run as `irl-pi`'s limit).
    pub lqr: Law,
    /// Each `irl-pi` policy or each new `gain-search` incumbent, in order (empty for the online
    /// learners, whose laws are not linear).
    pub path: Vec<Law>,
    /// The `gain-search` law of `train --optimum`.
    pub search_optimum: Option<Law>,
}

fn nominal_law(gains: [f64; 3], cost: f64) -> Law {
    Law {
        gains,
        off_family: 0.0,
        cost,
    }
}

impl TrainingFigures {
    /// The figures' data of `result` on `s`: `tuned` is the tuned law's evaluation
    /// ([`landscape::evaluate_gains`] of [`landscape::tuned_gains`]), `optimum` the law of
    /// `--optimum`. None without a reference of the first trained task.
    pub fn of(
        result: &TrainingResult,
        s: &Scenario,
        tuned: &Evaluation,
        optimum: Option<&LinearGains>,
    ) -> Option<TrainingFigures> {
        let task = *s.training.tasks.first()?;
        let r = result.reference(task)?;
        let n = &s.nominal;
        let start_gains = [n.k1, n.k2, n.k3];
        let cost_of = |k: usize, rel: f64| {
            result
                .reference(k)
                .map_or(f64::NAN, |x| (1.0 + rel) * x.nominal.cost_feedback)
        };
        let mut tasks: Vec<usize> = result.references.iter().map(|x| x.task).collect();
        tasks.sort_unstable();
        let curves = tasks
            .iter()
            .map(|&k| {
                let pts = result
                    .records
                    .iter()
                    .filter_map(|x| {
                        let rel = x.relative_by_task.iter().find(|t| t.0 == k)?.1;
                        Some([x.iteration as f64, cost_of(k, rel)])
                    })
                    .collect();
                (k, pts)
            })
            .collect();
        let rejected = result
            .records
            .iter()
            // `gain-search`'s "not accepted" is a generation that kept its incumbent.
            .filter(|x| result.kind == ControllerKind::IrlPi && x.accepted == Some(false))
            .filter_map(|x| {
                let rel = x.relative_by_task.iter().find(|t| t.0 == task)?.1;
                Some([x.iteration as f64, cost_of(task, rel)])
            })
            .collect();
        let at = |k: &[[f64; 3]; 2], cost: f64| {
            let p = project(k, r.v_r);
            Law {
                gains: p.gains,
                off_family: p.off_family,
                cost,
            }
        };
        let mut path: Vec<Law> = Vec::new();
        for x in &result.records {
            let Some(rel) = x.relative_by_task.iter().find(|t| t.0 == task).map(|t| t.1) else {
                continue;
            };
            let cost = cost_of(task, rel);
            let law = match (result.kind, &x.search, &x.p1) {
                (ControllerKind::GainSearch, Some(g), _) => at(&g.gains.k, cost),
                (ControllerKind::IrlPi, _, Some(p)) => {
                    at(&p1_gain(p, s.step1.r, s.method.error_model), cost)
                }
                (ControllerKind::GainSearch | ControllerKind::IrlPi, _, _) => {
                    nominal_law(start_gains, cost)
                }
                _ => continue,
            };
            // A generation that kept its incumbent adds no point.
            if path.last().is_none_or(|l| l.gains != law.gains) {
                path.push(law);
            }
        }
        Some(TrainingFigures {
            controller: result.kind.name().to_string(),
            task,
            curves,
            rejected,
            start: nominal_law(start_gains, r.nominal.cost_feedback),
            tuned: nominal_law(landscape::tuned_gains(), tuned.cost_feedback),
            lqr: at(&r.lqr_k, r.lqr.cost_feedback),
            path,
            search_optimum: optimum
                .zip(r.optimum)
                .map(|(g, e)| at(&g.k, e.cost_feedback)),
        })
    }

    /// The start law is the tuned law (one point, one line).
    fn start_is_tuned(&self) -> bool {
        self.start.gains == self.tuned.gains
    }

    /// `cost` relative to the tuned law's, as "+1.2 %" (two decimals within ±1 %).
    fn rel(&self, cost: f64) -> String {
        let r = 100.0 * (cost / self.tuned.cost - 1.0);
        if r.abs() < 1.0 {
            format!("{r:+.2} %")
        } else {
            format!("{r:+.1} %")
        }
    }

    /// "iteration" or "generation".
    fn step_name(&self) -> &'static str {
        if self.controller == ControllerKind::GainSearch.name() {
            "generation"
        } else {
            "iteration"
        }
    }
}

/// A gain, short: 4, 3.5, 3.11.
fn short(x: f64) -> String {
    let s = format!("{x:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn gains_text(g: &[f64; 3]) -> String {
    format!("({}, {}, {})", short(g[0]), short(g[1]), short(g[2]))
}

const START_COLOUR: Color32 = Color32::from_rgb(230, 159, 0);
/// Black (light grey on the live UI's dark background, as every black line).
const TUNED_COLOUR: Color32 = Color32::BLACK;
const LQR_COLOUR: Color32 = Color32::from_rgb(0, 158, 115);
const PATH_COLOUR: Color32 = Color32::from_rgb(204, 121, 167);
const OPTIMUM_COLOUR: Color32 = Color32::WHITE;
const SEARCH_OPTIMUM_COLOUR: Color32 = Color32::from_rgb(117, 112, 179);
/// Colour of a cell whose run touched a tube or diverged.
pub const UNSAFE_COLOUR: Color32 = Color32::from_rgb(150, 150, 150);
/// The heat map's ends: cheaper than the tuned law (blue), dearer (vermillion); white at it.
const CHEAPER: Color32 = Color32::from_rgb(0, 114, 178);
const DEARER: Color32 = Color32::from_rgb(213, 94, 0);
/// Costs above the tuned law's by more than this take the top colour.
pub const COLOUR_CAP: f64 = 0.5;
/// The cheaper side of the colour bar reaches at least this far below the tuned law.
pub const COLOUR_FLOOR: f64 = 0.05;
/// Bands of the colour bar.
const BAR_BANDS: usize = 48;

fn mix(a: Color32, b: Color32, t: f64) -> Color32 {
    let t = t.clamp(0.0, 1.0) as f32;
    let m = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
    Color32::from_rgb(m(a.r(), b.r()), m(a.g(), b.g()), m(a.b(), b.b()))
}

/// The heat map's colour of a relative cost `rel`, on the range `lo` ≤ 0 < `hi`.
pub fn cost_colour(rel: f64, (lo, hi): (f64, f64)) -> Color32 {
    if rel < 0.0 && lo < 0.0 {
        mix(Color32::WHITE, CHEAPER, rel / lo)
    } else {
        mix(Color32::WHITE, DEARER, rel / hi)
    }
}

/// The colour range of `l`: its cheapest safe cell (at least [`COLOUR_FLOOR`] below the tuned
/// law, so that a hair's difference does not look like a gain) to its dearest, at most
/// [`COLOUR_CAP`] above.
fn colour_range(l: &Landscape) -> (f64, f64) {
    let rels: Vec<f64> = l
        .cells
        .iter()
        .filter(|c| c.safe())
        .map(|c| l.relative(c.eval.cost_feedback))
        .collect();
    let lo = rels.iter().copied().fold(-COLOUR_FLOOR, f64::min);
    let hi = rels.iter().copied().fold(0.0, f64::max).min(COLOUR_CAP);
    (lo, hi.max(1e-3))
}

/// Cell edges of an axis of `values`: midpoints, and half a step beyond the ends.
fn edges(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    let mut e = Vec::with_capacity(n + 1);
    let step = |i: usize| values[i + 1] - values[i];
    e.push(values[0] - 0.5 * if n > 1 { step(0) } else { 1.0 });
    for i in 0..n.saturating_sub(1) {
        e.push(0.5 * (values[i] + values[i + 1]));
    }
    e.push(values[n - 1] + 0.5 * if n > 1 { step(n - 2) } else { 1.0 });
    e
}

fn marker(at: [f64; 3], shape: MarkerShape, fill: Color32, size: f32) -> Marker {
    Marker {
        at: [at[1], at[2]],
        shape,
        fill,
        size,
    }
}

fn marker_entry(name: String, shape: MarkerShape, colour: Color32) -> LegendEntry {
    LegendEntry {
        name,
        colour,
        dash: Dash::Solid,
        marker: Some(shape),
    }
}

fn line_entry(name: String, colour: Color32, dash: Dash) -> LegendEntry {
    LegendEntry {
        name,
        colour,
        dash,
        marker: None,
    }
}

/// The landscape's title.
pub fn landscape_title(l: &Landscape) -> String {
    format!(
        "Evaluation cost of the nominal law over k2 × k3 at k1 = {} (task {}), vs the tuned nominal",
        short(l.k1),
        l.task
    )
}

/// The landscape: the slice's cells coloured by their cost relative to the tuned law (grey:
/// touched a tube or diverged) beside a colour bar, and the run's laws at their projections.
pub fn landscape_layout(f: &TrainingFigures, l: &Landscape) -> Layout {
    let range = colour_range(l);
    let (e2, e3) = (edges(&l.k2), edges(&l.k3));
    // The grid, widened to every law's point (half a cell beyond), so that none is clipped.
    let mut points: Vec<[f64; 3]> = vec![f.start.gains, f.tuned.gains, f.lqr.gains];
    points.extend(f.path.iter().map(|p| p.gains));
    points.extend(f.search_optimum.iter().map(|p| p.gains));
    let span = |e: &[f64], k: usize| {
        let pad = 0.5 * (e[1] - e[0]);
        points
            .iter()
            .map(|p| p[k])
            .filter(|v| v.is_finite())
            .fold((e[0], e[e.len() - 1]), |(lo, hi), v| {
                (lo.min(v - pad), hi.max(v + pad))
            })
    };
    let mut map = Panel {
        x_label: "k2 (ω_c = ω_r + k2 v_r e2 + k3 v_r sin e3)".into(),
        y_label: "k3".into(),
        x_range: Some(span(&e2, 1)),
        y_range: Some(span(&e3, 2)),
        note: Some(format!(
            "points: each law's step-1 gain projected onto (k1, k2, k3) by least squares (its k1 may differ), with its own cost; k_velocity {}",
            short(l.k_velocity)
        )),
        ..Default::default()
    };
    for i3 in 0..l.k3.len() {
        for i2 in 0..l.k2.len() {
            let c = l.cell(i2, i3);
            map.cells.push(CellRect {
                min: [e2[i2], e3[i3]],
                max: [e2[i2 + 1], e3[i3 + 1]],
                fill: if c.safe() {
                    cost_colour(l.relative(c.eval.cost_feedback), range)
                } else {
                    UNSAFE_COLOUR
                },
            });
        }
    }
    let mut legend = Vec::new();
    if l.cells.iter().any(|c| !c.safe()) {
        legend.push(marker_entry(
            "touched a tube or diverged".into(),
            MarkerShape::Square,
            UNSAFE_COLOUR,
        ));
    }
    if !f.path.is_empty() {
        let what = if f.step_name() == "generation" {
            "gain-search incumbents"
        } else {
            "irl-pi policies"
        };
        map.series.push(Series {
            colour: PATH_COLOUR,
            dash: Dash::Solid,
            width: 1.5,
            points: f.path.iter().map(|p| [p.gains[1], p.gains[2]]).collect(),
        });
        for p in &f.path {
            map.markers
                .push(marker(p.gains, MarkerShape::Circle, PATH_COLOUR, 3.5));
        }
        let last = f.path.last().map_or(f64::NAN, |p| p.cost);
        legend.push(marker_entry(
            format!("{what} ({}), last {}", f.path.len(), f.rel(last)),
            MarkerShape::Circle,
            PATH_COLOUR,
        ));
    }
    let mut laws: Vec<(String, &Law, MarkerShape, Color32)> = Vec::new();
    if f.start_is_tuned() {
        laws.push((
            format!("start law = tuned nominal {}", gains_text(&f.tuned.gains)),
            &f.tuned,
            MarkerShape::Diamond,
            TUNED_COLOUR,
        ));
    } else {
        laws.push((
            format!(
                "start law {}: {}",
                gains_text(&f.start.gains),
                f.rel(f.start.cost)
            ),
            &f.start,
            MarkerShape::Square,
            START_COLOUR,
        ));
        laws.push((
            format!("tuned nominal {}", gains_text(&f.tuned.gains)),
            &f.tuned,
            MarkerShape::Diamond,
            TUNED_COLOUR,
        ));
    }
    laws.push((
        format!(
            "step-1 LQR (k1 {}, {:.0} % off the family): {}",
            short(f.lqr.gains[0]),
            100.0 * f.lqr.off_family,
            f.rel(f.lqr.cost)
        ),
        &f.lqr,
        MarkerShape::Triangle,
        LQR_COLOUR,
    ));
    if let Some(o) = &f.search_optimum {
        laws.push((
            format!(
                "gain-search optimum (k1 {}, {:.0} % off): {}",
                short(o.gains[0]),
                100.0 * o.off_family,
                f.rel(o.cost)
            ),
            o,
            MarkerShape::TriangleDown,
            SEARCH_OPTIMUM_COLOUR,
        ));
    }
    let optimum = l
        .optimum
        .map(|c| nominal_law(c.gains, c.eval.cost_feedback));
    if let Some(o) = &optimum {
        laws.push((
            format!("grid optimum {}: {}", gains_text(&o.gains), f.rel(o.cost)),
            o,
            MarkerShape::Circle,
            OPTIMUM_COLOUR,
        ));
    }
    for (name, law, shape, colour) in laws {
        map.markers.push(marker(law.gains, shape, colour, 6.0));
        legend.push(marker_entry(name, shape, colour));
    }
    let (lo, hi) = range;
    let mut bar = Panel {
        y_label: format!(
            "cost vs tuned nominal (%){}",
            if hi >= COLOUR_CAP { ", capped" } else { "" }
        ),
        no_x_axis: true,
        x_range: Some((0.0, 1.0)),
        y_range: Some((100.0 * lo, 100.0 * hi)),
        ..Default::default()
    };
    for b in 0..BAR_BANDS {
        let (a, z) = (
            lo + (hi - lo) * b as f64 / BAR_BANDS as f64,
            lo + (hi - lo) * (b + 1) as f64 / BAR_BANDS as f64,
        );
        bar.cells.push(CellRect {
            min: [0.0, 100.0 * a],
            max: [1.0, 100.0 * z],
            fill: cost_colour(0.5 * (a + z), range),
        });
    }
    Layout {
        rows: vec![vec![(1.0, map), (0.09, bar)]],
        legend,
    }
}

/// A learning curve of at most this many points has a dot on each.
const MAX_DOTTED: usize = 30;

/// The learning curve's title.
pub fn learning_title(f: &TrainingFigures) -> String {
    format!(
        "Learning curve of {}: evaluation feedback cost",
        f.controller
    )
}

/// The learning curve: the evaluation cost per iteration (one line per trained task) and the
/// costs of the start law, the tuned law, the LQR and the optimum (the grid's, `--optimum`'s)
/// of the first task as horizontal lines.
pub fn learning_layout(f: &TrainingFigures, l: Option<&Landscape>) -> Layout {
    let mut panel = Panel {
        x_label: f.step_name().into(),
        y_label: "evaluation feedback cost".into(),
        ..Default::default()
    };
    let mut legend = Vec::new();
    let many = f.curves.len() > 1;
    for (i, (task, pts)) in f.curves.iter().enumerate() {
        let colour = if many {
            trace_colour(i)
        } else {
            controller_colour(&f.controller, 0)
        };
        panel.series.push(Series {
            colour,
            dash: Dash::Solid,
            width: 2.0,
            points: pts.clone(),
        });
        // A dot per evaluated policy, while they are few enough to tell apart.
        if pts.len() <= MAX_DOTTED {
            panel.markers.extend(pts.iter().map(|p| Marker {
                at: *p,
                shape: MarkerShape::Dot,
                fill: colour,
                size: 2.5,
            }));
        }
        legend.push(line_entry(
            if many {
                format!("{}, task {task}", f.controller)
            } else {
                f.controller.clone()
            },
            colour,
            Dash::Solid,
        ));
    }
    let of = if many {
        format!(" (task {})", f.task)
    } else {
        String::new()
    };
    let mut lines: Vec<(String, f64, Color32, Dash)> = Vec::new();
    if f.start_is_tuned() {
        lines.push((
            format!("start law = tuned nominal{of}: {:.3}", f.tuned.cost),
            f.tuned.cost,
            TUNED_COLOUR,
            Dash::Dashed,
        ));
    } else {
        lines.push((
            format!("start law{of}: {}", f.rel(f.start.cost)),
            f.start.cost,
            START_COLOUR,
            Dash::Dashed,
        ));
        lines.push((
            format!("tuned nominal{of}: {:.3}", f.tuned.cost),
            f.tuned.cost,
            TUNED_COLOUR,
            Dash::Dashed,
        ));
    }
    lines.push((
        format!("step-1 LQR{of}: {}", f.rel(f.lqr.cost)),
        f.lqr.cost,
        LQR_COLOUR,
        Dash::Dotted,
    ));
    if let Some(c) = l.and_then(|l| l.optimum) {
        lines.push((
            format!(
                "grid optimum {}{of}: {}",
                gains_text(&c.gains),
                f.rel(c.eval.cost_feedback)
            ),
            c.eval.cost_feedback,
            PATH_COLOUR,
            Dash::Short,
        ));
    }
    if let Some(o) = &f.search_optimum {
        lines.push((
            format!("gain-search optimum{of}: {}", f.rel(o.cost)),
            o.cost,
            SEARCH_OPTIMUM_COLOUR,
            Dash::Short,
        ));
    }
    for (name, v, colour, dash) in lines {
        panel.hlines.push((v, colour, dash));
        legend.push(line_entry(name, colour, dash));
    }
    if !f.rejected.is_empty() {
        for p in &f.rejected {
            panel.markers.push(Marker {
                at: *p,
                shape: MarkerShape::Dot,
                fill: Color32::RED,
                size: 3.5,
            });
        }
        legend.push(marker_entry(
            "rejected fit (policy kept)".into(),
            MarkerShape::Dot,
            Color32::RED,
        ));
    }
    Layout {
        rows: vec![vec![(1.0, panel)]],
        legend,
    }
}

/// Draw the landscape figure (title, legend, the map and its colour bar) into `ui`.
pub fn show_landscape(ui: &mut egui::Ui, f: &TrainingFigures, l: &Landscape) {
    ui.vertical_centered(|ui| ui.heading(landscape_title(l)));
    draw::show_layout(ui, "landscape", &landscape_layout(f, l), false, false);
}

/// Draw the learning-curve figure into `ui`.
pub fn show_learning_curve(ui: &mut egui::Ui, f: &TrainingFigures, l: Option<&Landscape>) {
    ui.vertical_centered(|ui| ui.heading(learning_title(f)));
    draw::show_layout(ui, "learning-curve", &learning_layout(f, l), false, false);
}
