//! The DDS side of the episode manager (feature `ros`): a [`Link`] over ros2-client, and the
//! node's run: wait for the peers, then [`crate::train`] over [`crate::remote`], publishing
//! every episode. Topics and QoS as in `docs/nodes.md`:
//!
//! | topic (as written, remappable) | type | QoS |
//! |---|---|---|
//! | `/puck_tracker/target_puck` (subscribed) | geometry_msgs/PointStamped | `sensor_data()` (see below) |
//! | `/puck_tracker/control_puck` (subscribed, `referee.source: tracker`) | geometry_msgs/PointStamped | `sensor_data()` |
//! | `/simulator/strike_result` (subscribed) | hockey_msgs/StrikeResult | `results()` |
//! | `/learner/primitive_parameters` (subscribed) | hockey_msgs/PrimitiveParameters | `commands()` |
//! | `/dmp_executor/status` (subscribed) | hockey_msgs/ExecutorStatus | `results()` |
//! | `~/decision_request` | hockey_msgs/DecisionRequest | `commands()` |
//! | `~/strike_result` | hockey_msgs/StrikeResult | `results()` |
//! | `~/episode_result` | hockey_msgs/EpisodeResult | `results()` |
//! | `/simulator/reset_puck` (called) | hockey_msgs/srv/ResetPuck | `reliable(10)` |

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use episode_loop::{InvalidEpisode, Outcome, ProblemShape, Progress, train_from};
use hockey_msgs::RosMessage;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::{
    DecisionRequest, EpisodeResult, ExecutorStatus, PrimitiveParameters, StrikeResult,
};
use hockey_msgs::srv::{ResetPuck, ResetPuckRequest, ResetPuckResponse};
use ros_common::ros2_client::{Publisher, Subscription};
use ros_common::service::{ServiceClient, create_client};
use ros_common::{Clock, DiscoveredWriters, NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};
use tokio::runtime::Handle;
use tokio::sync::mpsc;

use crate::journal::{append_result, journalled_results, load_progress, save_progress};
use crate::link::{Inbound, Link, LinkError, Outbound};
use crate::node::{Config, DEFAULT_PARAMS, NODE_NAME, TargetStartMode};
use crate::remote::remote_pair;

/// Topics and services as written in code (remappable).
pub const TARGET_TOPIC: &str = "/puck_tracker/target_puck";
/// The control puck (read by the tracker referee only).
pub const CONTROL_TOPIC: &str = "/puck_tracker/control_puck";
/// The referee's strike results.
pub const REFEREE_TOPIC: &str = "/simulator/strike_result";
/// The learner's answers.
pub const PRIMITIVE_TOPIC: &str = "/learner/primitive_parameters";
/// The executor's verdicts.
pub const EXECUTOR_STATUS_TOPIC: &str = "/dmp_executor/status";
/// Our decision requests.
pub const DECISION_TOPIC: &str = "~/decision_request";
/// Our strike results.
pub const STRIKE_TOPIC: &str = "~/strike_result";
/// Our episode results.
pub const EPISODE_TOPIC: &str = "~/episode_result";
/// How long the node stays after the last episode (see the end of [`run_episodes`]).
const LINGER: Duration = Duration::from_secs(5);
/// The pause after an invalid episode.
const RETRY_DELAY: Duration = Duration::from_millis(500);
/// The reset service.
pub const RESET_SERVICE: &str = "/simulator/reset_puck";

/// One subscription's messages, forwarded into the manager's inbox as they arrive, until the
/// stream or the inbox ends. Run inside the node's task, which owns the subscription: the
/// subscription goes with the task, before the node leaves the graph (a reader dropped after
/// its participant logs an error).
async fn forward<M: RosMessage + Send + Sync + 'static>(
    subscription: Subscription<M>,
    inbox: mpsc::UnboundedSender<Inbound>,
    wrap: fn(M) -> Inbound,
    topic: String,
) {
    {
        let stream = subscription.async_stream();
        futures::pin_mut!(stream);
        while let Some(message) = ros_common::next_sample(&mut stream, &subscription).await {
            match message {
                Ok((message, _)) => {
                    if inbox.send(wrap(message)).is_err() {
                        break;
                    }
                }
                // Undecodable bytes: say so and go on; the awaited message may still come.
                Err(e) => log::warn!("{topic}: dropped a sample: {e:?}"),
            }
        }
    }
}

/// Waits until the executor is up (its status writer is discovered; it subscribes to its
/// commands before it creates that writer), at most `timeout`: it ignores commands written
/// before it subscribed (replays after a restart of it), so a first decision sent sooner would
/// be lost. Without an executor publishing a status it warns and goes on.
async fn wait_for_executor(fqn: &str, executor: &DiscoveredWriters, timeout: Duration) {
    let deadline = tokio::time::Instant::now() + timeout;
    while executor.count() == 0 {
        if tokio::time::Instant::now() >= deadline {
            log::warn!(
                "{fqn}: nothing publishes {} after {timeout:?}; starting anyway",
                executor.topic()
            );
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// The first wait for a reset answer before the request is sent again; it doubles from there.
const RESET_RETRY_FIRST: Duration = Duration::from_millis(20);
/// The longest wait for a reset answer before the request is sent again.
const RESET_RETRY_MAX: Duration = Duration::from_millis(500);

/// The [`Link`] over DDS. Lives on a blocking thread; reaches the runtime through `handle`.
struct DdsLink {
    handle: Handle,
    inbox: mpsc::UnboundedReceiver<Inbound>,
    // Shared with `run_episodes`, which keeps the writers through its linger after the link
    // is gone.
    decisions: Arc<Publisher<DecisionRequest>>,
    strikes: Arc<Publisher<StrikeResult>>,
    episodes: Arc<Publisher<EpisodeResult>>,
    reset: ServiceClient<ResetPuck>,
    clock: Arc<dyn Clock>,
    /// Until the first reset has been answered, resets wait this long (the simulator may still
    /// be starting).
    startup: Option<Duration>,
}

impl Link for DdsLink {
    fn send(&mut self, message: Outbound) -> Result<(), LinkError> {
        let failed = |topic: &str, e: &dyn std::fmt::Debug| LinkError::Publish {
            topic: topic.to_owned(),
            detail: format!("{e:?}"),
        };
        match message {
            Outbound::Decision(m) => self
                .decisions
                .publish(m)
                .map_err(|e| failed(DECISION_TOPIC, &e)),
            Outbound::Strike(m) => self
                .strikes
                .publish(m)
                .map_err(|e| failed(STRIKE_TOPIC, &e)),
            Outbound::Episode(m) => self
                .episodes
                .publish(m)
                .map_err(|e| failed(EPISODE_TOPIC, &e)),
        }
    }

    fn receive(&mut self, timeout: Duration) -> Option<Inbound> {
        if timeout.is_zero() {
            // Through tokio's timer even a zero timeout waits for the wheel's next turn (about
            // a millisecond, once per strike); the queue answers at once.
            return self.inbox.try_recv().ok();
        }
        self.handle
            .block_on(tokio::time::timeout(timeout, self.inbox.recv()))
            .ok()
            .flatten()
    }

    /// Retries within `timeout`, soon at first (an answer takes about a millisecond) and then
    /// every [`RESET_RETRY_MAX`]: the first request after matching can be lost (ros2-notes),
    /// a repeated reset with the same seed puts the puck at the same place, and the operator
    /// answers a repeat without asking again.
    fn reset_puck(
        &mut self,
        request: ResetPuckRequest,
        timeout: Duration,
    ) -> Result<ResetPuckResponse, LinkError> {
        let timeout = self.startup.map_or(timeout, |startup| startup.max(timeout));
        let deadline = std::time::Instant::now() + timeout;
        let mut attempt = RESET_RETRY_FIRST.min(timeout);
        loop {
            match self.handle.block_on(self.reset.call(request, attempt)) {
                Ok(response) => {
                    self.startup = None;
                    return Ok(response);
                }
                Err(e) if std::time::Instant::now() + attempt > deadline => {
                    return Err(LinkError::Reset {
                        detail: e.to_string(),
                    });
                }
                Err(e) => log::debug!("reset: {e}; retrying"),
            }
            attempt = (attempt * 2).min(RESET_RETRY_MAX).min(timeout);
        }
    }

    fn now(&self) -> Time {
        self.clock.now()
    }
}

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): builds it on the embedded defaults,
/// runs the episodes, leaves the graph. Ctrl-C or SIGTERM stops it between two messages.
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// Reads the parameters, creates the subscriptions, the publishers and the reset client on
/// `node`, and spawns the task that waits for the executor, trains for `episodes` valid
/// episodes over DDS and ends: the node is then done. Invalid episodes are published with
/// `valid: false`. The task reads the subscriptions itself, so that aborting it (at Ctrl-C)
/// drops them before `node` shuts down.
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    config.validate()?;
    let fqn = node.fully_qualified_name();
    let (inbox_tx, inbox) = mpsc::unbounded_channel();
    let forwarding = futures::future::join5(
        forward(
            // Best-effort: a reliable writer waits for every reliable reader's acknowledgements,
            // and a killed manager's reader lingers in discovery for its DDS lease (~50 s),
            // stalling the simulator's puck stream for everyone. A lost sample costs nothing:
            // the simulator republishes the resting pucks every 0.1 s.
            node.create_subscription::<PointStamped>(TARGET_TOPIC, &qos::sensor_data())?,
            inbox_tx.clone(),
            Inbound::Target,
            node.names().resolve_topic(TARGET_TOPIC)?,
        ),
        forward(
            node.create_subscription::<PointStamped>(CONTROL_TOPIC, &qos::sensor_data())?,
            inbox_tx.clone(),
            Inbound::Control,
            node.names().resolve_topic(CONTROL_TOPIC)?,
        ),
        forward(
            node.create_subscription::<StrikeResult>(REFEREE_TOPIC, &qos::results())?,
            inbox_tx.clone(),
            Inbound::Strike,
            node.names().resolve_topic(REFEREE_TOPIC)?,
        ),
        forward(
            node.create_subscription::<PrimitiveParameters>(PRIMITIVE_TOPIC, &qos::commands())?,
            inbox_tx.clone(),
            Inbound::Primitive,
            node.names().resolve_topic(PRIMITIVE_TOPIC)?,
        ),
        forward(
            node.create_subscription::<ExecutorStatus>(EXECUTOR_STATUS_TOPIC, &qos::results())?,
            inbox_tx,
            Inbound::Executor,
            node.names().resolve_topic(EXECUTOR_STATUS_TOPIC)?,
        ),
    );
    let reset = create_client::<ResetPuck>(node, RESET_SERVICE, &qos::reliable(10))?;
    // No wait for the server's match event here: it was seen to be missed (the wait then never
    // ends); the first reset instead retries for up to startup_timeout_s.
    let startup = Duration::from_secs_f64(config.startup_timeout_s.max(0.0));
    let link = DdsLink {
        handle: Handle::current(),
        inbox,
        decisions: Arc::new(node.create_publisher(DECISION_TOPIC, &qos::commands())?),
        strikes: Arc::new(node.create_publisher(STRIKE_TOPIC, &qos::results())?),
        episodes: Arc::new(node.create_publisher(EPISODE_TOPIC, &qos::results())?),
        reset,
        clock: node.clock(),
        startup: Some(startup),
    };
    let executor = node.discovered_writers(EXECUTOR_STATUS_TOPIC)?;
    Ok(tokio::spawn(async move {
        let episodes = run_episodes(fqn, config, link, executor, startup);
        futures::pin_mut!(episodes);
        tokio::select! {
            outcome = &mut episodes => outcome,
            // Every subscription stream ended: the episodes go on (and time out) without news.
            _ = forwarding => episodes.await,
        }
    }))
}

/// The node's task without its subscriptions: waits for the executor (at most `startup`),
/// resumes from the progress file, runs the episodes over `link` on a blocking thread and
/// lingers for the readers of the last results.
async fn run_episodes(
    fqn: String,
    config: Config,
    mut link: DdsLink,
    executor: DiscoveredWriters,
    startup: Duration,
) -> anyhow::Result<()> {
    let writers = (
        Arc::clone(&link.decisions),
        Arc::clone(&link.strikes),
        Arc::clone(&link.episodes),
    );
    wait_for_executor(&fqn, &executor, startup).await;
    log::info!(
        "{fqn}: {} episodes of {} strikes, seed {}",
        config.episodes,
        config.steps,
        config.seed
    );
    let shape = ProblemShape {
        steps: config.steps,
        state_dim: config.state_dim,
        omega_dim: config.omega_dim,
    };
    let progress_file =
        (!config.progress_file.is_empty()).then(|| PathBuf::from(&config.progress_file));
    let results_file =
        (!config.results_file.is_empty()).then(|| PathBuf::from(&config.results_file));
    let mut progress = Progress::default();
    let mut interrupted = None;
    if let Some(path) = &progress_file {
        if path.exists() {
            // The file names the episode that was about to run or running when the last
            // manager stopped: it may have moved the world (and the executor refuses its
            // commands again), so it is given up as invalid, never run twice.
            progress = load_progress(path, config.seed)?;
            interrupted = Some(InvalidEpisode {
                episode: progress.next_episode,
                reason: "interrupted: the episode manager restarted".into(),
            });
            progress.next_episode += 1;
            progress.invalid += 1;
            log::info!(
                "{fqn}: resuming at episode {} ({} valid, {} invalid so far)",
                progress.next_episode,
                progress.valid,
                progress.invalid
            );
        }
        save_progress(path, config.seed, progress)?;
    }
    // Results published just before the stop may not have reached the learner (the nodes stop
    // together), and nobody else has them to replay: they are sent again (the learner records
    // each episode once), as many as the results topic keeps.
    let resend: Vec<EpisodeResult> = match (&interrupted, &results_file) {
        (Some(_), Some(path)) => {
            let results = journalled_results(path);
            let skip = results.len().saturating_sub(qos::RESULTS_DEPTH);
            results.into_iter().skip(skip).collect()
        }
        _ => Vec::new(),
    };
    let worker_fqn = fqn.clone();
    let outcome = tokio::task::spawn_blocking(move || {
        for result in resend {
            if let Err(e) = link.send(Outbound::Episode(result)) {
                log::warn!("{worker_fqn}: {e}");
            }
        }
        let (mut world, mut policy) =
            remote_pair(link, shape, config.reward, config.referee, config.timeouts);
        if config.target_start == TargetStartMode::Fixed {
            world.fix_target_start(config.fixed_target_start_xy_m);
        }
        policy.resume_after(progress.valid);
        if let Some(invalid) = &interrupted
            && let Err(e) = world.publish_invalid(invalid)
        {
            log::warn!("{worker_fqn}: {e}");
        }
        train_from(
            &mut world,
            &mut policy,
            config.seed,
            config.episodes,
            progress,
            |world, outcome| {
                match outcome {
                    Outcome::Valid(_) => progress.valid += 1,
                    Outcome::Invalid(_) => progress.invalid += 1,
                }
                if let (Outcome::Valid(_), Some(path), Some(result)) =
                    (outcome, &results_file, world.last_published())
                    && let Err(e) = append_result(path, &result)
                {
                    log::error!("{worker_fqn}: {e:#}");
                }
                progress.next_episode += 1;
                if let Some(path) = &progress_file
                    && let Err(e) = save_progress(path, config.seed, progress)
                {
                    log::error!("{worker_fqn}: {e:#}");
                }
                match outcome {
                    Outcome::Valid(r) => log::info!(
                        "{worker_fqn}: episode {}: reward {:.3}",
                        r.episode,
                        r.sample.total_reward()
                    ),
                    Outcome::Invalid(invalid) => {
                        log::warn!(
                            "{worker_fqn}: episode {} invalid: {}",
                            invalid.episode,
                            invalid.reason
                        );
                        if let Err(e) = world.publish_invalid(invalid) {
                            log::warn!("{worker_fqn}: {e}");
                        }
                        // A failure that repeats (a held safety stop, a node being restarted)
                        // must not burn through the episode budget in a hot loop.
                        std::thread::sleep(RETRY_DELAY);
                    }
                }
            },
        )
    })
    .await
    .context("the episode loop panicked")?;
    let log = outcome.context("training stopped")?;
    log::info!(
        "{fqn}: done: {} valid episodes, {} invalid",
        log.records.len(),
        log.invalid.len()
    );
    // Let reliable readers fetch the last results before the writers go away: a lost datagram
    // is repaired only after the next heartbeat, so stay a while (a launcher that has
    // everything stops the node sooner). The link, and with it its writers, went with the
    // episode loop; a writer gone answers no repair request (a recorder on a loaded machine
    // lost the run's last results so), hence `writers`.
    tokio::time::sleep(LINGER).await;
    drop(writers);
    Ok(())
}
