//! The episode loop's world side and the protocol it shares with the learner, in process or over
//! DDS. A [`Task`] is the world (a simulator, a real arm with a camera, or a toy system); each
//! episode draws its world from a stream of its own ([`episode_rng`]). The protocol: the
//! problem's sizes ([`ProblemShape`]), a decision ([`Decision`]), an episode ([`EpisodeSample`])
//! and the learner's [`HealthReport`], with their message conversions ([`msg`]). Nothing here knows DDS or the
//! learner: the episode manager builds on it without linking the learner.

pub mod msg;
mod protocol;
mod report;
mod task;

pub use protocol::{Decision, EpisodeSample, ProblemShape, ShapeError};
pub use report::{HealthReport, ModelHealth};
pub use task::{Task, TaskError, Transition, episode_rng};
