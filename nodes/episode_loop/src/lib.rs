//! The protocol the episode loop shares with the learner, in process or over DDS: the
//! problem's sizes ([`ProblemShape`]), a decision ([`Decision`]) and an episode
//! ([`EpisodeSample`]), with their message conversions ([`msg`]). Nothing here knows DDS or the
//! learner: the episode manager builds on it without linking the learner.

pub mod msg;
mod protocol;

pub use protocol::{Decision, EpisodeSample, ProblemShape, ShapeError};
