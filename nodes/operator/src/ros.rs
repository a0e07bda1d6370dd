//! The DDS runner (feature `ros`): serves `~/reset_puck` (`/operator/reset_puck`), reads Enter
//! presses from stdin on a thread of its own (stdin blocks), and does what [`Operator`] says.
//!
//! | service | type | QoS |
//! |---|---|---|
//! | `~/reset_puck` = `/operator/reset_puck` | hockey_msgs/srv/ResetPuck | `reliable(10)` |

use std::io::BufRead;
use std::time::Instant;

use hockey_msgs::srv::ResetPuck;
use ros_common::service::create_server;
use ros_common::{NodeTask, RosArgs, RosNode, RosNodeBuilder, qos};
use tokio::sync::mpsc;

use crate::node::{Answer, Config, DEFAULT_PARAMS, NODE_NAME, Operator, prompt};

/// The reset service (served).
pub const RESET_SERVICE: &str = "~/reset_puck";

/// The node named [`NODE_NAME`] with `args`, its [`DEFAULT_PARAMS`] below every
/// `--params-file`.
pub fn builder(args: RosArgs) -> ros_common::Result<RosNodeBuilder> {
    Ok(RosNode::builder(NODE_NAME)
        .embedded_defaults(DEFAULT_PARAMS)?
        .args(args))
}

/// The node's `main` (see [`ros_common::node_main`]): until Ctrl-C, SIGTERM or the end of
/// stdin.
pub async fn run_node(ros_args: RosArgs, own_args: Vec<String>) -> anyhow::Result<()> {
    ros_common::serve(builder(ros_args)?, &own_args, start).await
}

/// Reads the parameters and the world, creates the service and spawns the task that serves it
/// (it owns the server: abort it before shutting `node` down).
pub fn start(node: &mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> {
    let config: Config = node.config()?;
    let mut operator = Operator::new(&config)?;
    let server = create_server::<ResetPuck>(node, RESET_SERVICE, &qos::reliable(10))?;
    let clock = node.clock();
    let fqn = node.fully_qualified_name();
    let (enter_tx, mut enter) = mpsc::unbounded_channel::<()>();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            if line.is_err() || enter_tx.send(()).is_err() {
                break;
            }
        }
    });
    eprintln!(
        "{fqn}: serving {}; waiting for the episode manager",
        server.name()
    );
    Ok(tokio::spawn(async move {
        while let Ok((id, request)) = server.receive().await {
            let response = match operator.on_request(&request, Instant::now()) {
                Answer::Repeat(response) | Answer::Refuse(response) => response,
                Answer::Place { episode, xy } => {
                    eprintln!("{}", prompt(episode, xy));
                    // Presses made before this request do not count.
                    while enter.try_recv().is_ok() {}
                    if enter.recv().await.is_none() {
                        log::info!("{fqn}: stdin closed, stopping");
                        break;
                    }
                    operator.placed(request, xy, clock.now(), Instant::now())
                }
            };
            if let Err(e) = server.respond(id, response).await {
                log::warn!("{fqn}: answering {RESET_SERVICE}: {e}");
            }
        }
        Ok(())
    }))
}
