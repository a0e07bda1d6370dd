//! [`LearnerNode`], the node's per-message logic. The protocol (docs/nodes.md) and why the
//! rules below keep a DDS run identical to the in-process one with the same seed:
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

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, LearnerStatus, PrimitiveParameters};
use hockey_msgs::std_msgs::Header;

use crate::checkpoint::CheckpointError;
use crate::{HealthReport, Learner};

use super::persistence::{State, load};
use super::{Config, NodeError, check_answers};

/// How far ahead of the current episode a request may be (invalid episodes also count).
pub const MAX_EPISODE_JUMP: u64 = 10_000;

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
    pub(super) config: Config,
    pub(super) state: State,
    /// The newest request that waits for results (not persisted: the manager's request is
    /// transient-local, a restarted node gets it again).
    pub(super) waiting: Option<DecisionRequest>,
    pub(super) resumed: bool,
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

    pub(super) fn answer(
        &mut self,
        request: &DecisionRequest,
        stamp: Time,
    ) -> Result<Answer, NodeError> {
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
}
