//! Benchmark: one model-based update (fit the transition model, imagine the virtual episodes,
//! the time-indexed update on real + virtual episodes) after 1500 episodes of hockey-sized data
//! (K = 3, 2-D state, 14-D omega), with the hockey presets (`learner::node::hockey_preset`,
//! `ModelConfig::default`). Prints median and p90, wall and thread CPU.
//!
//! `cargo bench -p learner --bench model_update`

use learner::{Algorithm, EpisodeSample, InitialPolicy, Learner, ModelConfig, ProblemShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::time::Instant;

const SHAPE: ProblemShape = ProblemShape {
    steps: 3,
    state_dim: 2,
    omega_dim: 14,
};

/// A hockey-like toy: a strike moves the state by a smooth function of the parameters, misses
/// (no move, a gap penalty) when the parameters' first entries are off.
fn episode(learner: &mut Learner, rng: &mut ChaCha8Rng) -> EpisodeSample {
    let mut s = vec![
        1.2 + 0.1 * rng.sample::<f64, _>(StandardNormal),
        0.1 * rng.sample::<f64, _>(StandardNormal),
    ];
    let mut e = EpisodeSample::with_capacity(SHAPE.steps);
    for k in 0..SHAPE.steps {
        let d = learner.decide(k, &s).unwrap();
        let aim = d.omega[0] - 0.3 * s[1];
        let gap = (aim.abs() - 0.05).max(0.0);
        e.states.push(s.clone());
        e.step_rewards.push(-gap);
        if gap == 0.0 {
            s = vec![s[0] + 0.3 * (1.0 + d.omega[7].tanh()), s[1] + 0.2 * aim];
        }
        e.options.push(d.option);
        e.omegas.push(d.omega);
    }
    let d = s[0].hypot(s[1]);
    e.final_reward = [1.4, 1.8, 2.2, 2.6]
        .windows(2)
        .zip(1..)
        .find(|(w, _)| w[0] <= d && d < w[1])
        .map_or(0.0, |(_, z)| f64::from(z));
    e.states.push(s);
    e
}

fn main() {
    let initial = InitialPolicy {
        mean: vec![0.0; 14],
        std: vec![0.1; 14],
        option_spread: 0.0,
        covariance: None,
    };
    let mut learner = Learner::new(
        Algorithm::ModelBased,
        &learner::node::hockey_preset().expect("params/learner.yaml has the preset"),
        &ModelConfig::default(),
        SHAPE,
        &initial,
        5,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..1499 {
        let e = episode(&mut learner, &mut rng);
        learner.record(e).unwrap();
    }
    let last = episode(&mut learner, &mut rng);
    let repetitions = 15;
    let (mut times, mut cpu_times) = (Vec::new(), Vec::new());
    let mut shown = String::new();
    for _ in 0..repetitions {
        let mut l = learner.clone();
        let start = Instant::now();
        let cpu_start = cpu_time::ThreadTime::now();
        let report = l
            .record(last.clone())
            .unwrap()
            .expect("the 1500th episode updates");
        cpu_times.push(cpu_start.elapsed().as_secs_f64() * 1e3);
        times.push(start.elapsed().as_secs_f64() * 1e3);
        shown = format!("{report}; model {:?}", report.model);
    }
    times.sort_by(f64::total_cmp);
    cpu_times.sort_by(f64::total_cmp);
    println!(
        "model-based update after 1500 episodes (K=3, 14-D omega, 2-D state, hockey presets): median {:.1} ms wall, {:.1} ms thread CPU; p90 {:.1} ms wall over {repetitions} runs; {shown}",
        times[repetitions / 2],
        cpu_times[repetitions / 2],
        times[repetitions * 9 / 10],
    );
}
