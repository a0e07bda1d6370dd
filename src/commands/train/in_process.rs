//! `hockey train --in-process`: the simulator library driven directly, no ROS graph.

use std::path::Path;

use anyhow::Result;
use episode_loop::EpisodeRecord;
use episode_loop::Task;
use indicatif::ProgressBar;
use learner::{HirepsConfig, Learner};

use super::{
    HOCKEY_COLUMNS, LATEST_PICTURE, TrainArgs, hockey_columns, picture_title, write_latest_picture,
};
use crate::Algorithm;
use crate::commands::{load_model_config, summary_of, write_run};
use crate::hockey::{HockeyTask, StateSource};
use crate::report::{self, StrikePaths};
use crate::training::{self, RunSummary};

/// Trains hockey in process, with `--workers` copies of the world playing each batch's episodes
/// at once; the first, middle and last episodes get their puck paths drawn, and the episode of
/// every update is drawn to [`LATEST_PICTURE`] as it happens.
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    args: &TrainArgs,
    algorithm: Algorithm,
    seed: u64,
    config: &HirepsConfig,
    dir: &Path,
    bar: &ProgressBar,
    evaluate: bool,
) -> Result<RunSummary> {
    let episodes = args.episodes;
    let world = || -> Result<HockeyTask> {
        let mut task = HockeyTask::embedded()?;
        task.set_target_start(args.target_start);
        if args.state_source == StateSource::Depth {
            task.use_depth_camera()?;
        }
        Ok(task)
    };
    let mut tasks = (0..args.workers)
        .map(|_| world())
        .collect::<Result<Vec<_>>>()?;
    let zones = tasks[0].zones();
    let picked = [0, episodes / 2, episodes.saturating_sub(1)];
    let mut pictures: Vec<(String, Vec<StrikePaths>)> = Vec::new();
    std::fs::create_dir_all(dir)?;
    let mut keep = |paths: &Vec<StrikePaths>, r: &EpisodeRecord| -> Result<()> {
        let picture = || (picture_title(r.episode, &r.sample), paths.clone());
        if picked.contains(&r.episode) {
            pictures.push(picture());
        }
        // After every update, the episode that triggered it.
        if r.update.is_some() {
            write_latest_picture(dir, &zones, picture())?;
        }
        Ok(())
    };
    let started = std::time::Instant::now();
    let initial = args.initial_policy(&mut tasks[0])?;
    let model = load_model_config(args.run.model_config.as_deref(), tasks[0].model_config())?;
    let shape = tasks[0].shape();
    let mut learner = Learner::new(algorithm, config, &model, shape, &initial, seed)?;
    // The mean policy's held-out episodes run in a world of their own (ground truth).
    let mut heldout_task = HockeyTask::embedded()?;
    heldout_task.set_target_start(args.target_start);
    let (records, heldout) = training::learn_and_evaluate(
        &mut tasks,
        &mut heldout_task,
        &mut learner,
        evaluate,
        seed,
        episodes,
        bar,
        |t: &HockeyTask| -> Vec<StrikePaths> {
            t.strikes().iter().map(|s| s.paths.clone()).collect()
        },
        |paths, r| {
            if let Err(e) = keep(paths, r) {
                eprintln!(
                    "could not write {}: {e:#}",
                    dir.join(LATEST_PICTURE).display()
                );
            }
        },
    )?;
    let physics: f64 = tasks.iter().map(|t| t.physics_time().as_secs_f64()).sum();
    let total = started.elapsed().as_secs_f64();
    let rate = episodes as f64 / total;
    match tasks.len() {
        1 => println!(
            "{episodes} episodes in {total:.1} s ({rate:.1} episodes/s); physics {physics:.1} s; everything else adds {:.1}%",
            100.0 * (total - physics) / physics
        ),
        workers => println!(
            "{episodes} episodes in {total:.1} s ({rate:.1} episodes/s) on {workers} workers; physics {physics:.1} s over them"
        ),
    }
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
