//! The dual's analytic gradient against central finite differences on random data.

use learner::dual::DualProblem;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A random dual with `steps` steps, N samples, 3 options and 5 features per option.
fn random_problem(steps: usize, samples: usize, seed: u64, final_state: bool) -> DualProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let options = 3;
    let normal = |r: &mut ChaCha8Rng| r.sample::<f64, _>(StandardNormal);
    let blocks = if final_state { steps + 1 } else { steps };
    let features = (0..blocks)
        .map(|k| {
            let rows = if k < steps { 5 * options } else { 5 };
            DMatrix::from_fn(rows, samples, |_, _| normal(&mut rng))
        })
        .collect();
    let log_responsibilities = (0..steps)
        .map(|_| {
            let mut m = DMatrix::from_fn(options, samples, |_, _| rng.random::<f64>() + 0.05);
            for mut c in m.column_iter_mut() {
                let s = c.sum();
                c.iter_mut().for_each(|v| *v = (*v / s).ln());
            }
            m
        })
        .collect();
    DualProblem::new(
        steps,
        options,
        features,
        (0..steps)
            .map(|_| (0..samples).map(|_| normal(&mut rng)).collect())
            .collect(),
        final_state.then(|| (0..samples).map(|_| normal(&mut rng)).collect()),
        log_responsibilities,
        0.5,
        vec![0.7; steps],
    )
}

/// A random interior point: theta ~ N(0, 0.3^2), eta in [0.5, 2], xi in [0.1, 1].
fn random_point(problem: &DualProblem, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = problem.initial_point();
    let bounds = problem.bounds();
    for (v, (lo, _)) in x.iter_mut().zip(&bounds) {
        *v = if lo.is_infinite() {
            0.3 * rng.sample::<f64, _>(StandardNormal)
        } else if *lo > 0.0 {
            0.5 + 1.5 * rng.random::<f64>()
        } else {
            0.1 + 0.9 * rng.random::<f64>()
        };
    }
    x
}

/// Random normalised log sample weights of `problem`'s samples.
fn random_sample_weights(problem: &DualProblem, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let raw: Vec<f64> = (0..problem.samples)
        .map(|_| rng.random::<f64>() + 0.01)
        .collect();
    let total: f64 = raw.iter().sum();
    raw.iter().map(|w| (w / total).ln()).collect()
}

fn check_gradient(steps: usize) {
    for (seed, final_state) in (0..6).map(|s| (s, s % 2 == 1)) {
        let mut problem = random_problem(steps, 40, seed, final_state);
        if seed >= 4 {
            // The last two draws take their KL bounds against weighted samples.
            let weights = random_sample_weights(&problem, seed);
            problem = problem.with_sample_weights(weights);
        }
        let x = random_point(&problem, 100 + seed);
        let (_, grad) = problem.value_and_gradient(&x);
        for j in 0..x.len() {
            let h = 1e-5 * x[j].abs().max(1.0);
            let mut plus = x.clone();
            let mut minus = x.clone();
            plus[j] += h;
            minus[j] -= h;
            let fd = (problem.value_and_gradient(&plus).0 - problem.value_and_gradient(&minus).0)
                / (2.0 * h);
            let rel = (fd - grad[j]).abs() / grad[j].abs().max(fd.abs()).max(1e-3);
            assert!(
                rel < 1e-6,
                "K={steps} seed {seed} final-state {final_state} coordinate {j}: analytic {} vs finite difference {fd} (rel {rel:.2e})",
                grad[j]
            );
        }
    }
}

#[test]
fn gradient_matches_finite_differences_episodic() {
    check_gradient(1);
}

#[test]
fn gradient_matches_finite_differences_time_indexed() {
    check_gradient(3);
}

#[test]
fn solved_dual_meets_constraints() {
    let problem = random_problem(3, 200, 11, false);
    let solution = learner::dual::solve(&problem, 1000, None);
    assert!(solution.value.is_finite(), "{}", solution.message);
    let weights = problem.weights(&solution.x);
    for (k, kl) in weights.kl.iter().enumerate() {
        assert!(
            *kl <= 0.5 * 1.02,
            "step {k}: KL {kl} above 0.5 (2% tolerance)"
        );
    }
    for (k, h) in weights.entropy.iter().enumerate() {
        assert!(
            *h <= 0.7 * 1.02,
            "step {k}: entropy {h} above kappa 0.7 (2% tolerance)"
        );
    }
    let mismatch = problem.feature_mismatch(&solution.x);
    assert!(
        mismatch < 5e-3,
        "feature mismatch {mismatch} (toolbox criterion 5e-3)"
    );
}

#[test]
fn uniform_sample_weights_give_the_unweighted_dual() {
    for final_state in [false, true] {
        let problem = random_problem(3, 50, 21, final_state);
        let uniform = vec![-(50f64).ln(); 50];
        let weighted = problem.clone().with_sample_weights(uniform);
        let x = random_point(&problem, 22);
        let (g, grad) = problem.value_and_gradient(&x);
        let (gw, gradw) = weighted.value_and_gradient(&x);
        assert!((g - gw).abs() <= 1e-12 * g.abs().max(1.0), "{g} vs {gw}");
        for (a, b) in grad.iter().zip(&gradw) {
            assert!((a - b).abs() <= 1e-10 * a.abs().max(1.0), "{a} vs {b}");
        }
        let (w, ww) = (problem.weights(&x), weighted.weights(&x));
        for (a, b) in w.kl.iter().zip(&ww.kl) {
            assert!((a - b).abs() <= 1e-10, "KL {a} vs {b}");
        }
    }
}

#[test]
fn a_weighted_dual_meets_its_bound_against_the_weighted_samples() {
    let problem = random_problem(3, 200, 11, false);
    let mut weights = random_sample_weights(&problem, 12);
    // A sample of weight ~0 may not be given weight by the new distribution either.
    let total: f64 = weights[1..].iter().map(|l| l.exp()).sum();
    weights[0] = -700.0;
    weights[1..].iter_mut().for_each(|l| *l -= total.ln());
    let problem = problem.with_sample_weights(weights);
    let solution = learner::dual::solve(&problem, 1000, None);
    assert!(solution.value.is_finite(), "{}", solution.message);
    let result = problem.weights(&solution.x);
    for (k, kl) in result.kl.iter().enumerate() {
        assert!(*kl <= 0.5 * 1.02, "step {k}: KL {kl} against q above 0.5");
    }
    for (k, step) in result.steps.iter().enumerate() {
        let first: f64 = step.column(0).sum();
        assert!(
            first < 1e-200,
            "step {k}: the q ~ 0 sample got weight {first}"
        );
    }
    let mismatch = problem.feature_mismatch(&solution.x);
    assert!(mismatch < 5e-3, "feature mismatch {mismatch}");
}
