//! The `dmp_executor` ROS 2 node: primitive parameters + `/joint_states` in, a joint trajectory
//! within the URDF limits out. See the `dmp_executor::ros` and `dmp_executor::node` modules.
//!
//! ```text
//! dmp_executor --ros-args -p limit_mode:=reject \
//!     -r /joint_trajectory_controller/joint_trajectory:=/arm/joint_trajectory
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main(
        "dmp_executor",
        &["dmp_executor"],
        dmp_executor::ros::run_node,
    )
}
