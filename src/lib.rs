//! The `hockey` launcher's library: the tasks and reports that the command-line subcommands run.
//! The learning, DMP, physics and vision code lives in the node libraries under `nodes/`.

pub mod commands;
pub mod evaluate;
pub mod exploration;
pub mod hockey;
pub mod node_set;
pub mod recording;
pub mod report;
pub mod training;
pub mod via_point;

/// Which learner: `time-indexed`, `episodic` or `model-based` (one choice for the command
/// line, the learner node and in-process training).
pub use learner::Algorithm;
