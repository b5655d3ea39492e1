//! `safe-lirl train`: its flags, a progress bar, and the library's training and outputs.

use super::{CommonArgs, load};
use clap::builder::PossibleValue;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use safe_lirl::exit::Failure;
use safe_lirl::scenario::ControllerKind;
use safe_lirl::sim::training;
use safe_lirl::sim::training::landscape::{Axis, LandscapeGrid};

#[derive(Args, Clone)]
pub struct TrainArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Controller: irl-pi (IRL policy iteration), gain-search (policy search over the
    /// nominal law's gains, Nelder–Mead), or proposed, no-barrier, no-ll, no-svd, nominal
    /// (their networks learn online through the episodes). `lit` does not train. irl-pi and
    /// gain-search train on the robot (robot_frame) and the arm (joint errors), not look_ahead.
    #[arg(long, default_value = "irl-pi")]
    pub controller: Trainable,
    /// Iterations per trained task, 1 to 1000: policy-iteration steps (each
    /// `training.episodes` episodes, then a frozen evaluation; default 5) or, for gain-search,
    /// Nelder–Mead generations (default 120).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_iterations)]
    pub iterations: Option<usize>,
    /// A gain-search policy.json (its `gains`): every iteration is also measured against it
    /// (learning.csv's relative_to_optimum, k_distance_to_optimum).
    #[arg(long, value_name = "FILE")]
    pub optimum: Option<std::path::PathBuf>,
    /// Write no figures (learning-curve.png and .svg, and with --landscape landscape.png and
    /// .svg; the PNGs need a graphics adapter, lavapipe will do).
    #[arg(long)]
    pub no_figure: bool,
    /// Also map the evaluation cost of the nominal law over k2 × k3 at the best k1 of a coarse
    /// scan (assets/docs/TRAINING.md, "The landscape"; 270 cells by default, about 10 s on
    /// one core, in parallel on all): DIR/landscape.csv, landscape.png and landscape.svg. The
    /// robot's family only: refused for the arm (error_model = joint), which also gets no figures.
    #[arg(long)]
    pub landscape: bool,
    /// The landscape's k1 scan: LO:HI:N, N values from LO to HI (default 1:4:4); implies
    /// --landscape.
    #[arg(long, value_name = "LO:HI:N", value_parser = Axis::parse)]
    pub landscape_k1: Option<Axis>,
    /// The landscape's k2 axis (default 1:13:13); implies --landscape.
    #[arg(long, value_name = "LO:HI:N", value_parser = Axis::parse)]
    pub landscape_k2: Option<Axis>,
    /// The landscape's k3 axis (default 1:13:13); implies --landscape.
    #[arg(long, value_name = "LO:HI:N", value_parser = Axis::parse)]
    pub landscape_k3: Option<Axis>,
    /// The k1 scan takes every N-th value of k2 and k3 (and the last; default 3); implies
    /// --landscape.
    #[arg(long, value_name = "N", value_parser = parse_stride)]
    pub landscape_stride: Option<usize>,
}

impl TrainArgs {
    /// The landscape's grid, if one was asked for.
    fn landscape_grid(&self) -> Option<LandscapeGrid> {
        let any = self.landscape
            || self.landscape_k1.is_some()
            || self.landscape_k2.is_some()
            || self.landscape_k3.is_some()
            || self.landscape_stride.is_some();
        any.then(|| {
            let d = LandscapeGrid::default();
            LandscapeGrid {
                k1: self.landscape_k1.unwrap_or(d.k1),
                k2: self.landscape_k2.unwrap_or(d.k2),
                k3: self.landscape_k3.unwrap_or(d.k3),
                stride: self.landscape_stride.unwrap_or(d.stride),
            }
        })
    }
}

fn parse_stride(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=64).contains(&n) => Ok(n),
        _ => Err("must be a whole number 1 to 64".into()),
    }
}

/// A controller `train` trains: every selectable one but `lit` (whose RBF networks have no
/// episode protocol), so `--help` and a refusal list what it takes.
#[derive(Clone, Copy)]
pub struct Trainable(pub ControllerKind);

/// [`ControllerKind::SELECTABLE`] without `lit`, in the same order.
const TRAINABLE: [Trainable; ControllerKind::SELECTABLE.len() - 1] = {
    let mut out = [Trainable(ControllerKind::IrlPi); ControllerKind::SELECTABLE.len() - 1];
    let (mut i, mut j) = (0, 0);
    while i < ControllerKind::SELECTABLE.len() {
        if !matches!(ControllerKind::SELECTABLE[i], ControllerKind::Lit) {
            out[j] = Trainable(ControllerKind::SELECTABLE[i]);
            j += 1;
        }
        i += 1;
    }
    out
};

impl ValueEnum for Trainable {
    fn value_variants<'a>() -> &'a [Self] {
        &TRAINABLE
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
}

fn parse_iterations(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=1000).contains(&n) => Ok(n),
        _ => Err("must be a whole number 1 to 1000".into()),
    }
}

/// Generations of `gain-search` when `--iterations` is not given (6-9 s on one core on
/// `paper`, assets/docs/TRAINING.md).
const GAIN_SEARCH_ITERATIONS: usize = 120;

pub fn train(args: &TrainArgs) -> Result<u8, Failure> {
    let scenario = load(&args.common.input)?;
    let kind = args.controller.0;
    let iterations = args.iterations.unwrap_or(match kind {
        ControllerKind::GainSearch => GAIN_SEARCH_ITERATIONS,
        _ => 5,
    });
    // The starts are checked before the output folder is made (train checks them again).
    safe_lirl::sim::config::check_controller(&scenario, kind)?;
    if kind == ControllerKind::GainSearch {
        training::check_eval_starts(&scenario)?;
        training::gain_search::check_budget(&scenario, iterations)?;
    } else {
        training::check_starts(&scenario)?;
        training::check_budget(&scenario, iterations)?;
    }
    let optimum = match &args.optimum {
        Some(path) => {
            let loaded = safe_lirl::train::load_policy(path, &scenario)?;
            let gains = match &loaded.controller {
                safe_lirl::sim::controller::Controller::IrlPi(c) => c.policy.gains,
                _ => None,
            };
            Some(gains.ok_or_else(|| {
                Failure::BadInput(format!(
                    "--optimum `{}`: not a gain-search policy (no `gains`)",
                    path.display()
                ))
            })?)
        }
        None => None,
    };
    let grid = args.landscape_grid();
    if let Some(g) = &grid {
        g.check(&scenario)?;
    }
    safe_lirl::preflight::out_dir(&args.common.out, &[])?;
    let bar = if args.common.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1)
    };
    bar.set_style(
        ProgressStyle::with_template(if kind == ControllerKind::GainSearch {
            "{bar:40} {pos}/{len} generations, eta {eta}"
        } else {
            "{bar:40} {pos}/{len} episodes and evaluations, eta {eta}"
        })
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let result =
        training::train_against(&scenario, kind, iterations, optimum.as_ref(), &mut progress)?;
    bar.finish_and_clear();
    let summary = result.summary(&scenario);
    let out = &args.common.out;
    safe_lirl::train::write_outputs(&result, &summary, out)?;
    let landscape = match &grid {
        Some(g) => {
            let started = std::time::Instant::now();
            let l = safe_lirl::train::compute_landscape(&scenario, g)?;
            Some((l, started.elapsed().as_secs_f64()))
        }
        None => None,
    };
    let mut written = Vec::new();
    let figures = safe_lirl::train::training_figures(&result, &scenario, optimum.as_ref());
    match (&figures, args.no_figure) {
        (Some(f), false) => {
            let (names, warning) =
                safe_lirl::train::write_training_figures(f, landscape.as_ref().map(|l| &l.0), out)?;
            if let Some(w) = warning {
                eprintln!("safe-lirl: {w}");
            }
            written = names;
        }
        _ => {
            if let Some((l, _)) = &landscape {
                let path = out.join("landscape.csv");
                safe_lirl::output::write_atomic(&path, &safe_lirl::train::landscape_csv(l)?)
                    .map_err(|e| Failure::Failed(format!("writing {}: {e}", path.display())))?;
                written.push("landscape.csv".to_string());
            }
        }
    }
    if !args.common.quiet {
        print!("{}", safe_lirl::train::table(&result, &scenario));
        println!(
            "final {:+.1} % vs nominal (mean of the last 3: {:+.1} %), LQR {:+.1} %, {} violations",
            100.0 * summary.final_relative_to_nominal,
            100.0 * summary.mean_last_relative_to_nominal,
            100.0 * summary.lqr_relative_to_nominal,
            summary.violations
        );
        if let (Some(g), Some(n)) = (summary.final_gains, summary.candidates) {
            println!(
                "gain-search: K = [[{:.3}, {:.3}, {:.3}], [{:.3}, {:.3}, {:.3}]], k_velocity = {:.3}; {n} candidates, {} not run (not Hurwitz), {} rejected (touched a tube)",
                g.k[0][0],
                g.k[0][1],
                g.k[0][2],
                g.k[1][0],
                g.k[1][1],
                g.k[1][2],
                g.k_velocity,
                summary.rejected_not_hurwitz.unwrap_or(0),
                summary.rejected_touched_tube.unwrap_or(0)
            );
        }
        if let Some(r) = summary.final_relative_to_optimum {
            println!(
                "vs the gain-search optimum: {:+.1} %, ‖K − K*‖/‖K*‖ {:.3}",
                100.0 * r,
                summary.final_k_distance_to_optimum.unwrap_or(f64::NAN)
            );
        }
        if let Some((l, secs)) = &landscape {
            print!("{}", safe_lirl::train::landscape_line(l, *secs));
        }
        println!(
            "wrote {}/learning.csv, summary.json{}{}",
            out.display(),
            if result.policy().is_some() {
                ", policy.json"
            } else {
                ""
            },
            written.iter().map(|n| format!(", {n}")).collect::<String>()
        );
    }
    Ok(0)
}
