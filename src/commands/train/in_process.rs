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

/// Trains hockey in process; the first, middle and last episodes get their puck paths drawn, and
/// the episode of every update is drawn to [`LATEST_PICTURE`] as it happens.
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
    let mut task = HockeyTask::embedded()?;
    task.set_target_start(args.target_start);
    if args.state_source == StateSource::Depth {
        task.use_depth_camera()?;
    }
    let picked = [0, episodes / 2, episodes.saturating_sub(1)];
    let mut pictures: Vec<(String, Vec<StrikePaths>)> = Vec::new();
    std::fs::create_dir_all(dir)?;
    let mut keep = |inner: &HockeyTask, r: &EpisodeRecord| -> Result<()> {
        let picture = || {
            (
                picture_title(r.episode, &r.sample),
                inner.strikes().iter().map(|s| s.paths.clone()).collect(),
            )
        };
        if picked.contains(&r.episode) {
            pictures.push(picture());
        }
        // After every update, the episode that triggered it.
        if r.update.is_some() {
            write_latest_picture(dir, &inner.zones(), picture())?;
        }
        Ok(())
    };
    let started = std::time::Instant::now();
    let initial = args.initial_policy(&mut task)?;
    let model = load_model_config(args.run.model_config.as_deref(), task.model_config())?;
    let mut learner = Learner::new(algorithm, config, &model, task.shape(), &initial, seed)?;
    // The mean policy's held-out episodes run in a world of their own (ground truth).
    let mut heldout_task = HockeyTask::embedded()?;
    heldout_task.set_target_start(args.target_start);
    let (records, heldout) = training::learn_and_evaluate(
        &mut task,
        &mut heldout_task,
        &mut learner,
        evaluate,
        seed,
        episodes,
        bar,
        |t, r| {
            if let Err(e) = keep(t, r) {
                eprintln!(
                    "could not write {}: {e:#}",
                    dir.join(LATEST_PICTURE).display()
                );
            }
        },
    )?;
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
