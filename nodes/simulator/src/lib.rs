//! The robot-hockey world of hockey-hireps (Daniel et al., ICRA 2013), as a plain library
//! without DDS: a KUKA LWR 4+ with a hockey stick (the `robot_model` crate: URDF, kinematics,
//! trajectories, the demonstration, rewards) shoots a control puck at a target puck on a floor
//! simulated with rapier3d.
//!
//! - [`HockeyWorld`]: the physics. [`HockeyWorld::strike`] executes one
//!   `robot_model::ArmTrajectory` and returns a [`SimulatedStrike`] (puck paths, minimum puck gap,
//!   final positions, how it ended). It is the simulated `robot_model::TrajectoryArm`.
//! - [`camera`]: a simulated Kinect v1 ([`DepthCamera`]) rendering the pucks with the camera
//!   model of `robot_model::camera`.
//! - [`SimulatorConfig`]: every physical parameter, from `params/simulator.yaml` (ROS 2
//!   parameter YAML, read with `ros_config` as the nodes read theirs; [`assets::SIMULATOR_PARAMS`]
//!   compiled in).
//! - [`SimError`]: the robot model's errors and the simulator's own.
//! - [`msg`] and [`node`]: the `simulator` ROS 2 node's message conversions and logic, still
//!   without DDS; the DDS runner is the `ros` module (feature `ros`, the `simulator` binary).
//!
//! # Calibration
//!
//! The task needs the top zone (2.2-2.6 m from the base) to be out of reach of a single shot at
//! the target puck's mean start (1.2 m), yet reachable by a tap followed by a push. What bounds
//! a shot is the stick's speed at the hit. Joint speed limits alone bound it poorly: the fastest
//! joint-space directions raise or lower the blade steeply, and whether such a swing clears the
//! floor depends on the curvature of its path, so the reachable maximum has no sharp edge. The
//! setup therefore limits the stick's Cartesian speed, as a robot safety controller's speed
//! monitoring does (`strike.max_stick_speed_m_per_s`, enforced by slowing the motion along its
//! path); the URDF joint-speed limits (0.75 of the published LWR 4+ axis speeds) are set so that
//! level sweeps through the puck can reach that limit. Values (`params/simulator.yaml`):
//!
//! | parameter | value |
//! |---|---|
//! | stick speed limit | 2.1 m/s |
//! | puck-floor friction | 0.25 (restitution 0) |
//! | puck-puck restitution / friction | 0.5 / 0.1 |
//! | puck-stick restitution / friction | 0.5 / 0.2 |
//! | joint speed limits | 82.5, 82.5, 96, 96, 153, 138, 138 deg/s |
//!
//! Measured with `cargo run --release -p simulator --example calibrate` (swings from the rest
//! pose through the control puck's home at the joint-speed limits, over stick tilts -20..30 deg,
//! blade heights and blade rise slopes 0..0.3): the largest single-shot travel of the target
//! puck from (1.2, 0) m is **0.875 m** (to 2.08 m, zone 2); the same strikes push a target puck
//! resting at 1.8 / 1.9 / 2.0 / 2.1 m to at most 2.34 / 2.38 / 2.42 / 2.47 m, into zone 3.
//! The hardest shot hits the control puck at the speed limit, so no other swing can do much
//! better.

mod arm;
pub mod assets;
pub mod camera;
pub mod config;
pub mod error;
pub mod msg;
pub mod node;
#[cfg(feature = "ros")]
pub mod ros;
pub mod world;

pub use camera::{CameraScene, DepthCamera, NoiseModel, Roi, SceneBox};
pub use config::SimulatorConfig;
pub use error::SimError;
pub use world::{HockeyWorld, PuckEnd, PuckSample, SimulatedStrike, StrikeEnd};
