//! The world side of the loop: a [`Task`] resets its world and runs one primitive per step, and
//! each episode draws its world from a random stream of its own ([`episode_rng`]).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::ProblemShape;

/// Why a task could not reset its world or run a step: that episode is lost, the run goes on.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TaskError {
    /// The world itself (the simulator, an arm, a camera) refused or failed; its own error.
    #[error(transparent)]
    World(Box<dyn std::error::Error + Send + Sync>),
    /// Another node did not answer in time, or answered what cannot be used; the transport's
    /// own error.
    #[error(transparent)]
    Remote(Box<dyn std::error::Error + Send + Sync>),
}

impl TaskError {
    /// The world's own error (or its message).
    pub fn world(error: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Self {
        TaskError::World(error.into())
    }

    /// The error of a transport to the world, e.g. a timeout waiting for another node.
    pub fn remote(error: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Self {
        TaskError::Remote(error.into())
    }
}

/// What executing one primitive did.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// The step reward R_k.
    pub reward: f64,
    /// The state after the primitive, s_{k+1}.
    pub next_state: Vec<f64>,
}

/// A sequential motor task with K decision steps.
pub trait Task {
    /// K, the state and the parameter dimensions.
    fn shape(&self) -> ProblemShape;
    /// Told the index of the episode that the next [`Task::reset`] starts (for labels, e.g. of
    /// messages to a remote world); most tasks need not know.
    fn begin_episode(&mut self, _episode: u64) {}
    /// Starts an episode and returns s_1; all randomness of the episode comes from `rng`.
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError>;
    /// Executes the primitive with parameters `omega` at step `k` (0-based).
    fn step(&mut self, k: usize, omega: &[f64]) -> Result<Transition, TaskError>;
    /// The final reward r(s_{K+1}).
    fn final_reward(&self, final_state: &[f64]) -> f64;
}

/// The random generator of episode `episode` of a run with seed `seed`: independent of every
/// other episode, so a run over DDS, a resumed run and an in-process run see the same worlds.
pub fn episode_rng(seed: u64, episode: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(episode + 1);
    rng
}

#[cfg(test)]
mod tests {
    use rand::Rng;

    use super::*;

    #[test]
    fn each_episode_has_a_stream_of_its_own() {
        let first = |seed, episode| episode_rng(seed, episode).random::<u64>();
        assert_eq!(first(3, 7), first(3, 7), "the same world when replayed");
        assert_ne!(first(3, 7), first(3, 8));
        assert_ne!(first(3, 7), first(4, 7));
    }

    #[test]
    fn a_task_error_is_its_cause() {
        let error = TaskError::remote(std::io::Error::other("no answer within 2 s"));
        assert_eq!(error.to_string(), "no answer within 2 s");
        assert_eq!(
            TaskError::world("the arm stalled").to_string(),
            "the arm stalled"
        );
    }
}
