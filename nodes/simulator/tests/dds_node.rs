//! End to end over DDS: the simulator runner on one RosNode, a stand-in episode manager on
//! another that calls `/simulator/reset_puck`, publishes the demonstration on the arm topic and
//! receives `/simulator/strike_result` and `/simulator/target_puck`; the result must equal the
//! same strike run in process.
//!
//! DDS discovery multicasts, so this test is `#[ignore]`d and refuses to run unless this
//! process's network namespace has only `lo` (the project's network rule). Run it with
//! `unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4
//! dev lo; exec cargo test -p simulator --offline -- --include-ignored'`.
#![cfg(feature = "ros")]

use std::time::{Duration, Instant};

use futures::StreamExt;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::StrikeResult;
use hockey_msgs::srv::{ResetPuck, ResetPuckRequest};
use hockey_msgs::trajectory_msgs::JointTrajectory;
use robot_model::Demonstration;
use ros_common::{RosArgs, RosNode, qos, service};
use simulator::HockeyWorld;
use simulator::msg::{trajectory_from_msg, trajectory_to_msg};
use simulator::node::{ARM_TOPIC, Config};

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 89;
const SEED: u64 = 11;
const EPISODE: u64 = 4;

/// Waits for the next message of a stream, up to `seconds`.
async fn next<S, M, E>(stream: &mut S, seconds: u64, what: &str) -> anyhow::Result<M>
where
    S: futures::Stream<Item = Result<(M, ros_common::ros2_client::MessageInfo), E>> + Unpin,
    E: std::fmt::Debug,
{
    let item = tokio::time::timeout(Duration::from_secs(seconds), stream.next())
        .await
        .map_err(|_| anyhow::anyhow!("no {what} within {seconds} s"))?
        .ok_or_else(|| anyhow::anyhow!("{what}: stream ended"))?;
    item.map(|(message, _)| message)
        .map_err(|e| anyhow::anyhow!("{what}: {e:?}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (see the file docs)"]
async fn reset_and_strike_over_dds_match_the_in_process_world() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let mut simulator_node = simulator::ros::builder(RosArgs::default())?
        .domain_id(DOMAIN)
        .build()?;
    let config: Config = simulator_node.config()?;
    let running = simulator::ros::start(&mut simulator_node)?;

    let mut manager = RosNode::builder("episode_manager")
        .domain_id(DOMAIN)
        .build()?;
    let reset = service::create_client::<ResetPuck>(
        &mut manager,
        "/simulator/reset_puck",
        &qos::reliable(10),
    )?;
    let arm = manager.create_publisher::<JointTrajectory>(ARM_TOPIC, &qos::reliable(10))?;
    let results =
        manager.create_subscription::<StrikeResult>("/simulator/strike_result", &qos::results())?;
    let targets = manager
        .create_subscription::<PointStamped>("/simulator/target_puck", &qos::reliable(10))?;

    // The same strike in process.
    let mut world = HockeyWorld::new(config.simulator_config(), config.robot()?)?;
    let demonstration = Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION)?;
    let trajectory = trajectory_to_msg(demonstration.trajectory(), world.robot());
    let start = world.target_start_from_seed(SEED);
    world.reset_episode(start);
    let expected = world.strike(&trajectory_from_msg(&trajectory, world.robot())?)?;

    tokio::time::timeout(Duration::from_secs(20), reset.wait_for_server(&manager))
        .await
        .map_err(|_| anyhow::anyhow!("no reset_puck server within 20 s"))?;
    let request = ResetPuckRequest {
        sample: true,
        seed: SEED,
        episode: EPISODE,
        ..ResetPuckRequest::default()
    };
    // A first request right after matching can be lost (docs/dds-notes.md): retry on a timeout.
    let mut response = None;
    for _ in 0..5 {
        match reset.call(request, Duration::from_secs(3)).await {
            Ok(answer) => {
                response = Some(answer);
                break;
            }
            Err(e) => eprintln!("reset_puck: {e}, retrying"),
        }
    }
    let response = response.ok_or_else(|| anyhow::anyhow!("reset_puck never answered"))?;
    assert!(response.success, "{}", response.message);
    assert_eq!([response.position.x, response.position.y], start);
    let reset_stamp = response.stamp;

    let result_stream = results.async_stream();
    let target_stream = targets.async_stream();
    futures::pin_mut!(result_stream, target_stream);

    // Never send a motion command before the driver has matched (ros_common::qos docs).
    let deadline = Instant::now() + Duration::from_secs(20);
    while arm.get_subscription_count(manager.ros_node()) == 0 {
        anyhow::ensure!(
            Instant::now() < deadline,
            "the simulator never matched the arm topic"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let sent = Instant::now();
    arm.async_publish(trajectory)
        .await
        .map_err(|e| anyhow::anyhow!("publishing the trajectory: {e:?}"))?;
    let result: StrikeResult = next(&mut result_stream, 30, "strike result").await?;
    let strike_time = sent.elapsed();
    eprintln!(
        "strike over DDS: {:.1} ms from publishing the trajectory to its StrikeResult \
         ({:.2} s simulated)",
        strike_time.as_secs_f64() * 1e3,
        expected.duration_s
    );

    assert!(result.valid, "{}", result.failure_reason);
    assert_eq!((result.episode, result.step), (EPISODE, 0));
    assert_eq!(result.min_distance, expected.min_distance_m);
    assert_eq!(
        [result.target_final.x, result.target_final.y],
        expected.target_final_xy_m
    );
    assert_eq!(
        [result.control_final.x, result.control_final.y],
        expected.control_final_xy_m
    );
    assert!(result.header.stamp > reset_stamp);

    // The target puck at rest: the first one stamped at or after the result.
    let target = loop {
        let point: PointStamped = next(&mut target_stream, 20, "target puck").await?;
        if point.header.stamp >= result.header.stamp {
            break point;
        }
    };
    assert_eq!([target.point.x, target.point.y], expected.target_final_xy_m);
    assert_eq!(target.header.frame_id, "world");

    running.abort();
    let _ = running.await;
    manager.shutdown().await;
    simulator_node.shutdown().await;
    Ok(())
}
