//! Interoperability and hostile-input tests of the node set against an independent DDS: the
//! Cyclone DDS Python binding (PyPI `cyclonedds` 11.0.1, the DDS of rmw_cyclonedds_cpp), driven
//! through `tests/interop/cyclone_peer.py` (types in `tests/interop/ros2_types.py`, written from
//! the `.msg` files, not from the Rust structs). Each test starts the node binaries as child
//! processes (`hockey node <name> --ros-args ...`, in a domain of its own), runs one peer
//! subcommand and asserts on the one JSON line it prints.
//!
//! Every test opens DDS participants, so all are `#[ignore]`d and refuse to run outside a
//! loopback-only network namespace (the project's network rule). Run them with
//!
//! ```text
//! cargo build --tests && scripts/python-env.sh          # with the network
//! unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; \
//!     ip route add 224.0.0.0/4 dev lo; exec cargo test --offline --test interop -- --include-ignored'
//! ```
//!
//! Node logs go to `target/interop/<test>/<node>.log`. The nodes run as `hockey node <name>`;
//! `HOCKEY_INTEROP_NODE_DIR=target/debug` runs the nodes' own binaries instead (test (b) always
//! needs `hockey train`).

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{NODES, NodeSet, log_dir, root};

impl NodeSet {
    /// The whole set, configured as `hockey train` does over DDS with ground-truth state
    /// (src/main.rs, `train_hockey_over_dds`); the episode manager asks for `episodes`.
    pub fn start_all(&mut self, domain: u16, episodes: u64) {
        self.start("simulator", domain, &["-p", "publish_depth:=false"]);
        self.start("dmp_executor", domain, &["-p", "use_sim_time:=true"]);
        self.start(
            "learner",
            domain,
            &["-p", "use_sim_time:=true", "-p", "seed:=0"],
        );
        self.start("puck_tracker", domain, &["-p", "use_sim_time:=true"]);
        let episodes = format!("episodes:={episodes}");
        self.start(
            "episode_manager",
            domain,
            &[
                "-p",
                &episodes,
                "-p",
                "seed:=0",
                "-p",
                "use_sim_time:=true",
                "-r",
                "/puck_tracker/target_puck:=/simulator/target_puck",
            ],
        );
    }
}

/// The URDF's arm joints, in order.
fn urdf_joints() -> Vec<String> {
    (1..=7).map(|i| format!("lwr_joint_{i}")).collect()
}

/// The interpreter of `scripts/python-env.sh` (made outside the namespace: it needs the network).
fn python() -> PathBuf {
    let python = root().join("target/pyenv/bin/python");
    assert!(
        python.exists(),
        "{} missing: run scripts/python-env.sh (with the network, outside the test namespace)",
        python.display()
    );
    python
}

/// A running peer subcommand.
struct Peer {
    child: Child,
    what: String,
}

impl Peer {
    fn spawn(domain: u16, args: &[&str]) -> Self {
        let child = Command::new(python())
            .arg(root().join("tests/interop/cyclone_peer.py"))
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting the Python peer");
        Self {
            child,
            what: args.join(" "),
        }
    }

    /// Waits for the peer; returns its exit success and its JSON report.
    fn finish(self) -> (bool, Value) {
        let started = Instant::now();
        let output = self.child.wait_with_output().expect("peer output");
        let stdout = String::from_utf8_lossy(&output.stdout);
        let stderr = String::from_utf8_lossy(&output.stderr);
        if !stderr.trim().is_empty() {
            eprintln!("peer {} stderr:\n{stderr}", self.what);
        }
        let line = stdout.lines().rev().find(|l| l.starts_with('{'));
        let report: Value = match line {
            Some(line) => serde_json::from_str(line)
                .unwrap_or_else(|e| panic!("peer {}: bad JSON ({e}): {line}", self.what)),
            None => panic!("peer {} printed no JSON; stdout: {stdout}", self.what),
        };
        eprintln!(
            "peer {} ({:.1} s after wait): {}",
            self.what,
            started.elapsed().as_secs_f64(),
            truncate(&report.to_string(), 3000)
        );
        (output.status.success(), report)
    }
}

fn peer(domain: u16, args: &[&str]) -> (bool, Value) {
    Peer::spawn(domain, args).finish()
}

fn truncate(s: &str, n: usize) -> &str {
    match s.char_indices().nth(n) {
        Some((i, _)) => &s[..i],
        None => s,
    }
}

/// params/demonstration.csv (time + 7 positions per row) as the peer's trajectory JSON.
fn demonstration_json(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("params/demonstration.csv")).expect("csv");
    let points: Vec<Value> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse().expect("number"))
                .collect();
            serde_json::json!({"time_from_start": values[0], "positions": &values[1..]})
        })
        .collect();
    assert!(points.len() > 10, "demonstration too short");
    let path = dir.join("demonstration.json");
    let mut file = File::create(&path).expect("json");
    let json = serde_json::json!({"joint_names": urdf_joints(), "points": points});
    write!(file, "{json}").expect("write json");
    path
}

fn node<'a>(report: &'a Value, name: &str) -> Option<&'a Value> {
    report["nodes"]
        .as_array()?
        .iter()
        .find(|n| n["name"] == name && n["namespace"] == "/")
}

/// `(topic, type)` pairs that `node` publishes (`publishes`) or subscribes (`subscribes`).
fn endpoints(node: &Value, key: &str) -> Vec<(String, String)> {
    node[key]
        .as_array()
        .map(|list| {
            list.iter()
                .map(|e| {
                    (
                        e["topic"].as_str().unwrap_or("?").to_owned(),
                        e["type"].as_str().unwrap_or("?").to_owned(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

fn has(list: &[(String, String)], topic: &str, ty: &str) -> bool {
    list.iter().any(|(t, y)| t == topic && y == ty)
}

/// The python types serialise to the rosbags golden bytes of msgs/fixtures (no DDS, but kept
/// with the others: it needs scripts/python-env.sh).
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn python_types_match_the_golden_cdr() {
    ros_common::assert_loopback_only_network();
    let (ok, report) = peer(0, &["selfcheck"]);
    assert!(ok, "{report}");
    assert_eq!(report["mismatched"], serde_json::json!([]));
}

/// (a) Cyclone reads `ros_discovery_info`: all five nodes with their names and namespaces,
/// and (through the DDS built-in topics) the topics and types of docs/nodes.md.
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn a_discovery_lists_all_five_nodes_with_their_topics() {
    ros_common::assert_loopback_only_network();
    let domain = 71;
    let mut nodes = NodeSet::new(log_dir("discovery"));
    // Idle: the manager waits for the reset service only; a huge budget keeps it running.
    nodes.start_all(domain, 1_000_000);
    let mut args = vec!["discover", "--timeout", "30", "--expect"];
    args.extend(NODES);
    let (ok, report) = peer(domain, &args);
    assert!(ok, "missing nodes: {}", report["missing"]);
    let msg = |t: &str| format!("hockey_msgs::msg::dds_::{t}_");
    let expectations: [(&str, &str, &str, String); 16] = [
        (
            "learner",
            "subscribes",
            "rt/episode_manager/decision_request",
            msg("DecisionRequest"),
        ),
        (
            "learner",
            "subscribes",
            "rt/episode_manager/episode_result",
            msg("EpisodeResult"),
        ),
        (
            "learner",
            "publishes",
            "rt/learner/primitive_parameters",
            msg("PrimitiveParameters"),
        ),
        (
            "learner",
            "publishes",
            "rt/learner/status",
            msg("LearnerStatus"),
        ),
        (
            "dmp_executor",
            "subscribes",
            "rt/learner/primitive_parameters",
            msg("PrimitiveParameters"),
        ),
        (
            "dmp_executor",
            "subscribes",
            "rt/joint_states",
            "sensor_msgs::msg::dds_::JointState_".into(),
        ),
        (
            "dmp_executor",
            "subscribes",
            "rt/dmp_executor/safety_stop",
            "std_msgs::msg::dds_::Bool_".into(),
        ),
        (
            "dmp_executor",
            "publishes",
            "rt/joint_trajectory_controller/joint_trajectory",
            "trajectory_msgs::msg::dds_::JointTrajectory_".into(),
        ),
        (
            "dmp_executor",
            "publishes",
            "rt/dmp_executor/status",
            msg("ExecutorStatus"),
        ),
        (
            "simulator",
            "subscribes",
            "rt/joint_trajectory_controller/joint_trajectory",
            "trajectory_msgs::msg::dds_::JointTrajectory_".into(),
        ),
        (
            "simulator",
            "publishes",
            "rt/simulator/strike_result",
            msg("StrikeResult"),
        ),
        (
            "simulator",
            "publishes",
            "rt/simulator/target_puck",
            "geometry_msgs::msg::dds_::PointStamped_".into(),
        ),
        (
            "simulator",
            "publishes",
            "rt/clock",
            "rosgraph_msgs::msg::dds_::Clock_".into(),
        ),
        (
            "puck_tracker",
            "subscribes",
            "rt/depth/image_raw",
            "sensor_msgs::msg::dds_::Image_".into(),
        ),
        (
            "episode_manager",
            "publishes",
            "rt/episode_manager/decision_request",
            msg("DecisionRequest"),
        ),
        (
            "episode_manager",
            "subscribes",
            "rt/simulator/strike_result",
            msg("StrikeResult"),
        ),
    ];
    let mut wrong = Vec::new();
    for (name, key, topic, ty) in &expectations {
        let Some(n) = node(&report, name) else {
            wrong.push(format!("{name}: not listed"));
            continue;
        };
        if !has(&endpoints(n, key), topic, ty) {
            wrong.push(format!(
                "{name} {key} no {topic} [{ty}]: has {:?}",
                endpoints(n, key)
            ));
        }
    }
    // The simulator serves the reset (rmw_fastrtps-style request/reply topics).
    if let Some(n) = node(&report, "simulator") {
        let served = endpoints(n, "subscribes");
        if !has(
            &served,
            "rq/simulator/reset_puckRequest",
            "hockey_msgs::srv::dds_::ResetPuck_Request_",
        ) {
            wrong.push(format!(
                "simulator serves no rq/simulator/reset_puckRequest: {served:?}"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert!(nodes.dead().is_empty(), "{:?}", nodes.dead());
}

/// (b) With the whole set running a short `hockey train`, Cyclone decodes the JointTrajectory
/// messages on the arm topic: the URDF's joint names, points, and every point within the URDF
/// position/velocity limits and the 60 rad/s^2 acceleration bound (also by finite differences).
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn b_trajectories_of_a_short_training_run_decode_within_the_limits() {
    ros_common::assert_loopback_only_network();
    let domain = 72;
    let dir = log_dir("train");
    let out = dir.join("run");
    let _ = std::fs::remove_dir_all(&out);
    // 4 episodes of 3 strikes: 12 trajectories, of which Cyclone must decode 9. The arm reader
    // is volatile and started first, but the executor is a new participant: its first
    // trajectory, about 60 ms after it starts, can go out before its writer has matched
    // Cyclone's reader (it waits only for some reader, the simulator's), and is then not
    // Cyclone's to receive (seen once in CI: 8 of 9 with 3 episodes).
    let arm = Peer::spawn(
        domain,
        &["arm", "--count", "9", "--check-limits", "--timeout", "240"],
    );
    std::thread::sleep(Duration::from_secs(2));
    let train = Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["train", "--episodes", "4", "--no-respawn", "--out"])
        .arg(&out)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdin(Stdio::null())
        .output()
        .expect("hockey train");
    let (ok, report) = arm.finish();
    assert!(
        train.status.success(),
        "hockey train failed: {}\n{}",
        String::from_utf8_lossy(&train.stdout),
        String::from_utf8_lossy(&train.stderr)
    );
    assert!(ok, "arm peer: {report}");
    assert_eq!(
        report["joint_names"],
        serde_json::json!([urdf_joints()]),
        "joint names of the trajectories"
    );
    assert!(
        report["trajectories"].as_u64().unwrap_or(0) >= 9,
        "{report}"
    );
    assert_eq!(
        report["violating_trajectories"], 0,
        "{}",
        report["violations"]
    );
    for count in report["point_counts"].as_array().expect("point counts") {
        assert!(
            count.as_u64().unwrap_or(0) > 1,
            "a trajectory of {count} points"
        );
    }
}

/// (c) + (d) A JointTrajectory published by Cyclone (the demonstration of
/// params/demonstration.csv) is executed by the simulator: a valid StrikeResult arrives on
/// `/simulator/strike_result` (transient-local results QoS), and PointStamped puck states on
/// `/simulator/target_puck` are read, one stamped at or after the result.
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn c_d_simulator_executes_a_foreign_trajectory_and_publishes_puck_states() {
    ros_common::assert_loopback_only_network();
    let domain = 73;
    let dir = log_dir("command");
    let trajectory = demonstration_json(&dir);
    let mut nodes = NodeSet::new(dir);
    nodes.start("simulator", domain, &["-p", "publish_depth:=false"]);
    let (ok, report) = peer(
        domain,
        &[
            "command",
            "--trajectory",
            trajectory.to_str().expect("utf-8"),
            "--timeout",
            "60",
        ],
    );
    assert!(ok, "command peer: {report}");
    let result = &report["strike_result"];
    assert_eq!(result["valid"], true, "{result}");
    assert_eq!(result["failure_reason"], "", "{result}");
    let min_distance = result["min_distance"].as_f64().expect("min_distance");
    assert!(min_distance.is_finite() && min_distance >= 0.0, "{result}");
    assert_eq!(result["frame_id"], "world");
    // (d) puck states
    assert!(
        report["target_puck_messages"].as_u64().unwrap_or(0) >= 1,
        "{report}"
    );
    let after = &report["target_puck_after_strike"];
    let xyz = after["xyz"]
        .as_array()
        .expect("a target puck state after the strike");
    assert_eq!(xyz.len(), 3);
    let xy = [xyz[0].as_f64().unwrap(), xyz[1].as_f64().unwrap()];
    assert_eq!(
        [xy[0], xy[1]],
        [
            result["target_final"][0].as_f64().unwrap(),
            result["target_final"][1].as_f64().unwrap()
        ],
        "the state after the strike is where the result says the target puck rests"
    );
    assert_eq!(after["frame_id"], "world");
    assert!(nodes.dead().is_empty(), "{:?}", nodes.dead());
}

/// (d) on its own, with the puck tracker: the tracker's PointStamped output reaches Cyclone
/// when the simulator renders depth frames (the depth path of the node set).
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn d_puck_tracker_states_reach_cyclone() {
    ros_common::assert_loopback_only_network();
    let domain = 74;
    let dir = log_dir("tracker");
    let trajectory = demonstration_json(&dir);
    let mut nodes = NodeSet::new(dir);
    nodes.start("simulator", domain, &["-p", "publish_depth:=true"]);
    nodes.start("puck_tracker", domain, &[]);
    let (ok, report) = peer(
        domain,
        &[
            "command",
            "--trajectory",
            trajectory.to_str().expect("utf-8"),
            "--simulator",
            "puck_tracker",
            "--allow-invalid",
            "--timeout",
            "20",
        ],
    );
    // The tracker publishes no strike result: the peer reports none, but its puck states.
    let _ = ok;
    assert!(
        report["target_puck_messages"].as_u64().unwrap_or(0) >= 1,
        "no /puck_tracker/target_puck from the depth frames: {report}"
    );
    assert!(nodes.dead().is_empty(), "{:?}", nodes.dead());
}

/// (e) Hostile inputs on every subscribed topic of the running set (NaN/inf/huge values, wrong
/// lengths, unknown joints, bad durations, non-increasing times, safety-stop toggles, reset
/// requests off the table, undecodable bytes): every node is still running afterwards, no
/// JointTrajectory the nodes published breaks a URDF limit, the executor and the learner
/// still answer, and the episode manager still completes valid episodes.
#[test]
#[ignore = "needs a DDS network namespace and scripts/python-env.sh"]
fn e_hostile_inputs_neither_kill_a_node_nor_break_a_limit() {
    ros_common::assert_loopback_only_network();
    let domain = 75;
    let mut nodes = NodeSet::new(log_dir("hostile"));
    nodes.start_all(domain, 1_000_000);
    std::thread::sleep(Duration::from_secs(2));
    let (ok, report) = peer(domain, &["hostile", "--timeout", "60", "--require-probes"]);
    std::thread::sleep(Duration::from_secs(1));
    let dead = nodes.dead();
    assert!(
        dead.is_empty(),
        "nodes died under hostile input:\n{}",
        dead.join("\n\n")
    );
    assert_eq!(
        report["violating_trajectories"], 0,
        "trajectories beyond the limits: {}",
        report["violations"]
    );
    assert!(report["trajectories"].as_u64().unwrap_or(0) > 0, "{report}");
    // The executor's probe names episode 880000, far ahead of the run: the executor refuses it
    // as not of this run (like the learner's, below); its liveness shows in the valid episodes
    // after the barrage.
    assert!(
        report["probe"]["executor"].is_null(),
        "the executor answered an implausible episode: {}",
        report["probe"]["executor"]
    );
    // The learner's probe asks for episode 990000, far ahead of the run: the learner refuses
    // such a request as not of this run (a forged one would otherwise stall it). That it still
    // answers is shown by the valid episodes after the barrage, checked below.
    assert!(
        report["probe"]["learner"].is_null(),
        "the learner answered an implausible episode: {}",
        report["probe"]["learner"]
    );
    assert_eq!(report["reset_replies"]["non_finite_positions"], 0);
    assert!(
        report["episode_results"]["valid_after_barrage"]
            .as_u64()
            .unwrap_or(0)
            > 0,
        "no valid episode after the barrage: {}",
        report["episode_results"]
    );
    assert!(ok, "hostile peer: {report}");
}
