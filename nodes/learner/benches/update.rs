//! Benchmark: one time-indexed HiREPS update with 300 episodes in the reuse window, K = 3,
//! 4 options, 14-D omega, 2-D state (the hockey learner's size). Prints median and p90.
//!
//! `cargo bench -p learner --bench update`

use learner::{EpisodeSample, Hireps, HirepsConfig, InitialPolicy, ProblemShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::time::Instant;

const SHAPE: ProblemShape = ProblemShape {
    steps: 3,
    state_dim: 2,
    omega_dim: 14,
};

#[path = "../tests/common/mod.rs"]
mod common;

/// A hockey-like toy: the state moves by the first two parameters, rewards are quadratic.
fn episode(learner: &mut Hireps, rng: &mut ChaCha8Rng) -> EpisodeSample {
    let start = vec![
        1.2 + 0.1 * rng.sample::<f64, _>(StandardNormal),
        0.1 * rng.sample::<f64, _>(StandardNormal),
    ];
    let reward = |_: usize, w: &[f64]| -w.iter().skip(2).map(|v| (v - 0.3).powi(2)).sum::<f64>();
    let next = |s: &[f64], w: &[f64]| vec![s[0] + 0.1 * w[0].tanh(), s[1] + 0.1 * w[1].tanh()];
    let zone = |s: &[f64]| if (2.2..2.6).contains(&s[0]) { 3.0 } else { 0.0 } - s[1].abs();
    common::play_episode(learner, SHAPE.steps, start, reward, next, zone)
}

fn main() {
    let config = HirepsConfig {
        episodes_per_iteration: 100,
        reuse_iterations: 3,
        ..HirepsConfig::default()
    };
    let init = InitialPolicy {
        mean: vec![0.0; 14],
        std: vec![1.0; 14],
        option_spread: 1.0,
        covariance: None,
    };
    let mut learner = Hireps::new(config, SHAPE, &init, 5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // Two real updates first, so gating and responsibilities are not trivial.
    let mut window = Vec::new();
    for _ in 0..3 {
        let batch: Vec<_> = (0..100).map(|_| episode(&mut learner, &mut rng)).collect();
        window.extend(batch);
        let report = learner.update(&window);
        assert!(report.applied, "{report}");
    }
    assert_eq!(window.len(), 300);
    let repetitions = 60;
    let mut times = Vec::with_capacity(repetitions);
    let mut cpu_times = Vec::with_capacity(repetitions);
    let mut evaluations = Vec::with_capacity(repetitions);
    for _ in 0..repetitions {
        let mut l = learner.clone();
        let start = Instant::now();
        let cpu_start = cpu_time::ThreadTime::now();
        let report = l.update(&window);
        cpu_times.push(cpu_start.elapsed().as_secs_f64() * 1e3);
        times.push(start.elapsed().as_secs_f64() * 1e3);
        evaluations.push(report.solver_evaluations);
        assert!(report.applied, "{report}");
    }
    times.sort_by(f64::total_cmp);
    cpu_times.sort_by(f64::total_cmp);
    let report = learner.clone().update(&window);
    println!(
        "hireps update (N=300, K=3, 4 options, 14-D omega, 2-D state): median {:.2} ms wall, {:.2} ms thread CPU; p90 {:.2} ms wall over {repetitions} runs; {} dual evaluations; {report}",
        times[repetitions / 2],
        cpu_times[repetitions / 2],
        times[repetitions * 9 / 10],
        evaluations[0],
    );
}
