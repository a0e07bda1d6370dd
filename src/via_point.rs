//! The via-point task of the paper (Sec. IV-B, Fig. 4 and 5): a 1-D second-order system whose
//! acceleration is the action, asked to pass several candidate via-points at four times.
//!
//! - State `s = (x, xdot)`; `x'' = u`. Start: `x ~ N(0, 0.25^2)`, `xdot ~ N(0, 0.1^2)`.
//! - Via-points (m): 0.25 s: {-0.6, +0.6}; 0.50 s: {-0.3, +0.3}; 0.75 s: {-0.6, +0.6};
//!   1.00 s: {-0.3, +0.3}, reached with zero velocity. Every time point has two solutions, so the
//!   task has 16 equally good via-point sequences.
//! - Reward of a time point: `-w_via * (distance to the closest via-point)^2`, and at 1.0 s also
//!   `-w_vel * xdot^2`; the acceleration penalty is `-w_acc * integral u^2 dt`.
//! - Time-indexed: two DMPs of 5 shape weights + goal (6 parameters each), the second starting at
//!   0.5 s from wherever the first ended. R_1 = via-points at 0.25 and 0.5 s and the acceleration
//!   penalty of [0, 0.5]; R_2 = the 0.75 s via-point and the penalty of [0.5, 1]; the final reward
//!   is the 1.0 s via-point with its velocity term.
//! - Episodic: one DMP of 10 shape weights + goal (11 parameters) over [0, 1]; R_1 is all of the
//!   above but the final reward.
//!
//! A shape weight is in units of goal offset: the forcing term is `alpha_z beta_z` times it.

use crate::Algorithm;
use dmp_executor::{Dmp, DmpConfig};
use episode_loop::{Task, TaskError, Transition};
use learner::{InitialPolicy, ModelConfig, NearestTargetReward, ProblemShape};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// The task's numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ViaPointConfig {
    /// (time s, candidate positions m) per time point, the last at the end of the movement.
    pub via_points: Vec<(f64, Vec<f64>)>,
    /// Weight of a squared via-point distance.
    pub w_via: f64,
    /// Weight of the squared final velocity.
    pub w_vel: f64,
    /// Weight of the integrated squared acceleration.
    pub w_acc: f64,
    /// Standard deviation of the initial position (m).
    pub start_position_std: f64,
    /// Standard deviation of the initial velocity (m/s).
    pub start_velocity_std: f64,
    /// Movement duration (s).
    pub duration: f64,
    /// Integration and reward sampling rate (Hz).
    pub rate_hz: f64,
    /// Shape weights of each time-indexed primitive (the episodic one has twice as many).
    pub shape_weights: usize,
}

impl Default for ViaPointConfig {
    fn default() -> Self {
        Self {
            via_points: vec![
                (0.25, vec![-0.6, 0.6]),
                (0.5, vec![-0.3, 0.3]),
                (0.75, vec![-0.6, 0.6]),
                (1.0, vec![-0.3, 0.3]),
            ],
            w_via: 100.0,
            w_vel: 1.0,
            w_acc: 1e-5,
            start_position_std: 0.25,
            start_velocity_std: 0.1,
            duration: 1.0,
            rate_hz: 500.0,
            shape_weights: 5,
        }
    }
}

impl ViaPointConfig {
    /// The model-based learner's settings for this task: one model per step (the two primitives
    /// run at different times towards different via-points), and the known final reward, the
    /// last via-point with its velocity term (`ViaPointTask`'s `Task::final_reward`).
    pub fn model_config(&self) -> ModelConfig {
        let (_, last) = self.via_points.last().cloned().unwrap_or_default();
        ModelConfig {
            pool_steps: false,
            target_reward: Some(NearestTargetReward {
                targets: last.into_iter().map(|x| vec![x, 0.0]).collect(),
                weights: vec![self.w_via, self.w_vel],
            }),
            ..ModelConfig::default()
        }
    }
}

/// The via-point system for one algorithm.
pub struct ViaPointTask {
    config: ViaPointConfig,
    algorithm: Algorithm,
    /// (x, xdot) now.
    state: [f64; 2],
    /// Time now (s).
    time: f64,
}

impl ViaPointTask {
    /// The task for `algorithm`.
    pub fn new(config: ViaPointConfig, algorithm: Algorithm) -> Self {
        Self {
            config,
            algorithm,
            state: [0.0; 2],
            time: 0.0,
        }
    }

    /// Primitives per episode.
    fn primitives(&self) -> usize {
        match self.algorithm {
            Algorithm::TimeIndexed | Algorithm::ModelBased => 2,
            Algorithm::Episodic => 1,
        }
    }

    /// Shape weights per primitive.
    fn basis(&self) -> usize {
        self.config.shape_weights * (3 - self.primitives())
    }

    /// Where learning starts: shape weights N(0, 1), goal N(0, 0.5^2), options spread by 1 std.
    pub fn initial_policy(&self) -> InitialPolicy {
        let mut std = vec![1.0; self.basis()];
        std.push(0.5);
        InitialPolicy {
            mean: vec![0.0; self.basis() + 1],
            std,
            option_spread: 1.0,
            covariance: None,
        }
    }

    /// -w_via d^2 to the closest candidate of via-point `v`.
    fn via_reward(&self, v: usize, x: f64) -> f64 {
        let d = self.config.via_points[v]
            .1
            .iter()
            .map(|c| (x - c).abs())
            .fold(f64::INFINITY, f64::min);
        -self.config.w_via * d * d
    }
}

impl Task for ViaPointTask {
    fn shape(&self) -> ProblemShape {
        ProblemShape {
            steps: self.primitives(),
            state_dim: 2,
            omega_dim: self.basis() + 1,
        }
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        let x: f64 = rng.sample(StandardNormal);
        let v: f64 = rng.sample(StandardNormal);
        self.state = [
            x * self.config.start_position_std,
            v * self.config.start_velocity_std,
        ];
        self.time = 0.0;
        Ok(self.state.to_vec())
    }

    fn step(&mut self, _k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
        let segment = self.config.duration / self.primitives() as f64;
        let dmp_config = DmpConfig {
            n_joints: 1,
            n_basis: self.basis(),
            duration: segment,
            rate_hz: self.config.rate_hz,
            ..DmpConfig::default()
        };
        let gain = dmp_config.alpha_z * dmp_config.beta_z;
        let (shape, goal) = omega.split_at(self.basis());
        let weights = shape.iter().map(|w| w * gain).collect();
        let dmp = Dmp::from_weights(dmp_config, weights).map_err(TaskError::world)?;
        let trajectory = dmp
            .rollout(&[self.state[0]], &[self.state[1]], goal, &[0.0])
            .map_err(TaskError::world)?;
        let dt = 1.0 / self.config.rate_hz;
        // Rectangle rule: every sample but the last owns one interval.
        let effort: f64 = trajectory
            .points()
            .take(trajectory.n_samples() - 1)
            .map(|p| p.accelerations[0].powi(2) * dt)
            .sum();
        let mut reward = -self.config.w_acc * effort;
        let (start, end) = (self.time, self.time + segment);
        let last = self.config.via_points.len() - 1;
        for v in 0..last {
            let t = self.config.via_points[v].0;
            if t > start + 1e-9 && t <= end + 1e-9 {
                let idx = ((t - start) * self.config.rate_hz).round() as usize;
                let x = trajectory
                    .point(idx.min(trajectory.n_samples() - 1))
                    .map_or(f64::NAN, |p| p.positions[0]);
                reward += self.via_reward(v, x);
            }
        }
        self.state = [
            trajectory.final_position()[0],
            trajectory.final_velocity()[0],
        ];
        self.time = end;
        Ok(Transition {
            reward,
            next_state: self.state.to_vec(),
        })
    }

    fn final_reward(&self, final_state: &[f64]) -> f64 {
        let last = self.config.via_points.len() - 1;
        self.via_reward(last, final_state[0]) - self.config.w_vel * final_state[1] * final_state[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model-based learner imagines final rewards with the task's own formula.
    #[test]
    fn the_models_final_reward_is_the_tasks() {
        let config = ViaPointConfig::default();
        let model = config.model_config();
        let task = ViaPointTask::new(config, Algorithm::ModelBased);
        for state in [[0.3, 0.0], [-0.25, 0.4], [0.02, -1.0], [1.5, 0.2]] {
            let (imagined, real) = (
                model.known_reward().final_reward(&state),
                task.final_reward(&state),
            );
            assert!(
                (imagined - real).abs() < 1e-12,
                "{state:?}: {imagined} vs {real}"
            );
        }
    }
}
