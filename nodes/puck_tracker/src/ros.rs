//! The DDS runner (feature `ros`): subscribes the depth image and camera_info, feeds them to a
//! [`TrackerNode`] and publishes its points. All decisions are in [`crate::node`].
//!
//! | topic (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `depth/image_raw` (subscribed) | sensor_msgs/Image, 16UC1 or 32FC1 | `sensor_data()` |
//! | `depth/camera_info` (subscribed) | sensor_msgs/CameraInfo | `sensor_data()` |
//! | `~/target_puck`, `~/control_puck` | geometry_msgs/PointStamped, only when visible | `reliable(10)` |
//! | `~/status` (if `publish_status`) | std_msgs/String, when a puck is not visible | `reliable(10)` |

use futures::StreamExt;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::sensor_msgs::{CameraInfo, Image};
use hockey_msgs::std_msgs::String as StringMsg;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};

use crate::node::{
    CAMERA_INFO_TOPIC, CONTROL_TOPIC, Config, DEFAULT_PARAMS, IMAGE_TOPIC, NODE_NAME, STATUS_TOPIC,
    TARGET_TOPIC, Topic, TrackerNode, WarnThrottle,
};

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): until Ctrl-C or SIGTERM.
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// Reads the node's parameters, creates its subscriptions and publishers on `node`, and spawns
/// the task that runs the tracker on the current tokio runtime. Abort the returned task (it
/// owns the publishers and subscriptions) before shutting `node` down.
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let publish_status = config.publish_status;
    let mut logic = TrackerNode::new(config)?;
    let fqn = node.fully_qualified_name();
    let names = node.names();
    let pose = logic.camera_pose();
    let (t, q) = (pose.translation.vector, pose.rotation.coords);
    log::info!(
        "{fqn}: depth {} + {} -> {}, {} (frame '{}'), camera at [{:.3}, {:.3}, {:.3}] m, \
         orientation xyzw [{:.4}, {:.4}, {:.4}, {:.4}]",
        names.resolve_topic(IMAGE_TOPIC)?,
        names.resolve_topic(CAMERA_INFO_TOPIC)?,
        names.resolve_topic(TARGET_TOPIC)?,
        names.resolve_topic(CONTROL_TOPIC)?,
        logic.config().base_frame_id,
        t.x,
        t.y,
        t.z,
        q.x,
        q.y,
        q.z,
        q.w,
    );
    let images = node.create_subscription::<Image>(IMAGE_TOPIC, &qos::sensor_data())?;
    let infos = node.create_subscription::<CameraInfo>(CAMERA_INFO_TOPIC, &qos::sensor_data())?;
    let target = node.create_publisher::<PointStamped>(TARGET_TOPIC, &qos::reliable(10))?;
    let control = node.create_publisher::<PointStamped>(CONTROL_TOPIC, &qos::reliable(10))?;
    let status = if publish_status {
        Some(node.create_publisher::<StringMsg>(STATUS_TOPIC, &qos::reliable(10))?)
    } else {
        None
    };
    Ok(tokio::spawn(async move {
        let image_stream = images.async_stream();
        let info_stream = infos.async_stream();
        futures::pin_mut!(image_stream, info_stream);
        let mut throttle = WarnThrottle::default();
        let warn = |problem: &crate::node::FrameProblem, throttle: &mut WarnThrottle| {
            if throttle.should_log(problem) {
                log::warn!("{fqn}: {problem}");
            }
        };
        loop {
            tokio::select! {
                // camera_info first, so that it is in use before a frame that came with it.
                biased;
                info = info_stream.next() => match info {
                    Some(Ok((info, _))) => match logic.on_camera_info(&info) {
                        Ok(changed) => {
                            throttle.camera_info_arrived();
                            if changed {
                                log::info!("{fqn}: camera intrinsics {:?}", logic.intrinsics());
                            }
                        }
                        Err(problem) => warn(&problem, &mut throttle),
                    },
                    Some(Err(e)) => log::warn!("{fqn}: reading camera_info: {e:?}"),
                    None => break,
                },
                image = image_stream.next() => match image {
                    Some(Ok((image, _))) => match logic.on_image(&image) {
                        Ok(output) => {
                            for (topic, point) in output.points {
                                let publisher = match topic {
                                    Topic::TargetPuck => &target,
                                    Topic::ControlPuck => &control,
                                };
                                if let Err(e) = publisher.publish(point) {
                                    log::warn!("{fqn}: publishing {}: {e:?}", topic.name());
                                }
                            }
                            if let (Some(publisher), Some(text)) = (&status, output.status)
                                && let Err(e) = publisher.publish(StringMsg { data: text })
                            {
                                log::warn!("{fqn}: publishing {STATUS_TOPIC}: {e:?}");
                            }
                        }
                        Err(problem) => warn(&problem, &mut throttle),
                    },
                    Some(Err(e)) => log::warn!("{fqn}: reading depth image: {e:?}"),
                    None => break,
                },
            }
        }
        log::info!("{fqn}: a subscription stream ended, tracker stopped");
        Ok(())
    }))
}
