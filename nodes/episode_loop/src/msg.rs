//! The protocol types' message conversions: `hockey_msgs/EpisodeResult` into the
//! [`EpisodeSample`] the learner learns from.

use hockey_msgs::msg::EpisodeResult;

use crate::EpisodeSample;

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
    EpisodeSample {
        states: rows(&result.states, result.state_dim),
        options: result.options.iter().map(|&o| o as usize).collect(),
        omegas: rows(&result.omegas, result.omega_dim),
        step_rewards: result.strike_rewards.clone(),
        final_reward: result.zone_reward,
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
}
