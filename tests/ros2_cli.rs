//! The node set under the real ROS 2 stack: the `ros2` command line, rclpy on rmw_fastrtps_cpp
//! (Fast DDS, Jazzy's default RMW), `ros2 launch` and hockey_msgs built with colcon, all from
//! `scripts/ros2-env.sh`. `HOCKEY_ROS2` picks the environment: `jazzy` (the default: ROS 2 Jazzy
//! Jalisco's own wheels, rclpy 7.1.6 on Fast DDS 2.14.5, ros2cli 0.32.2, launch 3.4.3,
//! launch_ros 0.26.6), `kilted` (the 2025 wheels, rclpy 9.1.2 on Fast DDS 3.2.3, ros2cli
//! 0.36.1, launch 3.7.1, launch_ros 0.28.0) or `installed` (a sourced ROS 2 installation);
//! `scripts/test.sh` runs the suite on Jazzy and on Kilted, or on the installation where there
//! is one.
//!
//! - (a) beside `hockey train`: every command of docs/ros2.md's "Running beside ROS 2 Jazzy
//!   tools": node list/info, topic list/echo/hz/info, param list/get/set/describe/dump (every
//!   parameter of every node from a new client), service list/call, interface show and the echo
//!   of every hockey_msgs type, compared with the run's own files;
//! - (b) foreign parts: a stand-in for joint_trajectory_controller (`tests/ros2/peer.py arm`)
//!   replaces the simulator's arm, and e-stop publishers with default QoS (rclpy and
//!   `ros2 topic pub`) stop the executor, also across its restart;
//! - (c) `ros2 launch scripts/hockey_sim.launch.xml`: the screen of a healthy run stays quiet;
//! - (d) the README's build command builds every executable the launch file starts.
//!
//! (a)-(c) open DDS participants, so they are `#[ignore]`d and refuse to run outside a
//! loopback-only network namespace; `scripts/test.sh` runs them there. Logs:
//! `target/interop/ros2-<environment>-<test>/`.

use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{NODES, NodeSet, log_dir, root, ros2_env_name, ros2_user_env};
use yaml::Yaml;

/// The README's build command for the node executables.
const BUILD_COMMAND: &str = "cargo build --release --workspace --bins";

/// What a command printed, and how it ended (`None`: stopped at its time limit).
struct Ran {
    status: Option<ExitStatus>,
    stdout: String,
    stderr: String,
    what: String,
}

impl Ran {
    /// Panics with the output unless the command exited 0.
    fn ok(self) -> Self {
        assert!(
            self.status.is_some_and(|s| s.success()),
            "{} ended {:?}\nstdout:\n{}\nstderr:\n{}",
            self.what,
            self.status,
            self.stdout,
            self.stderr
        );
        self
    }

    /// The last JSON line of stdout.
    fn json(&self) -> Value {
        let line = self.stdout.lines().rev().find(|l| l.starts_with('{'));
        let line = line.unwrap_or_else(|| {
            panic!(
                "{} printed no JSON\nstdout:\n{}\nstderr:\n{}",
                self.what, self.stdout, self.stderr
            )
        });
        serde_json::from_str(line).unwrap_or_else(|e| panic!("{}: {e}: {line}", self.what))
    }
}

/// Runs `command` for at most `limit`, then SIGINT (and SIGKILL 5 s later).
fn run(command: Command, limit: Duration) -> Ran {
    run_until(command, limit, |_| false)
}

/// [`run`], interrupted as soon as `enough` holds for what it printed so far (stdout and stderr).
fn run_until(mut command: Command, limit: Duration, enough: impl Fn(&str) -> bool) -> Ran {
    use std::sync::{Arc, Mutex};
    let what = format!("{command:?}");
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let printed = Arc::new(Mutex::new(String::new()));
    let collect = |stream: Option<Box<dyn std::io::Read + Send>>| {
        let printed = Arc::clone(&printed);
        std::thread::spawn(move || {
            let mut text = String::new();
            let mut chunk = [0u8; 4096];
            if let Some(mut stream) = stream {
                while let Ok(n) = stream.read(&mut chunk) {
                    if n == 0 {
                        break;
                    }
                    let part = String::from_utf8_lossy(&chunk[..n]);
                    text.push_str(&part);
                    if let Ok(mut all) = printed.lock() {
                        all.push_str(&part);
                    }
                }
            }
            text
        })
    };
    let readers = [
        collect(
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ),
        collect(
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ),
    ];
    let deadline = Instant::now() + limit;
    let mut status = None;
    while Instant::now() < deadline {
        if let Ok(Some(ended)) = child.try_wait() {
            status = Some(ended);
            break;
        }
        if printed.lock().is_ok_and(|all| enough(&all)) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    if status.is_none() {
        stop_child(&mut child);
    }
    // Reaped already (try_wait or stop_child): this returns the kept status.
    let _ = child.wait();
    let [stdout, stderr] = readers.map(|r| r.join().unwrap_or_default());
    Ran {
        status,
        stdout,
        stderr,
        what,
    }
}

fn interrupt(child: &Child) {
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
}

/// Interrupts the child (SIGINT, as Ctrl-C), and kills it if it is still there 5 s later.
fn stop_child(child: &mut Child) {
    interrupt(child);
    let grace = Instant::now() + Duration::from_secs(5);
    while Instant::now() < grace {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// A child process that is interrupted (and killed if need be) when dropped, also when a test
/// fails.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        stop_child(&mut self.0);
    }
}

/// The ROS 2 user environment of `scripts/ros2-env.sh` (`ros2_env_name`), in one DDS domain,
/// with a ROS home of its own (logs, the executor's safety stop latch).
struct Ros2 {
    env: Vec<(String, String)>,
    /// `ros2` and `python3` of that environment.
    ros2: PathBuf,
    python: PathBuf,
    domain: u16,
    ros_home: PathBuf,
}

impl Ros2 {
    fn new(domain: u16, dir: &Path) -> Self {
        // What a user's shell has after sourcing the environment, and the `ros2` and
        // `python3` it finds.
        let (programs, mut env) = ros2_user_env(&["ros2", "python3"]);
        let [ros2, python] = <[PathBuf; 2]>::try_from(programs).expect("two programs");
        env.push(("PYTHONUNBUFFERED".into(), "1".into()));
        env.push(("RMW_IMPLEMENTATION".into(), "rmw_fastrtps_cpp".into()));
        let ros_home = dir.join("ros_home");
        std::fs::create_dir_all(&ros_home).expect("ROS_HOME");
        Self {
            env,
            ros2,
            python,
            domain,
            ros_home,
        }
    }

    fn command(&self, program: &Path) -> Command {
        let mut command = Command::new(program);
        command
            .env_clear()
            .envs(self.env.iter().map(|(k, v)| (k, v)))
            .env("ROS_DOMAIN_ID", self.domain.to_string())
            .env("ROS_HOME", &self.ros_home)
            .current_dir(root());
        command
    }

    /// `ros2 ARGS...`, stopped after `limit`.
    fn ros2(&self, args: &[&str], limit: Duration) -> Ran {
        let mut command = self.command(&self.ros2);
        command.args(args);
        run(command, limit)
    }

    /// `ros2 ARGS...` that must succeed within 30 s. A `--no-daemon` command discovers the graph
    /// for a moment only: on a busy machine it may not have found the node or its parameter
    /// services yet ("Node not found", "Unable to find node", "Wait for service timed out", or a
    /// `param` command that prints nothing). A user at the shell asks again; so does this, up to
    /// three times, saying so on stderr.
    fn ros2_ok(&self, args: &[&str]) -> String {
        const UNDISCOVERED: [&str; 3] = [
            "Node not found",
            "Unable to find node",
            "Wait for service timed out",
        ];
        let mut attempts = 0;
        loop {
            attempts += 1;
            let ran = self.ros2(args, Duration::from_secs(30));
            let undiscovered = UNDISCOVERED.iter().any(|m| ran.stderr.contains(m))
                || (args.first() == Some(&"param") && ran.stdout.trim().is_empty());
            if !undiscovered || attempts == 3 {
                return ran.ok().stdout;
            }
            eprintln!(
                "`ros2 {}`: the graph not discovered yet ({}), asking again",
                args.join(" "),
                ran.stderr.trim()
            );
        }
    }

    /// `tests/ros2/peer.py ARGS...` as a command.
    fn peer_command(&self, args: &[&str]) -> Command {
        let mut command = self.command(&self.python);
        command.arg(root().join("tests/ros2/peer.py")).args(args);
        command
    }

    fn peer(&self, args: &[&str], limit: Duration) -> Ran {
        run(self.peer_command(args), limit)
    }
}

/// A DDS test's start: refuses to run unless only loopback is there (the network rule), empties
/// its log directory and makes its ROS 2 environment in `domain`.
fn setup(name: &str, domain: u16) -> (PathBuf, Ros2) {
    ros_common::assert_loopback_only_network();
    let dir = log_dir(&format!("ros2-{}-{name}", ros2_env_name()));
    for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        let path = entry.path();
        let _ = std::fs::remove_dir_all(&path).or_else(|_| std::fs::remove_file(&path));
    }
    let ros2 = Ros2::new(domain, &dir);
    (dir, ros2)
}

/// `ros2 topic list -t` as topic -> types.
fn topic_types(listing: &str) -> BTreeMap<String, Vec<String>> {
    listing
        .lines()
        .filter_map(|line| {
            let (topic, types) = line.trim().split_once(' ')?;
            let types = types.trim().trim_start_matches('[').trim_end_matches(']');
            Some((
                topic.to_owned(),
                types.split(',').map(|t| t.trim().to_owned()).collect(),
            ))
        })
        .collect()
}

/// `text` without the reports `ros2 topic echo` prints between messages when its reader
/// misses one (a best-effort stream such as `/clock` on a busy machine): "A message was
/// lost!!!", then tab-indented counts, the last one followed by the document separator.
fn without_lost_message_reports(text: &str) -> String {
    let mut kept = String::with_capacity(text.len());
    let mut in_report = false;
    for line in text.lines() {
        if line == "A message was lost!!!" {
            in_report = true;
        } else if in_report && line.starts_with("\ttotal count") {
            in_report = !line.ends_with("---");
        } else {
            in_report = false;
            kept.push_str(line);
            kept.push('\n');
        }
    }
    kept
}

/// The YAML documents of `ros2 topic echo` (separated by `---`); a part that is no YAML is
/// skipped.
fn yaml_documents(text: &str) -> Vec<Yaml> {
    without_lost_message_reports(text)
        .split("\n---")
        .filter(|d| !d.trim().is_empty() && d.trim() != "---")
        .filter_map(Yaml::parse)
        .collect()
}

/// The field names of `ros2 interface show TYPE` (top level, constants and comments skipped).
fn interface_fields(show: &str) -> Vec<String> {
    show.lines()
        .filter(|l| !l.starts_with([' ', '\t', '#']) && !l.trim().is_empty() && !l.contains('='))
        .filter_map(|l| l.split_whitespace().nth(1).map(str::to_owned))
        .collect()
}

/// Checks one hockey_msgs topic: `ros2 interface show` of its type, `ros2 topic echo --once`
/// decodes a message with exactly those fields; returns the message.
fn echo_hockey_type(ros2: &Ros2, topic: &str, ty: &str) -> Yaml {
    let show = ros2.ros2_ok(&["interface", "show", ty]);
    let fields = interface_fields(&show);
    assert!(!fields.is_empty(), "ros2 interface show {ty}:\n{show}");
    let echo = ros2
        .ros2(
            &["topic", "echo", "--once", "--no-daemon", topic, ty],
            Duration::from_secs(60),
        )
        .ok();
    let documents = yaml_documents(&echo.stdout);
    let message = documents
        .first()
        .unwrap_or_else(|| panic!("ros2 topic echo {topic}: no message:\n{}", echo.stdout))
        .clone();
    let keys: Vec<String> = message
        .entries()
        .map(|m| m.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    assert_eq!(
        keys, fields,
        "{topic}: echoed fields vs ros2 interface show {ty}"
    );
    message
}

/// Compares an echoed message with the run's record of it, field by field.
fn assert_same_fields(echoed: &Yaml, recorded: &Value, what: &str) {
    let recorded = Yaml::from_json(recorded);
    let echoed_map = echoed.entries().expect("mapping");
    for (name, value) in echoed_map {
        let want = recorded
            .get(name)
            .unwrap_or_else(|| panic!("{what}: field {name} not in the run's file"));
        assert!(
            value.same(want),
            "{what}: field {name}: echoed {value:?}, the run's file {want:?}"
        );
    }
}

/// The top-level `ros__parameters` of node `fqn` in what `ros2 param dump` printed, in order
/// (groups of dotted names are nested maps there).
fn dumped_parameters(dump: &str, fqn: &str) -> Vec<(String, Yaml)> {
    let dumped = Yaml::parse(dump).unwrap_or_else(|| panic!("dump YAML:\n{dump}"));
    dumped[fqn]["ros__parameters"]
        .entries()
        .unwrap_or_else(|| panic!("ros2 param dump {fqn}: no ros__parameters map:\n{dump}"))
        .to_vec()
}

/// A value other than `value` for `ros2 param set`, of the same type; `None` for a group or a
/// list.
fn another_value(value: &Yaml) -> Option<String> {
    Some(match value {
        Yaml::Bool(b) => (!b).to_string(),
        Yaml::Int(n) => n.checked_add(1)?.to_string(),
        Yaml::Float(x) => format!("{:?}", x + 1.0),
        Yaml::Str(text) => format!("{text}x"),
        _ => return None,
    })
}

/// The rows of docs/nodes.md's QoS table: topic, type, then the four verdicts (default reader,
/// sensor-data reader, default writer, sensor-data writer).
fn qos_table() -> Vec<Vec<String>> {
    let docs = std::fs::read_to_string(root().join("docs/nodes.md")).expect("docs/nodes.md");
    let section = docs
        .split("## QoS, and who can talk to whom")
        .nth(1)
        .expect("the QoS section of docs/nodes.md");
    let rows: Vec<Vec<String>> = section
        .lines()
        .take_while(|l| !l.starts_with("| service"))
        .filter(|l| l.starts_with("| `/"))
        .map(|l| {
            let cells: Vec<String> = l
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().trim_matches('`').to_owned())
                .collect();
            [&cells[..2], &cells[4..]].concat()
        })
        .collect();
    assert!(
        rows.len() >= 10 && rows.iter().all(|r| r.len() == 6),
        "{rows:?}"
    );
    rows
}

/// `hockey train` over DDS for long enough, as a user runs it (docs/ros2.md).
fn hockey_train(ros2: &Ros2, out: &Path) -> Running {
    let log = std::fs::File::create(out.join("train.log")).expect("log");
    Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["train", "--episodes", "100000", "--out"])
        .arg(out)
        .env("ROS_DOMAIN_ID", ros2.domain.to_string())
        .env("ROS_HOME", &ros2.ros_home)
        .stdin(Stdio::null())
        .stdout(log.try_clone().expect("log"))
        .stderr(log)
        .spawn()
        .map(Running)
        .expect("hockey train")
}

/// The JSON lines of a file.
fn json_lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// The last lines of every log in `dir`, one block per file.
fn log_tails(dir: &Path) -> String {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| {
            format!(
                "== {}\n{}",
                path.display(),
                hockey::node_set::log_tail(path)
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Waits until `ready` holds, up to `limit`.
fn wait_until(limit: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let deadline = Instant::now() + limit;
    while !ready() {
        assert!(Instant::now() < deadline, "{what}: not within {limit:?}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// A node, the topics it subscribes and publishes, and the services it serves.
type NodeGraph = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
    &'static [&'static str],
);

const HOCKEY_TOPICS: [(&str, &str); 6] = [
    (
        "/learner/primitive_parameters",
        "hockey_msgs/msg/PrimitiveParameters",
    ),
    (
        "/episode_manager/decision_request",
        "hockey_msgs/msg/DecisionRequest",
    ),
    (
        "/episode_manager/episode_result",
        "hockey_msgs/msg/EpisodeResult",
    ),
    ("/learner/status", "hockey_msgs/msg/LearnerStatus"),
    ("/dmp_executor/status", "hockey_msgs/msg/ExecutorStatus"),
    ("/simulator/strike_result", "hockey_msgs/msg/StrikeResult"),
];

const STANDARD_TOPICS: [(&str, &str); 5] = [
    ("/clock", "rosgraph_msgs/msg/Clock"),
    ("/joint_states", "sensor_msgs/msg/JointState"),
    (
        "/joint_trajectory_controller/joint_trajectory",
        "trajectory_msgs/msg/JointTrajectory",
    ),
    ("/simulator/target_puck", "geometry_msgs/msg/PointStamped"),
    ("/dmp_executor/safety_stop", "std_msgs/msg/Bool"),
];

#[test]
#[ignore = "opens DDS participants: run only in a loopback-only netns (scripts/test.sh)"]
fn a_the_command_line_beside_hockey_train() {
    let (dir, ros2) = setup("cli", 71);
    let out = dir.join("run");
    std::fs::create_dir_all(&out).expect("run dir");
    let _train = hockey_train(&ros2, &out);
    let results = out.join("state/episode_results.jsonl");
    let started = Instant::now();
    while json_lines(&results).len() < 2 {
        // The next run empties this directory: a stalled set says here what each node did.
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "two episodes: not within 120 s; the node logs end:\n{}",
            log_tails(&out.join("logs"))
        );
        std::thread::sleep(Duration::from_millis(200));
    }

    // ros2 node list / node info
    let listed = ros2.ros2_ok(&["node", "list", "--no-daemon"]);
    for node in NODES {
        assert!(
            listed.lines().any(|l| l.trim() == format!("/{node}")),
            "ros2 node list lacks /{node}:\n{listed}"
        );
    }
    let expectations: [NodeGraph; 5] = [
        (
            "simulator",
            &["/joint_trajectory_controller/joint_trajectory"],
            &["/clock", "/joint_states", "/simulator/strike_result"],
            &["/simulator/reset_puck"],
        ),
        (
            "dmp_executor",
            &[
                "/learner/primitive_parameters",
                "/joint_states",
                "/dmp_executor/safety_stop",
            ],
            &[
                "/joint_trajectory_controller/joint_trajectory",
                "/dmp_executor/status",
            ],
            &[],
        ),
        (
            "learner",
            &[
                "/episode_manager/decision_request",
                "/episode_manager/episode_result",
            ],
            &["/learner/primitive_parameters", "/learner/status"],
            &[],
        ),
        ("puck_tracker", &[], &["/puck_tracker/status"], &[]),
        (
            "episode_manager",
            &["/simulator/strike_result", "/learner/primitive_parameters"],
            &[
                "/episode_manager/decision_request",
                "/episode_manager/episode_result",
            ],
            &[],
        ),
    ];
    for (node, subscribes, publishes, serves) in expectations {
        let info = ros2.ros2_ok(&["node", "info", "--no-daemon", &format!("/{node}")]);
        let section = |title: &str| -> String {
            let start = info
                .find(title)
                .unwrap_or_else(|| panic!("{title} in\n{info}"));
            info[start + title.len()..]
                .lines()
                .skip(1)
                .take_while(|l| l.starts_with("    "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        for (title, wanted) in [
            ("Subscribers:", subscribes),
            ("Publishers:", publishes),
            ("Service Servers:", serves),
        ] {
            let text = section(title);
            for topic in wanted {
                assert!(
                    text.lines()
                        .any(|l| l.trim().starts_with(&format!("{topic}:"))),
                    "ros2 node info /{node}: {title} lacks {topic}:\n{info}"
                );
            }
        }
        // Every node serves the parameter services.
        assert!(info.contains(&format!("/{node}/get_parameters")), "{info}");
    }

    // ros2 topic list -t: one type per topic, the standard ones where they fit.
    let types = topic_types(&ros2.ros2_ok(&["topic", "list", "-t", "--no-daemon"]));
    for (topic, ty) in STANDARD_TOPICS.iter().chain(&HOCKEY_TOPICS) {
        assert_eq!(
            types.get(*topic).map(Vec::as_slice),
            Some(&[ty.to_string()][..]),
            "ros2 topic list -t: {topic}"
        );
    }
    for (topic, listed) in &types {
        assert_eq!(listed.len(), 1, "{topic} carries several types: {listed:?}");
    }

    // ros2 topic echo --once of the standard types.
    for (topic, ty) in &STANDARD_TOPICS[..4] {
        let mut args = vec!["topic", "echo", "--once", "--no-daemon", topic, ty];
        if topic.contains("joint_trajectory") {
            args.push("--no-arr");
        }
        let echo = ros2.ros2(&args, Duration::from_secs(60)).ok();
        let docs = yaml_documents(&echo.stdout);
        assert!(
            !docs.is_empty(),
            "ros2 topic echo {topic}:\n{}",
            echo.stdout
        );
        if *topic == "/joint_states" {
            let names = docs[0]["name"].as_list().expect("name");
            assert_eq!(names.len(), 7, "{:?}", docs[0]);
        }
    }

    // ros2 topic hz /clock: a rate, no refusal. Jazzy's prints its first rate a second after
    // the first message, Kilted's at once; both are stopped when it is there.
    let mut hz = ros2.command(&ros2.ros2);
    hz.args(["topic", "hz", "/clock"]);
    let hz = run_until(hz, Duration::from_secs(30), |out| {
        out.contains("average rate:")
    });
    assert!(
        hz.stdout.contains("average rate:"),
        "ros2 topic hz /clock:\n{}\n{}",
        hz.stdout,
        hz.stderr
    );

    // ros2 topic info -v: the QoS of each endpoint and a valid type hash, the same for the
    // Rust endpoints as for rclpy's own type support.
    let info_of = |topic: &str| ros2.ros2_ok(&["topic", "info", "-v", "--no-daemon", topic]);
    let info = info_of("/joint_trajectory_controller/joint_trajectory");
    assert!(info.contains("Reliability: RELIABLE"), "{info}");
    assert!(info.contains("Durability: VOLATILE"), "{info}");
    let stop = info_of("/dmp_executor/safety_stop");
    assert!(stop.contains("Reliability: BEST_EFFORT"), "{stop}");
    assert!(stop.contains("Durability: VOLATILE"), "{stop}");
    let hash =
        <hockey_msgs::trajectory_msgs::JointTrajectory as hockey_msgs::RosMessage>::TYPE_HASH;
    assert!(!info.contains("INVALID"), "{info}");
    let shown: Vec<&str> = info
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Topic type hash:"))
        .map(str::trim)
        .collect();
    assert!(
        shown.len() >= 2 && shown.iter().all(|h| *h == hash),
        "{info}"
    );
    // Every topic: the nodes' endpoints announce the hash rclpy's type support has.
    let specs: Vec<String> = STANDARD_TOPICS
        .iter()
        .chain(&HOCKEY_TOPICS)
        .map(|(topic, ty)| format!("{topic}={ty}"))
        .collect();
    let mut args = vec!["hashes", "--topic"];
    args.extend(specs.iter().map(String::as_str));
    let hashes = ros2.peer(&args, Duration::from_secs(60)).ok().json();
    for (topic, _) in STANDARD_TOPICS.iter().chain(&HOCKEY_TOPICS) {
        let endpoints = hashes[*topic].as_array().expect("endpoints");
        let rclpy = endpoints
            .iter()
            .find(|e| e["node"] == "hash_prober")
            .unwrap_or_else(|| panic!("{topic}: no rclpy endpoint: {endpoints:?}"))["hash"]
            .clone();
        assert!(
            rclpy.as_str().is_some_and(|h| h.starts_with("RIHS01_")),
            "{topic}: {rclpy}"
        );
        for endpoint in endpoints {
            assert_eq!(
                endpoint["hash"], rclpy,
                "{topic}: {endpoint} vs rclpy's {rclpy}"
            );
        }
        assert!(
            endpoints.len() >= 2,
            "{topic}: only rclpy's endpoint: {endpoints:?}"
        );
    }

    // docs/nodes.md's QoS table, row by row, against rclpy's default and sensor-data endpoints.
    let rows = qos_table();
    let specs: Vec<String> = rows.iter().map(|r| format!("{}={}", r[0], r[1])).collect();
    let mut args = vec!["qos", "--topic"];
    args.extend(specs.iter().map(String::as_str));
    let measured = ros2.peer(&args, Duration::from_secs(60)).ok().json();
    for row in &rows {
        let seen = &measured[&row[0]];
        let columns = [
            "default_reader",
            "sensor_data_reader",
            "default_writer",
            "sensor_data_writer",
        ];
        let got: Vec<&str> = columns
            .iter()
            .map(|c| seen[c].as_str().unwrap_or("?"))
            .collect();
        assert_eq!(
            got,
            row[2..].to_vec(),
            "docs/nodes.md row {}: measured {seen}",
            row[0]
        );
    }

    // ros2 param list / get / describe / dump / set, every parameter from a new client.
    let mut parameters: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    let mut refused = 0;
    for node in NODES {
        let fqn = format!("/{node}");
        let listed = ros2.ros2_ok(&["param", "list", "--no-daemon", &fqn]);
        let names: Vec<String> = listed
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.ends_with(':'))
            .map(str::to_owned)
            .collect();
        assert!(names.iter().any(|n| n == "use_sim_time"), "{fqn}: {listed}");
        // The first request of a new `ros2` process, the case that went unanswered.
        let first = &names[0];
        let got = ros2.ros2(
            &["param", "get", "--no-daemon", &fqn, first],
            Duration::from_secs(15),
        );
        assert!(
            got.status.is_some_and(|s| s.success()) && got.stdout.contains("value is"),
            "ros2 param get {fqn} {first}: {:?}\n{}\n{}",
            got.status,
            got.stdout,
            got.stderr
        );
        let described = ros2.ros2_ok(&["param", "describe", "--no-daemon", &fqn, first]);
        assert!(
            described.contains(&format!("Parameter name: {first}")),
            "{described}"
        );
        let dump = ros2.ros2_ok(&["param", "dump", "--no-daemon", &fqn]);
        let dumped = dumped_parameters(&dump, &fqn);
        assert!(
            dumped.iter().any(|(k, _)| k == "use_sim_time"),
            "ros2 param dump {fqn}:\n{dump}"
        );
        // Another value for one of the node's own parameters: refused, with the reason.
        // (use_sim_time is ros2-client's: it accepts a new value for its own clock.)
        let refusal = dumped
            .iter()
            .filter(|(k, _)| k != "use_sim_time")
            .find_map(|(k, v)| Some((k.clone(), another_value(v)?)))
            .map(|(name, other)| {
                let set = ros2.ros2(
                    &["param", "set", "--no-daemon", &fqn, &name, &other],
                    Duration::from_secs(15),
                );
                let said = format!("{}{}", set.stdout, set.stderr);
                assert!(
                    said.contains("read at start-up only"),
                    "ros2 param set {fqn}: {said}"
                );
            });
        // (puck_tracker has no scalar parameter of its own in this setup.)
        refused += usize::from(refusal.is_some());
        parameters.insert(node, names);
    }
    assert!(
        refused >= 4,
        "ros2 param set checked on {refused} nodes only"
    );
    let nodes: Vec<String> = NODES.iter().map(|n| format!("/{n}")).collect();
    let mut args = vec!["params", "--node"];
    args.extend(nodes.iter().map(String::as_str));
    let report = ros2.peer(&args, Duration::from_secs(240)).ok().json();
    for (node, names) in &parameters {
        for name in names {
            let answer = &report[format!("/{node}")][name];
            assert_eq!(
                answer["answered"], true,
                "/{node} {name}: the first request of a new client went unanswered: {answer}"
            );
        }
    }

    // ros2 service list -t
    let services = ros2.ros2_ok(&["service", "list", "-t", "--no-daemon"]);
    assert!(
        services.contains("/simulator/reset_puck [hockey_msgs/srv/ResetPuck]"),
        "{services}"
    );
    assert!(
        services.contains("/learner/get_parameters [rcl_interfaces/srv/GetParameters]"),
        "{services}"
    );

    // hockey_msgs through the colcon-built package: every type decodes with its fields, and
    // what the run keeps in its files is what the topics carried.
    let mut echoed = BTreeMap::new();
    wait_until(
        Duration::from_secs(180),
        "the learner's first update",
        || {
            json_lines(&out.join("state/results.jsonl"))
                .iter()
                .any(|l| l.get("status").is_some())
        },
    );
    for (topic, ty) in HOCKEY_TOPICS {
        echoed.insert(topic, echo_hockey_type(&ros2, topic, ty));
    }
    let result = &echoed["/episode_manager/episode_result"];
    let episode = result["episode"].as_u64().expect("episode");
    let recorded = json_lines(&results)
        .into_iter()
        .find(|r| r["episode"] == episode)
        .unwrap_or_else(|| panic!("episode {episode} not in {}", results.display()));
    assert_same_fields(result, &recorded, "EpisodeResult vs episode_results.jsonl");
    let status = &echoed["/learner/status"];
    let iteration = status["iteration"].as_u64().expect("iteration");
    let recorded = json_lines(&out.join("state/results.jsonl"))
        .into_iter()
        .filter_map(|l| l.get("status").cloned())
        .find(|s| s["iteration"] == iteration)
        .expect("the status in results.jsonl");
    assert_same_fields(status, &recorded, "LearnerStatus vs results.jsonl");
    let show = ros2.ros2_ok(&["interface", "show", "hockey_msgs/srv/ResetPuck"]);
    assert!(show.contains("---"), "{show}");

    // ros2 service call, last: it moves the target puck under the running training.
    let call = ros2
        .ros2(
            &[
                "service",
                "call",
                "/simulator/reset_puck",
                "hockey_msgs/srv/ResetPuck",
                "{sample: true, seed: 3, episode: 0}",
            ],
            Duration::from_secs(30),
        )
        .ok();
    assert!(call.stdout.contains("success=True"), "{}", call.stdout);
}

/// The stand-in arm's table: per joint the executor's limits (what it promises to keep) and the
/// demonstration's start (the rest pose); and the demonstration's omega.
fn arm_table(dir: &Path) -> (PathBuf, Vec<String>, Vec<f64>, f64) {
    let (planner, joints) =
        dmp_executor::StrikePlanner::embedded(&Default::default()).expect("planner");
    let demonstration =
        robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION).expect("csv");
    let rest = demonstration.start_positions();
    let limits = planner.limits();
    let table: serde_json::Map<String, Value> = joints
        .iter()
        .enumerate()
        .map(|(i, joint)| {
            let limit = serde_json::json!({
                "lower": limits.lower[i],
                "upper": limits.upper[i],
                "velocity": limits.velocity[i],
                "acceleration": limits.acceleration[i],
                "rest": rest[i],
            });
            (joint.clone(), limit)
        })
        .collect();
    let path = dir.join("limits.json");
    std::fs::write(&path, Value::Object(table).to_string()).expect("limits");
    (
        path,
        joints,
        demonstration.omega().to_vec(),
        planner.duration(),
    )
}

#[test]
#[ignore = "opens DDS participants: run only in a loopback-only netns (scripts/test.sh)"]
fn b_a_foreign_arm_and_e_stop() {
    let (dir, ros2) = setup("foreign", 72);
    let (limits, joints, omega, duration) = arm_table(&dir);
    let latch = dir.join("dmp_executor.safety_stop");
    let executor_args = [
        "-p".to_owned(),
        format!("safety_stop_file:={}", latch.display()),
    ];
    let executor_args: Vec<&str> = executor_args.iter().map(String::as_str).collect();
    let mut nodes = NodeSet::new(dir.clone());
    nodes.start("dmp_executor", ros2.domain, &executor_args);
    let arm_log = dir.join("arm.jsonl");
    let _arm = ros2
        .peer_command(&["arm", "--limits", &limits.display().to_string()])
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&arm_log).expect("arm log"))
        .stderr(std::fs::File::create(dir.join("arm.stderr")).expect("arm log"))
        .spawn()
        .map(Running)
        .expect("the stand-in arm");
    let joints_json = serde_json::to_string(&joints).expect("joints");
    let omega_json = serde_json::to_string(&omega).expect("omega");
    let duration = duration.to_string();
    let command = |episode: u64| {
        let episode = episode.to_string();
        ros2.peer(
            &[
                "command",
                "--episode",
                &episode,
                "--omega",
                &omega_json,
                "--joints",
                &joints_json,
                "--duration",
                &duration,
                "--timeout",
                "20",
            ],
            Duration::from_secs(40),
        )
        .ok()
        .json()
    };
    let received = |after: f64| -> Vec<Value> {
        json_lines(&arm_log)
            .into_iter()
            .filter(|e| e["event"] == "received" && e["wall_time"].as_f64() > Some(after))
            .collect()
    };

    // The executor's trajectory reaches the stand-in within the limits and is followed. Until
    // the executor has the stand-in's /joint_states, it refuses ("no /joint_states"): retried.
    let mut tries = 0;
    let status = loop {
        tries += 1;
        let status = command(tries);
        if status["status"] != 2 || tries == 5 {
            break status;
        }
        std::thread::sleep(Duration::from_millis(500));
    };
    // Accepted, or clamped (slowed down into the executor's limits): sent either way.
    assert_ne!(status["status"], 2, "{status}");
    let episode = |k: u64| tries + k;
    wait_until(
        Duration::from_secs(20),
        "the stand-in finishes the strike",
        || {
            json_lines(&arm_log)
                .iter()
                .any(|e| e["event"] == "finished")
        },
    );
    let first = &received(0.0)[0];
    assert!(first["points"].as_u64() > Some(100), "{first}");
    for what in ["position", "velocity", "acceleration"] {
        let worst = first["worst"][what].as_f64().expect("worst");
        assert!(
            worst <= 1.0 + 1e-6,
            "{what} at {worst} of its limit: {first}"
        );
    }

    // An e-stop node with rclpy's default QoS, while a strike runs: the stand-in gets the stop
    // (an empty trajectory) at once, and commands are refused.
    let status = command(episode(1));
    assert_ne!(status["status"], 2, "{status}");
    let estop = ros2.peer(
        &["estop", "--data", "true", "--seconds", "0.5"],
        Duration::from_secs(30),
    );
    let published = estop.ok().json()["first_publish_wall_time"]
        .as_f64()
        .expect("publish time");
    wait_until(Duration::from_secs(5), "the stop trajectory", || {
        received(published).iter().any(|e| e["points"] == 0)
    });
    let stop = received(published)
        .into_iter()
        .find(|e| e["points"] == 0)
        .expect("stop");
    let delay = stop["wall_time"].as_f64().expect("time") - published;
    eprintln!(
        "the stop reached the stand-in {:.1} ms after the e-stop's first message",
        delay * 1e3
    );
    assert!(
        delay < 0.25,
        "the stop reached the arm {delay} s after the e-stop"
    );
    let status = command(episode(2));
    assert_eq!(status["status"], 2, "{status}");
    assert_eq!(status["reason"], "safety stop engaged");

    // The stop holds across a restart of the executor.
    drop(nodes);
    let mut nodes = NodeSet::new(dir.join("restarted"));
    std::fs::create_dir_all(dir.join("restarted")).expect("dir");
    nodes.start("dmp_executor", ros2.domain, &executor_args);
    let status = command(episode(3));
    assert_eq!(
        status["reason"], "safety stop engaged",
        "after the restart: {status}"
    );

    // The commands of docs/faults.md and docs/real-robot.md: `ros2 topic pub --once` (volatile, as every default writer) releases
    // and engages it.
    for (data, k, engaged) in [("false", 4, false), ("true", 5, true), ("false", 6, false)] {
        let pubbed = ros2.ros2(
            &[
                "topic",
                "pub",
                "--once",
                "/dmp_executor/safety_stop",
                "std_msgs/msg/Bool",
                &format!("{{data: {data}}}"),
            ],
            Duration::from_secs(20),
        );
        assert!(
            pubbed.status.is_some_and(|s| s.success()),
            "ros2 topic pub {data}: {:?}\n{}\n{}",
            pubbed.status,
            pubbed.stdout,
            pubbed.stderr
        );
        // Released: accepted, or clamped (the arm stopped mid-strike, not at the rest pose).
        let status = command(episode(k));
        assert_eq!(
            status["reason"] == "safety stop engaged",
            engaged,
            "after {{data: {data}}}: {status}"
        );
    }
    assert!(nodes.dead().is_empty(), "{:?}", nodes.dead());
}

#[test]
#[ignore = "opens DDS participants: run only in a loopback-only netns (scripts/test.sh)"]
fn c_ros2_launch_runs_the_set_quietly() {
    let (dir, ros2) = setup("launch", 73);
    let episodes = 30;
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_hockey"))
        .parent()
        .expect("bin dir")
        .to_owned();
    let mut command = ros2.command(&ros2.ros2);
    command.args([
        "launch",
        "scripts/hockey_sim.launch.xml",
        &format!("bin:={}", bin.display()),
        &format!("params:={}", root().join("params").display()),
        "seed:=0",
        &format!("episodes:={episodes}"),
    ]);
    let done = format!("done: {episodes} valid episodes");
    let launch = run_until(command, Duration::from_secs(240), |screen| {
        screen.contains(&done)
    });
    let screen = format!("{}{}", launch.stdout, launch.stderr);
    std::fs::write(dir.join("screen.txt"), &screen).expect("screen");
    assert!(screen.contains(&done), "the run did not finish:\n{screen}");
    // Our interrupt makes launch itself warn; nothing else may.
    let loud: Vec<&str> = screen
        .lines()
        .filter(|l| {
            ["[WARN", "[ERROR]", "[FATAL]"]
                .iter()
                .any(|w| l.contains(w))
        })
        .filter(|l| !l.contains("user interrupted with ctrl-c"))
        .collect();
    assert!(
        loud.is_empty(),
        "a healthy run printed:\n{}",
        loud.join("\n")
    );
    let info = screen.lines().filter(|l| l.contains("[INFO]")).count();
    // A line per episode, and a few per process at start and stop (launch's own included):
    // the node set and whatever else the launch file starts (the nodes for RViz).
    let processes = screen
        .lines()
        .filter(|l| l.contains("]: process started with pid"))
        .count();
    assert!(processes >= NODES.len(), "{processes} processes:\n{screen}");
    assert!(
        info <= episodes + 8 * processes,
        "{info} INFO lines for {episodes} episodes and {processes} processes:\n{screen}"
    );
}

#[test]
#[ignore = "runs cargo: scripts/test.sh runs it after the build"]
fn d_the_readme_build_command_builds_every_launch_executable() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    assert!(
        readme.contains(BUILD_COMMAND),
        "README lacks `{BUILD_COMMAND}`"
    );
    assert!(BUILD_COMMAND.contains("--workspace") && BUILD_COMMAND.ends_with("--bins"));
    // What `--workspace --bins` builds: every binary target of every workspace member whose
    // required features are on by default (cargo's own listing; building here would redo the
    // dependencies with other features, and the test's cargo holds the build lock).
    let mut metadata = Command::new(env!("CARGO"));
    metadata
        .args([
            "metadata",
            "--offline",
            "--no-deps",
            "--format-version",
            "1",
        ])
        .current_dir(root());
    let listing = run(metadata, Duration::from_secs(60)).ok().stdout;
    let metadata: Value = serde_json::from_str(&listing).expect("metadata");
    let members = metadata["workspace_members"].as_array().expect("members");
    let mut built = Vec::new();
    for package in metadata["packages"].as_array().expect("packages") {
        if !members.contains(&package["id"]) {
            continue;
        }
        let defaults = package["features"]["default"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        for target in package["targets"].as_array().expect("targets") {
            let is_bin = target["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "bin"));
            let required = target["required-features"]
                .as_array()
                .cloned()
                .unwrap_or_default();
            if is_bin && required.iter().all(|f| defaults.contains(f)) {
                built.push(target["name"].as_str().expect("name").to_owned());
            }
        }
    }
    let launch =
        std::fs::read_to_string(root().join("scripts/hockey_sim.launch.xml")).expect("launch file");
    let started: Vec<&str> = launch
        .split("cmd=\"$(var bin)/")
        .skip(1)
        .filter_map(|rest| rest.split_whitespace().next())
        .collect();
    assert!(started.len() >= NODES.len(), "{started:?}");
    for executable in started {
        assert!(
            built.iter().any(|b| b == executable),
            "`{BUILD_COMMAND}` does not build {executable} (built: {built:?})"
        );
    }
}

/// The YAML that `ros2 topic echo` and `ros2 param dump` print (PyYAML's block style), as a
/// tree that keeps the order of mapping keys, loaded with `saphyr` (YAML 1.2 core schema: for
/// what PyYAML prints, plain `true`/`false` are bools, `1` an integer, `1.0`/`.nan` floats, and
/// it quotes the strings that would read otherwise).
mod yaml {
    use std::ops::Index;

    use saphyr::{LoadableYamlNode, ScalarOwned, YamlOwned};

    /// One YAML value.
    #[derive(Debug, Clone, PartialEq)]
    pub enum Yaml {
        Null,
        Bool(bool),
        Int(i64),
        /// Also an integer beyond `i64` (saphyr reads those as floats).
        Float(f64),
        Str(String),
        List(Vec<Yaml>),
        /// Entries in document order.
        Map(Vec<(String, Yaml)>),
    }

    /// What indexing a missing key gives.
    static NULL: Yaml = Yaml::Null;

    impl Yaml {
        /// The one document of `text` (an empty text is `Null`); `None` if it does not parse,
        /// holds several documents, or has a key that is no scalar or a node the loader left
        /// unresolved.
        pub fn parse(text: &str) -> Option<Yaml> {
            let mut documents = YamlOwned::load_from_str(text).ok()?;
            match documents.len() {
                0 => Some(Yaml::Null),
                1 => Self::from_node(&documents.pop()?),
                _ => None,
            }
        }

        fn from_node(node: &YamlOwned) -> Option<Yaml> {
            Some(match node {
                YamlOwned::Value(scalar) => Self::from_scalar(scalar),
                YamlOwned::Sequence(items) => {
                    Yaml::List(items.iter().map(Self::from_node).collect::<Option<_>>()?)
                }
                YamlOwned::Mapping(entries) => Yaml::Map(
                    entries
                        .iter()
                        .map(|(k, v)| Some((Self::key(k)?, Self::from_node(v)?)))
                        .collect::<Option<_>>()?,
                ),
                YamlOwned::Tagged(_, inner) => Self::from_node(inner)?,
                YamlOwned::Representation(..) | YamlOwned::Alias(_) | YamlOwned::BadValue => {
                    return None;
                }
            })
        }

        fn from_scalar(scalar: &ScalarOwned) -> Yaml {
            match scalar {
                ScalarOwned::Null => Yaml::Null,
                ScalarOwned::Boolean(b) => Yaml::Bool(*b),
                ScalarOwned::Integer(n) => Yaml::Int(*n),
                ScalarOwned::FloatingPoint(x) => Yaml::Float(x.into_inner()),
                ScalarOwned::String(text) => Yaml::Str(text.clone()),
            }
        }

        /// A mapping key as text (message fields and parameter names are plain strings).
        fn key(node: &YamlOwned) -> Option<String> {
            match Self::from_node(node)? {
                Yaml::Str(text) => Some(text),
                Yaml::Int(n) => Some(n.to_string()),
                Yaml::Bool(b) => Some(b.to_string()),
                _ => None,
            }
        }

        /// A JSON value (from a run's file), to compare with what was echoed.
        pub fn from_json(value: &serde_json::Value) -> Yaml {
            use serde_json::Value as J;
            match value {
                J::Null => Yaml::Null,
                J::Bool(b) => Yaml::Bool(*b),
                J::Number(n) => match n.as_i64() {
                    Some(n) => Yaml::Int(n),
                    None => Yaml::Float(n.as_f64().unwrap_or(f64::NAN)),
                },
                J::String(text) => Yaml::Str(text.clone()),
                J::Array(items) => Yaml::List(items.iter().map(Self::from_json).collect()),
                J::Object(entries) => Yaml::Map(
                    entries
                        .iter()
                        .map(|(k, v)| (k.clone(), Self::from_json(v)))
                        .collect(),
                ),
            }
        }

        /// The value of `key` in a map.
        pub fn get(&self, key: &str) -> Option<&Yaml> {
            self.entries()?
                .iter()
                .find_map(|(k, v)| (k == key).then_some(v))
        }

        /// A map's entries, in document order.
        pub fn entries(&self) -> Option<&[(String, Yaml)]> {
            match self {
                Yaml::Map(entries) => Some(entries),
                _ => None,
            }
        }

        /// A list's items.
        pub fn as_list(&self) -> Option<&[Yaml]> {
            match self {
                Yaml::List(items) => Some(items),
                _ => None,
            }
        }

        /// A non-negative integer.
        pub fn as_u64(&self) -> Option<u64> {
            match self {
                Yaml::Int(n) => u64::try_from(*n).ok(),
                _ => None,
            }
        }

        fn as_f64(&self) -> Option<f64> {
            match self {
                Yaml::Int(n) => Some(*n as f64),
                Yaml::Float(x) => Some(*x),
                _ => None,
            }
        }

        /// Whether two values are equal, numbers compared as f64 (echo prints `0.0`, JSON `0`)
        /// and maps regardless of key order.
        pub fn same(&self, other: &Yaml) -> bool {
            match (self, other) {
                (Yaml::Int(_) | Yaml::Float(_), Yaml::Int(_) | Yaml::Float(_)) => {
                    self.as_f64() == other.as_f64()
                }
                (Yaml::List(x), Yaml::List(y)) => {
                    x.len() == y.len() && x.iter().zip(y).all(|(x, y)| x.same(y))
                }
                (Yaml::Map(x), Yaml::Map(y)) => {
                    x.len() == y.len()
                        && x.iter()
                            .all(|(k, v)| other.get(k).is_some_and(|w| v.same(w)))
                }
                _ => self == other,
            }
        }
    }

    impl Index<&str> for Yaml {
        type Output = Yaml;

        /// The value of `key`, `Null` where there is none (as in serde_json).
        fn index(&self, key: &str) -> &Yaml {
            self.get(key).unwrap_or(&NULL)
        }
    }
}

/// The YAML helpers on text as `ros2 topic echo` and `ros2 param dump` (Jazzy) print it; these
/// run without ROS 2.
mod yaml_tests {
    use super::*;

    /// `ros2 topic echo --once /clock` whose reader missed a message first (seen in CI).
    const ECHO_AFTER_A_LOSS: &str = "A message was lost!!!
\ttotal count change:1
\ttotal count: 1---
clock:
  sec: 2707
  nanosec: 630833327
---
";

    #[test]
    fn a_lost_message_report_is_not_a_message() {
        let docs = yaml_documents(ECHO_AFTER_A_LOSS);
        assert_eq!(docs.len(), 1, "{docs:?}");
        assert_eq!(
            docs[0]["clock"]["sec"].as_u64(),
            Some(2707),
            "{:?}",
            docs[0]
        );
        assert_eq!(
            yaml_documents(&ECHO_AFTER_A_LOSS.replace("1---", "1---\n---")).len(),
            1
        );
    }

    /// `ros2 topic echo /joint_states` for two messages.
    const ECHO: &str = "\
header:
  stamp:
    sec: 12
    nanosec: 500000000
  frame_id: ''
name:
- lwr_a1_joint
- lwr_a2_joint
position:
- 0.0
- -1.5192
velocity: []
effort: []
---
header:
  stamp:
    sec: 13
    nanosec: 0
  frame_id: world
name:
- lwr_a1_joint
- lwr_a2_joint
position:
- 0.1
- .nan
velocity: []
effort: []
---
";

    /// `ros2 param dump /simulator`: groups nested, lists in block style.
    const DUMP: &str = "\
/simulator:
  ros__parameters:
    clock_period_s: 0.01
    contacts:
      puck_floor:
        friction: 0.25
        restitution: 0.0
    physics:
      solver_iterations: 4
    publish_depth: false
    robot_description_file: ''
    scene:
      control_home_xy_m:
      - 0.6
      - 0.0
    use_sim_time: false
";

    #[test]
    fn echoed_messages_keep_their_fields_in_order() {
        let docs = yaml_documents(ECHO);
        assert_eq!(docs.len(), 2, "{docs:?}");
        let broken = ECHO.replacen("name:\n", "name: [\n", 1);
        assert_eq!(
            yaml_documents(&broken).len(),
            1,
            "a part that is no YAML is skipped"
        );
        let keys: Vec<&str> = docs[0]
            .entries()
            .unwrap()
            .iter()
            .map(|(k, _)| k.as_str())
            .collect();
        assert_eq!(keys, ["header", "name", "position", "velocity", "effort"]);
        assert_eq!(docs[0]["name"].as_list().unwrap().len(), 2);
        assert_eq!(docs[0]["header"]["stamp"]["sec"].as_u64(), Some(12));
        assert_eq!(docs[0]["header"]["frame_id"], Yaml::Str(String::new()));
        assert_eq!(docs[1]["header"]["frame_id"], Yaml::Str("world".into()));
        assert_eq!(docs[0]["velocity"], Yaml::List(vec![]));
        assert_eq!(docs[0]["missing"], Yaml::Null);
        let Yaml::Float(nan) = docs[1]["position"].as_list().unwrap()[1] else {
            panic!("{docs:?}");
        };
        assert!(nan.is_nan());
    }

    #[test]
    fn an_echoed_message_is_the_same_as_its_json_record() {
        let echoed = &yaml_documents(ECHO)[0];
        let recorded = serde_json::json!({
            "effort": [], "velocity": [], "position": [0, -1.5192],
            "name": ["lwr_a1_joint", "lwr_a2_joint"],
            "header": {"frame_id": "", "stamp": {"nanosec": 500000000, "sec": 12.0}},
        });
        assert!(echoed.same(&Yaml::from_json(&recorded)));
        assert_same_fields(echoed, &recorded, "sample");
        let other = serde_json::json!({"effort": [], "velocity": [], "position": [0, 1.5],
            "name": ["lwr_a1_joint", "lwr_a2_joint"], "header": recorded["header"].clone()});
        assert!(!echoed.same(&Yaml::from_json(&other)));
    }

    #[test]
    fn dumped_parameters_give_a_value_to_set_of_the_same_type() {
        let dumped = dumped_parameters(DUMP, "/simulator");
        let names: Vec<&str> = dumped.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            names,
            [
                "clock_period_s",
                "contacts",
                "physics",
                "publish_depth",
                "robot_description_file",
                "scene",
                "use_sim_time"
            ]
        );
        let others: Vec<Option<String>> = dumped.iter().map(|(_, v)| another_value(v)).collect();
        assert_eq!(
            others,
            [
                Some("1.01".to_owned()),
                None,
                None,
                Some("true".to_owned()),
                Some("x".to_owned()),
                None,
                Some("true".to_owned())
            ]
        );
        assert_eq!(
            another_value(&dumped[2].1["solver_iterations"]),
            Some("5".into())
        );
        assert_eq!(Yaml::parse("a: [1\n"), None);
        assert_eq!(Yaml::parse("a: 1\n---\nb: 2\n"), None);
    }
}
