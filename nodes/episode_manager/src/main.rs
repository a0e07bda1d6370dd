//! The `episode_manager` ROS 2 node: sequences the strikes of each episode over DDS (reset,
//! decision, strike, state), computes the rewards and publishes the results; exits when the
//! requested number of valid episodes is done. See `episode_manager::ros` and `docs/nodes.md`.
//!
//! ```text
//! episode_manager --ros-args -p episodes:=1500 -p seed:=0 \
//!     -r /puck_tracker/target_puck:=/simulator/target_puck
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main(
        "episode_manager",
        &["episode_manager"],
        episode_manager::ros::run_node,
    )
}
