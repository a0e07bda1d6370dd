//! Learning runs shared by the subcommands: one run with a progress bar, many seeds of two
//! algorithms compared, and the summary files.

use crate::Algorithm;
use crate::report::{self, Curve, mean_std};
use anyhow::{Context, Result, bail};
use episode_loop::{BatchPolicy, EpisodeError, EpisodeRecord, Outcome, Policy, Task, TrainingLog};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use learner::Learner;
use learner::{Decision, EpisodeSample, HealthReport};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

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

/// The mean policy's held-out reward by budget (episodes seen); `None` where it could not be
/// played.
pub type HeldoutRewards = Vec<(usize, Option<f64>)>;

/// Trains `learner` on `tasks` with run seed `seed`, the episodes of each batch played at once,
/// one per task (the same episodes for any number of tasks, [`episode_loop::train_batched`]),
/// and with `evaluate` also the mean policy's held-out reward at every budget of [`budgets`],
/// played in `heldout` (a world of its own, so the run's episodes are those of a run without
/// it). `inspect` sees what `capture` kept of the task after every valid episode. Returns the
/// records and the held-out rewards by budget.
#[allow(clippy::too_many_arguments)]
pub fn learn_and_evaluate<T: Task + Send, H: Task + Sync, C: Send>(
    tasks: &mut [T],
    heldout: &mut H,
    learner: &mut Learner,
    evaluate: bool,
    seed: u64,
    episodes: u64,
    bar: &ProgressBar,
    capture: impl Fn(&T) -> C + Sync,
    mut inspect: impl FnMut(&C, &EpisodeRecord),
) -> Result<(Vec<EpisodeRecord>, HeldoutRewards)> {
    let mut line = ProgressLine::new(bar, learner.config().episodes_per_iteration);
    let budgets = if evaluate { budgets(episodes) } else { vec![] };
    let mut evaluated = Evaluated::new(learner, budgets, |l| heldout_reward(heldout, l));
    let log = episode_loop::train_batched(
        tasks,
        &mut evaluated,
        seed,
        episodes,
        capture,
        |captured, outcome| {
            if let Outcome::Valid(r) = outcome {
                inspect(captured, r);
                line.episode(r);
            }
        },
    )?;
    line.finish(&log);
    Ok((log.records, evaluated.heldout))
}

/// Trains `learner` on `task` with run seed `seed`, one episode after another; `inspect` sees
/// the task after every valid episode. The progress bar shows the mean reward over the last
/// `window` episodes.
pub fn learn<T: Task>(
    task: &mut T,
    learner: &mut dyn Policy,
    window: usize,
    seed: u64,
    episodes: u64,
    bar: &ProgressBar,
    mut inspect: impl FnMut(&T, &EpisodeRecord),
) -> Result<Vec<EpisodeRecord>> {
    let mut line = ProgressLine::new(bar, window);
    let log = episode_loop::train(task, learner, seed, episodes, |task, outcome| {
        if let Outcome::Valid(r) = outcome {
            inspect(task, r);
            line.episode(r);
        }
    })?;
    line.finish(&log);
    Ok(log.records)
}

/// A run's progress bar: valid episodes counted, and at every update the mean reward of the
/// last `window` episodes and the update's largest KL.
struct ProgressLine<'a> {
    bar: &'a ProgressBar,
    window: usize,
    recent: Vec<f64>,
}

impl<'a> ProgressLine<'a> {
    fn new(bar: &'a ProgressBar, window: usize) -> Self {
        Self {
            bar,
            window,
            recent: Vec::new(),
        }
    }

    fn episode(&mut self, r: &EpisodeRecord) {
        self.recent.push(r.sample.total_reward());
        self.bar.inc(1);
        if let Some(h) = &r.update {
            let tail = &self.recent[self.recent.len().saturating_sub(self.window)..];
            self.bar.set_message(format!(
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
    }

    /// Ends the bar; says how many episodes were invalid, and the first one's reason.
    fn finish(self, log: &TrainingLog) {
        self.bar.finish();
        if let Some(first) = log.invalid.first() {
            eprintln!(
                "{} invalid episodes were not given to the learner; the first: episode {}: {}",
                log.invalid.len(),
                first.episode,
                first.reason
            );
        }
    }
}

/// Budgets (valid episodes) at which `--compare` reports (those within the run, and its end).
pub const BUDGETS: [usize; 4] = [300, 500, 1000, 1500];
/// Held-out starts the mean policy is evaluated on at every budget.
pub const HELDOUT_EPISODES: u64 = 100;
/// Run seed of the held-out starts: the same for every run, algorithm and seed.
pub const HELDOUT_SEED: u64 = 0x0048_454c_444f_5554;

/// The policy without exploration, as a [`Policy`] of the episode loop: what a learner has
/// learnt, measured apart from the noise its exploration adds to the training reward.
pub struct MeanPolicy<'a> {
    learner: &'a Learner,
    /// The episodic baseline's decision of the current episode.
    episode_draw: Option<Decision>,
}

impl<'a> MeanPolicy<'a> {
    /// The mean policy of `learner`.
    pub fn new(learner: &'a Learner) -> Self {
        Self {
            learner,
            episode_draw: None,
        }
    }
}

impl Policy for MeanPolicy<'_> {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        Ok(self
            .learner
            .mean_decision(k, state, &mut self.episode_draw)?)
    }

    fn record(&mut self, _: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        Ok(None)
    }
}

/// Mean return of `learner`'s mean policy on [`HELDOUT_EPISODES`] held-out episodes of `task`
/// (their worlds drawn from [`HELDOUT_SEED`]); episodes that fail are left out, and `None`
/// when all do.
pub fn heldout_reward<T: Task>(task: &mut T, learner: &Learner) -> Option<f64> {
    let mut policy = MeanPolicy::new(learner);
    let returns: Vec<f64> = (0..HELDOUT_EPISODES)
        .filter_map(|i| {
            let mut rng = episode_loop::episode_rng(HELDOUT_SEED, i);
            episode_loop::play_episode(task, &mut policy, &mut rng)
                .ok()
                .map(|e| e.total_reward())
        })
        .collect();
    (!returns.is_empty()).then(|| returns.iter().sum::<f64>() / returns.len() as f64)
}

/// A learner that evaluates its mean policy whenever the number of recorded episodes reaches
/// one of `budgets` (the evaluation runs on its own task and draws nothing from the learner,
/// so the training run is the same with or without it).
pub struct Evaluated<'a, E> {
    learner: &'a mut Learner,
    recorded: usize,
    budgets: Vec<usize>,
    evaluate: E,
    /// (budget, mean-policy reward) so far.
    pub heldout: Vec<(usize, Option<f64>)>,
}

impl<'a, E: FnMut(&Learner) -> Option<f64>> Evaluated<'a, E> {
    /// Wraps `learner`; `evaluate` measures its mean policy at each of `budgets`.
    pub fn new(learner: &'a mut Learner, budgets: Vec<usize>, evaluate: E) -> Self {
        Self {
            learner,
            recorded: 0,
            budgets,
            evaluate,
            heldout: Vec::new(),
        }
    }
}

impl<E: FnMut(&Learner) -> Option<f64> + Sync> BatchPolicy for Evaluated<'_, E> {
    type Draws = <Learner as BatchPolicy>::Draws;

    fn draw_episode(&mut self) -> Self::Draws {
        self.learner.draw_episode()
    }

    fn decide_drawn(
        &self,
        k: usize,
        state: &[f64],
        draws: &mut Self::Draws,
    ) -> Result<Decision, EpisodeError> {
        Ok(self.learner.decide_drawn(k, state, draws)?)
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        let report = self.learner.record(episode)?;
        self.recorded += 1;
        if self.budgets.contains(&self.recorded) {
            let reward = (self.evaluate)(self.learner);
            self.heldout.push((self.recorded, reward));
        }
        Ok(report)
    }

    fn episodes_until_update(&self) -> usize {
        self.learner.episodes_until_update()
    }
}

/// The budgets a run of `episodes` episodes reports at: [`BUDGETS`] within it, and its end.
pub fn budgets(episodes: u64) -> Vec<usize> {
    let end = episodes as usize;
    let mut b: Vec<usize> = BUDGETS.iter().copied().filter(|b| *b < end).collect();
    b.push(end);
    b
}

/// What one run of a comparison produced.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The algorithm's (or peer's) name.
    pub label: String,
    /// The run's seed.
    pub seed: u64,
    /// Total reward of every valid episode, in order (the exploring policy's).
    pub rewards: Vec<f64>,
    /// (budget, mean-policy reward on the held-out starts), if measured.
    pub heldout: Vec<(usize, Option<f64>)>,
}

impl RunSummary {
    /// The exploring reward at `budget`: the mean of the [`TAIL_EPISODES`] episodes up to it.
    pub fn exploring_reward(&self, budget: usize) -> Option<f64> {
        let end = budget.min(self.rewards.len());
        (end == budget).then(|| {
            let tail = &self.rewards[end.saturating_sub(TAIL_EPISODES)..end];
            tail.iter().sum::<f64>() / tail.len().max(1) as f64
        })
    }

    /// The exploring reward at the run's end: the mean of its last [`TAIL_EPISODES`] episodes.
    pub fn final_reward(&self) -> f64 {
        let tail = &self.rewards[self.rewards.len().saturating_sub(TAIL_EPISODES)..];
        tail.iter().sum::<f64>() / tail.len().max(1) as f64
    }

    /// The mean policy's held-out reward at `budget`, if it was measured there.
    pub fn heldout_reward(&self, budget: usize) -> Option<f64> {
        self.heldout
            .iter()
            .find(|(b, _)| *b == budget)
            .and_then(|(_, r)| *r)
    }
}

/// One row of `budgets.csv`: a run's rewards at one budget.
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetRow {
    /// The algorithm's (or peer's) name.
    pub label: String,
    /// The run's seed.
    pub seed: u64,
    /// Valid episodes.
    pub budget: usize,
    /// Mean total reward of the 100 training episodes up to the budget.
    pub exploring: f64,
    /// The mean policy's reward on the held-out starts, if measured.
    pub mean_policy: Option<f64>,
}

/// Reads the rows of a `budgets.csv` (`label,seed,budget,exploring_reward,mean_policy_reward`),
/// e.g. a peer optimiser's written by `scripts/peers.py`, as summaries (rewards only at the
/// budgets: enough for the tables, not for the curves).
pub fn read_budget_rows(path: &Path) -> Result<Vec<BudgetRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let at = || format!("{} line {}", path.display(), i + 1);
        let fields: Vec<&str> = line.split(',').collect();
        let [label, seed, budget, exploring, mean_policy] = fields[..] else {
            bail!("{}: expected 5 fields, found {}", at(), fields.len());
        };
        let number = |name: &str, text: &str| -> Result<f64> {
            text.trim()
                .parse::<f64>()
                .with_context(|| format!("{}: {name} {text:?} is not a number", at()))
        };
        rows.push(BudgetRow {
            label: label.to_string(),
            seed: seed
                .trim()
                .parse()
                .with_context(|| format!("{}: seed {seed:?}", at()))?,
            budget: budget
                .trim()
                .parse()
                .with_context(|| format!("{}: budget {budget:?}", at()))?,
            exploring: number("exploring_reward", exploring)?,
            mean_policy: if mean_policy.trim().is_empty() {
                None
            } else {
                Some(number("mean_policy_reward", mean_policy)?)
            },
        });
    }
    Ok(rows)
}

/// One cell of a comparison table: mean ± sd over seeds and the worst seed.
fn cell(values: &[f64]) -> String {
    if values.is_empty() {
        return "–".into();
    }
    let (m, s) = mean_std(values);
    let worst = values.iter().copied().fold(f64::INFINITY, f64::min);
    format!("{m:.2} ± {s:.2} ({worst:.2})")
}

/// Runs every algorithm of `algorithms` over `seeds` consecutive seeds from `first_seed`, `jobs`
/// runs at a time (each run is independent and seeded, so the results are those of a
/// sequential run), and writes into `out`: `summary.csv` (`algorithm,seed,final_reward`: the
/// last [`TAIL_EPISODES`] episodes), `budgets.csv` (per budget the exploring and the mean-policy
/// reward), `learning-curve.svg` (mean ± sd band per algorithm) and `table.md`, which is also
/// printed. `peer` rows (a `budgets.csv` of another optimiser) join the tables.
#[allow(clippy::too_many_arguments)]
pub fn compare(
    out: &Path,
    task_name: &str,
    algorithms: &[Algorithm],
    first_seed: u64,
    seeds: u64,
    episodes: u64,
    jobs: usize,
    peer: Option<&Path>,
    run: impl Fn(Algorithm, u64, &ProgressBar) -> Result<RunSummary> + Sync,
) -> Result<Vec<RunSummary>> {
    // Read first: a missing or malformed peer file should stop the run before hours of work.
    let peer_rows = peer.map(read_budget_rows).transpose()?.unwrap_or_default();
    let work: Vec<(Algorithm, u64)> = algorithms
        .iter()
        .flat_map(|a| (first_seed..first_seed + seeds).map(move |s| (*a, s)))
        .collect();
    let bars = MultiProgress::new();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunSummary>>>> =
        Mutex::new((0..work.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, work.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&(algorithm, seed)) = work.get(i) else {
                        break;
                    };
                    let bar = bars.add(progress(
                        episodes,
                        &format!("{task_name} {} seed {seed}", algorithm.name()),
                    ));
                    let result = run(algorithm, seed, &bar);
                    bars.remove(&bar);
                    results.lock().expect("a run panicked")[i] = Some(result);
                }
            });
        }
    });
    let summaries: Vec<RunSummary> = results
        .into_inner()
        .expect("a run panicked")
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(anyhow::anyhow!("a run did not finish"))))
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let budgets = budgets(episodes);
    let mut summary = String::from("algorithm,seed,final_reward\n");
    let mut rows = String::from("algorithm,seed,budget,exploring_reward,mean_policy_reward\n");
    let mut table_rows: Vec<BudgetRow> = Vec::new();
    for s in &summaries {
        summary.push_str(&format!("{},{},{}\n", s.label, s.seed, s.final_reward()));
        for &b in &budgets {
            let Some(exploring) = s.exploring_reward(b) else {
                continue;
            };
            let heldout = s.heldout_reward(b);
            let heldout_text = heldout.map(|h| h.to_string()).unwrap_or_default();
            rows.push_str(&format!(
                "{},{},{b},{exploring},{heldout_text}\n",
                s.label, s.seed
            ));
            table_rows.push(BudgetRow {
                label: s.label.clone(),
                seed: s.seed,
                budget: b,
                exploring,
                mean_policy: heldout,
            });
        }
    }
    table_rows.extend(peer_rows);
    std::fs::write(out.join("summary.csv"), summary)?;
    std::fs::write(out.join("budgets.csv"), rows)?;
    let mut labels: Vec<String> = Vec::new();
    for row in &table_rows {
        if !labels.contains(&row.label) {
            labels.push(row.label.clone());
        }
    }
    let curves: Vec<Curve> = labels
        .iter()
        .filter_map(|label| {
            let runs: Vec<Vec<f64>> = summaries
                .iter()
                .filter(|s| &s.label == label)
                .map(|s| s.rewards.clone())
                .collect();
            (!runs.is_empty()).then(|| Curve::from_runs(label, &runs, 50))
        })
        .collect();
    report::plot_learning_curves(
        &out.join("learning-curve.svg"),
        &format!("{task_name}: exploring reward, mean ± sd over {seeds} seeds"),
        "reward",
        &curves,
    )?;
    let header: Vec<String> = budgets.iter().map(|b| format!("{b} episodes")).collect();
    let mut table = String::new();
    for (title, pick) in [
        (
            "exploring reward (the paper's measure: mean of the 100 episodes up to the budget)",
            0,
        ),
        ("mean policy on 100 held-out starts (no exploration)", 1),
    ] {
        table.push_str(&format!(
            "{task_name}, {title}; mean ± sd over seeds {first_seed}-{} (worst seed)\n\n",
            first_seed + seeds - 1
        ));
        table.push_str(&format!("| algorithm | {} |\n", header.join(" | ")));
        table.push_str(&format!("|---|{}\n", "---|".repeat(budgets.len())));
        for label in &labels {
            let cells: Vec<String> = budgets
                .iter()
                .map(|b| {
                    let values: Vec<f64> = table_rows
                        .iter()
                        .filter(|r| &r.label == label && r.budget == *b)
                        .filter_map(|r| {
                            if pick == 0 {
                                Some(r.exploring)
                            } else {
                                r.mean_policy
                            }
                        })
                        .collect();
                    cell(&values)
                })
                .collect();
            table.push_str(&format!("| {label} | {} |\n", cells.join(" | ")));
        }
        table.push('\n');
    }
    std::fs::write(out.join("table.md"), &table)?;
    print!("{table}");
    println!("wrote {}", out.display());
    Ok(summaries)
}
