//! Faults during a training run over DDS (issue 6): nodes killed with SIGKILL while
//! `hockey train` runs. The launcher restarts them (respawn); the learner resumes from its
//! checkpoint, the episode manager from its progress file, the executor ignores the stale
//! command replayed to it.
//!
//! - Killing the learner changes nothing: the run's episodes.csv equals the undisturbed run's,
//!   row for row (the learner resumes from its checkpoint and answers again what it answered).
//! - Killing every node in turn loses and duplicates no episode: the requested number of valid
//!   episodes, each once, in order. An episode in flight when the simulator, the executor or
//!   the episode manager dies is invalid (its strike never ends, or the restarted manager gives
//!   it up rather than run it twice), so later episodes see other worlds than the undisturbed
//!   run and the curves part there; the rows before the first invalid episode are equal.
//!
//! All tests open DDS participants: `#[ignore]`d, run by scripts/test.sh in a loopback-only
//! network namespace, each in its own DDS domain.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

fn tempdir(name: &str) -> PathBuf {
    common::tempdir("faults", name)
}

/// The tests run one at a time: each runs node sets whose timing matters, on 2 cores.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn train(domain: u16, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["train", "--episodes", "150", "--seed", "3", "--out"])
        .arg(out)
        .args(extra)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(child: Child) {
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "hockey train failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The pid of `hockey node <name>` started by `parent`, if it runs.
fn node_pid(parent: u32, name: &str) -> Option<i32> {
    for entry in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<i32>() else {
            continue;
        };
        let stat = std::fs::read_to_string(entry.path().join("stat")).unwrap_or_default();
        // pid (comm) state ppid ...: comm may hold spaces, so split after the last ')'.
        let ppid = stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().nth(1))
            .and_then(|p| p.parse::<u32>().ok());
        let cmdline = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let args: Vec<&[u8]> = cmdline.split(|b| *b == 0).collect();
        if ppid == Some(parent)
            && args.len() > 2
            && args[1] == b"node"
            && args[2] == name.as_bytes()
        {
            return Some(pid);
        }
    }
    None
}

/// Kills `names` in turn while `child` runs: the first once 10 results are journalled, each
/// next one once `every` more have arrived (by progress, not time: the run goes on only once the
/// respawned node is back, and the speed differs from machine to machine).
fn kill_in_turn(child: &mut Child, out: &Path, names: &[&str], every: usize) -> Vec<String> {
    let journal = out.join("state/results.jsonl");
    let results = || std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
    let mut killed = Vec::new();
    let mut due = 10;
    for name in names {
        let started = Instant::now();
        while results() < due {
            if child.try_wait().unwrap().is_some() {
                return killed;
            }
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "no progress for 60 s after killing {killed:?}"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        if let Some(pid) = node_pid(child.id(), name) {
            let _ = nix::sys::signal::kill(
                nix::unistd::Pid::from_raw(pid),
                nix::sys::signal::Signal::SIGKILL,
            );
            killed.push(name.to_string());
        }
        due = results() + every;
    }
    killed
}

fn episode_rows(out: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

fn undisturbed(domain: u16, name: &str) -> Vec<Vec<String>> {
    let out = tempdir(name);
    finish(train(domain, &out, &[]));
    episode_rows(&out)
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn killing_the_learner_changes_nothing() {
    ros_common::assert_loopback_only_network();
    let _serial = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let expected = undisturbed(81, "reference-a");
    let out = tempdir("learner");
    let mut child = train(81, &out, &[]);
    let names = ["learner", "learner", "learner"];
    let killed = kill_in_turn(&mut child, &out, &names, 20);
    finish(child);
    assert!(
        killed.len() >= 2,
        "killed only {killed:?}: the run was too short"
    );
    let rows = episode_rows(&out);
    assert_eq!(rows.len(), expected.len());
    for (i, (a, b)) in rows.iter().zip(&expected).enumerate() {
        assert_eq!(a, b, "row {i} differs after killing {killed:?}");
    }
}

#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn killing_every_node_in_turn_loses_and_duplicates_no_episode() {
    ros_common::assert_loopback_only_network();
    let _serial = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let expected = undisturbed(82, "reference-b");
    let out = tempdir("every-node");
    // Short waits, so that an episode whose strike died is given up quickly.
    let params = out.join("timeouts.yaml");
    std::fs::write(
        &params,
        "episode_manager:\n  ros__parameters:\n    timeouts: {reset_s: 5.0, decision_s: 5.0, \
         strike_s: 3.0, state_s: 3.0}\n",
    )
    .unwrap();
    let mut child = train(82, &out, &["--node-params", params.to_str().unwrap()]);
    let names = [
        "simulator",
        "dmp_executor",
        "learner",
        "puck_tracker",
        "episode_manager",
    ];
    let killed = kill_in_turn(&mut child, &out, &names, 15);
    finish(child);
    assert_eq!(
        killed.len(),
        names.len(),
        "killed only {killed:?}: the run was too short"
    );
    let rows = episode_rows(&out);
    assert_eq!(rows.len(), 150, "the requested number of valid episodes");
    let indices: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(
        indices.windows(2).all(|w| w[0] < w[1]),
        "each episode once, in order: {indices:?}"
    );
    // Up to the first episode lost, the run is the undisturbed one.
    let first_gap = indices
        .iter()
        .enumerate()
        .find(|(i, e)| **e != *i as u64)
        .map_or(rows.len(), |(i, _)| i);
    assert!(first_gap > 0);
    for i in 0..first_gap {
        assert_eq!(
            rows[i], expected[i],
            "row {i} before the first lost episode"
        );
    }
    eprintln!(
        "killed {killed:?}: {} episodes lost (invalid), first at index {first_gap}",
        indices.last().unwrap() + 1 - 150
    );
}

/// `hockey train --resume`: the launcher killed mid-run (its nodes end with it), the run resumed
/// from its state directory ends with the requested valid episodes, each once.
#[test]
#[ignore = "opens DDS participants: run by scripts/test.sh in a loopback-only namespace"]
fn a_killed_run_resumes() {
    ros_common::assert_loopback_only_network();
    let _serial = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let out = tempdir("resume");
    let mut child = train(83, &out, &[]);
    let journal = out.join("state/results.jsonl");
    let started = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 40 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // Its nodes notice within 0.2 s and end.
    std::thread::sleep(Duration::from_secs(1));
    let resumed = Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["train", "--resume"])
        .arg(&out)
        .env("ROS_DOMAIN_ID", "83")
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let rows = episode_rows(&out);
    assert_eq!(rows.len(), 150);
    let indices: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(
        indices.windows(2).all(|w| w[0] < w[1]),
        "each episode once: {indices:?}"
    );
}
