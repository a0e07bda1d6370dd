//! `hockey train` over DDS: the five nodes as child processes ([`crate::node_set`]), their
//! launch plan typed here, the results read back over DDS and the same files written as in
//! process.

use std::path::Path;

use anyhow::{Context, Result};
use episode_loop::EpisodeRecord;
use hockey_msgs::msg::EpisodeResult;
use indicatif::ProgressBar;
use learner::HirepsConfig;

use super::{
    HOCKEY_COLUMNS, LATEST_PICTURE, TrainArgs, hockey_columns, picture_title, write_latest_picture,
};
use crate::Algorithm;
use crate::commands::{load_model_config, write_run};
use crate::hockey::{HockeyTask, StateSource, TargetStart};
use crate::node_set::{self, NodeLaunch, NodeName};
use crate::report::{self, StrikePaths};
use ros_common::ParamValue;

/// The pucks' paths of an episode run over DDS, replayed in the simulator library from its
/// reset seed and primitives (the world is deterministic: the same strikes); `task` has the
/// run's target start.
fn replay(task: &mut HockeyTask, reset_seed: u64, omegas: &[Vec<f64>]) -> Result<Vec<StrikePaths>> {
    let start = task.episode_start_from_seed(reset_seed);
    task.start_episode(start);
    for omega in omegas {
        task.strike(omega)?;
    }
    Ok(task.strikes().iter().map(|s| s.paths.clone()).collect())
}

/// A count or seed as a ROS 2 integer parameter (an i64).
fn integer_param(value: u64, what: &str) -> Result<ParamValue> {
    let value = i64::try_from(value).with_context(|| format!("{what} exceeds a ROS 2 integer"))?;
    Ok(ParamValue::Integer(value))
}

/// Trains hockey over DDS: the five nodes as child processes, results read back over DDS,
/// the same files written as in process.
pub(super) fn run(
    args: &TrainArgs,
    algorithm: Algorithm,
    seed: u64,
    config: &HirepsConfig,
    dir: &Path,
    bar: &ProgressBar,
) -> Result<Vec<EpisodeRecord>> {
    let mut task = HockeyTask::embedded()?;
    task.set_target_start(args.target_start);
    let initial = args.initial_policy(&mut task)?;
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
    let path = |path: &Path| ParamValue::String(absolute(path).display().to_string());
    let launch = || NodeLaunch {
        params_file: args.node_params.as_deref().map(absolute),
        ..NodeLaunch::default()
    };
    let sim_time = || launch().param("use_sim_time", ParamValue::Bool(true));
    let mut learner = sim_time()
        .param("algorithm", ParamValue::String(algorithm.name().into()))
        .param("seed", integer_param(seed, "the seed")?)
        .param(
            "initial_mean",
            ParamValue::DoubleArray(initial.mean.clone()),
        )
        .param("initial_std", ParamValue::DoubleArray(initial.std.clone()))
        .param("option_spread", ParamValue::Double(initial.option_spread))
        .param("checkpoint_dir", path(&state.join("learner")))
        .param_group("hireps", config)?;
    if let Some(covariance) = &initial.covariance {
        learner = learner.param(
            "initial_covariance",
            ParamValue::DoubleArray(covariance.clone()),
        );
    }
    if algorithm == Algorithm::ModelBased {
        let model = load_model_config(args.run.model_config.as_deref(), task.model_config())?;
        learner = learner.param_group("model", &model)?;
    }
    let mut manager = sim_time()
        .param("episodes", integer_param(args.episodes, "--episodes")?)
        .param("seed", integer_param(seed, "the seed")?)
        .param("progress_file", path(&state.join("episode_manager.json")))
        .param("results_file", path(&state.join("episode_results.jsonl")));
    if args.target_start == TargetStart::Fixed {
        let [x, y] = task.world().config().scene.target_start_mean_xy_m;
        manager = manager
            .param("target_start", ParamValue::String("fixed".into()))
            .param(
                "fixed_target_start_xy_m",
                ParamValue::DoubleArray(vec![x, y]),
            );
    }
    if !depth {
        for puck in ["target_puck", "control_puck"] {
            manager = manager.remap(
                format!("/puck_tracker/{puck}"),
                format!("/simulator/{puck}"),
            );
        }
    }
    let plan = node_set::NodeSetPlan {
        nodes: [
            (
                NodeName::Simulator,
                launch().param("publish_depth", ParamValue::Bool(depth)),
            ),
            (
                NodeName::DmpExecutor,
                // The run's own latch: a stop engaged during it holds across executor
                // restarts, and a fresh run (which removes DIR/state) starts released.
                sim_time().param(
                    "safety_stop_file",
                    path(&state.join("dmp_executor.safety_stop")),
                ),
            ),
            (NodeName::Learner, learner),
            (NodeName::PuckTracker, sim_time()),
            (NodeName::EpisodeManager, manager),
            // The robot and the game for RViz and Foxglove, stamped in the simulator's time
            // (tf2 drops static transforms stamped in another clock).
            (NodeName::StatePublisher, sim_time()),
            (NodeName::GameMarkers, sim_time()),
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
    // After every update, the episode that triggered it, as in process.
    let mut live = HockeyTask::embedded()?;
    live.set_target_start(args.target_start);
    let mut on_update = |result: &EpisodeResult| {
        let sample = learner::msg::episode_sample(result);
        let drawn = replay(&mut live, result.seed, &sample.omegas).and_then(|strikes| {
            let title = picture_title(result.episode, &sample);
            write_latest_picture(dir, &live.zones(), (title, strikes))
        });
        if let Err(e) = drawn {
            bar.println(format!(
                "could not write {}: {e:#}",
                dir.join(LATEST_PICTURE).display()
            ));
        }
    };
    let started = std::time::Instant::now();
    let run = node_set::run(&plan, bar, args.record.as_deref(), &mut on_update)?;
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
    // The pucks' paths of the first, middle and last episodes.
    let count = run.records.len();
    let mut pictures = Vec::new();
    for i in [0, count / 2, count.saturating_sub(1)] {
        let (Some(record), Some(&reset_seed)) = (run.records.get(i), run.reset_seeds.get(i)) else {
            continue;
        };
        let strikes = replay(&mut task, reset_seed, &record.sample.omegas)?;
        pictures.push((picture_title(record.episode, &record.sample), strikes));
    }
    report::plot_episodes_top_down(&dir.join("episodes-top-down.svg"), &task.zones(), &pictures)?;
    Ok(run.records)
}
