//! Shared by the learner's tests and benchmark: a toy learner and playing one episode of a toy
//! sequential task. Each test crate uses a part of it.
#![allow(dead_code)]

use learner::{EpisodeSample, Hireps, HirepsConfig, InitialPolicy, ProblemShape};

/// The toy problem of the tests: two steps, 2-D state, 3-D omega.
pub const SHAPE: ProblemShape = ProblemShape {
    steps: 2,
    state_dim: 2,
    omega_dim: 3,
};

/// A fresh learner on [`SHAPE`], options around 0 with unit exploration, default configuration
/// but `episodes_per_iteration`.
pub fn toy_learner(episodes_per_iteration: usize, seed: u64) -> Hireps {
    toy_learner_with(
        HirepsConfig {
            episodes_per_iteration,
            ..HirepsConfig::default()
        },
        seed,
    )
}

/// A fresh learner on [`SHAPE`] with `config`, options around 0 with unit exploration.
pub fn toy_learner_with(config: HirepsConfig, seed: u64) -> Hireps {
    let init = InitialPolicy {
        mean: vec![0.0; 3],
        std: vec![1.0; 3],
        option_spread: 1.0,
        covariance: None,
    };
    Hireps::new(config, SHAPE, &init, seed).unwrap()
}

/// Plays one episode of `steps` decisions from `start`: the step reward is `reward(k, omega)`,
/// the next state `next(state, omega)`, the final reward `final_reward(final state)`. The episode
/// is returned, not recorded.
pub fn play_episode(
    learner: &mut Hireps,
    steps: usize,
    start: Vec<f64>,
    reward: impl Fn(usize, &[f64]) -> f64,
    next: impl Fn(&[f64], &[f64]) -> Vec<f64>,
    final_reward: impl Fn(&[f64]) -> f64,
) -> EpisodeSample {
    let mut s = start;
    let mut e = EpisodeSample::with_capacity(steps);
    for k in 0..steps {
        let d = learner.decide(k, &s).unwrap();
        e.states.push(s.clone());
        e.step_rewards.push(reward(k, &d.omega));
        s = next(&s, &d.omega);
        e.options.push(d.option);
        e.omegas.push(d.omega);
    }
    e.final_reward = final_reward(&s);
    e.states.push(s);
    e
}
