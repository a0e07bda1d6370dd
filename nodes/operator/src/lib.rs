//! The reset service on a real robot. The episode manager asks for a reset between episodes;
//! without a simulator, a person puts the target puck down. This node serves `~/reset_puck`
//! (`/operator/reset_puck`; remap the manager's `/simulator/reset_puck` to it), prints where to
//! put the puck (the start the request's seed draws, as the simulator would place it) and
//! answers once the operator presses Enter. The state then comes from the puck tracker.
//!
//! [`node`] holds the logic without DDS ([`Operator`]: request in, prompt and response out);
//! `ros` (feature `ros`, default) is the DDS runner, the `operator` binary its `main` (also
//! `hockey operator`).

pub mod node;
#[cfg(feature = "ros")]
pub mod ros;

pub use node::{Answer, Config, ConfigError, Operator};
