//! The `learner` node without DDS: its parameters ([`Config`]) and its per-message logic
//! ([`LearnerNode`]), `hockey_msgs/DecisionRequest` and `hockey_msgs/EpisodeResult` in,
//! `hockey_msgs/PrimitiveParameters` and `hockey_msgs/LearnerStatus` out. The DDS runner (`ros`
//! module, feature `ros`) only moves messages between topics and this type.
//!
//! The protocol (docs/nodes.md) and why the rules below keep a DDS run identical to the
//! in-process one with the same seed:
//! - a request is answered only once `episodes_recorded` results are recorded (it waits until
//!   then), so every decision is drawn by the policy that learnt from all earlier episodes,
//!   whatever order the two topics arrive in;
//! - an answered `(episode, step)` is answered again with the same message, never drawn again
//!   (a repeated request, a transient-local replay), so the random stream advances exactly once
//!   per decision;
//! - a result is recorded at most once per episode index (replays after a restart are
//!   ignored), failed (`valid: false`) and malformed ones never;
//! - with `checkpoint_dir` the learner and the recorded indices are written after every recorded
//!   result (`learner.json`, fsynced), and every answered request since is appended to
//!   `decisions.jsonl`; a restarted node reads the checkpoint and answers the journalled
//!   requests again (drawing what it drew before), so it continues the same stream. Appending
//!   a line instead of rewriting the checkpoint keeps a decision at microseconds.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, LearnerStatus, PrimitiveParameters};
use hockey_msgs::std_msgs::Header;
use hockey_msgs::{Validate, ValidationError};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use thiserror::Error;

pub use crate::Algorithm;
use crate::checkpoint::{self, CheckpointError};
use crate::{
    HealthReport, HirepsConfig, InitialPolicy, Learner, LearnerError, ModelConfig, ProblemShape,
};

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "learner";
/// `params/learner.yaml`, compiled in: the node's defaults, below every `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/learner.yaml");
/// The real-robot parameter file (`params/real_robot.yaml`), whose learner section is the
/// real-robot preset ([`Config::real_robot`]), compiled in so that `hockey train --preset
/// real-robot` runs it from anywhere.
pub const REAL_ROBOT_PARAMS: &str = include_str!("../../../params/real_robot.yaml");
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

/// How far ahead of the current episode a request may be (invalid episodes also count).
pub const MAX_EPISODE_JUMP: u64 = 10_000;

/// Everything a restarted node needs to continue the same run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct State {
    policy: Learner,
    /// Indices of the recorded episodes.
    recorded: BTreeSet<u64>,
    /// Updates attempted so far.
    updates: u64,
    /// The episode whose requests are being answered.
    episode: Option<u64>,
    /// The answers given in `episode`, by step.
    answers: BTreeMap<u32, PrimitiveParameters>,
}

/// One line of the decision journal: an answered request and the stamp its answer got.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JournalledDecision {
    request: DecisionRequest,
    stamp: Time,
}

/// A node checkpoint: the parameters it was written with and the state.
#[derive(Serialize, Deserialize)]
struct Body<C, S> {
    config: C,
    state: S,
}

/// What the node does with one decision request.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// A new decision: publish it.
    Decided(PrimitiveParameters),
    /// The request was answered before: publish the same answer again.
    Repeated(PrimitiveParameters),
    /// The request waits until `needed` episodes are recorded ([`LearnerNode::take_ready_request`]).
    Waiting {
        /// Episodes recorded now.
        recorded: u64,
        /// Episodes the request asks for.
        needed: u64,
    },
}

/// A policy update: the learner's report and its message.
#[derive(Debug, Clone, PartialEq)]
pub struct Update {
    /// The learner's report (its `Display` is the health line to log).
    pub health: HealthReport,
    /// The `~/status` message.
    pub status: LearnerStatus,
}

/// The node's logic: decision requests and episode results in, answers and statuses out.
#[derive(Debug)]
pub struct LearnerNode {
    config: Config,
    state: State,
    /// The newest request that waits for results (not persisted: the manager's request is
    /// transient-local, a restarted node gets it again).
    waiting: Option<DecisionRequest>,
    resumed: bool,
}

impl LearnerNode {
    /// A fresh learner, or, when `checkpoint_dir` holds a checkpoint, the one saved there. A
    /// corrupt checkpoint, one of another format, or one written with other parameters is an
    /// error (never silently replaced).
    pub fn new(config: Config) -> Result<Self, NodeError> {
        check_answers(&config)?;
        let fresh = Learner::new(
            config.algorithm,
            &config.hireps,
            &config.model,
            config.shape(),
            &config.initial_policy(),
            config.seed,
        )
        .map_err(|e| NodeError::Config(e.to_string()))?;
        let path = config.checkpoint_path();
        if let Some(path) = &path {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir).map_err(|source| CheckpointError::Io {
                    path: dir.to_path_buf(),
                    source,
                })?;
            }
            let exists = path.try_exists().map_err(|source| CheckpointError::Io {
                path: path.clone(),
                source,
            })?;
            if exists {
                let state = load(path, &config, &fresh)?;
                let mut node = Self {
                    config,
                    state,
                    waiting: None,
                    resumed: true,
                };
                node.replay_decisions()?;
                return Ok(node);
            }
        }
        let node = Self {
            config,
            state: State {
                policy: fresh,
                recorded: BTreeSet::new(),
                updates: 0,
                episode: None,
                answers: BTreeMap::new(),
            },
            waiting: None,
            resumed: false,
        };
        // A journal without its checkpoint belongs to another run.
        node.save()?;
        Ok(node)
    }

    /// The parameters.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Whether the state came from a checkpoint.
    pub fn resumed(&self) -> bool {
        self.resumed
    }

    /// Episodes recorded so far.
    pub fn episodes_recorded(&self) -> u64 {
        self.state.recorded.len() as u64
    }

    /// Policy updates applied so far.
    pub fn iteration(&self) -> usize {
        self.state.policy.iteration()
    }

    /// Answers a decision request (see the module docs); `stamp` goes into a new answer's header.
    pub fn on_decision_request(
        &mut self,
        request: &DecisionRequest,
        stamp: Time,
    ) -> Result<Answer, NodeError> {
        let answer = self.answer(request, stamp)?;
        if matches!(answer, Answer::Decided(_)) {
            self.journal_decision(request, stamp)?;
        }
        Ok(answer)
    }

    fn answer(&mut self, request: &DecisionRequest, stamp: Time) -> Result<Answer, NodeError> {
        const WHAT: &str = "decision request";
        let episode = request.episode;
        request.validate().map_err(|source| NodeError::Malformed {
            what: WHAT,
            episode,
            source,
        })?;
        let shape = self.config.shape();
        let shape_error = |field, expected, got| NodeError::Shape {
            what: WHAT,
            episode,
            field,
            expected,
            got,
        };
        if request.state.len() != shape.state_dim {
            return Err(shape_error(
                "the state length",
                shape.state_dim,
                request.state.len(),
            ));
        }
        if request.step as usize >= shape.steps {
            return Err(shape_error(
                "step + 1",
                shape.steps,
                request.step as usize + 1,
            ));
        }
        if let Some(current) = self.state.episode {
            // The manager counts episodes one by one; a jump this far ahead is no request of
            // this run (a forged or foreign one would otherwise make every real request stale).
            if episode > current.saturating_add(MAX_EPISODE_JUMP) {
                return Err(NodeError::Implausible {
                    episode,
                    step: request.step,
                    current,
                });
            }
            if episode < current {
                return Err(NodeError::Stale {
                    episode,
                    step: request.step,
                    current,
                });
            }
            if episode == current
                && let Some(answer) = self.state.answers.get(&request.step)
            {
                return Ok(Answer::Repeated(answer.clone()));
            }
        }
        let recorded = self.episodes_recorded();
        if request.episodes_recorded > recorded {
            let newer = self
                .waiting
                .as_ref()
                .is_none_or(|w| (w.episode, w.step) <= (episode, request.step));
            if newer {
                self.waiting = Some(request.clone());
            }
            return Ok(Answer::Waiting {
                recorded,
                needed: request.episodes_recorded,
            });
        }
        if self.state.episode != Some(episode) {
            self.state.episode = Some(episode);
            self.state.answers.clear();
        }
        let decision = self
            .state
            .policy
            .decide(request.step as usize, &request.state)
            .map_err(|source| NodeError::Learner { episode, source })?;
        let answer = PrimitiveParameters {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            episode,
            step: request.step,
            option: decision.option as u32,
            omega: decision.omega,
            joint_names: self.config.joint_names.clone(),
            duration: self.config.primitive_duration_s,
        };
        self.state.answers.insert(request.step, answer.clone());
        Ok(Answer::Decided(answer))
    }

    /// The waiting request, once enough episodes are recorded: answer it with
    /// [`LearnerNode::on_decision_request`]. Call after every recorded result.
    pub fn take_ready_request(&mut self) -> Option<DecisionRequest> {
        let recorded = self.episodes_recorded();
        self.waiting.take_if(|w| w.episodes_recorded <= recorded)
    }

    /// Records an episode result (see the module docs); returns the update it triggered, with
    /// `stamp` in the status message's header.
    pub fn on_episode_result(
        &mut self,
        result: &EpisodeResult,
        stamp: Time,
    ) -> Result<Option<Update>, NodeError> {
        const WHAT: &str = "episode result";
        let episode = result.episode;
        if !result.valid {
            return Err(NodeError::FailedEpisode {
                episode,
                reason: result.failure_reason.clone(),
            });
        }
        result.validate().map_err(|source| NodeError::Malformed {
            what: WHAT,
            episode,
            source,
        })?;
        let shape = self.config.shape();
        for (field, expected, got) in [
            ("the number of strikes", shape.steps, result.options.len()),
            ("state_dim", shape.state_dim, result.state_dim as usize),
            ("omega_dim", shape.omega_dim, result.omega_dim as usize),
        ] {
            if expected != got {
                return Err(NodeError::Shape {
                    what: WHAT,
                    episode,
                    field,
                    expected,
                    got,
                });
            }
        }
        if self.state.recorded.contains(&episode) {
            return Err(NodeError::Duplicate { episode });
        }
        let sample = crate::msg::episode_sample(result);
        let report = self
            .state
            .policy
            .record(sample)
            .map_err(|source| NodeError::Learner { episode, source })?;
        self.state.recorded.insert(episode);
        if report.is_some() {
            self.state.updates += 1;
        }
        self.save()?;
        Ok(report.map(|health| Update {
            status: self.status(&health, stamp),
            health,
        }))
    }

    fn status(&self, health: &HealthReport, stamp: Time) -> LearnerStatus {
        crate::msg::status_message(health, self.state.updates, self.episodes_recorded(), stamp)
    }

    /// Writes the checkpoint (atomically, fsynced), then empties the decision journal: what
    /// it held is in the checkpoint now.
    fn save(&self) -> Result<(), NodeError> {
        if let (Some(path), Some(journal)) = (
            self.config.checkpoint_path(),
            self.config.decision_journal_path(),
        ) {
            checkpoint::save_document(
                &path,
                NODE_CHECKPOINT_FORMAT,
                NODE_CHECKPOINT_VERSION,
                &Body {
                    config: &self.config,
                    state: &self.state,
                },
            )?;
            std::fs::File::create(&journal).map_err(|source| CheckpointError::Io {
                path: journal,
                source,
            })?;
        }
        Ok(())
    }

    /// Appends an answered request to the decision journal, before the answer is published. Not
    /// fsynced: a killed process loses nothing (the page cache keeps it); after a power loss the
    /// manager resumes with a new episode and the lost lines' draws are drawn for it instead.
    fn journal_decision(&self, request: &DecisionRequest, stamp: Time) -> Result<(), NodeError> {
        use std::io::Write;
        let Some(path) = self.config.decision_journal_path() else {
            return Ok(());
        };
        let mut line = serde_json::to_vec(&JournalledDecision {
            request: request.clone(),
            stamp,
        })
        .map_err(|e| checkpoint::corrupt(&path, format!("cannot serialise: {e}")))?;
        line.push(b'\n');
        std::fs::File::options()
            .append(true)
            .create(true)
            .open(&path)
            .and_then(|mut file| file.write_all(&line))
            .map_err(|source| CheckpointError::Io { path, source }.into())
    }

    /// Answers the journalled requests again, in order, as they were answered: the same draws,
    /// the same answers. A torn last line (the node was killed while writing it) was never
    /// published and is dropped; any other unreadable line is an error.
    fn replay_decisions(&mut self) -> Result<(), NodeError> {
        let Some(path) = self.config.decision_journal_path() else {
            return Ok(());
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(source) => return Err(CheckpointError::Io { path, source }.into()),
        };
        for (i, line) in text.split_inclusive('\n').enumerate() {
            let at =
                |message: String| checkpoint::corrupt(&path, format!("line {}: {message}", i + 1));
            if !line.ends_with('\n') {
                // Only the last piece can lack its newline: the line being written at the kill.
                break;
            }
            let decision: JournalledDecision =
                serde_json::from_str(line).map_err(|e| at(e.to_string()))?;
            match self.answer(&decision.request, decision.stamp) {
                Ok(Answer::Decided(_) | Answer::Repeated(_)) | Err(NodeError::Stale { .. }) => {}
                Ok(Answer::Waiting { recorded, needed }) => {
                    return Err(at(format!(
                        "a request that needs {needed} recorded episodes, the checkpoint has \
                         {recorded}"
                    ))
                    .into());
                }
                Err(e) => return Err(at(e.to_string()).into()),
            }
        }
        Ok(())
    }
}

/// The answers must pass the executor's own check of `PrimitiveParameters` (distinct joint
/// names, 2 omega values per joint, a positive duration): better refused at start than at
/// every message.
fn check_answers(config: &Config) -> Result<(), NodeError> {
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

/// Reads a node checkpoint and checks it belongs to this configuration: same parameters (but
/// `checkpoint_dir`, which may move), and a learner of the algorithm, shape and hyper-parameters
/// a fresh one (`fresh`) would have.
fn load(path: &Path, config: &Config, fresh: &Learner) -> Result<State, NodeError> {
    let body: Body<Config, State> =
        checkpoint::load_document(path, NODE_CHECKPOINT_FORMAT, NODE_CHECKPOINT_VERSION)?;
    let differences = differences(&body.config, config);
    if !differences.is_empty() {
        return Err(NodeError::CheckpointParameters {
            path: path.to_path_buf(),
            differences: differences.join(", "),
        });
    }
    let kind = |l: &Learner| {
        (
            l.algorithm(),
            l.shape(),
            l.config().clone(),
            l.model_config().cloned(),
        )
    };
    if kind(&body.state.policy) != kind(fresh) {
        return Err(checkpoint::corrupt(
            path,
            "its learner does not match the parameters it was written with",
        )
        .into());
    }
    body.state
        .policy
        .check_loaded()
        .map_err(|e| NodeError::from(checkpoint::corrupt(path, e)))?;
    Ok(body.state)
}

/// `name: saved != given` for every parameter that differs, `checkpoint_dir` aside.
fn differences(saved: &Config, given: &Config) -> Vec<String> {
    fn walk(prefix: &str, saved: &Value, given: &Value, out: &mut Vec<String>) {
        match (saved, given) {
            (Value::Object(a), Value::Object(b)) => {
                let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
                for key in keys {
                    let name = format!("{prefix}{key}");
                    if name == "checkpoint_dir" {
                        continue;
                    }
                    let (x, y) = (
                        a.get(key).unwrap_or(&Value::Null),
                        b.get(key).unwrap_or(&Value::Null),
                    );
                    walk(&format!("{name}."), x, y, out);
                }
            }
            (a, b) if a != b => out.push(format!(
                "{}: {a} in the checkpoint, {b} now",
                prefix.trim_end_matches('.')
            )),
            _ => {}
        }
    }
    let mut out = Vec::new();
    match (serde_json::to_value(saved), serde_json::to_value(given)) {
        (Ok(a), Ok(b)) => walk("", &a, &b, &mut out),
        (a, b) => out.push(format!(
            "parameters not comparable ({:?}, {:?})",
            a.err(),
            b.err()
        )),
    }
    out
}
