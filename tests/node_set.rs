//! End-to-end tests of the node set over DDS: `hockey train` without `--in-process` starts the
//! five nodes as separate processes (`hockey node <name>`), which learn over DDS.
//!
//! - the rewards, episode by episode, equal those of the in-process run with the same seed
//!   (both algorithms);
//! - `--record` writes a ROS 2 bag that the `rosbags` library reads back, message counts and
//!   values checked against the run's own files.
//!
//! Every test opens DDS participants, so all are `#[ignore]`d: `scripts/test.sh` runs them in a
//! loopback-only network namespace (the project's network rule), each in its own DDS domain.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

mod common;
use common::python;

fn tempdir(name: &str) -> PathBuf {
    common::tempdir("node-set", name)
}

fn hockey() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hockey"))
}

/// Runs `hockey train` with `args` in DDS domain `domain`; panics with its output on failure.
fn train(domain: u16, args: &[&str]) {
    let out = hockey()
        .arg("train")
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "hockey train {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The rows of a CSV file: header, then records.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

fn same_episodes_over_dds_and_in_process(domain: u16, algorithm: &str, episodes: &str) {
    same_run_over_dds_and_in_process(domain, algorithm, &["--algorithm", algorithm], episodes);
}

/// [`same_episodes_over_dds_and_in_process`] for the `hockey train` flags `flags`; `label` names
/// the runs' directories.
fn same_run_over_dds_and_in_process(domain: u16, label: &str, flags: &[&str], episodes: &str) {
    ros_common::assert_loopback_only_network();
    let (local, remote) = (
        tempdir(&format!("{label}-local")),
        tempdir(&format!("{label}-dds")),
    );
    let common = [flags, &["--seed", "4", "--episodes", episodes]].concat();
    let local_out = local.to_str().unwrap();
    let remote_out = remote.to_str().unwrap();
    train(
        domain,
        &[&common[..], &["--in-process", "--out", local_out]].concat(),
    );
    train(domain, &[&common[..], &["--out", remote_out]].concat());
    for file in ["updates.csv", "learning-curve.svg", "episodes-top-down.svg"] {
        assert!(remote.join(file).is_file(), "{file} over DDS");
    }
    // The picture refreshed at every update is the same episode drawn the same way: over DDS
    // it is replayed from the episode's reset seed and primitives.
    let latest = "latest-episode-top-down.svg";
    assert_eq!(
        std::fs::read_to_string(remote.join(latest)).unwrap(),
        std::fs::read_to_string(local.join(latest)).unwrap(),
        "{latest}"
    );
    let (header, in_process) = csv(&local.join("episodes.csv"));
    let (dds_header, over_dds) = csv(&remote.join("episodes.csv"));
    assert_eq!(header, dds_header);
    assert_eq!(in_process.len(), episodes.parse::<usize>().unwrap());
    // Every column, episode by episode, as text: the same bits (floats print exactly).
    for (i, (a, b)) in in_process.iter().zip(&over_dds).enumerate() {
        assert_eq!(a, b, "episode row {i} differs");
    }
    assert_eq!(in_process.len(), over_dds.len());
    // The learner's updates too: same iterations, same KL.
    let (_, local_updates) = csv(&local.join("updates.csv"));
    let (_, dds_updates) = csv(&remote.join("updates.csv"));
    assert!(
        !local_updates.is_empty(),
        "the run was too short for an update"
    );
    assert_eq!(local_updates.len(), dds_updates.len());
    for (a, b) in local_updates.iter().zip(&dds_updates) {
        assert_eq!(a[..5], b[..5], "update rows differ");
    }
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn time_indexed_over_dds_equals_in_process() {
    same_episodes_over_dds_and_in_process(61, "time-indexed", "120");
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn episodic_over_dds_equals_in_process() {
    same_episodes_over_dds_and_in_process(62, "episodic", "60");
}

/// The model-based learner over DDS: the learner node fits the same GP and imagines the same
/// episodes as the in-process run (two updates, the second with a held-out check).
#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn model_based_over_dds_equals_in_process() {
    same_episodes_over_dds_and_in_process(65, "model-based", "120");
}

/// The real-robot preset over DDS: its task-space covariance reaches the learner node as the
/// initial_covariance parameter and its step-size adaptation through the hireps group; the
/// episodes and updates are those of the in-process run (four updates of ten episodes).
#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn real_robot_preset_over_dds_equals_in_process() {
    let flags = ["--preset", "real-robot", "--target-start", "fixed"];
    same_run_over_dds_and_in_process(66, "real-robot", &flags, "40");
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn recorded_bag_reads_back_in_rosbags() {
    ros_common::assert_loopback_only_network();
    let dir = tempdir("record");
    let bag = dir.join("bag");
    let out = dir.join("run");
    train(
        63,
        &[
            "--episodes",
            "12",
            "--seed",
            "2",
            "--out",
            out.to_str().unwrap(),
            "--record",
            bag.to_str().unwrap(),
        ],
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_run_bag.py");
    let output = Command::new(python())
        .arg(&script)
        .arg(&bag)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    // Distinct messages: a transient-local sample that RustDDS delivered twice (it re-sends the
    // history when endpoints match again) is recorded twice, as any recorder would.
    let counts = &summary["unique"];
    // One result per episode attempt (an attempt that failed, e.g. at start-up, is recorded
    // too, marked invalid), three strikes each, one trajectory per strike.
    let at_least = |topic: &str, n: u64| {
        let count = counts[topic].as_u64().unwrap_or(0);
        assert!(count >= n, "{topic}: {count} < {n}: {summary}");
    };
    at_least("/episode_manager/episode_result", 12);
    for topic in [
        "/episode_manager/strike_result",
        "/simulator/strike_result",
        "/joint_trajectory_controller/joint_trajectory",
        "/learner/primitive_parameters",
    ] {
        at_least(topic, 36);
    }
    // /clock is best-effort keep-last 1 (as rclcpp's): the recorder hears some ticks only.
    assert!(counts["/clock"].as_u64().unwrap() >= 12, "{summary}");
    assert!(counts["/joint_states"].as_u64().unwrap() > 36, "{summary}");
    assert!(
        counts["/simulator/target_puck"].as_u64().unwrap() > 36,
        "{summary}"
    );
    // The recorded rewards are the run's: episodes.csv's reward column, in order.
    let (header, rows) = csv(&out.join("episodes.csv"));
    let reward = header.iter().position(|c| c == "reward").unwrap();
    let from_csv: Vec<f64> = rows.iter().map(|r| r[reward].parse().unwrap()).collect();
    let from_bag: Vec<f64> = summary["episode_rewards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(from_bag, from_csv);
    // Trajectories carry the URDF's joint names.
    assert_eq!(
        summary["joint_names"],
        serde_json::json!([
            "lwr_joint_1",
            "lwr_joint_2",
            "lwr_joint_3",
            "lwr_joint_4",
            "lwr_joint_5",
            "lwr_joint_6",
            "lwr_joint_7"
        ])
    );
}

/// `hockey operator` answers a reset once Enter is pressed, with the start the seed draws.
#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn the_operator_answers_a_reset_after_enter() {
    use hockey_msgs::srv::{ResetPuck, ResetPuckRequest};
    use std::io::Write;
    ros_common::assert_loopback_only_network();
    let mut operator = hockey()
        .arg("operator")
        .env("ROS_DOMAIN_ID", "64")
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let response = runtime.block_on(async {
        let mut node = ros_common::RosNode::builder("reset_caller")
            .domain_id(64)
            .build()
            .unwrap();
        let client = ros_common::service::create_client::<ResetPuck>(
            &mut node,
            "/operator/reset_puck",
            &ros_common::qos::reliable(10),
        )
        .unwrap();
        tokio::time::timeout(Duration::from_secs(20), client.wait_for_server(&node))
            .await
            .expect("the operator's service appears");
        let request = ResetPuckRequest {
            sample: true,
            seed: 77,
            episode: 5,
            ..ResetPuckRequest::default()
        };
        let mut stdin = operator.stdin.take().unwrap();
        // The operator presses Enter while the request waits (the first one may be lost),
        // until it is answered.
        let answered = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let pressing = std::thread::spawn({
            let answered = answered.clone();
            move || {
                for _ in 0..40 {
                    std::thread::sleep(Duration::from_millis(250));
                    if answered.load(std::sync::atomic::Ordering::SeqCst)
                        || writeln!(stdin).is_err()
                    {
                        break;
                    }
                }
                stdin
            }
        });
        let mut answer = None;
        for _ in 0..10 {
            if let Ok(response) = client.call(request, Duration::from_secs(2)).await {
                answer = Some(response);
                break;
            }
        }
        answered.store(true, std::sync::atomic::Ordering::SeqCst);
        // The manager's retry of a request answered meanwhile: answered alike, nobody asked.
        let repeat = client.call(request, Duration::from_millis(500)).await;
        drop(client);
        node.shutdown().await;
        let _stdin = pressing.join();
        let answer = answer.expect("a reset response");
        assert_eq!(repeat.expect("a repeat answered without Enter"), answer);
        answer
    });
    let _ = operator.kill();
    let _ = operator.wait();
    assert!(response.success, "{}", response.message);
    let expected = hockey::hockey::HockeyTask::embedded()
        .unwrap()
        .world()
        .target_start_from_seed(77);
    assert_eq!([response.position.x, response.position.y], expected);
}
