//! What a headless run writes: `trace.csv` (one row per recorded sample), `summary.json`
//! (whole-run and per-segment metrics, divergence, digest) and the comparison tables.

use crate::scenario::ControllerKind;
use crate::sim::run::metrics::{RunTotals, SegmentMetrics};
use crate::sim::{Simulation, Status};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Divergence {
    pub step: usize,
    pub time_s: f64,
    pub reason: String,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StopPoint {
    pub step: usize,
    pub time_s: f64,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct WeightNorms {
    pub critic1: f64,
    pub actor1: f64,
    pub critic2: f64,
    pub actor2: f64,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub scenario: String,
    pub controller: String,
    pub seed: u64,
    pub steps: usize,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    /// The whole run's IAE, costs, tube ratios, violations and torques.
    #[serde(flatten)]
    pub totals: RunTotals,
    pub diverged: bool,
    pub divergence: Option<Divergence>,
    pub stopped_on_violation: Option<StopPoint>,
    pub trace_digest: String,
    pub final_weight_norms: WeightNorms,
    pub tasks: Vec<SegmentMetrics>,
    /// `run --policy`: the policy file that ran and the scenario it was trained on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<PolicyUsed>,
}

/// The policy a `run --policy` ran, as `summary.json` records it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PolicyUsed {
    /// The `--policy` path as given.
    pub file: String,
    /// The scenario its `policy.json` says it was trained on (name and digest), if it says.
    pub trained_on: Option<crate::sim::controller::irl_pi::PolicyScenario>,
    /// Whether that scenario is the one run (same digest; the seed may differ).
    pub same_scenario: Option<bool>,
}

impl Summary {
    pub fn of(sim: &Simulation, wall_time_s: f64) -> Summary {
        let m = &sim.metrics.whole;
        let w = sim.controller.weight_norms();
        let (divergence, stopped) = match &sim.status {
            Status::Diverged { step, t, reason } => (
                Some(Divergence {
                    step: *step,
                    time_s: *t,
                    reason: reason.clone(),
                }),
                None,
            ),
            Status::Stopped { step, t } => (
                None,
                Some(StopPoint {
                    step: *step,
                    time_s: *t,
                }),
            ),
            _ => (None, None),
        };
        Summary {
            scenario: sim.scenario.name.clone(),
            controller: sim.kind.name().to_string(),
            seed: sim.scenario.seed,
            steps: m.steps,
            sim_time_s: m.steps as f64 * sim.scenario.dt,
            wall_time_s,
            totals: m.totals.clone(),
            diverged: divergence.is_some(),
            divergence,
            stopped_on_violation: stopped,
            trace_digest: sim.trace_digest(),
            final_weight_norms: WeightNorms {
                critic1: w[0],
                actor1: w[1],
                critic2: w[2],
                actor2: w[3],
            },
            tasks: sim.metrics.segments.clone(),
            policy: None,
        }
    }

    /// A short human table of the run.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{} on `{}` (seed {}): {} steps, {:.1} s simulated in {:.3} s ({:.0}× real time)\n",
            self.controller,
            self.scenario,
            self.seed,
            self.steps,
            self.sim_time_s,
            self.wall_time_s,
            self.sim_time_s / self.wall_time_s.max(1e-9)
        );
        s += "segment            task      IAE ζ1   IAE ζ2   cost(fb)  cost(all)  max‖ζ1‖/κ1 (≥1 s) max‖ζ2‖/κ2 (≥1 s) viol\n";
        let row = |name: &str, task: &str, m: &RunTotals| {
            format!(
                "{:<18} {:<8} {:>8.4} {:>8.4} {:>9.4} {:>10.4} {:>10.3} {:>6} {:>10.3} {:>6} {:>5}\n",
                name,
                task,
                m.iae,
                m.iae_velocity,
                m.cumulative_cost_feedback,
                m.cumulative_cost,
                m.max_tube_ratio_1,
                or_dash(m.max_tube_ratio_1_after_1s),
                m.max_tube_ratio_2,
                or_dash(m.max_tube_ratio_2_after_1s),
                m.violations
            )
        };
        for t in &self.tasks {
            s += &row(
                &format!("[{:.1}, {:.1}) s", t.start, t.end),
                &t.task_name,
                &t.totals,
            );
        }
        s += &row("whole run", "", &self.totals);
        if let Some(t) = self.totals.first_violation_time_s {
            s += &format!("first violation at t = {t:.3} s\n");
        }
        if let Some(d) = &self.divergence {
            s += &format!(
                "DIVERGED at step {} (t = {:.3} s): {}\n",
                d.step, d.time_s, d.reason
            );
        }
        s
    }
}

/// Write `trace.csv`: a header row, one row per recorded sample.
pub fn write_trace_csv(sim: &Simulation, path: &Path) -> anyhow::Result<()> {
    write_trace(sim, csv::Writer::from_path(path)?)
}

/// The trace as CSV bytes (for a browser download).
pub fn trace_csv(sim: &Simulation) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_trace(sim, csv::Writer::from_writer(&mut bytes))?;
    Ok(bytes)
}

fn write_trace<W: std::io::Write>(sim: &Simulation, mut w: csv::Writer<W>) -> anyhow::Result<()> {
    for s in &sim.trace.samples {
        w.serialize(s)?;
    }
    w.flush()?;
    Ok(())
}

/// Write `trace.csv` and `summary.json` into `dir`.
pub fn write_run(sim: &Simulation, summary: &Summary, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_trace_csv(sim, &dir.join("trace.csv"))?;
    write_summary(summary, dir)
}

/// Write `summary.json` into `dir` (atomically: a cut file is never left).
pub fn write_summary(summary: &Summary, dir: &Path) -> anyhow::Result<()> {
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary)? + "\n";
    write_atomic(&path, text.as_bytes())
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))
}

/// Write `bytes` to `path` whole or not at all: into a temporary file in the same folder,
/// then renamed over `path`. A failed write (a full disk, a file-size limit) removes the
/// temporary file and leaves `path` as it was, never cut short.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.flush()
    });
    match written.and_then(|()| std::fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            // The temporary file is ours; failing to remove it loses nothing more.
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// One row of the comparison of all controllers on one scenario and seed.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ComparisonRow {
    pub controller: String,
    pub iae: f64,
    pub iae_velocity: f64,
    pub cumulative_cost_feedback: f64,
    pub cumulative_cost: f64,
    /// cost_feedback / lit's cost_feedback.
    pub cost_feedback_vs_lit: f64,
    /// cost / lit's cost.
    pub cost_vs_lit: f64,
    pub iae_vs_lit: f64,
    pub max_tube_ratio_1: f64,
    pub max_tube_ratio_2: f64,
    /// max ‖ζ1‖/κ1 after the first second.
    pub max_tube_ratio_1_after_1s: Option<f64>,
    /// max ‖ζ2‖/κ2 after the first second.
    pub max_tube_ratio_2_after_1s: Option<f64>,
    pub violations: usize,
    pub first_violation_time_s: Option<f64>,
    /// IAE of the last segment (the task-1 revisit in the paper's schedule).
    pub last_segment_iae: f64,
    pub last_segment_critic_distance_to_anchor: Option<f64>,
    pub max_abs_torque: f64,
    pub rms_torque: f64,
    pub diverged: bool,
    /// Where and why it diverged: `t = T s (step N): reason`; empty if it did not.
    pub divergence: String,
}

/// Rows for `summaries` (one per controller, `lit` among them for the ratios).
pub fn comparison(summaries: &[Summary]) -> Vec<ComparisonRow> {
    let lit = summaries
        .iter()
        .find(|s| s.controller == ControllerKind::Lit.name());
    let ratio = |x: f64, f: fn(&Summary) -> f64| lit.map_or(f64::NAN, |l| x / f(l));
    summaries
        .iter()
        .map(|s| {
            let last = s.tasks.last();
            ComparisonRow {
                controller: s.controller.clone(),
                iae: s.totals.iae,
                iae_velocity: s.totals.iae_velocity,
                cumulative_cost_feedback: s.totals.cumulative_cost_feedback,
                cumulative_cost: s.totals.cumulative_cost,
                cost_feedback_vs_lit: ratio(s.totals.cumulative_cost_feedback, |l| {
                    l.totals.cumulative_cost_feedback
                }),
                cost_vs_lit: ratio(s.totals.cumulative_cost, |l| l.totals.cumulative_cost),
                iae_vs_lit: ratio(s.totals.iae, |l| l.totals.iae),
                max_tube_ratio_1: s.totals.max_tube_ratio_1,
                max_tube_ratio_2: s.totals.max_tube_ratio_2,
                max_tube_ratio_1_after_1s: s.totals.max_tube_ratio_1_after_1s,
                max_tube_ratio_2_after_1s: s.totals.max_tube_ratio_2_after_1s,
                violations: s.totals.violations,
                first_violation_time_s: s.totals.first_violation_time_s,
                last_segment_iae: last.map_or(f64::NAN, |t| t.totals.iae),
                last_segment_critic_distance_to_anchor: last
                    .and_then(|t| t.critic_distance_to_first_task_anchor),
                max_abs_torque: s.totals.max_abs_torque,
                rms_torque: s.totals.rms_torque,
                diverged: s.diverged,
                divergence: s.divergence.as_ref().map_or(String::new(), |d| {
                    format!("t = {:.3} s (step {}): {}", d.time_s, d.step, d.reason)
                }),
            }
        })
        .collect()
}

/// One column of the comparison table: its header, its cell for a row, and whether the
/// console table shows it (`comparison.md` shows every column).
struct Column {
    header: &'static str,
    cell: fn(&ComparisonRow) -> String,
    console: bool,
}

fn or_dash(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |x| format!("{x:.3}"))
}

const COLUMNS: &[Column] = &[
    Column {
        header: "controller",
        cell: |r| r.controller.clone(),
        console: true,
    },
    Column {
        header: "IAE ζ1",
        cell: |r| format!("{:.4}", r.iae),
        console: true,
    },
    Column {
        header: "IAE ζ2",
        cell: |r| format!("{:.4}", r.iae_velocity),
        console: true,
    },
    Column {
        header: "cost (feedback)",
        cell: |r| format!("{:.4}", r.cumulative_cost_feedback),
        console: true,
    },
    Column {
        header: "vs lit",
        cell: |r| format!("{:.3}", r.cost_feedback_vs_lit),
        console: true,
    },
    Column {
        header: "cost (whole)",
        cell: |r| format!("{:.4}", r.cumulative_cost),
        console: true,
    },
    Column {
        header: "vs lit",
        cell: |r| format!("{:.3}", r.cost_vs_lit),
        console: true,
    },
    Column {
        header: "IAE vs lit",
        cell: |r| format!("{:.3}", r.iae_vs_lit),
        console: false,
    },
    Column {
        header: "max ‖ζ1‖/κ1",
        cell: |r| format!("{:.3}", r.max_tube_ratio_1),
        console: true,
    },
    Column {
        header: "max ‖ζ1‖/κ1 (t ≥ 1 s)",
        cell: |r| or_dash(r.max_tube_ratio_1_after_1s),
        console: true,
    },
    Column {
        header: "max ‖ζ2‖/κ2",
        cell: |r| format!("{:.3}", r.max_tube_ratio_2),
        console: true,
    },
    Column {
        header: "max ‖ζ2‖/κ2 (t ≥ 1 s)",
        cell: |r| or_dash(r.max_tube_ratio_2_after_1s),
        console: true,
    },
    Column {
        header: "violations",
        cell: |r| r.violations.to_string(),
        console: true,
    },
    Column {
        header: "first violation (s)",
        cell: |r| or_dash(r.first_violation_time_s),
        console: false,
    },
    Column {
        header: "last-segment IAE",
        cell: |r| format!("{:.4}", r.last_segment_iae),
        console: true,
    },
    Column {
        header: "critic ↔ anchor",
        cell: |r| or_dash(r.last_segment_critic_distance_to_anchor),
        console: false,
    },
    Column {
        header: "diverged",
        cell: |r| {
            if r.diverged {
                r.divergence.clone()
            } else {
                "no".to_string()
            }
        },
        console: false,
    },
];

/// The header row, then one row of cells per comparison row, for `columns`.
fn cells(columns: &[&Column], rows: &[ComparisonRow]) -> Vec<Vec<String>> {
    std::iter::once(columns.iter().map(|c| c.header.to_string()).collect())
        .chain(
            rows.iter()
                .map(|r| columns.iter().map(|c| (c.cell)(r)).collect()),
        )
        .collect()
}

/// `comparison.md`: every column, as a Markdown table under `title`.
pub fn comparison_markdown(rows: &[ComparisonRow], title: &str) -> String {
    let columns: Vec<&Column> = COLUMNS.iter().collect();
    let mut s = format!("## {title}\n\n");
    for (i, row) in cells(&columns, rows).iter().enumerate() {
        s += &format!("| {} |\n", row.join(" | "));
        if i == 0 {
            s += &format!("|{}|\n", vec!["---"; columns.len()].join("|"));
        }
    }
    s
}

/// The table `compare` prints: the console columns, aligned (names left, numbers right).
pub fn comparison_console(rows: &[ComparisonRow]) -> String {
    let columns: Vec<&Column> = COLUMNS.iter().filter(|c| c.console).collect();
    let table = cells(&columns, rows);
    let widths: Vec<usize> = (0..columns.len())
        .map(|j| {
            table
                .iter()
                .map(|row| row[j].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = String::new();
    for row in &table {
        let aligned: Vec<String> = row
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(j, (cell, &w))| {
                if j == 0 {
                    format!("{cell:<w$}")
                } else {
                    format!("{cell:>w$}")
                }
            })
            .collect();
        s += aligned.join("  ").trim_end();
        s.push('\n');
    }
    s
}

/// Write `comparison.csv` and `comparison.md` into `dir`.
pub fn write_comparison(rows: &[ComparisonRow], title: &str, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut w = csv::Writer::from_path(dir.join("comparison.csv"))?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    std::fs::write(dir.join("comparison.md"), comparison_markdown(rows, title))?;
    Ok(())
}
