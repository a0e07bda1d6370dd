//! What the loop and the learner exchange: the problem's sizes, a decision, an episode.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a problem shape, a decision query or an episode does not fit. Exhaustive: the learner
/// maps each case to its own error.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ShapeError {
    /// A size of the problem is 0.
    #[error("invalid problem shape {shape:?}: steps, state_dim and omega_dim all at least 1")]
    InvalidShape {
        /// The shape.
        shape: ProblemShape,
    },
    /// A vector or list has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Length {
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
        /// What was not finite, with the index of the value.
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
}

/// The sizes of a sequential decision problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProblemShape {
    /// Decision steps K per episode (K = 1 is episodic HiREPS).
    pub steps: usize,
    /// Dimension of the state s.
    pub state_dim: usize,
    /// Dimension of the primitive parameters omega.
    pub omega_dim: usize,
}

/// One decision: the option o and the primitive parameters omega it produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// The option that was chosen.
    pub option: usize,
    /// The primitive parameters.
    pub omega: Vec<f64>,
}

/// One episode: states s_1..s_{K+1}, options and parameters o_k, omega_k, rewards R_k and r_{K+1}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSample {
    /// s_1..s_{K+1}: the state before each decision, then the final state.
    pub states: Vec<Vec<f64>>,
    /// o_1..o_K: the option that sampled each omega.
    pub options: Vec<usize>,
    /// omega_1..omega_K.
    pub omegas: Vec<Vec<f64>>,
    /// R_1..R_K: the reward of each step.
    pub step_rewards: Vec<f64>,
    /// r(s_{K+1}): the final reward.
    pub final_reward: f64,
}

impl ProblemShape {
    /// Checks that every size is at least 1.
    pub fn validate(&self) -> Result<(), ShapeError> {
        if self.steps == 0 || self.state_dim == 0 || self.omega_dim == 0 {
            return Err(ShapeError::InvalidShape { shape: *self });
        }
        Ok(())
    }

    /// Checks a decision query: the step exists, the state has `state_dim` finite values.
    pub fn check_query(&self, step: usize, state: &[f64]) -> Result<(), ShapeError> {
        if step >= self.steps {
            return Err(ShapeError::OutOfRange {
                what: "decision step",
                index: step,
                len: self.steps,
            });
        }
        expect_len("state", self.state_dim, state.len())?;
        expect_finite("state", state)
    }
}

impl EpisodeSample {
    /// An empty episode with room for `steps` decisions, to be filled step by step.
    pub fn with_capacity(steps: usize) -> Self {
        Self {
            states: Vec::with_capacity(steps + 1),
            options: Vec::with_capacity(steps),
            omegas: Vec::with_capacity(steps),
            step_rewards: Vec::with_capacity(steps),
            final_reward: 0.0,
        }
    }

    /// Total return: the step rewards plus the final reward.
    pub fn total_reward(&self) -> f64 {
        self.step_rewards.iter().sum::<f64>() + self.final_reward
    }

    /// Checks lengths and finiteness against `shape` and `options`; the error names the field.
    pub fn validate(&self, shape: &ProblemShape, options: usize) -> Result<(), ShapeError> {
        let k = shape.steps;
        expect_len("episode states (K + 1)", k + 1, self.states.len())?;
        expect_len("episode options (K)", k, self.options.len())?;
        expect_len("episode omegas (K)", k, self.omegas.len())?;
        expect_len("episode step rewards (K)", k, self.step_rewards.len())?;
        for (j, s) in self.states.iter().enumerate() {
            expect_len(format!("state s_{}", j + 1), shape.state_dim, s.len())?;
            expect_finite(&format!("state s_{}", j + 1), s)?;
        }
        for (j, w) in self.omegas.iter().enumerate() {
            expect_len(format!("omega_{}", j + 1), shape.omega_dim, w.len())?;
            expect_finite(&format!("omega_{}", j + 1), w)?;
        }
        for (j, o) in self.options.iter().enumerate() {
            if *o >= options {
                return Err(ShapeError::OutOfRange {
                    what: if j == 0 { "option of step 1" } else { "option" },
                    index: *o,
                    len: options,
                });
            }
        }
        expect_finite("step rewards", &self.step_rewards)?;
        expect_finite("final reward", &[self.final_reward])
    }
}

/// Fails with [`ShapeError::Length`] unless `got == expected`.
fn expect_len(what: impl Into<String>, expected: usize, got: usize) -> Result<(), ShapeError> {
    if expected == got {
        Ok(())
    } else {
        Err(ShapeError::Length {
            what: what.into(),
            expected,
            got,
        })
    }
}

/// Fails with [`ShapeError::NonFinite`] on the first non-finite value.
fn expect_finite(what: &str, values: &[f64]) -> Result<(), ShapeError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(ShapeError::NonFinite {
            what: format!("{what}[{i}]"),
            value: values[i],
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHAPE: ProblemShape = ProblemShape {
        steps: 2,
        state_dim: 1,
        omega_dim: 2,
    };

    fn episode() -> EpisodeSample {
        EpisodeSample {
            states: vec![vec![0.0], vec![1.0], vec![2.0]],
            options: vec![0, 1],
            omegas: vec![vec![0.1, 0.2], vec![0.3, 0.4]],
            step_rewards: vec![-1.0, -0.5],
            final_reward: 2.0,
        }
    }

    #[test]
    fn a_zero_size_is_refused() {
        assert!(SHAPE.validate().is_ok());
        let flat = ProblemShape {
            state_dim: 0,
            ..SHAPE
        };
        assert_eq!(
            flat.validate(),
            Err(ShapeError::InvalidShape { shape: flat })
        );
    }

    #[test]
    fn a_query_must_fit_the_shape() {
        assert!(SHAPE.check_query(1, &[0.5]).is_ok());
        assert!(matches!(
            SHAPE.check_query(2, &[0.5]),
            Err(ShapeError::OutOfRange {
                index: 2,
                len: 2,
                ..
            })
        ));
        assert!(matches!(
            SHAPE.check_query(0, &[0.5, 0.5]),
            Err(ShapeError::Length { got: 2, .. })
        ));
        assert_eq!(
            SHAPE.check_query(0, &[f64::NAN]).unwrap_err().to_string(),
            "state[0] is not finite (NaN)"
        );
    }

    #[test]
    fn an_episode_is_checked_field_by_field() {
        assert!(episode().validate(&SHAPE, 2).is_ok());
        assert_eq!(episode().total_reward(), 0.5);
        let short = EpisodeSample {
            omegas: vec![vec![0.1, 0.2], vec![0.3]],
            ..episode()
        };
        assert_eq!(
            short.validate(&SHAPE, 2).unwrap_err().to_string(),
            "omega_2: expected length 2, got 1"
        );
        assert_eq!(
            episode().validate(&SHAPE, 1).unwrap_err().to_string(),
            "option 1 out of range (must be < 1)"
        );
        let infinite = EpisodeSample {
            final_reward: f64::INFINITY,
            ..episode()
        };
        assert!(matches!(
            infinite.validate(&SHAPE, 2),
            Err(ShapeError::NonFinite { .. })
        ));
    }
}
