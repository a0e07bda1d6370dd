//! The learners as the episode loop's [`Policy`] and [`BatchPolicy`], in process.

use episode_loop::{BatchPolicy, EpisodeError, Policy};

use crate::{
    Decision, EpisodeDraws, EpisodeSample, Episodic, HealthReport, Hireps, Learner, LearnerError,
};

/// A learner's refusal ends the run (rather than only its episode): see
/// [`EpisodeError::invalidates_episode_only`].
impl From<LearnerError> for EpisodeError {
    fn from(error: LearnerError) -> Self {
        EpisodeError::Learner(Box::new(error))
    }
}

impl Policy for Hireps {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Hireps::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Hireps::record(self, episode)?)
    }
}

/// The paper's episodic baseline: one decision on the concatenated parameters of all K steps,
/// taken at the first step (see [`Episodic`]).
impl Policy for Episodic {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Episodic::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Episodic::record(self, episode)?)
    }
}

/// Any learner of the set ([`Algorithm`](crate::Algorithm)).
impl Policy for Learner {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(Learner::decide(self, k, state)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Learner::record(self, episode)?)
    }
}

/// Any learner of the set, playing the episodes of a batch at once.
impl BatchPolicy for Learner {
    type Draws = EpisodeDraws;

    fn draw_episode(&mut self) -> EpisodeDraws {
        Learner::draw_episode(self)
    }

    fn decide_drawn(
        &self,
        k: usize,
        state: &[f64],
        draws: &mut EpisodeDraws,
    ) -> Result<Decision, EpisodeError> {
        Ok(Learner::decide_drawn(self, k, state, draws)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(Learner::record(self, episode)?)
    }

    fn episodes_until_update(&self) -> usize {
        Learner::episodes_until_update(self)
    }
}
