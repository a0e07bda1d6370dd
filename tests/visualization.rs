//! What RViz and Foxglove show, from a bag of `hockey train --record` (the state publisher and
//! the game markers run in the node set), read back by `tests/read_visualization_bag.py` with
//! mcap and rosbags:
//!
//! - `/robot_description` is the URDF in `urdf/` (verbatim, and it loads as the robot model);
//! - `/tf_static` holds the fixed joints, the camera's optical frame and `base_link`;
//! - the stick's pose in `world`, composed in Python from `/tf_static` and the `/tf` message of a
//!   joint state's stamp, equals `robot_model`'s forward kinematics of that joint state to 1 mm
//!   (measured: about 1e-15 m, the rounding of the composition);
//! - `/game_markers/markers`: the zone discs have the radii of the world's zones
//!   (`params/simulator.yaml`), and for every episode of `episodes.csv` the target's path
//!   starts at the episode's start and the simulator's puck ends at its final position; the
//!   score text is the episode's reward.
//!
//! It opens DDS participants, so it is `#[ignore]`d: `scripts/test.sh` runs it in a
//! loopback-only network namespace (the project's network rule).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use robot_model::kinematics::{DEFAULT_STICK_LINK, JOINT_COUNT, RobotModel};
use serde_json::Value;

mod common;
use common::{python, root, ros2_user_env};

fn tempdir(name: &str) -> PathBuf {
    common::tempdir("visualization", name)
}

/// Runs `hockey train` over DDS in `domain`, recording a bag; returns (bag, run directory).
fn record(domain: u16, name: &str, episodes: u32) -> (PathBuf, PathBuf) {
    let dir = tempdir(name);
    let (bag, out) = (dir.join("bag"), dir.join("run"));
    let output = Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["train", "--episodes", &episodes.to_string(), "--seed", "3"])
        .arg("--out")
        .arg(&out)
        .arg("--record")
        .arg(&bag)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "hockey train failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (bag, out)
}

/// What `tests/read_visualization_bag.py` read from `bag`.
fn read_bag(bag: &Path) -> Value {
    let output = Command::new(python())
        .arg(root().join("tests/read_visualization_bag.py"))
        .arg(bag)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

/// episodes.csv as maps from column to value.
fn episodes(run: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|line| {
            header
                .iter()
                .zip(line.split(','))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn number(row: &BTreeMap<String, String>, column: &str) -> f64 {
    row[column].parse().unwrap()
}

fn floats(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("not an array: {value}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// The marker (ns, id) of one recorded MarkerArray.
fn marker<'a>(array: &'a Value, ns: &str, id: i64) -> Option<&'a Value> {
    array["markers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["ns"] == ns && m["id"] == id)
}

/// `/robot_description` is the URDF of `urdf/`, verbatim, and loads as the robot model.
fn check_description(summary: &Value) -> RobotModel {
    let urdf = std::fs::read_to_string(root().join("urdf/lwr4plus_hockey.urdf")).unwrap();
    let description = summary["robot_description"]
        .as_str()
        .unwrap_or_else(|| panic!("no robot description: {}", summary["robot_description"]));
    assert_eq!(description, urdf);
    RobotModel::from_urdf_str(description, DEFAULT_STICK_LINK).unwrap()
}

/// The edges of `/tf_static`: the fixed joints, the camera, base_link.
fn expected_static_edges() -> Vec<(String, String)> {
    [
        ("lwr_link_7", "hockey_stick"),
        ("pedestal", "lwr_base_link"),
        ("world", "base_link"),
        ("world", "floor"),
        ("world", "kinect_camera_optical"),
        ("world", "pedestal"),
    ]
    .iter()
    .map(|(p, c)| (p.to_string(), c.to_string()))
    .collect()
}

fn check_static(summary: &Value) {
    let mut edges: Vec<(String, String)> = summary["tf_static"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let name = |key: &str| t[key].as_str().unwrap().to_owned();
            (name("parent"), name("child"))
        })
        .collect();
    edges.sort();
    edges.dedup();
    assert_eq!(edges, expected_static_edges());
}

/// The stick in world from `/tf` and `/tf_static` against robot_model's forward kinematics of
/// the same joint states: the largest position (m) and angle (rad) errors.
fn check_stick(summary: &Value, model: &RobotModel, at_least: usize) -> (f64, f64) {
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    let samples = summary["stick"].as_array().unwrap();
    assert!(
        samples.len() >= at_least,
        "{} joint states with their /tf ({} joint states)",
        samples.len(),
        summary["joint_states"]
    );
    let (mut worst_position, mut worst_angle) = (0.0_f64, 0.0_f64);
    for sample in samples {
        let given: Vec<String> = serde_json::from_value(sample["names"].clone()).unwrap();
        let values = floats(&sample["positions"]);
        let mut positions = [0.0; JOINT_COUNT];
        for (i, name) in names.iter().enumerate() {
            let at = given.iter().position(|g| g == name).expect("every joint");
            positions[i] = values[at];
        }
        let expected = model.stick_pose(&positions);
        let t = floats(&sample["t"]);
        let q = floats(&sample["q"]);
        let position_error = (Vector3::new(t[0], t[1], t[2]) - expected.translation.vector).norm();
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
        worst_position = worst_position.max(position_error);
        worst_angle = worst_angle.max(rotation.angle_to(&expected.rotation));
    }
    eprintln!(
        "stick in world, /tf vs robot_model, {} joint states: largest error {worst_position:.3e} m, \
         {worst_angle:.3e} rad",
        samples.len()
    );
    assert!(worst_position < 1e-3, "{worst_position} m");
    assert!(worst_angle < 1e-3, "{worst_angle} rad");
    (worst_position, worst_angle)
}

fn world() -> simulator::SimulatorConfig {
    simulator::SimulatorConfig::from_ros_yaml(simulator::assets::SIMULATOR_PARAMS).unwrap()
}

/// Every array has the zones of the world's configuration; returns the arrays.
fn check_zones(summary: &Value) -> &Vec<Value> {
    let world = world();
    let arrays = summary["markers"].as_array().unwrap();
    assert!(!arrays.is_empty(), "no MarkerArray");
    for array in arrays {
        for (id, edge) in world.reward.edges_m.iter().enumerate() {
            let disc = marker(array, "zones", id as i64).expect("every array has the zones");
            let scale = floats(&disc["scale"]);
            assert!((scale[0] / 2.0 - edge).abs() < 1e-12, "zone {id}: {disc}");
            let centre = floats(&disc["position"]);
            assert_eq!(centre[..2], world.reward.base_xy_m);
        }
    }
    arrays
}

/// One episode as the run's files have it.
struct Episode {
    episode: String,
    /// The score line of the markers' text.
    line: String,
    start: [f64; 2],
    end: [f64; 2],
    /// The result's stamp (ns), when known: the array published on the result has it.
    stamp: Option<i64>,
}

/// Whether `array`'s text shows `episode`'s result while the episode is still the current one
/// (first line: the episode, then its score).
fn shows_result(array: &Value, episode: &Episode) -> bool {
    let name = &episode.episode;
    marker(array, "status", 0).is_some_and(|m| {
        let text = m["text"].as_str().unwrap();
        text.lines().next().is_some_and(|l| {
            l == format!("episode {name}") || l.starts_with(&format!("episode {name},"))
        }) && text.lines().nth(1) == Some(episode.line.as_str())
            && episode
                .stamp
                .is_none_or(|stamp| m["stamp"].as_i64() == Some(stamp))
    })
}

/// The first array whose text shows `episode`'s result: its path runs from the episode's start
/// to its end (within `tolerance`, m), its simulator's target puck rests at the end, its size
/// is the world's puck.
fn check_episode(arrays: &[Value], episode: &Episode, tolerance: f64) {
    let world = world();
    let name = &episode.episode;
    let result = arrays.iter().find(|a| shows_result(a, episode));
    let result = result.unwrap_or_else(|| panic!("no markers show `{}`", episode.line));
    let near = |p: &[f64], q: [f64; 2]| {
        (p[0] - q[0]).abs() <= tolerance && (p[1] - q[1]).abs() <= tolerance
    };
    // A path of one point (the target never moved) is not drawn.
    let (first, last) = match marker(result, "target_path", 0) {
        Some(path) => {
            let points = path["points"].as_array().unwrap();
            (floats(&points[0]), floats(&points[points.len() - 1]))
        }
        None => (episode.start.to_vec(), episode.start.to_vec()),
    };
    assert!(
        near(&first, episode.start),
        "episode {name}: path starts at {first:?}, the run at {:?}",
        episode.start
    );
    assert!(
        near(&last, episode.end),
        "episode {name}: path ends at {last:?}, the run at {:?}",
        episode.end
    );
    let puck = marker(result, "pucks_truth", 0).expect("the simulator's target puck");
    let position = floats(&puck["position"]);
    assert!(
        near(&position, episode.end),
        "episode {name}: the puck marker at {position:?}, the run's at {:?}",
        episode.end
    );
    let size = floats(&puck["scale"]);
    assert_eq!(
        (size[0], size[2]),
        (2.0 * world.puck.radius_m, world.puck.height_m)
    );
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn a_recorded_bag_replays_the_robot_and_the_game_in_3d() {
    ros_common::assert_loopback_only_network();
    let (bag, run) = record(91, "bag", 6);
    let summary = read_bag(&bag);

    // Both readers see the four topics, with the ROS types as schemas.
    let mcap = &summary["mcap"];
    for (topic, schema) in [
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/tf_static", "tf2_msgs/msg/TFMessage"),
        ("/robot_description", "std_msgs/msg/String"),
        (
            "/game_markers/markers",
            "visualization_msgs/msg/MarkerArray",
        ),
    ] {
        assert_eq!(mcap["schemas"][topic], schema, "{topic}");
        assert!(
            mcap["counts"][topic].as_u64().unwrap() >= 1,
            "{topic}: {mcap}"
        );
    }
    let model = check_description(&summary);
    assert_eq!(
        mcap["decoded"]["/robot_description"],
        summary["robot_description"]
    );
    check_static(&summary);
    let mcap_edges: Vec<(String, String)> = mcap["decoded"]["/tf_static"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e[0].as_str().unwrap().into(), e[1].as_str().unwrap().into()))
        .collect();
    assert_eq!(mcap_edges, expected_static_edges());
    check_stick(&summary, &model, 50);
    let arrays = check_zones(&summary);
    // Every episode of episodes.csv (positions rounded to 4 decimals there).
    let rows = episodes(&run);
    assert_eq!(rows.len(), 6);
    for row in &rows {
        let episode = Episode {
            episode: row["episode"].clone(),
            line: format!(
                "episode {}: reward {:.2} (zone {})",
                row["episode"],
                number(row, "reward"),
                row["zone_reward"]
            ),
            start: [number(row, "target_start_x"), number(row, "target_start_y")],
            end: [number(row, "target_final_x"), number(row, "target_final_y")],
            stamp: None,
        };
        check_episode(arrays, &episode, 5.1e-5);
    }
}

/// The JSON lines of a file (a torn last line skipped).
fn json_lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// A running `hockey train`, killed when dropped (its nodes end with it).
struct Training(std::process::Child);

impl Drop for Training {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// With Jazzy's rclpy, tf2_msgs and visualization_msgs (scripts/ros2-env.sh): `/tf` and
/// `/tf_static` during a run over DDS give the stick where robot_model puts it, a late joiner
/// gets `/robot_description` (transient local), and the MarkerArray decodes with the zones of
/// the world and the pucks of the run's journal of results (exact: the same doubles).
#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn rclpy_reads_the_robot_and_the_game_during_a_run() {
    ros_common::assert_loopback_only_network();
    let dir = tempdir("live");
    let (programs, env) = ros2_user_env(&["python3"]);
    let python = &programs[0];
    let out = dir.join("run");
    let log = std::fs::File::create(dir.join("train.log")).unwrap();
    let domain = "92";
    let _training = Training(
        Command::new(env!("CARGO_BIN_EXE_hockey"))
            .args(["train", "--episodes", "100000", "--seed", "5", "--out"])
            .arg(&out)
            .env("ROS_DOMAIN_ID", domain)
            .stdin(std::process::Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap(),
    );
    let journal = out.join("state/episode_results.jsonl");
    let started = std::time::Instant::now();
    while json_lines(&journal).len() < 2 {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(120),
            "no two episodes in 120 s: {}",
            dir.join("train.log").display()
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let peer = Command::new(python)
        .env_clear()
        .envs(env)
        .env("ROS_DOMAIN_ID", domain)
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .env("PYTHONUNBUFFERED", "1")
        .arg(root().join("tests/visualization_peer.py"))
        .arg("90")
        .output()
        .unwrap();
    assert!(
        peer.status.success(),
        "{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    // Kept beside the run for a failure's diagnosis.
    std::fs::write(dir.join("peer.json"), &peer.stdout).unwrap();
    let summary: Value = serde_json::from_slice(&peer.stdout).unwrap();
    eprintln!(
        "rclpy: {} joint states, {} with their /tf; /robot_description {} s after subscribing",
        summary["joint_states"], summary["joint_states_with_tf"], summary["description_after_s"]
    );
    let model = check_description(&summary);
    check_static(&summary);
    check_stick(&summary, &model, 50);
    let arrays = check_zones(&summary);
    let results = json_lines(&journal);
    let mut checked = 0;
    for result in results.iter().filter(|r| r["valid"] == true) {
        let point = |key: &str| {
            [
                result[key]["x"].as_f64().unwrap(),
                result[key]["y"].as_f64().unwrap(),
            ]
        };
        let episode = Episode {
            episode: result["episode"].to_string(),
            line: format!(
                "episode {}: reward {:.2} (zone {})",
                result["episode"],
                result["reward"].as_f64().unwrap(),
                result["zone_reward"].as_f64().unwrap()
            ),
            start: point("target_initial"),
            end: point("target_final"),
            stamp: Some(
                result["header"]["stamp"]["sec"].as_i64().unwrap() * 1_000_000_000
                    + result["header"]["stamp"]["nanosec"].as_i64().unwrap(),
            ),
        };
        if arrays.iter().any(|a| shows_result(a, &episode)) {
            check_episode(arrays, &episode, 1e-9);
            checked += 1;
        }
    }
    assert!(checked >= 5, "{checked} episodes' markers checked");
}
