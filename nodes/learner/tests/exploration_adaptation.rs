//! Exploration that adapts both ways: cumulative step-size adaptation widens the exploration on
//! a task whose optimum lies far outside it and narrows it on one whose optimum is at the start;
//! the entropy bound keeps an update from narrowing it by more than its nats; a full initial
//! covariance is sampled as given. Weighted ML alone (the paper) can only narrow it.

use learner::{EpisodeSample, Hireps, HirepsConfig, InitialPolicy, ProblemShape};
use nalgebra::DMatrix;

const SHAPE: ProblemShape = ProblemShape {
    steps: 1,
    state_dim: 1,
    omega_dim: 4,
};

fn config(step_size_adaptation: bool, entropy_loss_bound: Option<f64>) -> HirepsConfig {
    HirepsConfig {
        options: 1,
        episodes_per_iteration: 20,
        reuse_iterations: 1,
        step_size_adaptation,
        entropy_loss_bound,
        ..HirepsConfig::default()
    }
}

/// Trains on -|omega - optimum|^2 from unit exploration around 0 for `updates` updates; returns
/// the exploration left after each (1 = the initial) and the final mean.
fn train(config: HirepsConfig, optimum: f64, updates: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let (exploration, _, mean) = train_traced(config, optimum, updates, seed);
    (exploration, mean)
}

/// [`train`], with the option's entropy before the first update and after each.
fn train_traced(
    config: HirepsConfig,
    optimum: f64,
    updates: usize,
    seed: u64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let initial = InitialPolicy {
        mean: vec![0.0; 4],
        std: vec![1.0; 4],
        option_spread: 0.0,
        covariance: None,
    };
    let mut learner = Hireps::new(config, SHAPE, &initial, seed).unwrap();
    let entropy = |l: &Hireps| l.policies()[0].options[0].entropy();
    let mut entropies = vec![entropy(&learner)];
    let mut exploration = Vec::new();
    while exploration.len() < updates {
        let decision = learner.decide(0, &[0.0]).unwrap();
        let reward = -decision
            .omega
            .iter()
            .map(|w| (w - optimum).powi(2))
            .sum::<f64>();
        let episode = EpisodeSample {
            states: vec![vec![0.0], vec![0.0]],
            options: vec![decision.option],
            omegas: vec![decision.omega],
            step_rewards: vec![reward],
            final_reward: 0.0,
        };
        if let Some(report) = learner.record(episode).unwrap() {
            assert!(report.applied, "{report}");
            exploration.push(report.exploration[0]);
            entropies.push(entropy(&learner));
        }
    }
    let mean = learner.greedy(0, &[0.0]).unwrap().omega;
    (exploration, entropies, mean)
}

#[test]
fn step_size_adaptation_widens_towards_a_far_optimum_and_narrows_at_it() {
    for seed in 0..3 {
        // The optimum 30 initial standard deviations away.
        let (adapted, adapted_mean) = train(config(true, None), 30.0, 40, seed);
        let (plain, plain_mean) = train(config(false, None), 30.0, 40, seed);
        let widest = |e: &[f64]| e.iter().copied().fold(0.0, f64::max);
        assert!(
            widest(&adapted) > 3.0,
            "seed {seed}: the exploration never grew past three times the initial: {adapted:?}"
        );
        // Weighted ML alone widens by its sampling noise at most.
        assert!(
            widest(&plain) < 1.5,
            "seed {seed}: weighted ML alone widened: {plain:?}"
        );
        let distance = |m: &[f64]| m.iter().map(|w| (w - 30.0).powi(2)).sum::<f64>().sqrt();
        assert!(
            distance(&adapted_mean) < distance(&plain_mean),
            "seed {seed}: adapted mean {adapted_mean:?} no closer than plain {plain_mean:?}"
        );
        // The optimum at the start: the exploration narrows.
        let (at_start, _) = train(config(true, None), 0.0, 40, seed);
        let last = at_start[at_start.len() - 1];
        assert!(
            last < 0.3,
            "seed {seed}: the exploration did not narrow at the optimum: {at_start:?}"
        );
    }
}

#[test]
fn the_entropy_bound_limits_how_fast_the_exploration_narrows() {
    let (_, bounded, _) = train_traced(config(false, Some(0.2)), 0.0, 10, 0);
    let (_, free, _) = train_traced(config(false, None), 0.0, 10, 0);
    for pair in bounded.windows(2) {
        assert!(
            pair[1] >= pair[0] - 0.2 - 1e-9,
            "an update lost more than 0.2 nats: {bounded:?}"
        );
    }
    assert!(
        free.windows(2).any(|pair| pair[1] < pair[0] - 0.2),
        "weighted ML alone never narrowed by more than the bound: {free:?}"
    );
}

#[test]
fn a_full_initial_covariance_is_sampled_as_given_and_checked() {
    let covariance = DMatrix::from_row_slice(2, 2, &[1.0, 0.9, 0.9, 1.0]);
    let initial = InitialPolicy::with_covariance(vec![0.0, 0.0], &covariance, 0.0);
    let shape = ProblemShape {
        steps: 1,
        state_dim: 1,
        omega_dim: 2,
    };
    let mut learner = Hireps::new(config(false, None), shape, &initial, 5).unwrap();
    let draws: Vec<Vec<f64>> = (0..4000)
        .map(|_| learner.decide(0, &[0.0]).unwrap().omega)
        .collect();
    let n = draws.len() as f64;
    let product = draws.iter().map(|d| d[0] * d[1]).sum::<f64>() / n;
    assert!((product - 0.9).abs() < 0.06, "sample covariance {product}");
    // Asymmetric, or a diagonal that is not std^2: refused by name.
    let mut bad = initial.clone();
    bad.covariance = Some(vec![1.0, 0.9, 0.8, 1.0]);
    let e = Hireps::new(config(false, None), shape, &bad, 5).unwrap_err();
    assert!(e.to_string().contains("initial covariance"), "{e}");
    let mut bad = initial.clone();
    bad.std = vec![2.0, 1.0];
    let e = Hireps::new(config(false, None), shape, &bad, 5).unwrap_err();
    assert!(e.to_string().contains("initial covariance"), "{e}");
    let mut bad = initial;
    bad.covariance = Some(vec![1.0, 0.9, 0.9]);
    let e = Hireps::new(config(false, None), shape, &bad, 5).unwrap_err();
    assert!(e.to_string().contains("initial covariance"), "{e}");
}

#[test]
fn an_adapting_learner_round_trips_through_its_checkpoint_form() {
    let mut learner = Hireps::new(
        config(true, Some(0.5)),
        SHAPE,
        &InitialPolicy {
            mean: vec![0.0; 4],
            std: vec![1.0; 4],
            option_spread: 0.0,
            covariance: None,
        },
        1,
    )
    .unwrap();
    for i in 0..45 {
        let decision = learner.decide(0, &[0.0]).unwrap();
        let episode = EpisodeSample {
            states: vec![vec![0.0], vec![0.0]],
            options: vec![decision.option],
            step_rewards: vec![-(decision.omega[0] - 3.0).powi(2) + f64::from(i) * 1e-3],
            omegas: vec![decision.omega],
            final_reward: 0.0,
        };
        learner.record(episode).unwrap();
    }
    let text = serde_json::to_string(&learner).unwrap();
    assert!(text.contains("evolution_paths"), "the path is not kept");
    let mut restored: Hireps = serde_json::from_str(&text).unwrap();
    for _ in 0..5 {
        assert_eq!(
            learner.decide(0, &[0.0]).unwrap(),
            restored.decide(0, &[0.0]).unwrap()
        );
    }
}
