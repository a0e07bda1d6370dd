//! Learner configuration (serde, unknown keys rejected).

use crate::error::{LearnerError, Result};
use serde::{Deserialize, Serialize};

/// What the entropy bound `kappa` means.
///
/// The paper (Daniel et al. 2013, Sec. IV) bounds the expected entropy of the responsibilities
/// `p~(o|s, omega)` under the new distribution by an absolute `kappa = 1.0` nats. The TU Darmstadt
/// reference toolbox instead bounds it by a factor of the current mean responsibility entropy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KappaMode {
    /// `E_p[-log p~(o|s,omega)] <= kappa` nats (the paper's meaning; the default).
    #[default]
    Absolute,
    /// `E_p[-log p~] <= kappa * E_q[-log p~]`: a factor of the entropy of the current samples.
    RelativeToCurrent,
}

/// How the episodes of earlier iterations enter an update (`reuse_iterations` > 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReuseWeighting {
    /// Every stored episode counts as if the current policy had drawn it, as in the reference
    /// implementations (the paper's setting; the default).
    #[default]
    Uniform,
    /// Each episode is weighted by the ratio of the current policy's density of its decisions
    /// to the density of the policy that drew them (the exact ratio of its path of states and
    /// decisions, since the transitions cancel), truncated at sqrt(N) times the mean ratio
    /// (Ionides 2008) and normalised: the KL bound is then taken against the current policy
    /// even when most samples came from older ones.
    Importance,
}

/// Hyper-parameters of (time-indexed) HiREPS.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HirepsConfig {
    /// KL bound epsilon per decision step (the paper: 0.5).
    pub epsilon: f64,
    /// Entropy bound on the responsibilities (the paper: 1.0); see [`KappaMode`].
    pub kappa: f64,
    /// How `kappa` is read.
    pub kappa_mode: KappaMode,
    /// Number of options o per decision step.
    pub options: usize,
    /// Episodes collected between two policy updates.
    pub episodes_per_iteration: usize,
    /// How many of the latest iterations' samples enter an update (1 = no reuse).
    pub reuse_iterations: usize,
    /// How the reused samples are weighted.
    pub reuse_weighting: ReuseWeighting,
    /// Ridge term of the weighted linear regressions, relative to the summed weight.
    pub ridge: f64,
    /// Eigenvalue floor of option covariances, as a fraction of the initial variance per dimension.
    pub covariance_floor: f64,
    /// Weight of the old covariance in an option's new one, `Sigma = lambda Sigma_old + (1 -
    /// lambda) Sigma_wML` (0 = plain weighted ML, the paper): the shrinkage toward the old
    /// covariance of Abdolmaleki et al. (Humanoids 2015, "Regularized covariance estimation for
    /// weighted maximum likelihood policy search methods"), which slows the collapse of
    /// exploration.
    pub covariance_shrinkage: f64,
    /// Total degree of the polynomial state features of the value functions V_k: 2 is the paper's
    /// squared features (all linear and squared terms and the cross products); higher degrees add
    /// every monomial up to it, for value functions with sharper edges (hockey's reward zones).
    pub feature_degree: usize,
    /// Whether option means depend linearly on the state (`omega = W [1; s]`) or are constant.
    pub state_dependent_options: bool,
    /// Give the final-state distribution mu_{K+1} its own KL bound and value function V_{K+1}
    /// (the paper's appendix). Off: the final reward r(s_{K+1}) is added to the last step's reward,
    /// i.e. V_{K+1} = r is known, which needs no feature matching of the final states.
    pub final_state_distribution: bool,
    /// Cumulative step-size adaptation of every option's exploration, as CMA-ES adapts its step
    /// size (Hansen and Ostermeier 2001): the option's mean shifts, in units of the exploration
    /// that found them, are summed along an evolution path; a path longer than random shifts
    /// would give (the updates keep moving the same way) widens the exploration, a shorter one
    /// narrows it. Off (the paper): weighted ML alone, which can only narrow it.
    pub step_size_adaptation: bool,
    /// MORE's entropy bound (Abdolmaleki, Lioutikov, Peters, Lau, Reis, Neumann, NIPS 2015): an
    /// update lowers an option's entropy by at most this many nats; a narrower weighted-ML fit
    /// is widened to it. `None` (the paper): no bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub entropy_loss_bound: Option<f64>,
    /// A learning signal inside flat rewards: the update learns from the final reward plus this
    /// bonus per unit of distance of the final state s_{K+1} from `final_distance_origin`
    /// (never added to the rewards reported or written). Hockey's zone reward is flat inside a
    /// zone, and its zones grow with the target puck's distance from the base, so the bonus
    /// tells strikes that stay in zone 2 which way zone 3 lies. 0 (the paper): none.
    pub final_distance_bonus: f64,
    /// The point the final distance is measured from, in state units (empty: the origin; not
    /// written when empty, since a ROS 2 parameter cannot be an empty list).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub final_distance_origin: Vec<f64>,
    /// Maximum dual solver iterations.
    pub max_solver_iterations: usize,
    /// A solution is accepted while every realised KL is below `epsilon * (1 + kl_tolerance)`.
    pub kl_tolerance: f64,
}

impl Default for HirepsConfig {
    fn default() -> Self {
        Self {
            epsilon: 0.5,
            kappa: 1.0,
            kappa_mode: KappaMode::Absolute,
            options: 4,
            episodes_per_iteration: 20,
            reuse_iterations: 3,
            reuse_weighting: ReuseWeighting::Uniform,
            ridge: 1e-6,
            covariance_floor: 1e-6,
            covariance_shrinkage: 0.0,
            feature_degree: 2,
            state_dependent_options: true,
            final_state_distribution: false,
            step_size_adaptation: false,
            entropy_loss_bound: None,
            final_distance_bonus: 0.0,
            final_distance_origin: Vec::new(),
            max_solver_iterations: 500,
            kl_tolerance: 0.1,
        }
    }
}

impl HirepsConfig {
    /// Checks every value's range; the error names the key.
    pub fn validate(&self) -> Result<()> {
        fn bad(field: &'static str, value: impl ToString, expected: &'static str) -> LearnerError {
            LearnerError::InvalidConfig {
                field,
                value: value.to_string(),
                expected,
            }
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return Err(bad("epsilon", self.epsilon, "a finite number > 0"));
        }
        if !(self.kappa.is_finite() && self.kappa > 0.0) {
            return Err(bad("kappa", self.kappa, "a finite number > 0"));
        }
        if self.options == 0 {
            return Err(bad("options", self.options, "at least 1"));
        }
        if self.episodes_per_iteration < 2 {
            return Err(bad(
                "episodes_per_iteration",
                self.episodes_per_iteration,
                "at least 2",
            ));
        }
        if self.reuse_iterations == 0 {
            return Err(bad("reuse_iterations", self.reuse_iterations, "at least 1"));
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(bad("ridge", self.ridge, "a finite number >= 0"));
        }
        if !(self.covariance_floor.is_finite() && self.covariance_floor > 0.0) {
            return Err(bad(
                "covariance_floor",
                self.covariance_floor,
                "a finite number > 0",
            ));
        }
        if !(0.0..1.0).contains(&self.covariance_shrinkage) {
            return Err(bad(
                "covariance_shrinkage",
                self.covariance_shrinkage,
                "a number in [0, 1)",
            ));
        }
        if self.feature_degree < 2 {
            return Err(bad("feature_degree", self.feature_degree, "at least 2"));
        }
        if let Some(bound) = self.entropy_loss_bound
            && !(bound.is_finite() && bound >= 0.0)
        {
            return Err(bad("entropy_loss_bound", bound, "a finite number >= 0"));
        }
        if !(self.final_distance_bonus.is_finite() && self.final_distance_bonus >= 0.0) {
            return Err(bad(
                "final_distance_bonus",
                self.final_distance_bonus,
                "a finite number >= 0",
            ));
        }
        if let Some(v) = self.final_distance_origin.iter().find(|v| !v.is_finite()) {
            return Err(bad("final_distance_origin", v, "finite numbers"));
        }
        if self.max_solver_iterations == 0 {
            return Err(bad(
                "max_solver_iterations",
                self.max_solver_iterations,
                "at least 1",
            ));
        }
        if !(self.kl_tolerance.is_finite() && self.kl_tolerance >= 0.0) {
            return Err(bad(
                "kl_tolerance",
                self.kl_tolerance,
                "a finite number >= 0",
            ));
        }
        Ok(())
    }
}
