//! The subcommands of `hockey`, one module each (`main.rs` parses the command line and calls
//! them), and what the learning subcommands share: the flags of a run or a comparison, the
//! configuration files, and the files a run writes.

pub mod evaluate;
pub mod exploration;
pub mod train;
pub mod via_point;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use episode_loop::EpisodeRecord;
use indicatif::ProgressBar;
use learner::{HirepsConfig, ModelConfig};

use crate::Algorithm;
use crate::report::{self, Curve};
use crate::training::{self, RunSummary, TAIL_EPISODES, progress};

/// Flags shared by the learning subcommands.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Which learner.
    #[arg(long, value_enum, default_value = "time-indexed")]
    pub algorithm: Algorithm,
    /// Seed of the run (the first seed with --compare).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run both algorithms over --seeds seeds; write summary.csv and a comparison image.
    #[arg(long)]
    pub compare: bool,
    /// Seeds per algorithm with --compare.
    #[arg(long, default_value_t = 5)]
    pub seeds: u64,
    /// Algorithms of --compare, comma-separated (default: every algorithm the task has).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub algorithms: Vec<Algorithm>,
    /// Runs at a time with --compare in process (default: the available cores); the results
    /// are those of a sequential run.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// With --compare: a peer optimiser's budgets.csv (e.g. scripts/peers.py's) to put in the
    /// same tables.
    #[arg(long)]
    pub peer: Option<PathBuf>,
    /// Learner configuration (JSON, keys of learner::HirepsConfig); unknown keys are an error.
    #[arg(long)]
    pub learner_config: Option<PathBuf>,
    /// The model-based learner's model (JSON, keys of learner::ModelConfig; missing keys keep
    /// their defaults, the final reward is the task's unless given); unknown keys are an error.
    #[arg(long)]
    pub model_config: Option<PathBuf>,
}

/// The learner configuration of `path` (JSON, every key of [`HirepsConfig`]), or `default`.
pub fn load_learner_config(path: Option<&Path>, default: HirepsConfig) -> Result<HirepsConfig> {
    let Some(path) = path else { return Ok(default) };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let config: HirepsConfig =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    config.validate()?;
    Ok(config)
}

/// The model configuration of `path` (JSON), its missing keys taken from `default`.
pub fn load_model_config(path: Option<&Path>, default: ModelConfig) -> Result<ModelConfig> {
    let Some(path) = path else { return Ok(default) };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let given: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let mut merged = serde_json::to_value(default)?;
    if let serde_json::Value::Object(map) = &mut merged {
        map.extend(given);
    }
    serde_json::from_value(merged).with_context(|| format!("reading {}", path.display()))
}

/// Writes episodes.csv, updates.csv and learning-curve.svg of one run into `dir`.
pub fn write_run(
    dir: &Path,
    title: &str,
    records: &[EpisodeRecord],
    extra_header: &[&str],
    extra: impl Fn(&EpisodeRecord) -> Vec<String>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    report::write_episodes_csv(&dir.join("episodes.csv"), records, extra_header, extra)?;
    report::write_updates_csv(&dir.join("updates.csv"), records)?;
    let rewards: Vec<f64> = records.iter().map(|r| r.sample.total_reward()).collect();
    let curve = Curve::from_runs(title, &[rewards], 50);
    report::plot_learning_curves(&dir.join("learning-curve.svg"), title, "reward", &[curve])
}

/// Runs one algorithm/seed, or with --compare all of `algorithms` over the seeds, via
/// `run_one(algorithm, seed, dir, bar, evaluate)`; `evaluate` asks for the held-out evaluation
/// of the mean policy at the budgets (--compare only). `parallel` says whether runs may share
/// the machine (not over DDS: runs in one ROS domain would hear each other).
pub fn run_or_compare(
    args: &RunArgs,
    out: &Path,
    task_name: &str,
    episodes: u64,
    (algorithms, parallel): (&[Algorithm], bool),
    run_one: impl Fn(Algorithm, u64, &Path, &ProgressBar, bool) -> Result<RunSummary> + Sync,
) -> Result<()> {
    if args.compare {
        let algorithms = if args.algorithms.is_empty() {
            algorithms
        } else {
            &args.algorithms
        };
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        let jobs = if parallel {
            args.jobs.unwrap_or(cores)
        } else {
            1
        };
        training::compare(
            out,
            task_name,
            algorithms,
            args.seed,
            args.seeds,
            episodes,
            jobs,
            args.peer.as_deref(),
            |algorithm, seed, bar| {
                let dir = out.join(algorithm.name()).join(format!("seed-{seed}"));
                run_one(algorithm, seed, &dir, bar, true)
            },
        )?;
    } else {
        let bar = progress(
            episodes,
            &format!("{task_name} {} seed {}", args.algorithm.name(), args.seed),
        );
        let summary = run_one(args.algorithm, args.seed, out, &bar, false)?;
        println!(
            "{task_name}, {}: mean reward of the last {TAIL_EPISODES} episodes {:.3}; wrote {}",
            args.algorithm.name(),
            summary.final_reward(),
            out.display()
        );
    }
    Ok(())
}

/// What a comparison keeps of a run.
pub fn summary_of(
    algorithm: Algorithm,
    seed: u64,
    records: &[EpisodeRecord],
    heldout: Vec<(usize, Option<f64>)>,
) -> RunSummary {
    RunSummary {
        label: algorithm.name().to_string(),
        seed,
        rewards: records.iter().map(|r| r.sample.total_reward()).collect(),
        heldout,
    }
}
