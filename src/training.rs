//! Learning runs shared by the subcommands: one run with a progress bar, many seeds of two
//! algorithms compared, and the summary files.

use crate::Algorithm;
use crate::report::{self, Curve, mean_std};
use anyhow::{Context, Result};
use episode_manager::{EpisodeRecord, Outcome, Policy, Task};
use indicatif::{ProgressBar, ProgressStyle};
use learner::{Episodic, Hireps, HirepsConfig, InitialPolicy};
use std::path::Path;

/// Episodes at the end of a run over which its final reward is averaged.
pub const TAIL_EPISODES: usize = 100;

/// A progress bar labelled `label` for `total` episodes.
pub fn progress(total: u64, label: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>26} [{bar:30}] {pos}/{len} {elapsed} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// A fresh learner for `task`: time-indexed HiREPS on its K steps, or the episodic baseline
/// (one decision on the concatenated parameters), from the per-step `initial` policy.
pub fn new_learner<T: Task>(
    task: &T,
    algorithm: crate::Algorithm,
    config: &HirepsConfig,
    initial: &InitialPolicy,
    seed: u64,
) -> Result<Box<dyn Policy>> {
    let (config, shape) = (config.clone(), task.shape());
    Ok(match algorithm {
        crate::Algorithm::TimeIndexed => Box::new(Hireps::new(config, shape, initial, seed)?),
        crate::Algorithm::Episodic => Box::new(Episodic::new(config, shape, initial, seed)?),
    })
}

/// Trains `learner` on `task` with run seed `seed`; `inspect` sees the task after every valid
/// episode. The progress bar shows the mean reward over the last `window` episodes.
pub fn learn<T: Task>(
    task: &mut T,
    learner: &mut dyn Policy,
    window: usize,
    seed: u64,
    episodes: u64,
    bar: &ProgressBar,
    mut inspect: impl FnMut(&T, &EpisodeRecord),
) -> Result<Vec<EpisodeRecord>> {
    let mut recent = Vec::new();
    let log = episode_manager::train(task, learner, seed, episodes, |task, outcome| {
        let Outcome::Valid(r) = outcome else { return };
        inspect(task, r);
        recent.push(r.sample.total_reward());
        bar.inc(1);
        if let Some(h) = &r.update {
            let tail = &recent[recent.len().saturating_sub(window)..];
            bar.set_message(format!(
                "mean reward {:.2}, max KL {:.2}{}",
                tail.iter().sum::<f64>() / tail.len() as f64,
                h.kl.iter().copied().fold(0.0, f64::max),
                if h.applied {
                    ""
                } else {
                    " (update kept the old policy)"
                }
            ));
        }
    })?;
    bar.finish();
    if !log.invalid.is_empty() {
        eprintln!(
            "{} invalid episodes were not given to the learner; the first: episode {}: {}",
            log.invalid.len(),
            log.invalid[0].episode,
            log.invalid[0].reason
        );
    }
    Ok(log.records)
}

/// Mean total reward of the last [`TAIL_EPISODES`] episodes.
pub fn tail_mean(records: &[EpisodeRecord]) -> f64 {
    let tail = &records[records.len().saturating_sub(TAIL_EPISODES)..];
    tail.iter().map(|r| r.sample.total_reward()).sum::<f64>() / tail.len().max(1) as f64
}

/// Runs both algorithms over `seeds` consecutive seeds from `first_seed` with `run`, writes
/// `out/summary.csv` and `out/learning-curve.svg`, and prints a Markdown table.
pub fn compare(
    out: &Path,
    task_name: &str,
    first_seed: u64,
    seeds: u64,
    mut run: impl FnMut(Algorithm, u64) -> Result<Vec<EpisodeRecord>>,
) -> Result<Vec<(Algorithm, f64, f64)>> {
    let mut summary = String::from("algorithm,seed,final_reward\n");
    let mut curves = Vec::new();
    let mut table = Vec::new();
    for algorithm in [Algorithm::TimeIndexed, Algorithm::Episodic] {
        let mut runs = Vec::new();
        let mut finals = Vec::new();
        for seed in first_seed..first_seed + seeds {
            let records = run(algorithm, seed)?;
            let f = tail_mean(&records);
            summary.push_str(&format!("{},{seed},{f}\n", algorithm.name()));
            finals.push(f);
            runs.push(
                records
                    .iter()
                    .map(|r| r.sample.total_reward())
                    .collect::<Vec<_>>(),
            );
        }
        curves.push(Curve::from_runs(algorithm.name(), &runs, 50));
        let (m, s) = mean_std(&finals);
        table.push((algorithm, m, s));
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("summary.csv"), summary)?;
    report::plot_learning_curves(
        &out.join("learning-curve.svg"),
        &format!("{task_name}: mean and std over {seeds} seeds"),
        "reward",
        &curves,
    )?;
    println!(
        "| algorithm | mean reward of the last {TAIL_EPISODES} episodes (mean ± std over {seeds} seeds) |"
    );
    println!("|---|---|");
    for (algorithm, m, s) in &table {
        println!("| {} | {m:.3} ± {s:.3} |", algorithm.name());
    }
    println!("wrote {}", out.display());
    Ok(table)
}
