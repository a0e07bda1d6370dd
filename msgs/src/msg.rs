//! The project's own messages (ROS package `hockey_msgs`, `msg/` beside this crate). Their
//! definitions are the `.msg` files themselves, comments included, as `ros2 bag record` stores
//! them.

use serde::{Deserialize, Serialize};

use crate::geometry_msgs::Point;
use crate::std_msgs::Header;
use crate::validate::{finite, finite_point, length, names, outcome};
use crate::{Validate, ValidationError, ros_message};

/// `hockey_msgs/msg/PrimitiveParameters` (`msg/PrimitiveParameters.msg`): option `o` and
/// parameters `omega` of the motor primitive for strike `k`, from the learner to the DMP
/// executor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrimitiveParameters {
    /// `stamp`: when the learner decided; `frame_id` unused.
    pub header: Header,
    /// Episode counter, from 0.
    pub episode: u64,
    /// Decision step `k`: the 0-based strike index.
    pub step: u32,
    /// Option `o` chosen by the gating policy, 0-based.
    pub option: u32,
    /// `omega`: goal joint positions (rad), then goal joint velocities (rad/s), in
    /// `joint_names` order (2 * `joint_names.len()` values).
    pub omega: Vec<f64>,
    /// Joints `omega` refers to.
    pub joint_names: Vec<String>,
    /// Duration of the primitive (s).
    pub duration: f64,
}

/// `hockey_msgs/msg/DecisionRequest` (`msg/DecisionRequest.msg`): the episode manager asks the
/// learner for the primitive of step `k` in state `s_k`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecisionRequest {
    /// `stamp`: when the state was observed; `frame_id`: the frame of the state.
    pub header: Header,
    /// Episode counter, from 0.
    pub episode: u64,
    /// Decision step `k`: the 0-based strike index.
    pub step: u32,
    /// The state `s_k`.
    pub state: Vec<f64>,
    /// Valid episode results published before this request: the learner answers once it has
    /// recorded that many.
    pub episodes_recorded: u64,
}

/// `hockey_msgs/msg/StrikeResult` (`msg/StrikeResult.msg`): the outcome of one strike.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrikeResult {
    /// `stamp`: when the strike ended; `frame_id`: the frame of the positions.
    pub header: Header,
    /// Episode counter, from 0.
    pub episode: u64,
    /// Decision step `k`: the 0-based strike index.
    pub step: u32,
    /// Minimum control-to-target puck distance during the strike (m).
    pub min_distance: f64,
    /// Reward of the strike.
    pub reward: f64,
    /// Target puck at rest after the strike (m).
    pub target_final: Point,
    /// Control puck at rest after the strike (m).
    pub control_final: Point,
    /// False once the target puck has left the play area (it then scores no zone reward).
    pub target_in_play: bool,
    /// True if the strike ran as planned.
    pub valid: bool,
    /// Why the strike failed; empty exactly when `valid`.
    pub failure_reason: String,
}

/// `hockey_msgs/msg/EpisodeResult` (`msg/EpisodeResult.msg`): the outcome of one episode of K
/// strikes, what the learner learns from. Matrices are flattened row-major, one row per step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeResult {
    /// `stamp`: when the episode ended; `frame_id`: the frame of the positions.
    pub header: Header,
    /// Episode counter, from 0.
    pub episode: u64,
    /// Seed of the episode's random draws.
    pub seed: u64,
    /// Reward of each strike (K values).
    pub strike_rewards: Vec<f64>,
    /// Reward of the zone the target puck ended in (0, 1, 2 or 3).
    pub zone_reward: f64,
    /// Total: `zone_reward` plus the sum of `strike_rewards`.
    pub reward: f64,
    /// Target puck at the start of the episode (m).
    pub target_initial: Point,
    /// Target puck at the end of the episode (m).
    pub target_final: Point,
    /// Length of one state vector.
    pub state_dim: u32,
    /// `s_k` before each strike, then the final state: (K + 1) * `state_dim` values.
    pub states: Vec<f64>,
    /// Length of one `omega`.
    pub omega_dim: u32,
    /// `omega_k` of each strike: K * `omega_dim` values.
    pub omegas: Vec<f64>,
    /// Option `o_k` of each strike; its length is K.
    pub options: Vec<u32>,
    /// True if every strike ran as planned.
    pub valid: bool,
    /// Why the episode failed; empty exactly when `valid`.
    pub failure_reason: String,
}

/// `hockey_msgs/msg/LearnerStatus` (`msg/LearnerStatus.msg`): the learner's health after a
/// policy update. Per-step arrays hold one value per step `k`, then, where stated, one for the
/// final state distribution.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerStatus {
    /// `stamp`: when the update finished; `frame_id` unused.
    pub header: Header,
    /// Policy updates attempted so far, this one included.
    pub iteration: u64,
    /// Episodes received so far.
    pub episodes_seen: u64,
    /// Episodes used in this update.
    pub samples: u32,
    /// Mean total reward of those episodes.
    pub mean_reward: f64,
    /// True if the new policy was taken.
    pub applied: bool,
    /// Realised KL(p || q) (nats) per step, then of the final state distribution (K + 1).
    pub kl: Vec<f64>,
    /// Expected option responsibility entropy (nats) per step (K).
    pub entropy: Vec<f64>,
    /// Largest feature-matching residual, in standardised feature units.
    pub feature_mismatch: f64,
    /// Effective sample size per step, then of the final state distribution (K + 1).
    pub effective_sample_size: Vec<f64>,
    /// Dual function value at the solution.
    pub dual_value: f64,
    /// Dual function evaluations the solver used.
    pub solver_evaluations: u32,
    /// True if the solver reported convergence.
    pub solver_ok: bool,
    /// Why the update was not applied, or empty.
    pub message: String,
    /// The entropy bound in force per step (nats).
    pub kappa: Vec<f64>,
    /// Exploration left per step (1 at the start).
    pub exploration: Vec<f64>,
    /// eta per step, then of the final state distribution.
    pub eta: Vec<f64>,
    /// xi per step.
    pub xi: Vec<f64>,
}

/// `hockey_msgs/msg/ExecutorStatus` (`msg/ExecutorStatus.msg`): whether the DMP executor sent
/// the trajectory for one `PrimitiveParameters` as planned, clamped, or not at all.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecutorStatus {
    /// `stamp`: when the executor decided; `frame_id` unused.
    pub header: Header,
    /// Episode of the parameters this answers.
    pub episode: u64,
    /// Decision step `k` of the parameters this answers.
    pub step: u32,
    /// One of [`Self::STATUS_ACCEPTED`], [`Self::STATUS_CLAMPED`], [`Self::STATUS_REJECTED`].
    pub status: u8,
    /// Why the trajectory was clamped or rejected; empty when accepted.
    pub reason: String,
}

impl ExecutorStatus {
    /// The trajectory was sent as the DMP produced it.
    pub const STATUS_ACCEPTED: u8 = 0;
    /// The trajectory was clamped into the joint limits, then sent.
    pub const STATUS_CLAMPED: u8 = 1;
    /// Nothing was sent.
    pub const STATUS_REJECTED: u8 = 2;
}

impl Validate for PrimitiveParameters {
    /// Distinct, non-empty joint names; `omega` of 2 values per joint, finite; a finite
    /// duration > 0.
    fn validate(&self) -> Result<(), ValidationError> {
        names("joint_names", &self.joint_names)?;
        length("omega", 2 * self.joint_names.len(), self.omega.len())?;
        finite("omega", &self.omega)?;
        if self.duration.is_finite() && self.duration > 0.0 {
            Ok(())
        } else {
            Err(ValidationError::OutOfRange {
                field: "duration".into(),
                value: self.duration.to_string(),
                expected: "finite and > 0",
            })
        }
    }
}

impl Validate for DecisionRequest {
    /// A non-empty, finite state.
    fn validate(&self) -> Result<(), ValidationError> {
        if self.state.is_empty() {
            return Err(ValidationError::Empty {
                field: "state".into(),
            });
        }
        finite("state", &self.state)
    }
}

impl Validate for StrikeResult {
    /// Finite numbers, `min_distance` >= 0, failure reason empty exactly when valid.
    fn validate(&self) -> Result<(), ValidationError> {
        finite("min_distance, reward", &[self.min_distance, self.reward])?;
        if self.min_distance < 0.0 {
            return Err(ValidationError::OutOfRange {
                field: "min_distance".into(),
                value: self.min_distance.to_string(),
                expected: ">= 0",
            });
        }
        finite_point("target_final", &self.target_final)?;
        finite_point("control_final", &self.control_final)?;
        outcome(self.valid, &self.failure_reason)
    }
}

impl Validate for EpisodeResult {
    /// With K = `options.len()`: K strike rewards, (K + 1) * `state_dim` states, K * `omega_dim`
    /// omegas, all finite; failure reason empty exactly when valid.
    fn validate(&self) -> Result<(), ValidationError> {
        let steps = self.options.len();
        let state_dim = self.state_dim as usize;
        let omega_dim = self.omega_dim as usize;
        length("strike_rewards", steps, self.strike_rewards.len())?;
        length("states", (steps + 1) * state_dim, self.states.len())?;
        length("omegas", steps * omega_dim, self.omegas.len())?;
        finite("strike_rewards", &self.strike_rewards)?;
        finite("zone_reward, reward", &[self.zone_reward, self.reward])?;
        finite("states", &self.states)?;
        finite("omegas", &self.omegas)?;
        finite_point("target_initial", &self.target_initial)?;
        finite_point("target_final", &self.target_final)?;
        outcome(self.valid, &self.failure_reason)
    }
}

impl Validate for ExecutorStatus {
    /// A known status; a reason unless accepted.
    fn validate(&self) -> Result<(), ValidationError> {
        match self.status {
            Self::STATUS_ACCEPTED => Ok(()),
            Self::STATUS_CLAMPED | Self::STATUS_REJECTED if self.reason.is_empty() => {
                Err(ValidationError::Empty {
                    field: "reason".into(),
                })
            }
            Self::STATUS_CLAMPED | Self::STATUS_REJECTED => Ok(()),
            status => Err(ValidationError::OutOfRange {
                field: "status".into(),
                value: status.to_string(),
                expected: "STATUS_ACCEPTED, STATUS_CLAMPED or STATUS_REJECTED",
            }),
        }
    }
}

ros_message!(
    PrimitiveParameters,
    "hockey_msgs",
    "msg",
    "PrimitiveParameters",
    "RIHS01_369dc6a123edec0bf2a2b027c02db904483e5a4f31d6a8527d1cac2a94e191ec",
    include_str!("../msg/PrimitiveParameters.msg"),
    [Header]
);
ros_message!(
    DecisionRequest,
    "hockey_msgs",
    "msg",
    "DecisionRequest",
    "RIHS01_14e9cd2a608aace224aa31142be2894e39160206ebcfef20b61006563def92c2",
    include_str!("../msg/DecisionRequest.msg"),
    [Header]
);
ros_message!(
    StrikeResult,
    "hockey_msgs",
    "msg",
    "StrikeResult",
    "RIHS01_e308eb319598c1c7f4139fac81cd42c7f76e45353ab0e96a83b60f0baa393dc0",
    include_str!("../msg/StrikeResult.msg"),
    [Header, Point]
);
ros_message!(
    EpisodeResult,
    "hockey_msgs",
    "msg",
    "EpisodeResult",
    "RIHS01_b7a06fa20e0b3fd501c1a6b56a1afc5837950769333aadf8d54572180ddd449a",
    include_str!("../msg/EpisodeResult.msg"),
    [Header, Point]
);
ros_message!(
    LearnerStatus,
    "hockey_msgs",
    "msg",
    "LearnerStatus",
    "RIHS01_23822e4f87b4054f9347df3d5f84fdcafd94671b4d6c84a2224e227da6550cbf",
    include_str!("../msg/LearnerStatus.msg"),
    [Header]
);
ros_message!(
    ExecutorStatus,
    "hockey_msgs",
    "msg",
    "ExecutorStatus",
    "RIHS01_763e3394b82f6f1e529fe2654254c9dcd744c0a3621f76b2307f4f82f1eaef2e",
    include_str!("../msg/ExecutorStatus.msg"),
    [Header]
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RosMessage;

    #[test]
    fn status_constants_match_the_msg_file() {
        for (name, value) in [
            ("STATUS_ACCEPTED", ExecutorStatus::STATUS_ACCEPTED),
            ("STATUS_CLAMPED", ExecutorStatus::STATUS_CLAMPED),
            ("STATUS_REJECTED", ExecutorStatus::STATUS_REJECTED),
        ] {
            let line = format!("uint8 {name}={value}\n");
            assert!(ExecutorStatus::MSG_TEXT.contains(&line), "{line}");
        }
    }

    #[test]
    fn primitive_parameters_need_two_values_per_joint() {
        let mut parameters = PrimitiveParameters {
            joint_names: vec!["a".into(), "b".into()],
            omega: vec![0.0; 4],
            duration: 0.8,
            ..PrimitiveParameters::default()
        };
        assert_eq!(parameters.validate(), Ok(()));
        parameters.omega.push(1.0);
        assert!(matches!(
            parameters.validate(),
            Err(ValidationError::Length { .. })
        ));
        parameters.omega.truncate(4);
        parameters.omega[2] = f64::NAN;
        assert!(matches!(
            parameters.validate(),
            Err(ValidationError::NotFinite { .. })
        ));
        parameters.omega[2] = 0.0;
        parameters.duration = 0.0;
        assert!(matches!(
            parameters.validate(),
            Err(ValidationError::OutOfRange { .. })
        ));
    }

    #[test]
    fn episode_lengths_follow_the_number_of_options() {
        let mut episode = EpisodeResult {
            strike_rewards: vec![-0.1, -0.2],
            state_dim: 2,
            states: vec![0.0; 6],
            omega_dim: 3,
            omegas: vec![0.0; 6],
            options: vec![0, 1],
            valid: true,
            ..EpisodeResult::default()
        };
        assert_eq!(episode.validate(), Ok(()));
        episode.states.pop();
        assert!(matches!(
            episode.validate(),
            Err(ValidationError::Length { .. })
        ));
        episode.states.push(0.0);
        episode.valid = false;
        assert!(matches!(
            episode.validate(),
            Err(ValidationError::Outcome { .. })
        ));
    }

    #[test]
    fn executor_status_needs_a_reason_unless_accepted() {
        let mut status = ExecutorStatus::default();
        assert_eq!(status.validate(), Ok(()));
        status.status = ExecutorStatus::STATUS_REJECTED;
        assert!(matches!(
            status.validate(),
            Err(ValidationError::Empty { .. })
        ));
        status.reason = "joint a_3 beyond its position limit".into();
        assert_eq!(status.validate(), Ok(()));
        status.status = 3;
        assert!(matches!(
            status.validate(),
            Err(ValidationError::OutOfRange { .. })
        ));
    }

    #[test]
    fn strike_outcome_must_be_consistent() {
        let mut strike = StrikeResult {
            valid: true,
            ..StrikeResult::default()
        };
        assert_eq!(strike.validate(), Ok(()));
        strike.min_distance = -1.0;
        assert!(matches!(
            strike.validate(),
            Err(ValidationError::OutOfRange { .. })
        ));
    }
}
