//! The episode loop's [`Task`](episode_loop::Task) and [`Policy`](episode_loop::Policy) when
//! world and learner are other nodes ([`node`]: no DDS), and the episode_manager node that runs
//! the loop over them (`ros`: the DDS runner; `journal`: its files). The loop itself is
//! [`episode_loop`]'s.

pub mod journal;
pub mod link;
pub mod node;
pub mod referee;
pub mod remote;
#[cfg(feature = "ros")]
pub mod ros;

use episode_loop::TaskError;

/// A remote failure loses only its episode, as the world's own would.
impl From<link::RemoteError> for TaskError {
    fn from(error: link::RemoteError) -> Self {
        TaskError::remote(error)
    }
}
