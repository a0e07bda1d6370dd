//! Imitation: shape weights `v` from one demonstration by ridge-regularised least squares.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::basis::Basis;
use crate::{Dmp, DmpConfig, DmpError, check};

/// One demonstration of all joints. Arrays are row-major per sample: `positions[i * n_joints + j]`
/// is joint `j` at `times[i]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemonstrationSamples {
    /// Sample times in seconds: at least 3, finite, strictly increasing (not necessarily evenly
    /// spaced, not necessarily starting at 0).
    pub times: Vec<f64>,
    /// Joint positions (rad), `times.len() * n_joints` values.
    pub positions: Vec<f64>,
    /// Joint velocities (rad/s), same layout; `None`: second-order finite differences of the
    /// positions.
    #[serde(default)]
    pub velocities: Option<Vec<f64>>,
    /// Joint accelerations (rad/s^2), same layout; `None`: second-order finite differences of
    /// the velocities.
    #[serde(default)]
    pub accelerations: Option<Vec<f64>>,
}

impl DemonstrationSamples {
    /// A demonstration of positions only; velocities and accelerations come from finite
    /// differences.
    pub fn new(times: Vec<f64>, positions: Vec<f64>) -> Self {
        Self {
            times,
            positions,
            velocities: None,
            accelerations: None,
        }
    }
}

/// Start and goal of a movement for [`Dmp::rollout`], one value per joint in each field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryConditions {
    /// Position at `t = 0` (rad).
    pub start_position: Vec<f64>,
    /// Velocity at `t = 0` (rad/s).
    pub start_velocity: Vec<f64>,
    /// Goal position `g`, reached at `t = T` (rad).
    pub goal: Vec<f64>,
    /// Goal velocity `gdot_f` at `t = T` (rad/s).
    pub goal_velocity: Vec<f64>,
}

/// The result of [`Dmp::imitate`].
#[derive(Clone, Debug)]
pub struct Imitation {
    /// The DMP with the learned shape weights.
    pub dmp: Dmp,
    /// The demonstration's own start and goal, in the DMP's time: rolling out with them
    /// reproduces the demonstration, time-scaled to the configured duration `T`.
    pub reference: BoundaryConditions,
}

impl Dmp {
    /// Learns the shape weights `v` of every joint from one demonstration.
    ///
    /// The demonstration is time-normalised: its span `t_last - t_first` is mapped onto the
    /// configured duration `T` (the target forcing term is invariant under this scaling, so a
    /// slow kinaesthetic demonstration can be replayed faster). Its first sample gives the start,
    /// its last sample the goal `g` and goal velocity `gdot_f`; velocities in
    /// [`Imitation::reference`] are scaled by `span / T` accordingly. The weights solve
    /// `(Phi^T Phi + lambda I) v = Phi^T f_target` per joint, with the features
    /// `Phi[i][j] = x_i psi_j(x_i) / sum_k psi_k(x_i)` at the samples' phases and
    /// `lambda = regularisation * trace(Phi^T Phi) / n_basis`.
    pub fn imitate(config: DmpConfig, demo: &DemonstrationSamples) -> Result<Imitation, DmpError> {
        config.validate()?;
        let n = config.n_joints;
        let times = &demo.times;
        check::sample_times("demonstration times", times, 3)?;
        let samples = times.len();
        check::finite_vector("demonstration positions", &demo.positions, samples * n)?;
        let positions = demo.positions.as_slice();
        let velocities = given_or_derivative(
            "demonstration velocities",
            &demo.velocities,
            times,
            positions,
            n,
        )?;
        let accelerations = given_or_derivative(
            "demonstration accelerations",
            &demo.accelerations,
            times,
            &velocities,
            n,
        )?;
        let row = |data: &[f64], i: usize| data[i * n..(i + 1) * n].to_vec();
        let goal = row(positions, samples - 1);
        let goal_velocity = row(&velocities, samples - 1);

        // Normal equations, in the demonstration's own time (tau = span).
        let span = times[samples - 1] - times[0];
        let basis = Basis::new(&config);
        let nb = basis.len();
        let mut gram = vec![0.0; nb * nb];
        let mut rhs = vec![0.0; n * nb];
        let mut phi = vec![0.0; nb];
        for (i, t) in times.iter().map(|t| t - times[0]).enumerate() {
            basis.features(basis.phase(t / span), &mut phi);
            for (a, gram_row) in gram.chunks_exact_mut(nb).enumerate() {
                for (g, p) in gram_row[..=a].iter_mut().zip(&phi) {
                    *g += phi[a] * p;
                }
            }
            for (j, rhs_row) in rhs.chunks_exact_mut(nb).enumerate() {
                let k = i * n + j;
                let moving_goal = goal[j] - goal_velocity[j] * (span - t);
                let f = span * span * accelerations[k]
                    - config.alpha_z
                        * (config.beta_z * (moving_goal - positions[k])
                            + span * (goal_velocity[j] - velocities[k]));
                rhs_row.iter_mut().zip(&phi).for_each(|(r, p)| *r += p * f);
            }
        }
        let ridge =
            config.regularisation * (0..nb).map(|a| gram[a * nb + a]).sum::<f64>() / nb as f64;
        (0..nb).for_each(|a| gram[a * nb + a] += ridge);
        cholesky(&mut gram, nb)?;
        rhs.chunks_exact_mut(nb)
            .for_each(|b| cholesky_solve(&gram, b));
        if rhs.iter().any(|v| !v.is_finite()) {
            return Err(DmpError::IllConditioned {
                reason: "the learned weights are not finite",
            });
        }

        let to_dmp_time = |v: Vec<f64>| v.into_iter().map(|v| v * span / config.duration).collect();
        let reference = BoundaryConditions {
            start_position: row(positions, 0),
            start_velocity: to_dmp_time(row(&velocities, 0)),
            goal,
            goal_velocity: to_dmp_time(goal_velocity),
        };
        Ok(Imitation {
            dmp: Dmp::from_weights(config, rhs)?,
            reference,
        })
    }
}

/// The given derivative after validation, or the finite-difference derivative of `values`.
fn given_or_derivative<'a>(
    name: &'static str,
    given: &'a Option<Vec<f64>>,
    times: &[f64],
    values: &[f64],
    n: usize,
) -> Result<Cow<'a, [f64]>, DmpError> {
    match given {
        Some(given) => {
            check::finite_vector(name, given, values.len())?;
            Ok(Cow::Borrowed(given))
        }
        None => Ok(Cow::Owned(differentiate(times, values, n))),
    }
}

/// Weights on three values giving the slope, at `at`, of the quadratic through them at `nodes`.
fn quadratic_slope_weights([a, b, c]: [f64; 3], at: f64) -> [f64; 3] {
    [
        ((at - b) + (at - c)) / ((a - b) * (a - c)),
        ((at - a) + (at - c)) / ((b - a) * (b - c)),
        ((at - a) + (at - b)) / ((c - a) * (c - b)),
    ]
}

/// Second-order time derivative of row-major `values` with `n` columns: central three-point
/// stencils inside, one-sided ones at both ends (exact for quadratics on any grid). Needs at
/// least 3 samples.
fn differentiate(times: &[f64], values: &[f64], n: usize) -> Vec<f64> {
    let m = times.len();
    let mut out = vec![0.0; values.len()];
    for (i, out_row) in out.chunks_exact_mut(n).enumerate() {
        let first = i.saturating_sub(1).min(m - 3);
        let w =
            quadratic_slope_weights([times[first], times[first + 1], times[first + 2]], times[i]);
        let stencil = &values[first * n..(first + 3) * n];
        for (j, o) in out_row.iter_mut().enumerate() {
            *o = w[0] * stencil[j] + w[1] * stencil[n + j] + w[2] * stencil[2 * n + j];
        }
    }
    out
}

/// In-place Cholesky factorisation `A = L L^T` of the symmetric `nb x nb` matrix whose lower
/// triangle is stored row-major in `a`; `L` replaces that lower triangle.
fn cholesky(a: &mut [f64], nb: usize) -> Result<(), DmpError> {
    for j in 0..nb {
        let (above, rest) = a.split_at_mut(j * nb);
        let row_j = &mut rest[..nb];
        for k in 0..j {
            let row_k = &above[k * nb..k * nb + nb];
            row_j[k] = (row_j[k] - dot(&row_j[..k], &row_k[..k])) / row_k[k];
        }
        let pivot = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if !(pivot > 0.0 && pivot.is_finite()) {
            return Err(DmpError::IllConditioned {
                reason: "the normal equations are not positive definite",
            });
        }
        row_j[j] = pivot.sqrt();
    }
    Ok(())
}

/// Solves `L L^T x = b` in place, with `L` from [`cholesky`].
fn cholesky_solve(l: &[f64], b: &mut [f64]) {
    let nb = b.len();
    for i in 0..nb {
        b[i] = (b[i] - dot(&l[i * nb..i * nb + i], &b[..i])) / l[i * nb + i];
    }
    for i in (0..nb).rev() {
        let tail: f64 = (i + 1..nb).map(|k| l[k * nb + i] * b[k]).sum();
        b[i] = (b[i] - tail) / l[i * nb + i];
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_differences_are_exact_for_quadratics_on_uneven_grids() {
        let times = [0.0, 0.1, 0.25, 0.3, 0.7, 0.71];
        // Two columns: 1 + 2t - 3t^2 and 5t^2.
        let values: Vec<f64> = times
            .iter()
            .flat_map(|t| [1.0 + 2.0 * t - 3.0 * t * t, 5.0 * t * t])
            .collect();
        let slopes = differentiate(&times, &values, 2);
        for (t, s) in times.iter().zip(slopes.chunks_exact(2)) {
            assert!((s[0] - (2.0 - 6.0 * t)).abs() < 1e-12, "{t}: {}", s[0]);
            assert!((s[1] - 10.0 * t).abs() < 1e-12, "{t}: {}", s[1]);
        }
    }

    #[test]
    fn cholesky_solves_a_small_system() {
        // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]], lower triangle only; x = [1, -2, 0.5].
        let mut a = vec![4.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.4, 1.0, 3.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = vec![4.0 - 4.0 + 0.2, 2.0 - 10.0 + 0.5, 0.4 - 2.0 + 1.5];
        cholesky(&mut a, 3).unwrap();
        cholesky_solve(&a, &mut b);
        for (b, x) in b.iter().zip(x) {
            assert!((b - x).abs() < 1e-14, "{b} vs {x}");
        }
        let mut singular = vec![1.0, 0.0, 1.0, 1.0];
        assert!(matches!(
            cholesky(&mut singular, 2),
            Err(DmpError::IllConditioned { .. })
        ));
    }
}
