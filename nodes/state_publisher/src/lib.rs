//! The robot as RViz and Foxglove show it: what ROS 2's `robot_state_publisher` does, on the
//! project's own kinematics (`robot_model`, which reads `urdf/`).
//!
//! - `/robot_description` (`std_msgs/String`, reliable, transient local): the URDF text, as
//!   `robot_state_publisher` serves it (RViz's RobotModel display reads it from there);
//! - `/tf` (`tf2_msgs/TFMessage`): one transform per moving joint of the URDF (parent link ->
//!   child link), for every joint state, stamped with the joint state's stamp;
//! - `/tf_static` (transient local, as tf2's static broadcaster): every fixed joint of the URDF
//!   (floor, pedestal, robot base, stick), the depth camera's optical frame in `world` and the
//!   tracker's base frame (`base_link`, the same frame as `world`).
//!
//! [`node`] holds the logic without DDS ([`StatePublisher`]: joint state in, transforms out);
//! `ros` (feature `ros`, default) is the DDS runner, the `state_publisher` binary its `main`.

pub mod node;
#[cfg(feature = "ros")]
pub mod ros;

pub use node::{CameraFrameConfig, ConfigError, JointStateProblem, StatePublisher};
