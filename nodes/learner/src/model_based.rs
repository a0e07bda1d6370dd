//! Model-based time-indexed HiREPS: the paper's learner with a learned transition model, the
//! piece its Sec. III leaves to future work ("Learning the model P_ss'^omega is part of future
//! work"), in the pattern of GPREPS (Kupcsik, Deisenroth, Peters, Neumann, AAAI 2013).
//!
//! Per decision step k a Gaussian process ([`crate::gp`]) models the change of state
//! s_{k+1} - s_k and the step reward R_k given (s_k, omega_k), fitted to the most recent real
//! episodes. At every update the learner imagines `virtual_episodes` episodes: s_1 drawn from the
//! observed initial states, (o_k, omega_k) from the current policies, s_{k+1} and R_k sampled
//! from the models' predictive distributions (so model uncertainty shows as outcome spread), the
//! final reward from the task's known one ([`FinalReward`]: [`RewardZones`] for robot hockey,
//! [`NearestTargetReward`] for the via-point task). The unchanged time-indexed update then runs on
//! the real episodes of its reuse window (the anchor) plus the virtual ones.
//!
//! Guards against the policy exploiting model errors: a virtual episode is dropped when at any
//! step the model's latent variance exceeds `max_latent_fraction` of its prior variance (a trust
//! region on the model's support: far from data the GP reverts to its prior); the KL bound of
//! the update limits how far one update moves; and the policies' samples, real and virtual,
//! come from the same current policy, which is where the newest real data lies; with fewer
//! than 10 real episodes no model is fitted and the update is the model-free one. The model's
//! health is reported per update ([`ModelHealth`]): prediction error on the newest real batch
//! by the model fitted without it, and the predictive spread there.

use crate::config::HirepsConfig;
use crate::error::{LearnerError, Result};
use crate::gp::{GaussianProcess, Hyperparameters};
use crate::hireps::{Decision, EpisodeDraws, HealthReport, Hireps, InitialPolicy};
use crate::policy::StepPolicy;
use crate::sample::{EpisodeSample, ProblemShape};
use episode_loop::ModelHealth;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use robot_model::reward::RewardZones;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// A task's known final reward, the one the model-based learner scores its imagined final
/// states with: robot hockey's zones ([`RewardZones`], whose owner is `robot_model`, the same
/// zones the referee judges) or the via-point task's [`NearestTargetReward`].
pub trait FinalReward {
    /// The reward of a final state.
    fn final_reward(&self, final_state: &[f64]) -> f64;
}

/// The zone the state's first two coordinates (the target puck's position on the floor) lie in.
impl FinalReward for RewardZones {
    fn final_reward(&self, final_state: &[f64]) -> f64 {
        match final_state {
            [x, y, ..] => f64::from(self.zone_reward([*x, *y])),
            _ => 0.0,
        }
    }
}

/// Checks `zones` for a state of `state_dim` coordinates; the error names the key.
fn validate_zones(zones: &RewardZones, state_dim: usize) -> Result<()> {
    let bad = |value: String, expected| LearnerError::InvalidConfig {
        field: "model.zone_reward",
        value,
        expected,
    };
    if state_dim < 2 {
        return Err(bad(
            format!("a state of {state_dim} coordinates"),
            "a state whose first two coordinates are a floor position",
        ));
    }
    crate::error::expect_finite("model.zone_reward.base_xy_m", &zones.base_xy_m)?;
    zones.validate().map_err(|e| {
        bad(
            format!("edges_m {:?}: {e}", zones.edges_m),
            "at least two finite, strictly increasing borders",
        )
    })
}

/// A known final reward: minus the weighted squared distance of the final state to the nearest
/// of `targets`, `-min_t sum_i weights[i] (s_i - t_i)^2`. The via-point task's last via-point
/// (two candidates) reached with zero velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NearestTargetReward {
    /// Candidate final states, each of the state's first `weights.len()` coordinates.
    pub targets: Vec<Vec<f64>>,
    /// Weight of each coordinate's squared distance.
    pub weights: Vec<f64>,
}

impl FinalReward for NearestTargetReward {
    fn final_reward(&self, state: &[f64]) -> f64 {
        let cost = |target: &Vec<f64>| {
            target
                .iter()
                .zip(&self.weights)
                .zip(state)
                .map(|((t, w), s)| w * (s - t) * (s - t))
                .sum::<f64>()
        };
        -self.targets.iter().map(cost).fold(f64::INFINITY, f64::min)
    }
}

impl NearestTargetReward {
    fn validate(&self, state_dim: usize) -> Result<()> {
        let bad = |value: String, expected| LearnerError::InvalidConfig {
            field: "model.target_reward",
            value,
            expected,
        };
        let dim = self.weights.len();
        if dim == 0 || dim > state_dim {
            return Err(bad(
                format!("weights {:?}", self.weights),
                "1 to state_dim weights",
            ));
        }
        if self.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(bad(
                format!("weights {:?}", self.weights),
                "finite, not negative",
            ));
        }
        if self.targets.is_empty() || self.targets.iter().any(|t| t.len() != dim) {
            return Err(bad(
                format!("targets {:?}", self.targets),
                "at least one target, each with as many coordinates as weights",
            ));
        }
        for target in &self.targets {
            crate::error::expect_finite("model.target_reward.targets", target)?;
        }
        Ok(())
    }
}

/// Fewest real episodes a model is fitted to: with fewer, the update runs without virtual
/// episodes (a GP on a handful of points would steer the policy by its prior), and the fewest
/// older episodes a held-out check is made on.
const MIN_MODEL_EPISODES: usize = 10;

/// The model-based learner's own settings (the update's are the [`HirepsConfig`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    /// Virtual episodes imagined per update.
    pub virtual_episodes: usize,
    /// The models are fitted to this many most recent real episodes (a local model: the
    /// policies move, and a GP's cost grows with the cube of its data).
    pub data_episodes: usize,
    /// The hyperparameters are learnt on this many most recent transitions per step.
    pub hyperparameter_points: usize,
    /// Solver iterations of the hyperparameter search per update (warm-started).
    pub hyperparameter_iterations: usize,
    /// A virtual episode is dropped when the latent variance at any of its steps exceeds this
    /// fraction of the GP's prior variance (1 = no trust region).
    pub max_latent_fraction: f64,
    /// One model for all steps (the same physics before every strike) instead of one per step.
    pub pool_steps: bool,
    /// The known final reward of the task (robot hockey's zones) ...
    pub zone_reward: RewardZones,
    /// ... or, when set, this one instead (the via-point task's). Left out when unset: ROS 2
    /// parameters have no null, and `hockey train` passes the model to the learner node as
    /// parameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_reward: Option<NearestTargetReward>,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            virtual_episodes: 150,
            data_episodes: 150,
            hyperparameter_points: 150,
            hyperparameter_iterations: 25,
            max_latent_fraction: 0.9,
            pool_steps: true,
            zone_reward: RewardZones {
                base_xy_m: [0.0, 0.0],
                edges_m: vec![1.4, 1.8, 2.2, 2.6],
            },
            target_reward: None,
        }
    }
}

impl ModelConfig {
    /// Checks every value's range; the error names the key.
    pub fn validate(&self, shape: &ProblemShape) -> Result<()> {
        let bad = |field, value: String, expected| LearnerError::InvalidConfig {
            field,
            value,
            expected,
        };
        if self.data_episodes < MIN_MODEL_EPISODES {
            return Err(bad(
                "model.data_episodes",
                self.data_episodes.to_string(),
                "at least 10",
            ));
        }
        if self.hyperparameter_points < 10 {
            return Err(bad(
                "model.hyperparameter_points",
                self.hyperparameter_points.to_string(),
                "at least 10",
            ));
        }
        if !(self.max_latent_fraction > 0.0 && self.max_latent_fraction <= 1.0) {
            return Err(bad(
                "model.max_latent_fraction",
                self.max_latent_fraction.to_string(),
                "in (0, 1]",
            ));
        }
        match &self.target_reward {
            Some(target) => target.validate(shape.state_dim),
            None => validate_zones(&self.zone_reward, shape.state_dim),
        }
    }

    /// The known final reward: the target reward when set, else the zones.
    pub fn known_reward(&self) -> &dyn FinalReward {
        match &self.target_reward {
            Some(target) => target,
            None => &self.zone_reward,
        }
    }
}

/// Time-indexed HiREPS with a learned transition model (see the module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelBased {
    learner: Hireps,
    model: ModelConfig,
    /// The most recent real episodes, oldest first.
    data: VecDeque<EpisodeSample>,
    /// The last hyperparameters of each step's model: the next search starts there.
    hyperparameters: Vec<Hyperparameters>,
    /// Draws the virtual episodes; apart from the decisions' generator, so that the real
    /// episodes before the first update are those of the model-free learner.
    rng: ChaCha8Rng,
}

/// Stream of the model's generator (the decisions use stream 0 of the same seed).
const MODEL_STREAM: u64 = 1;

impl ModelBased {
    /// A fresh learner: [`Hireps::new`] plus the model's settings.
    pub fn new(
        config: HirepsConfig,
        model: ModelConfig,
        shape: ProblemShape,
        initial: &InitialPolicy,
        seed: u64,
    ) -> Result<Self> {
        model.validate(&shape)?;
        let learner = Hireps::new(config, shape, initial, seed)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(MODEL_STREAM);
        Ok(Self {
            hyperparameters: vec![
                Hyperparameters::initial(shape.state_dim + shape.omega_dim);
                shape.steps
            ],
            learner,
            model,
            data: VecDeque::new(),
            rng,
        })
    }

    /// The policies and the update.
    pub fn inner(&self) -> &Hireps {
        &self.learner
    }

    /// The model's settings.
    pub fn model_config(&self) -> &ModelConfig {
        &self.model
    }

    /// Samples (o, omega) for step `step` in `state` ([`Hireps::decide`]).
    pub fn decide(&mut self, step: usize, state: &[f64]) -> Result<Decision> {
        self.learner.decide(step, state)
    }

    /// Draws the exploration of the next real episode ahead ([`Hireps::draw_episode`]).
    pub fn draw_episode(&mut self) -> EpisodeDraws {
        self.learner.draw_episode()
    }

    /// [`ModelBased::decide`] from numbers drawn ahead ([`Hireps::decide_drawn`]).
    pub fn decide_drawn(
        &self,
        step: usize,
        state: &[f64],
        draws: &EpisodeDraws,
    ) -> Result<Decision> {
        self.learner.decide_drawn(step, state, draws)
    }

    /// Adds one real episode; after `episodes_per_iteration` of them the models are refitted,
    /// virtual episodes imagined and the policy updated from real and virtual episodes.
    pub fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>> {
        let due = self.learner.collect(episode.clone())?;
        self.data.push_back(episode);
        while self.data.len() > self.model.data_episodes {
            self.data.pop_front();
        }
        let Some(mut samples) = due else {
            return Ok(None);
        };
        let newest = self.learner.config().episodes_per_iteration;
        let (steps, data_episodes) = (self.learner.shape().steps, self.data.len());
        let without_model = |reason: String| ModelHealth {
            reason: Some(reason),
            ..ModelHealth::before_fit(steps, data_episodes)
        };
        let health = if data_episodes < MIN_MODEL_EPISODES {
            without_model(format!(
                "{data_episodes} real episodes, a model needs {MIN_MODEL_EPISODES}: no virtual \
                 episodes"
            ))
        } else {
            match self.imagine(newest) {
                Ok((virtual_episodes, health)) => {
                    samples.extend(virtual_episodes);
                    health
                }
                Err(e) => without_model(e.to_string()),
            }
        };
        let mut report = self.learner.update(&samples);
        report.model = Some(health);
        Ok(Some(report))
    }

    /// Checks a deserialised learner: the inner learner, the model's settings, the stored
    /// episodes and one set of hyperparameters per step, of the right sizes.
    pub(crate) fn check_loaded(&self) -> Result<()> {
        self.learner.check_loaded()?;
        let shape = *self.learner.shape();
        self.model.validate(&shape)?;
        crate::error::expect_len(
            "model hyperparameters (K)",
            shape.steps,
            self.hyperparameters.len(),
        )?;
        for h in &self.hyperparameters {
            h.check(shape.state_dim + shape.omega_dim)?;
        }
        for sample in &self.data {
            sample.validate(&shape, self.learner.config().options)?;
        }
        Ok(())
    }

    /// Fits the models and imagines the virtual episodes; `newest` real episodes are held out
    /// once to measure the model's prediction error.
    fn imagine(&mut self, newest: usize) -> Result<(Vec<EpisodeSample>, ModelHealth)> {
        let shape = *self.learner.shape();
        let data: Vec<&EpisodeSample> = self.data.iter().collect();
        let old = data.len().saturating_sub(newest);
        let mut health = ModelHealth::before_fit(shape.steps, data.len());
        // One model for all strikes when pooled (the same physics before every strike: the
        // arm at its rest pose, the control puck at home), else one per step.
        let groups: Vec<Vec<usize>> = if self.model.pool_steps {
            vec![(0..shape.steps).collect()]
        } else {
            (0..shape.steps).map(|k| vec![k]).collect()
        };
        let mut step_models = vec![None; shape.steps];
        for (g, steps) in groups.iter().enumerate() {
            let per = steps.len();
            let (inputs, targets) = transitions(&data, steps, shape);
            // Hyperparameters and the held-out check on the episodes before the newest batch,
            // when there are enough of them; the final model sees every episode.
            let tuning_end = per
                * if old >= MIN_MODEL_EPISODES {
                    old
                } else {
                    data.len()
                };
            let tuning_start = tuning_end.saturating_sub(self.model.hyperparameter_points);
            let hyper = GaussianProcess::optimise(
                &inputs
                    .columns(tuning_start, tuning_end - tuning_start)
                    .into_owned(),
                &targets
                    .columns(tuning_start, tuning_end - tuning_start)
                    .into_owned(),
                &self.hyperparameters[g],
                self.model.hyperparameter_iterations,
            )?;
            if old >= MIN_MODEL_EPISODES {
                let before = GaussianProcess::fit(
                    &inputs.columns(0, per * old).into_owned(),
                    &targets.columns(0, per * old).into_owned(),
                    &hyper,
                )?;
                for &k in steps {
                    let (new_inputs, new_targets) = transitions(&data[old..], &[k], shape);
                    let (state_rmse, reward_rmse, spread) =
                        heldout_errors(&before, &new_inputs, &new_targets, shape.state_dim)?;
                    health.heldout_state_rmse[k] = state_rmse;
                    health.heldout_reward_rmse[k] = reward_rmse;
                    health.predictive_std[k] = spread;
                }
            }
            let reward_range = targets
                .row(shape.state_dim)
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                    (lo.min(*r), hi.max(*r))
                });
            let model = std::rc::Rc::new((
                GaussianProcess::fit(&inputs, &targets, &hyper)?,
                reward_range,
            ));
            for &k in steps {
                step_models[k] = Some(std::rc::Rc::clone(&model));
            }
            self.hyperparameters[g] = hyper;
        }
        let models: Vec<std::rc::Rc<(GaussianProcess, (f64, f64))>> =
            step_models.into_iter().flatten().collect();
        let starts: Vec<Vec<f64>> = data.iter().map(|e| e.states[0].clone()).collect();
        let episodes = self.roll_out(&starts, &models, shape)?;
        let total = episodes.len();
        let kept: Vec<EpisodeSample> = episodes
            .into_iter()
            .filter_map(|(episode, trusted)| trusted.then_some(episode))
            .collect();
        health.virtual_episodes = kept.len();
        health.virtual_dropped = total - kept.len();
        health.virtual_mean_reward =
            kept.iter().map(EpisodeSample::total_reward).sum::<f64>() / kept.len().max(1) as f64;
        Ok((kept, health))
    }

    /// Imagines the virtual episodes with the current policies; each comes with whether it
    /// stayed inside the trust region at every step.
    fn roll_out(
        &mut self,
        starts: &[Vec<f64>],
        models: &[std::rc::Rc<(GaussianProcess, (f64, f64))>],
        shape: ProblemShape,
    ) -> Result<Vec<(EpisodeSample, bool)>> {
        let m = self.model.virtual_episodes;
        let policies: &[StepPolicy] = self.learner.policies();
        let mut episodes: Vec<(EpisodeSample, bool)> = (0..m)
            .map(|_| {
                let mut sample = EpisodeSample::with_capacity(shape.steps);
                sample
                    .states
                    .push(starts[self.rng.random_range(0..starts.len())].clone());
                (sample, true)
            })
            .collect();
        for (k, step_model) in models.iter().enumerate() {
            let (model, (reward_lo, reward_hi)) = step_model.as_ref();
            let mut query = DMatrix::zeros(shape.state_dim + shape.omega_dim, m);
            for (i, (episode, _)) in episodes.iter_mut().enumerate() {
                let state = &episode.states[k];
                let (option, omega) = policies[k].sample(state, &mut self.rng);
                query
                    .column_mut(i)
                    .rows_mut(0, shape.state_dim)
                    .copy_from_slice(state);
                query
                    .column_mut(i)
                    .rows_mut(shape.state_dim, shape.omega_dim)
                    .copy_from(&omega);
                episode.options.push(option);
                episode.omegas.push(omega.as_slice().to_vec());
            }
            let prediction = model.predict(&query)?;
            let (signal, noise) = (model.signal_variance(), model.noise_variance());
            for (i, (episode, trusted)) in episodes.iter_mut().enumerate() {
                let fraction = prediction.latent_fraction[i];
                *trusted &= fraction <= self.model.max_latent_fraction;
                let mut draw = |row: usize| {
                    let std = (fraction * signal[row] + noise[row]).sqrt();
                    let z: f64 = self.rng.sample(StandardNormal);
                    prediction.mean[(row, i)] + std * z
                };
                let next: Vec<f64> = (0..shape.state_dim)
                    .map(|r| episode.states[k][r] + draw(r))
                    .collect();
                let reward = draw(shape.state_dim).clamp(*reward_lo, *reward_hi);
                episode.states.push(next);
                episode.step_rewards.push(reward);
            }
        }
        for (episode, _) in &mut episodes {
            episode.final_reward = self
                .model
                .known_reward()
                .final_reward(&episode.states[shape.steps]);
        }
        Ok(episodes)
    }
}

/// The transitions of `steps` in `data`: inputs [s_k; omega_k] and targets
/// [s_{k+1} - s_k; R_k], one column per episode and step, episode after episode (so the last
/// columns are the newest).
fn transitions(
    data: &[&EpisodeSample],
    steps: &[usize],
    shape: ProblemShape,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (ds, dw) = (shape.state_dim, shape.omega_dim);
    let column = |c: usize| (data[c / steps.len()], steps[c % steps.len()]);
    let n = data.len() * steps.len();
    let inputs = DMatrix::from_fn(ds + dw, n, |r, c| {
        let (e, k) = column(c);
        if r < ds {
            e.states[k][r]
        } else {
            e.omegas[k][r - ds]
        }
    });
    let targets = DMatrix::from_fn(ds + 1, n, |r, c| {
        let (e, k) = column(c);
        if r < ds {
            e.states[k + 1][r] - e.states[k][r]
        } else {
            e.step_rewards[k]
        }
    });
    (inputs, targets)
}

/// RMS errors of the next state and of the reward at held-out points, and the mean predictive
/// standard deviation of the next state there.
fn heldout_errors(
    model: &GaussianProcess,
    inputs: &DMatrix<f64>,
    targets: &DMatrix<f64>,
    state_dim: usize,
) -> Result<(f64, f64, f64)> {
    let prediction = model.predict(inputs)?;
    let n = inputs.ncols() as f64;
    let (signal, noise) = (model.signal_variance(), model.noise_variance());
    let mut state_sq = 0.0;
    let mut reward_sq = 0.0;
    let mut spread = 0.0;
    for i in 0..inputs.ncols() {
        let mut variance = 0.0;
        for r in 0..state_dim {
            state_sq += (prediction.mean[(r, i)] - targets[(r, i)]).powi(2);
            variance += prediction.latent_fraction[i] * signal[r] + noise[r];
        }
        reward_sq += (prediction.mean[(state_dim, i)] - targets[(state_dim, i)]).powi(2);
        spread += variance.sqrt();
    }
    Ok(((state_sq / n).sqrt(), (reward_sq / n).sqrt(), spread / n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_reward_is_the_nearest_targets_weighted_squared_distance() {
        let target = NearestTargetReward {
            targets: vec![vec![-0.3, 0.0], vec![0.3, 0.0]],
            weights: vec![100.0, 1.0],
        };
        assert_eq!(target.final_reward(&[0.3, 0.0]), 0.0);
        assert!((target.final_reward(&[-0.2, 0.5]) - (-100.0 * 0.01 - 0.25)).abs() < 1e-12);
        let config = ModelConfig {
            target_reward: Some(target),
            ..ModelConfig::default()
        };
        assert_eq!(
            config.known_reward().final_reward(&[0.3, 0.0]),
            0.0,
            "instead of the zones"
        );
        let shape = ProblemShape {
            steps: 2,
            state_dim: 2,
            omega_dim: 6,
        };
        assert!(config.validate(&shape).is_ok());
        for bad in [
            NearestTargetReward {
                targets: vec![vec![0.3]],
                weights: vec![1.0, 1.0],
            },
            NearestTargetReward {
                targets: vec![],
                weights: vec![1.0],
            },
            NearestTargetReward {
                targets: vec![vec![0.3]],
                weights: vec![-1.0],
            },
            NearestTargetReward {
                targets: vec![vec![0.3, 0.0, 0.0]],
                weights: vec![1.0; 3],
            },
        ] {
            let config = ModelConfig {
                target_reward: Some(bad),
                ..ModelConfig::default()
            };
            let e = config.validate(&shape).unwrap_err();
            assert!(e.to_string().contains("model.target_reward"), "{e}");
        }
    }

    #[test]
    fn zone_reward_counts_bands_and_gives_nothing_outside() {
        let config = ModelConfig::default();
        let zones = config.known_reward();
        assert_eq!(zones.final_reward(&[1.0, 0.0]), 0.0);
        assert_eq!(zones.final_reward(&[1.4, 0.0]), 1.0);
        assert_eq!(zones.final_reward(&[0.0, 2.0]), 2.0);
        assert_eq!(zones.final_reward(&[2.2, 0.1]), 3.0);
        assert_eq!(zones.final_reward(&[2.6, 0.0]), 0.0);
        assert_eq!(zones.final_reward(&[5.0, 5.0]), 0.0);
    }
}
