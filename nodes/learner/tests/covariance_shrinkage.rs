//! `covariance_shrinkage`: the new option covariance is the given mix of the old one and the
//! weighted-ML estimate; the mean is the same weighted-ML fit.

mod common;

use common::SHAPE;
use learner::{EpisodeSample, Hireps, HirepsConfig};

fn learner(covariance_shrinkage: f64) -> Hireps {
    let config = HirepsConfig {
        episodes_per_iteration: 40,
        options: 1,
        covariance_shrinkage,
        ..HirepsConfig::default()
    };
    common::toy_learner_with(config, 9)
}

fn episodes(l: &mut Hireps) -> Vec<EpisodeSample> {
    (0..40)
        .map(|i| {
            common::play_episode(
                l,
                SHAPE.steps,
                vec![0.05 * i as f64, 0.0],
                |_, w| -(w[0] - 1.0).powi(2) - w[1] * w[1] - w[2] * w[2],
                |s, w| vec![s[0] + w[0], s[1] + w[1]],
                |_| 0.0,
            )
        })
        .collect()
}

#[test]
fn shrinkage_mixes_the_old_covariance_into_the_new() {
    let (mut plain, mut shrunk) = (learner(0.0), learner(0.4));
    let old: Vec<_> = plain
        .policies()
        .iter()
        .map(|p| p.options[0].covariance().clone())
        .collect();
    let samples = episodes(&mut plain);
    assert_eq!(samples, episodes(&mut shrunk), "same seed, same episodes");
    let (a, b) = (plain.update(&samples), shrunk.update(&samples));
    assert!(a.applied && b.applied, "{a}\n{b}");
    for (k, old) in old.iter().enumerate() {
        let (p, s) = (
            &plain.policies()[k].options[0],
            &shrunk.policies()[k].options[0],
        );
        let expected = old * 0.4 + p.covariance() * 0.6;
        assert!((s.covariance() - &expected).norm() < 1e-9, "step {k}");
        assert!(
            (s.covariance() - p.covariance()).norm() > 1e-3,
            "step {k}: no effect"
        );
        assert!(
            (s.gain() - p.gain()).norm() < 1e-9,
            "step {k}: the mean changed"
        );
    }
    assert!(
        b.exploration.iter().zip(&a.exploration).all(|(s, p)| s > p),
        "{a}\n{b}"
    );
}

#[test]
fn shrinkage_outside_zero_to_one_is_refused() {
    for bad in [-0.1, 1.0, f64::NAN] {
        let config = HirepsConfig {
            covariance_shrinkage: bad,
            ..HirepsConfig::default()
        };
        let err = config.validate().unwrap_err();
        assert!(err.to_string().contains("covariance_shrinkage"), "{err}");
    }
}
