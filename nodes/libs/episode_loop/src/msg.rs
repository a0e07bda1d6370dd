//! The protocol types' message conversions, in one place: `hockey_msgs/EpisodeResult` into the
//! [`EpisodeSample`] the learner learns from, and the learner's [`HealthReport`] into
//! `hockey_msgs/LearnerStatus` and back (so that a run over DDS writes the same `updates.csv` as
//! one in process).

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{EpisodeResult, LearnerStatus};
use hockey_msgs::std_msgs::Header;

use crate::{EpisodeSample, HealthReport};

/// The sample an episode result describes: its flat `states` and `omegas` cut into rows of
/// `state_dim` and `omega_dim` values. The caller checks the shape first (a zero dimension is
/// read as 1 so that this never panics).
pub fn episode_sample(result: &EpisodeResult) -> EpisodeSample {
    let rows = |values: &[f64], dim: u32| -> Vec<Vec<f64>> {
        values
            .chunks((dim as usize).max(1))
            .map(<[f64]>::to_vec)
            .collect()
    };
    // The message speaks the game, the learner the method (and serves the via-point task
    // too): a strike's reward is a step's R_k, the zone reward the final reward r(s_{K+1}).
    EpisodeSample {
        states: rows(&result.states, result.state_dim),
        options: result.options.iter().map(|&o| o as usize).collect(),
        omegas: rows(&result.omegas, result.omega_dim),
        step_rewards: result.strike_rewards.clone(),
        final_reward: result.zone_reward,
    }
}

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

    fn result() -> EpisodeResult {
        EpisodeResult {
            episode: 4,
            valid: true,
            state_dim: 2,
            omega_dim: 3,
            states: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            options: vec![0, 1],
            omegas: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            strike_rewards: vec![-0.5, 0.0],
            zone_reward: 2.0,
            ..EpisodeResult::default()
        }
    }

    #[test]
    fn an_episode_result_becomes_rows_of_its_dimensions() {
        let sample = episode_sample(&result());
        assert_eq!(sample.states, [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]);
        assert_eq!(sample.omegas, [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]);
        assert_eq!(sample.options, [0, 1]);
        assert_eq!(sample.step_rewards, [-0.5, 0.0]);
        assert_eq!(sample.final_reward, 2.0);
        let zero = EpisodeResult {
            state_dim: 0,
            ..result()
        };
        assert_eq!(
            episode_sample(&zero).states.len(),
            6,
            "no panic on a zero dimension"
        );
    }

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
