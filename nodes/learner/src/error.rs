//! The learner's one error type.

use thiserror::Error;

/// Everything that can go wrong when configuring the learner or feeding it data.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum LearnerError {
    /// A configuration value is out of its valid range.
    #[error("invalid learner configuration: {field} = {value} ({expected})")]
    InvalidConfig {
        /// The configuration key.
        field: &'static str,
        /// The value that was given, printed.
        value: String,
        /// What was expected instead.
        expected: &'static str,
    },
    /// A vector or list has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// What had the wrong length.
        what: String,
        /// The length that was expected.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// A number that must be finite was NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// What was not finite.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// An index (step or option) is out of range.
    #[error("{what} {index} out of range (must be < {len})")]
    OutOfRange {
        /// What kind of index.
        what: &'static str,
        /// The index given.
        index: usize,
        /// The number of valid indices.
        len: usize,
    },
    /// A later decision step was asked before the step that starts its episode.
    #[error("{what}: step {step} asked before step 0 of its episode")]
    OutOfOrder {
        /// What was asked.
        what: &'static str,
        /// The step asked for.
        step: usize,
    },
    /// An episode the learner cannot take although its sizes are right.
    #[error("invalid episode: {reason}")]
    InvalidEpisode {
        /// Why.
        reason: String,
    },
    /// A covariance matrix is not positive definite.
    #[error("{what} is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = LearnerError> = std::result::Result<T, E>;

/// Fails with [`LearnerError::DimensionMismatch`] unless `got == expected`.
pub(crate) fn expect_len(what: impl Into<String>, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(LearnerError::DimensionMismatch {
            what: what.into(),
            expected,
            got,
        })
    }
}

/// Fails with [`LearnerError::NonFinite`] on the first non-finite value.
pub(crate) fn expect_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(LearnerError::NonFinite {
            what: format!("{what}[{i}]"),
            value: values[i],
        }),
    }
}
