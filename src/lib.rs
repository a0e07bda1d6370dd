//! The `hockey` launcher's library: the tasks and reports that the command-line subcommands run.
//! The learning, DMP, physics and vision code lives in the node libraries under `nodes/`.

pub mod evaluate;
pub mod hockey;
pub mod node_set;
pub mod operator;
pub mod recording;
pub mod report;
pub mod status;
pub mod training;
pub mod via_point;

use serde::{Deserialize, Serialize};

/// Which learner: one decision per primitive, or one for the whole episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Time-indexed HiREPS: a decision before every primitive, from the state then.
    TimeIndexed,
    /// Episodic HiREPS: one decision for all primitives, from the initial state.
    Episodic,
}

impl Algorithm {
    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::TimeIndexed => "time-indexed",
            Algorithm::Episodic => "episodic",
        }
    }
}
