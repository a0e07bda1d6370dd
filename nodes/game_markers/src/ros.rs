//! The DDS runner (feature `ros`): subscribes the pucks, decisions and results of the node set,
//! feeds them to a [`GameMarkers`] and publishes what it returns. All decisions are in
//! [`crate::node`].
//!
//! | topic (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `/simulator/target_puck`, `/simulator/control_puck` (subscribed) | geometry_msgs/PointStamped | `reliable(1000)` (see below) |
//! | `/puck_tracker/target_puck`, `/puck_tracker/control_puck` (subscribed) | geometry_msgs/PointStamped | `sensor_data()` |
//! | `/episode_manager/decision_request` (subscribed) | hockey_msgs/DecisionRequest | `commands()` |
//! | `/episode_manager/strike_result` (subscribed) | hockey_msgs/StrikeResult | `results()` |
//! | `/episode_manager/episode_result` (subscribed) | hockey_msgs/EpisodeResult | `results()` |
//! | `~/markers` = `/game_markers/markers` | visualization_msgs/MarkerArray | `reliable(10)` |
//! | `/tf` (the pucks' frames) | tf2_msgs/TFMessage | `reliable(100)` (tf2's) |
//!
//! The simulator's pucks are read reliably: it sends a strike's samples in one burst, and a
//! best-effort reader that loses the last datagrams of a burst (a full socket buffer on a busy
//! machine) draws the path ending where the puck was still moving, 10-20 cm short of where it
//! came to rest. The simulator's writer is reliable and keeps its last 1000 samples (several
//! strikes' bursts), and so does this reader, so every sample of a strike is repaired even when
//! the next episode's have been sent meanwhile. The tracker's pucks stay best effort: a camera pipeline swapped in
//! for it may publish best effort, and a reliable reader would not match it.

use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, StrikeResult};
use hockey_msgs::tf2_msgs::TFMessage;
use hockey_msgs::visualization_msgs::MarkerArray;
use ros_common::ros2_client::Publisher;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, next_sample, qos};

use crate::node::{
    Config, DEFAULT_PARAMS, GameMarkers, Geometry, InputProblem, MAX_PENDING, NODE_NAME, Output,
    Puck, Source,
};

/// The markers (published).
pub const MARKERS_TOPIC: &str = "~/markers";
/// The pucks' frames (published).
pub const TF_TOPIC: &str = "/tf";
/// The simulator's pucks (subscribed).
pub const TRUTH_TOPICS: [&str; 2] = ["/simulator/target_puck", "/simulator/control_puck"];
/// The tracker's pucks (subscribed).
pub const TRACKED_TOPICS: [&str; 2] = ["/puck_tracker/target_puck", "/puck_tracker/control_puck"];
/// The manager's decision requests (subscribed).
pub const DECISION_TOPIC: &str = "/episode_manager/decision_request";
/// The manager's strike results (subscribed).
pub const STRIKE_TOPIC: &str = "/episode_manager/strike_result";
/// The manager's episode results (subscribed).
pub const EPISODE_TOPIC: &str = "/episode_manager/episode_result";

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

struct Publishers {
    fqn: String,
    markers: Publisher<MarkerArray>,
    tf: Publisher<TFMessage>,
}

impl Publishers {
    async fn send(&self, what: &str, outcome: Result<Output, InputProblem>) {
        match outcome {
            Ok(output) => {
                if output.published_early > 0 {
                    log::warn!(
                        "{}: {} array(s) published before the path source's pucks reached \
                         them ({MAX_PENDING} were waiting): their pucks and path may end short",
                        self.fqn,
                        output.published_early
                    );
                }
                if let Some(tf) = output.tf
                    && let Err(e) = self.tf.async_publish(tf).await
                {
                    log::warn!("{}: publishing {TF_TOPIC}: {e:?}", self.fqn);
                }
                for markers in output.markers {
                    if let Err(e) = self.markers.async_publish(markers).await {
                        log::warn!("{}: publishing {MARKERS_TOPIC}: {e:?}", self.fqn);
                    }
                }
            }
            Err(problem) => log::warn!("{}: {what}: {problem}", self.fqn),
        }
    }
}

/// Reads the parameters and the world's geometry, creates the endpoints on `node` and spawns
/// the task that runs [`GameMarkers`] (it owns the endpoints: abort it before shutting `node`
/// down).
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let geometry = Geometry::load(&config.world_params_file)?;
    let mut logic = GameMarkers::new(config, geometry)?;
    let fqn = node.fully_qualified_name();
    let sensor = qos::sensor_data();
    let truth = qos::reliable(simulator::node::PUCK_HISTORY_DEPTH);
    let [truth_target, truth_control] =
        TRUTH_TOPICS.map(|topic| node.create_subscription::<PointStamped>(topic, &truth));
    let [tracked_target, tracked_control] =
        TRACKED_TOPICS.map(|topic| node.create_subscription::<PointStamped>(topic, &sensor));
    let (truth_target, truth_control) = (truth_target?, truth_control?);
    let (tracked_target, tracked_control) = (tracked_target?, tracked_control?);
    let decisions =
        node.create_subscription::<DecisionRequest>(DECISION_TOPIC, &qos::commands())?;
    let strikes = node.create_subscription::<StrikeResult>(STRIKE_TOPIC, &qos::results())?;
    let episodes = node.create_subscription::<EpisodeResult>(EPISODE_TOPIC, &qos::results())?;
    let publishers = Publishers {
        fqn: fqn.clone(),
        markers: node.create_publisher::<MarkerArray>(MARKERS_TOPIC, &qos::reliable(10))?,
        tf: node.create_publisher::<TFMessage>(TF_TOPIC, &qos::reliable(100))?,
    };
    let zones = &logic.geometry().zones;
    log::info!(
        "{fqn}: zones {:?} m around {:?}, markers on {}",
        zones.edges_m,
        zones.base_xy_m,
        node.names().resolve_topic(MARKERS_TOPIC)?
    );
    Ok(tokio::spawn(async move {
        let streams = (
            truth_target.async_stream(),
            truth_control.async_stream(),
            tracked_target.async_stream(),
            tracked_control.async_stream(),
            decisions.async_stream(),
            strikes.async_stream(),
            episodes.async_stream(),
        );
        let (s0, s1, s2, s3, s4, s5, s6) = streams;
        futures::pin_mut!(s0, s1, s2, s3, s4, s5, s6);
        loop {
            tokio::select! {
                // In the order the node set sends them when several wait: the pucks (the
                // manager decided on them), the results, then the next decision (an episode's
                // result is sent before the next episode's first decision).
                biased;
                m = next_sample(&mut s0, &truth_target) => match m {
                    Some(Ok((m, _))) => publishers.send(TRUTH_TOPICS[0], logic.on_puck(Puck::Target, Source::Simulator, &m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {}: {e:?}", TRUTH_TOPICS[0]),
                    None => break,
                },
                m = next_sample(&mut s1, &truth_control) => match m {
                    Some(Ok((m, _))) => publishers.send(TRUTH_TOPICS[1], logic.on_puck(Puck::Control, Source::Simulator, &m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {}: {e:?}", TRUTH_TOPICS[1]),
                    None => break,
                },
                m = next_sample(&mut s2, &tracked_target) => match m {
                    Some(Ok((m, _))) => publishers.send(TRACKED_TOPICS[0], logic.on_puck(Puck::Target, Source::Tracker, &m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {}: {e:?}", TRACKED_TOPICS[0]),
                    None => break,
                },
                m = next_sample(&mut s3, &tracked_control) => match m {
                    Some(Ok((m, _))) => publishers.send(TRACKED_TOPICS[1], logic.on_puck(Puck::Control, Source::Tracker, &m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {}: {e:?}", TRACKED_TOPICS[1]),
                    None => break,
                },
                m = next_sample(&mut s5, &strikes) => match m {
                    Some(Ok((m, _))) => publishers.send(STRIKE_TOPIC, logic.on_strike(&m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {STRIKE_TOPIC}: {e:?}"),
                    None => break,
                },
                m = next_sample(&mut s6, &episodes) => match m {
                    Some(Ok((m, _))) => publishers.send(EPISODE_TOPIC, logic.on_episode(&m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {EPISODE_TOPIC}: {e:?}"),
                    None => break,
                },
                m = next_sample(&mut s4, &decisions) => match m {
                    Some(Ok((m, _))) => publishers.send(DECISION_TOPIC, logic.on_decision(&m)).await,
                    Some(Err(e)) => log::warn!("{fqn}: reading {DECISION_TOPIC}: {e:?}"),
                    None => break,
                },
            }
        }
        log::info!("{fqn}: a subscription stream ended, markers stopped");
        Ok(())
    }))
}
