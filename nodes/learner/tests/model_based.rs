//! The model-based learner on a toy sequential task whose final reward is a known zone reward:
//! its transition model predicts held-out transitions, its virtual episodes reach the update,
//! it learns faster than the model-free learner on the same budget, and it is deterministic.

use learner::{
    Algorithm, EpisodeSample, HirepsConfig, InitialPolicy, Learner, ModelConfig, ProblemShape,
};
use robot_model::reward::RewardZones;

const SHAPE: ProblemShape = ProblemShape {
    steps: 2,
    state_dim: 2,
    omega_dim: 3,
};

/// Zones at 1-2, 2-3 and 3-4 from the origin; a step moves the state by (omega_0, omega_1) scaled
/// by a smooth gain that omega_2 sets, so two steps of about 1.6 reach the best zone.
fn zones() -> RewardZones {
    RewardZones {
        base_xy_m: [0.0, 0.0],
        edges_m: vec![1.0, 2.0, 3.0, 4.0],
    }
}

fn next(state: &[f64], omega: &[f64]) -> Vec<f64> {
    let gain = 0.5 * (1.0 + omega[2].tanh());
    vec![state[0] + gain * omega[0], state[1] + gain * omega[1]]
}

fn learner(algorithm: Algorithm, seed: u64) -> Learner {
    learner_updating_every(20, algorithm, seed)
}

fn learner_updating_every(
    episodes_per_iteration: usize,
    algorithm: Algorithm,
    seed: u64,
) -> Learner {
    let config = HirepsConfig {
        episodes_per_iteration,
        ..learner::node::hockey_preset().expect("params/learner.yaml has the preset")
    };
    let model = ModelConfig {
        virtual_episodes: 400,
        data_episodes: 120,
        hyperparameter_points: 60,
        zone_reward: zones(),
        ..ModelConfig::default()
    };
    let initial = InitialPolicy {
        mean: vec![0.3, 0.0, 0.0],
        std: vec![0.5; 3],
        option_spread: 0.0,
        covariance: None,
    };
    Learner::new(algorithm, &config, &model, SHAPE, &initial, seed).unwrap()
}

fn episode(learner: &mut Learner, start: [f64; 2]) -> EpisodeSample {
    let mut s = start.to_vec();
    let mut e = EpisodeSample::with_capacity(SHAPE.steps);
    for k in 0..SHAPE.steps {
        let d = learner.decide(k, &s).unwrap();
        e.states.push(s.clone());
        e.step_rewards
            .push(-0.01 * d.omega.iter().map(|v| v * v).sum::<f64>());
        s = next(&s, &d.omega);
        e.options.push(d.option);
        e.omegas.push(d.omega);
    }
    e.final_reward = zones()
        .edges_m
        .windows(2)
        .zip(1..)
        .fold(0.0, |r, (w, zone)| {
            let d = s[0].hypot(s[1]);
            if w[0] <= d && d < w[1] {
                zone as f64
            } else {
                r
            }
        });
    e.states.push(s);
    e
}

/// Trains for `episodes` and returns the mean return of the last 40 and every update's report.
fn train(learner: &mut Learner, episodes: usize) -> (f64, Vec<learner::HealthReport>) {
    let mut returns = Vec::new();
    let mut reports = Vec::new();
    for i in 0..episodes {
        let start = [
            0.1 * ((i % 7) as f64 - 3.0) / 3.0,
            0.1 * ((i % 5) as f64 - 2.0) / 2.0,
        ];
        let e = episode(learner, start);
        returns.push(e.total_reward());
        if let Some(r) = learner.record(e).unwrap() {
            reports.push(r);
        }
    }
    let tail = &returns[returns.len() - 40..];
    (tail.iter().sum::<f64>() / tail.len() as f64, reports)
}

#[test]
fn the_model_predicts_held_out_transitions_and_feeds_the_update() {
    let mut l = learner(Algorithm::ModelBased, 3);
    let (_, reports) = train(&mut l, 200);
    assert_eq!(reports.len(), 10);
    let first = reports[0].model.as_ref().expect("model health");
    assert!(
        first.heldout_state_rmse[0].is_nan(),
        "no held-out batch at the first update"
    );
    for r in &reports[2..] {
        let m = r.model.as_ref().expect("model health");
        assert!(r.applied, "{r}");
        assert!(m.reason.is_none(), "{:?}", m.reason);
        assert!(m.virtual_episodes > 100, "{m:?}");
        assert_eq!(r.samples, 40 + m.virtual_episodes, "real window + virtual");
        for k in 0..SHAPE.steps {
            // Steps move the state by about 0.5-1.5; the smooth model predicts within a few cm.
            assert!(m.heldout_state_rmse[k] < 0.1, "step {k}: {m:?}");
            assert!(
                m.predictive_std[k] > 0.0 && m.predictive_std[k] < 0.3,
                "{m:?}"
            );
        }
    }
}

#[test]
fn model_based_learns_the_toy_faster_than_the_model_free_learner() {
    let mut gain = 0.0;
    for seed in 0..3 {
        let (model_based, _) = train(&mut learner(Algorithm::ModelBased, seed), 200);
        let (model_free, _) = train(&mut learner(Algorithm::TimeIndexed, seed), 200);
        gain += model_based - model_free;
        assert!(model_based > 1.5, "seed {seed}: {model_based}");
    }
    assert!(gain / 3.0 > 0.2, "mean gain {}", gain / 3.0);
}

#[test]
fn same_seed_same_run_and_a_checkpoint_round_trip_continues_it() {
    let mut a = learner(Algorithm::ModelBased, 9);
    let mut b = learner(Algorithm::ModelBased, 9);
    let (ra, reports_a) = train(&mut a, 60);
    let text = serde_json::to_string(&b).unwrap();
    let mut restored: Learner = serde_json::from_str(&text).unwrap();
    let (rb, reports_b) = train(&mut restored, 60);
    assert_eq!(ra, rb);
    // Debug text: the first update's held-out errors are NaN, which == would call different.
    assert_eq!(format!("{reports_a:?}"), format!("{reports_b:?}"));
    // And the original, untouched, draws the same as its restored copy.
    let (rb2, _) = train(&mut b, 60);
    assert_eq!(ra, rb2);
}

#[test]
fn bad_model_settings_are_refused_by_name() {
    let config = HirepsConfig::default();
    let initial = InitialPolicy {
        mean: vec![0.0; 3],
        std: vec![1.0; 3],
        covariance: None,
        option_spread: 0.0,
    };
    for (model, key) in [
        (
            ModelConfig {
                data_episodes: 3,
                ..ModelConfig::default()
            },
            "model.data_episodes",
        ),
        (
            ModelConfig {
                max_latent_fraction: 0.0,
                ..ModelConfig::default()
            },
            "model.max_latent_fraction",
        ),
        (
            ModelConfig {
                zone_reward: RewardZones {
                    base_xy_m: [0.0, 0.0],
                    edges_m: vec![2.0, 1.0],
                },
                ..ModelConfig::default()
            },
            "model.zone_reward",
        ),
    ] {
        let e =
            Learner::new(Algorithm::ModelBased, &config, &model, SHAPE, &initial, 0).unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
}

/// Degenerate data keeps the model out of the update and says why: with too few episodes for
/// a model the update is the model-free learner's, bit for bit; one episode repeated leaves
/// every imagined episode outside the model's support and the rewards equal, so the old policy
/// stays; a NaN is refused by name and changes nothing.
#[test]
fn degenerate_data_keeps_the_model_out_and_says_why() {
    let state = [0.05, -0.02];
    let mean = |l: &Learner| l.mean_decision(0, &state, &mut None).unwrap().omega;
    let (mut model_based, mut model_free) = (
        learner_updating_every(3, Algorithm::ModelBased, 5),
        learner_updating_every(3, Algorithm::TimeIndexed, 5),
    );
    let episodes: Vec<_> = (0..3)
        .map(|i| episode(&mut model_free, [0.02 * i as f64, 0.0]))
        .collect();
    let (mut with_model, mut without) = (None, None);
    for e in episodes {
        with_model = model_based.record(e.clone()).unwrap();
        without = model_free.record(e).unwrap();
    }
    let (with_model, without) = (with_model.unwrap(), without.unwrap());
    let health = with_model.model.as_ref().expect("model health");
    assert_eq!(health.virtual_episodes, 0);
    let reason = health.reason.as_deref().unwrap_or_default();
    assert!(reason.contains("3 real episodes"), "{reason}");
    assert_eq!(with_model.samples, without.samples);
    assert!(
        with_model.applied,
        "three episodes are enough for HiREPS: {with_model}"
    );
    assert_eq!(mean(&model_based), mean(&model_free));

    let mut repeated = learner(Algorithm::ModelBased, 6);
    let before = mean(&repeated);
    let one = episode(&mut repeated, state);
    let report = (0..20)
        .filter_map(|_| repeated.record(one.clone()).unwrap())
        .next_back()
        .expect("an update after 20 episodes");
    let health = report.model.as_ref().expect("model health");
    assert_eq!(
        health.virtual_episodes, 0,
        "a model that saw one point keeps no imagined episode: {health:?}"
    );
    assert!(!report.applied, "{report}");
    assert!(
        report
            .reason
            .as_deref()
            .unwrap_or_default()
            .contains("equal"),
        "{report}"
    );
    assert_eq!(mean(&repeated), before);

    let mut bad = one.clone();
    bad.states[1][0] = f64::NAN;
    let text = serde_json::to_string(&repeated).unwrap();
    let e = repeated.record(bad).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    assert_eq!(
        serde_json::to_string(&repeated).unwrap(),
        text,
        "nothing kept of it"
    );
}
