//! Degenerate inputs give a clear error or a safe unchanged policy, never a panic or NaN.

mod common;

use learner::{EpisodeSample, Hireps, HirepsConfig, InitialPolicy, LearnerError};

use common::SHAPE;

fn learner() -> Hireps {
    common::toy_learner(10, 1)
}

/// An episode played by the learner with rewards from `reward(step, omega)`; the state moves
/// by the first two parameters.
fn play(l: &mut Hireps, i: usize, reward: impl Fn(usize, &[f64]) -> f64) -> EpisodeSample {
    let start = vec![0.1 * i as f64, -0.05 * i as f64];
    let next = |s: &[f64], w: &[f64]| vec![s[0] + w[0], s[1] + w[1]];
    common::play_episode(l, SHAPE.steps, start, reward, next, |_| 0.0)
}

fn all_finite(l: &Hireps) -> bool {
    l.policies().iter().all(|p| {
        p.options.iter().all(|o| {
            o.gain().iter().all(|v| v.is_finite()) && o.covariance().iter().all(|v| v.is_finite())
        }) && p.gating.prior().iter().all(|v| v.is_finite())
    })
}

#[test]
fn equal_rewards_keep_the_policy() {
    let mut l = learner();
    let before = l.policies().to_vec();
    let samples: Vec<_> = (0..10).map(|i| play(&mut l, i, |_, _| 1.0)).collect();
    let report = l.update(&samples);
    assert!(!report.applied);
    assert!(report.reason.unwrap().contains("equal"));
    assert_eq!(l.policies(), &before[..]);
}

#[test]
fn single_sample_keeps_the_policy() {
    let mut l = learner();
    let before = l.policies().to_vec();
    let one = vec![play(&mut l, 0, |_, w| -w[0] * w[0])];
    let report = l.update(&one);
    assert!(!report.applied, "{report}");
    assert_eq!(l.policies(), &before[..]);
}

#[test]
fn nan_and_infinite_rewards_are_refused_with_a_named_error() {
    let mut l = learner();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = play(&mut l, 0, |k, _| if k == 1 { bad } else { 0.0 });
        let err = l.record(e).unwrap_err();
        assert!(matches!(err, LearnerError::NonFinite { .. }), "{err}");
        assert!(err.to_string().contains("step rewards"), "{err}");
    }
    let mut e = play(&mut l, 0, |_, _| 0.0);
    e.final_reward = f64::NAN;
    assert!(
        l.record(e)
            .unwrap_err()
            .to_string()
            .contains("final reward")
    );
}

#[test]
fn wrong_lengths_are_refused() {
    let mut l = learner();
    assert!(matches!(
        l.decide(0, &[1.0]),
        Err(LearnerError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        l.decide(5, &[1.0, 2.0]),
        Err(LearnerError::OutOfRange { .. })
    ));
    assert!(matches!(
        l.decide(0, &[f64::NAN, 2.0]),
        Err(LearnerError::NonFinite { .. })
    ));
    let mut e = play(&mut l, 0, |_, _| 0.0);
    e.omegas[1].pop();
    assert!(l.record(e).unwrap_err().to_string().contains("omega_2"));
}

/// Rewards that single out the samples of one option starve the others: they must keep their old
/// parameters, and nothing may become NaN.
#[test]
fn starved_options_stay_finite() {
    let mut l = learner();
    for round in 0..5 {
        let samples: Vec<_> = (0..10)
            .map(|i| {
                play(
                    &mut l,
                    i,
                    |_, w| if w[2] > 0.0 { 0.0 } else { -1e6 * w[2].abs() },
                )
            })
            .collect();
        let report = l.update(&samples);
        assert!(all_finite(&l), "round {round}: {report}");
    }
}

/// Rewards are scaled before the solve, so 1e-9 and 1e9 times the same rewards give the same
/// update (up to rounding), and both stay finite.
#[test]
fn extreme_reward_scales_give_the_same_update() {
    let kls: Vec<Vec<f64>> = [1e-9, 1.0, 1e9]
        .iter()
        .map(|scale| {
            let mut l = learner();
            let samples: Vec<_> = (0..60)
                .map(|i| {
                    play(&mut l, i, |_, w| {
                        -scale * w.iter().map(|v| v * v).sum::<f64>()
                    })
                })
                .collect();
            let report = l.update(&samples);
            assert!(report.applied, "scale {scale}: {report}");
            assert!(all_finite(&l));
            report.kl
        })
        .collect();
    for kl in &kls[1..] {
        for (a, b) in kl.iter().zip(&kls[0]) {
            assert!((a - b).abs() < 1e-3, "{kls:?}");
        }
    }
}

#[test]
fn bad_configuration_names_the_key() {
    let init = InitialPolicy {
        mean: vec![0.0; 3],
        std: vec![1.0; 3],
        option_spread: 1.0,
        covariance: None,
    };
    let config = HirepsConfig {
        epsilon: -1.0,
        ..HirepsConfig::default()
    };
    let err = Hireps::new(config, SHAPE, &init, 1).unwrap_err();
    assert!(err.to_string().contains("epsilon"), "{err}");
    let parsed: Result<HirepsConfig, _> = serde_json::from_str(r#"{"epsilon": 0.5, "kapa": 1.0}"#);
    assert!(parsed.unwrap_err().to_string().contains("kapa"));
}

/// After every applied update the realised KL of every step stays within the bound: the solver
/// meets epsilon to 1% here (the learner itself refuses anything above epsilon * 1.1).
#[test]
fn realised_kl_stays_within_the_bound() {
    let mut l = learner();
    let mut applied = 0;
    for _ in 0..6 {
        let samples: Vec<_> = (0..60)
            .map(|i| {
                play(&mut l, i, |k, w| {
                    -((w[0] - 0.5 * k as f64).powi(2) + w[1].powi(2))
                })
            })
            .collect();
        let report = l.update(&samples);
        assert!(report.applied, "{report}");
        applied += 1;
        for (k, kl) in report.kl.iter().enumerate() {
            assert!(
                *kl <= 0.5 * 1.01,
                "step {}: KL {kl} above 0.5 + 1%: {report}",
                k + 1
            );
        }
    }
    assert_eq!(applied, 6);
}
