//! `hockey evaluate`: episodes given as JSON lines on stdin, the simulator as a black box.

use anyhow::Result;

use crate::hockey::{HockeyTask, TargetStart};
use crate::training;

/// The flags of `hockey evaluate`.
#[derive(clap::Args, Debug)]
pub struct EvaluateArgs {
    /// Print the demonstration's own 14 parameters as a JSON array and exit.
    #[arg(long)]
    pub print_demonstration: bool,
    /// Print the 100 held-out starts of `hockey train --compare`'s mean-policy evaluation as a
    /// JSON array of [x, y] and exit (with --target-start fixed: the fixed start, 100 times).
    #[arg(long)]
    pub print_heldout_starts: bool,
    /// Where the target puck starts: drawn from each request's seed (random), or always at its
    /// nominal start (fixed).
    #[arg(long, value_enum, default_value = "random")]
    pub target_start: TargetStart,
}

/// Runs `hockey evaluate` as its flags say.
pub fn run(args: &EvaluateArgs) -> Result<()> {
    let mut task = HockeyTask::embedded()?;
    task.set_target_start(args.target_start);
    if args.print_heldout_starts {
        let starts: Vec<[f64; 2]> = (0..training::HELDOUT_EPISODES)
            .map(|i| task.episode_start(&mut episode_loop::episode_rng(training::HELDOUT_SEED, i)))
            .collect();
        println!("{}", serde_json::to_string(&starts)?);
        return Ok(());
    }
    if args.print_demonstration {
        println!(
            "{}",
            serde_json::to_string(&task.demonstration_omega().to_vec())?
        );
        return Ok(());
    }
    let stdin = std::io::stdin();
    crate::evaluate::evaluate_stream(&mut task, stdin.lock(), std::io::stdout().lock())?;
    Ok(())
}
