//! The `learner` node without DDS: its parameters ([`Config`]) and its per-message logic
//! ([`LearnerNode`]), `hockey_msgs/DecisionRequest` and `hockey_msgs/EpisodeResult` in,
//! `hockey_msgs/PrimitiveParameters` and `hockey_msgs/LearnerStatus` out. The DDS runner (`ros`
//! module, feature `ros`) only moves messages between topics and this type.
//!
//! `logic`: the protocol's rules ([`LearnerNode`]); `persistence`: the checkpoint and the
//! decision journal that let a restarted node continue the same run.

mod logic;
mod persistence;

use std::path::{Path, PathBuf};

use hockey_msgs::msg::PrimitiveParameters;
use hockey_msgs::{Validate, ValidationError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use crate::Algorithm;
use crate::checkpoint::CheckpointError;
use crate::{HirepsConfig, InitialPolicy, LearnerError, ModelConfig, ProblemShape};

pub use logic::{Answer, LearnerNode, MAX_EPISODE_JUMP, Update};

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "learner";
/// `params/learner.yaml`, compiled in: the node's defaults, below every `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../../params/learner.yaml");
/// The real-robot parameter file (`params/real_robot.yaml`), whose learner section is the
/// real-robot preset ([`Config::real_robot`]), compiled in so that `hockey train --preset
/// real-robot` runs it from anywhere.
pub const REAL_ROBOT_PARAMS: &str = include_str!("../../../../params/real_robot.yaml");
/// The checkpoint's file name inside `checkpoint_dir`.
pub const CHECKPOINT_FILE: &str = "learner.json";
/// The journal of the requests answered since the checkpoint, inside `checkpoint_dir`.
pub const DECISION_JOURNAL_FILE: &str = "decisions.jsonl";
/// The format name of a node checkpoint.
pub const NODE_CHECKPOINT_FORMAT: &str = "hockey-hireps/learner-node-checkpoint";
/// The version this code writes and reads.
pub const NODE_CHECKPOINT_VERSION: u32 = 1;

/// The node's parameters (`learner: ros__parameters:`; unknown keys are rejected).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// `time-indexed`, `episodic` or `model-based`.
    #[serde(default)]
    pub algorithm: Algorithm,
    /// Seed of the learner's random draws: the run seed of the in-process run to reproduce.
    pub seed: u64,
    /// Decision steps (strikes) K per episode.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Length of the state s.
    #[serde(default = "default_state_dim")]
    pub state_dim: usize,
    /// The arm's joints, in omega's order (omega has 2 values per joint).
    pub joint_names: Vec<String>,
    /// Duration of one primitive (s), sent with every answer.
    pub primitive_duration_s: f64,
    /// Initial mean omega of every strike (the demonstration's).
    pub initial_mean: Vec<f64>,
    /// Initial exploration standard deviation per entry of omega.
    pub initial_std: Vec<f64>,
    /// Random offset of each option's initial mean, in units of `initial_std`.
    #[serde(default = "default_option_spread")]
    pub option_spread: f64,
    /// The full initial covariance of omega (its length squared values, symmetric, its diagonal
    /// `initial_std` squared), e.g. task-space exploration (`hockey exploration`); empty: the
    /// diagonal of `initial_std` squared, one exploration per joint.
    #[serde(default)]
    pub initial_covariance: Vec<f64>,
    /// HiREPS hyper-parameters: the hockey preset of `params/learner.yaml` ([`hockey_preset`]),
    /// with single keys overridden by a parameter file or `-p`.
    pub hireps: HirepsConfig,
    /// The model-based learner's transition model (read with `algorithm: model-based` only).
    #[serde(default)]
    pub model: ModelConfig,
    /// Where to keep the checkpoint; empty for none.
    #[serde(default)]
    pub checkpoint_dir: String,
}

fn default_steps() -> usize {
    3
}

fn default_state_dim() -> usize {
    2
}

fn default_option_spread() -> f64 {
    0.3
}

/// The hockey preset of HiREPS: the `hireps` group of `params/learner.yaml`, its one place (the
/// file says why each value), so that the in-process run and the learner node learn alike.
pub fn hockey_preset() -> Result<HirepsConfig, NodeError> {
    Ok(Config::embedded()?.hireps)
}

impl Config {
    /// The node's configuration on its embedded defaults alone (`params/learner.yaml`).
    pub fn embedded() -> Result<Self, NodeError> {
        Self::from_embedded(&[(NODE_NAME, DEFAULT_PARAMS)])
    }

    /// The real-robot preset: the embedded defaults with the learner section of
    /// `params/real_robot.yaml` over them, as the node reads them when started with that file.
    pub fn real_robot() -> Result<Self, NodeError> {
        Self::from_embedded(&[
            (NODE_NAME, DEFAULT_PARAMS),
            ("real_robot", REAL_ROBOT_PARAMS),
        ])
    }

    /// The node's configuration from compiled-in parameter files, `(name, text)` of
    /// `params/<name>.yaml`, each over the ones before it.
    fn from_embedded(files: &[(&str, &str)]) -> Result<Self, NodeError> {
        let files = files
            .iter()
            .map(|(name, text)| {
                ros_config::ParamFile::parse(ros_config::params::embedded_params_label(name), text)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ros_config::NodeParams::resolve(&format!("/{NODE_NAME}"), &files, &[]).deserialize()?)
    }

    /// K, the state and the omega dimensions.
    pub fn shape(&self) -> ProblemShape {
        ProblemShape {
            steps: self.steps,
            state_dim: self.state_dim,
            omega_dim: 2 * self.joint_names.len(),
        }
    }

    /// The start of the search for one strike.
    pub fn initial_policy(&self) -> InitialPolicy {
        InitialPolicy {
            mean: self.initial_mean.clone(),
            std: self.initial_std.clone(),
            option_spread: self.option_spread,
            covariance: (!self.initial_covariance.is_empty())
                .then(|| self.initial_covariance.clone()),
        }
    }

    /// The checkpoint file, if checkpoints are on.
    pub fn checkpoint_path(&self) -> Option<PathBuf> {
        (!self.checkpoint_dir.is_empty())
            .then(|| Path::new(&self.checkpoint_dir).join(CHECKPOINT_FILE))
    }

    /// The decision journal, if checkpoints are on.
    pub fn decision_journal_path(&self) -> Option<PathBuf> {
        (!self.checkpoint_dir.is_empty())
            .then(|| Path::new(&self.checkpoint_dir).join(DECISION_JOURNAL_FILE))
    }
}

/// Why a message was not acted on, or why the node cannot go on ([`NodeError::is_fatal`]).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NodeError {
    /// The parameters cannot make a learner.
    #[error("invalid parameters: {0}")]
    Config(String),
    /// The parameter file does not parse or does not fit [`Config`].
    #[error(transparent)]
    Params(#[from] ros_config::Error),
    /// The checkpoint was written with other parameters.
    #[error(
        "{path}: the checkpoint was written with other parameters ({differences}); restore them, \
         or remove the checkpoint to start a new run"
    )]
    CheckpointParameters {
        /// The checkpoint file.
        path: PathBuf,
        /// `name: checkpoint value != parameter value`, for each difference.
        differences: String,
    },
    /// Reading or writing the checkpoint failed.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// A message failed its own consistency check.
    #[error("{what} of episode {episode}: {source}")]
    Malformed {
        /// The message type.
        what: &'static str,
        /// Its episode.
        episode: u64,
        /// The problem.
        source: ValidationError,
    },
    /// A message does not fit the learner's problem sizes.
    #[error("{what} of episode {episode}: {field} is {got}, the learner has {expected}")]
    Shape {
        /// The message type.
        what: &'static str,
        /// Its episode.
        episode: u64,
        /// The size.
        field: &'static str,
        /// The learner's.
        expected: usize,
        /// The message's.
        got: usize,
    },
    /// The episode manager marked the episode failed: not learnt from.
    #[error("episode {episode} failed ({reason}): not learnt from")]
    FailedEpisode {
        /// Its index.
        episode: u64,
        /// The manager's reason.
        reason: String,
    },
    /// The episode was recorded before (a replay): not learnt from twice.
    #[error("episode {episode} is recorded already: ignored")]
    Duplicate {
        /// Its index.
        episode: u64,
    },
    /// A request for an episode before the one being answered.
    #[error(
        "decision request for episode {episode} step {step} after one for episode {current}: ignored"
    )]
    Stale {
        /// The request's episode.
        episode: u64,
        /// The request's step.
        step: u32,
        /// The episode being answered.
        current: u64,
    },
    /// A request for an episode implausibly far ahead of the one being answered.
    #[error(
        "decision request for episode {episode} step {step}, more than {MAX_EPISODE_JUMP} \
         episodes after {current}: ignored as not of this run"
    )]
    Implausible {
        /// The request's episode.
        episode: u64,
        /// The request's step.
        step: u32,
        /// The episode being answered.
        current: u64,
    },
    /// The learner refused the query or the episode.
    #[error("episode {episode}: {source}")]
    Learner {
        /// The episode.
        episode: u64,
        /// The learner's reason.
        source: LearnerError,
    },
}

impl NodeError {
    /// Whether the node must stop: it cannot start, or it can no longer keep its checkpoint
    /// (going on would let a restart re-draw answered decisions).
    pub fn is_fatal(&self) -> bool {
        matches!(
            self,
            Self::Config(_) | Self::CheckpointParameters { .. } | Self::Checkpoint(_)
        )
    }
}

/// The answers must pass the executor's own check of `PrimitiveParameters` (distinct joint
/// names, 2 omega values per joint, a positive duration): better refused at start than at
/// every message.
pub(super) fn check_answers(config: &Config) -> Result<(), NodeError> {
    let sample = PrimitiveParameters {
        omega: config.initial_mean.clone(),
        joint_names: config.joint_names.clone(),
        duration: config.primitive_duration_s,
        ..PrimitiveParameters::default()
    };
    sample.validate().map_err(|e| {
        NodeError::Config(format!(
            "joint_names / initial_mean / primitive_duration_s: {e}"
        ))
    })
}
