//! DDS smoke tests: RosNodes in this one process talk over loopback.
//!
//! They open DDS participants, and DDS discovery multicasts: they must only run inside a private
//! network namespace that has nothing but loopback (the project's network rule). So they are
//! `#[ignore]`d, and `tests/run_in_netns.sh` runs them in such a namespace; each also refuses to
//! start if it sees any network interface besides `lo`.

use std::time::Duration;

use futures::StreamExt;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::rosgraph_msgs::Clock as ClockMsg;
use hockey_msgs::std_msgs::Header;
use ros_common::{ParamValue, RosArgs, RosNode, qos};

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 87;

fn args(rules: &[&str]) -> RosArgs {
    let mut argv = vec!["--ros-args"];
    argv.extend_from_slice(rules);
    RosArgs::parse(argv).expect("ROS args").0
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (tests/run_in_netns.sh)"]
async fn point_stamped_on_a_remapped_topic() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let mut talker = RosNode::builder("talker")
        .args(args(&["-r", "points:=/smoke/points", "-p", "frame:=table"]))
        .domain_id(DOMAIN)
        .build()?;
    let mut listener = RosNode::builder("listener")
        .namespace("/smoke")
        .domain_id(DOMAIN)
        .build()?;
    assert_eq!(talker.names().resolve_topic("points")?, "/smoke/points");
    assert_eq!(listener.names().resolve_topic("points")?, "/smoke/points");
    assert_eq!(
        talker.params().get("frame"),
        Some(&ParamValue::String("table".into()))
    );

    let publisher = talker.create_publisher::<PointStamped>("points", &qos::commands())?;
    let subscription = listener.create_subscription::<PointStamped>("points", &qos::commands())?;
    let sent = PointStamped {
        header: Header {
            stamp: Time {
                sec: 12,
                nanosec: 345,
            },
            frame_id: "table".into(),
        },
        point: Point {
            x: 1.5,
            y: -0.25,
            z: 0.0125,
        },
    };
    // Never assume the first sample arrives (docs/dds-notes.md): publish until one does.
    let message = sent.clone();
    let publishing = tokio::spawn(async move {
        loop {
            if let Err(e) = publisher.publish(message.clone()) {
                eprintln!("publish: {e:?}");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    });
    let received = {
        let stream = subscription.async_stream();
        futures::pin_mut!(stream);
        tokio::time::timeout(Duration::from_secs(30), stream.next()).await
    };
    publishing.abort();
    let _ = publishing.await;
    drop(subscription);
    let (got, _info) = received
        .map_err(|_| anyhow::anyhow!("no PointStamped within 30 s"))?
        .ok_or_else(|| anyhow::anyhow!("subscription stream ended"))?
        .map_err(|e| anyhow::anyhow!("read: {e:?}"))?;
    assert_eq!(got, sent);
    listener.shutdown().await;
    talker.shutdown().await;
    Ok(())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (tests/run_in_netns.sh)"]
async fn sim_clock_follows_the_clock_topic() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let mut simulator = RosNode::builder("simulator").domain_id(DOMAIN).build()?;
    let learner = RosNode::builder("learner")
        .args(args(&["-p", "use_sim_time:=true"]))
        .domain_id(DOMAIN)
        .build()?;
    let sim_clock = learner.sim_clock().expect("use_sim_time gives a sim clock");
    assert_eq!(
        learner.clock().now(),
        Time::default(),
        "zero before the first tick"
    );
    let publisher = simulator.create_publisher::<ClockMsg>("/clock", &qos::clock())?;
    let ticking = tokio::spawn(async move {
        for step in 1_i64.. {
            let clock = Time::from_nanos(step * 100_000_000).expect("in range");
            let _ = publisher.publish(ClockMsg { clock });
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    });
    let reached = tokio::time::timeout(
        Duration::from_secs(30),
        sim_clock.wait_until(Time { sec: 3, nanosec: 0 }),
    )
    .await;
    ticking.abort();
    let _ = ticking.await;
    reached.map_err(|_| anyhow::anyhow!("sim time did not reach 3 s within 30 s"))?;
    assert!(learner.clock().now() >= Time { sec: 3, nanosec: 0 });
    learner.shutdown().await;
    simulator.shutdown().await;
    Ok(())
}
