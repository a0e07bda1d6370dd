//! What every node binary's `main` does, written once: split `--ros-args` from the node's own
//! arguments, set up the stderr logger at `--log-level`, build a tokio runtime, run the node
//! until it returns (usually at Ctrl-C or SIGTERM, see [`crate::shutdown_signal`]), and map the
//! outcome to an exit code (2 for a bad command line, 1 for a failure).

use std::fmt::Display;
use std::future::Future;
use std::io::Write;
use std::process::ExitCode;

use crate::args::RosArgs;

/// A stderr logger in rcutils' console format (`[LEVEL] [unix time] [target]: message`). The
/// DDS crates (RustDDS, ros2-client) are chatty at info, so below `--log-level debug` only their
/// warnings and errors are shown.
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
            log::max_level().min(log::LevelFilter::Warn)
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
    let (ros_args, own_args) = match RosArgs::from_env() {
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
    match runtime.block_on(run(ros_args, own_args)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            log::error!("{name}: {e:#}");
            ExitCode::FAILURE
        }
    }
}
