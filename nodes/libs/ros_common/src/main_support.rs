//! What every node binary's `main` does, written once: split `--ros-args` from the node's own
//! arguments, set up the stderr logger at `--log-level`, build a tokio runtime, run the node
//! until it returns (usually at Ctrl-C or SIGTERM, see [`crate::shutdown_signal`]), and map the
//! outcome to an exit code (2 for a bad command line, 1 for a failure).

use std::fmt::Display;
use std::future::Future;
use std::io::Write;
use std::process::ExitCode;

use tokio::task::JoinHandle;

use crate::args::RosArgs;
use crate::error::Error;
use crate::node::{RosNode, RosNodeBuilder};

/// A stderr logger in rcutils' console format (`[LEVEL] [unix time] [target]: message`). The
/// DDS crates (RustDDS, ros2-client) warn in normal operation (every message larger than a
/// datagram, every service request of an rmw_fastrtps client), so below `--log-level debug`
/// only their errors are shown.
struct StderrLogger {
    /// Crate names whose messages are shown at the chosen level.
    ours: &'static [&'static str],
}

impl log::Log for StderrLogger {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        let ours = self
            .ours
            .iter()
            .any(|crate_name| metadata.target().starts_with(crate_name));
        let level = if ours || log::max_level() >= log::LevelFilter::Debug {
            log::max_level()
        } else {
            log::max_level().min(log::LevelFilter::Error)
        };
        metadata.level() <= level
    }

    fn log(&self, record: &log::Record<'_>) {
        if self.enabled(record.metadata()) {
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap_or_default();
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{}] [{}.{:09}] [{}]: {}",
                record.level(),
                now.as_secs(),
                now.subsec_nanos(),
                record.target(),
                record.args()
            );
        }
    }

    fn flush(&self) {}
}

/// Runs a node binary: `name` is the executable's name (for messages), `ours` the crates whose
/// info messages are shown, `run` the node itself, given the ROS arguments and the remaining
/// (non-ROS) arguments, `argv[0]` first.
///
/// ```no_run
/// fn main() -> std::process::ExitCode {
///     ros_common::node_main("my_node", &["my_node"], |ros_args, _own| async move {
///         let node = ros_common::RosNode::builder("my_node").args(ros_args).build()?;
///         ros_common::shutdown_signal().await?;
///         node.shutdown().await;
///         Ok::<(), ros_common::Error>(())
///     })
/// }
/// ```
pub fn node_main<F, Fut, E>(name: &str, ours: &'static [&'static str], run: F) -> ExitCode
where
    F: FnOnce(RosArgs, Vec<String>) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: Display,
{
    node_main_with_args(
        name,
        ours,
        std::env::args_os().map(|a| a.to_string_lossy().into_owned()),
        run,
    )
}

/// [`node_main`] on explicit arguments (`argv[0]` first), for a launcher that runs a node
/// inside its own executable (`hockey node learner --ros-args ...`).
pub fn node_main_with_args<F, Fut, E>(
    name: &str,
    ours: &'static [&'static str],
    args: impl IntoIterator<Item = String>,
    run: F,
) -> ExitCode
where
    F: FnOnce(RosArgs, Vec<String>) -> Fut,
    Fut: Future<Output = Result<(), E>>,
    E: Display,
{
    let (ros_args, own_args) = match RosArgs::parse(args) {
        Ok(parsed) => parsed,
        Err(e) => {
            eprintln!("{name}: {e}");
            return ExitCode::from(2);
        }
    };
    let level = ros_args
        .log_level()
        .and_then(|l| l.to_log_filter())
        .unwrap_or(log::LevelFilter::Info);
    let logger: &'static StderrLogger = Box::leak(Box::new(StderrLogger {
        ours: {
            let mut crates: Vec<&'static str> = ours.to_vec();
            crates.push("ros_common");
            Vec::leak(crates)
        },
    }));
    if log::set_logger(logger).is_ok() {
        log::set_max_level(level);
    }
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(runtime) => runtime,
        Err(e) => {
            eprintln!("{name}: tokio runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let outcome = runtime.block_on(run(ros_args, own_args));
    // A blocking task still waiting on the network must not hold the exit up.
    runtime.shutdown_timeout(std::time::Duration::from_secs(1));
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            log::error!("{name}: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// A node's task, as its `start` spawns it (owning the node's endpoints): it ends with `Ok`
/// when the node is done (an episode manager after its episodes; the others when a
/// subscription stream ends) and with `Err` when it cannot go on; [`serve`] aborts it at
/// Ctrl-C or SIGTERM. `E` is the node's error type (`anyhow::Error` in the nodes).
pub type NodeTask<E> = JoinHandle<Result<(), E>>;

/// How a node's task ended: `()` (it only stops when told) or a `Result` (a [`NodeTask`]).
pub trait TaskEnd<E> {
    /// The node's outcome.
    fn into_result(self) -> Result<(), E>;
}

impl<E> TaskEnd<E> for () {
    fn into_result(self) -> Result<(), E> {
        Ok(())
    }
}

impl<E> TaskEnd<E> for Result<(), E> {
    fn into_result(self) -> Result<(), E> {
        self
    }
}

/// The body of every node: builds the node, runs `start` (which creates the endpoints and
/// spawns the node's task, e.g. a [`NodeTask`]), then waits for Ctrl-C, SIGTERM or the task's
/// own end, stops the task and leaves the graph. It returns the task's outcome: `Ok` when the
/// task ended `Ok` (the node is done) or was stopped by a signal. Non-ROS arguments are an
/// error: options go after `--ros-args`.
pub async fn serve<T, E>(
    builder: RosNodeBuilder,
    own_args: &[String],
    start: impl FnOnce(&mut RosNode) -> Result<JoinHandle<T>, E>,
) -> Result<(), E>
where
    T: TaskEnd<E> + Send + 'static,
    E: From<Error>,
{
    if own_args.len() > 1 {
        return Err(Error::UnexpectedArgs {
            args: own_args[1..].to_vec(),
        }
        .into());
    }
    let mut node = builder.build()?;
    let mut task = start(&mut node)?;
    let fqn = node.fully_qualified_name();
    log::info!("{fqn}: running in domain {}", node.domain_id());
    let outcome = tokio::select! {
        signal = crate::shutdown_signal() => {
            log::info!("{fqn}: {}, shutting down", signal?);
            task.abort();
            let _ = (&mut task).await;
            Ok(())
        }
        ended = &mut task => match ended {
            Ok(end) => end.into_result(),
            Err(e) => Err(Error::TaskFailed {
                fqn,
                reason: e.to_string(),
            }
            .into()),
        },
    };
    node.shutdown().await;
    outcome
}
