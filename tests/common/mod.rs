//! What the DDS end-to-end tests share: the repository root, per-test log directories and the
//! node set as child processes (`hockey node <name>`, stopped with SIGINT when dropped), and the
//! interpreter of the Python peers. Each test crate uses a part of it.
#![allow(dead_code)]

use std::fs::File;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The five nodes of the set (docs/nodes.md), in the launcher's start order.
/// The names of the set's nodes, in start order.
pub const NODES: [&str; 5] = {
    let n = hockey::node_set::NODES;
    [
        n[0].name(),
        n[1].name(),
        n[2].name(),
        n[3].name(),
        n[4].name(),
    ]
};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty directory `<prefix>-<name>` under cargo's directory for test files.
pub fn tempdir(prefix: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{prefix}-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The name of the ROS 2 user environment of `scripts/ros2-env.sh` the tests use
/// (`HOCKEY_ROS2`, Jazzy by default).
pub fn ros2_env_name() -> String {
    std::env::var("HOCKEY_ROS2").unwrap_or_else(|_| "jazzy".into())
}

/// A ROS 2 user environment as a user's shell has it after sourcing it: the paths of `programs`
/// it finds (e.g. `ros2`, `python3`) and its variables (PATH, AMENT_PREFIX_PATH, PYTHONPATH,
/// LD_LIBRARY_PATH). For `installed`, the ROS 2 installation already sourced in the caller's
/// environment.
pub fn ros2_user_env(programs: &[&str]) -> (Vec<PathBuf>, Vec<(String, String)>) {
    let name = ros2_env_name();
    let env_file = root().join(format!("target/ros2ws-{name}/env.sh"));
    assert!(
        env_file.exists(),
        "{} missing: run scripts/ros2-env.sh {name} (with the network, outside the namespace)",
        env_file.display()
    );
    let finds: String = programs
        .iter()
        .map(|p| format!(r#"printf '%s\0' "$(command -v {p})" && "#))
        .collect();
    let out = Command::new("sh")
        .args([
            "-c",
            &format!(r#". "$1" >/dev/null && {finds}env -0"#),
            "sh",
        ])
        .arg(&env_file)
        .output()
        .expect("sh");
    assert!(
        out.status.success(),
        "sourcing {}: {}",
        env_file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut fields = text.split('\0');
    let paths = programs
        .iter()
        .map(|what| {
            let path = PathBuf::from(fields.next().unwrap_or_default());
            assert!(path.is_absolute(), "no {what} in {}", env_file.display());
            path
        })
        .collect();
    let env = fields
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect();
    (paths, env)
}

/// The interpreter of scripts/python-env.sh (rosbags and mcap installed), or `HOCKEY_PYTHON`.
pub fn python() -> PathBuf {
    let path = std::env::var_os("HOCKEY_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target/pyenv/bin/python"));
    assert!(
        path.exists(),
        "{} missing: run scripts/python-env.sh (scripts/test.sh does)",
        path.display()
    );
    path
}

pub fn log_dir(test: &str) -> PathBuf {
    let dir = root().join("target/interop").join(test);
    std::fs::create_dir_all(&dir).expect("log dir");
    dir
}

/// `hockey node <name>`, or, with `HOCKEY_INTEROP_NODE_DIR=<dir>` set, the node's own binary
/// `<dir>/<name>` (e.g. `target/debug`, built with `cargo build -p <name>`).
pub fn node_command(name: &str) -> Command {
    match std::env::var_os("HOCKEY_INTEROP_NODE_DIR") {
        Some(dir) => Command::new(root().join(dir).join(name)),
        None => {
            let mut command = Command::new(env!("CARGO_BIN_EXE_hockey"));
            command.arg("node").arg(name);
            command
        }
    }
}

/// Child node processes, stopped with SIGINT (then SIGKILL) when dropped.
pub struct NodeSet {
    children: Vec<(String, Child)>,
    log_dir: PathBuf,
}

impl NodeSet {
    pub fn new(log_dir: PathBuf) -> Self {
        Self {
            children: Vec::new(),
            log_dir,
        }
    }

    /// Starts `hockey node <name> --ros-args <ros_args>` in `domain`.
    pub fn start(&mut self, name: &str, domain: u16, ros_args: &[&str]) {
        let log_path = self.log_dir.join(format!("{name}.log"));
        let log = File::create(&log_path).expect("node log");
        let child = node_command(name)
            .arg("--ros-args")
            .args(ros_args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("starting node {name}: {e}"));
        self.children.push((name.to_owned(), child));
    }

    /// The nodes that have exited, with their exit status and the tail of their log.
    pub fn dead(&mut self) -> Vec<String> {
        let mut dead = Vec::new();
        for (name, child) in &mut self.children {
            if let Some(status) = child.try_wait().expect("try_wait") {
                let log = std::fs::read_to_string(self.log_dir.join(format!("{name}.log")))
                    .unwrap_or_default();
                let tail: Vec<&str> = log.lines().rev().take(8).collect();
                let tail: Vec<&str> = tail.into_iter().rev().collect();
                dead.push(format!("{name} exited ({status}):\n{}", tail.join("\n")));
            }
        }
        dead
    }
}

impl Drop for NodeSet {
    fn drop(&mut self) {
        for (_, child) in &self.children {
            let _ = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status();
        }
        let deadline = Instant::now() + Duration::from_secs(5);
        for (_, child) in &mut self.children {
            while Instant::now() < deadline {
                if matches!(child.try_wait(), Ok(Some(_))) {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
