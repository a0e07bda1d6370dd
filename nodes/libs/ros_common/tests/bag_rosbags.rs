//! Bags written by `ros_common::bag` are what ROS 2 tools read.
//!
//! `bag_reads_in_rosbags_and_mcap_ros2` writes a bag of standard and project types and has two
//! independent Python readers decode it (`read_bag.py`: rosbags' AnyReader on the rosbag2
//! directory, mcap_ros2 on the MCAP file); every decoded message must equal the one written. It
//! needs the interpreter of `scripts/python-env.sh` (`HOCKEY_PYTHON`, else `target/pyenv`).
//!
//! `recorder_writes_what_it_hears` opens DDS participants, so it runs only inside a loopback-only
//! network namespace (scripts/test.sh, tests/run_in_netns.sh), and checks so first.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{Context, ensure};
use hockey_msgs::builtin_interfaces::{Duration as RosDuration, Time};
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::msg::{EpisodeResult, PrimitiveParameters};
use hockey_msgs::rosgraph_msgs::Clock;
use hockey_msgs::std_msgs::Header;
use hockey_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use hockey_msgs::{RosMessage, cdr};
use ros_common::bag::BagWriter;
use ros_common::recorder::Recorder;
use ros_common::{RosNode, qos};
use serde_json::Value;

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 88;
/// The first log time (ns since the epoch) of the written bag.
const T0: u64 = 1_700_000_000_000_000_000;

/// A fresh, not yet existing directory for one bag.
fn bag_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("bag_rosbags-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn header(ns: u64, frame_id: &str) -> Header {
    Header {
        stamp: Time {
            sec: i32::try_from(ns / 1_000_000_000).expect("stamp in range"),
            nanosec: u32::try_from(ns % 1_000_000_000).expect("below 1e9"),
        },
        frame_id: frame_id.into(),
    }
}

fn joints() -> Vec<String> {
    (1..=7).map(|i| format!("lwr_joint_{i}")).collect()
}

/// One message as written: log and publish time, the message as JSON.
type Written = (u64, u64, Value);

/// What was written on each topic: its type and messages.
#[derive(Default)]
struct Expected {
    topics: BTreeMap<String, (&'static str, Vec<Written>)>,
}

impl Expected {
    fn write<M: RosMessage>(
        &mut self,
        bag: &mut BagWriter,
        topic: ros_common::bag::TopicId,
        name: &str,
        (log, publish): (u64, u64),
        message: &M,
    ) -> anyhow::Result<()> {
        bag.write(topic, log, publish, message)?;
        let entry = self
            .topics
            .entry(name.to_owned())
            .or_insert_with(|| (M::ROS_TYPE, Vec::new()));
        entry.1.push((log, publish, serde_json::to_value(message)?));
        Ok(())
    }
}

/// Writes the test bag: five topics, two of them of the project's own types, known values.
fn write_bag(dir: &Path) -> anyhow::Result<Expected> {
    let mut bag = BagWriter::create(dir)?;
    let mut expected = Expected::default();
    let trajectory = bag.add_topic::<JointTrajectory>(
        "/joint_trajectory_controller/joint_trajectory",
        &qos::reliable(10),
    )?;
    let puck = bag.add_topic::<PointStamped>("/target_puck", &qos::sensor_data())?;
    let result = bag.add_topic::<EpisodeResult>("/episode_result", &qos::results())?;
    let primitive = bag.add_topic::<PrimitiveParameters>("/primitive", &qos::commands())?;
    let clock = bag.add_topic::<Clock>("/clock", &qos::clock())?;
    for i in 0..5_u64 {
        let t = T0 + i * 10_000_000;
        let tick = Clock {
            clock: Time {
                sec: 0,
                nanosec: u32::try_from(i * 10_000_000)?,
            },
        };
        expected.write(&mut bag, clock, "/clock", (t, t), &tick)?;
        let point = PointStamped {
            header: header(t - 500, "table"),
            point: Point {
                x: 1.2 + 0.1 * i as f64,
                y: -0.05,
                z: 0.0,
            },
        };
        expected.write(&mut bag, puck, "/target_puck", (t + 1, t - 500), &point)?;
    }
    for step in 0..3_u32 {
        let t = T0 + u64::from(step) * 20_000_000 + 3;
        let omega: Vec<f64> = (0..14)
            .map(|j| f64::from(j) * 0.125 - f64::from(step))
            .collect();
        let parameters = PrimitiveParameters {
            header: header(t, ""),
            episode: 41,
            step,
            option: step % 2,
            omega: omega.clone(),
            joint_names: joints(),
            duration: 0.75,
        };
        expected.write(&mut bag, primitive, "/primitive", (t, t), &parameters)?;
        let command = JointTrajectory {
            header: header(t, "base_link"),
            joint_names: joints(),
            points: vec![
                JointTrajectoryPoint {
                    positions: omega[..7].to_vec(),
                    velocities: vec![0.0; 7],
                    accelerations: vec![],
                    effort: vec![],
                    time_from_start: RosDuration {
                        sec: 0,
                        nanosec: 10_000_000,
                    },
                },
                JointTrajectoryPoint {
                    positions: omega[..7].iter().map(|q| q + 0.01).collect(),
                    velocities: omega[7..].to_vec(),
                    accelerations: vec![],
                    effort: vec![],
                    time_from_start: RosDuration {
                        sec: 0,
                        nanosec: 20_000_000,
                    },
                },
            ],
        };
        let topic = "/joint_trajectory_controller/joint_trajectory";
        expected.write(&mut bag, trajectory, topic, (t + 1, t), &command)?;
    }
    let episode = EpisodeResult {
        header: header(T0 + 60_000_000, "base_link"),
        episode: 41,
        seed: u64::MAX - 7,
        strike_rewards: vec![-0.125, -0.5, -0.0625],
        zone_reward: 2.0,
        reward: 2.0 - 0.6875,
        target_initial: Point {
            x: 1.2,
            y: 0.0,
            z: 0.0,
        },
        target_final: Point {
            x: 1.95,
            y: 0.03,
            z: 0.0,
        },
        state_dim: 2,
        states: vec![1.2, 0.0, 1.5, 0.01, 1.8, 0.02, 1.95, 0.03],
        omega_dim: 14,
        omegas: vec![0.5; 42],
        options: vec![0, 1, 0],
        valid: true,
        failure_reason: String::new(),
    };
    let t = T0 + 60_000_000;
    expected.write(&mut bag, result, "/episode_result", (t, t), &episode)?;
    let summary = bag.finish()?;
    ensure!(summary.message_count == 5 + 5 + 3 + 3 + 1, "{summary:?}");
    Ok(expected)
}

/// The interpreter of scripts/python-env.sh: `HOCKEY_PYTHON`, else `target/pyenv/bin/python`.
fn python() -> anyhow::Result<PathBuf> {
    if let Some(python) = std::env::var_os("HOCKEY_PYTHON") {
        return Ok(python.into());
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../..");
    let python = workspace.join("target/pyenv/bin/python");
    ensure!(
        python.is_file(),
        "no Python environment: run scripts/python-env.sh (outside the test network namespace; it \
         installs rosbags, mcap and mcap-ros2-support into target/pyenv) or set HOCKEY_PYTHON to \
         its interpreter; {} does not exist",
        python.display()
    );
    Ok(python)
}

#[test]
#[ignore = "needs the Python environment of scripts/python-env.sh; scripts/test.sh runs it"]
fn bag_reads_in_rosbags_and_mcap_ros2() -> anyhow::Result<()> {
    let dir = bag_dir("rosbags");
    let expected = write_bag(&dir)?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_bag.py");
    let python = python()?;
    let output = Command::new(&python)
        .arg(&script)
        .arg(&dir)
        .output()
        .with_context(|| format!("run {}", python.display()))?;
    ensure!(
        output.status.success(),
        "read_bag.py failed ({}):\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    let read: Value = serde_json::from_slice(&output.stdout).context("read_bag.py output")?;

    let rosbags = &read["rosbags"];
    assert_eq!(rosbags["ros_distro"], "jazzy");
    assert_eq!(rosbags["message_count"], 17);
    assert_eq!(rosbags["start_time"], T0);
    let mcap = &read["mcap_ros2"];
    assert_eq!(mcap["profile"], "ros2");
    assert!(
        mcap["library"]
            .as_str()
            .is_some_and(|l| l.starts_with("hockey-hireps ros_common")),
        "{}",
        mcap["library"]
    );
    assert_eq!(mcap["chunk_compression"], serde_json::json!(["zstd"]));
    assert_eq!(mcap["message_count"], 17);
    assert_eq!(mcap["metadata"]["rosbag2"]["ROS_DISTRO"], "jazzy");

    for (topic, (ros_type, messages)) in &expected.topics {
        let in_rosbags = &rosbags["topics"][topic];
        assert_eq!(in_rosbags["type"], *ros_type, "{topic}");
        assert_eq!(in_rosbags["count"], messages.len(), "{topic}");
        let in_mcap = &mcap["topics"][topic];
        assert_eq!(in_mcap["type"], *ros_type, "{topic}");
        assert_eq!(in_mcap["schema_encoding"], "ros2msg", "{topic}");
        assert_eq!(in_mcap["message_encoding"], "cdr", "{topic}");
        let read_rosbags = in_rosbags["messages"]
            .as_array()
            .context("rosbags messages")?;
        let read_mcap = in_mcap["messages"].as_array().context("mcap messages")?;
        assert_eq!(read_rosbags.len(), messages.len(), "{topic}");
        assert_eq!(read_mcap.len(), messages.len(), "{topic}");
        for (i, (log, publish, message)) in messages.iter().enumerate() {
            assert_eq!(read_rosbags[i]["log_time"], *log, "{topic} #{i}");
            assert_eq!(
                read_rosbags[i]["message"], *message,
                "{topic} #{i} (rosbags)"
            );
            assert_eq!(read_mcap[i]["log_time"], *log, "{topic} #{i}");
            assert_eq!(read_mcap[i]["publish_time"], *publish, "{topic} #{i}");
            assert_eq!(
                read_mcap[i]["message"], *message,
                "{topic} #{i} (mcap_ros2)"
            );
        }
    }
    // The digests AnyReader checked the schemas against, and the QoS it parsed.
    assert_eq!(
        rosbags["topics"]["/episode_result"]["digest"],
        EpisodeResult::TYPE_HASH
    );
    assert_eq!(
        rosbags["topics"]["/episode_result"]["offered_qos_profiles"],
        serde_json::json!([{
            "history": "keep_last", "depth": 100, "reliability": "reliable",
            "durability": "transient_local", "deadline": [9_223_372_036_u64, 854_775_807],
            "liveliness": "automatic",
        }])
    );
    let metadata = &mcap["topics"]["/clock"]["channel_metadata"];
    assert_eq!(metadata["topic_type_hash"], Clock::TYPE_HASH);
    assert!(
        metadata["offered_qos_profiles"].as_str().is_some_and(
            |q| q.starts_with("- history: keep_last\n  depth: 1\n  reliability: best_effort\n")
        ),
        "{metadata}"
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

fn now_ns() -> u64 {
    let since_epoch = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    u64::try_from(since_epoch.as_nanos()).unwrap_or(u64::MAX)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (tests/run_in_netns.sh)"]
async fn recorder_writes_what_it_hears() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    const N: usize = 20;
    let dir = bag_dir("recorder");
    let start = now_ns();
    let mut talker = RosNode::builder("talker").domain_id(DOMAIN).build()?;
    let listener = RosNode::builder("recorder").domain_id(DOMAIN).build()?;
    let mut recorder = Recorder::new(listener, BagWriter::create(&dir)?)?;
    // Transient-local, depth 100: all N reach the recorder even if it matches after the writes.
    recorder.record::<PointStamped>("/recorded/points", &qos::results())?;
    recorder.record::<EpisodeResult>("/recorded/results", &qos::results())?;
    let points = talker.create_publisher::<PointStamped>("/recorded/points", &qos::results())?;
    let results = talker.create_publisher::<EpisodeResult>("/recorded/results", &qos::results())?;
    for i in 0..N {
        let point = PointStamped {
            header: header(now_ns(), "table"),
            point: Point {
                x: i as f64,
                y: 0.5,
                z: 0.0,
            },
        };
        points
            .publish(point)
            .map_err(|e| anyhow::anyhow!("publish: {e:?}"))?;
        let result = EpisodeResult {
            episode: i as u64,
            ..EpisodeResult::default()
        };
        results
            .publish(result)
            .map_err(|e| anyhow::anyhow!("publish: {e:?}"))?;
    }
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    while recorder.message_count() < 2 * N as u64 && tokio::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let summary = recorder.finish().await?;
    drop((points, results));
    talker.shutdown().await;
    let end = now_ns();
    assert_eq!(
        summary.topics,
        [
            ("/recorded/points".to_owned(), N as u64),
            ("/recorded/results".to_owned(), N as u64)
        ]
    );

    // Read back with the Rust mcap reader, independently of the writer's own counts.
    let bytes = std::fs::read(&summary.mcap_path)?;
    let mut xs = Vec::new();
    let mut episodes = Vec::new();
    for message in mcap::MessageStream::new(&bytes)? {
        let message = message?;
        assert!(
            (start..=end).contains(&message.log_time),
            "log time is the receive time"
        );
        assert!(
            message.publish_time <= message.log_time,
            "sent before received"
        );
        let schema = message.channel.schema.as_ref().context("schema")?;
        assert_eq!(schema.encoding, "ros2msg");
        match message.channel.topic.as_str() {
            "/recorded/points" => {
                assert_eq!(schema.name, PointStamped::ROS_TYPE);
                xs.push(cdr::decode::<PointStamped>(&message.data)?.point.x);
            }
            "/recorded/results" => {
                assert_eq!(schema.name, EpisodeResult::ROS_TYPE);
                episodes.push(cdr::decode::<EpisodeResult>(&message.data)?.episode);
            }
            other => anyhow::bail!("unexpected topic {other}"),
        }
    }
    assert_eq!(xs, (0..N).map(|i| i as f64).collect::<Vec<_>>());
    assert_eq!(episodes, (0..N as u64).collect::<Vec<_>>());
    let summary_section = mcap::Summary::read(&bytes)?.context("an MCAP summary")?;
    let stats = summary_section.stats.context("statistics")?;
    assert_eq!(stats.message_count, 2 * N as u64);
    let yaml = std::fs::read_to_string(dir.join("metadata.yaml"))?;
    assert!(
        yaml.contains(&format!("  message_count: {}\n", 2 * N)),
        "{yaml}"
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
