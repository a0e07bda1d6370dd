//! Multivariate Gaussians and the weighted maximum-likelihood estimates the policy update needs.

use crate::error::{LearnerError, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A Gaussian N(mean, covariance) with its Cholesky factor cached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gaussian {
    mean: DVector<f64>,
    covariance: DMatrix<f64>,
    /// Lower Cholesky factor of `covariance`.
    cholesky: DMatrix<f64>,
    /// log((2 pi)^(d/2) |covariance|^(1/2)).
    log_normaliser: f64,
}

impl Gaussian {
    /// Builds a Gaussian; fails unless `covariance` is symmetric positive definite and matches.
    pub fn new(mean: DVector<f64>, covariance: DMatrix<f64>) -> Result<Self> {
        let d = mean.len();
        if covariance.nrows() != d || covariance.ncols() != d {
            return Err(LearnerError::DimensionMismatch {
                what: "covariance rows/columns".into(),
                expected: d,
                got: covariance.nrows().max(covariance.ncols()),
            });
        }
        crate::error::expect_finite("mean", mean.as_slice())?;
        crate::error::expect_finite("covariance", covariance.as_slice())?;
        let symmetric = (&covariance + covariance.transpose()) * 0.5;
        let cholesky = symmetric
            .clone()
            .cholesky()
            .ok_or_else(|| LearnerError::NotPositiveDefinite {
                what: "covariance".into(),
            })?
            .l();
        let log_det_half: f64 = cholesky.diagonal().iter().map(|v| v.ln()).sum();
        Ok(Self {
            log_normaliser: 0.5 * d as f64 * LN_2PI + log_det_half,
            mean,
            covariance: symmetric,
            cholesky,
        })
    }

    /// The mean.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The covariance.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.covariance
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Checks a deserialised Gaussian (from a checkpoint): `d` dimensions throughout, finite.
    pub(crate) fn check_loaded(&self, what: &str, d: usize) -> Result<()> {
        crate::error::expect_len(format!("{what} mean"), d, self.mean.len())?;
        for (name, m) in [
            ("covariance", &self.covariance),
            ("cholesky", &self.cholesky),
        ] {
            crate::error::expect_len(format!("{what} {name} rows"), d, m.nrows())?;
            crate::error::expect_len(format!("{what} {name} columns"), d, m.ncols())?;
            crate::error::expect_finite(&format!("{what} {name}"), m.as_slice())?;
        }
        crate::error::expect_finite(&format!("{what} mean"), self.mean.as_slice())?;
        crate::error::expect_finite(&format!("{what} normaliser"), &[self.log_normaliser])
    }

    /// log N(x | mean, covariance).
    pub fn log_density(&self, x: &[f64]) -> f64 {
        log_density_with(&self.cholesky, self.log_normaliser, x, self.mean.as_slice())
    }

    /// log N(x | mean_override, covariance): the same covariance around another mean.
    pub fn log_density_around(&self, x: &[f64], mean: &[f64]) -> f64 {
        log_density_with(&self.cholesky, self.log_normaliser, x, mean)
    }

    /// `mean + L z`: the sample around `mean` that the standard normals `z` give.
    pub fn transform_around(&self, mean: &[f64], z: &DVector<f64>) -> DVector<f64> {
        DVector::from_column_slice(mean) + &self.cholesky * z
    }

    /// Entropy in nats.
    pub fn entropy(&self) -> f64 {
        self.log_normaliser + 0.5 * self.dim() as f64
    }

    /// L^-1 v with L the cached Cholesky factor of the covariance.
    pub(crate) fn whiten(&self, v: &DVector<f64>) -> Option<DVector<f64>> {
        self.cholesky.solve_lower_triangular(v)
    }
}

/// Forward substitution L z = x - mean, then -0.5 |z|^2 - log normaliser.
fn log_density_with(l: &DMatrix<f64>, log_normaliser: f64, x: &[f64], mean: &[f64]) -> f64 {
    let d = mean.len();
    let mut z = [0.0f64; 64];
    let mut heap;
    let z: &mut [f64] = if d <= 64 {
        &mut z[..d]
    } else {
        heap = vec![0.0; d];
        &mut heap
    };
    let mut quad = 0.0;
    for r in 0..d {
        let mut v = x[r] - mean[r];
        for (c, zc) in z.iter().enumerate().take(r) {
            v -= l[(r, c)] * zc;
        }
        v /= l[(r, r)];
        z[r] = v;
        quad += v * v;
    }
    -0.5 * quad - log_normaliser
}

/// Normalises non-negative weights to sum to one; `None` when their sum is not positive.
pub fn normalised(weights: &[f64]) -> Option<Vec<f64>> {
    let total: f64 = weights.iter().sum();
    (total > 0.0 && total.is_finite()).then(|| weights.iter().map(|w| w / total).collect())
}

/// Kish's effective sample size of normalised weights, 1 / sum w^2.
pub fn effective_sample_size(normalised_weights: &[f64]) -> f64 {
    1.0 / normalised_weights.iter().map(|w| w * w).sum::<f64>()
}

/// Weighted mean and unbiased weighted covariance (divided by 1 - sum w^2) of `points` (columns).
///
/// `weights` must be normalised and give an effective sample size above one.
pub fn weighted_mean_covariance(
    points: &DMatrix<f64>,
    weights: &[f64],
) -> (DVector<f64>, DMatrix<f64>) {
    let mean = points * DVector::from_column_slice(weights);
    let mut covariance = DMatrix::zeros(points.nrows(), points.nrows());
    for (i, w) in weights.iter().enumerate() {
        let r = points.column(i) - &mean;
        covariance.ger(*w, &r, &r, 1.0);
    }
    let unbias = 1.0 - weights.iter().map(|w| w * w).sum::<f64>();
    (mean, covariance / unbias)
}

/// Weighted ridge regression `y = B x` with an unbiased residual covariance.
///
/// `inputs` (d_in x n) and `outputs` (d_out x n) hold one sample per column; `weights` are
/// normalised; the ridge term `ridge` is added to every input dimension but the first (the
/// intercept, if the caller put a constant 1 there). Returns (B, residual covariance).
pub fn weighted_linear_regression(
    inputs: &DMatrix<f64>,
    outputs: &DMatrix<f64>,
    weights: &[f64],
    ridge: f64,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let d_in = inputs.nrows();
    let mut xwx = DMatrix::<f64>::zeros(d_in, d_in);
    let mut ywx = DMatrix::<f64>::zeros(outputs.nrows(), d_in);
    for (i, w) in weights.iter().enumerate() {
        xwx.ger(*w, &inputs.column(i), &inputs.column(i), 1.0);
        ywx.ger(*w, &outputs.column(i), &inputs.column(i), 1.0);
    }
    for j in 1..d_in {
        xwx[(j, j)] += ridge;
    }
    let coefficients = xwx.cholesky()?.solve(&ywx.transpose()).transpose();
    let residuals = outputs - &coefficients * inputs;
    let mut covariance = DMatrix::zeros(outputs.nrows(), outputs.nrows());
    for (i, w) in weights.iter().enumerate() {
        covariance.ger(*w, &residuals.column(i), &residuals.column(i), 1.0);
    }
    let unbias = 1.0 - weights.iter().map(|w| w * w).sum::<f64>();
    Some((coefficients, covariance / unbias))
}

/// Raises the eigenvalues of `covariance`, measured in units of `scale` (per dimension standard
/// deviations), to at least `floor`, so the result is positive definite and never collapses.
pub fn floor_covariance(
    covariance: &DMatrix<f64>,
    scale: &DVector<f64>,
    floor: f64,
) -> DMatrix<f64> {
    let d = covariance.nrows();
    let scaled = DMatrix::from_fn(d, d, |r, c| covariance[(r, c)] / (scale[r] * scale[c]));
    let symmetric = (&scaled + scaled.transpose()) * 0.5;
    let eigen = symmetric.symmetric_eigen();
    let clamped = eigen
        .eigenvalues
        .map(|v| if v.is_finite() { v.max(floor) } else { floor });
    let rebuilt =
        &eigen.eigenvectors * DMatrix::from_diagonal(&clamped) * eigen.eigenvectors.transpose();
    DMatrix::from_fn(d, d, |r, c| {
        0.5 * (rebuilt[(r, c)] + rebuilt[(c, r)]) * scale[r] * scale[c]
    })
}

/// log(sum exp(values)) with a max shift; -inf for an empty or all -inf slice.
pub fn log_sum_exp(values: &[f64]) -> f64 {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + values.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
}
