//! The `puck_tracker` ROS 2 node: depth images + camera_info in, puck positions out. See the
//! `puck_tracker::ros` and `puck_tracker::node` modules.
//!
//! ```text
//! puck_tracker --ros-args -r depth/image_raw:=/kinect/depth/image_raw \
//!     -r depth/camera_info:=/kinect/depth/camera_info --params-file params.yaml
//! ```

fn main() -> std::process::ExitCode {
    ros_common::node_main(
        "puck_tracker",
        &["puck_tracker"],
        puck_tracker::ros::run_node,
    )
}
