//! End-to-end tests of `hockey via-point`: the files users script against, the paper's
//! qualitative result (time-indexed learns the via-point task better than episodic), and the
//! model-based learner's gain where the dynamics are smooth.

use std::path::Path;
use std::process::Command;

mod common;

/// A fresh, empty directory for one test's files.
fn tempdir(name: &str) -> std::path::PathBuf {
    common::tempdir("via-point-cli", name)
}

fn run(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(args)
        .output()
        .expect("the hockey binary runs");
    assert!(
        out.status.success(),
        "hockey {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The reward column of an episodes.csv, in order.
fn rewards(csv: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

fn tail_mean(csv: &Path, episodes: usize) -> f64 {
    let rewards = rewards(csv);
    rewards[rewards.len() - episodes..].iter().sum::<f64>() / episodes as f64
}

#[test]
fn via_point_writes_episodes_updates_and_curve() {
    let dir = tempdir("via-point-files");
    run(&[
        "via-point",
        "--episodes",
        "120",
        "--seed",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let episodes = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    let mut lines = episodes.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("episode,reward,"), "{header}");
    assert_eq!(lines.count(), 120);
    let updates = std::fs::read_to_string(dir.join("updates.csv")).unwrap();
    assert!(updates.starts_with("iteration,"));
    assert_eq!(
        updates.lines().count(),
        1 + 120 / 50,
        "one row per update of 50 episodes"
    );
    let svg = std::fs::read_to_string(dir.join("learning-curve.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("polyline"));
}

#[test]
fn same_seed_same_episodes() {
    let a = tempdir("via-point-seed-a");
    let b = tempdir("via-point-seed-b");
    for d in [&a, &b] {
        run(&[
            "via-point",
            "--episodes",
            "110",
            "--seed",
            "9",
            "--out",
            d.to_str().unwrap(),
        ]);
    }
    let read = |d: &Path| std::fs::read(d.join("episodes.csv")).unwrap();
    assert_eq!(
        read(&a),
        read(&b),
        "episodes.csv must be byte-identical for one seed"
    );
}

/// The paper's Fig. 5 in miniature: same budget, same seed; time-indexed ends clearly better.
#[test]
fn time_indexed_beats_episodic_on_via_points() {
    let mut finals = Vec::new();
    for algorithm in ["time-indexed", "episodic"] {
        let dir = tempdir(&format!("via-point-{algorithm}"));
        run(&[
            "via-point",
            "--algorithm",
            algorithm,
            "--episodes",
            "1500",
            "--seed",
            "1",
            "--out",
            dir.to_str().unwrap(),
        ]);
        finals.push(tail_mean(&dir.join("episodes.csv"), 100));
    }
    assert!(
        finals[0] > finals[1] + 1.0,
        "time-indexed {} vs episodic {}",
        finals[0],
        finals[1]
    );
}

/// Where the dynamics are smooth the learned model pays: the model-based learner reaches a
/// mean exploring reward of -1 (over 100 episodes) sooner than the model-free one on every seed.
/// Seeds 0-9 at 1500 episodes (docs/via-point.md) reach it after 461-798 episodes against 730-1465.
#[test]
fn model_based_reaches_the_via_points_in_fewer_episodes() {
    let dir = tempdir("via-point-model-based");
    run(&[
        "via-point",
        "--compare",
        "--seeds",
        "3",
        "--episodes",
        "1000",
        "--algorithms",
        "time-indexed,model-based",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let episodes_to = |algorithm: &str, seed: u64, level: f64| {
        let rewards = rewards(
            &dir.join(algorithm)
                .join(format!("seed-{seed}/episodes.csv")),
        );
        (100..=rewards.len())
            .find(|&end| rewards[end - 100..end].iter().sum::<f64>() / 100.0 >= level)
            .unwrap_or(usize::MAX)
    };
    for seed in 0..3 {
        let model_based = episodes_to("model-based", seed, -1.0);
        let model_free = episodes_to("time-indexed", seed, -1.0);
        assert!(
            model_based <= 1000,
            "seed {seed}: model-based never reached -1"
        );
        assert!(
            model_based < model_free,
            "seed {seed}: model-based after {model_based} episodes, model-free after {model_free}"
        );
    }
}

#[test]
fn bad_arguments_are_explained() {
    let out = Command::new(env!("CARGO_BIN_EXE_hockey"))
        .args(["via-point", "--algorithm", "sideways"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("sideways"));
}
