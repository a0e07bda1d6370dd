//! Training on several copies of the task at once. Between two updates the policy is fixed, so
//! the episodes of one batch are independent: they are played on worker threads, one copy of
//! the task each, with the exploration of each episode drawn ahead in episode order, and they
//! are recorded in episode order. The run is then the one [`train`](crate::train) plays one
//! episode after another, for any number of copies.

use std::collections::VecDeque;
use std::sync::{Mutex, PoisonError};

use crate::episode::play_deciding;
use crate::run::{Ledger, Outcome, Progress, TrainingLog};
use crate::{Decision, EpisodeError, EpisodeSample, HealthReport, Task, episode_rng};

/// A learner whose exploration can be drawn an episode ahead, so that the episodes of a batch
/// can take their decisions at once, from `&self`.
pub trait BatchPolicy: Sync {
    /// The random numbers of one episode's decisions.
    type Draws: Send;
    /// Draws the next episode's numbers, in the order its decisions would draw them.
    fn draw_episode(&mut self) -> Self::Draws;
    /// (o, omega) for step `k` in `state`, from the episode's `draws`.
    fn decide_drawn(
        &self,
        k: usize,
        state: &[f64],
        draws: &mut Self::Draws,
    ) -> Result<Decision, EpisodeError>;
    /// Takes a finished episode; returns the health report when it triggered an update.
    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError>;
    /// Episodes still to be recorded before the next update (at least 1).
    fn episodes_until_update(&self) -> usize;
}

/// An episode played on a worker: its index, its outcome and what `capture` kept of its task.
type Played<C> = (u64, Result<EpisodeSample, EpisodeError>, C);

/// Trains until `episodes` valid episodes have been recorded, with run seed `seed`, playing up
/// to `tasks.len()` episodes at once (one per task; give every task the same world). The
/// episodes, their indices and the learner's updates are those of [`crate::train`] whenever
/// no episode is invalid: an invalid episode has drawn the numbers of all its decisions, where
/// `train` draws only those of the steps it reached. `capture` keeps what `on_episode` needs of
/// the task after each episode (e.g. its puck paths), since the task goes on to other episodes.
pub fn train_batched<T, P, C>(
    tasks: &mut [T],
    policy: &mut P,
    seed: u64,
    episodes: u64,
    capture: impl Fn(&T) -> C + Sync,
    mut on_episode: impl FnMut(&C, Outcome<'_>),
) -> Result<TrainingLog, EpisodeError>
where
    T: Task + Send,
    P: BatchPolicy,
    C: Send,
{
    let mut ledger = Ledger::new(episodes, Progress::default());
    while !ledger.done() {
        // Exactly as many attempts as the batch still needs valid episodes: an attempt beyond
        // them would be played by the next policy in `train`.
        let needed = (policy.episodes_until_update().max(1) as u64).min(ledger.missing());
        let first = ledger.progress.next_episode;
        let jobs: VecDeque<(u64, P::Draws)> = (first..first + needed)
            .map(|episode| (episode, policy.draw_episode()))
            .collect();
        ledger.progress.next_episode += needed;
        for (episode, outcome, seen) in play_batch(tasks, policy, seed, jobs, &capture) {
            ledger.take(
                episode,
                outcome,
                |s| policy.record(s),
                &seen,
                &mut on_episode,
            )?;
        }
    }
    Ok(ledger.log)
}

/// Plays `jobs` on the tasks, each task on a thread of its own taking the next job when it is
/// free; returns the episodes in index order.
fn play_batch<T, P, C>(
    tasks: &mut [T],
    policy: &P,
    seed: u64,
    jobs: VecDeque<(u64, P::Draws)>,
    capture: &(impl Fn(&T) -> C + Sync),
) -> Vec<Played<C>>
where
    T: Task + Send,
    P: BatchPolicy,
    C: Send,
{
    let queue = Mutex::new(jobs);
    let played = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for task in tasks.iter_mut() {
            let (queue, played) = (&queue, &played);
            scope.spawn(move || {
                loop {
                    // Its own statement, so the queue's lock is released before the episode
                    // (a `while let` would hold it through the loop's body). A poisoned lock
                    // means another worker panicked; the scope re-raises that.
                    let job = queue
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .pop_front();
                    let Some((episode, mut draws)) = job else {
                        break;
                    };
                    task.begin_episode(episode);
                    let mut rng = episode_rng(seed, episode);
                    let mut decide =
                        |k: usize, state: &[f64]| policy.decide_drawn(k, state, &mut draws);
                    let outcome = play_deciding(task, &mut decide, &mut rng);
                    let captured = capture(task);
                    played
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .push((episode, outcome, captured));
                }
            });
        }
    });
    let mut played = played.into_inner().unwrap_or_else(PoisonError::into_inner);
    played.sort_by_key(|(episode, _, _)| *episode);
    played
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::run::tests::{Line, indices};
    use crate::{Policy, train};

    /// Explores around a mean with its own generator, one number per decision, and moves the
    /// mean to the batch's best final position after every 3 episodes.
    struct Searcher {
        mean: f64,
        rng: ChaCha8Rng,
        batch: Vec<EpisodeSample>,
    }

    impl Searcher {
        fn new() -> Self {
            Self {
                mean: 0.0,
                rng: ChaCha8Rng::seed_from_u64(5),
                batch: Vec::new(),
            }
        }

        fn take(&mut self, episode: EpisodeSample) -> Option<HealthReport> {
            self.batch.push(episode);
            if self.batch.len() < 3 {
                return None;
            }
            let best = self
                .batch
                .drain(..)
                .max_by(|a, b| a.total_reward().total_cmp(&b.total_reward()))?;
            self.mean = best.omegas[0][0];
            Some(HealthReport {
                iteration: 1,
                samples: 3,
                mean_reward: best.total_reward(),
                applied: true,
                reason: None,
                kl: vec![],
                entropy: vec![],
                kappa: vec![],
                feature_mismatch: 0.0,
                effective_sample_size: vec![],
                dual_value: 0.0,
                solver_evaluations: 0,
                solver_converged: true,
                eta: vec![],
                xi: vec![],
                reward_scale: 1.0,
                exploration: vec![],
                model: None,
            })
        }
    }

    impl Policy for Searcher {
        fn decide(&mut self, _k: usize, _state: &[f64]) -> Result<Decision, EpisodeError> {
            let z = self.rng.random::<f64>() - 0.5;
            Ok(Decision {
                option: 0,
                omega: vec![self.mean + 0.1 * z],
            })
        }

        fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
            Ok(self.take(episode))
        }
    }

    impl BatchPolicy for Searcher {
        type Draws = Vec<f64>;

        fn draw_episode(&mut self) -> Vec<f64> {
            (0..2).map(|_| self.rng.random::<f64>() - 0.5).collect()
        }

        fn decide_drawn(
            &self,
            k: usize,
            _state: &[f64],
            draws: &mut Vec<f64>,
        ) -> Result<Decision, EpisodeError> {
            Ok(Decision {
                option: 0,
                omega: vec![self.mean + 0.1 * draws[k]],
            })
        }

        fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
            Ok(self.take(episode))
        }

        fn episodes_until_update(&self) -> usize {
            3 - self.batch.len()
        }
    }

    fn batched(workers: usize, failing: Vec<u64>, episodes: u64) -> TrainingLog {
        let mut tasks: Vec<Line> = (0..workers)
            .map(|_| Line::failing(failing.clone()))
            .collect();
        let mut seen = Vec::new();
        let log = train_batched(
            &mut tasks,
            &mut Searcher::new(),
            9,
            episodes,
            |_| (),
            |_, o| {
                seen.push(match o {
                    Outcome::Valid(r) => r.episode,
                    Outcome::Invalid(i) => i.episode,
                });
            },
        )
        .unwrap();
        assert!(seen.is_sorted(), "outcomes in episode order: {seen:?}");
        log
    }

    #[test]
    fn any_number_of_workers_plays_the_episodes_of_one_after_another() {
        let sequential = train(
            &mut Line::failing(vec![]),
            &mut Searcher::new(),
            9,
            10,
            |_, _| {},
        );
        let sequential = sequential.unwrap();
        assert_eq!(
            sequential
                .records
                .iter()
                .filter(|r| r.update.is_some())
                .count(),
            3
        );
        for workers in [1, 2, 3, 5] {
            let log = batched(workers, vec![], 10);
            assert_eq!(log.records, sequential.records, "{workers} workers");
        }
    }

    /// A [`Line`] whose reset waits (up to 5 s) until another copy is inside an episode too.
    struct Meeting {
        line: Line,
        inside: std::sync::Arc<(Mutex<usize>, std::sync::Condvar)>,
        met: bool,
    }

    impl Task for Meeting {
        fn shape(&self) -> crate::ProblemShape {
            self.line.shape()
        }

        fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, crate::TaskError> {
            let (count, changed) = &*self.inside;
            let mut inside = count.lock().unwrap();
            *inside += 1;
            changed.notify_all();
            let timeout = std::time::Duration::from_secs(5);
            let (inside, _) = changed
                .wait_timeout_while(inside, timeout, |n| *n < 2)
                .unwrap();
            self.met |= *inside >= 2;
            self.line.reset(rng)
        }

        fn step(&mut self, k: usize, omega: &[f64]) -> Result<crate::Transition, crate::TaskError> {
            self.line.step(k, omega)
        }

        fn final_reward(&self, final_state: &[f64]) -> f64 {
            self.line.final_reward(final_state)
        }
    }

    #[test]
    fn two_workers_play_two_episodes_at_the_same_time() {
        let inside = std::sync::Arc::new((Mutex::new(0), std::sync::Condvar::new()));
        let mut tasks: Vec<Meeting> = (0..2)
            .map(|_| Meeting {
                line: Line::failing(vec![]),
                inside: inside.clone(),
                met: false,
            })
            .collect();
        let started = std::time::Instant::now();
        train_batched(&mut tasks, &mut Searcher::new(), 9, 2, |_| (), |_, _| {}).unwrap();
        assert!(
            tasks.iter().all(|t| t.met),
            "the episodes ran one after the other"
        );
        assert!(started.elapsed().as_secs() < 5);
    }

    #[test]
    fn invalid_episodes_keep_their_indices_with_any_number_of_workers() {
        let sequential = train(
            &mut Line::failing(vec![1, 2, 7]),
            &mut Searcher::new(),
            9,
            8,
            |_, _| {},
        )
        .unwrap();
        for workers in [1, 2, 3] {
            let log = batched(workers, vec![1, 2, 7], 8);
            assert_eq!(indices(&log), indices(&sequential), "{workers} workers");
            assert_eq!(log.records[0], sequential.records[0]);
            assert_eq!(log.records, batched(1, vec![1, 2, 7], 8).records);
        }
    }
}
