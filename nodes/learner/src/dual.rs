//! The dual function g(theta_1..K+1, eta_1..K+1, xi_1..K) of time-indexed HiREPS, its analytic
//! gradient, and its bounded minimisation.
//!
//! With advantages `A_{k,i} = R_{k,i} + theta_{k+1}^T phi(s_{k+1,i}) - theta_k^T phi(s_{k,i})` and
//! old responsibilities `p~_k(o|i)`, the weights of step k are
//! `w_{k,i,o} ∝ p~_k(o|i)^(1 + xi_k/eta_k) exp(A_{k,i}/eta_k)` and of the final state
//! distribution `w_{K+1,i} ∝ exp((r_{K+1,i} - theta_{K+1}^T phi(s_{K+1,i}))/eta_{K+1})`. Then
//!
//! ```text
//! g = theta_1^T phi0_hat + sum_k [eta_k eps + xi_k kappa_k + eta_k log(Z_k / N)]
//!     + eta_{K+1} eps + eta_{K+1} log(Z_{K+1} / N)
//! ```
//!
//! (the time-indexed dual of the paper's appendix; `docs/hireps.md` states it with its gradient
//! and the numerics). Everything is computed in log space with a max shift.

use crate::solver::{SolverOptions, minimise};
use nalgebra::DMatrix;

/// Smallest responsibility taken into a logarithm.
pub const MIN_RESPONSIBILITY: f64 = 1e-300;

/// The sample data that define one dual function.
#[derive(Debug, Clone)]
pub struct DualProblem {
    /// Decision steps K.
    pub steps: usize,
    /// Samples N.
    pub samples: usize,
    /// Options per step.
    pub options: usize,
    /// Features of the states of step k = 1..K, stored samples x features (each feature's values
    /// contiguous, so both products with it are long, vectorisable loops); index 0 is step 1.
    /// With a final-state distribution one more entry holds those of s_{K+1}.
    features: Vec<DMatrix<f64>>,
    /// Step rewards R_{k,i}, K vectors of N (already scaled).
    pub rewards: Vec<Vec<f64>>,
    /// Final rewards r_{K+1,i} (already scaled) when the final state distribution has its own KL
    /// bound and value function V_{K+1} (the paper's appendix); `None` when the final reward is
    /// already part of R_K and V_{K+1} = 0.
    pub final_rewards: Option<Vec<f64>>,
    /// log p~_k(o|i), K matrices of options x samples, clamped at log(1e-300).
    pub log_responsibilities: Vec<DMatrix<f64>>,
    /// p~_k(o|i) = exp of `log_responsibilities`, kept to spare exponentials.
    responsibilities: Vec<DMatrix<f64>>,
    /// phi0_hat: the mean features of the observed initial states.
    phi0_hat: Vec<f64>,
    /// KL bound epsilon.
    pub epsilon: f64,
    /// Entropy bound kappa per step (absolute nats).
    pub kappa: Vec<f64>,
    /// log q(i): the sample distribution every block's KL bound is taken against, summing to
    /// one (importance weights of reused episodes). `None`: uniform, q(i) = 1 / N.
    log_sample_weights: Option<Vec<f64>>,
}

/// The weights the dual's solution defines.
#[derive(Debug, Clone)]
pub struct DualWeights {
    /// w_{k,i,o}, K matrices of options x samples, each summing to one.
    pub steps: Vec<DMatrix<f64>>,
    /// w_{K+1,i}, summing to one, when the problem has a final-state distribution.
    pub terminal: Option<Vec<f64>>,
    /// Realised KL(w || q) per step, then of the final-state distribution if there is one.
    pub kl: Vec<f64>,
    /// Expected responsibility entropy E_w[-log p~] per step.
    pub entropy: Vec<f64>,
}

/// One KL-bounded distribution at a point x: its normaliser and weights.
struct Block {
    /// log Z_k (including the max shift).
    log_z: f64,
    /// A_{k,i} / eta_k (steps) or (r_i - V_{K+1,i}) / eta_{K+1} (final states).
    scaled_advantage: Vec<f64>,
    /// 1 + xi_k / eta_k (1 for the final states).
    power: f64,
    /// Normalised w_{k,i,o}, sample-major (options per sample contiguous); one per sample for
    /// the final states.
    weights: Vec<f64>,
    /// sum_o w_{k,i,o} per sample.
    marginal: Vec<f64>,
}

impl DualProblem {
    /// A dual from its sample data (see the fields); `features[k]` is features x samples.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        steps: usize,
        options: usize,
        features: Vec<DMatrix<f64>>,
        rewards: Vec<Vec<f64>>,
        final_rewards: Option<Vec<f64>>,
        log_responsibilities: Vec<DMatrix<f64>>,
        epsilon: f64,
        kappa: Vec<f64>,
    ) -> Self {
        let responsibilities = log_responsibilities
            .iter()
            .map(|m| m.map(f64::exp))
            .collect();
        let phi0_hat = features[0].column_mean().as_slice().to_vec();
        let samples = features[0].ncols();
        let features = features.iter().map(DMatrix::transpose).collect();
        Self {
            phi0_hat,
            steps,
            samples,
            options,
            features,
            rewards,
            final_rewards,
            log_responsibilities,
            responsibilities,
            epsilon,
            kappa,
            log_sample_weights: None,
        }
    }

    /// The same problem with the KL bounds taken against a weighted sample distribution:
    /// `log_weights[i]` = log q(i), N values of a normalised distribution, the same for every
    /// block (a distribution per block could not meet the feature matching between steps at
    /// w = q). Then `log(Z_k / N)` becomes `log sum_i q(i) u_{k,i}`.
    pub fn with_sample_weights(mut self, log_weights: Vec<f64>) -> Self {
        debug_assert_eq!(log_weights.len(), self.samples);
        self.log_sample_weights = Some(log_weights);
        self
    }

    /// What `log_z` is reduced by to give log E_q[u]: log N for uniform samples, 0 for weighted
    /// ones (their log q is inside `log_z`).
    fn log_normaliser_offset(&self) -> f64 {
        match self.log_sample_weights {
            None => (self.samples as f64).ln(),
            Some(_) => 0.0,
        }
    }

    /// Length of theta_k (k is 0-based, 0..=K).
    fn theta_len(&self, k: usize) -> usize {
        self.features[k].ncols()
    }

    /// Offset of theta_k in the parameter vector.
    fn theta_offset(&self, k: usize) -> usize {
        (0..k).map(|j| self.theta_len(j)).sum()
    }

    /// Distributions with a KL bound: K steps, plus the final states if they have their own.
    fn blocks(&self) -> usize {
        self.features.len()
    }

    /// Offset of eta_1 (one eta per block follows), then xi_1..xi_K.
    fn eta_offset(&self) -> usize {
        self.theta_offset(self.blocks())
    }

    /// Number of dual variables.
    pub fn dimension(&self) -> usize {
        self.eta_offset() + self.blocks() + self.steps
    }

    /// eta_k (0-based k, one per block).
    pub fn eta(&self, x: &[f64], k: usize) -> f64 {
        x[self.eta_offset() + k]
    }

    /// xi_k (0-based k in 0..K).
    pub fn xi(&self, x: &[f64], k: usize) -> f64 {
        x[self.eta_offset() + self.blocks() + k]
    }

    /// The starting point: theta = 0, eta = 1 (rewards are scaled to unit spread), xi = 0.
    pub fn initial_point(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.dimension()];
        let eta = self.eta_offset();
        x[eta..eta + self.blocks()].fill(1.0);
        x
    }

    /// Box bounds per variable: theta free, eta in [1e-6, 1e8], xi in [0, 1e8].
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        let mut b = vec![(f64::NEG_INFINITY, f64::INFINITY); self.eta_offset()];
        b.extend(std::iter::repeat_n((1e-6, 1e8), self.blocks()));
        b.extend(std::iter::repeat_n((0.0, 1e8), self.steps));
        b
    }

    /// Block k (0-based; k == K is the final-state distribution) at `x`.
    ///
    /// `u_{i,o} = exp(A_i / eta) p~(o|i)^(1 + xi/eta)` is computed as `exp(A_i/eta - max) *
    /// p~^(1 + xi/eta)`: one exponential per sample, and per entry only while xi > 0.
    fn block(&self, x: &[f64], k: usize, values: &[Vec<f64>]) -> Block {
        let n = self.samples;
        let eta = self.eta(x, k);
        let mut scaled_advantage = vec![0.0; n];
        let reward: &[f64] = if k < self.steps {
            &self.rewards[k]
        } else {
            self.final_rewards.as_deref().unwrap_or_default()
        };
        let inverse_eta = 1.0 / eta;
        // V_{k+1}: the next block's values; none after the last step or for the final states.
        let next = values.get(k + 1).filter(|_| k < self.steps);
        for i in 0..n {
            let v_next = next.map_or(0.0, |v| v[i]);
            scaled_advantage[i] = (reward[i] + v_next - values[k][i]) * inverse_eta;
        }
        let log_q = self.log_sample_weights.as_deref();
        let shifted = |i: usize| scaled_advantage[i] + log_q.map_or(0.0, |q| q[i]);
        let max = (0..n).map(shifted).fold(f64::NEG_INFINITY, f64::max);
        let mut marginal: Vec<f64> = (0..n).map(|i| (shifted(i) - max).exp()).collect();
        let (power, mut weights) = if k < self.steps {
            let xi = self.xi(x, k);
            let power = 1.0 + xi / eta;
            let width = self.options;
            let mut w = vec![0.0; n * width];
            let source = if xi == 0.0 {
                self.responsibilities[k].as_slice()
            } else {
                self.log_responsibilities[k].as_slice()
            };
            for i in 0..n {
                let factor = marginal[i];
                let row = &mut w[i * width..(i + 1) * width];
                let src = &source[i * width..(i + 1) * width];
                let mut sum = 0.0;
                for (wo, so) in row.iter_mut().zip(src) {
                    *wo = factor * if xi == 0.0 { *so } else { (power * so).exp() };
                    sum += *wo;
                }
                marginal[i] = sum;
            }
            (power, w)
        } else {
            (1.0, marginal.clone())
        };
        let total: f64 = marginal.iter().sum();
        let inverse = 1.0 / total;
        weights.iter_mut().for_each(|w| *w *= inverse);
        marginal.iter_mut().for_each(|w| *w *= inverse);
        Block {
            log_z: max + total.ln(),
            scaled_advantage,
            power,
            weights,
            marginal,
        }
    }

    /// V_k(s_{k,i}) of every block at `x`: sum_j theta_j phi_j, one long axpy per feature.
    fn all_values(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.blocks())
            .map(|k| {
                let off = self.theta_offset(k);
                let mut values = vec![0.0; self.samples];
                for (j, column) in self.features[k]
                    .as_slice()
                    .chunks_exact(self.samples)
                    .enumerate()
                {
                    let t = x[off + j];
                    values.iter_mut().zip(column).for_each(|(v, f)| *v += t * f);
                }
                values
            })
            .collect()
    }

    /// g(x) and its gradient.
    pub fn value_and_gradient(&self, x: &[f64]) -> (f64, Vec<f64>) {
        let ln_n = self.log_normaliser_offset();
        let blocks = self.blocks();
        let values = self.all_values(x);
        let mut grad = vec![0.0; self.dimension()];
        let d0 = self.theta_len(0);
        let mut g: f64 = x[..d0].iter().zip(&self.phi0_hat).map(|(t, p)| t * p).sum();
        grad[..d0].copy_from_slice(&self.phi0_hat);
        for k in 0..blocks {
            let eta = self.eta(x, k);
            let block = self.block(x, k, &values);
            // -sum_i w_{k,i} phi_k(s_{k,i}) into dg/dtheta_k, + into dg/dtheta_{k+1}.
            add_weighted_columns(
                &mut grad,
                self.theta_offset(k),
                &self.features[k],
                &block.marginal,
                -1.0,
            );
            if k + 1 < blocks {
                add_weighted_columns(
                    &mut grad,
                    self.theta_offset(k + 1),
                    &self.features[k + 1],
                    &block.marginal,
                    1.0,
                );
            }
            let weighted_a: f64 = block
                .marginal
                .iter()
                .zip(&block.scaled_advantage)
                .map(|(w, a)| w * a * eta)
                .sum();
            g += eta * self.epsilon + eta * (block.log_z - ln_n);
            let eta_idx = self.eta_offset() + k;
            if k < self.steps {
                let xi = self.xi(x, k);
                let lp = self.log_responsibilities[k].as_slice();
                let weighted_lp: f64 = block.weights.iter().zip(lp).map(|(w, l)| w * l).sum();
                g += xi * self.kappa[k];
                grad[eta_idx] =
                    self.epsilon + block.log_z - ln_n - (weighted_a + xi * weighted_lp) / eta;
                grad[self.eta_offset() + blocks + k] = self.kappa[k] + weighted_lp;
            } else {
                grad[eta_idx] = self.epsilon + block.log_z - ln_n - weighted_a / eta;
            }
        }
        (g, grad)
    }

    /// The weights at `x`, with realised KL and responsibility entropy per step.
    pub fn weights(&self, x: &[f64]) -> DualWeights {
        let values = self.all_values(x);
        let ln_n = self.log_normaliser_offset();
        let mut steps = Vec::with_capacity(self.steps);
        let mut kl = Vec::with_capacity(self.blocks());
        let mut entropy = Vec::with_capacity(self.steps);
        let mut terminal = None;
        for k in 0..self.blocks() {
            let block = self.block(x, k, &values);
            // KL(w || q) with q_{i,o} = p~(o|i) q(i) (steps) or q(i) (final states), using
            // log w - log q = A/eta + (xi/eta) log p~ - log Z + log N (q(i) = 1 / N; weighted
            // samples have their log q(i) inside log Z, and no log N).
            let width = block.weights.len() / self.samples;
            let lp = (k < self.steps).then(|| self.log_responsibilities[k].as_slice());
            let mut divergence = 0.0;
            for (idx, w) in block.weights.iter().enumerate() {
                if *w > 0.0 {
                    let extra = lp.map_or(0.0, |lp| (block.power - 1.0) * lp[idx]);
                    divergence +=
                        w * (block.scaled_advantage[idx / width] + extra - block.log_z + ln_n);
                }
            }
            kl.push(divergence.max(0.0));
            match lp {
                Some(lp) => {
                    entropy.push(
                        -block
                            .weights
                            .iter()
                            .zip(lp)
                            .map(|(w, l)| w * l)
                            .sum::<f64>(),
                    );
                    steps.push(DMatrix::from_vec(self.options, self.samples, block.weights));
                }
                None => terminal = Some(block.weights),
            }
        }
        DualWeights {
            steps,
            terminal,
            kl,
            entropy,
        }
    }

    /// The largest feature-matching residual (|dg/dtheta|_inf) at `x`.
    pub fn feature_mismatch(&self, x: &[f64]) -> f64 {
        let (_, grad) = self.value_and_gradient(x);
        grad[..self.eta_offset()]
            .iter()
            .fold(0.0, |m, v| m.max(v.abs()))
    }
}

/// What the solver returned.
#[derive(Debug, Clone)]
pub struct DualSolution {
    /// The minimiser (theta, eta, xi).
    pub x: Vec<f64>,
    /// g at the minimiser.
    pub value: f64,
    /// Function/gradient evaluations the solver used.
    pub evaluations: usize,
    /// The solver's own verdict.
    pub converged: bool,
    /// The solver's message.
    pub message: String,
}

/// grad[offset..offset + features] += sign * sum_i weights[i] * features[i, :].
fn add_weighted_columns(
    grad: &mut [f64],
    offset: usize,
    features: &DMatrix<f64>,
    weights: &[f64],
    sign: f64,
) {
    let columns = features.as_slice().chunks_exact(features.nrows());
    for (g, column) in grad[offset..offset + features.ncols()]
        .iter_mut()
        .zip(columns)
    {
        *g += sign * dot(column, weights);
    }
}

/// A dot product with four partial sums, so the compiler can use vector registers.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    acc[0] + acc[1] + acc[2] + acc[3] + tail
}

/// Minimises the dual under its box bounds (projected L-BFGS, [`crate::solver`]), from `start`
/// when it fits (the previous update's solution is a good guess: features and rewards change
/// little between updates) or else from [`DualProblem::initial_point`].
pub fn solve(problem: &DualProblem, max_iterations: usize, start: Option<&[f64]>) -> DualSolution {
    let bounds = problem.bounds();
    let start = match start {
        Some(x) if x.len() == problem.dimension() && x.iter().all(|v| v.is_finite()) => x.to_vec(),
        _ => problem.initial_point(),
    };
    let options = SolverOptions {
        max_iterations,
        ..SolverOptions::default()
    };
    let minimum = minimise(|x| problem.value_and_gradient(x), &start, &bounds, options);
    DualSolution {
        x: minimum.x,
        value: minimum.value,
        evaluations: minimum.evaluations,
        converged: minimum.converged,
        message: minimum.message.to_string(),
    }
}
