//! The DDS runner (feature `ros`): subscribes the parameters, `/joint_states` and the safety
//! stop, feeds them to an [`ExecutorNode`] and publishes what it answers. All decisions are in
//! [`crate::node`].
//!
//! | topic (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `/learner/primitive_parameters` (subscribed) | hockey_msgs/PrimitiveParameters | `commands()` |
//! | `/joint_states` (subscribed) | sensor_msgs/JointState | `sensor_data()` |
//! | `~/safety_stop` (subscribed) | std_msgs/Bool | `safety_stop()` (every writer matches), latched in `safety_stop_file` |
//! | `/joint_trajectory_controller/joint_trajectory` | trajectory_msgs/JointTrajectory | `reliable(10)` |
//! | `~/status` | hockey_msgs/ExecutorStatus | `results()` |

use std::path::Path;
use std::time::Duration;

use anyhow::Context;
use futures::StreamExt;
use hockey_msgs::msg::{ExecutorStatus, PrimitiveParameters};
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use ros_common::ros2_client::Publisher;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};

use crate::SafetyLatch;
use crate::msg::Bool;
use crate::node::{
    Arrival, CommandHold, Config, Contact, DEFAULT_PARAMS, ExecutorNode, JOINT_STATES_TOPIC,
    NODE_NAME, PARAMETERS_TOPIC, Released, Response, SAFETY_STOP_TOPIC, STATUS_TOPIC,
    TRAJECTORY_TOPIC,
};

/// How often a held command checks whether it can be answered.
const HELD_POLL: Duration = Duration::from_millis(20);

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): on the embedded defaults until Ctrl-C or
/// SIGTERM.
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// The text of `path`, or `embedded` when `path` is empty.
fn read_or(path: &str, embedded: &'static str, what: &str) -> anyhow::Result<String> {
    if path.is_empty() {
        return Ok(embedded.to_owned());
    }
    std::fs::read_to_string(Path::new(path)).with_context(|| format!("reading {what} {path}"))
}

/// Reads the node's parameters and files, creates its subscriptions and publishers on `node`,
/// and spawns the task that runs the executor on the current tokio runtime. Abort the returned
/// task (it owns the publishers and subscriptions) before shutting `node` down.
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    // Commands written before this moment (by the DDS source clock), before the subscription
    // existed, are stale; see below. Taken later, it refused a live first command sent while the
    // node was being set up.
    let started_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX));
    let params: Config = node.config()?;
    let urdf = read_or(
        &params.robot_description_file,
        robot_model::assets::URDF,
        "robot_description_file",
    )?;
    let demonstration = read_or(
        &params.demonstration_file,
        robot_model::assets::DEMONSTRATION,
        "demonstration_file",
    )?;
    let mut logic = ExecutorNode::from_texts(&params, &urdf, &demonstration)?;
    let fqn = node.fully_qualified_name();
    let latch = SafetyLatch::from_parameter(
        &params.safety_stop_file,
        node.names().node_name(),
        std::env::var_os("ROS_HOME"),
        std::env::var_os("HOME"),
    )?;
    // Read before anything is subscribed: a stop engaged before a restart holds from the start.
    let latched = latch.load().unwrap_or_else(|e| {
        log::error!("{fqn}: {e}: the safety stop starts ENGAGED");
        true
    });
    let initial_stop = latched.then(|| logic.on_safety_stop(true)).flatten();
    if latched {
        log::warn!(
            "{fqn}: safety stop ENGAGED (latched in {}): publish {{data: false}} on {} to release",
            latch.path().display(),
            node.names().resolve_topic(SAFETY_STOP_TOPIC)?
        );
    }
    let names = node.names();
    log::info!(
        "{fqn}: {} + {} -> {} ({:?} limits, {} s strikes at {} Hz), status {}, safety stop {}",
        names.resolve_topic(PARAMETERS_TOPIC)?,
        names.resolve_topic(JOINT_STATES_TOPIC)?,
        names.resolve_topic(TRAJECTORY_TOPIC)?,
        params.limit_mode,
        logic.planner().duration(),
        params.rate_hz,
        names.resolve_topic(STATUS_TOPIC)?,
        names.resolve_topic(SAFETY_STOP_TOPIC)?,
    );
    let parameters =
        node.create_subscription::<PrimitiveParameters>(PARAMETERS_TOPIC, &qos::commands())?;
    let joint_states =
        node.create_subscription::<JointState>(JOINT_STATES_TOPIC, &qos::sensor_data())?;
    let safety = node.create_subscription::<Bool>(SAFETY_STOP_TOPIC, &qos::safety_stop())?;
    let arm = node.create_publisher::<JointTrajectory>(TRAJECTORY_TOPIC, &qos::reliable(10))?;
    let status = node.create_publisher::<ExecutorStatus>(STATUS_TOPIC, &qos::results())?;
    let clock = node.clock();
    Ok(tokio::spawn(async move {
        let parameter_stream = parameters.async_stream();
        let joint_state_stream = joint_states.async_stream();
        let safety_stream = safety.async_stream();
        futures::pin_mut!(parameter_stream, joint_state_stream, safety_stream);
        let send = |trajectory: JointTrajectory| {
            if let Err(e) = arm.publish(trajectory) {
                log::error!("{fqn}: publishing {TRAJECTORY_TOPIC}: {e:?}");
            }
        };
        if let Some(stop) = initial_stop {
            send(stop);
        }
        // A command that came before the first contact with the arm, both ways.
        let mut hold = CommandHold::default();
        let contact = |logic: &ExecutorNode| Contact {
            heard_the_arm: logic.has_heard_the_arm(),
            writer_matched: arm.has_matched_subscription(),
        };
        let now = || tokio::time::Instant::now().into_std();
        loop {
            // Set by the branches after which a held command may be answerable (checked only
            // while one is held: joint states come at 100 Hz).
            let mut check_held = false;
            tokio::select! {
                // The safety stop first, then the freshest joint state before a plan.
                biased;
                stop = safety_stream.next() => match stop {
                    Some(Ok((Bool { data }, _))) => {
                        let changed = data != logic.safety_stop_engaged();
                        // Halt first, then record: the arm must not wait for the disk.
                        if let Some(stop) = logic.on_safety_stop(data) {
                            send(stop);
                        }
                        if changed {
                            log::warn!(
                                "{fqn}: safety stop {}",
                                if data { "ENGAGED: arm stopped" } else { "released" }
                            );
                            if let Err(e) = latch.store(data) {
                                log::error!("{fqn}: {e}: a restarted executor may not know it");
                            }
                        }
                    }
                    Some(Err(e)) => log::warn!("{fqn}: reading {SAFETY_STOP_TOPIC}: {e:?}"),
                    None => break,
                },
                state = joint_state_stream.next() => match state {
                    Some(Ok((state, _))) => {
                        if let Some(news) = logic.on_joint_state(&state) {
                            log::info!("{fqn}: {news}");
                        }
                        check_held = true;
                    }
                    Some(Err(e)) => log::warn!("{fqn}: reading {JOINT_STATES_TOPIC}: {e:?}"),
                    None => break,
                },
                message = ros_common::next_sample(&mut parameter_stream, &parameters) => match message {
                    Some(Ok((message, info))) => {
                        let sent_ns = info.source_timestamp().map(|t| t.to_nanos());
                        match logic.on_arrival(sent_ns, started_ns) {
                            Arrival::Stale => log::warn!(
                                "{fqn}: episode {} step {}: sent before this executor started: \
                                 ignored as stale",
                                message.episode,
                                message.step
                            ),
                            Arrival::HoldForArm | Arrival::Answer => {
                                if let Some(message) = hold.on_command(message, contact(&logic), now()) {
                                    answer(&fqn, &mut logic, &message, &clock, &send, &status);
                                }
                            }
                        }
                    }
                    Some(Err(e)) => log::warn!("{fqn}: reading {PARAMETERS_TOPIC}: {e:?}"),
                    None => break,
                },
                // The writer's match has no event of its own here: polled.
                _ = tokio::time::sleep(HELD_POLL), if hold.is_holding() => check_held = true,
            }
            if check_held
                && hold.is_holding()
                && let Some(Released { command, no_reader }) = hold.release(contact(&logic), now())
            {
                if no_reader {
                    log::warn!(
                        "{fqn}: nothing subscribes to {TRAJECTORY_TOPIC} yet: the trajectory \
                         may reach no arm"
                    );
                }
                answer(&fqn, &mut logic, &command, &clock, &send, &status);
            }
        }
        log::info!("{fqn}: a subscription stream ended, executor stopped");
        Ok(())
    }))
}

/// Answers one parameters message: the trajectory first, then the status; logs every clamp
/// and reject.
fn answer(
    fqn: &str,
    logic: &mut ExecutorNode,
    message: &PrimitiveParameters,
    clock: &std::sync::Arc<dyn ros_common::Clock>,
    send: &impl Fn(JointTrajectory),
    status: &Publisher<ExecutorStatus>,
) {
    match logic.on_parameters(message, clock.now()) {
        Response::Duplicate { episode, step } => {
            log::info!(
                "{fqn}: episode {episode} step {step} is at or before the last answered, or \
                 implausibly far ahead: ignored"
            );
        }
        Response::Answer {
            trajectory,
            status: answer,
        } => {
            let (episode, step) = (answer.episode, answer.step);
            match answer.status {
                ExecutorStatus::STATUS_REJECTED => {
                    log::warn!(
                        "{fqn}: episode {episode} step {step} REJECTED: {}",
                        answer.reason
                    );
                }
                // Routine with limit_mode clamp (most learned strikes are slowed down a
                // little): per strike detail, on /dmp_executor/status too.
                ExecutorStatus::STATUS_CLAMPED => {
                    log::debug!(
                        "{fqn}: episode {episode} step {step} CLAMPED: {}",
                        answer.reason
                    );
                }
                _ => log::debug!("{fqn}: episode {episode} step {step} accepted"),
            }
            if let Some(trajectory) = trajectory {
                send(trajectory);
            }
            if let Err(e) = status.publish(answer) {
                log::error!("{fqn}: publishing {STATUS_TOPIC}: {e:?}");
            }
        }
    }
}
