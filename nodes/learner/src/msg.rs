//! The learner's message conversions, in one place: `hockey_msgs/EpisodeResult` into the
//! [`EpisodeSample`](crate::EpisodeSample) it learns from (the episode loop's, re-exported), and
//! its [`HealthReport`] into `hockey_msgs/LearnerStatus` and back (so that a run over DDS writes
//! the same `updates.csv` as one in process).

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::LearnerStatus;
use hockey_msgs::std_msgs::Header;

pub use episode_loop::msg::episode_sample;

use crate::HealthReport;

/// The status message of update number `iteration`, made after `episodes_seen` episodes.
pub fn status_message(
    health: &HealthReport,
    iteration: u64,
    episodes_seen: u64,
    stamp: Time,
) -> LearnerStatus {
    LearnerStatus {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        iteration,
        episodes_seen,
        samples: u32::try_from(health.samples).unwrap_or(u32::MAX),
        mean_reward: health.mean_reward,
        applied: health.applied,
        kl: health.kl.clone(),
        entropy: health.entropy.clone(),
        feature_mismatch: health.feature_mismatch,
        effective_sample_size: health.effective_sample_size.clone(),
        dual_value: health.dual_value,
        solver_evaluations: u32::try_from(health.solver_evaluations).unwrap_or(u32::MAX),
        solver_ok: health.solver_converged,
        message: health.reason.clone().unwrap_or_default(),
        kappa: health.kappa.clone(),
        exploration: health.exploration.clone(),
        eta: health.eta.clone(),
        xi: health.xi.clone(),
    }
}

/// The report a status message describes (`reward_scale` does not travel: NaN; the model's
/// health is not in `LearnerStatus`: the learner node logs it).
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
        model: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_health_report_survives_the_status_message() {
        let health = HealthReport {
            iteration: 3,
            samples: 100,
            mean_reward: -0.25,
            applied: false,
            reason: Some("the dual did not converge".into()),
            kl: vec![0.4, 0.5],
            entropy: vec![1.0, 1.1],
            kappa: vec![0.9, 0.8],
            feature_mismatch: 0.01,
            effective_sample_size: vec![30.0, 31.0],
            dual_value: 1.5,
            solver_evaluations: 42,
            solver_converged: false,
            eta: vec![2.0, 3.0],
            xi: vec![0.1, 0.2],
            reward_scale: f64::NAN,
            exploration: vec![0.3, 0.2],
            model: None,
        };
        let status = status_message(&health, 3, 150, Time::default());
        assert_eq!((status.iteration, status.episodes_seen), (3, 150));
        let back = health_report(&status);
        assert_eq!(
            format!("{back:?}"),
            format!("{health:?}"),
            "every field but the NaN scale travels"
        );
    }
}
