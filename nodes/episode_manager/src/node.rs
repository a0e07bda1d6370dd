//! The episode manager's parameters: [`Config`] (`params/episode_manager.yaml`, compiled in as
//! [`DEFAULT_PARAMS`]), the wall-clock [`Timeouts`] and where the target starts. The logic
//! without DDS is in [`crate::link`] (the transport's seam), [`crate::referee`] (judging a
//! strike from tracked pucks), [`crate::remote`] (the remote task and policy) and
//! [`crate::journal`] (the progress and results files).

use robot_model::reward::RewardZones;
use serde::Deserialize;

use crate::referee::RefereeConfig;

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "episode_manager";
/// `params/episode_manager.yaml`, compiled in: the node's defaults, below every
/// `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/episode_manager.yaml");

/// The node's parameters (`params/episode_manager.yaml`; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Valid episodes to run; the node exits when they are done.
    pub episodes: u64,
    /// Seed of the run: episode e's world comes from `episode_rng(seed, e)`.
    pub seed: u64,
    /// Decision steps per episode (strikes).
    pub steps: usize,
    /// Dimension of the state (the target puck's x, y).
    pub state_dim: usize,
    /// Dimension of one primitive's parameters.
    pub omega_dim: usize,
    /// The reward zones.
    pub reward: RewardZones,
    /// Who judges the strikes.
    pub referee: RefereeConfig,
    /// Wall-clock waits.
    pub timeouts: Timeouts,
    /// How long to wait at start for the reset service and the learner (s).
    pub startup_timeout_s: f64,
    /// Where the target puck starts: `random` (the world draws it from the reset's seed) or
    /// `fixed` (always at `fixed_target_start_xy_m`: the paper's real-robot setting).
    #[serde(default)]
    pub target_start: TargetStartMode,
    /// The start of every episode with `target_start: fixed` (m, world frame).
    #[serde(default = "default_fixed_start")]
    pub fixed_target_start_xy_m: [f64; 2],
    /// Where the run's progress is kept (JSON, replaced atomically after every episode); a
    /// restarted manager continues from it, the episode it interrupted counted invalid.
    /// Empty: not kept.
    #[serde(default)]
    pub progress_file: String,
    /// Where every valid episode result is appended (JSON lines) before the progress moves on,
    /// so that a launcher that was down meanwhile can still have them. Empty: not kept.
    #[serde(default)]
    pub results_file: String,
}

/// Where each episode's target puck starts (the `target_start` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetStartMode {
    /// Drawn by the world from the reset's seed.
    #[default]
    Random,
    /// Always `fixed_target_start_xy_m`.
    Fixed,
}

fn default_fixed_start() -> [f64; 2] {
    [1.2, 0.0]
}

impl Config {
    /// Checks what the types do not: positive timeouts, valid zones, at least one episode.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.timeouts.validate()?;
        self.reward.validate().map_err(ConfigError::Reward)?;
        if self.episodes == 0 {
            return Err(ConfigError::NoEpisodes);
        }
        Ok(())
    }
}

/// A parameter value the episode manager cannot run with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A timeout that is not a finite positive number.
    #[error("{key} = {value}: expected a finite number > 0")]
    Timeout {
        /// The parameter.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// Reward zones that are no zones.
    #[error("parameter reward.edges_m: {0}")]
    Reward(robot_model::ModelError),
    /// Nothing to run.
    #[error("parameter 'episodes' must be at least 1")]
    NoEpisodes,
}

/// How long the manager waits for each answer (wall-clock seconds). A stalled `/clock`, a dead
/// node or a camera that stopped sending all end in one of these.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeouts {
    /// For the reset service's answer (on the real robot: the operator placing the puck).
    pub reset_s: f64,
    /// For the learner's primitive parameters.
    pub decision_s: f64,
    /// For the strike result after the primitive was sent (trajectory plus the pucks' slide).
    pub strike_s: f64,
    /// For a state observation stamped after the reset or the strike.
    pub state_s: f64,
}

impl Default for Timeouts {
    fn default() -> Self {
        Self {
            reset_s: 10.0,
            decision_s: 10.0,
            strike_s: 30.0,
            state_s: 5.0,
        }
    }
}

impl Timeouts {
    /// Checks that every timeout is finite and positive; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let keys = [
            ("timeouts.reset_s", self.reset_s),
            ("timeouts.decision_s", self.decision_s),
            ("timeouts.strike_s", self.strike_s),
            ("timeouts.state_s", self.state_s),
        ];
        match keys.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some(&(key, value)) => Err(ConfigError::Timeout { key, value }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::RefereeSource;

    #[test]
    fn timeouts_must_be_positive() {
        assert!(Timeouts::default().validate().is_ok());
        let bad = Timeouts {
            strike_s: 0.0,
            ..Timeouts::default()
        };
        let message = bad.validate().unwrap_err().to_string();
        assert!(message.contains("timeouts.strike_s"), "{message}");
    }

    /// The manager's parameters as the node reads them: the shipped file, then `-p` rules.
    fn manager_config(rules: &[&str]) -> Config {
        let defaults = ros_config::ParamFile::parse("params/episode_manager.yaml", DEFAULT_PARAMS)
            .expect("the shipped file parses");
        let argv = ["episode_manager", "--ros-args"]
            .into_iter()
            .chain(rules.iter().copied());
        let (args, _) = ros_config::RosArgs::parse(argv).expect("the rules parse");
        ros_config::NodeParams::resolve("/episode_manager", &[defaults], args.params())
            .deserialize()
            .expect("the parameters fit Config")
    }

    #[test]
    fn the_shipped_parameters_make_a_valid_configuration() {
        let config = manager_config(&[]);
        config.validate().expect("the shipped values are valid");
        assert_eq!(config.steps, 3);
        assert_eq!(
            config.reward,
            RewardZones {
                base_xy_m: [0.0, 0.0],
                edges_m: vec![1.4, 1.8, 2.2, 2.6],
            }
        );
        assert_eq!(config.target_start, TargetStartMode::Random);
        assert_eq!(config.referee.source, RefereeSource::Simulator);
    }

    #[test]
    fn an_unusable_configuration_is_named() {
        for (rules, named) in [
            (&["-p", "episodes:=0"][..], "'episodes'"),
            (&["-p", "timeouts.decision_s:=-1.0"], "timeouts.decision_s"),
            (&["-p", "reward.edges_m:=[2.0, 1.0]"], "reward.edges_m"),
        ] {
            let message = manager_config(rules).validate().unwrap_err().to_string();
            assert!(message.contains(named), "{rules:?}: {message}");
        }
        let fixed = manager_config(&["-p", "target_start:=fixed"]);
        assert_eq!(fixed.target_start, TargetStartMode::Fixed);
        assert_eq!(fixed.fixed_target_start_xy_m, [1.2, 0.0]);
    }
}
