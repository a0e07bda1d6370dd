//! The executor over DDS: the runner on one RosNode (in this process), a fake arm and learner on
//! another publishing `/joint_states` and `PrimitiveParameters`, receiving the JointTrajectory
//! on the arm topic and the ExecutorStatus; then the latency from publishing parameters to
//! receiving the trajectory over 200 messages (printed; `scripts/bench.sh` runs it in release
//! with more), and the safety stop: engaged by a reliable transient-local writer, still engaged
//! after the executor restarts (its latch file), released by a best-effort volatile writer.
//!
//! DDS discovery multicasts, so this test is `#[ignore]`d and refuses to run unless this
//! process's network namespace has only `lo` (the project's network rule). Run it with
//! `unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4
//! dev lo; exec cargo test -p dmp_executor --offline -- --include-ignored'`.
#![cfg(feature = "ros")]

use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use dmp_executor::msg::Bool;
use dmp_executor::node::{JOINT_STATES_TOPIC, PARAMETERS_TOPIC, TRAJECTORY_TOPIC};
use futures::{Stream, StreamExt};
use hockey_msgs::msg::{ExecutorStatus, PrimitiveParameters};
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use ros_common::{RosNode, qos};

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 89;
/// Latency rounds; `HOCKEY_LATENCY_ROUNDS` overrides (scripts/bench.sh uses 2000, release).
fn rounds() -> u32 {
    std::env::var("HOCKEY_LATENCY_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(200)
}
const TIMEOUT: Duration = Duration::from_secs(5);

/// The next message of a subscription stream within `TIMEOUT`.
async fn next<M, E: std::fmt::Debug, I>(
    stream: &mut (impl Stream<Item = Result<(M, I), E>> + Unpin),
    what: &str,
) -> anyhow::Result<M> {
    match tokio::time::timeout(TIMEOUT, stream.next()).await {
        Err(_) => bail!("no {what} within {TIMEOUT:?}"),
        Ok(None) => bail!("{what}: stream ended"),
        Ok(Some(Err(e))) => bail!("{what}: {e:?}"),
        Ok(Some(Ok((message, _)))) => Ok(message),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (see the file docs)"]
async fn parameters_in_trajectory_and_status_out() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let latch_dir = std::env::temp_dir().join(format!("dds_node-latch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&latch_dir);
    let latch = latch_dir.join("dmp_executor.safety_stop");
    let executor_args = || {
        ros_common::RosArgs::parse([
            "test".to_owned(),
            "--ros-args".to_owned(),
            "-p".to_owned(),
            format!("safety_stop_file:={}", latch.display()),
        ])
        .map(|(args, _)| args)
    };
    let start_executor = || -> anyhow::Result<_> {
        let mut executor = dmp_executor::ros::builder(executor_args()?)?
            .domain_id(DOMAIN)
            .build()?;
        let running = dmp_executor::ros::start(&mut executor)?;
        Ok((executor, running))
    };
    let (executor, running) = start_executor()?;

    let mut peer = RosNode::builder("fake_arm_and_learner")
        .domain_id(DOMAIN)
        .build()?;
    let states = peer.create_publisher::<JointState>(JOINT_STATES_TOPIC, &qos::reliable(10))?;
    let parameters =
        peer.create_publisher::<PrimitiveParameters>(PARAMETERS_TOPIC, &qos::commands())?;
    let safety = peer.create_publisher::<Bool>("/dmp_executor/safety_stop", &qos::commands())?;
    let trajectories =
        peer.create_subscription::<JointTrajectory>(TRAJECTORY_TOPIC, &qos::reliable(10))?;
    let statuses =
        peer.create_subscription::<ExecutorStatus>("/dmp_executor/status", &qos::results())?;

    let demonstration =
        robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION)?;
    let (planner, joint_names) = dmp_executor::StrikePlanner::embedded(&Default::default())?;
    let rest = demonstration.start_positions();
    let state = JointState {
        name: joint_names.clone(),
        position: rest.to_vec(),
        velocity: vec![0.0; rest.len()],
        ..JointState::default()
    };
    // The arm publishes its state all the time, as joint_state_broadcaster does.
    let publishing = tokio::spawn(async move {
        loop {
            if let Err(e) = states.publish(state.clone()) {
                eprintln!("joint_states: {e:?}");
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    });
    let message = |episode, step| PrimitiveParameters {
        episode,
        step,
        omega: demonstration.omega().to_vec(),
        joint_names: joint_names.clone(),
        duration: planner.duration(),
        ..PrimitiveParameters::default()
    };

    let trajectory_stream = trajectories.async_stream();
    let status_stream = statuses.async_stream();
    futures::pin_mut!(trajectory_stream, status_stream);

    // Discovery and the first joint state: retry with new steps until one is accepted and
    // its trajectory arrives (the first volatile sample after matching may be lost).
    let started = Instant::now();
    let mut step = 0;
    let first = loop {
        if started.elapsed() > Duration::from_secs(30) {
            bail!("no accepted trajectory within 30 s");
        }
        parameters.publish(message(0, step))?;
        step += 1;
        let Ok(status) = next(&mut status_stream, "status").await else {
            continue;
        };
        if status.status == ExecutorStatus::STATUS_REJECTED {
            eprintln!("warm-up: {}", status.reason);
            tokio::time::sleep(Duration::from_millis(100)).await;
            continue;
        }
        if let Ok(trajectory) = next(&mut trajectory_stream, "trajectory").await {
            break (status, trajectory);
        }
    };
    let (status, trajectory) = first;
    assert_eq!(
        status.status,
        ExecutorStatus::STATUS_ACCEPTED,
        "{}",
        status.reason
    );
    assert_eq!(trajectory.joint_names, joint_names);
    let (planned, _) = planner.plan(
        &rest,
        &demonstration.omega(),
        dmp_executor::LimitMode::Clamp,
    )?;
    let planned = dmp_executor::msg::round_trip_times(planned)?;
    assert_eq!(trajectory.points.len(), planned.n_samples());
    for (point, expected) in trajectory.points.iter().zip(planned.points()) {
        let d = point.time_from_start;
        assert_eq!(d.sec as f64 + d.nanosec as f64 * 1e-9, expected.time);
        assert_eq!(point.positions, expected.positions);
        assert_eq!(point.velocities, expected.velocities);
    }

    // Latency: publish -> trajectory received, one message at a time.
    let rounds = rounds();
    let mut latencies = Vec::with_capacity(rounds as usize);
    for k in 0..rounds {
        let sent = Instant::now();
        parameters.publish(message(1, k))?;
        let received = next(&mut trajectory_stream, "trajectory")
            .await
            .with_context(|| format!("round {k}"))?;
        latencies.push(sent.elapsed());
        assert_eq!(received.points.len(), trajectory.points.len());
        let status = next(&mut status_stream, "status").await?;
        assert_eq!((status.episode, status.step), (1, k));
    }
    latencies.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let median = latencies[latencies.len() / 2];
    let p99 = latencies[(latencies.len() * 99).div_ceil(100) - 1];
    println!(
        "PrimitiveParameters -> JointTrajectory over DDS ({rounds} messages, {} points each): \
         median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        trajectory.points.len(),
        ms(median),
        ms(p99),
        ms(latencies[latencies.len() - 1]),
    );

    // The safety stop: an empty trajectory at once, then every parameters message refused.
    safety.publish(Bool { data: true })?;
    let stop = next(&mut trajectory_stream, "stop trajectory").await?;
    assert!(stop.points.is_empty());
    assert_eq!(stop.joint_names, joint_names);
    parameters.publish(message(2, 0))?;
    let status = next(&mut status_stream, "status").await?;
    assert_eq!(
        (status.status, status.reason.as_str()),
        (ExecutorStatus::STATUS_REJECTED, "safety stop engaged")
    );
    assert_eq!(std::fs::read_to_string(&latch)?, "engaged\n");

    // A restarted executor starts engaged: nobody re-sends the stop (the topic is volatile for
    // it), the latch holds it.
    running.abort();
    let _ = running.await;
    executor.shutdown().await;
    let (executor, running) = start_executor()?;
    let restarted = Instant::now();
    let mut episode = 3;
    let status = loop {
        // Sent after the restart, so not stale; repeated until the new executor has matched.
        parameters.publish(message(episode, 0))?;
        episode += 1;
        match next(&mut status_stream, "status after the restart").await {
            Ok(status) if status.episode >= 3 => break status,
            _ if restarted.elapsed() > Duration::from_secs(20) => {
                bail!("no status from the restarted executor within 20 s")
            }
            _ => {}
        }
    };
    assert_eq!(
        (status.status, status.reason.as_str()),
        (ExecutorStatus::STATUS_REJECTED, "safety stop engaged")
    );

    // Released by a best-effort volatile writer (the reader matches every writer); the next
    // command runs again.
    let release =
        peer.create_publisher::<Bool>("/dmp_executor/safety_stop", &qos::sensor_data())?;
    let released = Instant::now();
    let accepted = loop {
        release.publish(Bool { data: false })?;
        parameters.publish(message(episode, 0))?;
        episode += 1;
        match next(&mut status_stream, "status after the release").await {
            Ok(status) if status.status != ExecutorStatus::STATUS_REJECTED => break status,
            _ if released.elapsed() > Duration::from_secs(20) => {
                bail!("the executor did not take the release within 20 s")
            }
            _ => {}
        }
    };
    assert_eq!(accepted.status, ExecutorStatus::STATUS_ACCEPTED);
    assert_eq!(std::fs::read_to_string(&latch)?, "released\n");

    publishing.abort();
    let _ = publishing.await;
    running.abort();
    let _ = running.await;
    drop((parameters, safety, release));
    peer.shutdown().await;
    executor.shutdown().await;
    std::fs::remove_dir_all(&latch_dir)?;
    Ok(())
}
