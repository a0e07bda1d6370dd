//! The episode loop, written once over two small traits: a [`Task`] (the world: a simulator, a
//! real arm with a camera, or a toy system) and a [`Policy`] (the learner, in process or behind
//! a transport). An episode is: reset, K decisions each followed by one primitive's execution and
//! its step reward, then the final reward. Nothing here knows DDS.

pub mod journal;
pub mod node;
#[cfg(feature = "ros")]
pub mod ros;

// The loop's world side lives in episode_loop; re-exported while the node and the launcher
// name it from here.
pub use episode_loop::{Task, TaskError, Transition, episode_rng};
use learner::{Decision, EpisodeSample, Episodic, HealthReport, Hireps, Learner, LearnerError};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why an episode could not be completed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EpisodeError {
    /// The learner refused a query or an episode.
    #[error("learner: {0}")]
    Learner(#[from] LearnerError),
    /// The world failed (a timeout, a lost puck, an invalid command).
    #[error("task step {step}: {error}")]
    Task {
        /// The decision step (0-based) that failed, or the reset as `usize::MAX`.
        step: usize,
        /// What went wrong (in the message, so not also a `source`).
        error: TaskError,
    },
    /// The policy could not answer this time (a remote learner timed out or sent garbage): the
    /// episode is invalid, the run goes on.
    #[error("policy at step {step}: {error}")]
    Policy {
        /// The decision step (0-based).
        step: usize,
        /// What went wrong (in the message, so not also a `source`).
        error: node::RemoteError,
    },
}

impl EpisodeError {
    /// Whether only this episode is lost (the world or a transport failed), rather than the
    /// run (the learner refused well-formed input).
    pub fn invalidates_episode_only(&self) -> bool {
        matches!(
            self,
            EpisodeError::Task { .. } | EpisodeError::Policy { .. }
        )
    }
}

/// A remote failure loses only its episode, as the world's own would.
impl From<node::RemoteError> for TaskError {
    fn from(error: node::RemoteError) -> Self {
        TaskError::remote(error)
    }
}

/// The decision maker of the loop: the learner in process, or a transport to a remote one.
pub trait Policy {
    /// (o, omega) for step `k` in `state`.
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError>;
    /// Takes a finished episode; returns the health report when it triggered an update (a
    /// remote learner reports its updates on its own channel and returns `None`).
    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError>;
}

impl Policy for Hireps {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Hireps::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Hireps::record(self, episode)?)
    }
}

/// The paper's episodic baseline: one decision on the concatenated parameters of all K steps,
/// taken at the first step (see [`Episodic`]).
impl Policy for Episodic {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Episodic::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Episodic::record(self, episode)?)
    }
}

/// Any learner of the set ([`learner::Algorithm`]).
impl Policy for Learner {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Learner::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Learner::record(self, episode)?)
    }
}

/// Plays one episode of `task` with `policy` and returns the sample (not yet recorded).
pub fn play_episode(
    task: &mut dyn Task,
    policy: &mut dyn Policy,
    rng: &mut ChaCha8Rng,
) -> Result<EpisodeSample, EpisodeError> {
    let shape = task.shape();
    let mut state = task.reset(rng).map_err(|error| EpisodeError::Task {
        step: usize::MAX,
        error,
    })?;
    let mut sample = EpisodeSample::with_capacity(shape.steps);
    for k in 0..shape.steps {
        let decision = policy.decide(k, &state)?;
        let transition = task
            .step(k, &decision.omega)
            .map_err(|error| EpisodeError::Task { step: k, error })?;
        sample
            .states
            .push(std::mem::replace(&mut state, transition.next_state));
        sample.options.push(decision.option);
        sample.omegas.push(decision.omega);
        sample.step_rewards.push(transition.reward);
    }
    sample.final_reward = task.final_reward(&state);
    sample.states.push(state);
    Ok(sample)
}

/// One row of a training run's log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// 0-based episode index.
    pub episode: u64,
    /// The episode as the learner saw it.
    pub sample: EpisodeSample,
    /// The health report if this episode triggered an update.
    pub update: Option<HealthReport>,
}

/// An episode that could not be completed: it is not given to the learner.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidEpisode {
    /// Its index (its world came from this index's random stream).
    pub episode: u64,
    /// What failed.
    pub reason: String,
}

/// What happened to one attempted episode, as [`train`] reports it.
#[derive(Debug, Clone, Copy)]
pub enum Outcome<'a> {
    /// Completed and given to the learner.
    Valid(&'a EpisodeRecord),
    /// Failed; not given to the learner.
    Invalid(&'a InvalidEpisode),
}

/// What a training run produced.
#[derive(Debug, Clone, Default)]
pub struct TrainingLog {
    /// The valid episodes, in order.
    pub records: Vec<EpisodeRecord>,
    /// The episodes that failed, in order.
    pub invalid: Vec<InvalidEpisode>,
}

/// Trains until `episodes` valid episodes have been recorded, with run seed `seed`. Episode
/// indices count every attempt, so an invalid episode's world is not replayed. `on_episode` sees
/// the task (so callers can look at what it recorded, e.g. puck paths) and each attempt's
/// outcome. A learner error (a malformed episode) stops the run; a task or policy failure only
/// invalidates its episode, until invalid episodes outnumber `episodes` (then the world is
/// assumed broken).
pub fn train<T: Task>(
    task: &mut T,
    policy: &mut dyn Policy,
    seed: u64,
    episodes: u64,
    on_episode: impl FnMut(&T, Outcome<'_>),
) -> Result<TrainingLog, EpisodeError> {
    train_from(
        task,
        policy,
        seed,
        episodes,
        Progress::default(),
        on_episode,
    )
}

/// Where a run stands: what a resumed run continues from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Progress {
    /// The index of the next episode to attempt.
    pub next_episode: u64,
    /// Valid episodes so far.
    pub valid: u64,
    /// Invalid episodes so far.
    pub invalid: u64,
}

/// [`train`] continuing from `progress` (of an interrupted run with the same seed): episode
/// indices, and so worlds, go on where they stopped; the log holds the new episodes only.
/// `on_episode` is called after each attempt, when the progress it could persist has moved on.
pub fn train_from<T: Task>(
    task: &mut T,
    policy: &mut dyn Policy,
    seed: u64,
    episodes: u64,
    mut progress: Progress,
    mut on_episode: impl FnMut(&T, Outcome<'_>),
) -> Result<TrainingLog, EpisodeError> {
    let mut log = TrainingLog {
        records: Vec::with_capacity(episodes.saturating_sub(progress.valid) as usize),
        invalid: Vec::new(),
    };
    while progress.valid < episodes {
        let episode = progress.next_episode;
        let mut rng = episode_rng(seed, episode);
        task.begin_episode(episode);
        progress.next_episode += 1;
        match play_episode(task, policy, &mut rng) {
            Ok(sample) => {
                let update = policy.record(sample.clone())?;
                let record = EpisodeRecord {
                    episode,
                    sample,
                    update,
                };
                progress.valid += 1;
                on_episode(task, Outcome::Valid(&record));
                log.records.push(record);
            }
            Err(e) if e.invalidates_episode_only() => {
                let invalid = InvalidEpisode {
                    episode,
                    reason: e.to_string(),
                };
                progress.invalid += 1;
                on_episode(task, Outcome::Invalid(&invalid));
                log.invalid.push(invalid);
                if progress.invalid > episodes.max(10) {
                    return Err(e);
                }
            }
            Err(other) => return Err(other),
        }
    }
    Ok(log)
}
