//! The episode loop's [`Task`] and [`Policy`] when world and learner are other nodes ([`node`]:
//! no DDS), and the episode_manager node that runs the loop over them (`ros`: the DDS runner;
//! `journal`: its files). The loop itself is [`episode_loop`]'s.

pub mod journal;
pub mod node;
#[cfg(feature = "ros")]
pub mod ros;

// The loop lives in episode_loop; re-exported while the node and the launcher name it from here.
pub use episode_loop::{
    EpisodeError, EpisodeRecord, InvalidEpisode, Outcome, Policy, Progress, Task, TaskError,
    TrainingLog, Transition, episode_rng, play_episode, train, train_from,
};

/// A remote failure loses only its episode, as the world's own would.
impl From<node::RemoteError> for TaskError {
    fn from(error: node::RemoteError) -> Self {
        TaskError::remote(error)
    }
}
