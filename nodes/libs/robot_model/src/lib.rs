//! The hockey robot of hockey-hireps (Daniel et al., ICRA 2013) without physics and without
//! DDS: what the planner, the learner's checks, the episode manager and the puck tracker need to
//! know about the robot and the task, shared with the simulator crate (which adds the rapier3d
//! physics and the depth rendering).
//!
//! - [`RobotModel`]: a KUKA LWR 4+ with a hockey stick, read from `urdf/lwr4plus_hockey.urdf`:
//!   the URDF chain, limits and forward kinematics (on nalgebra) ([`kinematics`]).
//! - [`ArmTrajectory`]: a timed joint trajectory, validated (finite, 7 joints, increasing
//!   times, URDF limits) ([`trajectory`]).
//! - [`Demonstration`]: the recorded hitting motion `params/demonstration.csv` and its omega
//!   ([`demonstration`]).
//! - [`reward`]: the task's rewards as pure functions, and the reward zones.
//! - [`PlayArea`]: the rectangle a puck must stay in to be in play ([`area`]).
//! - [`TrajectoryArm`]: the seam where a real arm replaces the simulator ([`arm`]).
//! - [`camera`]: the Kinect v1 model: intrinsics ([`CameraIntrinsics`]) and the default pose above
//!   the floor.
//! - [`assets`]: the URDF and the demonstration, compiled in.
//! - [`ModelError`]: the one error type.

pub mod area;
pub mod arm;
pub mod assets;
pub mod camera;
pub mod demonstration;
pub mod error;
pub mod kinematics;
pub mod reward;
pub mod trajectory;

pub use area::PlayArea;
pub use arm::TrajectoryArm;
pub use camera::CameraIntrinsics;
pub use demonstration::Demonstration;
pub use error::ModelError;
pub use kinematics::{JOINT_COUNT, JointVector, RobotModel, TreeJoint};
pub use trajectory::ArmTrajectory;
