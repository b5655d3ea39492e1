//! The evaluation-cost landscape of the nominal law over two of its gains (TRAINING.md, "The
//! landscape"): the cost `train` reports (the undiscounted feedback cost of both steps on the
//! held-out evaluation starts, [`evaluate`]) of the nominal law with gains (k1, k2, k3) (METHOD.md
//! 2.1: v_c = v_r cos e3 + k1 e1, ω_c = ω_r + k2 v_r e2 + k3 v_r sin e3; k_velocity the scenario's)
//! over a k2 × k3 grid at one k1.
//!
//! **Which k1.** The slice goes through the best law of a coarse scan of all three gains (k1 ×
//! every `stride`-th k2 and k3 of the grid): a slice at the tuned nominal's k1 would show where
//! the tuned law sits but not the best the family reaches, and the coarse k2, k3 lie on the fine
//! grid, so the slice's optimum is never worse than the scan's (nor than the tuned law's, when
//! the scan holds its gains, as the default grid does).
//!
//! **Points on it.** A general 2 × 3 step-1 gain K (the LQR's, `irl-pi`'s R1⁻¹BᵀP1,
//! `gain-search`'s) is not on the family K(k1, k2, k3) = [[k1, 0, 0], [0, k2 v_r, k3 v_r]]:
//! [`project`] gives its least-squares fit, which puts each gain on its own entry (k1 = K11,
//! k2 = K22/v_r, k3 = K23/v_r) and leaves the other three entries as the residual. A point is
//! drawn at its projection and labelled with its own evaluated cost; its k1 need not be the
//! slice's.
//!
//! Every cell is independent of the others and a function of the scenario alone, so the result
//! is the same whatever order or thread computes the cells ([`landscape_with`]).

use super::evaluation::{Evaluation, evaluate, start_pose};
use crate::Simulation;
use crate::config::{ControllerKind, MAX_TRAINING_STEPS, Scenario, ScenarioError};
use serde::Serialize;

/// At most this many values on one axis.
pub const MAX_AXIS_POINTS: usize = 64;
/// At most this many cells in all (the scan, the slice and the tuned law).
pub const MAX_CELLS: usize = 5000;

/// One gain axis: `n` values evenly from `lo` to `hi`, both included.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub n: usize,
}

impl Axis {
    /// The axis's values.
    pub fn values(&self) -> Vec<f64> {
        let step = (self.hi - self.lo) / (self.n.max(2) - 1) as f64;
        (0..self.n)
            .map(|i| {
                if i + 1 == self.n {
                    self.hi
                } else {
                    self.lo + step * i as f64
                }
            })
            .collect()
    }

    /// What is wrong with the axis, if anything: 0 < lo < hi, both finite, 2 ≤ n ≤
    /// [`MAX_AXIS_POINTS`].
    pub fn check(&self) -> Result<(), String> {
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo > 0.0 && self.hi > self.lo) {
            return Err("needs 0 < LO < HI, both finite (a gain)".into());
        }
        if !(2..=MAX_AXIS_POINTS).contains(&self.n) {
            return Err(format!("N must be 2 to {MAX_AXIS_POINTS} values"));
        }
        Ok(())
    }

    /// `LO:HI:N`, checked.
    pub fn parse(text: &str) -> Result<Axis, String> {
        let parts: Vec<&str> = text.split(':').collect();
        let [lo, hi, n] = parts[..] else {
            return Err("expected LO:HI:N, e.g. 1:13:25".into());
        };
        let (Ok(lo), Ok(hi), Ok(n)) = (lo.parse(), hi.parse(), n.parse()) else {
            return Err("expected LO:HI:N, two numbers and a whole number, e.g. 1:13:25".into());
        };
        let a = Axis { lo, hi, n };
        a.check()?;
        Ok(a)
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.lo, self.hi, self.n)
    }
}

/// The grid: the k2 × k3 slice, and the coarse scan of k1 × every `stride`-th value of k2 and
/// k3 (their last value included) that picks the slice's k1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LandscapeGrid {
    pub k1: Axis,
    pub k2: Axis,
    pub k3: Axis,
    pub stride: usize,
}

impl Default for LandscapeGrid {
    /// k1 1 … 4 (4 values), k2 and k3 1 … 13 (13 values), the scan every 3rd (1, 4, 7, 10,
    /// 13): 270 cells, about 36 ms each on `paper` (one core). The tuned law (2, 4, 4) is in the
    /// scan; the study's (1, 10, 4) and the projections of the LQR and of `gain-search`'s laws
    /// on `paper` are inside the slice's range.
    fn default() -> Self {
        LandscapeGrid {
            k1: Axis {
                lo: 1.0,
                hi: 4.0,
                n: 4,
            },
            k2: Axis {
                lo: 1.0,
                hi: 13.0,
                n: 13,
            },
            k3: Axis {
                lo: 1.0,
                hi: 13.0,
                n: 13,
            },
            stride: 3,
        }
    }
}

/// Every `stride`-th index below `n`, and the last.
fn strided(n: usize, stride: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..n).step_by(stride.max(1)).collect();
    if out.last() != Some(&(n - 1)) {
        out.push(n - 1);
    }
    out
}

impl LandscapeGrid {
    /// The cells it evaluates: the scan, the slice and the tuned law.
    pub fn cells(&self) -> usize {
        let scan = strided(self.k2.n, self.stride).len() * strided(self.k3.n, self.stride).len();
        self.k1.n * scan + self.k2.n * self.k3.n + 1
    }

    /// The scenario's error model `robot_frame` (the family is the robot's), each axis valid
    /// (one line naming its flag and value), the stride at least 1, at most
    /// [`MAX_CELLS`] cells and [`MAX_TRAINING_STEPS`] simulated steps, checked before any runs.
    pub fn check(&self, s: &Scenario) -> Result<(), ScenarioError> {
        if s.method.error_model != crate::config::ErrorModel::RobotFrame {
            return Err(ScenarioError(format!(
                "--landscape: maps the robot's nominal family (k1, k2, k3) of robot_frame; method.error_model = {} has one gain (nominal.k_look_ahead) and no landscape",
                s.method.error_model.name()
            )));
        }
        for (flag, a) in [
            ("--landscape-k1", self.k1),
            ("--landscape-k2", self.k2),
            ("--landscape-k3", self.k3),
        ] {
            a.check()
                .map_err(|e| ScenarioError(format!("{flag} `{a}`: {e}")))?;
        }
        if self.stride == 0 {
            return Err(ScenarioError(
                "--landscape-stride `0`: must be at least 1".into(),
            ));
        }
        let cells = self.cells();
        if cells > MAX_CELLS {
            return Err(ScenarioError(format!(
                "--landscape-k2 `{}`, --landscape-k3 `{}`: {cells} cells with the k1 scan; at most {MAX_CELLS} — fewer values or a larger --landscape-stride",
                self.k2, self.k3
            )));
        }
        let run = crate::config::whole_steps(s.training.eval_length, s.dt)
            .unwrap_or_else(|n| n.ceil().max(0.0) as u64);
        let steps = (cells as u64)
            .checked_mul(s.training.eval_starts.len() as u64)
            .and_then(|n| n.checked_mul(run));
        match steps {
            Some(n) if n <= MAX_TRAINING_STEPS => Ok(()),
            _ => Err(ScenarioError(format!(
                "--landscape-k2 `{}`, --landscape-k3 `{}`: {cells} cells × {} evaluation starts × {run} steps is more than {MAX_TRAINING_STEPS} steps — fewer values, or shorter training.eval_length",
                self.k2,
                self.k3,
                s.training.eval_starts.len()
            ))),
        }
    }
}

/// One evaluated law of the family.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Cell {
    /// (k1, k2, k3).
    pub gains: [f64; 3],
    pub eval: Evaluation,
}

impl Cell {
    /// No evaluation run touched a tube (a violation) or diverged, and the cost is finite:
    /// what `gain-search` requires of a candidate.
    pub fn safe(&self) -> bool {
        self.eval.violations == 0 && !self.eval.diverged && self.eval.cost_feedback.is_finite()
    }
}

/// The landscape of task `task`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Landscape {
    pub task: usize,
    /// The task's reference speed at t = 0 (what [`project`] divides by).
    pub v_r: f64,
    /// Step 2's gain of every cell (the scenario's).
    pub k_velocity: f64,
    pub grid: LandscapeGrid,
    /// The slice's k1: the best safe law of the scan's (the tuned law's if none is safe).
    pub k1: f64,
    pub k2: Vec<f64>,
    pub k3: Vec<f64>,
    /// The slice, k2 fastest: cell (i2, i3) at `i3 * k2.len() + i2`.
    pub cells: Vec<Cell>,
    /// The coarse scan.
    pub scan: Vec<Cell>,
    /// The tuned nominal law: `paper`'s gains (2, 4, 4), the repository's tuned law.
    pub tuned: Cell,
    /// The slice's cheapest safe cell (None if no cell is safe).
    pub optimum: Option<Cell>,
}

impl Landscape {
    /// `cost` relative to the tuned law's (−0.05 = 5 % cheaper).
    pub fn relative(&self, cost: f64) -> f64 {
        cost / self.tuned.eval.cost_feedback - 1.0
    }
    /// Cell (i2, i3) of the slice.
    pub fn cell(&self, i2: usize, i3: usize) -> &Cell {
        &self.cells[i3 * self.k2.len() + i2]
    }
}

/// `paper`'s nominal gains (k1, k2, k3): the tuned nominal law every landscape is measured
/// against (TRAINING.md).
pub fn tuned_gains() -> [f64; 3] {
    let n = Scenario::paper().nominal;
    [n.k1, n.k2, n.k3]
}

/// The nominal law with `gains` evaluated as `train` evaluates the nominal law (the scenario's
/// evaluation starts and length, its k_velocity).
pub fn evaluate_gains(s: &Scenario, task: usize, gains: [f64; 3]) -> Evaluation {
    let mut s = s.clone();
    [s.nominal.k1, s.nominal.k2, s.nominal.k3] = gains;
    let c = Simulation::new(&s, ControllerKind::Nominal).controller;
    evaluate(&s, task, ControllerKind::Nominal, &c)
}

/// The least-squares fit of a step-1 gain K (row-major, robot-frame errors) to the family
/// K(k1, k2, k3) = [[k1, 0, 0], [0, k2 v_r, k3 v_r]] (the module's doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Projection {
    /// (k1, k2, k3) = (K11, K22/v_r, K23/v_r).
    pub gains: [f64; 3],
    /// ‖K − K(k1, k2, k3)‖_F / ‖K‖_F: the part of K off the family (0 for a nominal law).
    pub off_family: f64,
}

/// [`Projection`] of `k` at reference speed `v_r` (> 0).
pub fn project(k: &[[f64; 3]; 2], v_r: f64) -> Projection {
    let off = k[0][1].powi(2) + k[0][2].powi(2) + k[1][0].powi(2);
    let all: f64 = k.iter().flatten().map(|x| x * x).sum();
    Projection {
        gains: [k[0][0], k[1][1] / v_r, k[1][2] / v_r],
        off_family: (off / all.max(f64::MIN_POSITIVE)).sqrt(),
    }
}

/// [`landscape_with`], the cells one after another.
pub fn landscape(
    s: &Scenario,
    task: usize,
    grid: &LandscapeGrid,
) -> Result<Landscape, ScenarioError> {
    landscape_with(s, task, grid, &|gains| {
        gains.iter().map(|g| evaluate_gains(s, task, *g)).collect()
    })
}

/// The landscape of task `task` on `grid` (checked first), `map` evaluating a batch of gains
/// with [`evaluate_gains`] in any order or on any threads (each cell depends on its gains
/// alone), its results in the batch's order.
pub fn landscape_with(
    s: &Scenario,
    task: usize,
    grid: &LandscapeGrid,
    map: &(dyn Fn(&[[f64; 3]]) -> Vec<Evaluation> + Sync),
) -> Result<Landscape, ScenarioError> {
    grid.check(s)?;
    if task >= s.tasks.len() {
        return Err(ScenarioError(format!(
            "the landscape of task {task}: the scenario has {} tasks",
            s.tasks.len()
        )));
    }
    let v_r = start_pose(s, task).v;
    let cells = |gains: Vec<[f64; 3]>| -> Result<Vec<Cell>, ScenarioError> {
        let evals = map(&gains);
        if evals.len() != gains.len() {
            return Err(ScenarioError(format!(
                "the landscape: {} evaluations for {} cells",
                evals.len(),
                gains.len()
            )));
        }
        Ok(gains
            .into_iter()
            .zip(evals)
            .map(|(gains, eval)| Cell { gains, eval })
            .collect())
    };
    let (k1s, k2, k3) = (grid.k1.values(), grid.k2.values(), grid.k3.values());
    let (c2, c3) = (
        strided(k2.len(), grid.stride),
        strided(k3.len(), grid.stride),
    );
    let mut batch = vec![tuned_gains()];
    for &a in &k1s {
        for &j in &c3 {
            for &i in &c2 {
                batch.push([a, k2[i], k3[j]]);
            }
        }
    }
    let mut scan = cells(batch)?;
    let tuned = scan.remove(0);
    let best = |cs: &[Cell]| {
        cs.iter()
            .filter(|c| c.safe())
            .min_by(|a, b| a.eval.cost_feedback.total_cmp(&b.eval.cost_feedback))
            .copied()
    };
    let k1 = best(&scan).map_or(tuned.gains[0], |c| c.gains[0]);
    let slice = cells(
        k3.iter()
            .flat_map(|&c| k2.iter().map(move |&b| [k1, b, c]))
            .collect(),
    )?;
    let optimum = best(&slice);
    Ok(Landscape {
        task,
        v_r,
        k_velocity: s.nominal.k_velocity,
        grid: *grid,
        k1,
        k2,
        k3,
        cells: slice,
        scan,
        tuned,
        optimum,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small grid around the tuned law (the scan holds (2, 4, 4)).
    fn small() -> LandscapeGrid {
        LandscapeGrid {
            k1: Axis {
                lo: 1.0,
                hi: 2.0,
                n: 2,
            },
            k2: Axis {
                lo: 2.0,
                hi: 6.0,
                n: 3,
            },
            k3: Axis {
                lo: 2.0,
                hi: 6.0,
                n: 3,
            },
            stride: 1,
        }
    }

    fn quick() -> Scenario {
        let mut s = Scenario::paper();
        s.training.eval_length = 0.5;
        s
    }

    #[test]
    fn axes_parse_and_bad_ones_are_refused_in_one_line() {
        assert_eq!(
            Axis::parse("1:13:25"),
            Ok(Axis {
                lo: 1.0,
                hi: 13.0,
                n: 25
            })
        );
        assert_eq!(Axis::parse("1:13:25").map(|a| a.values()[1]), Ok(1.5));
        for bad in [
            "1:13", "0:13:25", "13:1:25", "1:13:1", "1:13:65", "a:b:c", "1:inf:3",
        ] {
            assert!(Axis::parse(bad).is_err_and(|e| !e.contains('\n')), "{bad}");
        }
        let s = quick();
        let mut g = LandscapeGrid::default();
        assert_eq!(g.cells(), 4 * 25 + 169 + 1);
        assert!(g.check(&s).is_ok());
        g.k2.n = 100;
        let e = g.check(&s).expect_err("100 values").0;
        assert!(e.starts_with("--landscape-k2 `1:13:100`: "), "{e}");
        // The default grid holds the tuned law, exactly.
        let d = LandscapeGrid::default();
        assert!(d.k1.values().contains(&2.0) && d.k2.values().contains(&4.0));
        g.k2.n = 64;
        g.k3.n = 64;
        g.stride = 1;
        let e = g.check(&s).expect_err("too many cells").0;
        assert!(
            e.contains("cells") && e.contains("at most 5000") && !e.contains('\n'),
            "{e}"
        );
        g.stride = 0;
        assert!(
            g.check(&s)
                .is_err_and(|e| e.0.contains("--landscape-stride `0`"))
        );
    }

    #[test]
    fn the_optimum_is_no_worse_than_the_tuned_law_and_cells_are_the_trained_evaluation() {
        let s = quick();
        let l = landscape(&s, 0, &small()).expect("a landscape");
        assert_eq!(l.cells.len(), 9);
        assert_eq!(l.scan.len(), 18);
        // The tuned law's cell is the nominal law `train` evaluates on `paper`, bit for bit.
        let nominal = super::super::task_reference(&s, 0)
            .expect("reference")
            .nominal;
        assert_eq!(l.tuned.eval, nominal);
        let in_scan = l
            .scan
            .iter()
            .find(|c| c.gains == [2.0, 4.0, 4.0])
            .expect("the scan holds the tuned law");
        assert_eq!(in_scan.eval, l.tuned.eval);
        let opt = l.optimum.expect("a safe cell");
        assert!(opt.eval.cost_feedback <= l.tuned.eval.cost_feedback);
        assert!(
            l.cells
                .iter()
                .filter(|c| c.safe())
                .all(|c| c.eval.cost_feedback >= opt.eval.cost_feedback)
        );
        assert_eq!(opt.gains[0], l.k1);
        // Any thread order gives the same landscape: here the batch evaluated backwards.
        let reversed = landscape_with(&s, 0, &small(), &|g| {
            let mut e: Vec<Evaluation> =
                g.iter().rev().map(|g| evaluate_gains(&s, 0, *g)).collect();
            e.reverse();
            e
        })
        .expect("a landscape");
        assert_eq!(reversed, l);
    }

    #[test]
    fn a_cell_that_touches_a_tube_is_marked() {
        let mut s = quick();
        // A tube that closes fast: the weakest gains cannot keep up.
        s.constraints.tube1.rate = 20.0;
        let l = landscape(&s, 0, &small()).expect("a landscape");
        assert!(l.cells.iter().any(|c| !c.safe() && c.eval.violations > 0));
    }

    #[test]
    fn the_projection_fits_each_gain_to_its_entry() {
        let p = project(&[[2.0, 0.0, 0.0], [0.0, 2.0, 2.0]], 0.5);
        assert_eq!(p.gains, [2.0, 4.0, 4.0]);
        assert_eq!(p.off_family, 0.0);
        let p = project(&[[3.0, 0.0, 0.0], [4.0, 0.0, 0.0]], 1.0);
        assert!((p.off_family - 0.8).abs() < 1e-12);
    }
}
