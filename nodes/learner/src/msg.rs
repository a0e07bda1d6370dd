//! The learner's message conversions: `hockey_msgs/EpisodeResult` into the episode it learns
//! from, and its health report into `hockey_msgs/LearnerStatus` and back. They belong to the
//! protocol it shares with the episode loop, and live there.

pub use episode_loop::msg::{episode_sample, health_report, status_message};
