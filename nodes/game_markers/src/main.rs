//! The `game_markers` ROS 2 node: pucks, strike and episode results in, a MarkerArray and the
//! pucks' tf frames out (see the `game_markers::ros` and `game_markers::node` modules).
//!
//! ```text
//! game_markers --ros-args -p use_sim_time:=true
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main(
        "game_markers",
        &["game_markers"],
        game_markers::ros::run_node,
    )
}
