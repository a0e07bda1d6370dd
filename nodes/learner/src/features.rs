//! State features: standardisation, the squared features phi_sq(s) (optionally with higher-degree
//! monomials) and the per-option features phi(s) = concat_o [pi(o|s) phi_sq(s)] of the paper
//! (Sec. III).

use crate::policy::Gating;
use nalgebra::{DMatrix, DVector};

/// Per-dimension affine standardisation z = (s - mean) / std, fitted on a set of states.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardiser {
    mean: DVector<f64>,
    std: DVector<f64>,
}

impl Standardiser {
    /// Fits mean and standard deviation of the columns of `states` (a constant dimension gets 1).
    pub fn fit(states: &DMatrix<f64>) -> Self {
        let n = states.ncols() as f64;
        let mean = states.column_mean();
        let std = DVector::from_fn(states.nrows(), |r, _| {
            let var = states
                .row(r)
                .iter()
                .map(|v| (v - mean[r]).powi(2))
                .sum::<f64>()
                / n;
            if var > 1e-24 { var.sqrt() } else { 1.0 }
        });
        Self { mean, std }
    }

    /// The standardised state.
    pub fn apply(&self, state: &[f64]) -> DVector<f64> {
        DVector::from_fn(state.len(), |r, _| (state[r] - self.mean[r]) / self.std[r])
    }

    /// Every column of `data` standardised.
    pub fn apply_columns(&self, data: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(data.nrows(), data.ncols(), |r, c| {
            (data[(r, c)] - self.mean[r]) / self.std[r]
        })
    }

    /// Means.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// Standard deviations.
    pub fn std(&self) -> &DVector<f64> {
        &self.std
    }
}

/// Number of monomials of total degree `degree` in `state_dim` variables: C(state_dim + degree - 1, degree).
fn monomial_count(state_dim: usize, degree: usize) -> usize {
    (1..=degree).fold(1, |c, j| c * (state_dim + j - 1) / j)
}

/// Number of polynomial features of a `state_dim`-dimensional state up to `degree` (>= 2).
pub fn polynomial_feature_count(state_dim: usize, degree: usize) -> usize {
    (1..=degree).map(|j| monomial_count(state_dim, j)).sum()
}

/// phi(z) up to total degree `degree` (>= 2): phi_sq(z), i.e. every linear term, every square and
/// every product of two coordinates, then every monomial of degree 3..=degree.
pub fn polynomial_features(z: &[f64], degree: usize, out: &mut Vec<f64>) {
    out.extend_from_slice(z);
    out.extend(z.iter().map(|v| v * v));
    for a in 0..z.len() {
        for b in a + 1..z.len() {
            out.push(z[a] * z[b]);
        }
    }
    for j in 3..=degree {
        push_monomials(z, j, 0, 1.0, out);
    }
}

/// Pushes `product` times every monomial of degree `degree` in the coordinates `z[start..]`.
fn push_monomials(z: &[f64], degree: usize, start: usize, product: f64, out: &mut Vec<f64>) {
    if degree == 0 {
        out.push(product);
        return;
    }
    for a in start..z.len() {
        push_monomials(z, degree - 1, a, product * z[a], out);
    }
}

/// Feature matrix (features x samples) of raw `states` (state_dim x samples): per-option features
/// weighted by the gating when `gating` is given, else the plain polynomial features up to `degree`.
pub fn feature_matrix(
    states: &DMatrix<f64>,
    standardiser: &Standardiser,
    gating: Option<&Gating>,
    degree: usize,
) -> DMatrix<f64> {
    let f = polynomial_feature_count(states.nrows(), degree);
    let options = gating.map_or(1, Gating::options);
    let mut out = DMatrix::zeros(f * options, states.ncols());
    let mut phi = Vec::with_capacity(f);
    for (i, state) in states.column_iter().enumerate() {
        phi.clear();
        polynomial_features(
            standardiser.apply(state.as_slice()).as_slice(),
            degree,
            &mut phi,
        );
        match gating {
            None => out.column_mut(i).copy_from_slice(&phi),
            Some(g) => {
                for (o, r) in g.responsibilities(state.as_slice()).iter().enumerate() {
                    for (j, v) in phi.iter().enumerate() {
                        out[(o * f + j, i)] = r * v;
                    }
                }
            }
        }
    }
    out
}

/// Divides every feature (row) by its root mean square over the samples, so the dual's theta
/// directions have comparable curvature (a diagonal preconditioner; the weights do not change).
pub fn normalise_rows(features: &mut DMatrix<f64>) {
    let n = features.ncols().max(1) as f64;
    for mut row in features.row_iter_mut() {
        let rms = (row.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        if rms > 1e-12 {
            row /= rms;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degree_two_is_the_squared_features() {
        let mut phi = Vec::new();
        polynomial_features(&[2.0, 3.0], 2, &mut phi);
        assert_eq!(phi, [2.0, 3.0, 4.0, 9.0, 6.0]);
        assert_eq!(polynomial_feature_count(2, 2), 5);
        assert_eq!(polynomial_feature_count(3, 2), 9);
    }

    #[test]
    fn higher_degrees_append_every_monomial() {
        let mut phi = Vec::new();
        polynomial_features(&[2.0, 3.0], 4, &mut phi);
        // degree 3: x^3 x^2y xy^2 y^3, degree 4: x^4 x^3y x^2y^2 xy^3 y^4
        let higher = [8.0, 12.0, 18.0, 27.0, 16.0, 24.0, 36.0, 54.0, 81.0];
        assert_eq!(phi[..5], [2.0, 3.0, 4.0, 9.0, 6.0]);
        assert_eq!(phi[5..], higher);
        assert_eq!(polynomial_feature_count(2, 4), phi.len());
        let mut phi3 = Vec::new();
        polynomial_features(&[1.0, 2.0, 3.0], 3, &mut phi3);
        assert_eq!(polynomial_feature_count(3, 3), phi3.len());
        assert_eq!(phi3.len(), 19);
    }
}
