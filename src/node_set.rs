//! `hockey train` over DDS: the five nodes of the episode loop and the two that show it
//! (`state_publisher`, `game_markers`) as child processes of this executable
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
use episode_loop::EpisodeRecord;
use futures::StreamExt;
use hockey_msgs::msg::{EpisodeResult, LearnerStatus};
use indicatif::ProgressBar;
use learner::HealthReport;
use learner::ros::EPISODE_RESULT_TOPIC;
use ros_common::{ParamValue, RosArgs, RosNode, qos};

/// The environment variable that tells a node its launcher's pid (it ends with the launcher).
pub const LAUNCHER_PID_ENV: &str = "HOCKEY_LAUNCHER_PID";
/// How long `--record` waits for its bag to hold every episode result the launcher saw.
const RECORDER_CATCH_UP: Duration = Duration::from_secs(5);

/// A node of the set: the name `hockey node <name>` runs, and its node name in the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum NodeName {
    /// The rapier world and the simulated Kinect (`simulator`).
    Simulator,
    /// DMPs to joint trajectories, within the arm's limits (`dmp_executor`).
    DmpExecutor,
    /// Time-indexed HiREPS (`learner`).
    Learner,
    /// Puck positions from depth images (`puck_tracker`).
    PuckTracker,
    /// The three strikes of an episode and their rewards (`episode_manager`).
    EpisodeManager,
    /// The robot for RViz: `/robot_description`, `/tf`, `/tf_static` (`state_publisher`).
    StatePublisher,
    /// The game for RViz: zones, pucks, path and score as markers (`game_markers`).
    GameMarkers,
    /// On a real robot, the reset service a person answers (`operator`; not in [`NODES`]:
    /// the simulator serves the resets of a simulated run).
    Operator,
}

impl NodeName {
    /// The node's name in the ROS graph (and its binary's, and its log file's).
    pub const fn name(self) -> &'static str {
        match self {
            NodeName::Simulator => "simulator",
            NodeName::DmpExecutor => "dmp_executor",
            NodeName::Learner => "learner",
            NodeName::PuckTracker => "puck_tracker",
            NodeName::EpisodeManager => "episode_manager",
            NodeName::StatePublisher => "state_publisher",
            NodeName::GameMarkers => "game_markers",
            NodeName::Operator => "operator",
        }
    }
}

impl std::fmt::Display for NodeName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The nodes of the set, in start order (the simulator serves the reset the manager waits for;
/// the manager ends the run), then the two that only show it, which nothing waits for (the
/// state publisher's and the markers' first messages do not depend on when they start: the
/// simulator repeats its resting state, the results are transient local).
pub const NODES: [NodeName; 7] = [
    NodeName::Simulator,
    NodeName::DmpExecutor,
    NodeName::Learner,
    NodeName::PuckTracker,
    NodeName::EpisodeManager,
    NodeName::StatePublisher,
    NodeName::GameMarkers,
];

/// How one node is started: its parameters and remappings, typed; [`NodeLaunch::ros_args`]
/// writes them as `--ros-args` in the one place that knows the syntax.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NodeLaunch {
    /// A parameter file read before the `-p` rules (`--params-file`).
    pub params_file: Option<PathBuf>,
    /// `-p name:=value`, in order.
    pub params: Vec<(String, ParamValue)>,
    /// `-r from:=to`, in order.
    pub remaps: Vec<(String, String)>,
}

impl NodeLaunch {
    /// Adds the parameter `name` (a later one of the same name wins, as with `-p`).
    #[must_use]
    pub fn param(mut self, name: impl Into<String>, value: ParamValue) -> Self {
        self.params.push((name.into(), value));
        self
    }

    /// Adds every leaf of `config` as a parameter `prefix.key.subkey` (a configuration struct
    /// given to a node as its parameter group), as [`ros_common::params::to_params`] writes
    /// them: the node reads them back into the same struct.
    pub fn param_group(mut self, prefix: &str, config: &impl serde::Serialize) -> Result<Self> {
        self.params
            .extend(ros_common::params::to_params(prefix, config)?);
        Ok(self)
    }

    /// Adds the remapping `from:=to`.
    #[must_use]
    pub fn remap(mut self, from: impl Into<String>, to: impl Into<String>) -> Self {
        self.remaps.push((from.into(), to.into()));
        self
    }

    /// The node's `--ros-args ...`.
    pub fn ros_args(&self) -> Vec<String> {
        let mut args = vec!["--ros-args".to_owned()];
        if let Some(file) = &self.params_file {
            args.extend(["--params-file".to_owned(), file.display().to_string()]);
        }
        for (name, value) in &self.params {
            // ParamValue's Display is YAML that reads back as the same value.
            args.extend(["-p".to_owned(), format!("{name}:={value}")]);
        }
        for (from, to) in &self.remaps {
            args.extend(["-r".to_owned(), format!("{from}:={to}")]);
        }
        args
    }
}

/// One child node: how to start it again, and how often it was.
struct NodeProcess {
    name: NodeName,
    args: Vec<String>,
    log_path: PathBuf,
    child: Child,
    restarts: u32,
}

impl NodeProcess {
    fn spawn(name: NodeName, args: Vec<String>, log_dir: &Path) -> Result<Self> {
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

fn start(name: NodeName, args: &[String], log_path: &Path) -> Result<Child> {
    let exe = std::env::current_exe().context("finding the hockey executable")?;
    let log = File::options()
        .create(true)
        .append(true)
        .open(log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;
    Command::new(exe)
        .arg("node")
        .arg(name.name())
        .args(args)
        .env(LAUNCHER_PID_ENV, std::process::id().to_string())
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting node {name}"))
}

/// The last lines of a node's log, for an error message.
pub fn log_tail(path: &Path) -> String {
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

/// What the node set is asked to do: how each node is started, and what makes the run.
pub struct NodeSetPlan {
    /// Each node's parameters and remappings (a node not named here starts on its defaults).
    pub nodes: BTreeMap<NodeName, NodeLaunch>,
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

    /// The latest update made after more than `shown` episodes, once the episode that
    /// triggered it (the one whose arrival made `episodes_seen` valid episodes) is here: its
    /// `episodes_seen` and that episode.
    fn latest_update(&self, shown: u64) -> Option<(u64, &EpisodeResult)> {
        let seen = self.updates.values().map(|s| s.episodes_seen).max()?;
        if seen <= shown {
            return None;
        }
        let index = usize::try_from(seen.checked_sub(1)?).ok()?;
        self.valid.values().nth(index).map(|result| (seen, result))
    }

    /// Adds the episode results of a manager's journal.
    fn load_results(&mut self, path: &Path) {
        for result in episode_manager::journal::journalled_results(path) {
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
    pub restarts: Vec<(NodeName, u32)>,
}

/// Runs the node set until the episode manager has published `plan.episodes` valid results.
/// `bar` counts valid episodes; `record` (a bag directory) records the run's topics;
/// `on_update` gets, after each update of the learner, the episode that triggered it.
pub fn run(
    plan: &NodeSetPlan,
    bar: &ProgressBar,
    record: Option<&Path>,
    on_update: &mut dyn FnMut(&EpisodeResult),
) -> Result<NodeSetRun> {
    std::fs::create_dir_all(&plan.log_dir)
        .with_context(|| format!("creating {}", plan.log_dir.display()))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    runtime.block_on(run_async(plan, bar, record, on_update))
}

async fn run_async(
    plan: &NodeSetPlan,
    bar: &ProgressBar,
    record: Option<&Path>,
    on_update: &mut dyn FnMut(&EpisodeResult),
) -> Result<NodeSetRun> {
    let (ros_args, _) = RosArgs::parse(["hockey"])?;
    let mut node = RosNode::builder("hockey_launcher").args(ros_args).build()?;
    let results =
        node.create_subscription::<EpisodeResult>(EPISODE_RESULT_TOPIC, &qos::results())?;
    let statuses = node.create_subscription::<LearnerStatus>("/learner/status", &qos::results())?;
    let recorder = match record {
        Some(dir) => Some(crate::recording::start(dir)?),
        None => None,
    };
    let mut processes = Vec::new();
    for name in NODES {
        let args = plan
            .nodes
            .get(&name)
            .cloned()
            .unwrap_or_default()
            .ros_args();
        processes.push(NodeProcess::spawn(name, args, &plan.log_dir)?);
    }
    let outcome = watch(plan, bar, &mut processes, &results, &statuses, on_update).await;
    if let (Some(recorder), Ok(received)) = (&recorder, &outcome) {
        // The recorder's subscription may hear the last result after the launcher's (a lost
        // datagram is repaired after the writer's next heartbeat): wait for it while its
        // publisher still runs, and say so when the bag is short, rather than leave it silent.
        let seen = (received.valid.len() + received.invalid.len()) as u64;
        if !recorder
            .wait_for(EPISODE_RESULT_TOPIC, seen, RECORDER_CATCH_UP)
            .await
        {
            eprintln!(
                "warning: the bag holds {} of the run's {seen} episode results",
                recorder.received(EPISODE_RESULT_TOPIC)
            );
        }
    }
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
    on_update: &mut dyn FnMut(&EpisodeResult),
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
    let mut shown_update = 0;
    while (received.valid.len() as u64) < plan.episodes {
        // A status can come before or after the result of the episode that triggered it.
        if let Some((seen, result)) = received.latest_update(shown_update) {
            on_update(result);
            shown_update = seen;
        }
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
                    if process.name == NodeName::EpisodeManager && status.success() {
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
                    for result in episode_manager::journal::journalled_results(&plan.manager_results) {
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
    if let Some((_, result)) = received.latest_update(shown_update) {
        on_update(result);
    }
    Ok(received)
}

/// Valid results in episode order, each update report on the episode that triggered it (the
/// one whose arrival made `episodes_seen` valid episodes).
fn attach_updates(valid: Vec<EpisodeResult>, updates: Vec<LearnerStatus>) -> Vec<EpisodeRecord> {
    let mut by_count: BTreeMap<u64, HealthReport> = updates
        .iter()
        .map(|s| (s.episodes_seen, learner::msg::health_report(s)))
        .collect();
    valid
        .iter()
        .enumerate()
        .map(|(i, result)| EpisodeRecord {
            episode: result.episode,
            sample: learner::msg::episode_sample(result),
            update: by_count.remove(&(i as u64 + 1)),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a node's own argument parser reads back from a launch's `--ros-args`.
    fn read_back(launch: &NodeLaunch) -> (Vec<(String, ParamValue)>, Vec<String>) {
        let argv = std::iter::once("node".to_owned()).chain(launch.ros_args());
        let (args, rest) = RosArgs::parse(argv).expect("the launcher's arguments parse");
        assert_eq!(rest, ["node"], "nothing is left over");
        let params = args
            .params()
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect();
        let remaps = args.remaps().iter().map(|r| format!("{r:?}")).collect();
        (params, remaps)
    }

    #[test]
    fn every_parameter_type_reaches_the_node_unchanged() {
        let launch = NodeLaunch::default()
            .param("flag", ParamValue::Bool(true))
            .param("seed", ParamValue::Integer(-3))
            .param("whole", ParamValue::Double(1.0))
            .param("tiny", ParamValue::Double(1.0e-6))
            .param("third", ParamValue::Double(1.0 / 3.0))
            .param("word", ParamValue::String("true".into()))
            .param("path", ParamValue::String("/tmp/it's here".into()))
            .param(
                "mean",
                ParamValue::DoubleArray(vec![0.0, -0.4089499999999742]),
            )
            .param("counts", ParamValue::IntegerArray(vec![1, 2]))
            .param(
                "names",
                ParamValue::StringArray(vec!["a b".into(), "1".into()]),
            )
            .remap("/puck_tracker/target_puck", "/simulator/target_puck");
        let (params, remaps) = read_back(&launch);
        assert_eq!(params, launch.params);
        assert_eq!(remaps.len(), 1);
        assert!(remaps[0].contains("/simulator/target_puck"), "{remaps:?}");
    }

    #[test]
    fn a_configuration_becomes_its_parameter_group() {
        #[derive(serde::Serialize)]
        struct Inner {
            edges: Vec<f64>,
        }
        #[derive(serde::Serialize)]
        struct Config {
            epsilon: f64,
            options: usize,
            mode: &'static str,
            on: bool,
            zones: Inner,
        }
        let config = Config {
            epsilon: 0.5,
            options: 2,
            mode: "absolute",
            on: false,
            zones: Inner {
                edges: vec![1.4, 2.0],
            },
        };
        let launch = NodeLaunch::default()
            .param_group("hireps", &config)
            .expect("a plain struct is a group");
        let (params, _) = read_back(&launch);
        // In name order, as to_params writes them.
        assert_eq!(
            params,
            [
                ("hireps.epsilon".to_owned(), ParamValue::Double(0.5)),
                (
                    "hireps.mode".to_owned(),
                    ParamValue::String("absolute".into())
                ),
                ("hireps.on".to_owned(), ParamValue::Bool(false)),
                ("hireps.options".to_owned(), ParamValue::Integer(2)),
                (
                    "hireps.zones.edges".to_owned(),
                    ParamValue::DoubleArray(vec![1.4, 2.0])
                ),
            ]
        );
    }

    #[test]
    fn a_value_without_a_parameter_type_is_named() {
        #[derive(serde::Serialize)]
        struct Bad {
            edges: Vec<f64>,
        }
        let error = NodeLaunch::default()
            .param_group("model", &Bad { edges: vec![] })
            .unwrap_err()
            .to_string();
        assert!(error.contains("model.edges"), "{error}");
        let error = NodeLaunch::default()
            .param_group("model", &3.0)
            .unwrap_err()
            .to_string();
        assert!(error.contains("model"), "{error}");
    }
}
