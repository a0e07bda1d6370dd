//! One episode as the learner sees it: the protocol types of [`episode_loop`], and their shape
//! errors as the learner's.

use episode_loop::ShapeError;
pub(crate) use episode_loop::{EpisodeSample, ProblemShape};

use crate::LearnerError;

/// Each shape error is the learner error it was before the protocol types left this crate, so
/// callers of the learner see the same errors.
impl From<ShapeError> for LearnerError {
    fn from(error: ShapeError) -> Self {
        match error {
            ShapeError::InvalidShape { shape } => LearnerError::InvalidConfig {
                field: "problem shape",
                value: format!("{shape:?}"),
                expected: "steps, state_dim and omega_dim all at least 1",
            },
            ShapeError::Length {
                what,
                expected,
                got,
            } => LearnerError::DimensionMismatch {
                what,
                expected,
                got,
            },
            ShapeError::NonFinite { what, value } => LearnerError::NonFinite { what, value },
            ShapeError::OutOfRange { what, index, len } => {
                LearnerError::OutOfRange { what, index, len }
            }
        }
    }
}
