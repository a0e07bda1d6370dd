//! The episode loop, written once over two small traits: a [`Task`] (the world: a simulator, a
//! real arm with a camera, or a toy system) and a [`Policy`] (the learner, in process or behind
//! a transport). An episode is: reset, K decisions each followed by one primitive's execution and
//! its step reward, then the final reward ([`play_episode`]); a run plays episodes until enough
//! are valid, each world from its own random stream ([`train`], [`episode_rng`]), or several
//! episodes of a batch at once on copies of the task ([`train_batched`]).
//!
//! With it, the protocol the loop shares with the learner, in process or over DDS: the
//! problem's sizes ([`ProblemShape`]), a decision ([`Decision`]), an episode ([`EpisodeSample`])
//! and the learner's [`HealthReport`], with their message conversions ([`msg`]). Nothing here
//! knows DDS or the learner: the episode manager builds on it without linking the learner, and
//! the learner implements [`Policy`].

mod batch;
mod episode;
pub mod msg;
mod protocol;
mod report;
mod run;
mod task;

pub use batch::{BatchPolicy, train_batched};
pub use episode::{EpisodeError, Policy, play_episode};
pub use protocol::{Decision, EpisodeSample, ProblemShape, ShapeError};
pub use report::{HealthReport, ModelHealth};
pub use run::{EpisodeRecord, InvalidEpisode, Outcome, Progress, TrainingLog, train, train_from};
pub use task::{Task, TaskError, Transition, episode_rng};
