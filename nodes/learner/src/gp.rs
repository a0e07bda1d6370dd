//! Gaussian-process regression with an ARD squared-exponential kernel: the probabilistic
//! forward model of the model-based learner ([`crate::ModelBased`]).
//!
//! Several outputs share one kernel (one Cholesky factor serves them all); inputs and outputs are
//! standardised from the data, so the hyperparameters are in units of the data's spread:
//!
//! ```text
//! k(x, x') = sf^2 exp(-1/2 sum_d (x_d - x'_d)^2 / l_d^2) + sn^2 [x = x']
//! ```
//!
//! Hyperparameters (log l_d, log sf, log sn) maximise the marginal likelihood summed over the
//! outputs, by the crate's projected L-BFGS within fixed bounds (Rasmussen & Williams 2006,
//! ch. 5.4: the gradient is 1/2 tr((alpha alpha^T - m K^-1) dK/dtheta)).
//!
//! Why not a crate: `friedrich` (nalgebra) has no ARD gradient, `egobox-gp` brings ndarray and
//! linfa beside nalgebra; the model here is about 300 lines on the crate's own solver.

use crate::error::{LearnerError, Result};
use crate::features::Standardiser;
use crate::solver::{self, SolverOptions};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Bounds of log length scales (standardised input units): from very local to almost constant.
const LOG_LENGTHSCALE_BOUNDS: (f64, f64) = (-3.0, 5.0);
/// Bounds of the log signal standard deviation (standardised output units).
const LOG_SIGNAL_BOUNDS: (f64, f64) = (-4.0, 2.5);
/// Bounds of the log noise standard deviation: at least 1e-3 of the outputs' spread keeps the
/// kernel matrix well conditioned even for a deterministic simulator.
const LOG_NOISE_BOUNDS: (f64, f64) = (-6.9, 0.5);

/// The kernel's hyperparameters, in logs (standardised units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hyperparameters {
    /// log l_d, one per input dimension.
    pub log_lengthscales: Vec<f64>,
    /// log sf.
    pub log_signal_std: f64,
    /// log sn.
    pub log_noise_std: f64,
}

impl Hyperparameters {
    /// A neutral start for `inputs` dimensions: unit length scales, unit signal, 10 % noise.
    pub fn initial(inputs: usize) -> Self {
        Self {
            log_lengthscales: vec![1.0; inputs],
            log_signal_std: 0.0,
            log_noise_std: 0.1f64.ln(),
        }
    }

    fn to_vector(&self) -> Vec<f64> {
        let mut v = self.log_lengthscales.clone();
        v.extend([self.log_signal_std, self.log_noise_std]);
        v
    }

    fn from_vector(v: &[f64]) -> Self {
        let d = v.len() - 2;
        Self {
            log_lengthscales: v[..d].to_vec(),
            log_signal_std: v[d],
            log_noise_std: v[d + 1],
        }
    }

    fn bounds(inputs: usize) -> Vec<(f64, f64)> {
        let mut b = vec![LOG_LENGTHSCALE_BOUNDS; inputs];
        b.extend([LOG_SIGNAL_BOUNDS, LOG_NOISE_BOUNDS]);
        b
    }

    pub(crate) fn check(&self, inputs: usize) -> Result<()> {
        crate::error::expect_len("GP length scales", inputs, self.log_lengthscales.len())?;
        crate::error::expect_finite("GP hyperparameters", &self.to_vector())
    }
}

/// Columns of `x` divided by the length scales: the kernel is then exp(-|z - z'|^2 / 2).
fn scaled(x: &DMatrix<f64>, log_lengthscales: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(x.nrows(), x.ncols(), |r, c| {
        x[(r, c)] * (-log_lengthscales[r]).exp()
    })
}

/// exp(-|a_i - b_j|^2 / 2) for the columns of `a` and `b`, scaled by `signal_var`.
fn cross_kernel(a: &DMatrix<f64>, b: &DMatrix<f64>, signal_var: f64) -> DMatrix<f64> {
    let a_sq: Vec<f64> = a.column_iter().map(|c| c.norm_squared()).collect();
    let b_sq: Vec<f64> = b.column_iter().map(|c| c.norm_squared()).collect();
    let mut k = a.transpose() * b;
    for ((i, j), v) in k.iter_mut().enumerate().map(|(idx, v)| {
        let rows = a_sq.len();
        ((idx % rows, idx / rows), v)
    }) {
        let d2 = (a_sq[i] + b_sq[j] - 2.0 * *v).max(0.0);
        *v = signal_var * (-0.5 * d2).exp();
    }
    k
}

/// The negative log marginal likelihood (summed over the outputs, without the constant) and its
/// gradient in the log hyperparameters; `None` if the kernel matrix is not positive definite.
fn negative_log_likelihood(
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    hyper: &Hyperparameters,
) -> Option<(f64, Vec<f64>)> {
    let (d, n, m) = (x.nrows(), x.ncols(), y.nrows());
    let z = scaled(x, &hyper.log_lengthscales);
    let signal_var = (2.0 * hyper.log_signal_std).exp();
    let noise_var = (2.0 * hyper.log_noise_std).exp();
    let k_se = cross_kernel(&z, &z, signal_var);
    let mut k = k_se.clone();
    for i in 0..n {
        k[(i, i)] += noise_var;
    }
    let cholesky = k.cholesky()?;
    let alpha = cholesky.solve(&y.transpose()); // n x m
    let data_fit: f64 = alpha
        .iter()
        .zip(y.transpose().iter())
        .map(|(a, b)| a * b)
        .sum();
    let log_det: f64 = 2.0
        * cholesky
            .l_dirty()
            .diagonal()
            .iter()
            .map(|v| v.ln())
            .sum::<f64>();
    let value = 0.5 * data_fit + 0.5 * m as f64 * log_det;
    // W = m K^-1 - alpha alpha^T; dNLL/dtheta = 1/2 tr(W dK/dtheta).
    let mut w = cholesky.inverse() * m as f64;
    w.gemm(-1.0, &alpha, &alpha.transpose(), 1.0);
    // B = W (.) K_se; for length scale d: 1/2 sum_ij B_ij (z_id - z_jd)^2
    //   = sum_i z_id^2 (B 1)_i - z_d^T B z_d.
    let b = w.component_mul(&k_se);
    let row_sums: Vec<f64> = b.column_iter().map(|c| c.sum()).collect();
    let bz = &b * z.transpose(); // n x d
    let mut gradient = Vec::with_capacity(d + 2);
    for dim in 0..d {
        let zd = z.row(dim);
        let first: f64 = (0..n).map(|i| zd[i] * zd[i] * row_sums[i]).sum();
        let second: f64 = (0..n).map(|i| zd[i] * bz[(i, dim)]).sum();
        gradient.push(first - second);
    }
    // dK/dlog sf = 2 K_se; dK/dlog sn = 2 sn^2 I.
    gradient.push(b.sum());
    gradient.push(noise_var * w.trace());
    Some((value, gradient))
}

/// A fitted Gaussian process: predicts every output's mean and the shared latent variance.
#[derive(Debug, Clone)]
pub struct GaussianProcess {
    hyper: Hyperparameters,
    input_scaling: Standardiser,
    output_scaling: Standardiser,
    /// Training inputs, standardised and divided by the length scales (d x n).
    z: DMatrix<f64>,
    /// Lower Cholesky factor of K + sn^2 I.
    l: DMatrix<f64>,
    /// K^-1 y, one column per output (n x m).
    alpha: DMatrix<f64>,
}

/// What a [`GaussianProcess`] predicts at a set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Predictive means, outputs x points, in the outputs' units.
    pub mean: DMatrix<f64>,
    /// Latent (model) variance per point, as a fraction of the prior signal variance: 0 on the
    /// data, 1 far from it. Multiply by [`GaussianProcess::signal_variance`] for each output's.
    pub latent_fraction: DVector<f64>,
}

impl GaussianProcess {
    /// Maximises the marginal likelihood of `targets` (outputs x points) at `inputs`
    /// (dimensions x points), starting at `start`, with at most `evaluations` evaluations.
    pub fn optimise(
        inputs: &DMatrix<f64>,
        targets: &DMatrix<f64>,
        start: &Hyperparameters,
        evaluations: usize,
    ) -> Result<Hyperparameters> {
        check_data(inputs, targets)?;
        start.check(inputs.nrows())?;
        let x = Standardiser::fit(inputs).apply_columns(inputs);
        let y = Standardiser::fit(targets).apply_columns(targets);
        let d = inputs.nrows();
        let options = SolverOptions {
            // The solver counts iterations; a line search rarely needs more than two evaluations.
            max_iterations: evaluations.max(1),
            gradient_tolerance: 1e-3 * inputs.ncols() as f64,
            value_tolerance: 1e-7,
            memory: 8,
        };
        let found = solver::minimise(
            |v| {
                negative_log_likelihood(&x, &y, &Hyperparameters::from_vector(v))
                    .unwrap_or((f64::INFINITY, vec![0.0; v.len()]))
            },
            &start.to_vector(),
            &Hyperparameters::bounds(d),
            options,
        );
        if found.value.is_finite() {
            Ok(Hyperparameters::from_vector(&found.x))
        } else {
            Ok(start.clone())
        }
    }

    /// Conditions the process with `hyper` on `targets` (outputs x points) at `inputs`.
    pub fn fit(
        inputs: &DMatrix<f64>,
        targets: &DMatrix<f64>,
        hyper: &Hyperparameters,
    ) -> Result<Self> {
        check_data(inputs, targets)?;
        hyper.check(inputs.nrows())?;
        let (input_scaling, output_scaling) =
            (Standardiser::fit(inputs), Standardiser::fit(targets));
        let z = scaled(
            &input_scaling.apply_columns(inputs),
            &hyper.log_lengthscales,
        );
        let y = output_scaling.apply_columns(targets);
        let signal_var = (2.0 * hyper.log_signal_std).exp();
        let noise_var = (2.0 * hyper.log_noise_std).exp();
        let mut k = cross_kernel(&z, &z, signal_var);
        for i in 0..k.nrows() {
            k[(i, i)] += noise_var;
        }
        let cholesky = k
            .cholesky()
            .ok_or_else(|| LearnerError::NotPositiveDefinite {
                what: "GP kernel matrix".into(),
            })?;
        let alpha = cholesky.solve(&y.transpose());
        Ok(Self {
            hyper: hyper.clone(),
            input_scaling,
            output_scaling,
            z,
            l: cholesky.unpack(),
            alpha,
        })
    }

    /// The hyperparameters it was fitted with.
    pub fn hyperparameters(&self) -> &Hyperparameters {
        &self.hyper
    }

    /// The prior signal variance of each output, in the outputs' units.
    pub fn signal_variance(&self) -> DVector<f64> {
        let sf2 = (2.0 * self.hyper.log_signal_std).exp();
        self.output_scaling.std().map(|s| sf2 * s * s)
    }

    /// The noise variance of each output, in the outputs' units (the model's misfit).
    pub fn noise_variance(&self) -> DVector<f64> {
        let sn2 = (2.0 * self.hyper.log_noise_std).exp();
        self.output_scaling.std().map(|s| sn2 * s * s)
    }

    /// Predicts at the columns of `inputs` (dimensions x points).
    pub fn predict(&self, inputs: &DMatrix<f64>) -> Result<Prediction> {
        crate::error::expect_len("GP query dimensions", self.z.nrows(), inputs.nrows())?;
        crate::error::expect_finite("GP query", inputs.as_slice())?;
        let zq = scaled(
            &self.input_scaling.apply_columns(inputs),
            &self.hyper.log_lengthscales,
        );
        let signal_var = (2.0 * self.hyper.log_signal_std).exp();
        let k_star = cross_kernel(&self.z, &zq, signal_var); // n x q
        let standard_mean = self.alpha.transpose() * &k_star; // m x q
        let mean = DMatrix::from_fn(standard_mean.nrows(), standard_mean.ncols(), |r, c| {
            standard_mean[(r, c)] * self.output_scaling.std()[r] + self.output_scaling.mean()[r]
        });
        let mut v = k_star;
        self.l.solve_lower_triangular_mut(&mut v);
        let latent_fraction = DVector::from_iterator(
            v.ncols(),
            v.column_iter()
                .map(|c| ((signal_var - c.norm_squared()) / signal_var).clamp(0.0, 1.0)),
        );
        Ok(Prediction {
            mean,
            latent_fraction,
        })
    }
}

fn check_data(inputs: &DMatrix<f64>, targets: &DMatrix<f64>) -> Result<()> {
    crate::error::expect_len("GP targets (points)", inputs.ncols(), targets.ncols())?;
    if inputs.ncols() < 2 || inputs.nrows() == 0 || targets.nrows() == 0 {
        return Err(LearnerError::InvalidEpisode {
            reason: format!(
                "a GP needs at least 2 points with inputs and outputs (got {} points of {} inputs, {} outputs)",
                inputs.ncols(),
                inputs.nrows(),
                targets.nrows()
            ),
        });
    }
    crate::error::expect_finite("GP inputs", inputs.as_slice())?;
    crate::error::expect_finite("GP targets", targets.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let x = DMatrix::from_fn(2, n, |r, c| ((c * (r + 3)) as f64 * 0.37).sin() * 2.0);
        let y = DMatrix::from_fn(2, n, |r, c| {
            let (a, b) = (x[(0, c)], x[(1, c)]);
            if r == 0 {
                a.sin() + 0.1 * b
            } else {
                (a * b).cos()
            }
        });
        (x, y)
    }

    #[test]
    fn gradient_matches_central_differences() {
        let (x, y) = data(25);
        let hyper = Hyperparameters {
            log_lengthscales: vec![0.3, -0.2],
            log_signal_std: 0.1,
            log_noise_std: -1.5,
        };
        let (xs, ys) = (
            Standardiser::fit(&x).apply_columns(&x),
            Standardiser::fit(&y).apply_columns(&y),
        );
        let (_, gradient) = negative_log_likelihood(&xs, &ys, &hyper).unwrap();
        let v = hyper.to_vector();
        for i in 0..v.len() {
            let h = 1e-5;
            let (mut up, mut down) = (v.clone(), v.clone());
            up[i] += h;
            down[i] -= h;
            let f = |p: &[f64]| {
                negative_log_likelihood(&xs, &ys, &Hyperparameters::from_vector(p))
                    .unwrap()
                    .0
            };
            let numeric = (f(&up) - f(&down)) / (2.0 * h);
            assert!(
                (numeric - gradient[i]).abs() <= 1e-6 * (1.0 + numeric.abs()),
                "entry {i}: analytic {} numeric {numeric}",
                gradient[i]
            );
        }
    }

    #[test]
    fn learns_a_smooth_function_and_knows_where_it_has_no_data() {
        let (x, y) = data(80);
        let hyper = GaussianProcess::optimise(&x, &y, &Hyperparameters::initial(2), 60).unwrap();
        let gp = GaussianProcess::fit(&x, &y, &hyper).unwrap();
        let query = DMatrix::from_column_slice(2, 2, &[0.5, -0.3, 40.0, 40.0]);
        let p = gp.predict(&query).unwrap();
        assert!(
            (p.mean[(0, 0)] - (0.5f64.sin() - 0.03)).abs() < 0.05,
            "{}",
            p.mean
        );
        assert!(
            (p.mean[(1, 0)] - (-0.15f64).cos()).abs() < 0.05,
            "{}",
            p.mean
        );
        assert!(p.latent_fraction[0] < 0.05, "{}", p.latent_fraction);
        assert!(p.latent_fraction[1] > 0.99, "{}", p.latent_fraction);
    }

    #[test]
    fn bad_data_is_refused_by_name() {
        let (x, mut y) = data(10);
        y[(1, 3)] = f64::NAN;
        let e = GaussianProcess::fit(&x, &y, &Hyperparameters::initial(2)).unwrap_err();
        assert!(e.to_string().contains("GP targets"), "{e}");
        let short = Hyperparameters::initial(3);
        let (x, y) = data(10);
        assert!(GaussianProcess::fit(&x, &y, &short).is_err());
    }
}
