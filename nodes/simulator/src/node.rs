//! The `simulator` ROS 2 node's logic without DDS: its parameters ([`Config`]) and
//! [`SimulatorNode`], which answers `ResetPuck` requests and runs `ArmTrajectory` messages as
//! strikes, returning every message to publish, in order ([`Publication`]). The DDS runner
//! (`ros` module, feature `ros`) only moves messages between topics and this type.
//!
//! Simulation time is kept in whole nanoseconds, starts at 0 and only advances by a reset
//! (`reset_duration_s`) or a strike (its simulated duration). The node is the `/clock` source;
//! it runs as fast as the CPU allows.
//!
//! What one strike publishes, in this order:
//! 1. while it runs, by simulation time (at equal times in this order): `/clock` every
//!    `clock_period_s`, `/joint_states` at `joint_state_rate_hz` (the commanded positions and
//!    velocities of the trajectory at that time), both pucks at the puck path's samples;
//! 2. at its end: `/clock`, `/joint_states` (the rest pose, at rest), both pucks at rest, with
//!    `publish_depth` one depth frame (camera_info first), then `~/strike_result`, all stamped
//!    with the end time and the result labelled with the episode of the last reset and the
//!    number of strikes since it.
//!
//! A trajectory that cannot run publishes only a `~/strike_result` with `valid: false`, stamped
//! now; it still counts as a strike (the manager waits for the result of its step).

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::StrikeResult;
use hockey_msgs::rosgraph_msgs::Clock;
use hockey_msgs::sensor_msgs::{CameraInfo, Image, JointState};
use hockey_msgs::srv::{ResetPuckRequest, ResetPuckResponse};
use hockey_msgs::trajectory_msgs::JointTrajectory;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::ModelError;
use robot_model::kinematics::{DEFAULT_STICK_LINK, JOINT_COUNT, RobotModel};
use robot_model::reward::RewardZones;
use robot_model::trajectory::ArmTrajectory;
use serde::Deserialize;

use crate::camera::{CameraScene, DepthCamera};
use crate::config::{
    ContactConfig, PhysicsConfig, PuckConfig, SceneConfig, SimulatorConfig, StrikeConfig,
};
use crate::error::SimError;
use crate::msg::{
    PucksAtRest, StrikeLabel, camera_info_msg, depth_image_msg, failed_strike_msg, joint_state,
    puck_point, puck_stamped, stamp, strike_result_msg, trajectory_from_msg,
};
use crate::world::{HockeyWorld, SimulatedStrike};

pub use crate::config::NODE_NAME;
/// `params/simulator.yaml`, compiled in: the node's defaults, below every `--params-file`
/// (the same text as [`crate::assets::SIMULATOR_PARAMS`], which the world's users read).
pub const DEFAULT_PARAMS: &str = crate::assets::SIMULATOR_PARAMS;

/// The arm driver topic (subscribed): `trajectory_msgs/JointTrajectory`, reliable(10).
pub const ARM_TOPIC: &str = "/joint_trajectory_controller/joint_trajectory";
/// Simulation time (published): `rosgraph_msgs/Clock`.
pub const CLOCK_TOPIC: &str = "/clock";
/// History of the pucks' reliable writers (and of a reader that must draw every sample, as
/// `game_markers`): a strike's burst is 70-120 samples a puck, and a reader that falls behind
/// on a loaded machine is repaired only from what the writer still holds. With the last 10 held,
/// the next episode's samples pushed a strike's end out before it was repaired.
pub const PUCK_HISTORY_DEPTH: usize = 1000;
/// The arm's joint states (published): `sensor_msgs/JointState`.
pub const JOINT_STATES_TOPIC: &str = "/joint_states";
/// Ground truth of the target puck (published): `geometry_msgs/PointStamped`.
pub const TARGET_TOPIC: &str = "~/target_puck";
/// Ground truth of the control puck (published): `geometry_msgs/PointStamped`.
pub const CONTROL_TOPIC: &str = "~/control_puck";
/// Strike outcomes (published): `hockey_msgs/StrikeResult`.
pub const STRIKE_RESULT_TOPIC: &str = "~/strike_result";
/// Depth frames, with `publish_depth` (published): `sensor_msgs/Image` 16UC1.
pub const IMAGE_TOPIC: &str = "depth/image_raw";
/// The depth camera's calibration, with `publish_depth` (published): `sensor_msgs/CameraInfo`.
pub const CAMERA_INFO_TOPIC: &str = "depth/camera_info";
/// The reset service (served): `hockey_msgs/srv/ResetPuck`.
pub const RESET_SERVICE: &str = "~/reset_puck";

/// The node's parameters: the [`SimulatorConfig`] keys of `params/simulator.yaml` (all
/// required) plus the node's own keys (optional, defaults below).
///
/// The DDS runner deserialises it from the node's effective parameters, as every node of the
/// set does (`RosNode::config`): the embedded `params/simulator.yaml` ([`DEFAULT_PARAMS`]),
/// then each `--params-file`, then the `-p` rules. So an
/// override of a physical key (`-p puck.mass_kg:=0.2`) reaches the world that
/// [`SimulatorNode::new`] builds from [`Config::simulator_config`].
///
/// ```yaml
/// simulator:
///   ros__parameters:
///     # ... physics, puck, contacts, scene, strike, reward as in params/simulator.yaml ...
///     publish_depth: false          # one depth frame after each reset and strike
///     joint_state_rate_hz: 50.0     # /joint_states during a strike, per simulated second
///     clock_period_s: 0.01          # /clock during a strike, simulated seconds
///     reset_duration_s: 1.0         # simulated time a reset takes
///     idle_publish_period_s: 0.1    # wall-clock period of the resting state while idle
///     robot_description_file: ""    # a URDF path; empty: the embedded urdf/lwr4plus_hockey.urdf
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// See [`SimulatorConfig::physics`].
    pub physics: PhysicsConfig,
    /// See [`SimulatorConfig::puck`].
    pub puck: PuckConfig,
    /// See [`SimulatorConfig::contacts`].
    pub contacts: ContactConfig,
    /// See [`SimulatorConfig::scene`].
    pub scene: SceneConfig,
    /// See [`SimulatorConfig::strike`].
    pub strike: StrikeConfig,
    /// See [`SimulatorConfig::reward`].
    pub reward: RewardZones,
    /// Whether to publish a rendered Kinect depth frame and its camera_info after every reset
    /// and strike (for the `puck_tracker` path; a full frame costs about 18 ms in release).
    #[serde(default)]
    pub publish_depth: bool,
    /// Rate of `/joint_states` during a strike, per simulated second, Hz.
    #[serde(default = "default_joint_state_rate_hz")]
    pub joint_state_rate_hz: f64,
    /// Period of `/clock` during a strike, simulated s.
    #[serde(default = "default_clock_period_s")]
    pub clock_period_s: f64,
    /// Simulated time a reset takes, s: the reset's stamp is this much after the last event.
    #[serde(default = "default_reset_duration_s")]
    pub reset_duration_s: f64,
    /// While no request is being served, the resting state (`/clock`, `/joint_states`, both
    /// pucks, unchanged) is published again at this wall-clock period, s, so that a node that
    /// starts late (e.g. the DMP executor, which plans from `/joint_states`) has it.
    #[serde(default = "default_idle_publish_period_s")]
    pub idle_publish_period_s: f64,
    /// URDF of the arm; empty: the embedded `urdf/lwr4plus_hockey.urdf`.
    #[serde(default)]
    pub robot_description_file: String,
}

fn default_joint_state_rate_hz() -> f64 {
    50.0
}

fn default_clock_period_s() -> f64 {
    0.01
}

fn default_reset_duration_s() -> f64 {
    1.0
}

fn default_idle_publish_period_s() -> f64 {
    0.1
}

impl Config {
    /// The physical parameters.
    pub fn simulator_config(&self) -> SimulatorConfig {
        SimulatorConfig {
            physics: self.physics.clone(),
            puck: self.puck.clone(),
            contacts: self.contacts.clone(),
            scene: self.scene.clone(),
            strike: self.strike.clone(),
            reward: self.reward.clone(),
        }
    }

    /// Checks the node's own keys (the physical ones are checked by [`SimulatorConfig`]). The
    /// bounds keep the number of messages per strike and the clock's range sane.
    pub fn validate(&self) -> Result<(), SimError> {
        let within = |key: &'static str, value: f64, low: f64, high: f64, reason| {
            if value.is_finite() && (low..=high).contains(&value) {
                Ok(())
            } else {
                Err(SimError::from(ModelError::ConfigValue {
                    key,
                    value,
                    reason,
                }))
            }
        };
        within(
            "joint_state_rate_hz",
            self.joint_state_rate_hz,
            0.01,
            10_000.0,
            "must be within 0.01..=10000 Hz",
        )?;
        within(
            "clock_period_s",
            self.clock_period_s,
            1e-4,
            10.0,
            "must be within 0.0001..=10 s",
        )?;
        within(
            "reset_duration_s",
            self.reset_duration_s,
            1e-3,
            3600.0,
            "must be within 0.001..=3600 s",
        )?;
        within(
            "idle_publish_period_s",
            self.idle_publish_period_s,
            1e-3,
            3600.0,
            "must be within 0.001..=3600 s",
        )?;
        self.simulator_config().validate()
    }

    /// The robot: from `robot_description_file`, or the embedded URDF.
    pub fn robot(&self) -> Result<RobotModel, SimError> {
        let robot = if self.robot_description_file.is_empty() {
            RobotModel::from_urdf_str(robot_model::assets::URDF, DEFAULT_STICK_LINK)
        } else {
            RobotModel::from_urdf_file(
                std::path::Path::new(&self.robot_description_file),
                DEFAULT_STICK_LINK,
            )
        };
        robot.map_err(SimError::from)
    }
}

/// One message to publish, tagged with its topic.
#[derive(Debug, Clone, PartialEq)]
pub enum Publication {
    /// On [`CLOCK_TOPIC`].
    Clock(Clock),
    /// On [`JOINT_STATES_TOPIC`].
    JointState(JointState),
    /// On [`TARGET_TOPIC`].
    TargetPuck(PointStamped),
    /// On [`CONTROL_TOPIC`].
    ControlPuck(PointStamped),
    /// On [`CAMERA_INFO_TOPIC`] (boxed: it is by far the largest message struct).
    CameraInfo(Box<CameraInfo>),
    /// On [`IMAGE_TOPIC`].
    DepthImage(Image),
    /// On [`STRIKE_RESULT_TOPIC`].
    StrikeResult(StrikeResult),
}

/// What a reset produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ResetOutput {
    /// The service's answer.
    pub response: ResetPuckResponse,
    /// What to publish, in order (nothing if the reset failed).
    pub publications: Vec<Publication>,
}

/// What a trajectory produced.
#[derive(Debug)]
pub struct StrikeOutput {
    /// The world's result, or why the strike did not run.
    pub result: Result<SimulatedStrike, SimError>,
    /// What to publish, in order; the last one is the `StrikeResult`.
    pub publications: Vec<Publication>,
}

/// Seconds to whole nanoseconds, rounded; negative or NaN gives 0, huge values saturate.
fn nanos(seconds: f64) -> u64 {
    // `as` saturates (and maps NaN to 0), which is the wanted clamping.
    (seconds * 1e9).round() as u64
}

/// The simulator node's state: the world, the simulation time, and the labels of the next
/// strike result.
pub struct SimulatorNode {
    config: Config,
    world: HockeyWorld,
    camera: DepthCamera,
    time_ns: u64,
    episode: u64,
    strikes: u32,
    control_xy_m: [f64; 2],
}

impl SimulatorNode {
    /// Builds the world from validated parameters and the robot they name.
    pub fn new(config: Config) -> Result<Self, SimError> {
        config.validate()?;
        let world = HockeyWorld::new(config.simulator_config(), config.robot()?)?;
        Ok(Self {
            control_xy_m: config.scene.control_home_xy_m,
            camera: DepthCamera::kinect_v1(robot_model::camera::default_pose()),
            config,
            world,
            time_ns: 0,
            episode: 0,
            strikes: 0,
        })
    }

    /// The parameters.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The simulated world.
    pub fn world(&self) -> &HockeyWorld {
        &self.world
    }

    /// Simulation time, ns.
    pub fn time_ns(&self) -> u64 {
        self.time_ns
    }

    /// The label the next strike result gets.
    pub fn next_label(&self) -> StrikeLabel {
        StrikeLabel {
            episode: self.episode,
            step: self.strikes,
        }
    }

    /// Serves a `ResetPuck` request: the target puck at the requested position or at the one
    /// drawn from `seed` ([`HockeyWorld::target_start_from_seed`]), the control puck home, the
    /// arm at rest; the clock advances by `reset_duration_s`. A position that is not finite,
    /// outside the play area or on the control puck's home is refused (nothing changes).
    pub fn reset(&mut self, request: &ResetPuckRequest) -> ResetOutput {
        let refuse = |message: String| ResetOutput {
            response: ResetPuckResponse {
                success: false,
                message,
                ..ResetPuckResponse::default()
            },
            publications: Vec::new(),
        };
        if let Err(e) = request.validate() {
            return refuse(format!("invalid request: {e}"));
        }
        let target = if request.sample {
            self.world.target_start_from_seed(request.seed)
        } else {
            [request.x, request.y]
        };
        let scene = &self.config.scene;
        if !scene.area.contains(target) {
            return refuse(format!(
                "target position ({}, {}) m is outside the play area",
                target[0], target[1]
            ));
        }
        let home = scene.control_home_xy_m;
        if (target[0] - home[0]).hypot(target[1] - home[1]) <= 2.0 * self.config.puck.radius_m {
            return refuse(format!(
                "target position ({}, {}) m overlaps the control puck's home",
                target[0], target[1]
            ));
        }
        self.world.reset_episode(target);
        self.control_xy_m = home;
        self.episode = request.episode;
        self.strikes = 0;
        self.time_ns = self
            .time_ns
            .saturating_add(nanos(self.config.reset_duration_s));
        let now = stamp(self.time_ns);
        let mut publications = self.resting_state(now);
        if self.config.publish_depth {
            publications.extend(self.depth_frame(now));
        }
        ResetOutput {
            response: ResetPuckResponse {
                success: true,
                message: String::new(),
                position: puck_point(target, &self.config.puck),
                stamp: now,
            },
            publications,
        }
    }

    /// Runs one trajectory message as a strike (see the module docs for what it publishes).
    pub fn execute(&mut self, msg: &JointTrajectory) -> StrikeOutput {
        let label = self.next_label();
        self.strikes = self.strikes.saturating_add(1);
        let strike = trajectory_from_msg(msg, self.world.robot())
            .and_then(|trajectory| Ok((self.world.strike(&trajectory)?, trajectory)));
        match strike {
            Ok((result, trajectory)) => {
                let publications = self.strike_publications(&result, &trajectory, label);
                StrikeOutput {
                    result: Ok(result),
                    publications,
                }
            }
            Err(e) => {
                let pucks = PucksAtRest {
                    target_xy_m: self.world.target_xy_m(),
                    control_xy_m: self.control_xy_m,
                    target_in_play: self.world.target_in_play(),
                };
                let msg =
                    failed_strike_msg(&e, label, stamp(self.time_ns), pucks, &self.config.puck);
                StrikeOutput {
                    result: Err(e),
                    publications: vec![Publication::StrikeResult(msg)],
                }
            }
        }
    }

    /// The resting state now (clock, joint state at rest, both pucks), for the idle
    /// republication; nothing changes.
    pub fn idle_publications(&self) -> Vec<Publication> {
        self.resting_state(stamp(self.time_ns))
    }

    fn resting_state(&self, now: Time) -> Vec<Publication> {
        let puck = &self.config.puck;
        vec![
            Publication::Clock(Clock { clock: now }),
            Publication::JointState(joint_state(
                self.world.robot(),
                now,
                &self.world.rest_positions(),
                &[0.0; JOINT_COUNT],
            )),
            Publication::TargetPuck(puck_stamped(now, self.world.target_xy_m(), puck)),
            Publication::ControlPuck(puck_stamped(now, self.control_xy_m, puck)),
        ]
    }

    /// Camera_info and a rendered 16UC1 frame of the pucks in play; the noise is drawn from a
    /// generator seeded with the frame's stamp, so a run is repeatable.
    fn depth_frame(&self, now: Time) -> [Publication; 2] {
        let mut pucks = vec![self.control_xy_m];
        if self.world.target_in_play() {
            pucks.push(self.world.target_xy_m());
        }
        let scene = CameraScene::new(&self.config.puck, pucks);
        let seed = u64::try_from(now.as_nanos()).unwrap_or_default();
        let depth =
            self.camera
                .render_millimetres(&scene, None, &mut ChaCha8Rng::seed_from_u64(seed));
        let info: &robot_model::CameraIntrinsics = &self.camera.info;
        [
            Publication::CameraInfo(Box::new(camera_info_msg(info, now))),
            Publication::DepthImage(depth_image_msg(info, &depth, now)),
        ]
    }

    fn strike_publications(
        &mut self,
        result: &SimulatedStrike,
        trajectory: &ArmTrajectory,
        label: StrikeLabel,
    ) -> Vec<Publication> {
        let start_ns = self.time_ns;
        let duration_ns = nanos(result.duration_s);
        let at = |offset_ns: u64| stamp(start_ns.saturating_add(offset_ns));
        let puck = &self.config.puck;
        // (offset from the start, rank at equal offsets, message)
        let mut timed: Vec<(u64, u8, Publication)> = Vec::new();
        let clock_period_ns = nanos(self.config.clock_period_s).max(1);
        timed.extend(
            (1..)
                .map(|k: u64| k.saturating_mul(clock_period_ns))
                .take_while(|&offset| offset < duration_ns)
                .map(|offset| (offset, 0, Publication::Clock(Clock { clock: at(offset) }))),
        );
        let robot = self.world.robot();
        let rate_hz = self.config.joint_state_rate_hz;
        timed.extend(
            (1..)
                .map(|k: u64| k as f64 / rate_hz)
                .map(|time_s| (nanos(time_s), time_s))
                .take_while(|&(offset, _)| offset < duration_ns)
                .map(|(offset, time_s)| {
                    let state = joint_state(
                        robot,
                        at(offset),
                        &trajectory.position_at(time_s),
                        &trajectory.velocity_at(time_s),
                    );
                    (offset, 1, Publication::JointState(state))
                }),
        );
        for sample in &result.path {
            let offset = nanos(sample.time_s);
            if offset < duration_ns {
                let now = at(offset);
                timed.push((
                    offset,
                    2,
                    Publication::TargetPuck(puck_stamped(now, sample.target_xy_m, puck)),
                ));
                timed.push((
                    offset,
                    2,
                    Publication::ControlPuck(puck_stamped(now, sample.control_xy_m, puck)),
                ));
            }
        }
        timed.sort_by_key(|(offset, rank, _)| (*offset, *rank));
        let mut publications: Vec<Publication> = timed.into_iter().map(|(_, _, p)| p).collect();

        self.time_ns = start_ns.saturating_add(duration_ns);
        self.control_xy_m = result.control_final_xy_m;
        let end = stamp(self.time_ns);
        publications.extend(self.resting_state(end));
        if self.config.publish_depth {
            publications.extend(self.depth_frame(end));
        }
        publications.push(Publication::StrikeResult(strike_result_msg(
            result,
            label,
            end,
            self.world.target_in_play(),
            &self.config.puck,
        )));
        publications
    }
}

#[cfg(test)]
mod tests {
    use hockey_msgs::trajectory_msgs::JointTrajectoryPoint;
    use robot_model::Demonstration;
    use robot_model::assets::DEMONSTRATION;
    use ros_config::{NodeParams, ParamFile, RosArgs};

    use super::*;
    use crate::msg::{WORLD_FRAME_ID, trajectory_to_msg};

    /// The node's effective parameters as `ros::run_node` has `RosNodeBuilder::build` load
    /// them: the embedded defaults, then the `--params-file`s and `-p` rules of `args`.
    fn node_params(args: &RosArgs) -> Result<NodeParams, ros_config::Error> {
        let defaults = ParamFile::parse(
            ros_common::params::embedded_params_label(NODE_NAME),
            DEFAULT_PARAMS,
        )?;
        NodeParams::load("/simulator", &[defaults], args)
    }

    /// The node's configuration with `-p` rules, as `RosNode::config` deserialises it.
    fn params(extra: &[&str]) -> Result<Config, ros_config::Error> {
        let mut argv = vec!["simulator", "--ros-args"];
        for rule in extra {
            argv.extend(["-p", rule]);
        }
        let (args, _) = RosArgs::parse(argv)?;
        node_params(&args)?.deserialize()
    }

    fn node(extra: &[&str]) -> SimulatorNode {
        SimulatorNode::new(params(extra).expect("the parameters parse")).expect("the node builds")
    }

    fn demonstration_msg(node: &SimulatorNode) -> JointTrajectory {
        let demonstration = Demonstration::from_csv_str(DEMONSTRATION).unwrap();
        trajectory_to_msg(demonstration.trajectory(), node.world().robot())
    }

    fn sampled(seed: u64, episode: u64) -> ResetPuckRequest {
        ResetPuckRequest {
            sample: true,
            seed,
            episode,
            ..ResetPuckRequest::default()
        }
    }

    fn stamp_of(publication: &Publication) -> Time {
        match publication {
            Publication::Clock(m) => m.clock,
            Publication::JointState(m) => m.header.stamp,
            Publication::TargetPuck(m) | Publication::ControlPuck(m) => m.header.stamp,
            Publication::CameraInfo(m) => m.header.stamp,
            Publication::DepthImage(m) => m.header.stamp,
            Publication::StrikeResult(m) => m.header.stamp,
        }
    }

    #[test]
    fn the_embedded_params_give_the_config_and_the_node_defaults() {
        let config = params(&[]).unwrap();
        assert_eq!(
            config.simulator_config(),
            SimulatorConfig::from_ros_yaml(DEFAULT_PARAMS).unwrap()
        );
        assert!(!config.publish_depth);
        assert_eq!(config.joint_state_rate_hz, 50.0);
        assert_eq!(config.clock_period_s, 0.01);
        assert_eq!(config.reset_duration_s, 1.0);
        assert_eq!(config.robot_description_file, "");
        let changed = params(&["publish_depth:=true", "physics.rate_hz:=480.0"]).unwrap();
        assert!(changed.publish_depth);
        assert_eq!(changed.physics.rate_hz, 480.0);
        let e = params(&["colour:=red"]).unwrap_err().to_string();
        assert!(e.contains("colour"), "{e}");
        let bad = params(&["clock_period_s:=0.0"]).unwrap();
        assert!(matches!(
            SimulatorNode::new(bad),
            Err(SimError::Model(ModelError::ConfigValue {
                key: "clock_period_s",
                ..
            }))
        ));
    }

    /// `-p` and `--params-file` reach the physics of the world the node builds the same way
    /// as the node's own keys, and [`SimulatorConfig::from_params`] reads the same values.
    #[test]
    fn overrides_reach_the_physics_of_the_world() {
        let dir = std::env::temp_dir().join(format!("simulator-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("puck.yaml");
        std::fs::write(
            &file,
            "/**:\n  ros__parameters:\n    puck: {mass_kg: 0.2}\n",
        )
        .unwrap();
        let argv = [
            "simulator",
            "--ros-args",
            "--params-file",
            file.to_str().unwrap(),
            "-p",
            "physics.solver_iterations:=8",
        ];
        let (args, _) = RosArgs::parse(argv).unwrap();
        let effective = node_params(&args).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let node = SimulatorNode::new(effective.deserialize().unwrap()).unwrap();
        let physics = node.world().config();
        assert_eq!(physics.physics.solver_iterations, 8);
        assert_eq!(physics.puck.mass_kg, 0.2);
        let shipped = SimulatorConfig::from_ros_yaml(DEFAULT_PARAMS).unwrap();
        assert_eq!(physics.physics.rate_hz, shipped.physics.rate_hz);
        assert_eq!(physics.contacts, shipped.contacts);
        assert_eq!(&SimulatorConfig::from_params(&effective).unwrap(), physics);
        let zero = params(&["physics.solver_iterations:=0"]).unwrap();
        assert!(matches!(
            SimulatorNode::new(zero),
            Err(SimError::Model(ModelError::ConfigValue {
                key: "physics.solver_iterations",
                ..
            }))
        ));
    }

    #[test]
    fn a_seeded_reset_places_the_drawn_start_and_advances_the_clock() {
        let mut node = node(&[]);
        let output = node.reset(&sampled(42, 7));
        let expected = node.world().target_start_from_seed(42);
        assert!(output.response.success, "{}", output.response.message);
        assert_eq!(
            [output.response.position.x, output.response.position.y],
            expected
        );
        assert_eq!(node.world().target_xy_m(), expected);
        assert_eq!(node.time_ns(), 1_000_000_000);
        assert_eq!(output.response.stamp, stamp(1_000_000_000));
        assert_eq!(
            node.next_label(),
            StrikeLabel {
                episode: 7,
                step: 0
            }
        );
        assert_eq!(output.publications.len(), 4);
        assert!(
            output
                .publications
                .iter()
                .all(|p| stamp_of(p) == output.response.stamp)
        );
        let Publication::JointState(state) = &output.publications[1] else {
            panic!("a joint state second: {:?}", output.publications[1]);
        };
        assert_eq!(state.position, node.world().rest_positions().to_vec());
        let Publication::TargetPuck(target) = &output.publications[2] else {
            panic!("the target puck third");
        };
        assert_eq!([target.point.x, target.point.y], expected);
        assert_eq!(target.header.frame_id, WORLD_FRAME_ID);
        // The same seed, the same start; a given position is used as is.
        let again = node.reset(&sampled(42, 8));
        assert_eq!(again.response.position, output.response.position);
        let placed = node.reset(&ResetPuckRequest {
            x: 1.5,
            y: 0.2,
            ..ResetPuckRequest::default()
        });
        assert!(placed.response.success);
        assert_eq!(node.world().target_xy_m(), [1.5, 0.2]);
    }

    #[test]
    fn impossible_resets_are_refused_and_change_nothing() {
        let mut node = node(&[]);
        for (x, y) in [(f64::NAN, 0.0), (9.0, 0.0), (0.6, 0.01)] {
            let output = node.reset(&ResetPuckRequest {
                x,
                y,
                episode: 3,
                ..ResetPuckRequest::default()
            });
            assert!(!output.response.success);
            assert!(!output.response.message.is_empty());
            assert!(output.publications.is_empty());
        }
        assert_eq!(node.time_ns(), 0);
        assert_eq!(node.next_label().episode, 0);
    }

    #[test]
    fn a_depth_frame_follows_a_reset_when_asked_for() {
        let mut node = node(&["publish_depth:=true"]);
        let output = node.reset(&sampled(1, 0));
        let [
            ..,
            Publication::CameraInfo(info),
            Publication::DepthImage(image),
        ] = &output.publications[..]
        else {
            panic!("camera_info and image last");
        };
        assert_eq!(info.header.frame_id, robot_model::camera::OPTICAL_FRAME_ID);
        assert_eq!((image.width, image.height), (640, 480));
        assert_eq!(image.encoding, "16UC1");
        assert_eq!(image.validate(), Ok(()));
    }

    #[test]
    fn a_demonstration_strike_matches_the_world_and_publishes_in_time_order() {
        let mut node = node(&[]);
        node.reset(&sampled(5, 2));
        let start_ns = node.time_ns();
        let msg = demonstration_msg(&node);

        let mut world = HockeyWorld::new(
            node.config().simulator_config(),
            node.config().robot().unwrap(),
        )
        .unwrap();
        world.reset_episode(node.world().target_xy_m());
        let direct = world
            .strike(&trajectory_from_msg(&msg, world.robot()).unwrap())
            .unwrap();

        let output = node.execute(&msg);
        let result = output.result.expect("the demonstration runs");
        assert_eq!(result, direct);
        let end_ns = start_ns + nanos(result.duration_s);
        assert_eq!(node.time_ns(), end_ns);

        let Some(Publication::StrikeResult(last)) = output.publications.last() else {
            panic!("the strike result last");
        };
        assert!(last.valid);
        assert_eq!((last.episode, last.step), (2, 0));
        assert_eq!(last.min_distance, direct.min_distance_m);
        assert_eq!(last.target_final.x, direct.target_final_xy_m[0]);
        assert_eq!(last.header.stamp, stamp(end_ns));
        assert_eq!(last.validate(), Ok(()));

        let clocks: Vec<i64> = output
            .publications
            .iter()
            .filter_map(|p| match p {
                Publication::Clock(c) => Some(c.clock.as_nanos()),
                _ => None,
            })
            .collect();
        assert!(
            clocks.windows(2).all(|w| w[0] < w[1]),
            "clock strictly increases"
        );
        assert_eq!(clocks.first(), Some(&((start_ns + 10_000_000) as i64)));
        assert_eq!(clocks.last(), Some(&(end_ns as i64)));
        let expected_ticks = (end_ns - start_ns).div_ceil(10_000_000);
        assert_eq!(clocks.len() as u64, expected_ticks);
        let stamps: Vec<i64> = output
            .publications
            .iter()
            .map(|p| stamp_of(p).as_nanos())
            .collect();
        assert!(stamps.windows(2).all(|w| w[0] <= w[1]), "time order");
        let states: Vec<&JointState> = output
            .publications
            .iter()
            .filter_map(|p| match p {
                Publication::JointState(s) => Some(s),
                _ => None,
            })
            .collect();
        let expected_states = ((end_ns - start_ns) as f64 * 50.0 / 1e9).ceil() as usize;
        assert!(
            states.len().abs_diff(expected_states) <= 1,
            "{}",
            states.len()
        );
        assert_eq!(
            states.last().unwrap().position,
            node.world().rest_positions().to_vec(),
            "at rest at the end"
        );
        let targets = output
            .publications
            .iter()
            .filter(|p| matches!(p, Publication::TargetPuck(_)))
            .count();
        assert_eq!(
            targets,
            result.path.len(),
            "path samples, the last one at rest"
        );

        // The second strike is step 1 of the same episode; a reset starts counting again.
        let second = node.execute(&msg);
        let Some(Publication::StrikeResult(next)) = second.publications.last() else {
            panic!("the strike result last");
        };
        assert_eq!((next.episode, next.step), (2, 1));
        node.reset(&sampled(6, 3));
        assert_eq!(
            node.next_label(),
            StrikeLabel {
                episode: 3,
                step: 0
            }
        );
    }

    #[test]
    fn a_bad_trajectory_gives_an_invalid_result_and_counts_as_a_step() {
        let mut node = node(&[]);
        node.reset(&sampled(5, 9));
        let now = node.time_ns();
        let mut msg = demonstration_msg(&node);
        msg.joint_names[0] = "shoulder".into();
        let output = node.execute(&msg);
        assert!(matches!(output.result, Err(SimError::UnknownJoints { .. })));
        let [Publication::StrikeResult(result)] = &output.publications[..] else {
            panic!("only the strike result: {:?}", output.publications);
        };
        assert!(!result.valid);
        assert!(result.failure_reason.contains("shoulder"));
        assert_eq!((result.episode, result.step), (9, 0));
        assert_eq!(result.header.stamp, stamp(now));
        assert_eq!(result.validate(), Ok(()));
        assert_eq!(node.time_ns(), now);

        // Well formed but away from the rest pose: the world refuses it.
        let mut away = demonstration_msg(&node);
        for point in &mut away.points {
            point.positions[0] += 0.5;
        }
        away.points.truncate(2);
        away.points[1] = JointTrajectoryPoint {
            time_from_start: away.points[1].time_from_start,
            ..away.points[0].clone()
        };
        let output = node.execute(&away);
        assert!(output.result.is_err());
        let [Publication::StrikeResult(result)] = &output.publications[..] else {
            panic!("only the strike result");
        };
        assert_eq!(result.step, 1);
        assert!(!result.valid);
    }
}
