//! The sweep's plan: the options, the presets, and every row fixed (scenario, controller,
//! seed, start) before any run. The options' parsers are [`super::parse`]'s.
//! One concept over 600 lines: the presets (the robot's and the arm's claims) are rows of the
//! plan and are checked against its options here.

use super::parse::{
    Axis, MAX_AXIS_VALUES, MAX_SEEDS, parse_axis, parse_controllers, parse_seeds, parse_shard,
};
use crate::exit::Failure;
use crate::scenario::{self, ControllerKind, Scenario};
use crate::sim::config::PlantKind;
use crate::sim::safety::start::random_admissible_pose;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// What the command line asks for (`safe-lirl sweep --help` documents each).
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub scenario: String,
    pub seed: Option<u64>,
    pub sets: Vec<String>,
    pub vary: Vec<String>,
    pub controllers: Option<String>,
    pub seeds: Option<String>,
    pub random_starts: Option<usize>,
    /// The part of κ1(0) random starts are drawn inside (default [`DEFAULT_START_FRACTION`]);
    /// only with random starts.
    pub start_fraction: Option<f64>,
    pub preset: Option<String>,
    pub shard: Option<String>,
    pub resume: bool,
    pub traces: bool,
    pub figures: bool,
    pub threads: Option<usize>,
    pub out: PathBuf,
    pub quiet: bool,
    /// The command as typed, for `sweep.json`.
    pub command: String,
}

impl SweepOptions {
    /// The defaults of the command line, writing into `out`.
    pub fn new(out: impl Into<PathBuf>) -> SweepOptions {
        SweepOptions {
            scenario: "paper".into(),
            seed: None,
            sets: Vec::new(),
            vary: Vec::new(),
            controllers: None,
            seeds: None,
            random_starts: None,
            start_fraction: None,
            preset: None,
            shard: None,
            resume: false,
            traces: false,
            figures: false,
            threads: None,
            out: out.into(),
            quiet: true,
            command: String::new(),
        }
    }
}

/// The default of `--start-fraction`.
pub const DEFAULT_START_FRACTION: f64 = 0.9;
/// At most this many `--random-starts` per seed.
pub const MAX_RANDOM_STARTS: usize = 100_000;
/// At most this many grid points, the product of the `--vary` axes' lengths (each holds a
/// scenario).
pub const MAX_GRID_POINTS: usize = 10_000;
/// At most this many rows in one plan: grid points × controllers × seeds × starts.
pub const MAX_ROWS: usize = 1_000_000;
/// At most this many worker threads (`--threads`, `RAYON_NUM_THREADS`).
pub const MAX_THREADS: usize = 256;

/// A built-in sweep: its parts, each the default of its flag.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    pub name: &'static str,
    /// `--controllers`.
    pub controllers: &'static str,
    /// `--seeds`.
    pub seeds: &'static str,
    /// `--random-starts`.
    pub random_starts: usize,
    /// `--vary` (when none is given).
    pub vary: &'static [&'static str],
    /// The plant the scenario must have (`--scenario`; the arm has no built-in name).
    pub plant: PlantKind,
}

/// The built-in presets: `claims` (the robot's claims table, RESULTS.md) and `arm-claims` (the
/// arm's: C1 from random admissible starts over the joint tube, C1' with the paper's unbounded
/// learning, C2 against `lit`, C3 against `no-ll`, with and without the learning bounds).
pub const PRESETS: [Preset; 2] = [
    Preset {
        name: "claims",
        controllers: "proposed,no-barrier,no-ll,lit,nominal",
        seeds: "30",
        random_starts: 20,
        vary: &[],
        plant: PlantKind::Robot,
    },
    Preset {
        name: "arm-claims",
        controllers: "proposed,no-barrier,no-ll,lit",
        seeds: "5",
        random_starts: 20,
        vary: &["bounds.enabled=true,false"],
        plant: PlantKind::Arm,
    },
];

/// What fixes the rows: equal specs give equal rows (checked by `--resume` and `merge`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSpec {
    /// The base scenario (after `--set` and `--seed`) as TOML.
    pub scenario_toml: String,
    pub axes: Vec<Axis>,
    pub controllers: Vec<String>,
    pub seeds: Vec<u64>,
    /// 0: every run starts at the scenario's `initial_pose`.
    pub random_starts: usize,
    pub start_fraction: f64,
}

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRow {
    pub index: usize,
    pub point: usize,
    pub controller: ControllerKind,
    pub seed: u64,
    pub start: Option<usize>,
    pub pose: [f64; 3],
}

/// Every row of a sweep, validated.
pub struct Plan {
    pub spec: PlanSpec,
    /// The scenario at each grid point (axis values applied).
    pub points: Vec<Scenario>,
    pub rows: Vec<PlannedRow>,
    /// Per-segment IAE columns in `runs.csv` (the longest schedule of the grid).
    pub segments: usize,
}

fn load_base(opts: &SweepOptions) -> Result<Scenario, Failure> {
    let mut sets = opts.sets.clone();
    if let Some(seed) = opts.seed {
        sets.push(format!("seed={seed}"));
    }
    scenario::load(&opts.scenario, &sets).map_err(|e| Failure::BadInput(e.0))
}

/// `RAYON_NUM_THREADS`, which sets the workers when `--threads` is not given: unset, or a
/// whole number 0 (every core) to [`MAX_THREADS`]; anything else is refused, not ignored.
pub fn rayon_threads_env() -> Result<(), Failure> {
    let Some(v) = std::env::var_os("RAYON_NUM_THREADS") else {
        return Ok(());
    };
    let text = v.to_string_lossy();
    match text.trim().parse::<usize>() {
        Ok(n) if n <= MAX_THREADS => Ok(()),
        _ => Err(Failure::BadInput(format!(
            "RAYON_NUM_THREADS `{}`: must be a whole number 0 (every core) to {MAX_THREADS}, or unset",
            text.escape_debug()
        ))),
    }
}

/// Apply a preset's defaults where the options leave them open.
fn apply_preset(opts: &SweepOptions) -> Result<SweepOptions, Failure> {
    let mut o = opts.clone();
    if let Some(name) = &opts.preset {
        let Some(p) = PRESETS.iter().find(|p| p.name == name) else {
            return Err(Failure::BadInput(format!(
                "--preset `{name}`: must be one of {}",
                PRESETS.map(|p| p.name).join(", ")
            )));
        };
        o.controllers
            .get_or_insert_with(|| p.controllers.to_string());
        o.seeds.get_or_insert_with(|| p.seeds.to_string());
        o.random_starts.get_or_insert(p.random_starts);
        if o.vary.is_empty() {
            o.vary = p.vary.iter().map(|v| v.to_string()).collect();
        }
    }
    Ok(o)
}

/// Check every input and fix every row; nothing runs. Bad input is one line.
pub fn plan(opts: &SweepOptions) -> Result<Plan, Failure> {
    let opts = apply_preset(opts)?;
    let axes: Vec<Axis> = opts
        .vary
        .iter()
        .map(|v| parse_axis(v))
        .collect::<Result<_, _>>()
        .map_err(Failure::BadInput)?;
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.key == a.key) {
            return Err(Failure::BadInput(format!(
                "--vary `{}`: the key is varied twice",
                a.key
            )));
        }
    }
    let controllers = match &opts.controllers {
        Some(text) => parse_controllers(text).map_err(Failure::BadInput)?,
        None => ControllerKind::ALL.to_vec(),
    };
    if let Some(s) = &opts.shard {
        parse_shard(s).map_err(Failure::BadInput)?;
    }
    let fraction = opts.start_fraction.unwrap_or(DEFAULT_START_FRACTION);
    if !(fraction > 0.0 && fraction < 1.0) {
        return Err(Failure::BadInput(format!(
            "--start-fraction `{fraction}`: must be in (0, 1), the part of κ1(0) to draw inside"
        )));
    }
    if let Some(n) = opts.threads
        && !(1..=MAX_THREADS).contains(&n)
    {
        return Err(Failure::BadInput(format!(
            "--threads `{n}`: must be 1 to {MAX_THREADS}"
        )));
    }
    if opts.random_starts.unwrap_or(0) == 0 && opts.start_fraction.is_some() {
        return Err(Failure::BadInput(format!(
            "--start-fraction `{fraction}`: needs --random-starts N (without it every run starts at the scenario's initial_pose)"
        )));
    }
    if let Some(n) = opts.random_starts
        && n > MAX_RANDOM_STARTS
    {
        return Err(Failure::BadInput(format!(
            "--random-starts `{n}`: at most {MAX_RANDOM_STARTS} per seed"
        )));
    }
    if opts.resume && opts.traces {
        return Err(Failure::BadInput(
            "--traces with --resume: the kept rows would have no trace; run the sweep again without --resume to write every row's trace".into(),
        ));
    }
    rayon_threads_env()?;
    let base = load_base(&opts)?;
    if let Some(p) = PRESETS
        .iter()
        .find(|p| Some(p.name) == opts.preset.as_deref())
        && p.plant != base.plant.kind
    {
        let other = PRESETS.iter().find(|q| q.plant == base.plant.kind);
        return Err(Failure::BadInput(format!(
            "--preset `{}` with --scenario `{}`: the preset is the {}'s, the scenario's plant is the {}{}",
            p.name,
            opts.scenario,
            p.plant.name(),
            base.plant.kind.name(),
            other.map_or_else(String::new, |q| format!(" (use --preset {})", q.name))
        )));
    }
    let seeds = match &opts.seeds {
        Some(text) => parse_seeds(text).map_err(Failure::BadInput)?,
        None => vec![base.seed],
    };
    let random_starts = opts.random_starts.unwrap_or(0);
    let spec = PlanSpec {
        scenario_toml: base.to_toml(),
        axes,
        controllers: controllers.iter().map(|k| k.name().to_string()).collect(),
        seeds,
        random_starts,
        start_fraction: fraction,
    };
    plan_from_spec(spec)
}

/// The axis values of grid point `p` (first axis outermost).
pub(super) fn point_values(axes: &[Axis], mut p: usize) -> Vec<&str> {
    let mut values = vec![""; axes.len()];
    for (i, a) in axes.iter().enumerate().rev() {
        values[i] = &a.values[p % a.values.len()];
        p /= a.values.len();
    }
    values
}

pub(super) fn point_label(axes: &[Axis], values: &[&str]) -> String {
    if axes.is_empty() {
        return "the scenario".into();
    }
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{}={v}", a.key))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The grid points and rows of a spec, counted with checked arithmetic before anything is
/// built: at most [`MAX_GRID_POINTS`] and [`MAX_ROWS`] (and the per-axis, seed and start
/// bounds, for a spec read from a `sweep.json`).
pub fn plan_size(spec: &PlanSpec) -> Result<(usize, usize), Failure> {
    let mut points: Option<usize> = Some(1);
    for a in &spec.axes {
        if a.values.len() > MAX_AXIS_VALUES {
            return Err(Failure::BadInput(format!(
                "--vary `{}`: {} values; at most {MAX_AXIS_VALUES} on one axis",
                a.key,
                a.values.len()
            )));
        }
        points = points.and_then(|p| p.checked_mul(a.values.len()));
    }
    let lengths = || {
        spec.axes
            .iter()
            .map(|a| a.values.len().to_string())
            .collect::<Vec<_>>()
            .join(" × ")
    };
    let points = match points {
        Some(p) if p <= MAX_GRID_POINTS => p,
        Some(p) => {
            return Err(Failure::BadInput(format!(
                "--vary: {} = {p} grid points; at most {MAX_GRID_POINTS}",
                lengths()
            )));
        }
        None => {
            return Err(Failure::BadInput(format!(
                "--vary: {} grid points overflow; at most {MAX_GRID_POINTS}",
                lengths()
            )));
        }
    };
    if spec.seeds.len() as u64 > MAX_SEEDS {
        return Err(Failure::BadInput(format!(
            "--seeds: {} seeds; at most {MAX_SEEDS}",
            spec.seeds.len()
        )));
    }
    if spec.random_starts > MAX_RANDOM_STARTS {
        return Err(Failure::BadInput(format!(
            "--random-starts `{}`: at most {MAX_RANDOM_STARTS} per seed",
            spec.random_starts
        )));
    }
    let rows = points
        .checked_mul(spec.controllers.len())
        .and_then(|r| r.checked_mul(spec.seeds.len()))
        .and_then(|r| r.checked_mul(spec.random_starts.max(1)));
    match rows {
        Some(r) if r <= MAX_ROWS => Ok((points, r)),
        _ => Err(Failure::BadInput(format!(
            "sweep: {points} grid points × {} controllers × {} seeds × {} starts = {} rows; at most {MAX_ROWS} — fewer --vary values, --seeds or --random-starts",
            spec.controllers.len(),
            spec.seeds.len(),
            spec.random_starts.max(1),
            rows.map_or_else(|| "too many".to_string(), |r| r.to_string())
        ))),
    }
}

/// Build the rows of a spec (also what `--resume` and `merge` check against).
pub fn plan_from_spec(spec: PlanSpec) -> Result<Plan, Failure> {
    let controllers: Vec<ControllerKind> = spec
        .controllers
        .iter()
        .map(|c| {
            ControllerKind::parse(c)
                .ok_or_else(|| Failure::BadInput(format!("controller `{c}` unknown")))
        })
        .collect::<Result<_, _>>()?;
    let (n_points, n_rows) = plan_size(&spec)?;
    let mut points = Vec::with_capacity(n_points);
    for p in 0..n_points {
        let values = point_values(&spec.axes, p);
        let sets: Vec<String> = spec
            .axes
            .iter()
            .zip(&values)
            .map(|(a, v)| format!("{}={v}", a.key))
            .collect();
        let s = Scenario::from_toml_str(&spec.scenario_toml, &sets).map_err(|e| {
            Failure::BadInput(format!(
                "grid point {}: {}",
                point_label(&spec.axes, &values),
                e.0
            ))
        })?;
        // γ = 0 is refused for the paper's online critic (config::check_controllers).
        crate::sim::config::check_controllers(&s, controllers.iter().copied()).map_err(|e| {
            Failure::BadInput(format!(
                "grid point {}: {}",
                point_label(&spec.axes, &values),
                e.0
            ))
        })?;
        points.push(s);
    }
    let mut rows = Vec::with_capacity(n_rows);
    let starts: Vec<Option<usize>> = if spec.random_starts == 0 {
        vec![None]
    } else {
        (0..spec.random_starts).map(Some).collect()
    };
    for (p, point) in points.iter().enumerate() {
        // The poses of this grid point, per (seed, start), checked by the validator.
        let mut poses = BTreeMap::new();
        for &seed in &spec.seeds {
            for &start in &starts {
                let pose = match start {
                    None => point.initial_pose,
                    Some(j) => {
                        let mut rng = ChaCha8Rng::seed_from_u64(seed);
                        rng.set_stream(j as u64 + 1);
                        let label = point_label(&spec.axes, &point_values(&spec.axes, p));
                        let q = random_admissible_pose(point, spec.start_fraction, &mut rng);
                        let mut s = point.clone();
                        s.initial_pose = q;
                        s.validate().map_err(|e| {
                            Failure::BadInput(format!(
                                "grid point {label}, seed {seed}, start {j}: {}",
                                e.0
                            ))
                        })?;
                        q
                    }
                };
                poses.insert((seed, start), pose);
            }
        }
        for &controller in &controllers {
            for &seed in &spec.seeds {
                for &start in &starts {
                    rows.push(PlannedRow {
                        index: rows.len(),
                        point: p,
                        controller,
                        seed,
                        start,
                        pose: poses[&(seed, start)],
                    });
                }
            }
        }
    }
    let segments = points
        .iter()
        .map(|s| s.schedule.segments.len())
        .max()
        .unwrap_or(0);
    Ok(Plan {
        spec,
        points,
        rows,
        segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts past their bounds are refused in one line naming the option and the value,
    /// before anything is listed (a count of 10⁹ or 2⁶⁴ − 1 would exhaust memory or panic).
    #[test]
    fn counts_past_their_bounds_are_refused_before_anything_is_listed() {
        let max = u64::MAX.to_string();
        for (text, needles) in [
            (
                "step1.lambda=0.1:0.3:1000000000".to_string(),
                vec!["--vary", "1000000000", "at most 100000"],
            ),
            (
                format!("step1.lambda=0.1:0.3:{max}"),
                vec!["--vary", max.as_str(), "at most 100000"],
            ),
            (
                "step1.lambda=0.1,\n0.2".to_string(),
                vec!["--vary", "line break", "\\n"],
            ),
        ] {
            let e = parse_axis(&text).unwrap_err();
            assert_eq!(e.lines().count(), 1, "{e}");
            for n in needles {
                assert!(e.contains(n), "`{n}` not in: {e}");
            }
        }
        for (text, needle) in [
            ("1..1000000000".to_string(), "1000000000 seeds"),
            (format!("0..{max}"), "18446744073709551616 seeds"),
            (format!("1..{max}"), "18446744073709551615 seeds"),
            (max.clone(), "at most 1000000"),
            ("1000001".to_string(), "at most 1000000"),
            ("-3".to_string(), "`-3` is not a seed"),
        ] {
            let e = parse_seeds(&text).unwrap_err();
            assert!(
                e.contains(&format!("--seeds `{text}`")) && e.contains(needle),
                "{text}: {e}"
            );
        }
        assert_eq!(parse_seeds("1..1000000").unwrap().len(), 1_000_000);

        let refused = |tweak: &dyn Fn(&mut SweepOptions), needles: &[&str]| {
            let mut o = SweepOptions::new("unused");
            o.sets = vec!["duration=1".into()];
            tweak(&mut o);
            let Err(Failure::BadInput(e)) = plan(&o) else {
                panic!("{needles:?}: accepted")
            };
            assert_eq!(e.lines().count(), 1, "{e}");
            for n in needles {
                assert!(e.contains(n), "`{n}` not in: {e}");
            }
        };
        refused(
            &|o| o.random_starts = Some(1_000_000_000),
            &["--random-starts `1000000000`", "at most 100000"],
        );
        refused(
            &|o| o.random_starts = Some(usize::MAX),
            &["--random-starts", "at most 100000"],
        );
        refused(
            &|o| {
                o.vary = vec![
                    "step1.lambda=0.1:0.3:100000".into(),
                    "step2.lambda=0.1:0.3:100000".into(),
                ]
            },
            &[
                "--vary",
                "100000 × 100000",
                "10000000000 grid points",
                "at most 10000",
            ],
        );
        // Under each bound alone, over the bound on rows.
        refused(
            &|o| o.seeds = Some("1000000".into()),
            &[
                "6 controllers × 1000000 seeds",
                "6000000 rows",
                "at most 1000000",
            ],
        );
        refused(
            &|o| o.threads = Some(100_000_000),
            &["--threads `100000000`", "1 to 256"],
        );
        refused(&|o| o.threads = Some(0), &["--threads `0`", "1 to 256"]);
        refused(
            &|o| o.start_fraction = Some(0.5),
            &["--start-fraction `0.5`", "--random-starts"],
        );
        refused(
            &|o| {
                o.start_fraction = Some(0.5);
                o.random_starts = Some(0);
            },
            &["--start-fraction `0.5`", "--random-starts"],
        );
        refused(
            &|o| {
                o.resume = true;
                o.traces = true;
            },
            &["--traces with --resume"],
        );
        // A spec read back (a sweep.json) is bounded the same way.
        let mut o = SweepOptions::new("unused");
        o.sets = vec!["duration=1".into()];
        let mut spec = plan(&o).unwrap().spec;
        spec.random_starts = usize::MAX;
        assert!(matches!(plan_from_spec(spec), Err(Failure::BadInput(_))));
    }

    #[test]
    fn the_plan_is_a_grid_and_refuses_bad_grid_points_by_name() {
        let mut o = SweepOptions::new("unused");
        o.vary = vec!["step1.lambda=0.1,0.2".into(), "svd.delta0=0:0.01:3".into()];
        o.controllers = Some("lit,nominal".into());
        o.seeds = Some("2".into());
        o.random_starts = Some(2);
        let p = plan(&o).unwrap();
        assert_eq!(p.points.len(), 6);
        assert_eq!(p.rows.len(), 6 * 2 * 2 * 2);
        assert_eq!(p.points[1].svd.delta0, 0.005);
        assert_eq!(p.points[3].step1.lambda, 0.2);
        // Paired rows (same point, seed, start) share the pose across controllers.
        let (a, b) = (&p.rows[0], &p.rows[4]);
        assert_eq!(
            (a.controller, b.controller),
            (ControllerKind::Lit, ControllerKind::Nominal)
        );
        assert_eq!((a.seed, a.start, a.pose), (b.seed, b.start, b.pose));
        assert_ne!(p.rows[0].pose, p.rows[1].pose);
        o.vary = vec!["step1.lambda=0.1,-1".into()];
        let Err(Failure::BadInput(e)) = plan(&o) else {
            panic!("a refused grid point")
        };
        assert!(
            e.contains("grid point step1.lambda=-1") && e.contains("step1.lambda"),
            "{e}"
        );
        o.vary = vec!["step1.lambdaa=0.1".into()];
        let Err(Failure::BadInput(e)) = plan(&o) else {
            panic!("an unknown key")
        };
        assert!(e.contains("lambdaa"), "{e}");
    }
}
