//! What the learner reports after an update: its [`HealthReport`] (the model-based learner's
//! with its model's [`ModelHealth`]), as the loop logs it and `updates.csv` holds it.

use std::fmt;

use serde::{Deserialize, Serialize};

/// The learner's health after one update: the signals to watch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthReport {
    /// Updates applied so far (after this one).
    pub iteration: usize,
    /// Samples (episodes) in the update.
    pub samples: usize,
    /// Mean total reward of those samples: the learning curve as the update saw it.
    pub mean_reward: f64,
    /// Whether the new policy was taken; otherwise the old one is kept.
    pub applied: bool,
    /// Why the update was not applied, if it was not.
    pub reason: Option<String>,
    /// Realised KL(p || q) per step k = 1..K, then of the final-state distribution if bounded.
    pub kl: Vec<f64>,
    /// Expected responsibility entropy E_p[-log p~] per step (nats).
    pub entropy: Vec<f64>,
    /// The entropy bound in force per step (nats).
    pub kappa: Vec<f64>,
    /// Largest feature-matching residual, in standardised feature units.
    pub feature_mismatch: f64,
    /// Effective sample size 1 / sum w_i^2 per step, then of the final-state distribution.
    pub effective_sample_size: Vec<f64>,
    /// g at the solution (scaled rewards).
    pub dual_value: f64,
    /// Dual evaluations of the solver.
    pub solver_evaluations: usize,
    /// The solver's verdict.
    pub solver_converged: bool,
    /// eta per step, then of the final-state distribution (scaled rewards).
    pub eta: Vec<f64>,
    /// xi per step.
    pub xi: Vec<f64>,
    /// Rewards were divided by this before the solve.
    pub reward_scale: f64,
    /// Exploration left per step: the geometric mean over parameters of each option's standard
    /// deviation relative to the initial one, averaged over options by the gating prior (1 at
    /// the start; near 0 means the search has converged, prematurely if rewards are still low).
    pub exploration: Vec<f64>,
    /// The learned transition model's health, for the model-based learner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelHealth>,
}

/// The transition model's health after one update (`updates.csv`: the `model_*` columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelHealth {
    /// Per step: RMS error (state units, m for hockey) of the predicted s_{k+1} on the newest
    /// real batch, by the model fitted without that batch (NaN at the first update).
    pub heldout_state_rmse: Vec<f64>,
    /// Per step: RMS error of the predicted step reward R_k on the same batch.
    pub heldout_reward_rmse: Vec<f64>,
    /// Per step: mean predictive standard deviation of s_{k+1} there (latent and noise).
    pub predictive_std: Vec<f64>,
    /// Virtual episodes given to the update.
    pub virtual_episodes: usize,
    /// Virtual episodes dropped by the trust region.
    pub virtual_dropped: usize,
    /// Mean return of the kept virtual episodes.
    pub virtual_mean_reward: f64,
    /// Real transitions per step the models were fitted to.
    pub data_points: usize,
    /// Why no virtual episode was imagined, if none was.
    pub reason: Option<String>,
}

impl ModelHealth {
    /// Nothing measured yet (NaN errors for `steps` steps, no virtual episode) with
    /// `data_points` real episodes.
    pub fn before_fit(steps: usize, data_points: usize) -> Self {
        Self {
            heldout_state_rmse: vec![f64::NAN; steps],
            heldout_reward_rmse: vec![f64::NAN; steps],
            predictive_std: vec![f64::NAN; steps],
            virtual_episodes: 0,
            virtual_dropped: 0,
            virtual_mean_reward: f64::NAN,
            data_points,
            reason: None,
        }
    }
}

impl fmt::Display for HealthReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join("/")
        };
        write!(
            f,
            "iter {} n={} mean reward {:.3} {} kl={} H={} ess={} explore={} mismatch={:.1e} g={:.4} evals={}",
            self.iteration,
            self.samples,
            self.mean_reward,
            if self.applied {
                "applied"
            } else {
                "KEPT OLD POLICY"
            },
            list(&self.kl),
            list(&self.entropy),
            list(&self.effective_sample_size),
            list(&self.exploration),
            self.feature_mismatch,
            self.dual_value,
            self.solver_evaluations
        )?;
        if let Some(m) = &self.model {
            write!(
                f,
                " model: held-out rmse={} std={} virtual={}/{}",
                list(&m.heldout_state_rmse),
                list(&m.predictive_std),
                m.virtual_episodes,
                m.virtual_episodes + m.virtual_dropped
            )?;
        }
        if let Some(r) = &self.reason {
            write!(f, " ({r})")?;
        }
        Ok(())
    }
}
