//! `hockey train`: hockey against the rapier simulator, in process ([`in_process`]) or with the
//! five nodes over DDS ([`over_dds`]), one run or a comparison; `--resume` continues a run over
//! DDS from its saved command line.

mod in_process;
mod over_dds;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, FromArgMatches};
use episode_loop::EpisodeRecord;

use super::{RunArgs, load_learner_config, run_or_compare, summary_of};
use crate::Algorithm;
use crate::exploration::TaskSpaceStd;
use crate::hockey::{HockeyTask, StateSource, TargetStart};
use learner::{EpisodeSample, InitialPolicy};
use std::path::Path;

use crate::report::{self, StrikePaths};

/// The picture of the latest update's episode, refreshed while training runs.
pub const LATEST_PICTURE: &str = "latest-episode-top-down.svg";

/// The title of an episode's top-down picture.
fn picture_title(episode: u64, sample: &EpisodeSample) -> String {
    format!(
        "episode {episode}: reward {:.2} (zone {})",
        sample.total_reward(),
        sample.final_reward
    )
}

/// Draws one episode to DIR/[`LATEST_PICTURE`] for a user watching a long run; written beside
/// and renamed, so that a viewer never opens half a file.
fn write_latest_picture(
    dir: &Path,
    zones: &[(f64, f64, u32)],
    picture: (String, Vec<StrikePaths>),
) -> Result<()> {
    let latest = dir.join(LATEST_PICTURE);
    let partial = latest.with_extension("svg.partial");
    report::plot_episodes_top_down(&partial, zones, &[picture])?;
    std::fs::rename(&partial, &latest)
        .with_context(|| format!("renaming to {}", latest.display()))?;
    Ok(())
}

/// The flags of `hockey train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Drive the simulator library directly (no ROS graph). Without it, the five ROS 2 nodes
    /// run as child processes and train over DDS.
    #[arg(long)]
    pub in_process: bool,
    /// In process: copies of the world that play the episodes of each update batch at once, one
    /// thread each. The files are the same for any number.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=64), requires = "in_process")]
    pub workers: u16,
    /// Over DDS: record the run as a ROS 2 bag (MCAP) in this new directory.
    #[arg(long, conflicts_with = "in_process")]
    pub record: Option<PathBuf>,
    /// Over DDS: do not restart a node that dies (fail the run instead).
    #[arg(long, conflicts_with = "in_process")]
    pub no_respawn: bool,
    /// Over DDS: a ROS 2 parameter file given to every node (after the embedded defaults), e.g.
    /// to change timeouts or the executor's limits.
    #[arg(long, conflicts_with = "in_process")]
    pub node_params: Option<PathBuf>,
    /// Continue the interrupted run over DDS in this directory, with its own command line
    /// (saved in DIR/state/command.json); the other flags are ignored.
    #[arg(long, value_name = "DIR", conflicts_with = "in_process")]
    pub resume: Option<PathBuf>,
    /// Episodes of learning.
    #[arg(long, default_value_t = 1500)]
    pub episodes: u64,
    /// Output directory.
    #[arg(long, default_value = "runs/train")]
    pub out: PathBuf,
    /// Where the learner's state comes from.
    #[arg(long, value_enum, default_value = "ground-truth")]
    pub state_source: StateSource,
    /// Where the target puck starts: drawn per episode (random), or always at its nominal start
    /// (fixed, the paper's real-robot setting).
    #[arg(long, value_enum, default_value = "random")]
    pub target_start: TargetStart,
    /// Initial exploration of the goal positions (rad, per joint).
    #[arg(long, default_value_t = 0.05)]
    pub position_std: f64,
    /// Initial exploration of the goal velocities (rad/s, per joint).
    #[arg(long, default_value_t = 0.25)]
    pub velocity_std: f64,
    /// A named learner setting: `paper` (the embedded params/learner.yaml preset and the
    /// exploration flags below) or `real-robot` (the learner section of params/real_robot.yaml:
    /// its update settings and task-space exploration, for 300 episodes from a fixed start;
    /// --learner-config and --exploration are then refused).
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// How the initial exploration is given: per joint (--position-std, --velocity-std: the
    /// paper's) or on the blade where it passes the puck (--blade-*-std, --null-space-std; the
    /// per-joint values are then the metric of omega).
    #[arg(long, value_enum, default_value = "per-joint")]
    pub exploration: Exploration,
    /// The task-space exploration.
    #[command(flatten)]
    pub task_space: TaskSpaceStd,
    /// The flags every learning subcommand has.
    #[command(flatten)]
    pub run: RunArgs,
}

impl TrainArgs {
    /// The flags of a saved `hockey train` command line (`[executable, "train", flags...]`).
    fn from_saved(command: &[String]) -> Result<Self> {
        if command.get(1).map(String::as_str) != Some("train") {
            bail!("not a `hockey train` command line: {command:?}");
        }
        let matches =
            Self::augment_args(clap::Command::new("train")).try_get_matches_from(&command[1..])?;
        Ok(Self::from_arg_matches(&matches)?)
    }
}

/// A named learner setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// The paper-faithful hockey preset (params/learner.yaml) with the exploration flags.
    Paper,
    /// The learner section of params/real_robot.yaml over it.
    RealRobot,
}

/// How the initial exploration is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Exploration {
    /// Per joint: the same exploration for every joint's goal position and velocity.
    PerJoint,
    /// On the blade where the demonstration's strike passes the puck, mapped into omega
    /// through the arm's kinematics.
    TaskSpace,
}

impl TrainArgs {
    /// Where learning starts, as the preset and the exploration flags say.
    fn initial_policy(&self, task: &mut HockeyTask) -> Result<InitialPolicy> {
        if self.preset == Preset::RealRobot {
            return Ok(learner::node::Config::real_robot()?.initial_policy());
        }
        match self.exploration {
            Exploration::PerJoint => Ok(task.initial_policy(self.position_std, self.velocity_std)),
            Exploration::TaskSpace => task
                .task_space_initial_policy(&self.task_space, self.position_std, self.velocity_std)
                .context("the task-space exploration"),
        }
    }
}

/// The columns that hockey adds to episodes.csv.
pub(crate) const HOCKEY_COLUMNS: [&str; 5] = [
    "zone_reward",
    "target_start_x",
    "target_start_y",
    "target_final_x",
    "target_final_y",
];

pub(crate) fn hockey_columns(r: &EpisodeRecord) -> Vec<String> {
    let s = &r.sample;
    let (start, last) = (&s.states[0], &s.states[s.states.len() - 1]);
    vec![
        format!("{}", s.final_reward),
        format!("{:.4}", start[0]),
        format!("{:.4}", start[1]),
        format!("{:.4}", last[0]),
        format!("{:.4}", last[1]),
    ]
}

/// Runs `hockey train` as its flags say.
pub fn run(args: &TrainArgs) -> Result<()> {
    if let Some(dir) = &args.resume {
        let saved = dir.join("state").join("command.json");
        let text = std::fs::read_to_string(&saved)
            .with_context(|| format!("reading {} (was DIR trained over DDS?)", saved.display()))?;
        let command: Vec<String> = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a saved command line", saved.display()))?;
        let mut original = TrainArgs::from_saved(&command)
            .with_context(|| format!("{}: not a `hockey train` command line", saved.display()))?;
        if original.run.compare {
            bail!(
                "--resume continues single runs; {} was a --compare",
                dir.display()
            );
        }
        original.out = dir.clone();
        original.resume = Some(dir.clone());
        println!("resuming: {}", command.join(" "));
        return train_run(&original);
    }
    train_run(args)
}

/// Runs `hockey train` as its flags say (`--resume` already resolved to the saved flags).
fn train_run(args: &TrainArgs) -> Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let config = match args.preset {
        Preset::Paper => load_learner_config(
            args.run.learner_config.as_deref(),
            learner::node::hockey_preset()?,
        )?,
        Preset::RealRobot => {
            if args.run.learner_config.is_some() || args.exploration != Exploration::PerJoint {
                bail!(
                    "--preset real-robot sets the learner and its exploration: drop --learner-config and --exploration"
                );
            }
            learner::node::Config::real_robot()?.hireps
        }
    };
    run_or_compare(
        &args.run,
        &args.out,
        "hockey",
        args.episodes,
        (&Algorithm::ALL, args.in_process),
        |algorithm, seed, dir, bar, evaluate| {
            if args.in_process {
                in_process::run(args, algorithm, seed, &config, dir, bar, evaluate)
            } else {
                let records = over_dds::run(args, algorithm, seed, &config, dir, bar)?;
                Ok(summary_of(algorithm, seed, &records, vec![]))
            }
        },
    )
}
