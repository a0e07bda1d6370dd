//! Episodic HiREPS, the paper's baseline, behind the K-step interface of [`Hireps`]: one
//! decision per episode over the concatenated parameters of all K primitives.
//!
//! The episode loop can get the same baseline by wrapping the task instead (episode_manager's
//! `Concatenated`); over DDS the episode manager always runs K strikes, so the learner node needs
//! the wrapper on its own side. Both give the inner one-step learner the same calls, so runs are
//! bit-identical (`nodes/episode_manager/tests/learner_node.rs` proves it).

use crate::config::HirepsConfig;
use crate::error::{LearnerError, Result};
use crate::hireps::{Decision, EpisodeDraws, HealthReport, Hireps, InitialPolicy};
use crate::sample::{EpisodeSample, ProblemShape};
use serde::{Deserialize, Serialize};

/// A one-step [`Hireps`] on the K primitives' concatenated parameters, asked step by step.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Episodic {
    /// K, the state and the per-primitive parameter dimensions.
    shape: ProblemShape,
    /// The learner on `steps: 1`, `omega_dim: K * omega_dim`.
    inner: Hireps,
    /// The episode's decision over all K primitives, drawn at step 0.
    drawn: Option<Decision>,
}

impl Episodic {
    /// A fresh learner for the K-step problem `shape`; `initial` is per primitive (each
    /// primitive starts from the same mean and exploration), repeated K times inside.
    pub fn new(
        config: HirepsConfig,
        shape: ProblemShape,
        initial: &InitialPolicy,
        seed: u64,
    ) -> Result<Self> {
        let concatenated = initial.repeated(shape.steps)?;
        let inner = Hireps::new(config, Self::inner_shape(&shape), &concatenated, seed)?;
        Ok(Self {
            shape,
            inner,
            drawn: None,
        })
    }

    /// The one-step problem the inner learner solves.
    pub fn inner_shape(shape: &ProblemShape) -> ProblemShape {
        ProblemShape {
            steps: 1,
            state_dim: shape.state_dim,
            omega_dim: shape.steps * shape.omega_dim,
        }
    }

    /// The K-step problem as the caller sees it.
    pub fn shape(&self) -> &ProblemShape {
        &self.shape
    }

    /// The one-step learner.
    pub fn inner(&self) -> &Hireps {
        &self.inner
    }

    /// [`Hireps::check_loaded`] for the baseline: its inner learner, of the one-step shape of
    /// its K-step shape, and the episode's draw, if any, over all K primitives.
    pub(crate) fn check_loaded(&self) -> Result<()> {
        self.inner.check_loaded()?;
        let inner = Self::inner_shape(&self.shape);
        if *self.inner.shape() != inner {
            return Err(crate::LearnerError::InvalidConfig {
                field: "episodic inner shape",
                value: format!("{:?}", self.inner.shape()),
                expected: "one step over the concatenated parameters of all strikes",
            });
        }
        if let Some(drawn) = &self.drawn {
            crate::error::expect_len("episodic draw", inner.omega_dim, drawn.omega.len())?;
            if drawn.option >= self.inner.config().options {
                return Err(crate::LearnerError::OutOfRange {
                    what: "option of the episodic draw",
                    index: drawn.option,
                    len: self.inner.config().options,
                });
            }
        }
        Ok(())
    }

    /// Step 0 draws (o, omega) for all K primitives from `state` = s_1; step k returns the k-th
    /// primitive's slice of that draw (same option; `state` is checked but not used, as the
    /// baseline decides open loop).
    pub fn decide(&mut self, step: usize, state: &[f64]) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        if step == 0 {
            self.drawn = Some(self.inner.decide(0, state)?);
        }
        self.primitive(step, self.drawn.as_ref(), "episodic decision")
    }

    /// Draws the exploration of the next episode ahead ([`Hireps::draw_episode`] of the
    /// concatenated task).
    pub fn draw_episode(&mut self) -> EpisodeDraws {
        self.inner.draw_episode()
    }

    /// [`Episodic::decide`] from numbers drawn ahead: at step 0 the decision over all K
    /// primitives, kept in `draws`; at step k its k-th slice.
    pub fn decide_drawn(
        &self,
        step: usize,
        state: &[f64],
        draws: &mut EpisodeDraws,
    ) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        if step == 0 {
            draws.episode_decision = Some(self.inner.decide_drawn(0, state, draws)?);
        }
        self.primitive(step, draws.episode_decision.as_ref(), "episodic decision")
    }

    /// The mean policy's decision for step `step`: at step 0 the inner learner's greedy
    /// decision over all K primitives from s_1, kept in `episode_draw`; at step k its k-th
    /// slice (touches no random generator, unlike [`Episodic::decide`]).
    pub fn greedy(
        &self,
        step: usize,
        state: &[f64],
        episode_draw: &mut Option<Decision>,
    ) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        if step == 0 {
            *episode_draw = Some(self.inner.greedy(0, state)?);
        }
        self.primitive(step, episode_draw.as_ref(), "episodic mean decision")
    }

    /// Step `step`'s slice of the episode's decision over all K primitives (`what` names the
    /// caller when step 0 has not drawn it).
    fn primitive(
        &self,
        step: usize,
        drawn: Option<&Decision>,
        what: &'static str,
    ) -> Result<Decision> {
        let drawn = drawn.ok_or(LearnerError::OutOfOrder { what, step })?;
        let d = self.shape.omega_dim;
        Ok(Decision {
            option: drawn.option,
            omega: drawn.omega[step * d..(step + 1) * d].to_vec(),
        })
    }

    /// Records a K-step episode as the one-step episode of the concatenated task: states s_1 and
    /// s_{K+1}, omega the concatenation, step reward the sum of the K step rewards (added in
    /// order, as the concatenated task does), the final reward as is.
    pub fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>> {
        episode.validate(&self.shape, self.inner.config().options)?;
        let option = episode.options[0];
        if let Some(other) = episode.options.iter().find(|o| **o != option) {
            return Err(LearnerError::InvalidEpisode {
                reason: format!(
                    "the episodic learner takes one option per episode, got {option} and {other}"
                ),
            });
        }
        let first = episode.states[0].clone();
        let last = episode.states[self.shape.steps].clone();
        let reward = episode.step_rewards.iter().fold(0.0, |sum, r| sum + r);
        self.drawn = None;
        self.inner.record(EpisodeSample {
            states: vec![first, last],
            options: vec![option],
            omegas: vec![episode.omegas.concat()],
            step_rewards: vec![reward],
            final_reward: episode.final_reward,
        })
    }
}
