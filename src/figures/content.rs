//! What each figure shows: its panels, series and legend, built from the traces (the drawing is
//! [`super::draw`]'s). One quantity (or one unit) per panel; a colour per controller (the same
//! in every figure); with one or two traces the components of a quantity share a panel and
//! differ by dash, with more (`--ablations`) each component gets its own panel.

use egui::Color32;

use super::catalog::{Figure, TRANSIENT_S, controller_colour};
use super::draw::{Dash, Layout, LegendEntry, MarkerShape, Panel, SWITCH_COLOUR, Series};
use crate::sim::run::trace::{Sample, Trace};

/// Colour of tube bounds ±κ and of the reference path.
const BOUND_COLOUR: Color32 = Color32::from_rgb(90, 90, 90);
/// Colour of the limit line 1 of the tube ratios.
const LIMIT_COLOUR: Color32 = Color32::from_rgb(200, 30, 30);
/// Colour of the component samples in the legend (the dash is what they show).
const COMPONENT_COLOUR: Color32 = Color32::from_rgb(40, 40, 40);
/// Line width of the data series (points).
const SERIES_WIDTH: f32 = 1.5;
/// Traces up to this many share a panel between the components of a quantity.
const SHARED_PANEL_TRACES: usize = 2;
/// The transient gets its own panel when the whole-run range is this many times the range
/// after [`TRANSIENT_S`].
const SPIKE_RATIO: f64 = 1.5;

type Value = fn(&Sample) -> f64;

/// A quantity: its legend/axis name, unit and value.
#[derive(Clone, Copy)]
struct Quantity {
    name: &'static str,
    unit: &'static str,
    value: Value,
}

const fn q(name: &'static str, unit: &'static str, value: Value) -> Quantity {
    Quantity { name, unit, value }
}

/// Samples strided to at most `budget` points, keeping the last.
fn strided(samples: &[Sample], budget: usize) -> impl Iterator<Item = &Sample> {
    let stride = samples.len().div_ceil(budget.max(1)).max(1);
    let last = samples.len().saturating_sub(1);
    samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| i % stride == 0 || *i == last)
        .map(|(_, s)| s)
}

fn points(trace: &Trace, budget: usize, f: impl Fn(&Sample) -> f64) -> Vec<[f64; 2]> {
    strided(&trace.samples, budget)
        .map(|s| [s.t, f(s)])
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect()
}

/// Sorted, de-duplicated task switch times of all traces.
pub fn switch_times(traces: &[&Trace]) -> Vec<f64> {
    let mut t: Vec<f64> = traces
        .iter()
        .flat_map(|tr| tr.task_switches.iter().copied())
        .filter(|t| t.is_finite())
        .collect();
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    t
}

/// The trace's name in legends.
pub fn label(trace: &Trace, i: usize) -> String {
    if trace.label.is_empty() {
        format!("trace {}", i + 1)
    } else {
        trace.label.clone()
    }
}

fn colour(trace: &Trace, i: usize) -> Color32 {
    controller_colour(&trace.label, i)
}

fn controllers_legend(traces: &[&Trace]) -> Vec<LegendEntry> {
    traces
        .iter()
        .enumerate()
        .map(|(i, tr)| LegendEntry {
            name: label(tr, i),
            colour: colour(tr, i),
            dash: Dash::Solid,
            marker: None,
        })
        .collect()
}

fn entry(name: &str, colour: Color32, dash: Dash) -> LegendEntry {
    LegendEntry {
        name: name.to_string(),
        colour,
        dash,
        marker: None,
    }
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A time panel of `quantities` (each dashed differently) for every trace, with the tube
/// bound ±`bound` of the first trace if given.
fn time_panel(
    traces: &[&Trace],
    quantities: &[(Quantity, Dash)],
    bound: Option<Value>,
    switches: &[f64],
    budget: usize,
) -> Panel {
    let unit = quantities.first().map_or("", |(q, _)| q.unit);
    let names: Vec<&str> = quantities.iter().map(|(q, _)| q.name).collect();
    let mut panel = Panel {
        x_label: "t (s)".into(),
        y_label: format!("{} ({unit})", names.join(", ")),
        vlines: switches.to_vec(),
        ..Default::default()
    };
    if let (Some(f), Some(tr)) = (bound, traces.first()) {
        for sign in [1.0, -1.0] {
            panel.series.push(Series {
                colour: BOUND_COLOUR,
                dash: Dash::Short,
                width: 1.2,
                points: points(tr, budget, |s| sign * f(s)),
            });
        }
    }
    // Reversed: the first trace (the chosen controller) is drawn on top.
    for (i, tr) in traces.iter().enumerate().rev() {
        for (qty, dash) in quantities {
            panel.series.push(Series {
                colour: colour(tr, i),
                dash: *dash,
                width: SERIES_WIDTH,
                points: points(tr, budget, qty.value),
            });
        }
    }
    panel
}

/// The panels of `groups` (quantities sharing a panel, with their optional bound), one row
/// each; with more than [`SHARED_PANEL_TRACES`] traces every quantity gets its own panel
/// (solid). `robust`: a t = 0 spike gets a transient panel (see [`with_transient`]).
fn time_rows(
    traces: &[&Trace],
    groups: &[(&[Quantity], Option<Value>)],
    switches: &[f64],
    budget: usize,
    robust: bool,
    legend: &mut Vec<LegendEntry>,
) -> Vec<Vec<(f32, Panel)>> {
    let shared = traces.len() <= SHARED_PANEL_TRACES;
    let dashes = [Dash::Solid, Dash::Dashed];
    let mut rows = Vec::new();
    for (quantities, bound) in groups {
        let sets: Vec<Vec<(Quantity, Dash)>> = if shared {
            vec![
                quantities
                    .iter()
                    .zip(dashes.iter().cycle())
                    .map(|(q, d)| (*q, *d))
                    .collect(),
            ]
        } else {
            quantities.iter().map(|q| vec![(*q, Dash::Solid)]).collect()
        };
        for set in sets {
            if shared && set.len() > 1 {
                for (q, d) in &set {
                    legend.push(entry(q.name, COMPONENT_COLOUR, *d));
                }
            }
            let panel = time_panel(traces, &set, *bound, switches, budget);
            rows.push(if robust {
                with_transient(panel)
            } else {
                vec![(1.0, panel)]
            });
        }
    }
    rows
}

/// A panel whose whole-run range a transient in the first [`TRANSIENT_S`] s would flatten
/// becomes two: the first second at full range (narrow, left) and the whole run with the
/// y-range of t ≥ [`TRANSIENT_S`] s (the clipped extreme written in a note).
fn with_transient(panel: Panel) -> Vec<(f32, Panel)> {
    let values = |after: bool| {
        range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(move |p| !after || p[0] >= TRANSIENT_S)
                .map(|p| p[1]),
        )
    };
    let (Some((lo, hi)), Some((lo1, hi1))) = (values(false), values(true)) else {
        return vec![(1.0, panel)];
    };
    let span1 = (hi1 - lo1).max(1e-9);
    if (hi - lo) <= SPIKE_RATIO * span1 {
        return vec![(1.0, panel)];
    }
    let pad = 0.08 * span1;
    let mut early = panel.clone();
    early.x_range = Some((0.0, TRANSIENT_S));
    early.vlines.retain(|t| *t <= TRANSIENT_S);
    early.note = Some(format!("first {TRANSIENT_S} s"));
    let mut whole = panel;
    whole.y_range = Some((lo1 - pad, hi1 + pad));
    let extreme = if lo < lo1 - pad { lo } else { hi };
    whole.note = Some(format!(
        "y-range of t ≥ {TRANSIENT_S} s; clipped: {extreme:.2} in the first second (left)"
    ));
    vec![(0.28, early), (1.0, whole)]
}

/// The layout of `fig` for `traces`, at most `budget` points per series; `compact` (the live
/// plot grid) keeps a transient in the panel (zoom in to see the rest).
pub fn layout(fig: Figure, traces: &[&Trace], budget: usize, compact: bool) -> Layout {
    let switches = switch_times(traces);
    // The arm's errors are its joints' (rad, rad/s; no heading error) and its torques τ1, τ2.
    let arm = traces
        .first()
        .is_some_and(|t| t.plant == crate::sim::config::PlantKind::Arm);
    let mut legend = controllers_legend(traces);
    let rows = match fig {
        Figure::Path => {
            let mut panel = Panel {
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                equal_aspect: true,
                ..Default::default()
            };
            if let Some(tr) = traces.first() {
                panel.series.push(Series {
                    colour: BOUND_COLOUR,
                    dash: Dash::Dashed,
                    width: 1.2,
                    points: strided(&tr.samples, budget)
                        .map(|s| [s.x_ref, s.y_ref])
                        .filter(|p| p[0].is_finite() && p[1].is_finite())
                        .collect(),
                });
                legend.push(entry("reference", BOUND_COLOUR, Dash::Dashed));
                for &t in &switches {
                    if let Some(s) = tr.samples.iter().find(|s| s.t >= t) {
                        panel.dots.push(([s.x_ref, s.y_ref], SWITCH_COLOUR));
                    }
                }
                if !panel.dots.is_empty() {
                    legend.push(LegendEntry {
                        name: "task switch".into(),
                        colour: SWITCH_COLOUR,
                        dash: Dash::Solid,
                        marker: Some(MarkerShape::Dot),
                    });
                }
            }
            // Reversed: the first trace (the chosen controller) is drawn on top.
            for (i, tr) in traces.iter().enumerate().rev() {
                panel.series.push(Series {
                    colour: colour(tr, i),
                    dash: Dash::Solid,
                    width: SERIES_WIDTH,
                    points: strided(&tr.samples, budget)
                        .map(|s| [s.x, s.y])
                        .filter(|p| p[0].is_finite() && p[1].is_finite())
                        .collect(),
                });
            }
            vec![vec![(1.0, panel)]]
        }
        Figure::TrackingErrors => {
            legend_bound(&mut legend, "±κ1");
            let joints = [q("e1", "rad", |s| s.e1), q("e2", "rad", |s| s.e2)];
            let position = [q("e1", "m", |s| s.e1), q("e2", "m", |s| s.e2)];
            let heading = [q("e3", "rad", |s| s.e3)];
            let groups: &[(&[Quantity], Option<Value>)] = if arm {
                &[(&joints, Some(|s| s.kappa1))]
            } else {
                &[
                    (&position, Some(|s| s.kappa1)),
                    (&heading, Some(|s| s.kappa1)),
                ]
            };
            time_rows(traces, groups, &switches, budget, false, &mut legend)
        }
        Figure::VelocityErrors => {
            legend_bound(&mut legend, "±κ2");
            let (first, second) = if arm {
                (
                    [q("ζ2,1", "rad/s", |s| s.z2_v)],
                    [q("ζ2,2", "rad/s", |s| s.z2_omega)],
                )
            } else {
                (
                    [q("ζ2,v", "m/s", |s| s.z2_v)],
                    [q("ζ2,ω", "rad/s", |s| s.z2_omega)],
                )
            };
            time_rows(
                traces,
                &[(&first, Some(|s| s.kappa2)), (&second, Some(|s| s.kappa2))],
                &switches,
                budget,
                false,
                &mut legend,
            )
        }
        Figure::Torques => time_rows(
            traces,
            &[(
                &if arm {
                    [q("τ1", "N·m", |s| s.tau_r), q("τ2", "N·m", |s| s.tau_l)]
                } else {
                    [q("τr", "N·m", |s| s.tau_r), q("τl", "N·m", |s| s.tau_l)]
                },
                None,
            )],
            &switches,
            budget,
            !compact,
            &mut legend,
        ),
        Figure::Iae => time_rows(
            traces,
            &[(
                &[q("IAE of ζ1", if arm { "rad·s" } else { "m·s" }, |s| {
                    s.iae
                })],
                None,
            )],
            &switches,
            budget,
            false,
            &mut legend,
        ),
        Figure::CumulativeCost => time_rows(
            traces,
            &[(&[q("cumulative cost", "-", |s| s.cumulative_cost)], None)],
            &switches,
            budget,
            false,
            &mut legend,
        ),
        Figure::WeightNorms => {
            let panel = |name: &'static str, f: Value| {
                time_panel(
                    traces,
                    &[(q(name, "Frobenius norm", f), Dash::Solid)],
                    None,
                    &switches,
                    budget,
                )
            };
            vec![
                vec![
                    (1.0, panel("critic 1", |s| s.critic1_norm)),
                    (1.0, panel("actor 1", |s| s.actor1_norm)),
                ],
                vec![
                    (1.0, panel("critic 2", |s| s.critic2_norm)),
                    (1.0, panel("actor 2", |s| s.actor2_norm)),
                ],
            ]
        }
        Figure::BellmanErrors => time_rows(
            traces,
            &[
                (&[q("ε̂_B1", "per unit time", |s| s.bellman_error_1)], None),
                (&[q("ε̂_B2", "per unit time", |s| s.bellman_error_2)], None),
            ],
            &switches,
            budget,
            false,
            &mut legend,
        ),
        Figure::TubeRatios => {
            legend.push(entry("limit 1", LIMIT_COLOUR, Dash::Short));
            let ratio = |name: &'static str, f: Value| {
                let mut p = time_panel(
                    traces,
                    &[(q(name, "-", f), Dash::Solid)],
                    None,
                    &switches,
                    budget,
                );
                p.hlines.push((1.0, LIMIT_COLOUR, Dash::Short));
                p.y_include.push(0.0);
                p
            };
            vec![
                vec![(1.0, ratio("‖ζ1‖/κ1", |s| s.z1_norm / s.kappa1))],
                vec![(1.0, ratio("‖ζ2‖/κ2", |s| s.z2_norm / s.kappa2))],
            ]
        }
    };
    if !switches.is_empty() && fig != Figure::Path {
        legend.push(entry("task switch", SWITCH_COLOUR, Dash::Dotted));
    }
    // The x-axis label only under the bottom row.
    let mut rows = rows;
    let n = rows.len();
    for row in rows.iter_mut().take(n.saturating_sub(1)) {
        for (_, p) in row.iter_mut() {
            p.x_label.clear();
        }
    }
    Layout { rows, legend }
}

fn legend_bound(legend: &mut Vec<LegendEntry>, name: &str) {
    legend.push(entry(name, BOUND_COLOUR, Dash::Short));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(label: &str, n: usize, spike: bool) -> Trace {
        Trace {
            label: label.into(),
            samples: (0..n)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    Sample {
                        t,
                        tau_r: if spike && i == 0 { -15.0 } else { t.sin() },
                        tau_l: t.cos(),
                        z1_norm: 0.1,
                        kappa1: 0.2,
                        z2_norm: 0.1,
                        kappa2: 0.4,
                        ..Default::default()
                    }
                })
                .collect(),
            ..Default::default()
        }
    }

    /// The arm's figures say joint units: e1, e2 in rad (no heading error row), ζ2 per joint in
    /// rad/s, τ1 and τ2, IAE in rad·s; the robot's keep metres.
    #[test]
    fn the_arms_figures_label_its_joints_in_radians() {
        let robot = trace("proposed", 50, false);
        let arm = Trace {
            plant: crate::sim::config::PlantKind::Arm,
            ..robot.clone()
        };
        let labels = |fig, t: &Trace| -> Vec<String> {
            layout(fig, &[t], 1000, false)
                .rows
                .iter()
                .flat_map(|r| r.iter().map(|(_, p)| p.y_label.clone()))
                .collect()
        };
        assert_eq!(labels(Figure::TrackingErrors, &arm), ["e1, e2 (rad)"]);
        assert_eq!(
            labels(Figure::TrackingErrors, &robot),
            ["e1, e2 (m)", "e3 (rad)"]
        );
        assert_eq!(
            labels(Figure::VelocityErrors, &arm),
            ["ζ2,1 (rad/s)", "ζ2,2 (rad/s)"]
        );
        assert_eq!(
            labels(Figure::VelocityErrors, &robot),
            ["ζ2,v (m/s)", "ζ2,ω (rad/s)"]
        );
        assert_eq!(labels(Figure::Torques, &arm), ["τ1, τ2 (N·m)"]);
        assert_eq!(labels(Figure::Iae, &arm), ["IAE of ζ1 (rad·s)"]);
        assert_eq!(labels(Figure::Iae, &robot), ["IAE of ζ1 (m·s)"]);
    }

    #[test]
    fn a_t0_spike_gets_a_transient_panel_and_a_robust_range() {
        let a = trace("lit", 100, true);
        let l = layout(Figure::Torques, &[&a], 1000, false);
        assert_eq!(l.rows.len(), 1);
        let row = &l.rows[0];
        assert_eq!(row.len(), 2, "the first second beside the whole run");
        assert_eq!(row[0].1.x_range, Some((0.0, TRANSIENT_S)));
        let (lo, hi) = row[1].1.y_range.expect("robust y-range");
        assert!(
            lo > -1.5 && hi < 1.5,
            "range {lo}..{hi} ignores the -15 spike"
        );
        // Without the spike, one panel with the data's range.
        let b = trace("lit", 100, false);
        assert_eq!(layout(Figure::Torques, &[&b], 1000, false).rows[0].len(), 1);
    }

    #[test]
    fn many_traces_split_the_components_into_panels() {
        let ts: Vec<Trace> = ["proposed", "lit", "no-ll"]
            .iter()
            .map(|n| trace(n, 20, false))
            .collect();
        let refs: Vec<&Trace> = ts.iter().collect();
        assert_eq!(
            layout(Figure::TrackingErrors, &refs[..2], 100, false)
                .rows
                .len(),
            2
        );
        assert_eq!(
            layout(Figure::TrackingErrors, &refs, 100, false).rows.len(),
            3
        );
        // One colour per controller, the same wherever it is drawn.
        let l = layout(Figure::TubeRatios, &refs, 100, false);
        let colours: Vec<Color32> = l.rows[0][0].1.series.iter().map(|s| s.colour).collect();
        assert_eq!(colours.len(), 3);
        // The first trace (the chosen controller) last, on top.
        assert_eq!(colours[2], controller_colour("proposed", 5));
        assert_eq!(colours[0], controller_colour("no-ll", 0));
        assert_ne!(colours[1], colours[2]);
        assert!(l.rows[0][0].1.hlines.iter().any(|h| h.0 == 1.0));
    }
}
