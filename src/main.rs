//! `hockey`: the one command-line entry point of hockey-hireps.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use episode_manager::EpisodeRecord;
use hockey::Algorithm;
use hockey::hockey::{HockeyTask, StateSource, TargetStart};
use hockey::node_set;
use hockey::report::{self, Curve, StrikePaths};
use hockey::training::{self, RunSummary, TAIL_EPISODES, progress};
use hockey::via_point::{ViaPointConfig, ViaPointTask};
use indicatif::ProgressBar;
use learner::{HirepsConfig, ModelConfig};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "hockey",
    version,
    about = "Time-indexed HiREPS robot hockey (Daniel et al., ICRA 2013)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Learn robot hockey against the rapier simulator.
    Train(TrainArgs),
    /// Evaluate episodes given as JSON lines on stdin (the simulator as a black box).
    Evaluate(EvaluateArgs),
    /// Learn the paper's via-point task (Sec. IV-B) in process, time-indexed or episodic.
    ViaPoint(ViaPointArgs),
    /// On a real robot: serve the episode manager's reset requests by asking an operator to
    /// place the puck (`hockey operator`, then remap /simulator/reset_puck:=/operator/reset_puck).
    Operator(OperatorArgs),
    /// Run one ROS 2 node of the set in this process (what `hockey train` starts as children;
    /// the same as the node's own binary): `hockey node learner --ros-args -p seed:=3`.
    Node(NodeArgs),
}

#[derive(clap::Args, Debug)]
struct OperatorArgs {
    /// ROS arguments (`--ros-args ...`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

#[derive(clap::Args, Debug)]
struct NodeArgs {
    /// Which node.
    #[arg(value_enum)]
    name: NodeName,
    /// The node's arguments (`--ros-args ...`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

/// The nodes of the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
enum NodeName {
    Simulator,
    DmpExecutor,
    Learner,
    PuckTracker,
    EpisodeManager,
}

/// Flags shared by the learning subcommands.
#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Which learner.
    #[arg(long, value_enum, default_value = "time-indexed")]
    algorithm: Algorithm,
    /// Seed of the run (the first seed with --compare).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run both algorithms over --seeds seeds; write summary.csv and a comparison image.
    #[arg(long)]
    compare: bool,
    /// Seeds per algorithm with --compare.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Algorithms of --compare, comma-separated (default: every algorithm the task has).
    #[arg(long, value_enum, value_delimiter = ',')]
    algorithms: Vec<Algorithm>,
    /// Runs at a time with --compare in process (default: the available cores); the results
    /// are those of a sequential run.
    #[arg(long)]
    jobs: Option<usize>,
    /// With --compare: a peer optimiser's budgets.csv (e.g. scripts/cmaes.py's) to put in the
    /// same tables.
    #[arg(long)]
    peer: Option<PathBuf>,
    /// Learner configuration (JSON, keys of learner::HirepsConfig); unknown keys are an error.
    #[arg(long)]
    learner_config: Option<PathBuf>,
    /// The model-based learner's model (JSON, keys of learner::ModelConfig; missing keys keep
    /// their defaults, the zones are the world's unless given); unknown keys are an error.
    #[arg(long)]
    model_config: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct TrainArgs {
    /// Drive the simulator library directly (no ROS graph). Without it, the five ROS 2 nodes
    /// run as child processes and train over DDS.
    #[arg(long)]
    in_process: bool,
    /// Over DDS: record the run as a ROS 2 bag (MCAP) in this new directory.
    #[arg(long, conflicts_with = "in_process")]
    record: Option<PathBuf>,
    /// Over DDS: do not restart a node that dies (fail the run instead).
    #[arg(long, conflicts_with = "in_process")]
    no_respawn: bool,
    /// Over DDS: a ROS 2 parameter file given to every node (after the embedded defaults), e.g.
    /// to change timeouts or the executor's limits.
    #[arg(long, conflicts_with = "in_process")]
    node_params: Option<PathBuf>,
    /// Continue the interrupted run over DDS in this directory, with its own command line
    /// (saved in DIR/state/command.json); the other flags are ignored.
    #[arg(long, value_name = "DIR", conflicts_with = "in_process")]
    resume: Option<PathBuf>,
    /// Episodes of learning.
    #[arg(long, default_value_t = 1500)]
    episodes: u64,
    /// Output directory.
    #[arg(long, default_value = "runs/train")]
    out: PathBuf,
    /// Where the learner's state comes from.
    #[arg(long, value_enum, default_value = "ground-truth")]
    state_source: StateSource,
    /// Where the target puck starts: drawn per episode (random), or always at its nominal start
    /// (fixed, the paper's real-robot setting).
    #[arg(long, value_enum, default_value = "random")]
    target_start: TargetStart,
    /// Initial exploration of the goal positions (rad, per joint).
    #[arg(long, default_value_t = 0.05)]
    position_std: f64,
    /// Initial exploration of the goal velocities (rad/s, per joint).
    #[arg(long, default_value_t = 0.25)]
    velocity_std: f64,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Args, Debug)]
struct EvaluateArgs {
    /// Print the demonstration's own 14 parameters as a JSON array and exit.
    #[arg(long)]
    print_demonstration: bool,
    /// Print the 100 held-out starts of `hockey train --compare`'s mean-policy evaluation as a
    /// JSON array of [x, y] and exit (with --target-start fixed: the fixed start, 100 times).
    #[arg(long)]
    print_heldout_starts: bool,
    /// Where the target puck starts: drawn from each request's seed (random), or always at its
    /// nominal start (fixed).
    #[arg(long, value_enum, default_value = "random")]
    target_start: TargetStart,
}

#[derive(clap::Args, Debug)]
struct ViaPointArgs {
    /// Episodes of learning.
    #[arg(long, default_value_t = 3000)]
    episodes: u64,
    /// Output directory.
    #[arg(long, default_value = "runs/via-point")]
    out: PathBuf,
    #[command(flatten)]
    run: RunArgs,
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Train(args) => train(&args),
        Command::Evaluate(args) => evaluate(&args),
        Command::ViaPoint(args) => via_point(&args),
        Command::Node(args) => exit_with(run_node(args)),
        Command::Operator(args) => {
            let argv = std::iter::once("operator".to_owned()).chain(args.args);
            exit_with(ros_common::node_main_with_args(
                "operator",
                &["hockey"],
                argv,
                hockey::operator::run,
            ))
        }
    }
}

fn load_learner_config(path: Option<&Path>, default: HirepsConfig) -> Result<HirepsConfig> {
    let Some(path) = path else { return Ok(default) };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let config: HirepsConfig =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    config.validate()?;
    Ok(config)
}

/// The model configuration of `path` (JSON), its missing keys taken from `default`.
fn load_model_config(path: Option<&Path>, default: ModelConfig) -> Result<ModelConfig> {
    let Some(path) = path else { return Ok(default) };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let given: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let mut merged = serde_json::to_value(default)?;
    if let serde_json::Value::Object(map) = &mut merged {
        map.extend(given);
    }
    serde_json::from_value(merged).with_context(|| format!("reading {}", path.display()))
}

/// Writes episodes.csv, updates.csv and learning-curve.svg of one run into `dir`.
fn write_run(
    dir: &Path,
    title: &str,
    records: &[EpisodeRecord],
    extra_header: &[&str],
    extra: impl Fn(&EpisodeRecord) -> Vec<String>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    report::write_episodes_csv(&dir.join("episodes.csv"), records, extra_header, extra)?;
    report::write_updates_csv(&dir.join("updates.csv"), records)?;
    let rewards: Vec<f64> = records.iter().map(|r| r.sample.total_reward()).collect();
    let curve = Curve::from_runs(title, &[rewards], 50);
    report::plot_learning_curves(&dir.join("learning-curve.svg"), title, "reward", &[curve])
}

/// Runs one algorithm/seed, or with --compare all of `algorithms` over the seeds, via
/// `run_one(algorithm, seed, dir, bar, evaluate)`; `evaluate` asks for the held-out evaluation
/// of the mean policy at the budgets (--compare only). `parallel` says whether runs may share
/// the machine (not over DDS: runs in one ROS domain would hear each other).
fn run_or_compare(
    args: &RunArgs,
    out: &Path,
    task_name: &str,
    episodes: u64,
    (algorithms, parallel): (&[Algorithm], bool),
    run_one: impl Fn(Algorithm, u64, &Path, &ProgressBar, bool) -> Result<RunSummary> + Sync,
) -> Result<()> {
    if args.compare {
        let algorithms = if args.algorithms.is_empty() {
            algorithms
        } else {
            &args.algorithms
        };
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        let jobs = if parallel {
            args.jobs.unwrap_or(cores)
        } else {
            1
        };
        training::compare(
            out,
            task_name,
            algorithms,
            args.seed,
            args.seeds,
            episodes,
            jobs,
            args.peer.as_deref(),
            |algorithm, seed, bar| {
                let dir = out.join(algorithm.name()).join(format!("seed-{seed}"));
                run_one(algorithm, seed, &dir, bar, true)
            },
        )?;
    } else {
        let bar = progress(
            episodes,
            &format!("{task_name} {} seed {}", args.algorithm.name(), args.seed),
        );
        let summary = run_one(args.algorithm, args.seed, out, &bar, false)?;
        println!(
            "{task_name}, {}: mean reward of the last {TAIL_EPISODES} episodes {:.3}; wrote {}",
            args.algorithm.name(),
            summary.final_reward(),
            out.display()
        );
    }
    Ok(())
}

/// What a comparison keeps of a run.
fn summary_of(
    algorithm: Algorithm,
    seed: u64,
    records: &[EpisodeRecord],
    heldout: Vec<(usize, Option<f64>)>,
) -> RunSummary {
    RunSummary {
        label: algorithm.name().to_string(),
        seed,
        rewards: records.iter().map(|r| r.sample.total_reward()).collect(),
        heldout,
    }
}

/// The learner defaults for the via-point task.
fn via_point_learner() -> HirepsConfig {
    HirepsConfig {
        episodes_per_iteration: 50,
        reuse_iterations: 4,
        ..HirepsConfig::default()
    }
}

fn via_point(args: &ViaPointArgs) -> Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    if args.run.algorithm == Algorithm::ModelBased {
        bail!(
            "--algorithm model-based is for hockey (its model predicts puck positions); use time-indexed or episodic"
        );
    }
    let config = load_learner_config(args.run.learner_config.as_deref(), via_point_learner())?;
    let algorithms = [Algorithm::TimeIndexed, Algorithm::Episodic];
    let run = |algorithm: Algorithm, seed: u64, dir: &Path, bar: &ProgressBar, evaluate: bool| {
        let mut task = ViaPointTask::new(ViaPointConfig::default(), algorithm);
        let initial = task.initial_policy();
        // The via-point task itself is episodic or not (see ViaPointTask::new).
        let mut learner = training::new_learner(
            &task,
            Algorithm::TimeIndexed,
            &config,
            &ModelConfig::default(),
            &initial,
            seed,
        )?;
        let mut heldout_task = ViaPointTask::new(ViaPointConfig::default(), algorithm);
        let budgets = if evaluate {
            training::budgets(args.episodes)
        } else {
            vec![]
        };
        let mut evaluated = training::Evaluated::new(&mut learner, budgets, |l| {
            training::heldout_reward(&mut heldout_task, l)
        });
        let records = training::learn(
            &mut task,
            &mut evaluated,
            config.episodes_per_iteration,
            seed,
            args.episodes,
            bar,
            |_, _| {},
        )?;
        let heldout = evaluated.heldout;
        write_run(
            dir,
            &format!("via-point, {}, seed {seed}", algorithm.name()),
            &records,
            &[],
            |_| vec![],
        )?;
        Ok(summary_of(algorithm, seed, &records, heldout))
    };
    run_or_compare(
        &args.run,
        &args.out,
        "via-point",
        args.episodes,
        (&algorithms, true),
        run,
    )
}

/// The columns that hockey adds to episodes.csv.
const HOCKEY_COLUMNS: [&str; 5] = [
    "zone_reward",
    "target_start_x",
    "target_start_y",
    "target_final_x",
    "target_final_y",
];

fn hockey_columns(r: &EpisodeRecord) -> Vec<String> {
    let s = &r.sample;
    let (start, last) = (&s.states[0], &s.states[s.states.len() - 1]);
    vec![
        format!("{}", s.final_reward),
        format!("{:.4}", start[0]),
        format!("{:.4}", start[1]),
        format!("{:.4}", last[0]),
        format!("{:.4}", last[1]),
    ]
}

/// Trains hockey in process; the first, middle and last episodes get their puck paths drawn.
#[allow(clippy::too_many_arguments)]
fn train_hockey_run(
    args: &TrainArgs,
    algorithm: Algorithm,
    seed: u64,
    config: &HirepsConfig,
    dir: &Path,
    bar: &ProgressBar,
    evaluate: bool,
) -> Result<RunSummary> {
    let episodes = args.episodes;
    let mut task = HockeyTask::embedded()?;
    task.set_target_start(args.target_start);
    if args.state_source == StateSource::Depth {
        task.use_depth_camera()?;
    }
    let picked = [0, episodes / 2, episodes.saturating_sub(1)];
    let mut pictures: Vec<(String, Vec<StrikePaths>)> = Vec::new();
    let mut keep = |inner: &HockeyTask, r: &EpisodeRecord| {
        if picked.contains(&r.episode) {
            let title = format!(
                "episode {}: reward {:.2} (zone {})",
                r.episode,
                r.sample.total_reward(),
                r.sample.final_reward
            );
            pictures.push((
                title,
                inner.strikes().iter().map(|s| s.paths.clone()).collect(),
            ));
        }
    };
    let started = std::time::Instant::now();
    let initial = task.initial_policy(args.position_std, args.velocity_std);
    let model = load_model_config(args.run.model_config.as_deref(), task.model_config())?;
    let mut learner = training::new_learner(&task, algorithm, config, &model, &initial, seed)?;
    // The mean policy's held-out episodes run in a world of their own (ground truth).
    let mut heldout_task = HockeyTask::embedded()?;
    heldout_task.set_target_start(args.target_start);
    let budgets = if evaluate {
        training::budgets(episodes)
    } else {
        vec![]
    };
    let mut evaluated = training::Evaluated::new(&mut learner, budgets, |l| {
        training::heldout_reward(&mut heldout_task, l)
    });
    let records = training::learn(
        &mut task,
        &mut evaluated,
        config.episodes_per_iteration,
        seed,
        episodes,
        bar,
        |t, r| keep(t, r),
    )?;
    let heldout = evaluated.heldout;
    let (zones, physics) = (task.zones(), task.physics_time());
    let total = started.elapsed().as_secs_f64();
    let physics = physics.as_secs_f64();
    println!(
        "{episodes} episodes in {total:.1} s ({:.1} episodes/s); physics {physics:.1} s; everything else adds {:.1}%",
        episodes as f64 / total,
        100.0 * (total - physics) / physics
    );
    write_run(
        dir,
        &format!("hockey, {}, seed {seed}", algorithm.name()),
        &records,
        &HOCKEY_COLUMNS,
        hockey_columns,
    )?;
    report::plot_episodes_top_down(&dir.join("episodes-top-down.svg"), &zones, &pictures)?;
    Ok(summary_of(algorithm, seed, &records, heldout))
}

/// Ends the process with a node's exit code.
fn exit_with(code: std::process::ExitCode) -> ! {
    std::process::exit(i32::from(code != std::process::ExitCode::SUCCESS))
}

/// Set by `hockey train` on the nodes it starts: the launcher's pid.
const LAUNCHER_PID_ENV: &str = node_set::LAUNCHER_PID_ENV;

/// A node started by a launcher ends when the launcher is gone (killed, say), so that no
/// orphaned node set keeps running and a `--resume` starts from a quiet graph.
fn exit_with_the_launcher() {
    let Some(launcher) = std::env::var(LAUNCHER_PID_ENV)
        .ok()
        .and_then(|pid| pid.parse::<i32>().ok())
    else {
        return;
    };
    std::thread::spawn(move || {
        loop {
            if nix::unistd::getppid().as_raw() != launcher {
                eprintln!("the launcher (pid {launcher}) is gone: stopping");
                std::process::exit(1);
            }
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
    });
}

/// Runs one node until it ends; returns its exit code.
fn run_node(args: NodeArgs) -> std::process::ExitCode {
    exit_with_the_launcher();
    // Each node is its crate's `ros::run_node`, named as its binary (and its log target).
    macro_rules! node {
        ($krate:ident) => {
            ros_common::node_main_with_args(
                stringify!($krate),
                &[stringify!($krate)],
                std::iter::once(stringify!($krate).to_owned()).chain(args.args),
                $krate::ros::run_node,
            )
        };
    }
    match args.name {
        NodeName::Simulator => node!(simulator),
        NodeName::DmpExecutor => node!(dmp_executor),
        NodeName::Learner => node!(learner),
        NodeName::PuckTracker => node!(puck_tracker),
        NodeName::EpisodeManager => node!(episode_manager),
    }
}

/// `-p prefix.name:=value` for every leaf of a configuration (nested keys joined by dots).
fn parameter_overrides(prefix: &str, config: &impl serde::Serialize) -> Result<Vec<String>> {
    fn walk(name: &str, value: &serde_json::Value, args: &mut Vec<String>) {
        match value {
            serde_json::Value::Object(map) => {
                for (key, value) in map {
                    walk(&format!("{name}.{key}"), value, args);
                }
            }
            serde_json::Value::String(s) => args.extend(["-p".to_owned(), format!("{name}:={s}")]),
            other => args.extend(["-p".to_owned(), format!("{name}:={other}")]),
        }
    }
    let value = serde_json::to_value(config)?;
    if !value.is_object() {
        bail!("the {prefix} configuration is not a JSON object");
    }
    let mut args = Vec::new();
    walk(prefix, &value, &mut args);
    Ok(args)
}

/// Trains hockey over DDS: the five nodes as child processes, results read back over DDS,
/// the same files written as in process.
fn train_hockey_over_dds(
    args: &TrainArgs,
    algorithm: Algorithm,
    seed: u64,
    config: &HirepsConfig,
    dir: &Path,
    bar: &ProgressBar,
) -> Result<Vec<EpisodeRecord>> {
    let task = HockeyTask::embedded()?;
    let initial = task.initial_policy(args.position_std, args.velocity_std);
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", items.join(", "))
    };
    let depth = args.state_source == StateSource::Depth;
    let state = dir.join("state");
    let resuming = args.resume.is_some();
    if !resuming {
        // A fresh run: the state of an earlier run in this directory must not be resumed.
        if state.exists() {
            std::fs::remove_dir_all(&state)
                .with_context(|| format!("removing the old {}", state.display()))?;
        }
        std::fs::create_dir_all(&state).with_context(|| format!("creating {}", state.display()))?;
        let command: Vec<String> = std::env::args().collect();
        std::fs::write(
            state.join("command.json"),
            serde_json::to_string_pretty(&command)?,
        )?;
    }
    let absolute = |path: &Path| std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    let node_params = args.node_params.as_deref().map(absolute);
    let ros = |rules: &[String]| {
        let mut all = vec!["--ros-args".to_owned()];
        if let Some(file) = &node_params {
            all.extend(["--params-file".to_owned(), file.display().to_string()]);
        }
        all.extend(rules.iter().cloned());
        all
    };
    let p = |rule: String| ["-p".to_owned(), rule];
    let mut learner_rules: Vec<String> = [
        p(format!("algorithm:={}", algorithm.name())),
        p(format!("seed:={seed}")),
        p(format!("initial_mean:={}", list(&initial.mean))),
        p(format!("initial_std:={}", list(&initial.std))),
        p(format!("option_spread:={:?}", initial.option_spread)),
        p("use_sim_time:=true".into()),
        p(format!(
            "checkpoint_dir:={}",
            absolute(&state.join("learner")).display()
        )),
    ]
    .concat();
    learner_rules.extend(parameter_overrides("hireps", config)?);
    if algorithm == Algorithm::ModelBased {
        let model = load_model_config(args.run.model_config.as_deref(), task.model_config())?;
        learner_rules.extend(parameter_overrides("model", &model)?);
    }
    let mut manager_rules = [
        p(format!("episodes:={}", args.episodes)),
        p(format!("seed:={seed}")),
        p("use_sim_time:=true".into()),
        p(format!(
            "progress_file:={}",
            absolute(&state.join("episode_manager.json")).display()
        )),
        p(format!(
            "results_file:={}",
            absolute(&state.join("episode_results.jsonl")).display()
        )),
    ]
    .concat();
    if args.target_start == TargetStart::Fixed {
        let [x, y] = task.world().config().scene.target_start_mean_xy_m;
        manager_rules.extend(p("target_start:=fixed".into()));
        manager_rules.extend(p(format!("fixed_target_start_xy_m:=[{x:?}, {y:?}]")));
    }
    if !depth {
        for puck in ["target_puck", "control_puck"] {
            manager_rules.extend([
                "-r".into(),
                format!("/puck_tracker/{puck}:=/simulator/{puck}"),
            ]);
        }
    }
    let plan = node_set::NodeSetPlan {
        args: [
            ("simulator", ros(&p(format!("publish_depth:={depth}")))),
            (
                "dmp_executor",
                ros(&[
                    p("use_sim_time:=true".into()),
                    // The run's own latch: a stop engaged during it holds across executor
                    // restarts, and a fresh run (which removes DIR/state) starts released.
                    p(format!(
                        "safety_stop_file:={}",
                        absolute(&state.join("dmp_executor.safety_stop")).display()
                    )),
                ]
                .concat()),
            ),
            ("learner", ros(&learner_rules)),
            ("puck_tracker", ros(&p("use_sim_time:=true".into()))),
            ("episode_manager", ros(&manager_rules)),
        ]
        .into_iter()
        .collect(),
        episodes: args.episodes,
        log_dir: dir.join("logs"),
        respawn: !args.no_respawn,
        journal: state.join("results.jsonl"),
        resume: resuming,
        manager_results: state.join("episode_results.jsonl"),
    };
    let started = std::time::Instant::now();
    let run = node_set::run(&plan, bar, args.record.as_deref())?;
    bar.finish();
    let total = started.elapsed().as_secs_f64();
    println!(
        "{} episodes over DDS in {total:.1} s ({:.1} episodes/s)",
        args.episodes,
        args.episodes as f64 / total
    );
    if let Some((episode, reason)) = run.invalid.first() {
        eprintln!(
            "{} invalid episodes were not given to the learner; the first: episode {episode}: {reason}",
            run.invalid.len()
        );
    }
    for (name, restarts) in run.restarts.iter().filter(|(_, n)| *n > 0) {
        eprintln!("node {name} was restarted {restarts} times");
    }
    write_run(
        dir,
        &format!("hockey, {}, seed {seed}, over DDS", algorithm.name()),
        &run.records,
        &HOCKEY_COLUMNS,
        hockey_columns,
    )?;
    // The pucks' paths of the first, middle and last episodes, replayed in the simulator library
    // from their reset seeds and primitives (the world is deterministic: the same strikes).
    let mut replay = HockeyTask::embedded()?;
    let count = run.records.len();
    let mut pictures = Vec::new();
    for i in [0, count / 2, count.saturating_sub(1)] {
        let (Some(record), Some(&reset_seed)) = (run.records.get(i), run.reset_seeds.get(i)) else {
            continue;
        };
        let start = replay.world().target_start_from_seed(reset_seed);
        replay.start_episode(start);
        for omega in &record.sample.omegas {
            replay.strike(omega)?;
        }
        pictures.push((
            format!(
                "episode {}: reward {:.2} (zone {})",
                record.episode,
                record.sample.total_reward(),
                record.sample.final_reward
            ),
            replay.strikes().iter().map(|s| s.paths.clone()).collect(),
        ));
    }
    report::plot_episodes_top_down(
        &dir.join("episodes-top-down.svg"),
        &replay.zones(),
        &pictures,
    )?;
    Ok(run.records)
}

fn train(args: &TrainArgs) -> Result<()> {
    if let Some(dir) = &args.resume {
        let saved = dir.join("state").join("command.json");
        let text = std::fs::read_to_string(&saved)
            .with_context(|| format!("reading {} (was DIR trained over DDS?)", saved.display()))?;
        let command: Vec<String> = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a saved command line", saved.display()))?;
        let Command::Train(mut original) = Cli::try_parse_from(&command)?.command else {
            bail!("{}: not a `hockey train` command line", saved.display());
        };
        if original.run.compare {
            bail!(
                "--resume continues single runs; {} was a --compare",
                dir.display()
            );
        }
        original.out = dir.clone();
        original.resume = Some(dir.clone());
        println!("resuming: {}", command.join(" "));
        return train_run(&original);
    }
    train_run(args)
}

/// Runs `hockey train` as its flags say (`--resume` already resolved to the saved flags).
fn train_run(args: &TrainArgs) -> Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let config = load_learner_config(args.run.learner_config.as_deref(), HirepsConfig::hockey())?;
    run_or_compare(
        &args.run,
        &args.out,
        "hockey",
        args.episodes,
        (&Algorithm::ALL, args.in_process),
        |algorithm, seed, dir, bar, evaluate| {
            if args.in_process {
                train_hockey_run(args, algorithm, seed, &config, dir, bar, evaluate)
            } else {
                let records = train_hockey_over_dds(args, algorithm, seed, &config, dir, bar)?;
                Ok(summary_of(algorithm, seed, &records, vec![]))
            }
        },
    )
}

fn evaluate(args: &EvaluateArgs) -> Result<()> {
    let mut task = HockeyTask::embedded()?;
    task.set_target_start(args.target_start);
    if args.print_heldout_starts {
        let starts: Vec<[f64; 2]> = (0..training::HELDOUT_EPISODES)
            .map(|i| {
                task.episode_start(&mut episode_manager::episode_rng(training::HELDOUT_SEED, i))
            })
            .collect();
        println!("{}", serde_json::to_string(&starts)?);
        return Ok(());
    }
    if args.print_demonstration {
        println!(
            "{}",
            serde_json::to_string(&task.demonstration_omega().to_vec())?
        );
        return Ok(());
    }
    let stdin = std::io::stdin();
    hockey::evaluate::evaluate_stream(&mut task, stdin.lock(), std::io::stdout().lock())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
