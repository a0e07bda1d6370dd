//! `hockey train` over DDS: the five nodes as child processes of this executable
//! (`hockey node <name> --ros-args ...`), configured on the embedded defaults, watched and
//! restarted if they die (`respawn`), with the run's results read back over DDS.
//!
//! The launcher itself is a sixth participant, `/hockey_launcher`: it subscribes to the episode
//! results and the learner's status (and, with `--record`, records the run's topics into a
//! ROS 2 bag). It never commands the arm.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use episode_manager::EpisodeRecord;
use futures::StreamExt;
use hockey_msgs::msg::{EpisodeResult, LearnerStatus};
use indicatif::ProgressBar;
use learner::{EpisodeSample, HealthReport};
use ros_common::{RosArgs, RosNode, qos};

/// The environment variable that tells a node its launcher's pid (it ends with the launcher).
pub const LAUNCHER_PID_ENV: &str = "HOCKEY_LAUNCHER_PID";

/// The nodes of the set, in start order (the simulator serves the reset the manager waits for;
/// the manager starts last and ends the run).
pub const NODES: [&str; 5] = [
    "simulator",
    "dmp_executor",
    "learner",
    "puck_tracker",
    "episode_manager",
];

/// One child node: how to start it again, and how often it was.
struct NodeProcess {
    name: &'static str,
    args: Vec<String>,
    log_path: PathBuf,
    child: Child,
    restarts: u32,
}

impl NodeProcess {
    fn spawn(name: &'static str, args: Vec<String>, log_dir: &Path) -> Result<Self> {
        let log_path = log_dir.join(format!("{name}.log"));
        let child = start(name, &args, &log_path)?;
        Ok(Self {
            name,
            args,
            log_path,
            child,
            restarts: 0,
        })
    }
}

fn start(name: &str, args: &[String], log_path: &Path) -> Result<Child> {
    let exe = std::env::current_exe().context("finding the hockey executable")?;
    let log = File::options()
        .create(true)
        .append(true)
        .open(log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;
    Command::new(exe)
        .arg("node")
        .arg(name)
        .args(args)
        .env(LAUNCHER_PID_ENV, std::process::id().to_string())
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting node {name}"))
}

/// The last lines of a node's log, for an error message.
fn log_tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(8)..].join("\n")
}

/// Asks the children to stop (SIGTERM to all at once, so that they leave the ROS graph
/// together), then kills those still running after `grace`.
fn stop_all<'a>(children: impl Iterator<Item = &'a mut Child>, grace: Duration) {
    let mut running: Vec<&mut Child> = children.collect();
    running.retain_mut(|child| !matches!(child.try_wait(), Ok(Some(_))));
    for child in &running {
        let pid = nix::unistd::Pid::from_raw(child.id() as i32);
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGTERM);
    }
    let deadline = Instant::now() + grace;
    while !running.is_empty() && Instant::now() < deadline {
        running.retain_mut(|child| !matches!(child.try_wait(), Ok(Some(_))));
        std::thread::sleep(Duration::from_millis(5));
    }
    for child in running {
        let _ = child.kill();
        let _ = child.wait();
    }
}

/// What the node set is asked to do: each node's ROS arguments.
pub struct NodeSetPlan {
    /// `--ros-args ...` per node name.
    pub args: BTreeMap<&'static str, Vec<String>>,
    /// Valid episodes the episode manager runs.
    pub episodes: u64,
    /// Where node logs go.
    pub log_dir: PathBuf,
    /// Restart a node that dies (not the episode manager once it has finished).
    pub respawn: bool,
    /// Every result and status received, one JSON line each, so that a resumed run has them.
    pub journal: PathBuf,
    /// Continue from the journal (and the nodes' own state files) instead of starting afresh.
    pub resume: bool,
    /// The episode manager's journal of the results it published (read on resume).
    pub manager_results: PathBuf,
}

/// One line of the journal.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
enum JournalEntry {
    Episode(EpisodeResult),
    Status(LearnerStatus),
}

/// What was received so far: valid and invalid episodes, and updates by iteration.
#[derive(Default)]
struct Received {
    valid: BTreeMap<u64, EpisodeResult>,
    invalid: BTreeMap<u64, String>,
    updates: BTreeMap<u64, LearnerStatus>,
}

impl Received {
    /// Files one entry; true if it was news (not a repeat of a received one).
    fn file(&mut self, entry: &JournalEntry) -> bool {
        match entry {
            // A repeat (transient-local replay, a restarted manager re-running the episode in
            // flight) is the same episode: counted once.
            JournalEntry::Episode(r) if r.valid => {
                self.invalid.remove(&r.episode);
                self.valid.insert(r.episode, r.clone()).is_none()
            }
            JournalEntry::Episode(r) => {
                !self.valid.contains_key(&r.episode)
                    && self
                        .invalid
                        .insert(r.episode, r.failure_reason.clone())
                        .is_none()
            }
            JournalEntry::Status(s) => self.updates.insert(s.iteration, s.clone()).is_none(),
        }
    }

    /// Adds the episode results of a manager's journal.
    fn load_results(&mut self, path: &Path) {
        for result in episode_manager::ros::journalled_results(path) {
            self.file(&JournalEntry::Episode(result));
        }
    }

    /// Reads a journal written by an interrupted run (a torn last line is skipped).
    fn load(path: &Path) -> Result<Self> {
        let mut received = Self::default();
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        for line in text.lines() {
            if let Ok(entry) = serde_json::from_str::<JournalEntry>(line) {
                received.file(&entry);
            }
        }
        Ok(received)
    }
}

/// What came back over DDS.
pub struct NodeSetRun {
    /// Valid episodes with the learner's update reports attached, in order.
    pub records: Vec<EpisodeRecord>,
    /// The reset seed of each record (what the target puck's start was drawn from).
    pub reset_seeds: Vec<u64>,
    /// Invalid episodes (index, reason).
    pub invalid: Vec<(u64, String)>,
    /// Node restarts (name, count), for the summary.
    pub restarts: Vec<(&'static str, u32)>,
}

/// An episode result as the learner's sample.
fn sample_of(result: &EpisodeResult) -> EpisodeSample {
    let state_dim = (result.state_dim as usize).max(1);
    let omega_dim = (result.omega_dim as usize).max(1);
    EpisodeSample {
        states: result
            .states
            .chunks(state_dim)
            .map(<[f64]>::to_vec)
            .collect(),
        options: result.options.iter().map(|&o| o as usize).collect(),
        omegas: result
            .omegas
            .chunks(omega_dim)
            .map(<[f64]>::to_vec)
            .collect(),
        step_rewards: result.strike_rewards.clone(),
        final_reward: result.zone_reward,
    }
}

/// Runs the node set until the episode manager has published `plan.episodes` valid results.
/// `bar` counts valid episodes; `record` (a bag directory) records the run's topics.
pub fn run(plan: &NodeSetPlan, bar: &ProgressBar, record: Option<&Path>) -> Result<NodeSetRun> {
    std::fs::create_dir_all(&plan.log_dir)
        .with_context(|| format!("creating {}", plan.log_dir.display()))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    runtime.block_on(run_async(plan, bar, record))
}

async fn run_async(
    plan: &NodeSetPlan,
    bar: &ProgressBar,
    record: Option<&Path>,
) -> Result<NodeSetRun> {
    let (ros_args, _) = RosArgs::parse(["hockey"])?;
    let mut node = RosNode::builder("hockey_launcher").args(ros_args).build()?;
    let results = node
        .create_subscription::<EpisodeResult>("/episode_manager/episode_result", &qos::results())?;
    let statuses = node.create_subscription::<LearnerStatus>("/learner/status", &qos::results())?;
    let recorder = match record {
        Some(dir) => Some(crate::recording::start(dir)?),
        None => None,
    };
    let mut processes = Vec::new();
    for name in NODES {
        let args = plan.args.get(name).cloned().unwrap_or_default();
        processes.push(NodeProcess::spawn(name, args, &plan.log_dir)?);
    }
    let outcome = watch(plan, bar, &mut processes, &results, &statuses).await;
    stop_all(
        processes.iter_mut().map(|p| &mut p.child),
        Duration::from_secs(3),
    );
    if let Some(recorder) = recorder {
        recorder.finish().await.context("finishing the bag")?;
    }
    drop((results, statuses));
    node.shutdown().await;
    let received = outcome?;
    let valid: Vec<EpisodeResult> = received.valid.into_values().collect();
    let reset_seeds = valid.iter().map(|r| r.seed).collect();
    let records = attach_updates(valid, received.updates.into_values().collect());
    Ok(NodeSetRun {
        records,
        reset_seeds,
        invalid: received.invalid.into_iter().collect(),
        restarts: processes.iter().map(|p| (p.name, p.restarts)).collect(),
    })
}

/// Collects results until enough valid ones came; restarts dead nodes; fails if the episode
/// manager gives up or nothing arrives for a long time. Every new result goes to the journal.
async fn watch(
    plan: &NodeSetPlan,
    bar: &ProgressBar,
    processes: &mut [NodeProcess],
    results: &ros_common::ros2_client::Subscription<EpisodeResult>,
    statuses: &ros_common::ros2_client::Subscription<LearnerStatus>,
) -> Result<Received> {
    // No result for this long means the set is stuck, whatever its logs say.
    const SILENCE: Duration = Duration::from_secs(120);
    let mut received = if plan.resume && plan.journal.exists() {
        Received::load(&plan.journal)?
    } else {
        Received::default()
    };
    if plan.resume {
        // What the manager published while this launcher was down is in the manager's own
        // journal of results.
        received.load_results(&plan.manager_results);
    }
    bar.set_position(received.valid.len() as u64);
    let mut journal = File::options()
        .create(true)
        .append(true)
        .open(&plan.journal)
        .with_context(|| format!("opening {}", plan.journal.display()))?;
    let mut keep = |received: &mut Received, entry: JournalEntry| -> Result<bool> {
        let news = received.file(&entry);
        if news {
            writeln!(journal, "{}", serde_json::to_string(&entry)?)
                .with_context(|| format!("writing {}", plan.journal.display()))?;
        }
        Ok(news)
    };
    let result_stream = results.async_stream();
    let status_stream = statuses.async_stream();
    futures::pin_mut!(result_stream, status_stream);
    let mut last_progress = Instant::now();
    let mut check = tokio::time::interval(Duration::from_millis(200));
    while (received.valid.len() as u64) < plan.episodes {
        tokio::select! {
            message = ros_common::next_sample(&mut result_stream, results) => match message {
                Some(Ok((result, _))) => {
                    last_progress = Instant::now();
                    let valid = result.valid;
                    if keep(&mut received, JournalEntry::Episode(result))? && valid {
                        bar.inc(1);
                    }
                }
                Some(Err(e)) => log::warn!("episode result: {e:?}"),
                None => bail!("the episode result stream ended"),
            },
            message = ros_common::next_sample(&mut status_stream, statuses) => match message {
                Some(Ok((status, _))) => {
                    bar.set_message(format!(
                        "mean reward {:.2}, max KL {:.2}",
                        status.mean_reward,
                        status.kl.iter().copied().fold(0.0, f64::max)
                    ));
                    keep(&mut received, JournalEntry::Status(status))?;
                }
                Some(Err(e)) => log::warn!("learner status: {e:?}"),
                None => bail!("the learner status stream ended"),
            },
            _ = check.tick() => {
                let mut manager_done = false;
                for process in processes.iter_mut() {
                    let Ok(Some(status)) = process.child.try_wait() else { continue };
                    if process.name == "episode_manager" && status.success() {
                        manager_done = true;
                        continue;
                    }
                    if !plan.respawn {
                        bail!(
                            "node {} exited ({status}); the end of {}:\n{}",
                            process.name,
                            process.log_path.display(),
                            log_tail(&process.log_path)
                        );
                    }
                    process.restarts += 1;
                    bar.println(format!("node {} exited ({status}); restarting it", process.name));
                    process.child = start(process.name, &process.args, &process.log_path)?;
                }
                if manager_done {
                    // It published every result; one that was lost on the way (the manager
                    // left before a repair) is in its journal.
                    for result in episode_manager::ros::journalled_results(&plan.manager_results) {
                        let valid = result.valid;
                        if keep(&mut received, JournalEntry::Episode(result))? && valid {
                            bar.inc(1);
                        }
                    }
                    if (received.valid.len() as u64) < plan.episodes {
                        bail!(
                            "the episode manager finished, but only {} of {} valid episode \
                             results are known; node logs are in {}",
                            received.valid.len(),
                            plan.episodes,
                            plan.log_dir.display()
                        );
                    }
                }
                if last_progress.elapsed() > SILENCE {
                    bail!("no episode result for {} s; node logs are in {}",
                        SILENCE.as_secs(), plan.log_dir.display());
                }
            }
        }
    }
    // The learner's status of an update after the last episode trails its result by the
    // update's time; whether there is one, the launcher does not know, so it waits a while.
    let deadline = Instant::now() + Duration::from_millis(500);
    let last_seen = |received: &Received| {
        received
            .updates
            .values()
            .any(|s| s.episodes_seen >= plan.episodes)
    };
    while !last_seen(&received) && Instant::now() < deadline {
        match tokio::time::timeout(Duration::from_millis(100), status_stream.next()).await {
            Ok(Some(Ok((status, _)))) => {
                keep(&mut received, JournalEntry::Status(status))?;
            }
            Ok(_) => break,
            Err(_) => {}
        }
    }
    Ok(received)
}

/// Valid results in episode order, each update report on the episode that triggered it (the
/// one whose arrival made `episodes_seen` valid episodes).
fn attach_updates(valid: Vec<EpisodeResult>, updates: Vec<LearnerStatus>) -> Vec<EpisodeRecord> {
    let mut by_count: BTreeMap<u64, HealthReport> = updates
        .iter()
        .map(|s| (s.episodes_seen, crate::status::health_report(s)))
        .collect();
    valid
        .iter()
        .enumerate()
        .map(|(i, result)| EpisodeRecord {
            episode: result.episode,
            sample: sample_of(result),
            update: by_count.remove(&(i as u64 + 1)),
        })
        .collect()
}
