//! The learner: sampling decisions, collecting episodes, and the time-indexed HiREPS update.

use crate::config::{HirepsConfig, KappaMode, ReuseWeighting};
use crate::dual::{self, DualProblem, MIN_RESPONSIBILITY};
use crate::error::{LearnerError, Result, expect_finite, expect_len};
use crate::features::{Standardiser, feature_matrix, normalise_rows};
use crate::gaussian::{
    Gaussian, effective_sample_size, floor_covariance, log_sum_exp, normalised,
    weighted_linear_regression, weighted_mean_covariance,
};
use crate::policy::{DecisionDraw, Gating, OptionPolicy, StepPolicy, linear_mean};
use crate::sample::{EpisodeSample, ProblemShape};
// The learner's modules take the decision and the report from here.
pub(crate) use episode_loop::{Decision, HealthReport};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// An option is refitted only when its weights have at least this effective sample size.
const MIN_OPTION_ESS: f64 = 2.0;
/// Eigenvalue floor of gating covariances in standardised state units.
const GATING_COVARIANCE_FLOOR: f64 = 1e-4;
/// Smallest gating prior p(o), so a starved option keeps a finite log-probability.
const MIN_GATING_PRIOR: f64 = 1e-10;

/// Where the search starts: options are drawn around `mean` ("n Gaussians with random mean").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InitialPolicy {
    /// Mean omega (e.g. a demonstration's parameters).
    pub mean: Vec<f64>,
    /// Per-dimension initial exploration standard deviations.
    pub std: Vec<f64>,
    /// Scale of the random offset of each option's mean, in units of `std` (0 = all at `mean`).
    pub option_spread: f64,
    /// The full initial covariance (row-major, `mean.len()` squared values) when the exploration
    /// is correlated across parameters, as task-space exploration is; `std` is then the square
    /// root of its diagonal. `None`: the diagonal of `std` squared.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<Vec<f64>>,
}

impl InitialPolicy {
    /// An initial policy with a full covariance; `std` is the square root of its diagonal.
    pub fn with_covariance(mean: Vec<f64>, covariance: &DMatrix<f64>, option_spread: f64) -> Self {
        Self {
            std: covariance.diagonal().iter().map(|v| v.sqrt()).collect(),
            mean,
            option_spread,
            covariance: Some(covariance.as_slice().to_vec()),
        }
    }

    /// The initial covariance, checked: the given one (square, finite, symmetric, its diagonal
    /// `std` squared) or the diagonal of `std` squared.
    pub fn covariance_matrix(&self) -> Result<DMatrix<f64>> {
        let d = self.std.len();
        let Some(values) = &self.covariance else {
            return Ok(DMatrix::from_diagonal(&DVector::from_iterator(
                d,
                self.std.iter().map(|s| s * s),
            )));
        };
        expect_len("initial covariance (d * d values)", d * d, values.len())?;
        expect_finite("initial covariance", values)?;
        let matrix = DMatrix::from_column_slice(d, d, values);
        let asymmetry = (&matrix - matrix.transpose()).abs().max();
        let matches_std = (0..d).all(|j| {
            let variance = self.std[j] * self.std[j];
            (matrix[(j, j)] - variance).abs() <= 1e-9 * variance.max(f64::MIN_POSITIVE)
        });
        if asymmetry > 1e-9 * matrix.abs().max() || !matches_std {
            return Err(LearnerError::InvalidConfig {
                field: "initial covariance",
                value: format!("asymmetry {asymmetry:.3e}, diagonal = std^2: {matches_std}"),
                expected: "a symmetric matrix whose diagonal is initial std squared",
            });
        }
        Ok(matrix)
    }

    /// The same policy repeated `times` times over concatenated parameters (block diagonal).
    pub fn repeated(&self, times: usize) -> Result<Self> {
        let block = self.covariance_matrix()?;
        let d = block.nrows();
        let mut covariance = DMatrix::zeros(d * times, d * times);
        for t in 0..times {
            covariance
                .view_mut((t * d, t * d), (d, d))
                .copy_from(&block);
        }
        Ok(Self {
            mean: self.mean.repeat(times),
            std: self.std.repeat(times),
            option_spread: self.option_spread,
            covariance: self
                .covariance
                .as_ref()
                .map(|_| covariance.as_slice().to_vec()),
        })
    }
}

/// One episode's exploration drawn ahead ([`Hireps::draw_episode`]): the random numbers of its
/// K decisions, in the order the episode's decisions would draw them, so that episodes of one
/// batch played at once take the decisions they would take played one after another.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeDraws {
    decisions: Vec<DecisionDraw>,
    /// The episodic learner's decision over all K primitives, made at step 0.
    pub(crate) episode_decision: Option<Decision>,
}

/// The report of an update that kept the old policy, and why.
fn rejected_report(
    iteration: usize,
    samples: &[EpisodeSample],
    reason: impl Into<String>,
) -> HealthReport {
    let mean_reward =
        samples.iter().map(EpisodeSample::total_reward).sum::<f64>() / samples.len() as f64;
    HealthReport {
        iteration,
        samples: samples.len(),
        mean_reward,
        applied: false,
        reason: Some(reason.into()),
        kl: vec![],
        entropy: vec![],
        kappa: vec![],
        feature_mismatch: f64::NAN,
        effective_sample_size: vec![],
        dual_value: f64::NAN,
        solver_evaluations: 0,
        solver_converged: false,
        eta: vec![],
        xi: vec![],
        reward_scale: f64::NAN,
        exploration: vec![],
        model: None,
    }
}

/// Time-indexed HiREPS: one gating and one set of option policies per decision step k = 1..K.
/// With K = 1 it is episodic HiREPS.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hireps {
    config: HirepsConfig,
    shape: ProblemShape,
    policies: Vec<StepPolicy>,
    /// Per-dimension exploration scale at the start: the unit of the covariance floor.
    omega_scale: DVector<f64>,
    /// The batches of the last `reuse_iterations` iterations, oldest first.
    window: VecDeque<Vec<EpisodeSample>>,
    /// Episodes of the iteration being collected.
    batch: Vec<EpisodeSample>,
    /// With `reuse_weighting: importance`: log pi_k(omega_k | s_k) of every episode of `window`
    /// and `batch` (same layout), per step, under the policy that drew it; else empty.
    #[serde(default, skip_serializing_if = "VecDeque::is_empty")]
    window_log_densities: VecDeque<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    batch_log_densities: Vec<Vec<f64>>,
    rng: ChaCha8Rng,
    iteration: usize,
    /// The previous update's dual solution: the next solve starts there.
    last_dual_solution: Option<Vec<f64>>,
    /// The evolution path of every option of every step, with `step_size_adaptation` (empty
    /// until its first update).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    evolution_paths: Vec<Vec<DVector<f64>>>,
}

impl Hireps {
    /// A fresh learner; every option of every step starts at `initial.mean` plus a random offset.
    pub fn new(
        config: HirepsConfig,
        shape: ProblemShape,
        initial: &InitialPolicy,
        seed: u64,
    ) -> Result<Self> {
        config.validate()?;
        shape.validate()?;
        check_distance_origin(&config, &shape)?;
        expect_len("initial mean", shape.omega_dim, initial.mean.len())?;
        expect_len("initial std", shape.omega_dim, initial.std.len())?;
        expect_finite("initial mean", &initial.mean)?;
        expect_finite("initial std", &initial.std)?;
        if let Some(v) = initial.std.iter().find(|v| **v <= 0.0) {
            return Err(LearnerError::InvalidConfig {
                field: "initial std",
                value: v.to_string(),
                expected: "every entry > 0",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let omega_scale = DVector::from_column_slice(&initial.std);
        let covariance = initial.covariance_matrix()?;
        let policies = (0..shape.steps)
            .map(|_| {
                let options = (0..config.options)
                    .map(|_| {
                        let mean = DVector::from_fn(shape.omega_dim, |j, _| {
                            let z: f64 = rng.sample(StandardNormal);
                            initial.mean[j] + initial.option_spread * initial.std[j] * z
                        });
                        OptionPolicy::constant(&mean, covariance.clone(), shape.state_dim)
                    })
                    .collect::<Result<Vec<_>>>()?;
                Ok(StepPolicy {
                    gating: Gating::uniform(config.options, shape.state_dim),
                    options,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            config,
            shape,
            policies,
            omega_scale,
            window: VecDeque::new(),
            batch: Vec::new(),
            window_log_densities: VecDeque::new(),
            batch_log_densities: Vec::new(),
            rng,
            iteration: 0,
            last_dual_solution: None,
            evolution_paths: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &HirepsConfig {
        &self.config
    }

    /// Checks a deserialised learner (from a checkpoint, possibly edited or corrupt): a valid
    /// configuration, and policies, exploration scale and stored episodes of its shape and
    /// option count, so that nothing a file says can make it index out of bounds later.
    pub(crate) fn check_loaded(&self) -> Result<()> {
        self.config.validate()?;
        self.shape.validate()?;
        check_distance_origin(&self.config, &self.shape)?;
        let ProblemShape {
            steps,
            state_dim,
            omega_dim,
        } = self.shape;
        expect_len("step policies (K)", steps, self.policies.len())?;
        for policy in &self.policies {
            policy.check_loaded(self.config.options, state_dim, omega_dim)?;
        }
        expect_len("exploration scale", omega_dim, self.omega_scale.len())?;
        crate::error::expect_finite("exploration scale", self.omega_scale.as_slice())?;
        for sample in self.window.iter().flatten().chain(&self.batch) {
            sample.validate(&self.shape, self.config.options)?;
        }
        if self.config.reuse_weighting == ReuseWeighting::Importance {
            let batches = self.window.iter().chain(std::iter::once(&self.batch));
            let densities = self
                .window_log_densities
                .iter()
                .chain(std::iter::once(&self.batch_log_densities));
            expect_len(
                "batches with sampling densities",
                self.window.len() + 1,
                self.window_log_densities.len() + 1,
            )?;
            for (batch, densities) in batches.zip(densities) {
                expect_len(
                    "episodes with sampling densities",
                    batch.len(),
                    densities.len(),
                )?;
                for episode in densities {
                    expect_len("sampling densities per episode (K)", steps, episode.len())?;
                    crate::error::expect_finite("sampling densities", episode)?;
                }
            }
        }
        if !self.evolution_paths.is_empty() {
            expect_len("evolution paths (K)", steps, self.evolution_paths.len())?;
            for paths in &self.evolution_paths {
                expect_len("evolution paths per step", self.config.options, paths.len())?;
                for path in paths {
                    expect_len("evolution path", omega_dim, path.len())?;
                    expect_finite("evolution path", path.as_slice())?;
                }
            }
        }
        Ok(())
    }

    /// The problem sizes.
    pub fn shape(&self) -> &ProblemShape {
        &self.shape
    }

    /// The current policy of every step.
    pub fn policies(&self) -> &[StepPolicy] {
        &self.policies
    }

    /// Updates applied so far.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// Samples (o, omega) for decision step `step` (0-based) in `state`: exploration.
    pub fn decide(&mut self, step: usize, state: &[f64]) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        let (option, omega) = self.policies[step].sample(state, &mut self.rng);
        Ok(Decision {
            option,
            omega: omega.as_slice().to_vec(),
        })
    }

    /// Draws the exploration of the next episode ahead, from the generator [`Hireps::decide`]
    /// draws from: its K decisions then need no `&mut self` ([`Hireps::decide_drawn`]).
    pub fn draw_episode(&mut self) -> EpisodeDraws {
        let omega_dim = self.shape.omega_dim;
        EpisodeDraws {
            decisions: (0..self.shape.steps)
                .map(|_| DecisionDraw::new(&mut self.rng, omega_dim))
                .collect(),
            episode_decision: None,
        }
    }

    /// The decision of step `step` in `state` that `draws` gives: [`Hireps::decide`]'s, had the
    /// episode drawn its numbers then.
    pub fn decide_drawn(
        &self,
        step: usize,
        state: &[f64],
        draws: &EpisodeDraws,
    ) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        let draw = draws.decisions.get(step).ok_or(LearnerError::OutOfOrder {
            what: "decision without its drawn numbers",
            step,
        })?;
        let (option, omega) = self.policies[step].sample_with(state, draw);
        Ok(Decision {
            option,
            omega: omega.as_slice().to_vec(),
        })
    }

    /// Episodes still to be recorded before the next update; the policy is fixed until then.
    pub fn episodes_until_update(&self) -> usize {
        self.config.episodes_per_iteration - self.batch.len()
    }

    /// The most likely option's mean parameters: the policy without exploration.
    pub fn greedy(&self, step: usize, state: &[f64]) -> Result<Decision> {
        self.shape.check_query(step, state)?;
        let (option, omega) = self.policies[step].greedy(state);
        Ok(Decision {
            option,
            omega: omega.as_slice().to_vec(),
        })
    }

    /// Adds one finished episode; after `episodes_per_iteration` of them the policy is updated
    /// from the reuse window and the health report returned. A malformed or non-finite episode is
    /// refused with an error and not stored.
    pub fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>> {
        let Some(samples) = self.collect(episode)? else {
            return Ok(None);
        };
        let sample_weights = self.importance_log_weights(&samples);
        Ok(Some(self.update_weighted(&samples, sample_weights)))
    }

    /// The samples with `final_distance_bonus` added to their final rewards; `None` without a
    /// bonus.
    fn with_distance_bonus(&self, samples: &[EpisodeSample]) -> Option<Vec<EpisodeSample>> {
        let bonus = self.config.final_distance_bonus;
        if bonus == 0.0 {
            return None;
        }
        let origin = &self.config.final_distance_origin;
        let shaped = samples.iter().map(|episode| {
            let final_state = &episode.states[self.shape.steps];
            let squared: f64 = final_state
                .iter()
                .enumerate()
                .map(|(j, v)| (v - origin.get(j).copied().unwrap_or(0.0)).powi(2))
                .sum();
            EpisodeSample {
                final_reward: episode.final_reward + bonus * squared.sqrt(),
                ..episode.clone()
            }
        });
        Some(shaped.collect())
    }

    /// log q(i) of the window's samples (in `collect`'s order) for the dual, with
    /// `reuse_weighting: importance` and episodes of older policies in the window; else `None`.
    /// Episode i's ratio is prod_k pi_k(omega_k|s_k) / pi_k^drew(omega_k|s_k), the ratio of its
    /// whole path (which weights every step's marginal correctly), clipped at 1 and normalised.
    fn importance_log_weights(&self, samples: &[EpisodeSample]) -> Option<Vec<f64>> {
        if self.config.reuse_weighting != ReuseWeighting::Importance || self.window.len() < 2 {
            return None;
        }
        let drew = self.window_log_densities.iter().flatten();
        let log_ratio: Vec<f64> = samples
            .iter()
            .zip(drew)
            .map(|(episode, drew)| {
                (0..self.shape.steps)
                    .map(|k| {
                        self.policies[k].log_density(&episode.states[k], &episode.omegas[k])
                            - drew[k]
                    })
                    .sum()
            })
            .collect();
        let truncated: Vec<f64> = log_ratio.iter().map(|r| r.min(0.0)).collect();
        let total = log_sum_exp(&truncated);
        Some(truncated.iter().map(|r| r - total).collect())
    }

    /// Adds one finished episode to the batch; once the batch is full, moves it into the reuse
    /// window and returns the window's samples, which the caller must update from (what
    /// [`Hireps::record`] does; the model-based learner adds its virtual episodes first).
    pub(crate) fn collect(&mut self, episode: EpisodeSample) -> Result<Option<Vec<EpisodeSample>>> {
        episode.validate(&self.shape, self.config.options)?;
        if self.config.reuse_weighting == ReuseWeighting::Importance {
            let densities = (0..self.shape.steps)
                .map(|k| self.policies[k].log_density(&episode.states[k], &episode.omegas[k]))
                .collect();
            self.batch_log_densities.push(densities);
        }
        self.batch.push(episode);
        if self.batch.len() < self.config.episodes_per_iteration {
            return Ok(None);
        }
        self.window.push_back(std::mem::take(&mut self.batch));
        if self.config.reuse_weighting == ReuseWeighting::Importance {
            self.window_log_densities
                .push_back(std::mem::take(&mut self.batch_log_densities));
        }
        while self.window.len() > self.config.reuse_iterations {
            self.window.pop_front();
            self.window_log_densities.pop_front();
        }
        Ok(Some(self.window.iter().flatten().cloned().collect()))
    }

    /// One HiREPS update from `samples`, each counted as drawn by the current policy. Failures
    /// (too few samples, equal rewards, a failed or non-finite solve, a violated KL bound) keep
    /// the old policy and say why in the report.
    pub fn update(&mut self, samples: &[EpisodeSample]) -> HealthReport {
        self.update_weighted(samples, None)
    }

    /// [`Hireps::update`] with the KL bounds taken against the sample distribution
    /// `sample_weights` (log q(i), see [`DualProblem::with_sample_weights`]).
    fn update_weighted(
        &mut self,
        samples: &[EpisodeSample],
        sample_weights: Option<Vec<f64>>,
    ) -> HealthReport {
        let n = samples.len();
        if n < 2 {
            return rejected_report(self.iteration, samples, "need at least 2 episodes");
        }
        if let Some(e) = samples
            .iter()
            .find_map(|s| s.validate(&self.shape, self.config.options).err())
        {
            return rejected_report(self.iteration, samples, format!("bad episode: {e}"));
        }
        let shaped = self.with_distance_bonus(samples);
        let learning = shaped.as_deref().unwrap_or(samples);
        let Some(reward_scale) = reward_scale(learning) else {
            return rejected_report(
                self.iteration,
                samples,
                "all rewards are equal: nothing to learn from",
            );
        };
        let k_max = self.shape.steps;
        let states: Vec<DMatrix<f64>> = (0..=k_max)
            .map(|k| columns(samples.iter().map(|e| e.states[k].as_slice())))
            .collect();
        let omegas: Vec<DMatrix<f64>> = (0..k_max)
            .map(|k| columns(samples.iter().map(|e| e.omegas[k].as_slice())))
            .collect();
        let standardisers: Vec<Standardiser> = states.iter().map(Standardiser::fit).collect();
        let blocks = if self.config.final_state_distribution {
            k_max + 1
        } else {
            k_max
        };
        let features = (0..blocks)
            .map(|k| {
                let gating = (k < k_max).then(|| &self.policies[k].gating);
                let mut phi = feature_matrix(
                    &states[k],
                    &standardisers[k],
                    gating,
                    self.config.feature_degree,
                );
                normalise_rows(&mut phi);
                phi
            })
            .collect();
        let log_responsibilities: Vec<DMatrix<f64>> = (0..k_max)
            .map(|k| {
                let mut m = DMatrix::zeros(self.config.options, n);
                for (i, e) in samples.iter().enumerate() {
                    let lp =
                        self.policies[k].log_posterior_responsibilities(&e.states[k], &e.omegas[k]);
                    for (o, v) in lp.iter().enumerate() {
                        m[(o, i)] = v.max(MIN_RESPONSIBILITY.ln());
                    }
                }
                m
            })
            .collect();
        let kappa = log_responsibilities
            .iter()
            .map(|lp| match self.config.kappa_mode {
                KappaMode::Absolute => self.config.kappa,
                KappaMode::RelativeToCurrent => {
                    let current: f64 = lp.iter().map(|l| -l.exp() * l).sum::<f64>() / n as f64;
                    (self.config.kappa * current).max(1e-6)
                }
            })
            .collect();
        let rewards = (0..k_max)
            .map(|k| {
                learning
                    .iter()
                    .map(|e| {
                        let folded = if k + 1 == k_max && blocks == k_max {
                            e.final_reward
                        } else {
                            0.0
                        };
                        (e.step_rewards[k] + folded) / reward_scale
                    })
                    .collect()
            })
            .collect();
        let final_rewards = (blocks > k_max).then(|| {
            learning
                .iter()
                .map(|e| e.final_reward / reward_scale)
                .collect()
        });
        let problem = DualProblem::new(
            k_max,
            self.config.options,
            features,
            rewards,
            final_rewards,
            log_responsibilities,
            self.config.epsilon,
            kappa,
        );
        let problem = match sample_weights {
            Some(weights) => problem.with_sample_weights(weights),
            None => problem,
        };
        let solution = dual::solve(
            &problem,
            self.config.max_solver_iterations,
            self.last_dual_solution.as_deref(),
        );
        let mut report = rejected_report(self.iteration, samples, "");
        report.reason = None;
        report.reward_scale = reward_scale;
        report.dual_value = solution.value;
        report.solver_evaluations = solution.evaluations;
        report.solver_converged = solution.converged;
        report.kappa = problem.kappa.clone();
        if !solution.value.is_finite() || solution.x.iter().any(|v| !v.is_finite()) {
            report.reason = Some(format!("dual solve failed: {}", solution.message));
            return report;
        }
        report.eta = (0..blocks).map(|k| problem.eta(&solution.x, k)).collect();
        report.xi = (0..k_max).map(|k| problem.xi(&solution.x, k)).collect();
        report.feature_mismatch = problem.feature_mismatch(&solution.x);
        let weights = problem.weights(&solution.x);
        report.kl = weights.kl.clone();
        report.entropy = weights.entropy.clone();
        report.effective_sample_size = weights
            .steps
            .iter()
            .map(|w| effective_sample_size(&w.column_iter().map(|c| c.sum()).collect::<Vec<_>>()))
            .chain(weights.terminal.as_deref().map(effective_sample_size))
            .collect();
        let kl_limit = self.config.epsilon * (1.0 + self.config.kl_tolerance);
        if let Some((k, kl)) = report.kl.iter().enumerate().find(|(_, kl)| **kl > kl_limit) {
            report.reason = Some(format!(
                "realised KL {kl:.3} of step {} exceeds the bound {kl_limit:.3} ({})",
                k + 1,
                solution.message
            ));
            return report;
        }
        if self.config.step_size_adaptation && self.evolution_paths.is_empty() {
            let zero = DVector::zeros(self.shape.omega_dim);
            self.evolution_paths = vec![vec![zero; self.config.options]; k_max];
        }
        let fitted: Result<Vec<FittedStep>, String> = (0..k_max)
            .map(|k| {
                self.fit_step(
                    k,
                    &states[k],
                    &omegas[k],
                    &weights.steps[k],
                    &standardisers[k],
                )
            })
            .collect();
        match fitted {
            Ok(fitted) => {
                let (policies, paths): (Vec<_>, Vec<_>) = fitted.into_iter().unzip();
                report.exploration = policies.iter().map(|p| self.exploration(p)).collect();
                self.policies = policies;
                if self.config.step_size_adaptation {
                    self.evolution_paths = paths;
                }
                self.last_dual_solution = Some(solution.x);
                self.iteration += 1;
                report.iteration = self.iteration;
                report.applied = true;
            }
            Err(reason) => report.reason = Some(reason),
        }
        report
    }

    /// The exploration left in one step's policy (see [`HealthReport::exploration`]).
    fn exploration(&self, policy: &StepPolicy) -> f64 {
        let prior = policy.gating.prior();
        let total: f64 = prior.iter().sum();
        policy
            .options
            .iter()
            .zip(&prior)
            .map(|(option, p)| {
                let d = self.omega_scale.len() as f64;
                let log_ratio: f64 = option
                    .covariance()
                    .diagonal()
                    .iter()
                    .zip(self.omega_scale.iter())
                    .map(|(v, s)| (v.sqrt() / s).ln())
                    .sum();
                p / total * (log_ratio / d).exp()
            })
            .sum()
    }

    /// Weighted maximum likelihood of step k's gating and options from the dual's weights, with
    /// the exploration adapted as configured; also the options' new evolution paths (empty
    /// without step-size adaptation).
    fn fit_step(
        &self,
        k: usize,
        states: &DMatrix<f64>,
        omegas: &DMatrix<f64>,
        weights: &DMatrix<f64>,
        standardiser: &Standardiser,
    ) -> Result<FittedStep, String> {
        let old = &self.policies[k];
        let n = states.ncols();
        let inputs = if self.config.state_dependent_options {
            DMatrix::from_fn(1 + self.shape.state_dim, n, |r, i| {
                if r == 0 {
                    1.0
                } else {
                    (states[(r - 1, i)] - standardiser.mean()[r - 1]) / standardiser.std()[r - 1]
                }
            })
        } else {
            DMatrix::from_element(1, n, 1.0)
        };
        let mut prior = Vec::with_capacity(self.config.options);
        let mut options = Vec::with_capacity(self.config.options);
        let mut components = Vec::with_capacity(self.config.options);
        let mut paths = Vec::new();
        for o in 0..self.config.options {
            let row: Vec<f64> = weights.row(o).iter().copied().collect();
            let mass: f64 = row.iter().sum();
            prior.push(mass.max(MIN_GATING_PRIOR));
            let old_path = self.evolution_paths.get(k).and_then(|p| p.get(o));
            let refit = normalised(&row).filter(|w| effective_sample_size(w) >= MIN_OPTION_ESS);
            let Some(w) = refit else {
                options.push(old.options[o].clone());
                components.push(old.gating_component(o).clone());
                paths.extend(old_path.cloned());
                continue;
            };
            let (coefficients, covariance) =
                weighted_linear_regression(&inputs, omegas, &w, self.config.ridge)
                    .ok_or_else(|| format!("step {} option {o}: singular regression", k + 1))?;
            let covariance =
                floor_covariance(&covariance, &self.omega_scale, self.config.covariance_floor);
            let lambda = self.config.covariance_shrinkage;
            let mut covariance = old.options[o].covariance() * lambda + covariance * (1.0 - lambda);
            let gain = raw_gain(&coefficients, standardiser, self.shape);
            let (mean, cov) = weighted_mean_covariance(states, &w);
            if let Some(path) = old_path {
                let (path, factor) =
                    step_size_path(path, &old.options[o], &gain, mean.as_slice(), &w).ok_or_else(
                        || format!("step {} option {o}: singular exploration", k + 1),
                    )?;
                covariance *= factor;
                paths.push(path);
            }
            if let Some(bound) = self.config.entropy_loss_bound {
                covariance = bound_entropy_loss(&old.options[o], covariance, bound)
                    .ok_or_else(|| format!("step {} option {o}: singular exploration", k + 1))?;
            }
            let option = OptionPolicy::new(gain, covariance)
                .map_err(|e| format!("step {} option {o}: {e}", k + 1))?;
            options.push(option);
            let cov = floor_covariance(&cov, standardiser.std(), GATING_COVARIANCE_FLOOR);
            components.push(
                Gaussian::new(mean, cov).map_err(|e| format!("step {} gating {o}: {e}", k + 1))?,
            );
        }
        Ok((
            StepPolicy {
                gating: Gating::new(&prior, components),
                options,
            },
            paths,
        ))
    }
}

/// One step of cumulative step-size adaptation (CMA-ES's CSA, with its default constants for
/// dimension d and the weights' effective sample size as mu_eff) for an option whose mean moves
/// from `old`'s to `gain`'s at the weighted mean state: the new evolution path and the factor
/// of the new covariance. `None` if the old covariance is singular.
fn step_size_path(
    path: &DVector<f64>,
    old: &OptionPolicy,
    gain: &DMatrix<f64>,
    state: &[f64],
    weights: &[f64],
) -> Option<(DVector<f64>, f64)> {
    let d = path.len() as f64;
    let mu = effective_sample_size(weights);
    let c = (mu + 2.0) / (d + mu + 5.0);
    let damping = 1.0 + 2.0 * (((mu - 1.0) / (d + 1.0)).sqrt() - 1.0).max(0.0) + c;
    let chi = d.sqrt() * (1.0 - 1.0 / (4.0 * d) + 1.0 / (21.0 * d * d));
    let shift = linear_mean(gain, state) - old.mean(state);
    // The shift in units of the exploration that sampled it: N(0, I / mu) for random weights.
    let whitened = old.whiten(&shift)?;
    let path = path * (1.0 - c) + whitened * (c * (2.0 - c) * mu).sqrt();
    let log_sigma = c / damping * (path.norm() / chi - 1.0);
    Some((path, (2.0 * log_sigma).exp()))
}

/// `covariance`, widened if needed so that its entropy is at most `bound` nats below `old`'s.
/// `None` if it is not positive definite.
fn bound_entropy_loss(
    old: &OptionPolicy,
    covariance: DMatrix<f64>,
    bound: f64,
) -> Option<DMatrix<f64>> {
    let zero = DVector::zeros(covariance.nrows());
    let loss = old.entropy() - Gaussian::new(zero, covariance.clone()).ok()?.entropy();
    if loss <= bound {
        return Some(covariance);
    }
    let d = covariance.nrows() as f64;
    Some(covariance * (2.0 * (loss - bound) / d).exp())
}

/// `final_distance_origin` is empty or a point of the state space.
fn check_distance_origin(config: &HirepsConfig, shape: &ProblemShape) -> Result<()> {
    let given = config.final_distance_origin.len();
    if given != 0 && given != shape.state_dim {
        return Err(LearnerError::InvalidConfig {
            field: "final_distance_origin",
            value: format!("{given} values"),
            expected: "none (the origin) or one per state dimension",
        });
    }
    Ok(())
}

/// One step's refitted policy and its options' evolution paths.
type FittedStep = (StepPolicy, Vec<DVector<f64>>);

/// Converts a regression on [1; standardised state] into the gain W of omega = W [1; s].
fn raw_gain(
    coefficients: &DMatrix<f64>,
    standardiser: &Standardiser,
    shape: ProblemShape,
) -> DMatrix<f64> {
    let mut gain = DMatrix::zeros(shape.omega_dim, 1 + shape.state_dim);
    let mut intercept = coefficients.column(0).into_owned();
    for j in 1..coefficients.ncols() {
        let (m, s) = (standardiser.mean()[j - 1], standardiser.std()[j - 1]);
        intercept.axpy(-m / s, &coefficients.column(j), 1.0);
        gain.set_column(j, &(coefficients.column(j) / s));
    }
    gain.set_column(0, &intercept);
    gain
}

/// Vectors as the columns of a matrix.
fn columns<'a>(vectors: impl Iterator<Item = &'a [f64]>) -> DMatrix<f64> {
    let cols: Vec<DVector<f64>> = vectors.map(DVector::from_column_slice).collect();
    DMatrix::from_columns(&cols)
}

/// The spread used to scale rewards: the standard deviation of the returns, or of any reward term
/// if the returns happen to be constant; `None` when every reward is the same.
fn reward_scale(samples: &[EpisodeSample]) -> Option<f64> {
    let std = |values: Vec<f64>| {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
    };
    let k = samples[0].step_rewards.len();
    let mut candidates = vec![std(samples
        .iter()
        .map(EpisodeSample::total_reward)
        .collect())];
    candidates.extend((0..k).map(|j| std(samples.iter().map(|e| e.step_rewards[j]).collect())));
    candidates.push(std(samples.iter().map(|e| e.final_reward).collect()));
    candidates.into_iter().find(|s| *s > 1e-12 && s.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHAPE: ProblemShape = ProblemShape {
        steps: 2,
        state_dim: 1,
        omega_dim: 2,
    };

    /// A learner that reuses 3 batches of 10 with importance weights, fed until its window holds
    /// 3 batches from 3 different policies (after 2 applied updates, before the third).
    fn learner_with_a_full_window() -> (Hireps, Vec<EpisodeSample>) {
        let config = HirepsConfig {
            options: 1,
            episodes_per_iteration: 10,
            reuse_iterations: 3,
            reuse_weighting: ReuseWeighting::Importance,
            ..HirepsConfig::default()
        };
        let initial = InitialPolicy {
            mean: vec![0.0; 2],
            std: vec![1.0; 2],
            option_spread: 0.0,
            covariance: None,
        };
        let mut learner = Hireps::new(config, SHAPE, &initial, 4).unwrap();
        let play = |learner: &mut Hireps| {
            let mut episode = EpisodeSample::with_capacity(2);
            episode.states = vec![vec![0.0]; 3];
            for k in 0..2 {
                let decision = learner.decide(k, &[0.0]).unwrap();
                episode
                    .step_rewards
                    .push(-(decision.omega[0] - 2.0).powi(2));
                episode.options.push(decision.option);
                episode.omegas.push(decision.omega);
            }
            episode
        };
        for _ in 0..20 {
            let episode = play(&mut learner);
            let report = learner.record(episode).unwrap();
            assert!(report.is_none_or(|r| r.applied));
        }
        assert_eq!(learner.iteration(), 2);
        for _ in 0..9 {
            let episode = play(&mut learner);
            assert!(learner.record(episode).unwrap().is_none());
        }
        let last = play(&mut learner);
        let samples = learner
            .collect(last)
            .unwrap()
            .expect("the third batch is full");
        (learner, samples)
    }

    #[test]
    fn importance_weights_keep_the_current_batch_whole_and_discount_older_episodes() {
        let (learner, samples) = learner_with_a_full_window();
        assert_eq!(samples.len(), 30);
        let log_weights = learner.importance_log_weights(&samples).unwrap();
        let weights: Vec<f64> = log_weights.iter().map(|l| l.exp()).collect();
        let total: f64 = weights.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "weights sum to {total}");
        // The current policy drew the last 10: ratio 1, the cap, so they weigh alike and most.
        let current = weights[20];
        for w in &weights[20..] {
            assert!((w - current).abs() < 1e-12 * current, "{w} vs {current}");
        }
        assert!(weights[..20].iter().all(|w| *w <= current * (1.0 + 1e-12)));
        let older: f64 = weights[..20].iter().sum();
        assert!(
            older < 20.0 * current * 0.9,
            "older episodes are discounted: {older} against {}",
            20.0 * current
        );
    }

    #[test]
    fn uniform_reuse_takes_no_weights_and_keeps_no_densities() {
        let (mut learner, samples) = learner_with_a_full_window();
        learner.config.reuse_weighting = ReuseWeighting::Uniform;
        assert!(learner.importance_log_weights(&samples).is_none());
        let paper = Hireps::new(
            HirepsConfig::default(),
            SHAPE,
            &InitialPolicy {
                mean: vec![0.0; 2],
                std: vec![1.0; 2],
                option_spread: 0.0,
                covariance: None,
            },
            0,
        )
        .unwrap();
        let text = serde_json::to_string(&paper).unwrap();
        assert!(!text.contains("log_densities"), "{text}");
    }

    #[test]
    fn a_checkpoint_that_lost_its_densities_is_refused() {
        let (learner, _) = learner_with_a_full_window();
        assert!(learner.check_loaded().is_ok());
        let mut broken = learner.clone();
        broken.window_log_densities.pop_front();
        let error = broken.check_loaded().unwrap_err().to_string();
        assert!(error.contains("sampling densities"), "{error}");
    }
}
