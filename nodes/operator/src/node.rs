//! The operator's logic without DDS: its parameters ([`Config`]) and [`Operator`], which takes
//! a reset request and says what to do with it ([`Answer`]): answer a repeat at once, or ask
//! the person to put the target puck at the start the request names (drawn from its seed, as
//! the simulator would), then answer with that position. Times are the caller's.

use std::time::{Duration, Instant};

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::Point;
use hockey_msgs::srv::{ResetPuckRequest, ResetPuckResponse};
use serde::Deserialize;
use simulator::SimulatorConfig;
use simulator::config::SceneConfig;

/// The node's name, as written in code and its binary's.
pub const NODE_NAME: &str = "operator";

/// `params/operator.yaml`, compiled in: the node's defaults.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/operator.yaml");

/// The node's parameters (`params/operator.yaml`; all optional, unknown keys rejected).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// A simulator parameter file for the start distribution; empty: the embedded one.
    pub world_params_file: String,
    /// A repeat of the last request this soon after its answer is answered alike, s.
    pub repeat_window_s: f64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            world_params_file: String::new(),
            repeat_window_s: 1.0,
        }
    }
}

/// What the node cannot start with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The simulator's parameters do not load.
    #[error("world_params_file: {0}")]
    World(#[from] simulator::SimError),
    /// A parameter out of range.
    #[error("{0}")]
    Value(&'static str),
}

/// What to do with a reset request.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// A repeat of the request just answered (the manager asks again while it waits): this
    /// response, at once.
    Repeat(ResetPuckResponse),
    /// Ask the person to put the target puck at `xy` (m, world frame) and press Enter, then
    /// answer with [`Operator::placed`].
    Place {
        /// The episode the request is for.
        episode: u64,
        /// Where the target puck goes.
        xy: [f64; 2],
    },
    /// A request that names no usable position: this failure, at once.
    Refuse(ResetPuckResponse),
}

/// The reset service's decisions.
#[derive(Debug, Clone)]
pub struct Operator {
    scene: SceneConfig,
    repeat_window: Duration,
    last: Option<(ResetPuckRequest, ResetPuckResponse, Instant)>,
}

impl Operator {
    /// The operator of `config`, with the start distribution of its world.
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        let world = SimulatorConfig::from_world_params_file(&config.world_params_file)?;
        let repeat_window = Duration::try_from_secs_f64(config.repeat_window_s)
            .map_err(|_| ConfigError::Value("repeat_window_s must be finite and >= 0"))?;
        Ok(Self {
            scene: world.scene,
            repeat_window,
            last: None,
        })
    }

    /// What to do with `request`, received at `now`.
    pub fn on_request(&self, request: &ResetPuckRequest, now: Instant) -> Answer {
        let repeat = self.last.as_ref().filter(|(last, _, answered)| {
            last == request && now.saturating_duration_since(*answered) < self.repeat_window
        });
        if let Some((_, response, _)) = repeat {
            return Answer::Repeat(response.clone());
        }
        let xy = if request.sample {
            self.scene.target_start_from_seed(request.seed)
        } else {
            [request.x, request.y]
        };
        if !xy.iter().all(|v| v.is_finite()) {
            return Answer::Refuse(ResetPuckResponse {
                success: false,
                message: format!("refused: a target position of {xy:?} m is not finite"),
                ..ResetPuckResponse::default()
            });
        }
        Answer::Place {
            episode: request.episode,
            xy,
        }
    }

    /// The answer to `request` once the puck is at `xy` (Enter pressed at `now`, `stamp` on
    /// the node's clock); a repeat of `request` within the window gets the same.
    pub fn placed(
        &mut self,
        request: ResetPuckRequest,
        xy: [f64; 2],
        stamp: Time,
        now: Instant,
    ) -> ResetPuckResponse {
        let response = ResetPuckResponse {
            success: true,
            message: String::new(),
            position: Point {
                x: xy[0],
                y: xy[1],
                z: 0.0,
            },
            stamp,
        };
        self.last = Some((request, response.clone(), now));
        response
    }
}

/// What the person is asked to do for `episode`.
pub fn prompt(episode: u64, xy: [f64; 2]) -> String {
    format!(
        "episode {episode}: put the target puck at x = {:.3} m, y = {:.3} m (robot base frame), \
         the control puck at its home, then press Enter",
        xy[0], xy[1]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn operator() -> Operator {
        Operator::new(&Config::default()).unwrap()
    }

    fn sampled(seed: u64, episode: u64) -> ResetPuckRequest {
        ResetPuckRequest {
            sample: true,
            seed,
            episode,
            ..ResetPuckRequest::default()
        }
    }

    #[test]
    fn a_sampled_request_asks_for_the_start_its_seed_draws() {
        let world = SimulatorConfig::from_ros_yaml(simulator::assets::SIMULATOR_PARAMS).unwrap();
        let expected = world.scene.target_start_from_seed(42);
        let answer = operator().on_request(&sampled(42, 3), Instant::now());
        assert_eq!(
            answer,
            Answer::Place {
                episode: 3,
                xy: expected
            }
        );
        let other = operator().on_request(&sampled(43, 3), Instant::now());
        assert_ne!(other, answer, "another seed, another start");
    }

    #[test]
    fn a_given_position_is_asked_for_as_it_is_and_a_bad_one_refused() {
        let request = ResetPuckRequest {
            x: 1.25,
            y: -0.1,
            episode: 1,
            ..ResetPuckRequest::default()
        };
        assert_eq!(
            operator().on_request(&request, Instant::now()),
            Answer::Place {
                episode: 1,
                xy: [1.25, -0.1]
            }
        );
        let nan = ResetPuckRequest {
            x: f64::NAN,
            ..request
        };
        match operator().on_request(&nan, Instant::now()) {
            Answer::Refuse(response) => {
                assert!(!response.success);
                assert!(response.message.contains("not finite"), "{response:?}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_repeat_within_the_window_is_answered_alike_and_a_later_one_asked_again() {
        let mut operator = operator();
        let request = sampled(7, 2);
        let start = Instant::now();
        let Answer::Place { xy, .. } = operator.on_request(&request, start) else {
            panic!("the first request asks");
        };
        let stamp = Time { sec: 5, nanosec: 0 };
        let response = operator.placed(request, xy, stamp, start);
        assert!(response.success);
        assert_eq!((response.position.x, response.position.y), (xy[0], xy[1]));
        let soon = start + Duration::from_millis(500);
        assert_eq!(
            operator.on_request(&request, soon),
            Answer::Repeat(response.clone())
        );
        assert!(
            matches!(
                operator.on_request(&sampled(8, 3), soon),
                Answer::Place { .. }
            ),
            "another request is asked for"
        );
        let later = start + Duration::from_secs(2);
        assert!(
            matches!(operator.on_request(&request, later), Answer::Place { .. }),
            "the puck may have moved since"
        );
    }

    #[test]
    fn the_prompt_names_the_episode_and_the_position() {
        assert_eq!(
            prompt(4, [1.2, -0.05]),
            "episode 4: put the target puck at x = 1.200 m, y = -0.050 m (robot base frame), \
             the control puck at its home, then press Enter"
        );
    }

    #[test]
    fn a_bad_window_or_world_is_named() {
        let negative = Config {
            repeat_window_s: -1.0,
            ..Config::default()
        };
        let error = Operator::new(&negative).unwrap_err().to_string();
        assert!(error.contains("repeat_window_s"), "{error}");
        let missing = Config {
            world_params_file: "/nonexistent/simulator.yaml".into(),
            ..Config::default()
        };
        let error = Operator::new(&missing).unwrap_err().to_string();
        assert!(error.contains("world_params_file"), "{error}");
    }

    #[test]
    fn the_parameter_file_is_the_defaults() {
        let file = ros_config::ParamFile::parse("params/operator.yaml", DEFAULT_PARAMS).unwrap();
        let params = ros_config::NodeParams::resolve(&format!("/{NODE_NAME}"), &[file], &[]);
        let config: Config = params.deserialize().unwrap();
        assert_eq!(config, Config::default());
    }
}
