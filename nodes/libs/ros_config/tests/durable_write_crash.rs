//! `write_durably` under SIGKILL: a child process (this test binary, re-invoked) rewrites one
//! file in a tight loop with two large contents of different lengths; the test kills it at
//! varied moments and, after every kill, the file must be one of the two, complete.
//!
//! A kill cannot lose the page cache, so this checks atomicity, not the fsyncs (a power loss).

use std::io::{BufRead as _, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ros_config::fs::write_durably;

/// Set in the child: the file it rewrites.
const CHILD_FILE: &str = "ROS_CONFIG_DURABLE_WRITE_CHILD_FILE";
/// The child's line on stdout once its first rewrite is done, so each kill lands in the loop.
const READY: &str = "durable-write-child-ready";
const KILLS: usize = 50;

/// Contents `index` (0 or 1): a `<length>\n` header, then that many copies of one letter. The
/// two differ in length, so a truncated or mixed file fails the header or the letters.
fn contents(index: usize) -> Vec<u8> {
    let (letter, length) = [(b'a', 1 << 20), (b'b', 3 << 19)][index];
    let mut bytes = format!("{length}\n").into_bytes();
    bytes.resize(bytes.len() + length, letter);
    bytes
}

/// Which of the two contents `bytes` is, or what is wrong with it.
fn which_contents(bytes: &[u8]) -> Result<usize, String> {
    let newline = bytes
        .iter()
        .position(|&b| b == b'\n')
        .ok_or_else(|| format!("no header in {} bytes", bytes.len()))?;
    let (header, body) = (&bytes[..newline], &bytes[newline + 1..]);
    let length: usize = std::str::from_utf8(header)
        .ok()
        .and_then(|h| h.parse().ok())
        .ok_or_else(|| format!("header {:?}", String::from_utf8_lossy(header)))?;
    if body.len() != length {
        return Err(format!(
            "header says {length} bytes, body has {}",
            body.len()
        ));
    }
    (0..2)
        .find(|&index| contents(index) == bytes)
        .ok_or_else(|| "a body of mixed or unknown letters".to_owned())
}

/// Not a test on its own: the child's loop when `CHILD_FILE` is set, nothing otherwise.
#[test]
fn child_rewrites_forever() {
    let Some(path) = std::env::var_os(CHILD_FILE) else {
        return;
    };
    let both = [contents(0), contents(1)];
    // Begin with the contents the file does not hold, so every child changes it at least once.
    let first = std::fs::read(&path)
        .ok()
        .and_then(|bytes| which_contents(&bytes).ok())
        .map_or(0, |index| 1 - index);
    for round in 0.. {
        write_durably(&path, &both[(first + round) % 2]).expect("rewriting in the child");
        if round == 0 {
            println!("{READY}");
        }
    }
}

/// Kill delays in [0, 20) ms after the child's first rewrite, from a fixed splitmix64 sequence
/// (varied moments, the same on every run).
fn kill_delays() -> impl Iterator<Item = Duration> {
    let mut state: u64 = 0x5eed;
    std::iter::repeat_with(move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Duration::from_micros((z ^ (z >> 31)) % 20_000)
    })
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ros_config-durable-crash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Starts the child on `path` and waits until it has rewritten the file once.
fn start_child(path: &Path) -> std::process::Child {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["child_rewrites_forever", "--exact", "--nocapture"])
        .env(CHILD_FILE, path)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("re-invoking the test binary");
    let stdout = BufReader::new(child.stdout.take().unwrap());
    // libtest prints its own lines first.
    let ready = stdout
        .lines()
        .map_while(Result::ok)
        .any(|line| line == READY);
    assert!(ready, "the child exited before its first rewrite");
    child
}

#[test]
fn a_killed_writer_leaves_the_old_or_the_new_contents_never_a_torn_file() {
    let started = Instant::now();
    let dir = scratch();
    let path = dir.join("state.bin");
    write_durably(&path, contents(0)).unwrap();
    let mut seen = [0usize; 2];
    for (kill, delay) in kill_delays().take(KILLS).enumerate() {
        let mut child = start_child(&path);
        std::thread::sleep(delay);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        match which_contents(&bytes) {
            Ok(index) => seen[index] += 1,
            Err(e) => panic!("after kill {kill} ({delay:?} in): {e}"),
        }
    }
    // Evidence that kills landed mid-write: the temporary files the killed children left.
    let left_temporaries = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|entry| entry.as_ref().unwrap().file_name() != "state.bin")
        .count();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        left_temporaries > 0,
        "no kill landed in the middle of a write"
    );
    eprintln!(
        "{KILLS} kills in {:?}: contents seen {seen:?}, {left_temporaries} interrupted writes",
        started.elapsed()
    );
}
