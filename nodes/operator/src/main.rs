//! The `operator` ROS 2 node: `/operator/reset_puck` answered by a person at the robot (see
//! the `operator::ros` and `operator::node` modules).
//!
//! ```text
//! operator --ros-args -p world_params_file:=params/simulator.yaml
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main("operator", &["operator"], operator::ros::run_node)
}
