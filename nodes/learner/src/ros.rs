//! The DDS runner (feature `ros`): subscribes the episode manager's decision requests and
//! episode results, feeds them to a [`LearnerNode`] and publishes its answers and statuses.
//! All decisions are in [`crate::node`].
//!
//! | topic (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `/episode_manager/decision_request` (subscribed) | hockey_msgs/DecisionRequest | `commands()` |
//! | `/episode_manager/episode_result` (subscribed) | hockey_msgs/EpisodeResult | `results()` |
//! | `~/primitive_parameters` | hockey_msgs/PrimitiveParameters | `commands()` |
//! | `~/status` | hockey_msgs/LearnerStatus, after every policy update | `results()` |

use futures::StreamExt;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, LearnerStatus, PrimitiveParameters};
use ros_common::ros2_client::Publisher;
use ros_common::{Clock, NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};

use crate::node::{Answer, Config, DEFAULT_PARAMS, LearnerNode, NODE_NAME, NodeError};

/// Decision requests of the episode manager.
pub const DECISION_REQUEST_TOPIC: &str = "/episode_manager/decision_request";
/// Episode results of the episode manager.
pub const EPISODE_RESULT_TOPIC: &str = "/episode_manager/episode_result";
/// The answers.
pub const PRIMITIVE_PARAMETERS_TOPIC: &str = "~/primitive_parameters";
/// The health after each update.
pub const STATUS_TOPIC: &str = "~/status";

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): on the embedded defaults until Ctrl-C,
/// SIGTERM or a fatal error (its checkpoint cannot be kept).
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// Reads the node's parameters, resumes from or starts its checkpoint, creates its
/// subscriptions and publishers on `node` and spawns the task that runs the learner. The task
/// ends with an error when the node cannot go on (its checkpoint cannot be written); abort it
/// (it owns the publishers and subscriptions) before shutting `node` down.
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let fqn = node.fully_qualified_name();
    let mut logic = LearnerNode::new(config)?;
    let config = logic.config();
    let checkpoint = match config.checkpoint_path() {
        Some(path) if logic.resumed() => format!(
            "resumed from {} ({} episodes recorded, {} updates applied)",
            path.display(),
            logic.episodes_recorded(),
            logic.iteration()
        ),
        Some(path) => format!("checkpoint {}", path.display()),
        None => "no checkpoint".to_owned(),
    };
    log::info!(
        "{fqn}: {:?}, seed {}, {} strikes, options per strike {}, episodes per update {}; {} + {} -> {}, {}; {checkpoint}",
        config.algorithm,
        config.seed,
        config.steps,
        config.hireps.options,
        config.hireps.episodes_per_iteration,
        node.names().resolve_topic(DECISION_REQUEST_TOPIC)?,
        node.names().resolve_topic(EPISODE_RESULT_TOPIC)?,
        node.names().resolve_topic(PRIMITIVE_PARAMETERS_TOPIC)?,
        node.names().resolve_topic(STATUS_TOPIC)?,
    );
    let requests =
        node.create_subscription::<DecisionRequest>(DECISION_REQUEST_TOPIC, &qos::commands())?;
    let results =
        node.create_subscription::<EpisodeResult>(EPISODE_RESULT_TOPIC, &qos::results())?;
    let answers =
        node.create_publisher::<PrimitiveParameters>(PRIMITIVE_PARAMETERS_TOPIC, &qos::commands())?;
    let statuses = node.create_publisher::<LearnerStatus>(STATUS_TOPIC, &qos::results())?;
    let clock = node.clock();
    Ok(tokio::spawn(async move {
        let request_stream = requests.async_stream();
        let result_stream = results.async_stream();
        futures::pin_mut!(request_stream, result_stream);
        let runner = Runner {
            fqn: &fqn,
            clock: clock.as_ref(),
            answers: &answers,
        };
        // One task for both streams: the learner sees one order of messages. Results first, so
        // a request never waits for a result that has already arrived.
        loop {
            tokio::select! {
                biased;
                result = result_stream.next() => match result {
                    Some(Ok((result, _))) => {
                        let episode = result.episode;
                        if let Some(Some(update)) = runner.outcome(logic.on_episode_result(&result, clock.now()))? {
                            log::info!("{fqn}: {}", update.health);
                            if let Err(e) = statuses.publish(update.status) {
                                log::warn!("{fqn}: publishing {STATUS_TOPIC}: {e:?}");
                            }
                        }
                        log::debug!("{fqn}: episode {episode}: {} episodes recorded", logic.episodes_recorded());
                        if let Some(request) = logic.take_ready_request() {
                            runner.answer(&mut logic, &request)?;
                        }
                    }
                    Some(Err(e)) => log::warn!("{fqn}: reading {EPISODE_RESULT_TOPIC}: {e:?}"),
                    None => break,
                },
                request = request_stream.next() => match request {
                    Some(Ok((request, _))) => runner.answer(&mut logic, &request)?,
                    Some(Err(e)) => log::warn!("{fqn}: reading {DECISION_REQUEST_TOPIC}: {e:?}"),
                    None => break,
                },
            }
        }
        log::info!("{fqn}: a subscription stream ended, learner stopped");
        Ok(())
    }))
}

/// What the task needs to answer and report.
struct Runner<'a> {
    fqn: &'a str,
    clock: &'a dyn Clock,
    answers: &'a Publisher<PrimitiveParameters>,
}

impl Runner<'_> {
    /// The value of a handled message; a message that was not acted on is logged (at a level by
    /// how normal that is), a fatal error ends the task.
    fn outcome<T>(&self, outcome: Result<T, NodeError>) -> anyhow::Result<Option<T>> {
        let fqn = self.fqn;
        match outcome {
            Ok(value) => Ok(Some(value)),
            Err(e) if e.is_fatal() => Err(e.into()),
            Err(e @ NodeError::Duplicate { .. }) => {
                log::debug!("{fqn}: {e}");
                Ok(None)
            }
            Err(e @ (NodeError::FailedEpisode { .. } | NodeError::Stale { .. })) => {
                log::info!("{fqn}: {e}");
                Ok(None)
            }
            Err(e) => {
                log::warn!("{fqn}: {e}");
                Ok(None)
            }
        }
    }

    fn answer(&self, logic: &mut LearnerNode, request: &DecisionRequest) -> anyhow::Result<()> {
        let fqn = self.fqn;
        let answer = match self.outcome(logic.on_decision_request(request, self.clock.now()))? {
            Some(Answer::Decided(answer)) => {
                log::debug!(
                    "{fqn}: episode {} step {}: option {}",
                    answer.episode,
                    answer.step,
                    answer.option
                );
                answer
            }
            Some(Answer::Repeated(answer)) => {
                log::debug!(
                    "{fqn}: episode {} step {} answered before: the same answer again",
                    answer.episode,
                    answer.step
                );
                answer
            }
            Some(Answer::Waiting { recorded, needed }) => {
                log::debug!(
                    "{fqn}: episode {} step {} waits for {needed} recorded episodes ({recorded} now)",
                    request.episode,
                    request.step
                );
                return Ok(());
            }
            None => return Ok(()),
        };
        if let Err(e) = self.answers.publish(answer) {
            log::warn!("{fqn}: publishing {PRIMITIVE_PARAMETERS_TOPIC}: {e:?}");
        }
        Ok(())
    }
}
