//! `hockey operator`: the reset service on a real robot. The episode manager asks for a reset
//! between episodes; without a simulator, a person puts the target puck down. This node serves
//! `~/reset_puck` (`/operator/reset_puck`; remap the manager's `/simulator/reset_puck` to it),
//! prints where to put the puck (the start the seed draws, as the simulator would place it)
//! and answers once the operator presses Enter. The state then comes from the puck tracker.

use std::io::BufRead;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use hockey_msgs::geometry_msgs::Point;
use hockey_msgs::srv::{ResetPuck, ResetPuckRequest, ResetPuckResponse};
use ros_common::service::create_server;
use ros_common::{RosArgs, RosNode, qos};
use tokio::sync::mpsc;

use crate::hockey::HockeyTask;

/// How long after an answer a repeat of its request is answered alike: longer than the
/// manager's retry period, shorter than a restart of the manager.
const REPEAT_WINDOW: Duration = Duration::from_secs(1);

/// Serves resets until Ctrl-C, SIGTERM or the end of stdin.
pub async fn run(ros_args: RosArgs, own_args: Vec<String>) -> Result<()> {
    let builder = RosNode::builder("operator").args(ros_args);
    ros_common::serve(builder, &own_args, |node| -> Result<_> {
        let task = HockeyTask::embedded()?;
        let server = create_server::<ResetPuck>(node, "~/reset_puck", &qos::reliable(10))?;
        let clock = node.clock();
        let fqn = node.fully_qualified_name();
        // Enter presses, read on a thread of their own (stdin blocks).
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
            // The manager repeats a request it has no answer to yet (every 0.5 s while the
            // puck is being placed): those queued behind the answer are answered alike without
            // asking again. Later (a restarted manager re-running the episode) the puck may
            // have moved, so the person is asked.
            let mut last: Option<(ResetPuckRequest, ResetPuckResponse, Instant)> = None;
            while let Ok((id, request)) = server.receive().await {
                let repeat = last
                    .as_ref()
                    .filter(|(r, _, answered)| *r == request && answered.elapsed() < REPEAT_WINDOW);
                if let Some((_, response, _)) = repeat {
                    if let Err(e) = server.respond(id, response.clone()).await {
                        eprintln!("{fqn}: {e}");
                    }
                    continue;
                }
                let [x, y] = if request.sample {
                    task.world().target_start_from_seed(request.seed)
                } else {
                    [request.x, request.y]
                };
                eprintln!(
                    "episode {}: put the target puck at x = {x:.3} m, y = {y:.3} m (robot base \
                     frame), the control puck at its home, then press Enter",
                    request.episode
                );
                // Presses made before this request do not count.
                while enter.try_recv().is_ok() {}
                if enter.recv().await.is_none() {
                    eprintln!("{fqn}: stdin closed, stopping");
                    break;
                }
                let response = ResetPuckResponse {
                    success: true,
                    message: String::new(),
                    position: Point { x, y, z: 0.0 },
                    stamp: clock.now(),
                };
                if let Err(e) = server.respond(id, response.clone()).await {
                    eprintln!("{fqn}: {e}");
                }
                last = Some((request, response, Instant::now()));
            }
        }))
    })
    .await
    .context("operator node")
}
