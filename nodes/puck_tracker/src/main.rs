//! The `puck_tracker` ROS 2 node: depth images + camera_info in, puck positions out. See the
//! `puck_tracker::ros` and `puck_tracker::adapter` modules.
//!
//! ```text
//! puck_tracker --ros-args -r depth/image_raw:=/kinect/depth/image_raw \
//!     -r depth/camera_info:=/kinect/depth/camera_info --params-file params.yaml
//! ```

use std::process::ExitCode;

use ros_common::{RosArgs, RosNode, shutdown_signal};

async fn run(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    if own_args.len() > 1 {
        log::warn!(
            "puck_tracker: ignoring non-ROS arguments {:?} (put options after --ros-args)",
            &own_args[1..]
        );
    }
    let mut node = RosNode::builder("puck_tracker").args(ros_args).build()?;
    let task = puck_tracker::ros::start(&mut node)?;
    let fqn = node.fully_qualified_name();
    log::info!("{fqn}: running in domain {}", node.domain_id());
    let signal = shutdown_signal().await?;
    log::info!("{fqn}: {signal}, shutting down");
    task.abort();
    let _ = task.await;
    node.shutdown().await;
    Ok(())
}

fn main() -> ExitCode {
    ros_common::node_main("puck_tracker", &["puck_tracker"], run)
}
