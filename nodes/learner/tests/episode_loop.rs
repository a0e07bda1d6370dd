//! The learners as the episode loop's `Policy`: every algorithm trains through
//! `episode_loop::train` on a toy task, reporting its updates, and a refusal ends the run; and
//! as its `BatchPolicy`, with the same episodes for any number of workers.

use episode_loop::{Policy, Task, TaskError, Transition, train, train_batched};
use learner::{
    Algorithm, HirepsConfig, InitialPolicy, Learner, LearnerError, ModelConfig, ProblemShape,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const SHAPE: ProblemShape = ProblemShape {
    steps: 2,
    state_dim: 2,
    omega_dim: 2,
};

/// A point on a line (the state: its position and 0, a plane as the model-based learner's
/// default zones need): the start is drawn, each step moves it by omega_0 and pays for omega's
/// distance from (0.5, -0.5); the final reward is its distance from 1. `state_dim` may lie.
struct Line {
    position: f64,
    state_dim: usize,
}

impl Task for Line {
    fn shape(&self) -> ProblemShape {
        SHAPE
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        self.position = rng.random();
        Ok(self.state())
    }

    fn step(&mut self, _k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
        self.position += omega[0];
        Ok(Transition {
            reward: -(omega[0] - 0.5).powi(2) - (omega[1] + 0.5).powi(2),
            next_state: self.state(),
        })
    }

    fn final_reward(&self, final_state: &[f64]) -> f64 {
        -(final_state[0] - 1.0).abs()
    }
}

impl Line {
    fn state(&self) -> Vec<f64> {
        let mut state = vec![0.0; self.state_dim];
        state[0] = self.position;
        state
    }
}

fn line() -> Line {
    Line {
        position: 0.0,
        state_dim: SHAPE.state_dim,
    }
}

fn learner(algorithm: Algorithm) -> Learner {
    let config = HirepsConfig {
        episodes_per_iteration: 10,
        ..HirepsConfig::default()
    };
    let initial = InitialPolicy {
        mean: vec![0.0; SHAPE.omega_dim],
        std: vec![0.5; SHAPE.omega_dim],
        option_spread: 1.0,
        covariance: None,
    };
    let model = ModelConfig::default();
    Learner::new(algorithm, &config, &model, SHAPE, &initial, 3).unwrap()
}

#[test]
fn every_learner_trains_through_the_loop() {
    for algorithm in [
        Algorithm::TimeIndexed,
        Algorithm::Episodic,
        Algorithm::ModelBased,
    ] {
        let mut policy = learner(algorithm);
        let log = train(&mut line(), &mut policy, 7, 30, |_, _| {}).unwrap();
        let updates: Vec<u64> = log
            .records
            .iter()
            .filter(|r| r.update.is_some())
            .map(|r| r.episode)
            .collect();
        assert_eq!(updates, [9, 19, 29], "{algorithm:?}");
        assert!(log.invalid.is_empty(), "{algorithm:?}: {:?}", log.invalid);
        let again = train(&mut line(), &mut learner(algorithm), 7, 30, |_, _| {}).unwrap();
        // Debug, not ==: a report holds NaN where nothing was measured.
        assert_eq!(
            format!("{:?}", again.records),
            format!("{:?}", log.records),
            "{algorithm:?}: the same run twice"
        );
    }
}

#[test]
fn a_learner_refusal_ends_the_run() {
    let mut task = Line {
        state_dim: 3,
        ..line()
    };
    let mut policy = learner(Algorithm::TimeIndexed);
    let refused = Policy::decide(&mut policy, 0, &[0.0; 3]).unwrap_err();
    let error = train(&mut task, &mut policy, 7, 30, |_, _| {}).unwrap_err();
    assert!(!error.invalidates_episode_only(), "{error}");
    let expected = LearnerError::DimensionMismatch {
        what: "state".into(),
        expected: 2,
        got: 3,
    };
    assert_eq!(error.to_string(), format!("learner: {expected}"));
    assert_eq!(refused.to_string(), error.to_string());
}

#[test]
fn every_learner_plays_the_same_episodes_on_any_number_of_workers() {
    for algorithm in [
        Algorithm::TimeIndexed,
        Algorithm::Episodic,
        Algorithm::ModelBased,
    ] {
        let sequential = train(&mut line(), &mut learner(algorithm), 7, 35, |_, _| {}).unwrap();
        assert!(sequential.records.iter().any(|r| r.update.is_some()));
        for workers in [1, 2, 4] {
            let mut tasks: Vec<Line> = (0..workers).map(|_| line()).collect();
            let mut batched = learner(algorithm);
            let log = train_batched(&mut tasks, &mut batched, 7, 35, |_| (), |_, _| {}).unwrap();
            let text = |log: &episode_loop::TrainingLog| format!("{:?}", log.records);
            assert_eq!(
                text(&log),
                text(&sequential),
                "{algorithm}, {workers} workers"
            );
        }
    }
}
