//! Robot hockey as a [`Task`]: the learner's omega (7 goal positions + 7 goal velocities) drives
//! the demonstration's DMP, the trajectory is brought within the joint limits and executed by the
//! simulator, and the pucks give the rewards (paper Sec. IV-C).
//!
//! The embedded defaults are the files in `urdf/` and `params/`, compiled into the binary so that
//! `hockey` runs from anywhere.

use crate::exploration::{
    BladeSensitivity, SENSITIVITY_STEP, TaskSpaceStd, blade_sensitivity, task_space_covariance,
};
use crate::report::StrikePaths;
use anyhow::{Context, Result};
use dmp_executor::msg::{as_sent, write_joint_trajectory};
use dmp_executor::{LimitMode, PlannerSettings, StrikePlanner, demonstration_samples};
use episode_loop::{Task, TaskError, Transition};
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use learner::{InitialPolicy, ModelConfig, ProblemShape};
use puck_tracker::{DepthImage, Intrinsics, PuckTracker, TrackerConfig, TrackerError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::reward::strike_reward;
use robot_model::{ArmTrajectory, Demonstration, JOINT_COUNT, RobotModel};
use simulator::camera::{CameraScene, DepthCamera};
use simulator::{HockeyWorld, SimulatorConfig};

/// Parameters per strike: 7 goal positions then 7 goal velocities.
pub const OMEGA_LEN: usize = 2 * JOINT_COUNT;
/// Strikes per episode.
pub const STRIKES: usize = 3;

/// Where the learner's state (the target puck's position) comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StateSource {
    /// The simulator's own puck positions.
    GroundTruth,
    /// A simulated Kinect v1 frame of the resting pucks, read by the puck tracker.
    Depth,
}

/// Where the target puck starts each episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum TargetStart {
    /// The configured mean plus N(0, std dev) per axis, drawn per episode (the paper's
    /// simulation, Sec. IV-C).
    #[default]
    Random,
    /// Always the configured mean: the paper's real-robot setting (Sec. IV-D).
    Fixed,
}

impl TargetStart {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TargetStart::Random => "random",
            TargetStart::Fixed => "fixed",
        }
    }
}

/// The depth path: a simulated Kinect and the tracker that reads its frames.
/// Why the simulated camera path gave no state.
#[derive(Debug, thiserror::Error)]
pub enum ObserveError {
    /// The tracker refused the frame.
    #[error("puck tracker: {0}")]
    Tracker(#[from] TrackerError),
    /// The tracker saw no target puck.
    #[error("the target puck is not visible to the depth camera")]
    NotVisible,
}

struct DepthPath {
    camera: DepthCamera,
    tracker: PuckTracker,
    /// Draws the camera noise; seeded per episode so runs repeat.
    rng: ChaCha8Rng,
    /// Frame time (s), increasing within an episode.
    time_s: f64,
}

/// Seconds between two observed frames (the tracker wants increasing stamps).
const FRAME_INTERVAL_S: f64 = 1.0;

/// What one strike did.
#[derive(Debug, Clone)]
pub struct StrikeOutcome {
    /// Both pucks' paths.
    pub paths: StrikePaths,
    /// Smallest surface gap between the pucks, m.
    pub min_distance_m: f64,
    /// Target puck at the end, m.
    pub target_final_xy_m: [f64; 2],
    /// How much the executor slowed the motion to respect the limits (1 = not at all).
    pub time_scale: f64,
}

/// The hockey world with its demonstration DMP.
pub struct HockeyTask {
    world: HockeyWorld,
    /// The dmp_executor node's planner, with its default settings.
    planner: StrikePlanner,
    /// The robot's joint names, as every trajectory message carries them.
    joint_names: Vec<String>,
    /// The latest strike's trajectory message, kept so that the next one reuses its buffers.
    message: JointTrajectory,
    demonstration_omega: [f64; OMEGA_LEN],
    /// The strikes of the episode in progress.
    strikes: Vec<StrikeOutcome>,
    /// Wall time spent inside the physics (for the overhead figure; never used for logic).
    physics_time: std::time::Duration,
    /// The depth camera and tracker when the state comes from depth images.
    depth: Option<DepthPath>,
    /// Where episodes start.
    target_start: TargetStart,
}

impl HockeyTask {
    /// The task on the embedded URDF, parameters and demonstration.
    pub fn embedded() -> Result<Self> {
        Self::new(
            robot_model::assets::URDF,
            simulator::assets::SIMULATOR_PARAMS,
            robot_model::assets::DEMONSTRATION,
        )
    }

    /// The task from the texts of a URDF, a simulator parameter file and a demonstration CSV.
    pub fn new(urdf: &str, simulator_params: &str, demonstration_csv: &str) -> Result<Self> {
        let robot =
            RobotModel::from_urdf_str(urdf, DEFAULT_STICK_LINK).context("loading the URDF")?;
        let config = SimulatorConfig::from_ros_yaml(simulator_params)
            .context("reading the simulator parameters")?;
        let demonstration =
            Demonstration::from_csv_str(demonstration_csv).context("reading the demonstration")?;
        let planner = StrikePlanner::new(
            &PlannerSettings::default(),
            robot.joint_limits(),
            &demonstration_samples(&demonstration),
        )
        .context("imitating the demonstration")?;
        let world = HockeyWorld::new(config, robot).context("building the world")?;
        Ok(Self {
            joint_names: world.robot().joint_names().map(str::to_owned).collect(),
            message: JointTrajectory::default(),
            world,
            planner,
            demonstration_omega: demonstration.omega(),
            strikes: Vec::with_capacity(STRIKES),
            physics_time: std::time::Duration::ZERO,
            depth: None,
            target_start: TargetStart::Random,
        })
    }

    /// Observe the target puck through a simulated Kinect and the puck tracker instead of the
    /// simulator's ground truth (the camera at its default pose above the zones).
    pub fn use_depth_camera(&mut self) -> Result<()> {
        let pose = robot_model::camera::default_pose();
        let config = TrackerConfig {
            control_home_xy_m: self.world.config().scene.control_home_xy_m,
            ..TrackerConfig::default()
        };
        let tracker = PuckTracker::new(config, Intrinsics::kinect_v1(), pose)?;
        self.depth = Some(DepthPath {
            camera: DepthCamera::kinect_v1(pose),
            tracker,
            rng: ChaCha8Rng::seed_from_u64(0),
            time_s: 0.0,
        });
        Ok(())
    }

    /// The state the learner sees of a target puck at rest at `true_xy_m` (the control puck at
    /// home): the truth, or what the tracker reads from a rendered depth frame.
    fn observe(&mut self, true_xy_m: [f64; 2]) -> Result<[f64; 2], ObserveError> {
        let Some(depth) = self.depth.as_mut() else {
            return Ok(true_xy_m);
        };
        let home = self.world.config().scene.control_home_xy_m;
        let scene = CameraScene::new(&self.world.config().puck, vec![home, true_xy_m]);
        let image = depth
            .camera
            .render_millimetres(&scene, None, &mut depth.rng);
        depth.time_s += FRAME_INTERVAL_S;
        let output = depth
            .tracker
            .update(depth.time_s, DepthImage::Millimetres(&image))?;
        output
            .target
            .visible()
            .map(|state| state.xy_m)
            .ok_or(ObserveError::NotVisible)
    }

    /// Where the following episodes start.
    pub fn set_target_start(&mut self, target_start: TargetStart) {
        self.target_start = target_start;
    }

    /// The target puck's start of an episode whose randomness comes from `rng`.
    pub fn episode_start(&self, rng: &mut ChaCha8Rng) -> [f64; 2] {
        match self.target_start {
            TargetStart::Random => self.world.sample_target_start(rng),
            TargetStart::Fixed => self.world.config().scene.target_start_mean_xy_m,
        }
    }

    /// The target puck's start of an episode run over DDS with reset seed `seed` (what the
    /// simulator node drew it from; a fixed start ignores it).
    pub fn episode_start_from_seed(&self, seed: u64) -> [f64; 2] {
        match self.target_start {
            TargetStart::Random => self.world.target_start_from_seed(seed),
            TargetStart::Fixed => self.world.config().scene.target_start_mean_xy_m,
        }
    }

    /// The model-based learner's settings for this world: its defaults, with the final reward
    /// being this world's zones.
    pub fn model_config(&self) -> ModelConfig {
        ModelConfig {
            zone_reward: self.world.config().reward.clone(),
            ..ModelConfig::default()
        }
    }

    /// The demonstration's own omega: the natural starting point of a search.
    pub fn demonstration_omega(&self) -> [f64; OMEGA_LEN] {
        self.demonstration_omega
    }

    /// The simulated world.
    pub fn world(&self) -> &HockeyWorld {
        &self.world
    }

    /// Wall time spent in the physics simulation so far.
    pub fn physics_time(&self) -> std::time::Duration {
        self.physics_time
    }

    /// The strikes of the current (or last) episode.
    pub fn strikes(&self) -> &[StrikeOutcome] {
        &self.strikes
    }

    /// Where learning starts, per strike: every option around the demonstration, with
    /// `position_std` rad and `velocity_std` rad/s of exploration per joint (the episodic
    /// baseline repeats it for each strike).
    pub fn initial_policy(&self, position_std: f64, velocity_std: f64) -> InitialPolicy {
        let std: Vec<f64> = (0..OMEGA_LEN)
            .map(|j| {
                if j < JOINT_COUNT {
                    position_std
                } else {
                    velocity_std
                }
            })
            .collect();
        InitialPolicy {
            mean: self.demonstration_omega.to_vec(),
            std,
            // The demonstration is an informed start: options begin close to it (a full
            // standard deviation of random offset left some seeds aiming past the puck).
            option_spread: 0.3,
            covariance: None,
        }
    }

    /// The blade where the demonstration's strike passes the control puck, and its sensitivity
    /// to omega (central differences of a thousandth of `position_std` and `velocity_std`).
    pub fn demonstration_sensitivity(
        &mut self,
        position_std: f64,
        velocity_std: f64,
    ) -> Result<BladeSensitivity> {
        let step: Vec<f64> = self
            .initial_policy(position_std, velocity_std)
            .std
            .iter()
            .map(|s| s * SENSITIVITY_STEP)
            .collect();
        let omega = self.demonstration_omega;
        blade_sensitivity(self, &omega, &step)
    }

    /// Where learning starts with task-space exploration: every option around the
    /// demonstration, with the covariance that gives the blade `std` where the demonstration's
    /// strike passes the control puck, `position_std` and `velocity_std` per joint as the metric
    /// of omega ([`crate::exploration`]).
    pub fn task_space_initial_policy(
        &mut self,
        std: &TaskSpaceStd,
        position_std: f64,
        velocity_std: f64,
    ) -> Result<InitialPolicy> {
        let sensitivity = self.demonstration_sensitivity(position_std, velocity_std)?;
        self.task_space_policy(&sensitivity, std, position_std, velocity_std)
    }

    /// [`HockeyTask::task_space_initial_policy`] from a sensitivity already computed.
    pub fn task_space_policy(
        &self,
        sensitivity: &BladeSensitivity,
        std: &TaskSpaceStd,
        position_std: f64,
        velocity_std: f64,
    ) -> Result<InitialPolicy> {
        let per_joint = self.initial_policy(position_std, velocity_std);
        let covariance = task_space_covariance(&sensitivity.matrix, std, &per_joint.std)?;
        Ok(InitialPolicy::with_covariance(
            per_joint.mean,
            &covariance,
            per_joint.option_spread,
        ))
    }

    /// The joint trajectory of omega exactly as the dmp_executor node sends it (same planner,
    /// limits clamped): the DMP from the rest pose to (goal, goal velocity), a stop segment, the
    /// joint limits (goal clamped, the motion slowed down where needed), and the times rounded
    /// to nanoseconds as a `ArmTrajectory` message carries them. Also returns the time scale.
    pub fn strike_trajectory(&mut self, omega: &[f64]) -> Result<(ArmTrajectory, f64)> {
        let rest = self.world.rest_positions();
        let (limited, report) = self.planner.plan(&rest, omega, LimitMode::Clamp)?;
        let limited = as_sent(limited, self.planner.limits())?;
        // Through the very message the executor publishes and the simulator node decodes, so
        // that a run over DDS strikes bit for bit as this one.
        write_joint_trajectory(
            &limited,
            &self.joint_names,
            Time::default(),
            &mut self.message,
        )?;
        let trajectory = simulator::msg::trajectory_from_msg(&self.message, self.world.robot())?;
        Ok((trajectory, report.time_scale))
    }

    /// Starts an episode with the target puck at `target_xy_m`.
    pub fn start_episode(&mut self, target_xy_m: [f64; 2]) {
        self.world.reset_episode(target_xy_m);
        self.strikes.clear();
    }

    /// Executes one strike with parameters `omega`.
    pub fn strike(&mut self, omega: &[f64]) -> Result<&StrikeOutcome> {
        let (trajectory, time_scale) = self.strike_trajectory(omega)?;
        let started = std::time::Instant::now();
        let result = self.world.strike(&trajectory);
        self.physics_time += started.elapsed();
        let result = result?;
        let paths = StrikePaths {
            control: result.path.iter().map(|s| s.control_xy_m).collect(),
            target: result.path.iter().map(|s| s.target_xy_m).collect(),
        };
        self.strikes.push(StrikeOutcome {
            paths,
            min_distance_m: result.min_distance_m,
            target_final_xy_m: result.target_final_xy_m,
            time_scale,
        });
        Ok(self.strikes.last().expect("just pushed"))
    }

    /// The zone reward (0..=3) of a final target position; 0 once the puck left the area.
    pub fn zone_reward(&self, target_xy_m: [f64; 2]) -> u32 {
        if self.world.target_in_play() {
            self.world.config().reward.zone_reward(target_xy_m)
        } else {
            0
        }
    }

    /// The zones as (inner, outer, reward) radii around the base, for pictures.
    pub fn zones(&self) -> Vec<(f64, f64, u32)> {
        let edges = &self.world.config().reward.edges_m;
        edges
            .windows(2)
            .enumerate()
            .map(|(k, w)| (w[0], w[1], k as u32 + 1))
            .collect()
    }
}

impl Task for HockeyTask {
    fn shape(&self) -> ProblemShape {
        ProblemShape {
            steps: STRIKES,
            state_dim: 2,
            omega_dim: OMEGA_LEN,
        }
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        let start = self.episode_start(rng);
        self.start_episode(start);
        if let Some(depth) = self.depth.as_mut() {
            depth.tracker.reset();
            depth.rng = ChaCha8Rng::seed_from_u64(rand::Rng::random(rng));
            depth.time_s = 0.0;
        }
        Ok(self.observe(start).map_err(TaskError::world)?.to_vec())
    }

    fn step(&mut self, _k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
        // The whole chain in the message: the invalid episode's reason names the limit or the
        // parser that refused the strike.
        let outcome = self
            .strike(omega)
            .map_err(|e| TaskError::world(format!("{e:#}")))?;
        let (reward, target) = (
            strike_reward(outcome.min_distance_m),
            outcome.target_final_xy_m,
        );
        if !self.world.target_in_play() {
            // Out of play: the zone reward is 0 whatever is seen; the learner gets the truth.
            return Ok(Transition {
                reward,
                next_state: target.to_vec(),
            });
        }
        Ok(Transition {
            reward,
            next_state: self.observe(target).map_err(TaskError::world)?.to_vec(),
        })
    }

    /// The zone reward of where the target puck really is (the reward is the world's, even
    /// when the learner's state comes from the camera).
    fn final_reward(&self, _final_state: &[f64]) -> f64 {
        let target = self
            .strikes
            .last()
            .map_or(self.world.target_xy_m(), |s| s.target_final_xy_m);
        f64::from(self.zone_reward(target))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model-based learner imagines final rewards with the world's zones: it scores every
    /// floor point as the referee does, on both sides of every border, with the base off the
    /// origin too.
    #[test]
    fn the_models_final_reward_is_the_worlds_zone_reward() {
        let mut task = HockeyTask::embedded().expect("the embedded task builds");
        let zones = task.world().config().reward.clone();
        for base_xy_m in [zones.base_xy_m, [0.3, -0.2]] {
            let mut config = task.world().config().clone();
            config.reward.base_xy_m = base_xy_m;
            task.world = HockeyWorld::new(config, task.world().robot().clone()).unwrap();
            let model = task.model_config();
            let distances = zones
                .edges_m
                .iter()
                .flat_map(|&edge| [edge - 1e-9, edge + 1e-9]);
            for distance in distances.chain([0.0, 1.0, 2.0, 5.0]) {
                for angle in [0.0_f64, 0.7, -2.0] {
                    let point = [
                        base_xy_m[0] + distance * angle.cos(),
                        base_xy_m[1] + distance * angle.sin(),
                    ];
                    let world = task.world().config().reward.zone_reward(point);
                    assert_eq!(
                        model.known_reward().final_reward(&point),
                        f64::from(world),
                        "{point:?}"
                    );
                }
            }
        }
    }
}
