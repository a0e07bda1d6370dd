//! One episode: reset, K decisions of a [`Policy`] each followed by one primitive's execution
//! on the [`Task`] and its step reward, then the final reward.

use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::{Decision, EpisodeSample, HealthReport, Task, TaskError};

/// Why an episode could not be completed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EpisodeError {
    /// The learner refused a query or an episode; its own error.
    #[error("learner: {0}")]
    Learner(#[source] Box<dyn std::error::Error + Send + Sync>),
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
        /// What went wrong, the transport's own error (in the message, so not also a
        /// `source`).
        error: Box<dyn std::error::Error + Send + Sync>,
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

/// The decision maker of the loop: the learner in process, or a transport to a remote one.
pub trait Policy {
    /// (o, omega) for step `k` in `state`.
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError>;
    /// Takes a finished episode; returns the health report when it triggered an update (a
    /// remote learner reports its updates on its own channel and returns `None`).
    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError>;
}

/// Plays one episode of `task` with `policy` and returns the sample (not yet recorded).
pub fn play_episode(
    task: &mut dyn Task,
    policy: &mut dyn Policy,
    rng: &mut ChaCha8Rng,
) -> Result<EpisodeSample, EpisodeError> {
    play_deciding(task, &mut |k, state| policy.decide(k, state), rng)
}

/// One step's decision in a state, as [`play_deciding`] asks for it.
pub(crate) type Decide<'a> = dyn FnMut(usize, &[f64]) -> Result<Decision, EpisodeError> + 'a;

/// [`play_episode`] with the decisions taken by `decide`.
pub(crate) fn play_deciding(
    task: &mut dyn Task,
    decide: &mut Decide<'_>,
    rng: &mut ChaCha8Rng,
) -> Result<EpisodeSample, EpisodeError> {
    let shape = task.shape();
    let mut state = task.reset(rng).map_err(|error| EpisodeError::Task {
        step: usize::MAX,
        error,
    })?;
    let mut sample = EpisodeSample::with_capacity(shape.steps);
    for k in 0..shape.steps {
        let decision = decide(k, &state)?;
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
