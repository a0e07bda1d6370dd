//! The one choice of learner, shared by the command line, the learner node and in-process
//! training: [`Algorithm`] names it, [`Learner`] is it.

use crate::Episodic;
use crate::config::HirepsConfig;
use crate::error::Result;
use crate::hireps::{Decision, EpisodeDraws, HealthReport, Hireps, InitialPolicy};
use crate::model_based::{ModelBased, ModelConfig};
use crate::sample::{EpisodeSample, ProblemShape};
use serde::{Deserialize, Serialize};

/// Which learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Time-indexed HiREPS: a decision before every primitive, from the state then (the
    /// paper's method).
    #[default]
    TimeIndexed,
    /// Episodic HiREPS: one decision for all primitives, from the initial state (the paper's
    /// baseline).
    Episodic,
    /// Time-indexed HiREPS with a learned transition model that adds virtual episodes to
    /// every update ([`ModelBased`]).
    ModelBased,
}

impl Algorithm {
    /// Every algorithm, in the order of tables and pictures.
    pub const ALL: [Algorithm; 3] = [
        Algorithm::ModelBased,
        Algorithm::TimeIndexed,
        Algorithm::Episodic,
    ];

    /// The name used on the command line, in parameters and in files.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::TimeIndexed => "time-indexed",
            Algorithm::Episodic => "episodic",
            Algorithm::ModelBased => "model-based",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A learner of any [`Algorithm`], behind one interface.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Learner {
    /// [`Algorithm::TimeIndexed`].
    TimeIndexed(Hireps),
    /// [`Algorithm::Episodic`].
    Episodic(Episodic),
    /// [`Algorithm::ModelBased`] (boxed: it carries its episodes and model settings).
    ModelBased(Box<ModelBased>),
}

impl Learner {
    /// A fresh learner of `algorithm` for the K-step problem `shape`, from the per-step
    /// `initial` policy; `model` is read by the model-based learner only.
    pub fn new(
        algorithm: Algorithm,
        config: &HirepsConfig,
        model: &ModelConfig,
        shape: ProblemShape,
        initial: &InitialPolicy,
        seed: u64,
    ) -> Result<Self> {
        let config = config.clone();
        Ok(match algorithm {
            Algorithm::TimeIndexed => Self::TimeIndexed(Hireps::new(config, shape, initial, seed)?),
            Algorithm::Episodic => Self::Episodic(Episodic::new(config, shape, initial, seed)?),
            Algorithm::ModelBased => Self::ModelBased(Box::new(ModelBased::new(
                config,
                model.clone(),
                shape,
                initial,
                seed,
            )?)),
        })
    }

    /// Which algorithm it is.
    pub fn algorithm(&self) -> Algorithm {
        match self {
            Self::TimeIndexed(_) => Algorithm::TimeIndexed,
            Self::Episodic(_) => Algorithm::Episodic,
            Self::ModelBased(_) => Algorithm::ModelBased,
        }
    }

    /// The K-step problem it was built for.
    pub fn shape(&self) -> ProblemShape {
        match self {
            Self::TimeIndexed(l) => *l.shape(),
            Self::Episodic(l) => *l.shape(),
            Self::ModelBased(l) => *l.inner().shape(),
        }
    }

    /// The update's hyper-parameters.
    pub fn config(&self) -> &HirepsConfig {
        match self {
            Self::TimeIndexed(l) => l.config(),
            Self::Episodic(l) => l.inner().config(),
            Self::ModelBased(l) => l.inner().config(),
        }
    }

    /// The model's settings, for the model-based learner.
    pub fn model_config(&self) -> Option<&ModelConfig> {
        match self {
            Self::ModelBased(l) => Some(l.model_config()),
            _ => None,
        }
    }

    /// Updates applied so far.
    pub fn iteration(&self) -> usize {
        match self {
            Self::TimeIndexed(l) => l.iteration(),
            Self::Episodic(l) => l.inner().iteration(),
            Self::ModelBased(l) => l.inner().iteration(),
        }
    }

    /// Samples (o, omega) for step `step` in `state`: exploration.
    pub fn decide(&mut self, step: usize, state: &[f64]) -> Result<Decision> {
        match self {
            Self::TimeIndexed(l) => l.decide(step, state),
            Self::Episodic(l) => l.decide(step, state),
            Self::ModelBased(l) => l.decide(step, state),
        }
    }

    /// Draws the exploration of the next episode ahead, in the order its decisions would draw
    /// it: episodes played at once with [`Learner::decide_drawn`] then take the decisions that
    /// [`Learner::decide`] would take playing them one after another. The policy must not be
    /// updated between the draw and the episode's decisions.
    pub fn draw_episode(&mut self) -> EpisodeDraws {
        match self {
            Self::TimeIndexed(l) => l.draw_episode(),
            Self::Episodic(l) => l.draw_episode(),
            Self::ModelBased(l) => l.draw_episode(),
        }
    }

    /// The decision of step `step` in `state` from the episode's `draws`.
    pub fn decide_drawn(
        &self,
        step: usize,
        state: &[f64],
        draws: &mut EpisodeDraws,
    ) -> Result<Decision> {
        match self {
            Self::TimeIndexed(l) => l.decide_drawn(step, state, draws),
            Self::Episodic(l) => l.decide_drawn(step, state, draws),
            Self::ModelBased(l) => l.decide_drawn(step, state, draws),
        }
    }

    /// Episodes still to be recorded before the next update; the policy is fixed until then.
    pub fn episodes_until_update(&self) -> usize {
        match self {
            Self::TimeIndexed(l) => l.episodes_until_update(),
            Self::Episodic(l) => l.inner().episodes_until_update(),
            Self::ModelBased(l) => l.inner().episodes_until_update(),
        }
    }

    /// The policy without exploration (the most likely option's mean), touching no random
    /// generator. The episodic baseline decides all K primitives from s_1 at step 0: it keeps
    /// that decision in `episode_draw` (pass `None` at step 0 of each episode).
    pub fn mean_decision(
        &self,
        step: usize,
        state: &[f64],
        episode_draw: &mut Option<Decision>,
    ) -> Result<Decision> {
        match self {
            Self::TimeIndexed(l) => l.greedy(step, state),
            Self::ModelBased(l) => l.inner().greedy(step, state),
            Self::Episodic(l) => l.greedy(step, state, episode_draw),
        }
    }

    /// Adds one finished episode; returns the health report when it triggered an update.
    pub fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>> {
        match self {
            Self::TimeIndexed(l) => l.record(episode),
            Self::Episodic(l) => l.record(episode),
            Self::ModelBased(l) => l.record(episode),
        }
    }

    /// Checks a deserialised learner (a checkpoint) against its own shape and settings.
    pub(crate) fn check_loaded(&self) -> Result<()> {
        match self {
            Self::TimeIndexed(l) => l.check_loaded(),
            Self::Episodic(l) => l.check_loaded(),
            Self::ModelBased(l) => l.check_loaded(),
        }
    }
}
