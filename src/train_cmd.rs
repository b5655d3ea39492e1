//! `safe-lirl train`: its flags, a progress bar, and the library's training and outputs.

use super::{CommonArgs, ControllerArg, load};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use safe_lirl::exit::Failure;
use safe_lirl::scenario::ControllerKind;
use safe_lirl::sim::training;

#[derive(Args, Clone)]
pub struct TrainArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Controller: irl-pi (IRL policy iteration), or proposed, no-barrier, no-ll, no-svd,
    /// nominal (their networks learn online through the episodes).
    #[arg(long, default_value = "irl-pi")]
    pub controller: ControllerArg,
    /// Policy-iteration steps per trained task (each: `training.episodes` episodes, then a
    /// frozen evaluation).
    #[arg(long, default_value_t = 5)]
    pub iterations: usize,
    /// Write no learning-curve figure (it needs a graphics adapter; lavapipe will do).
    #[arg(long)]
    pub no_figure: bool,
}

fn bad(message: String) -> Failure {
    Failure::BadInput(message)
}

pub fn train(args: &TrainArgs) -> Result<u8, Failure> {
    let scenario = load(&args.common.input)?;
    let kind = args.controller.0;
    if kind == ControllerKind::Lit {
        return Err(bad(
            "--controller `lit`: train takes irl-pi, proposed, no-barrier, no-ll, no-svd or nominal"
                .into(),
        ));
    }
    if args.iterations == 0 || args.iterations > 1000 {
        return Err(bad(format!(
            "--iterations {}: must be 1 to 1000",
            args.iterations
        )));
    }
    safe_lirl::preflight::out_dir(&args.common.out, &[])?;
    let bar = if args.common.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} episodes and evaluations, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let result = training::train(&scenario, kind, args.iterations, &mut progress)?;
    bar.finish_and_clear();
    let summary = result.summary(&scenario);
    let out = &args.common.out;
    safe_lirl::train::write_outputs(&result, &summary, out)
        .with_context(|| format!("writing {}", out.display()))?;
    let figure = if args.no_figure {
        false
    } else {
        match safe_lirl::train::write_figure(&result, &out.join("learning_curve.png")) {
            Ok(()) => true,
            Err(e) => {
                eprintln!("safe-lirl: no learning-curve figure: {e:#}");
                false
            }
        }
    };
    if !args.common.quiet {
        print!("{}", safe_lirl::train::table(&result));
        println!(
            "final {:+.1} % vs nominal (mean of the last 3: {:+.1} %), LQR {:+.1} %, {} violations",
            100.0 * summary.final_relative_to_nominal,
            100.0 * summary.mean_last_relative_to_nominal,
            100.0 * summary.lqr_relative_to_nominal,
            summary.violations
        );
        println!(
            "wrote {}/learning.csv, summary.json{}{}",
            out.display(),
            if result.policy().is_some() {
                ", policy.json"
            } else {
                ""
            },
            if figure { ", learning_curve.png" } else { "" }
        );
    }
    Ok(0)
}
