//! The `state_publisher` ROS 2 node: `/joint_states` in, `/tf`, `/tf_static` and
//! `/robot_description` out (see the `state_publisher::ros` and `state_publisher::node`
//! modules).
//!
//! ```text
//! state_publisher --ros-args -p use_sim_time:=true
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main(
        "state_publisher",
        &["state_publisher"],
        state_publisher::ros::run_node,
    )
}
