//! `hockey train` over DDS: the five nodes as child processes of this executable
//! (`hockey node <name> --ros-args ...`), configured on the embedded defaults, watched and
//! restarted if they die (`respawn`), with the run's results read back over DDS.
//!
//! The launcher itself is a sixth participant, `/hockey_launcher`: it subscribes to the episode
//! results and the learner's status (and, with `--record`, records the run's topics into a
//! ROS 2 bag). It never commands the arm.

use std::collections::BTreeMap;
use std::fs::File;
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

/// Asks a child to stop (SIGTERM, so that it leaves the ROS graph), then kills it after
/// `grace`.
fn stop(child: &mut Child, grace: Duration) {
    if matches!(child.try_wait(), Ok(Some(_))) {
        return;
    }
    let pid = nix::unistd::Pid::from_raw(child.id() as i32);
    let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGTERM);
    let deadline = Instant::now() + grace;
    while Instant::now() < deadline {
        if matches!(child.try_wait(), Ok(Some(_))) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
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
}

/// What came back over DDS.
pub struct NodeSetRun {
    /// Valid episodes with the learner's update reports attached, in order.
    pub records: Vec<EpisodeRecord>,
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
    for process in processes.iter_mut().rev() {
        stop(&mut process.child, Duration::from_secs(3));
    }
    if let Some(recorder) = recorder {
        recorder.finish().await.context("finishing the bag")?;
    }
    drop((results, statuses));
    node.shutdown().await;
    let (valid, invalid, updates) = outcome?;
    let records = attach_updates(valid, updates);
    Ok(NodeSetRun {
        records,
        invalid,
        restarts: processes.iter().map(|p| (p.name, p.restarts)).collect(),
    })
}

type Collected = (Vec<EpisodeResult>, Vec<(u64, String)>, Vec<LearnerStatus>);

/// Collects results until enough valid ones came; restarts dead nodes; fails if the episode
/// manager gives up or nothing arrives for a long time.
async fn watch(
    plan: &NodeSetPlan,
    bar: &ProgressBar,
    processes: &mut [NodeProcess],
    results: &ros_common::ros2_client::Subscription<EpisodeResult>,
    statuses: &ros_common::ros2_client::Subscription<LearnerStatus>,
) -> Result<Collected> {
    // No result for this long means the set is stuck, whatever its logs say.
    const SILENCE: Duration = Duration::from_secs(120);
    let result_stream = results.async_stream();
    let status_stream = statuses.async_stream();
    futures::pin_mut!(result_stream, status_stream);
    let mut valid: BTreeMap<u64, EpisodeResult> = BTreeMap::new();
    let mut invalid: BTreeMap<u64, String> = BTreeMap::new();
    let mut updates: BTreeMap<u64, LearnerStatus> = BTreeMap::new();
    let mut last_progress = Instant::now();
    let mut check = tokio::time::interval(Duration::from_millis(200));
    while (valid.len() as u64) < plan.episodes {
        tokio::select! {
            message = result_stream.next() => match message {
                Some(Ok((result, _))) => {
                    last_progress = Instant::now();
                    if result.valid {
                        // A repeat (transient-local replay after a restart) is the same episode.
                        if valid.insert(result.episode, result).is_none() {
                            bar.inc(1);
                        }
                    } else {
                        invalid.insert(result.episode, result.failure_reason);
                    }
                }
                Some(Err(e)) => log::warn!("episode result: {e:?}"),
                None => bail!("the episode result stream ended"),
            },
            message = status_stream.next() => match message {
                Some(Ok((status, _))) => {
                    bar.set_message(format!(
                        "mean reward {:.2}, max KL {:.2}",
                        status.mean_reward,
                        status.kl.iter().copied().fold(0.0, f64::max)
                    ));
                    updates.insert(status.iteration, status);
                }
                Some(Err(e)) => log::warn!("learner status: {e:?}"),
                None => bail!("the learner status stream ended"),
            },
            _ = check.tick() => {
                for process in processes.iter_mut() {
                    let Ok(Some(status)) = process.child.try_wait() else { continue };
                    let finished = process.name == "episode_manager" && status.success();
                    if finished {
                        continue;
                    }
                    if !plan.respawn || process.name == "episode_manager" && process.restarts >= 3 {
                        bail!(
                            "node {} exited ({status}); the end of {}:\n{}",
                            process.name,
                            process.log_path.display(),
                            log_tail(&process.log_path)
                        );
                    }
                    process.restarts += 1;
                    log::warn!("node {} exited ({status}); restarting it", process.name);
                    process.child = start(process.name, &process.args, &process.log_path)?;
                }
                if last_progress.elapsed() > SILENCE {
                    bail!("no episode result for {} s; node logs are in {}",
                        SILENCE.as_secs(), plan.log_dir.display());
                }
            }
        }
    }
    // The learner's status of the last update may trail the last result by a moment.
    let deadline = Instant::now() + Duration::from_millis(500);
    while Instant::now() < deadline {
        match tokio::time::timeout(Duration::from_millis(100), status_stream.next()).await {
            Ok(Some(Ok((status, _)))) => {
                updates.insert(status.iteration, status);
            }
            Ok(_) => break,
            Err(_) => {}
        }
    }
    Ok((
        valid.into_values().collect(),
        invalid.into_iter().collect(),
        updates.into_values().collect(),
    ))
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
