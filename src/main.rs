//! `hockey`: the one command-line entry point of hockey-hireps. This file is the command line
//! and its dispatch; each subcommand is a module of [`hockey::commands`].

use clap::{Parser, Subcommand};
use hockey::commands::{evaluate, exploration, train, via_point};
use hockey::node_set::{self, NodeName};

#[derive(Parser, Debug)]
#[command(
    name = "hockey",
    version,
    about = "Time-indexed HiREPS robot hockey (Daniel et al., ICRA 2013)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Learn robot hockey against the rapier simulator.
    Train(train::TrainArgs),
    /// Evaluate episodes given as JSON lines on stdin (the simulator as a black box).
    Evaluate(evaluate::EvaluateArgs),
    /// The task-space exploration of a strike: what it does to the blade, and the learner
    /// parameters that give it (`--params`).
    Exploration(exploration::ExplorationArgs),
    /// Learn the paper's via-point task (Sec. IV-B) in process: time-indexed, episodic or model-based.
    ViaPoint(via_point::ViaPointArgs),
    /// On a real robot: serve the episode manager's reset requests by asking an operator to
    /// place the puck (`hockey operator`, then remap /simulator/reset_puck:=/operator/reset_puck).
    Operator(OperatorArgs),
    /// Run one ROS 2 node of the set in this process (what `hockey train` starts as children;
    /// the same as the node's own binary): `hockey node learner --ros-args -p seed:=3`.
    Node(NodeArgs),
}

#[derive(clap::Args, Debug)]
struct OperatorArgs {
    /// ROS arguments (`--ros-args ...`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

#[derive(clap::Args, Debug)]
struct NodeArgs {
    /// Which node.
    #[arg(value_enum)]
    name: NodeName,
    /// The node's arguments (`--ros-args ...`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Train(args) => train::run(&args),
        Command::Evaluate(args) => evaluate::run(&args),
        Command::Exploration(args) => exploration::run(&args),
        Command::ViaPoint(args) => via_point::run(&args),
        Command::Node(args) => exit_with(run_node(args)),
        Command::Operator(args) => exit_with(run_node(NodeArgs {
            name: NodeName::Operator,
            args: args.args,
        })),
    }
}

/// Ends the process with a node's exit code.
fn exit_with(code: std::process::ExitCode) -> ! {
    std::process::exit(i32::from(code != std::process::ExitCode::SUCCESS))
}

/// Set by `hockey train` on the nodes it starts: the launcher's pid.
use node_set::LAUNCHER_PID_ENV;

/// A node started by a launcher ends when the launcher is gone (killed, say), so that no
/// orphaned node set keeps running and a `--resume` starts from a quiet graph.
fn exit_with_the_launcher() {
    let Some(launcher) = std::env::var(LAUNCHER_PID_ENV)
        .ok()
        .and_then(|pid| pid.parse::<i32>().ok())
    else {
        return;
    };
    std::thread::spawn(move || {
        loop {
            if nix::unistd::getppid().as_raw() != launcher {
                eprintln!("the launcher (pid {launcher}) is gone: stopping");
                std::process::exit(1);
            }
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
    });
}

/// Runs one node until it ends; returns its exit code.
fn run_node(args: NodeArgs) -> std::process::ExitCode {
    exit_with_the_launcher();
    // Each node is its crate's `ros::run_node`, named as its binary (and its log target).
    macro_rules! node {
        ($krate:ident) => {
            ros_common::node_main_with_args(
                stringify!($krate),
                &[stringify!($krate)],
                std::iter::once(stringify!($krate).to_owned()).chain(args.args),
                $krate::ros::run_node,
            )
        };
    }
    match args.name {
        NodeName::Simulator => node!(simulator),
        NodeName::DmpExecutor => node!(dmp_executor),
        NodeName::Learner => node!(learner),
        NodeName::PuckTracker => node!(puck_tracker),
        NodeName::EpisodeManager => node!(episode_manager),
        NodeName::StatePublisher => node!(state_publisher),
        NodeName::GameMarkers => node!(game_markers),
        NodeName::Operator => node!(operator),
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
