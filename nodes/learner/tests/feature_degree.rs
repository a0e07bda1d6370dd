//! `feature_degree`: the value functions' polynomial degree changes the update, and a degree
//! below the paper's 2 is refused.

mod common;

use common::SHAPE;
use learner::{EpisodeSample, Hireps, HirepsConfig};

fn learner(feature_degree: usize) -> Hireps {
    let config = HirepsConfig {
        episodes_per_iteration: 60,
        feature_degree,
        ..HirepsConfig::default()
    };
    common::toy_learner_with(config, 5)
}

/// Episodes whose final reward is a quartic of the final state, so V_2 is not quadratic.
fn episodes(l: &mut Hireps) -> Vec<EpisodeSample> {
    (0..60)
        .map(|i| {
            let start = vec![0.02 * i as f64, -0.01 * i as f64];
            common::play_episode(
                l,
                SHAPE.steps,
                start,
                |_, w| -0.1 * w[2] * w[2],
                |s, w| vec![s[0] + w[0], s[1] + w[1]],
                |s| -(s[0].powi(4) + s[1].powi(4)),
            )
        })
        .collect()
}

#[test]
fn a_higher_feature_degree_changes_the_update() {
    let (mut quadratic, mut quartic) = (learner(2), learner(4));
    let samples = episodes(&mut quadratic);
    assert_eq!(samples, episodes(&mut quartic), "same seed, same episodes");
    let (a, b) = (quadratic.update(&samples), quartic.update(&samples));
    assert!(a.applied && b.applied, "{a}\n{b}");
    for kl in a.kl.iter().chain(&b.kl) {
        assert!(*kl <= 0.5 * 1.1, "{a}\n{b}");
    }
    let first_step_mean = |l: &Hireps| l.policies()[0].options[0].gain().clone();
    let change = (first_step_mean(&quadratic) - first_step_mean(&quartic)).norm();
    assert!(
        change > 1e-3,
        "degree 4 gave the same first-step policy ({change})"
    );
}

#[test]
fn a_degree_below_two_is_refused() {
    let config = HirepsConfig {
        feature_degree: 1,
        ..HirepsConfig::default()
    };
    let err = config.validate().unwrap_err();
    assert!(err.to_string().contains("feature_degree"), "{err}");
}
