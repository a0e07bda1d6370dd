//! The hierarchical policy of one decision step: a Gaussian gating pi(o|s) over options and
//! linear-Gaussian option policies pi(omega|s,o) = N(omega | W_o [1; s], Sigma_o).

use crate::error::{Result, expect_len};
use crate::gaussian::{Gaussian, log_sum_exp};
use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Gaussian gating: pi(o|s) proportional to p(o) N(s | mu_o, Sigma_o).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gating {
    /// log p(o).
    log_prior: Vec<f64>,
    /// N(s | mu_o, Sigma_o) per option.
    components: Vec<Gaussian>,
}

impl Gating {
    /// Equal priors and identical components: pi(o|s) = 1/n for every state.
    pub fn uniform(options: usize, state_dim: usize) -> Self {
        let broad = Gaussian::new(
            DVector::zeros(state_dim),
            DMatrix::identity(state_dim, state_dim),
        )
        .expect("the identity is positive definite");
        Self {
            log_prior: vec![-(options as f64).ln(); options],
            components: vec![broad; options],
        }
    }

    /// Builds a gating from priors (need not be normalised) and components.
    pub fn new(prior: &[f64], components: Vec<Gaussian>) -> Self {
        let total: f64 = prior.iter().sum();
        Self {
            log_prior: prior.iter().map(|p| (p / total).ln()).collect(),
            components,
        }
    }

    /// Number of options.
    pub fn options(&self) -> usize {
        self.log_prior.len()
    }

    /// log pi(o|s) for every option o (normalised over o).
    pub fn log_responsibilities(&self, state: &[f64]) -> Vec<f64> {
        let mut joint: Vec<f64> = self
            .log_prior
            .iter()
            .zip(&self.components)
            .map(|(lp, c)| lp + c.log_density(state))
            .collect();
        let total = log_sum_exp(&joint);
        joint.iter_mut().for_each(|v| *v -= total);
        joint
    }

    /// pi(o|s) for every option o.
    pub fn responsibilities(&self, state: &[f64]) -> Vec<f64> {
        self.log_responsibilities(state)
            .into_iter()
            .map(f64::exp)
            .collect()
    }

    /// The prior p(o).
    pub fn prior(&self) -> Vec<f64> {
        self.log_prior.iter().map(|v| v.exp()).collect()
    }
}

/// A linear-Gaussian option policy pi(omega | s, o) = N(omega | W [1; s], Sigma).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptionPolicy {
    /// W: omega_dim x (1 + state_dim); the first column is the intercept.
    gain: DMatrix<f64>,
    /// N(0, Sigma): the exploration noise.
    noise: Gaussian,
}

impl OptionPolicy {
    /// An option with constant mean `mean` (no state dependence yet) and covariance.
    pub fn constant(
        mean: &DVector<f64>,
        covariance: DMatrix<f64>,
        state_dim: usize,
    ) -> Result<Self> {
        let mut gain = DMatrix::zeros(mean.len(), 1 + state_dim);
        gain.set_column(0, mean);
        Self::new(gain, covariance)
    }

    /// An option from its gain W (omega_dim x (1 + state_dim)) and covariance.
    pub fn new(gain: DMatrix<f64>, covariance: DMatrix<f64>) -> Result<Self> {
        expect_len("option covariance rows", gain.nrows(), covariance.nrows())?;
        crate::error::expect_finite("option gain", gain.as_slice())?;
        let noise = Gaussian::new(DVector::zeros(gain.nrows()), covariance)?;
        Ok(Self { gain, noise })
    }

    /// The mean W [1; s].
    pub fn mean(&self, state: &[f64]) -> DVector<f64> {
        linear_mean(&self.gain, state)
    }

    /// The gain W.
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.gain
    }

    /// The covariance Sigma.
    pub fn covariance(&self) -> &DMatrix<f64> {
        self.noise.covariance()
    }

    /// log pi(omega | s, o).
    pub fn log_density(&self, state: &[f64], omega: &[f64]) -> f64 {
        self.noise
            .log_density_around(omega, self.mean(state).as_slice())
    }

    /// The omega ~ pi(omega | s, o) that the standard normals `normals` give.
    pub fn sample_with(&self, state: &[f64], normals: &DVector<f64>) -> DVector<f64> {
        self.noise
            .transform_around(self.mean(state).as_slice(), normals)
    }

    /// Entropy of the exploration noise (nats).
    pub fn entropy(&self) -> f64 {
        self.noise.entropy()
    }

    /// `v` in units of the exploration noise: L^-1 v with L its Cholesky factor.
    pub(crate) fn whiten(&self, v: &DVector<f64>) -> Option<DVector<f64>> {
        self.noise.whiten(v)
    }
}

/// The mean W [1; s] of a gain W.
pub fn linear_mean(gain: &DMatrix<f64>, state: &[f64]) -> DVector<f64> {
    let mut m = gain.column(0).into_owned();
    for (j, s) in state.iter().enumerate() {
        m.axpy(*s, &gain.column(j + 1), 1.0);
    }
    m
}

/// The policy of one decision step k: gating plus options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepPolicy {
    /// pi_k(o|s).
    pub gating: Gating,
    /// pi_k(omega|s,o), one per option.
    pub options: Vec<OptionPolicy>,
}

/// The random numbers of one decision, drawn ahead of it: a uniform that picks the option and
/// the standard normals of its omega, in the order [`StepPolicy::sample`] draws them.
#[derive(Debug, Clone, PartialEq)]
pub struct DecisionDraw {
    uniform: f64,
    normals: DVector<f64>,
}

impl DecisionDraw {
    /// Draws the numbers of one decision over `omega_dim` parameters from `rng`.
    pub fn new<R: Rng + ?Sized>(rng: &mut R, omega_dim: usize) -> Self {
        let uniform = rng.random();
        let normals = DVector::from_fn(omega_dim, |_, _| rng.sample::<f64, _>(StandardNormal));
        Self { uniform, normals }
    }
}

impl StepPolicy {
    /// Samples (o, omega) from pi(o|s) pi(omega|s,o).
    pub fn sample<R: Rng + ?Sized>(&self, state: &[f64], rng: &mut R) -> (usize, DVector<f64>) {
        let omega_dim = self.options[0].covariance().nrows();
        self.sample_with(state, &DecisionDraw::new(rng, omega_dim))
    }

    /// The (o, omega) that `draw` gives in `state`: [`StepPolicy::sample`] with its random
    /// numbers drawn ahead.
    pub fn sample_with(&self, state: &[f64], draw: &DecisionDraw) -> (usize, DVector<f64>) {
        let resp = self.gating.responsibilities(state);
        let mut acc = 0.0;
        let mut option = resp.len() - 1;
        for (o, r) in resp.iter().enumerate() {
            acc += r;
            if draw.uniform < acc {
                option = o;
                break;
            }
        }
        (
            option,
            self.options[option].sample_with(state, &draw.normals),
        )
    }

    /// The most likely option's mean: the policy without exploration.
    pub fn greedy(&self, state: &[f64]) -> (usize, DVector<f64>) {
        let resp = self.gating.log_responsibilities(state);
        let option = (0..resp.len())
            .max_by(|a, b| resp[*a].total_cmp(&resp[*b]))
            .unwrap_or(0);
        (option, self.options[option].mean(state))
    }

    /// log pi(omega | s) = log sum_o pi(o|s) pi(omega|s,o): the density of a decision.
    pub fn log_density(&self, state: &[f64], omega: &[f64]) -> f64 {
        let joint: Vec<f64> = self
            .gating
            .log_responsibilities(state)
            .iter()
            .zip(&self.options)
            .map(|(g, option)| g + option.log_density(state, omega))
            .collect();
        log_sum_exp(&joint)
    }

    /// log p~(o | s, omega) for every option: the posterior responsibilities of (s, omega).
    pub fn log_posterior_responsibilities(&self, state: &[f64], omega: &[f64]) -> Vec<f64> {
        let gating = self.gating.log_responsibilities(state);
        let mut joint: Vec<f64> = gating
            .iter()
            .zip(&self.options)
            .map(|(g, option)| g + option.log_density(state, omega))
            .collect();
        let total = log_sum_exp(&joint);
        joint.iter_mut().for_each(|v| *v -= total);
        joint
    }
}

impl StepPolicy {
    /// Checks a deserialised policy (from a checkpoint) against the learner's shape: `options`
    /// options and gating components, gains `omega_dim x (1 + state_dim)`, finite throughout.
    pub(crate) fn check_loaded(
        &self,
        options: usize,
        state_dim: usize,
        omega_dim: usize,
    ) -> Result<()> {
        expect_len("gating priors", options, self.gating.log_prior.len())?;
        expect_len("gating components", options, self.gating.components.len())?;
        crate::error::expect_finite("gating priors", &self.gating.log_prior)?;
        for component in &self.gating.components {
            component.check_loaded("gating component", state_dim)?;
        }
        expect_len("options", options, self.options.len())?;
        for option in &self.options {
            expect_len("option gain rows", omega_dim, option.gain.nrows())?;
            expect_len("option gain columns", 1 + state_dim, option.gain.ncols())?;
            crate::error::expect_finite("option gain", option.gain.as_slice())?;
            option.noise.check_loaded("option noise", omega_dim)?;
        }
        Ok(())
    }

    /// The gating's Gaussian N(s | mu_o, Sigma_o) of option `o`.
    pub fn gating_component(&self, o: usize) -> &Gaussian {
        &self.gating.components[o]
    }
}
