//! The DDS runner (feature `ros`): serves `~/reset_puck`, runs each trajectory from the arm
//! topic as one strike, and publishes what [`SimulatorNode`] returns. All decisions are in
//! [`crate::node`].
//!
//! | name (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `/joint_trajectory_controller/joint_trajectory` (subscribed) | trajectory_msgs/JointTrajectory | `reliable(10)` |
//! | `/clock` | rosgraph_msgs/Clock | `clock()` |
//! | `/joint_states` | sensor_msgs/JointState | `reliable(10)` |
//! | `~/target_puck`, `~/control_puck` | geometry_msgs/PointStamped | `reliable(PUCK_HISTORY_DEPTH)` = `reliable(1000)` |
//! | `~/strike_result` | hockey_msgs/StrikeResult | `results()` |
//! | `depth/image_raw`, `depth/camera_info` (with `publish_depth`) | sensor_msgs/Image 16UC1, CameraInfo | `sensor_data()` |
//! | `~/reset_puck` (served) | hockey_msgs/srv/ResetPuck | `reliable(10)` |
//!
//! One task does everything, so requests and trajectories are handled one at a time, each
//! trajectory in arrival order; a strike (or a reset) runs on tokio's blocking pool so that it
//! does not stall the runtime's workers. The simulator is the clock source: it never follows
//! `use_sim_time`.

use std::time::Duration;

use anyhow::Context as _;
use hockey_msgs::RosMessage;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::StrikeResult;
use hockey_msgs::rosgraph_msgs::Clock;
use hockey_msgs::sensor_msgs::{CameraInfo, Image, JointState};
use hockey_msgs::srv::ResetPuck;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use ros_common::ros2_client::Publisher;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, qos, service};

use crate::node::{
    ARM_TOPIC, CAMERA_INFO_TOPIC, CLOCK_TOPIC, CONTROL_TOPIC, Config, DEFAULT_PARAMS, IMAGE_TOPIC,
    JOINT_STATES_TOPIC, NODE_NAME, PUCK_HISTORY_DEPTH, Publication, RESET_SERVICE,
    STRIKE_RESULT_TOPIC, SimulatorNode, TARGET_TOPIC,
};

/// One publisher per output topic (the depth pair only with `publish_depth`).
struct Publishers {
    fqn: String,
    clock: Publisher<Clock>,
    joint_states: Publisher<JointState>,
    target: Publisher<PointStamped>,
    control: Publisher<PointStamped>,
    strike_result: Publisher<StrikeResult>,
    depth: Option<(Publisher<CameraInfo>, Publisher<Image>)>,
}

impl Publishers {
    fn new(node: &mut RosNode, publish_depth: bool) -> ros_common::Result<Self> {
        let depth = if publish_depth {
            Some((
                node.create_publisher(CAMERA_INFO_TOPIC, &qos::sensor_data())?,
                node.create_publisher(IMAGE_TOPIC, &qos::sensor_data())?,
            ))
        } else {
            None
        };
        Ok(Self {
            fqn: node.fully_qualified_name(),
            clock: node.create_publisher(CLOCK_TOPIC, &qos::clock())?,
            joint_states: node.create_publisher(JOINT_STATES_TOPIC, &qos::reliable(10))?,
            target: node.create_publisher(TARGET_TOPIC, &qos::reliable(PUCK_HISTORY_DEPTH))?,
            control: node.create_publisher(CONTROL_TOPIC, &qos::reliable(PUCK_HISTORY_DEPTH))?,
            strike_result: node.create_publisher(STRIKE_RESULT_TOPIC, &qos::results())?,
            depth,
        })
    }

    async fn send<M: RosMessage + std::fmt::Debug>(
        &self,
        publisher: &Publisher<M>,
        topic: &str,
        message: M,
    ) {
        if let Err(e) = publisher.async_publish(message).await {
            log::warn!("{}: publishing {topic}: {e:?}", self.fqn);
        }
    }

    /// Publishes in order, waiting where a reliable writer's window is full.
    async fn publish(&self, publications: Vec<Publication>) {
        for publication in publications {
            match publication {
                Publication::Clock(m) => self.send(&self.clock, CLOCK_TOPIC, m).await,
                Publication::JointState(m) => {
                    self.send(&self.joint_states, JOINT_STATES_TOPIC, m).await;
                }
                Publication::TargetPuck(m) => self.send(&self.target, TARGET_TOPIC, m).await,
                Publication::ControlPuck(m) => self.send(&self.control, CONTROL_TOPIC, m).await,
                Publication::StrikeResult(m) => {
                    self.send(&self.strike_result, STRIKE_RESULT_TOPIC, m).await;
                }
                Publication::CameraInfo(m) => {
                    if let Some((info, _)) = &self.depth {
                        self.send(info, CAMERA_INFO_TOPIC, *m).await;
                    }
                }
                Publication::DepthImage(m) => {
                    if let Some((_, image)) = &self.depth {
                        self.send(image, IMAGE_TOPIC, m).await;
                    }
                }
            }
        }
    }
}

/// Runs `work` on the logic on tokio's blocking pool and hands the logic back.
async fn off_runtime<T: Send + 'static>(
    mut logic: SimulatorNode,
    work: impl FnOnce(&mut SimulatorNode) -> T + Send + 'static,
) -> anyhow::Result<(SimulatorNode, T)> {
    tokio::task::spawn_blocking(move || {
        let output = work(&mut logic);
        (logic, output)
    })
    .await
    .context("simulation task failed")
}

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): on the embedded `params/simulator.yaml`
/// until Ctrl-C or SIGTERM.
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// Reads the node's parameters, builds the world, creates the subscription, publishers and
/// service on `node`, and spawns the task that runs the simulator on the current tokio runtime.
/// Abort the returned task (it owns the endpoints) before shutting `node` down.
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let fqn = node.fully_qualified_name();
    if node.params().use_sim_time()? {
        log::warn!("{fqn}: use_sim_time ignored: the simulator is the /clock source");
    }
    let mut logic = SimulatorNode::new(config).context("simulator parameters")?;
    // Validated by `SimulatorNode::new` (finite, 0.001..=3600 s), so this cannot panic.
    let idle_period = Duration::from_secs_f64(logic.config().idle_publish_period_s);
    let names = node.names();
    log::info!(
        "{fqn}: trajectories on {}, strike results on {}, reset service {}, depth frames {}",
        names.resolve_topic(ARM_TOPIC)?,
        names.resolve_topic(STRIKE_RESULT_TOPIC)?,
        names.resolve_service(RESET_SERVICE)?,
        if logic.config().publish_depth {
            names.resolve_topic(IMAGE_TOPIC)?
        } else {
            "off".to_owned()
        },
    );
    let trajectories =
        node.create_subscription::<JointTrajectory>(ARM_TOPIC, &qos::reliable(10))?;
    let publishers = Publishers::new(node, logic.config().publish_depth)?;
    let server = service::create_server::<ResetPuck>(node, RESET_SERVICE, &qos::reliable(10))?;
    Ok(tokio::spawn(async move {
        let stream = trajectories.async_stream();
        futures::pin_mut!(stream);
        let mut idle = tokio::time::interval(idle_period);
        idle.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            tokio::select! {
                biased;
                request = server.receive() => match request {
                    Ok((id, request)) => {
                        let outcome = off_runtime(logic, move |l| l.reset(&request)).await;
                        let output = match outcome {
                            Ok((returned, output)) => {
                                logic = returned;
                                output
                            }
                            Err(e) => {
                                log::error!("{fqn}: reset: {e:#}");
                                break;
                            }
                        };
                        if output.response.success {
                            log::debug!(
                                "{fqn}: reset: target puck at ({:.3}, {:.3}) m, t = {} ns",
                                output.response.position.x,
                                output.response.position.y,
                                logic.time_ns()
                            );
                        } else {
                            log::warn!("{fqn}: reset refused: {}", output.response.message);
                        }
                        publishers.publish(output.publications).await;
                        if let Err(e) = server.respond(id, output.response).await {
                            log::warn!("{fqn}: {e}");
                        }
                        idle.reset();
                    }
                    Err(e) => log::warn!("{fqn}: {e}"),
                },
                message = ros_common::next_sample(&mut stream, &trajectories) => match message {
                    Some(Ok((trajectory, _))) => {
                        let label = logic.next_label();
                        let outcome = off_runtime(logic, move |l| l.execute(&trajectory)).await;
                        let output = match outcome {
                            Ok((returned, output)) => {
                                logic = returned;
                                output
                            }
                            Err(e) => {
                                log::error!("{fqn}: strike: {e:#}");
                                break;
                            }
                        };
                        match &output.result {
                            Ok(result) => log::debug!(
                                "{fqn}: strike {}/{}: {:.3} s simulated, min gap {:.3} m, \
                                 target at ({:.3}, {:.3}) m",
                                label.episode,
                                label.step,
                                result.duration_s,
                                result.min_distance_m,
                                result.target_final_xy_m[0],
                                result.target_final_xy_m[1]
                            ),
                            Err(e) => log::warn!(
                                "{fqn}: strike {}/{} rejected: {e}",
                                label.episode,
                                label.step
                            ),
                        }
                        publishers.publish(output.publications).await;
                        idle.reset();
                    }
                    Some(Err(e)) => log::warn!("{fqn}: reading {ARM_TOPIC}: {e:?}"),
                    None => break,
                },
                _ = idle.tick() => publishers.publish(logic.idle_publications()).await,
            }
        }
        log::info!("{fqn}: simulator stopped");
        Ok(())
    }))
}
