//! The DDS runner (feature `ros`): publishes the robot description and the static transforms
//! once at start, then one `/tf` message per joint state. All decisions are in [`crate::node`].
//!
//! | topic | type | QoS |
//! |---|---|---|
//! | `/joint_states` (subscribed) | sensor_msgs/JointState | `sensor_data()` (matches every writer) |
//! | `/robot_description` | std_msgs/String | `commands()`: reliable, transient local, keep-last 1 (robot_state_publisher's) |
//! | `/tf` | tf2_msgs/TFMessage | `reliable(100)`: tf2's `DynamicBroadcasterQoS` |
//! | `/tf_static` | tf2_msgs/TFMessage | `commands()`: tf2's `StaticBroadcasterQoS` (reliable, transient local, keep-last 1) |

use std::path::Path;

use anyhow::Context;
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::std_msgs::String as StringMsg;
use hockey_msgs::tf2_msgs::TFMessage;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};

use crate::node::{Config, DEFAULT_PARAMS, NODE_NAME, StatePublisher};

/// The joint states (subscribed).
pub const JOINT_STATES_TOPIC: &str = "/joint_states";
/// The URDF (published once, transient local).
pub const ROBOT_DESCRIPTION_TOPIC: &str = "/robot_description";
/// The moving joints' transforms.
pub const TF_TOPIC: &str = "/tf";
/// The fixed transforms (published once, transient local).
pub const TF_STATIC_TOPIC: &str = "/tf_static";
/// tf2's history depth of `/tf`.
pub const TF_DEPTH: usize = 100;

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

/// Reads the parameters and the URDF, publishes `/robot_description` and `/tf_static`, and
/// spawns the task that turns joint states into `/tf` (it owns the endpoints: abort it before
/// shutting `node` down).
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let description = if config.robot_description_file.is_empty() {
        robot_model::assets::URDF.to_owned()
    } else {
        let path = Path::new(&config.robot_description_file);
        std::fs::read_to_string(path)
            .with_context(|| format!("reading robot_description_file {}", path.display()))?
    };
    let mut logic = StatePublisher::new(description, config)?;
    let fqn = node.fully_qualified_name();
    let joint_states =
        node.create_subscription::<JointState>(JOINT_STATES_TOPIC, &qos::sensor_data())?;
    let description =
        node.create_publisher::<StringMsg>(ROBOT_DESCRIPTION_TOPIC, &qos::commands())?;
    let tf_static = node.create_publisher::<TFMessage>(TF_STATIC_TOPIC, &qos::commands())?;
    let tf = node.create_publisher::<TFMessage>(TF_TOPIC, &qos::reliable(TF_DEPTH))?;
    let statics = logic.static_transforms(node.clock().now());
    log::info!(
        "{fqn}: {} -> {TF_TOPIC}; {} static transforms, the URDF on {ROBOT_DESCRIPTION_TOPIC}",
        node.names().resolve_topic(JOINT_STATES_TOPIC)?,
        statics.transforms.len()
    );
    description
        .publish(logic.robot_description())
        .map_err(|e| anyhow::anyhow!("publishing {ROBOT_DESCRIPTION_TOPIC}: {e:?}"))?;
    tf_static
        .publish(statics)
        .map_err(|e| anyhow::anyhow!("publishing {TF_STATIC_TOPIC}: {e:?}"))?;
    Ok(tokio::spawn(async move {
        // Kept for late joiners (transient local) while the node runs.
        let _latched = (description, tf_static);
        let stream = joint_states.async_stream();
        futures::pin_mut!(stream);
        while let Some(sample) = ros_common::next_sample(&mut stream, &joint_states).await {
            match sample {
                Ok((state, _)) => match logic.on_joint_state(&state) {
                    Ok(Some(message)) => {
                        if let Err(e) = tf.async_publish(message).await {
                            log::warn!("{fqn}: publishing {TF_TOPIC}: {e:?}");
                        }
                    }
                    Ok(None) => {}
                    Err(problem) => log::warn!("{fqn}: {problem}"),
                },
                Err(e) => log::warn!("{fqn}: reading {JOINT_STATES_TOPIC}: {e:?}"),
            }
        }
        log::info!("{fqn}: the joint state stream ended");
        Ok(())
    }))
}
