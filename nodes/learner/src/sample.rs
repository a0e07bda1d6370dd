//! One episode as the learner sees it.

use crate::error::{LearnerError, Result, expect_finite, expect_len};
use serde::{Deserialize, Serialize};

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
    pub fn validate(&self) -> Result<()> {
        if self.steps == 0 || self.state_dim == 0 || self.omega_dim == 0 {
            return Err(LearnerError::InvalidConfig {
                field: "problem shape",
                value: format!("{self:?}"),
                expected: "steps, state_dim and omega_dim all at least 1",
            });
        }
        Ok(())
    }

    /// Checks a decision query: the step exists, the state has `state_dim` finite values.
    pub fn check_query(&self, step: usize, state: &[f64]) -> Result<()> {
        if step >= self.steps {
            return Err(crate::LearnerError::OutOfRange {
                what: "decision step",
                index: step,
                len: self.steps,
            });
        }
        crate::error::expect_len("state", self.state_dim, state.len())?;
        crate::error::expect_finite("state", state)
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
    pub fn validate(&self, shape: &ProblemShape, options: usize) -> Result<()> {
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
                return Err(LearnerError::OutOfRange {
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
