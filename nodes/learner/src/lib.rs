//! Time-indexed HiREPS (Daniel, Neumann, Kroemer, Peters: "Learning Sequential Motor Tasks",
//! ICRA 2013) as a plain Rust library: no DDS, no ROS graph; and the `learner` ROS 2 node
//! around it ([`node`]: its logic without DDS; `ros` and the binary: feature `ros`).
//!
//! Names follow the paper: decision step `k` (1..K in the text, 0-based in code), state `s`,
//! option `o`, primitive parameters `omega`, Lagrange multipliers `eta` (KL bound epsilon) and
//! `xi` (responsibility-entropy bound kappa), value-function weights `theta` (`V_k = theta_k^T
//! phi(s)`). Episodic HiREPS, the paper's baseline, is the same code with K = 1.
//!
//! ```
//! use learner::{EpisodeSample, Hireps, HirepsConfig, InitialPolicy, ProblemShape};
//! let shape = ProblemShape { steps: 2, state_dim: 1, omega_dim: 1 };
//! let init = InitialPolicy { mean: vec![0.0], std: vec![1.0], option_spread: 1.0,
//!     covariance: None };
//! let config = HirepsConfig { episodes_per_iteration: 10, ..HirepsConfig::default() };
//! let mut learner = Hireps::new(config, shape, &init, 7).unwrap();
//! for _ in 0..10 {
//!     let (mut s, mut ep) = (0.0, EpisodeSample { states: vec![], options: vec![],
//!         omegas: vec![], step_rewards: vec![], final_reward: 0.0 });
//!     for k in 0..2 {
//!         let d = learner.decide(k, &[s]).unwrap();
//!         ep.states.push(vec![s]);
//!         ep.step_rewards.push(-(d.omega[0] - 1.0).powi(2));
//!         s += d.omega[0];
//!         ep.options.push(d.option);
//!         ep.omegas.push(d.omega);
//!     }
//!     ep.states.push(vec![s]);
//!     if let Some(report) = learner.record(ep).unwrap() {
//!         assert!(report.applied, "{report}");
//!     }
//! }
//! ```

mod algorithm;
pub mod checkpoint;
mod config;
pub mod dual;
mod episode_policy;
mod episodic;
mod error;
pub mod features;
pub mod gaussian;
pub mod gp;
mod hireps;
pub mod model_based;
pub mod msg;
pub mod node;
pub mod policy;
#[cfg(feature = "ros")]
pub mod ros;
mod sample;
pub mod solver;

pub use algorithm::{Algorithm, Learner};
pub use checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION, CheckpointError};
pub use config::{HirepsConfig, KappaMode, ReuseWeighting};
pub use episodic::Episodic;
pub use error::{LearnerError, Result};
pub use hireps::{EpisodeDraws, Hireps, InitialPolicy};
pub use model_based::{FinalReward, ModelBased, ModelConfig, NearestTargetReward};
// The protocol types the learner shares with the episode loop, under their old names here.
pub use episode_loop::{Decision, EpisodeSample, HealthReport, ModelHealth, ProblemShape};
