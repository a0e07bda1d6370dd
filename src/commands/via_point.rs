//! `hockey via-point`: the paper's via-point task (Sec. IV-B) in process.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use episode_loop::Task;
use indicatif::ProgressBar;
use learner::{HirepsConfig, Learner};

use super::{
    RunArgs, load_learner_config, load_model_config, run_or_compare, summary_of, write_run,
};
use crate::Algorithm;
use crate::training;
use crate::via_point::{ViaPointConfig, ViaPointTask};

/// The flags of `hockey via-point`.
#[derive(clap::Args, Debug)]
pub struct ViaPointArgs {
    /// Episodes of learning.
    #[arg(long, default_value_t = 3000)]
    pub episodes: u64,
    /// Output directory.
    #[arg(long, default_value = "runs/via-point")]
    pub out: PathBuf,
    /// The flags every learning subcommand has.
    #[command(flatten)]
    pub run: RunArgs,
}

/// The learner defaults for the via-point task.
fn via_point_learner() -> HirepsConfig {
    HirepsConfig {
        episodes_per_iteration: 50,
        reuse_iterations: 4,
        ..HirepsConfig::default()
    }
}

/// Runs `hockey via-point` as its flags say.
pub fn run(args: &ViaPointArgs) -> Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let config = load_learner_config(args.run.learner_config.as_deref(), via_point_learner())?;
    let model = load_model_config(
        args.run.model_config.as_deref(),
        ViaPointConfig::default().model_config(),
    )?;
    let algorithms = [
        Algorithm::TimeIndexed,
        Algorithm::Episodic,
        Algorithm::ModelBased,
    ];
    let run = |algorithm: Algorithm, seed: u64, dir: &Path, bar: &ProgressBar, evaluate: bool| {
        let mut task = ViaPointTask::new(ViaPointConfig::default(), algorithm);
        let initial = task.initial_policy();
        // The via-point task itself is episodic or not (see ViaPointTask::new): the episodic
        // baseline is a time-indexed learner of one step.
        let learner_algorithm = match algorithm {
            Algorithm::ModelBased => Algorithm::ModelBased,
            Algorithm::TimeIndexed | Algorithm::Episodic => Algorithm::TimeIndexed,
        };
        let mut learner = Learner::new(
            learner_algorithm,
            &config,
            &model,
            task.shape(),
            &initial,
            seed,
        )?;
        let mut heldout_task = ViaPointTask::new(ViaPointConfig::default(), algorithm);
        let (records, heldout) = training::learn_and_evaluate(
            std::slice::from_mut(&mut task),
            &mut heldout_task,
            &mut learner,
            evaluate,
            seed,
            args.episodes,
            bar,
            |_| (),
            |_, _| {},
        )?;
        write_run(
            dir,
            &format!("via-point, {}, seed {seed}", algorithm.name()),
            &records,
            &[],
            |_| vec![],
        )?;
        Ok(summary_of(algorithm, seed, &records, heldout))
    };
    run_or_compare(
        &args.run,
        &args.out,
        "via-point",
        args.episodes,
        (&algorithms, true),
        run,
    )
}
