//! The `learner` ROS 2 node: decision requests and episode results of the episode manager in,
//! primitive parameters and learner statuses out. See the `learner::node` and `learner::ros`
//! modules; the parameters and their defaults are in params/learner.yaml (compiled in).
//!
//! ```text
//! learner --ros-args -p algorithm:=episodic -p seed:=3 -p checkpoint_dir:=runs/learner
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main("learner", &["learner"], learner::ros::run_node)
}
