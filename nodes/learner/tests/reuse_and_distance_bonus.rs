//! Two options of the update that the paper does not have: importance-weighted reuse of older
//! episodes (`reuse_weighting: importance`) and a learning bonus for the final state's distance
//! (`final_distance_bonus`): what each does, that both survive a checkpoint, and their checks.

use learner::{
    EpisodeSample, Hireps, HirepsConfig, InitialPolicy, LearnerError, ProblemShape, ReuseWeighting,
};

const SHAPE: ProblemShape = ProblemShape {
    steps: 1,
    state_dim: 1,
    omega_dim: 2,
};

fn initial() -> InitialPolicy {
    InitialPolicy {
        mean: vec![0.0; 2],
        std: vec![1.0; 2],
        option_spread: 0.0,
        covariance: None,
    }
}

fn config() -> HirepsConfig {
    HirepsConfig {
        options: 1,
        episodes_per_iteration: 10,
        reuse_iterations: 3,
        ..HirepsConfig::default()
    }
}

/// One episode whose final state is omega_1 and whose only reward is `reward(omega)`.
fn play(learner: &mut Hireps, reward: impl Fn(&[f64]) -> f64) -> EpisodeSample {
    let decision = learner.decide(0, &[0.0]).unwrap();
    EpisodeSample {
        states: vec![vec![0.0], vec![decision.omega[0]]],
        options: vec![decision.option],
        step_rewards: vec![reward(&decision.omega)],
        omegas: vec![decision.omega],
        final_reward: 0.0,
    }
}

#[test]
fn the_distance_bonus_gives_a_flat_reward_a_direction() {
    let flat = |_: &[f64]| 0.0;
    let mut paper = Hireps::new(config(), SHAPE, &initial(), 3).unwrap();
    for _ in 0..10 {
        let episode = play(&mut paper, flat);
        if let Some(report) = paper.record(episode).unwrap() {
            assert!(!report.applied);
            assert!(report.reason.unwrap().contains("all rewards are equal"));
        }
    }
    let bonus = HirepsConfig {
        final_distance_bonus: 1.0,
        final_distance_origin: vec![-10.0],
        ..config()
    };
    // On every seed omega_1 (the final state) moves away from the origin at -10: a random walk
    // (omega_2, which the final state does not depend on, drifts by 1.3 on average) would end
    // above 0.5 on all eight seeds about once in 2500 runs (0.38^8).
    let mut along = 0.0;
    for seed in 0..8 {
        let mut learner = Hireps::new(bonus.clone(), SHAPE, &initial(), seed).unwrap();
        let mut updates = 0;
        while updates < 5 {
            let episode = play(&mut learner, flat);
            if let Some(report) = learner.record(episode).unwrap() {
                assert!(report.applied, "{report}");
                assert_eq!(
                    report.mean_reward, 0.0,
                    "the bonus is not a reported reward"
                );
                updates += 1;
            }
        }
        let mean = learner.greedy(0, &[0.0]).unwrap().omega;
        assert!(mean[0] > 0.5, "seed {seed}: mean {mean:?}");
        along += mean[0] / 8.0;
    }
    assert!(along > 2.0, "mean omega_1 over seeds {along}");
}

#[test]
fn an_importance_weighted_learner_with_a_bonus_resumes_identically() {
    let config = HirepsConfig {
        reuse_weighting: ReuseWeighting::Importance,
        final_distance_bonus: 0.5,
        ..config()
    };
    let reward = |omega: &[f64]| -(omega[0] - 2.0).powi(2) - omega[1].powi(2);
    let mut learner = Hireps::new(config, SHAPE, &initial(), 5).unwrap();
    for _ in 0..35 {
        let episode = play(&mut learner, reward);
        learner.record(episode).unwrap();
    }
    assert_eq!(learner.iteration(), 3);
    let text = serde_json::to_string(&learner).unwrap();
    assert!(
        text.contains("window_log_densities"),
        "the densities are not kept"
    );
    let mut restored: Hireps = serde_json::from_str(&text).unwrap();
    for _ in 0..25 {
        let episode = play(&mut learner, reward);
        assert_eq!(play(&mut restored, reward), episode);
        let (a, b) = (
            learner.record(episode.clone()).unwrap(),
            restored.record(episode).unwrap(),
        );
        assert_eq!(a.map(|r| r.to_string()), b.map(|r| r.to_string()));
    }
    assert_eq!(learner.iteration(), 6);
    assert_eq!(learner.policies(), restored.policies());
}

#[test]
fn bad_bonus_settings_are_named() {
    let cases = [
        (
            HirepsConfig {
                final_distance_bonus: -1.0,
                ..config()
            },
            "final_distance_bonus",
        ),
        (
            HirepsConfig {
                final_distance_bonus: 1.0,
                final_distance_origin: vec![0.0, 0.0],
                ..config()
            },
            "final_distance_origin",
        ),
        (
            HirepsConfig {
                final_distance_origin: vec![f64::NAN],
                ..config()
            },
            "final_distance_origin",
        ),
    ];
    for (config, field) in cases {
        match Hireps::new(config, SHAPE, &initial(), 0) {
            Err(LearnerError::InvalidConfig { field: named, .. }) => assert_eq!(named, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
