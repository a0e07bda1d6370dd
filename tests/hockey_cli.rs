//! End-to-end tests of `hockey evaluate` and `hockey train --in-process`, and of the shipped
//! parameter files.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

mod common;

/// A fresh, empty directory for one test's files.
fn tempdir(name: &str) -> std::path::PathBuf {
    common::tempdir("hockey-cli", name)
}

fn hockey() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hockey"))
}

fn demonstration() -> Vec<f64> {
    let out = hockey()
        .args(["evaluate", "--print-demonstration"])
        .output()
        .unwrap();
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).unwrap()
}

fn evaluate(input: &str) -> Vec<serde_json::Value> {
    let mut child = hockey()
        .arg("evaluate")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn demonstration_has_fourteen_finite_numbers() {
    let omega = demonstration();
    assert_eq!(omega.len(), 14);
    assert!(omega.iter().all(|v| v.is_finite()));
}

#[test]
fn evaluate_answers_every_line_and_explains_bad_ones() {
    let d = demonstration();
    let flat: Vec<f64> = d.iter().chain(&d).chain(&d).copied().collect();
    let input = format!(
        "{}\nnot json\n{}\n{}\n{}\n{}\n",
        serde_json::json!({"seed": 4, "omega": [d, d, d]}),
        serde_json::json!({"seed": 4, "omega": d}),
        serde_json::json!({"seed": 4, "omega": [d, d]}),
        serde_json::json!({"seed": 4, "omega": flat, "extra": 1}),
        serde_json::json!({"seed": 4, "omega": flat}),
    );
    let answers = evaluate(&input);
    assert_eq!(answers.len(), 6, "{answers:?}");
    let first = &answers[0];
    assert_eq!(first["strike_rewards"].as_array().unwrap().len(), 3);
    let zone = first["zone_reward"].as_u64().unwrap();
    assert!(zone <= 3);
    let total: f64 = first["strike_rewards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .sum::<f64>()
        + zone as f64;
    assert!((first["reward"].as_f64().unwrap() - total).abs() < 1e-12);
    assert_eq!(first["target_final"].as_array().unwrap().len(), 2);
    for (i, needle) in [
        (1, "bad request"),
        (2, "expected 42"),
        (3, "2 strikes"),
        (4, "extra"),
    ] {
        let err = answers[i]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("line {}: {:?}", i + 1, answers[i]));
        assert!(err.contains(needle), "line {}: {err}", i + 1);
        assert_eq!(answers[i]["line"], i + 1);
    }
    assert_eq!(
        answers[5], answers[0],
        "flat and per-strike omega are the same episode"
    );
}

/// JSON cannot carry NaN; numbers out of f64's range and values of the wrong type are refused.
#[test]
fn out_of_range_and_mistyped_omega_are_refused() {
    let d: Vec<String> = demonstration().iter().map(|v| v.to_string()).collect();
    let mut huge = d.clone();
    huge[3] = "1e400".into();
    let mut text = huge.clone();
    text[0] = "\"fast\"".into();
    let line = |strike: &[String]| {
        let s = format!("[{}]", strike.join(","));
        format!("{{\"seed\": 1, \"omega\": [{s}, {s}, {s}]}}\n")
    };
    let answers = evaluate(&(line(&huge) + &line(&text)));
    assert_eq!(answers.len(), 2);
    for a in &answers {
        assert!(
            a["error"].as_str().unwrap().contains("bad request"),
            "{a:?}"
        );
    }
}

/// `hockey train --in-process --out DIR` with more flags; fails the test if it fails.
fn train_with(dir: &Path, flags: &[&str]) {
    let out = hockey()
        .args(["train", "--in-process"])
        .args(flags)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn train(dir: &Path, algorithm: &str, episodes: &str) {
    train_with(
        dir,
        &[
            "--algorithm",
            algorithm,
            "--episodes",
            episodes,
            "--seed",
            "2",
        ],
    );
}

#[test]
fn in_process_training_writes_its_files_and_repeats_bitwise() {
    let (a, b) = (tempdir("train-a"), tempdir("train-b"));
    train(&a, "time-indexed", "60");
    train(&b, "time-indexed", "60");
    let episodes = std::fs::read_to_string(a.join("episodes.csv")).unwrap();
    let header = episodes.lines().next().unwrap();
    for column in ["episode", "reward", "zone_reward", "target_final_x"] {
        assert!(
            header.split(',').any(|c| c == column),
            "{column} missing from {header}"
        );
    }
    assert_eq!(episodes.lines().count(), 61);
    assert_eq!(
        episodes,
        std::fs::read_to_string(b.join("episodes.csv")).unwrap()
    );
    for file in ["updates.csv", "learning-curve.svg", "episodes-top-down.svg"] {
        assert!(a.join(file).is_file(), "{file}");
    }
    // The picture refreshed at every update: the one update of 60 episodes came at episode 49.
    let latest = std::fs::read_to_string(a.join("latest-episode-top-down.svg")).unwrap();
    assert!(
        latest.contains("episode 49:"),
        "{}",
        &latest[..latest.len().min(400)]
    );
}

/// The paper-faithful settings (the default preset and per-joint exploration) keep their files:
/// episodes.csv and updates.csv of seed 0, 60 episodes, byte for byte as pinned in
/// tests/fixtures/paper-faithful/ (written at the commit that added the task-space exploration
/// and the adaptive explorations, whose paper-faithful path draws the same numbers as before).
/// A change that moves them must say so in docs/learning.md and renew the fixtures.
#[test]
fn paper_faithful_settings_keep_their_files() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/paper-faithful");
    for algorithm in ["time-indexed", "episodic"] {
        let dir = tempdir(&format!("paper-faithful-{algorithm}"));
        let flags = ["--algorithm", algorithm, "--episodes", "60", "--seed", "0"];
        train_with(&dir, &flags);
        for file in ["episodes.csv", "updates.csv"] {
            let pinned = std::fs::read_to_string(fixtures.join(algorithm).join(file)).unwrap();
            let now = std::fs::read_to_string(dir.join(file)).unwrap();
            assert!(
                now == pinned,
                "{algorithm} {file} differs from the pinned one:\n{now}"
            );
        }
    }
}

/// `--workers N` plays each batch's episodes on N copies of the world at once: the files are
/// those of one worker (the pinned paper-faithful ones) for any N, for every learner.
#[test]
fn any_number_of_workers_gives_the_same_files() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/paper-faithful");
    let read = |dir: &Path, file: &str| std::fs::read_to_string(dir.join(file)).unwrap();
    for algorithm in ["time-indexed", "episodic", "model-based"] {
        let one = tempdir(&format!("workers-{algorithm}-1"));
        let flags = ["--algorithm", algorithm, "--episodes", "60", "--seed", "0"];
        train_with(&one, &flags);
        for workers in ["2", "3"] {
            let many = tempdir(&format!("workers-{algorithm}-{workers}"));
            train_with(&many, &[&flags[..], &["--workers", workers]].concat());
            for file in ["episodes.csv", "updates.csv"] {
                let reference = match algorithm {
                    "model-based" => read(&one, file),
                    _ => read(&fixtures.join(algorithm), file),
                };
                assert!(
                    read(&many, file) == reference,
                    "{algorithm}, {workers} workers: {file} differs"
                );
            }
        }
    }
    let refused = hockey()
        .args(["train", "--workers", "2", "--episodes", "3"])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("--in-process"), "{stderr}");
}

#[test]
fn episodic_training_runs() {
    let dir = tempdir("train-episodic");
    train(&dir, "episodic", "40");
    let episodes = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 41);
    assert!(episodes.lines().next().unwrap().contains(
        "step_reward_1,step_reward_2,step_reward_3,option_1,option_2,option_3,zone_reward"
    ));
}

/// Every file in params/ parses with the code that reads it.
#[test]
fn every_params_file_parses() {
    use ros_common::{NodeParams, ParamFile};
    /// Parses the section of `node` in `file` into its configuration type `T`, over the
    /// node's embedded defaults (`defaults`), as the node itself does.
    fn node_config<T: serde::de::DeserializeOwned>(
        file: &ParamFile,
        node: &str,
        defaults: &str,
    ) -> T {
        let files = [
            ParamFile::parse("embedded", defaults).unwrap(),
            file.clone(),
        ];
        NodeParams::resolve(node, &files, &[])
            .deserialize()
            .unwrap_or_else(|e| panic!("{node}: {e}"))
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("params");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_str().unwrap().to_owned();
        if name == "demonstration.csv" {
            robot_model::Demonstration::from_csv_str(&text).unwrap();
            checked += 1;
            continue;
        }
        assert!(
            name.ends_with(".yaml"),
            "params/{name} has no parser test: add one here"
        );
        let file = ParamFile::parse(format!("params/{name}"), &text).unwrap();
        let sections: Vec<String> = file.section_names().map(str::to_owned).collect();
        assert!(!sections.is_empty(), "params/{name}: no node section");
        for section in sections {
            match section.as_str() {
                "/simulator" => {
                    if name == "simulator.yaml" {
                        simulator::SimulatorConfig::from_ros_yaml(&text).unwrap();
                    }
                    node_config::<simulator::node::Config>(
                        &file,
                        "/simulator",
                        simulator::node::DEFAULT_PARAMS,
                    );
                }
                "/dmp_executor" => {
                    node_config::<dmp_executor::node::Config>(
                        &file,
                        "/dmp_executor",
                        dmp_executor::node::DEFAULT_PARAMS,
                    );
                }
                "/learner" => {
                    node_config::<learner::node::Config>(
                        &file,
                        "/learner",
                        learner::node::DEFAULT_PARAMS,
                    );
                }
                "/puck_tracker" => {
                    node_config::<puck_tracker::node::Config>(
                        &file,
                        "/puck_tracker",
                        puck_tracker::node::DEFAULT_PARAMS,
                    );
                }
                "/episode_manager" => {
                    node_config::<episode_manager::node::Config>(
                        &file,
                        "/episode_manager",
                        episode_manager::node::DEFAULT_PARAMS,
                    );
                }
                "/state_publisher" => {
                    node_config::<state_publisher::node::Config>(
                        &file,
                        "/state_publisher",
                        state_publisher::node::DEFAULT_PARAMS,
                    );
                }
                "/game_markers" => {
                    node_config::<game_markers::node::Config>(
                        &file,
                        "/game_markers",
                        game_markers::node::DEFAULT_PARAMS,
                    );
                }
                "/operator" => {
                    node_config::<operator::node::Config>(
                        &file,
                        "/operator",
                        operator::node::DEFAULT_PARAMS,
                    );
                }
                other => panic!("params/{name}: section {other} belongs to no node"),
            }
        }
        checked += 1;
    }
    assert!(checked >= 6);
    hockey::hockey::HockeyTask::embedded().unwrap();
}

/// With `--state-source depth` the learner sees what the tracker reads from simulated Kinect
/// frames: the same episodes start where the ground-truth run's do, to within a centimetre.
#[test]
fn depth_state_source_sees_the_true_start_within_a_centimetre() {
    let (truth, depth) = (tempdir("state-truth"), tempdir("state-depth"));
    for (dir, source) in [(&truth, "ground-truth"), (&depth, "depth")] {
        train_with(
            dir,
            &["--episodes", "8", "--seed", "5", "--state-source", source],
        );
    }
    let starts = |dir: &Path| -> Vec<(f64, f64)> {
        let text = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let x = header.iter().position(|c| *c == "target_start_x").unwrap();
        lines
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
                (v[x], v[x + 1])
            })
            .collect()
    };
    let (a, b) = (starts(&truth), starts(&depth));
    assert_eq!(a.len(), 8);
    for ((xa, ya), (xb, yb)) in a.iter().zip(&b) {
        let error = ((xa - xb).powi(2) + (ya - yb).powi(2)).sqrt();
        assert!(error < 0.01, "seen ({xb}, {yb}) vs true ({xa}, {ya})");
    }
}

#[test]
fn fixed_target_start_puts_every_episode_at_the_nominal_start() {
    let dir = tempdir("train-fixed");
    train_with(
        &dir,
        &["--episodes", "20", "--target-start", "fixed", "--seed", "1"],
    );
    let episodes = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    let header: Vec<&str> = episodes.lines().next().unwrap().split(',').collect();
    let (x, y) = (
        header.iter().position(|c| *c == "target_start_x").unwrap(),
        header.iter().position(|c| *c == "target_start_y").unwrap(),
    );
    for row in episodes.lines().skip(1) {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!((fields[x], fields[y]), ("1.2000", "0.0000"), "{row}");
    }
    let starts = hockey()
        .args([
            "evaluate",
            "--print-heldout-starts",
            "--target-start",
            "fixed",
        ])
        .output()
        .unwrap();
    let starts: Vec<[f64; 2]> = serde_json::from_slice(&starts.stdout).unwrap();
    assert_eq!(starts.len(), 100);
    assert!(starts.iter().all(|s| *s == [1.2, 0.0]), "{starts:?}");
}

#[test]
fn model_based_training_reports_its_model_in_updates_csv_and_repeats_bitwise() {
    let (a, b) = (tempdir("train-mb-a"), tempdir("train-mb-b"));
    for dir in [&a, &b] {
        train(dir, "model-based", "100");
    }
    for file in ["episodes.csv", "updates.csv"] {
        assert_eq!(
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
            "{file}"
        );
    }
    let updates = std::fs::read_to_string(a.join("updates.csv")).unwrap();
    let header: Vec<&str> = updates.lines().next().unwrap().split(',').collect();
    for column in [
        "model_heldout_state_rmse",
        "model_predictive_std",
        "virtual_episodes",
    ] {
        assert!(header.contains(&column), "{column} missing from {header:?}");
    }
    let rows: Vec<&str> = updates.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{updates}");
    // The second update has a held-out batch: finite errors, in metres.
    let second: Vec<&str> = rows[1].split(',').collect();
    let rmse = second[header
        .iter()
        .position(|c| *c == "model_heldout_state_rmse")
        .unwrap()];
    for v in rmse.split(';') {
        let v: f64 = v.parse().unwrap();
        assert!(v.is_finite() && (0.0..1.0).contains(&v), "{rmse}");
    }
    // A model-free run keeps its old columns.
    let free = tempdir("train-free-columns");
    train(&free, "time-indexed", "50");
    let header = std::fs::read_to_string(free.join("updates.csv")).unwrap();
    assert!(
        !header.lines().next().unwrap().contains("model_"),
        "{header}"
    );
}

#[test]
fn compare_reports_budgets_and_the_mean_policy_and_parallel_runs_equal_sequential_ones() {
    let (parallel, sequential) = (tempdir("compare-par"), tempdir("compare-seq"));
    for (dir, jobs) in [(&parallel, "2"), (&sequential, "1")] {
        train_with(
            dir,
            &[
                "--compare",
                "--algorithms",
                "time-indexed,episodic",
                "--seeds",
                "2",
                "--episodes",
                "100",
                "--jobs",
                jobs,
            ],
        );
    }
    for file in ["summary.csv", "budgets.csv", "table.md"] {
        assert_eq!(
            std::fs::read_to_string(parallel.join(file)).unwrap(),
            std::fs::read_to_string(sequential.join(file)).unwrap(),
            "{file}"
        );
    }
    let rows = std::fs::read_to_string(parallel.join("budgets.csv")).unwrap();
    let lines: Vec<&str> = rows.lines().collect();
    assert_eq!(
        lines[0],
        "algorithm,seed,budget,exploring_reward,mean_policy_reward"
    );
    // Two algorithms, two seeds, one budget (the end: 100 < 300).
    assert_eq!(lines.len(), 5, "{rows}");
    for row in &lines[1..] {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[2], "100");
        let (exploring, mean_policy): (f64, f64) =
            (fields[3].parse().unwrap(), fields[4].parse().unwrap());
        assert!((-5.0..=3.0).contains(&exploring) && (-5.0..=3.0).contains(&mean_policy));
    }
    let table = std::fs::read_to_string(parallel.join("table.md")).unwrap();
    assert!(
        table.contains("mean policy on 100 held-out starts"),
        "{table}"
    );
    assert!(table.contains("| time-indexed |") && table.contains("| episodic |"));
    assert!(parallel.join("learning-curve.svg").is_file());
    // A peer's budgets.csv joins the tables.
    let peer = parallel.join("peer.csv");
    std::fs::write(
        &peer,
        "label,seed,budget,exploring_reward,mean_policy_reward\ncma-es,0,100,0.25,0.5\ncma-es,1,100,0.75,\n",
    )
    .unwrap();
    let with_peer = tempdir("compare-peer");
    train_with(
        &with_peer,
        &[
            "--compare",
            "--algorithms",
            "episodic",
            "--seeds",
            "1",
            "--episodes",
            "60",
            "--peer",
            peer.to_str().unwrap(),
        ],
    );
    let table = std::fs::read_to_string(with_peer.join("table.md")).unwrap();
    assert!(table.contains("| cma-es |"), "{table}");
}

#[test]
fn evaluate_puts_the_puck_at_a_requested_start() {
    let d = demonstration();
    let input = format!(
        "{}\n{}\n",
        serde_json::json!({"seed": 4, "start": [1.3, 0.05], "omega": [d, d, d]}),
        serde_json::json!({"seed": 4, "start": [1.3, f64::NAN], "omega": [d, d, d]}),
    );
    let answers = evaluate(&input.replace("null", "\"x\""));
    assert_eq!(answers[0]["target_start"], serde_json::json!([1.3, 0.05]));
    assert!(answers[1]["error"].is_string(), "{answers:?}");
}
