//! Training runs: episodes until enough are valid, each from its own random stream, the
//! invalid ones counted and skipped, resumable from a [`Progress`].

use serde::{Deserialize, Serialize};

use crate::{EpisodeError, EpisodeSample, HealthReport, Policy, Task, episode_rng, play_episode};

/// One row of a training run's log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// 0-based episode index.
    pub episode: u64,
    /// The episode as the learner saw it.
    pub sample: EpisodeSample,
    /// The health report if this episode triggered an update.
    pub update: Option<HealthReport>,
}

/// An episode that could not be completed: it is not given to the learner.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidEpisode {
    /// Its index (its world came from this index's random stream).
    pub episode: u64,
    /// What failed.
    pub reason: String,
}

/// What happened to one attempted episode, as [`train`] reports it.
#[derive(Debug, Clone, Copy)]
pub enum Outcome<'a> {
    /// Completed and given to the learner.
    Valid(&'a EpisodeRecord),
    /// Failed; not given to the learner.
    Invalid(&'a InvalidEpisode),
}

/// What a training run produced.
#[derive(Debug, Clone, Default)]
pub struct TrainingLog {
    /// The valid episodes, in order.
    pub records: Vec<EpisodeRecord>,
    /// The episodes that failed, in order.
    pub invalid: Vec<InvalidEpisode>,
}

/// Trains until `episodes` valid episodes have been recorded, with run seed `seed`. Episode
/// indices count every attempt, so an invalid episode's world is not replayed. `on_episode` sees
/// the task (so callers can look at what it recorded, e.g. puck paths) and each attempt's
/// outcome. A learner error (a malformed episode) stops the run; a task or policy failure only
/// invalidates its episode, until invalid episodes outnumber `episodes` (then the world is
/// assumed broken).
pub fn train<T: Task>(
    task: &mut T,
    policy: &mut dyn Policy,
    seed: u64,
    episodes: u64,
    on_episode: impl FnMut(&T, Outcome<'_>),
) -> Result<TrainingLog, EpisodeError> {
    train_from(
        task,
        policy,
        seed,
        episodes,
        Progress::default(),
        on_episode,
    )
}

/// Where a run stands: what a resumed run continues from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Progress {
    /// The index of the next episode to attempt.
    pub next_episode: u64,
    /// Valid episodes so far.
    pub valid: u64,
    /// Invalid episodes so far.
    pub invalid: u64,
}

/// [`train`] continuing from `progress` (of an interrupted run with the same seed): episode
/// indices, and so worlds, go on where they stopped; the log holds the new episodes only.
/// `on_episode` is called after each attempt, when the progress it could persist has moved on.
pub fn train_from<T: Task>(
    task: &mut T,
    policy: &mut dyn Policy,
    seed: u64,
    episodes: u64,
    progress: Progress,
    mut on_episode: impl FnMut(&T, Outcome<'_>),
) -> Result<TrainingLog, EpisodeError> {
    let mut ledger = Ledger::new(episodes, progress);
    while !ledger.done() {
        let episode = ledger.progress.next_episode;
        let mut rng = episode_rng(seed, episode);
        task.begin_episode(episode);
        ledger.progress.next_episode += 1;
        let outcome = play_episode(task, policy, &mut rng);
        let seen: &T = task;
        ledger.take(
            episode,
            outcome,
            |s| policy.record(s),
            seen,
            &mut on_episode,
        )?;
    }
    Ok(ledger.log)
}

/// A run's account of its attempts: where it stands and what it has logged, towards `episodes`
/// valid episodes.
pub(crate) struct Ledger {
    episodes: u64,
    pub(crate) progress: Progress,
    pub(crate) log: TrainingLog,
}

impl Ledger {
    /// A run of `episodes` valid episodes, continuing from `progress`.
    pub(crate) fn new(episodes: u64, progress: Progress) -> Self {
        let log = TrainingLog {
            records: Vec::with_capacity(episodes.saturating_sub(progress.valid) as usize),
            invalid: Vec::new(),
        };
        Self {
            episodes,
            progress,
            log,
        }
    }

    /// Whether enough episodes were valid.
    pub(crate) fn done(&self) -> bool {
        self.progress.valid >= self.episodes
    }

    /// Valid episodes still missing.
    pub(crate) fn missing(&self) -> u64 {
        self.episodes.saturating_sub(self.progress.valid)
    }

    /// Hands on the outcome of attempted episode `episode`: a valid one to `record` (the
    /// learner) and the log, an invalid one to the log alone, counting both; `on_episode` then
    /// sees it with `seen` (the task, or what was kept of it). A learner's refusal ends the run,
    /// and so do invalid episodes once they outnumber the run's episodes (and 10): the world is
    /// then broken.
    pub(crate) fn take<S>(
        &mut self,
        episode: u64,
        outcome: Result<EpisodeSample, EpisodeError>,
        record: impl FnOnce(EpisodeSample) -> Result<Option<HealthReport>, EpisodeError>,
        seen: &S,
        on_episode: &mut impl FnMut(&S, Outcome<'_>),
    ) -> Result<(), EpisodeError> {
        match outcome {
            Ok(sample) => {
                let update = record(sample.clone())?;
                let record = EpisodeRecord {
                    episode,
                    sample,
                    update,
                };
                self.progress.valid += 1;
                on_episode(seen, Outcome::Valid(&record));
                self.log.records.push(record);
            }
            Err(e) if e.invalidates_episode_only() => {
                let invalid = InvalidEpisode {
                    episode,
                    reason: e.to_string(),
                };
                self.progress.invalid += 1;
                on_episode(seen, Outcome::Invalid(&invalid));
                self.log.invalid.push(invalid);
                if self.progress.invalid > self.episodes.max(10) {
                    return Err(e);
                }
            }
            Err(other) => return Err(other),
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use rand::Rng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::{Decision, ProblemShape, TaskError, Transition};

    /// Two steps on a line: the start is drawn, omega moves the point; episodes listed in
    /// `failing` lose their second step.
    pub(crate) struct Line {
        position: f64,
        episode: u64,
        failing: Vec<u64>,
    }

    impl Line {
        pub(crate) fn failing(failing: Vec<u64>) -> Self {
            Self {
                position: 0.0,
                episode: 0,
                failing,
            }
        }
    }

    impl Task for Line {
        fn shape(&self) -> ProblemShape {
            ProblemShape {
                steps: 2,
                state_dim: 1,
                omega_dim: 1,
            }
        }

        fn begin_episode(&mut self, episode: u64) {
            self.episode = episode;
        }

        fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
            self.position = rng.random();
            Ok(vec![self.position])
        }

        fn step(&mut self, k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
            if k == 1 && self.failing.contains(&self.episode) {
                return Err(TaskError::world("the line broke"));
            }
            self.position += omega[0];
            Ok(Transition {
                reward: -omega[0].abs(),
                next_state: vec![self.position],
            })
        }

        fn final_reward(&self, final_state: &[f64]) -> f64 {
            -(final_state[0] - 1.0).abs()
        }
    }

    /// Steps halfway to 1; refuses to record after `refuse_after` episodes, as a learner
    /// refuses a malformed one.
    struct Halfway {
        recorded: usize,
        refuse_after: usize,
    }

    impl Halfway {
        fn new() -> Self {
            Self {
                recorded: 0,
                refuse_after: usize::MAX,
            }
        }
    }

    impl Policy for Halfway {
        fn decide(&mut self, _k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
            Ok(Decision {
                option: 0,
                omega: vec![(1.0 - state[0]) / 2.0],
            })
        }

        fn record(&mut self, _: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
            if self.recorded == self.refuse_after {
                return Err(EpisodeError::Learner("the episode is malformed".into()));
            }
            self.recorded += 1;
            Ok(None)
        }
    }

    pub(crate) fn indices(log: &TrainingLog) -> (Vec<u64>, Vec<u64>) {
        (
            log.records.iter().map(|r| r.episode).collect(),
            log.invalid.iter().map(|i| i.episode).collect(),
        )
    }

    #[test]
    fn an_invalid_episode_is_counted_and_its_world_not_replayed() {
        let mut task = Line::failing(vec![1, 2]);
        let mut outcomes = Vec::new();
        let log = train(&mut task, &mut Halfway::new(), 9, 3, |_, outcome| {
            outcomes.push(matches!(outcome, Outcome::Valid(_)));
        })
        .unwrap();
        assert_eq!(indices(&log), (vec![0, 3, 4], vec![1, 2]));
        assert_eq!(outcomes, [true, false, false, true, true]);
        assert_eq!(log.invalid[0].reason, "task step 1: the line broke");
        let first = &log.records[0].sample;
        assert_eq!((first.states.len(), first.omegas.len()), (3, 2));
        let mut rng = episode_rng(9, 0);
        assert_eq!(
            first.states[0],
            [rng.random::<f64>()],
            "episode 0's own stream"
        );
    }

    #[test]
    fn a_world_that_keeps_failing_ends_the_run() {
        let mut task = Line::failing((0..100).collect());
        let error = train(&mut task, &mut Halfway::new(), 9, 3, |_, _| {}).unwrap_err();
        assert!(error.invalidates_episode_only(), "{error}");
    }

    #[test]
    fn a_learner_refusal_ends_the_run() {
        let mut policy = Halfway {
            refuse_after: 2,
            ..Halfway::new()
        };
        let error = train(&mut Line::failing(vec![]), &mut policy, 9, 5, |_, _| {}).unwrap_err();
        assert!(!error.invalidates_episode_only());
        assert_eq!(error.to_string(), "learner: the episode is malformed");
    }

    #[test]
    fn a_resumed_run_continues_where_it_stopped() {
        let whole = train(
            &mut Line::failing(vec![2]),
            &mut Halfway::new(),
            4,
            5,
            |_, _| {},
        );
        let whole = whole.unwrap();
        let progress = Progress {
            next_episode: 3,
            valid: 2,
            invalid: 1,
        };
        let mut task = Line::failing(vec![2]);
        let rest = train_from(&mut task, &mut Halfway::new(), 4, 5, progress, |_, _| {}).unwrap();
        assert_eq!(rest.records, whole.records[2..]);
        assert!(rest.invalid.is_empty());
    }
}
