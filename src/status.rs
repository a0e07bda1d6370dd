//! The learner's health report as `hockey_msgs/LearnerStatus` carries it, back into the
//! [`HealthReport`] that `updates.csv` is written from, so that a run over DDS writes the same
//! files as one in process.

use hockey_msgs::msg::LearnerStatus;
use learner::HealthReport;

/// The report a status message describes (`reward_scale` does not travel: NaN).
pub fn health_report(status: &LearnerStatus) -> HealthReport {
    HealthReport {
        iteration: status.iteration as usize,
        samples: status.samples as usize,
        mean_reward: status.mean_reward,
        applied: status.applied,
        reason: (!status.message.is_empty()).then(|| status.message.clone()),
        kl: status.kl.clone(),
        entropy: status.entropy.clone(),
        kappa: status.kappa.clone(),
        feature_mismatch: status.feature_mismatch,
        effective_sample_size: status.effective_sample_size.clone(),
        dual_value: status.dual_value,
        solver_evaluations: status.solver_evaluations as usize,
        solver_converged: status.solver_ok,
        eta: status.eta.clone(),
        xi: status.xi.clone(),
        reward_scale: f64::NAN,
        exploration: status.exploration.clone(),
        // The model's health is not in LearnerStatus: the learner node logs it.
        model: None,
    }
}
