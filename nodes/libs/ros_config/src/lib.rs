//! ROS 2 configuration of a node, without DDS: what a hockey-hireps node reads before it opens
//! a participant, and what a library that never opens one (the `simulator` crate's world, the
//! `hockey` command line) reads its parameter files with.
//!
//! - [`args`]: `--ros-args` (`-r`, `-p`, `--params-file`, `--log-level`), as rcl parses them;
//! - [`params`]: ROS 2 parameter YAML, the effective parameters of one node, and its typed
//!   configuration struct with unknown keys rejected;
//! - [`names`]: name validation, expansion (`relative`, `/absolute`, `~/private`) and remapping;
//! - [`fs`]: [`fs::write_durably`], the one durable, atomic file replacement of the nodes.
//!
//! `ros_common` re-exports all four under the same paths (`ros_common::params`, ...) beside
//! its DDS node, which takes its name and parameters from here.
//!
//! ```
//! use ros_config::{NodeParams, ParamFile, RosArgs};
//!
//! #[derive(serde::Deserialize)]
//! struct Config {
//!     rate_hz: f64,
//! }
//!
//! # fn main() -> ros_config::Result<()> {
//! let defaults = ParamFile::parse("embedded.yaml", "n:\n  ros__parameters: {rate_hz: 10.0}\n")?;
//! let (args, _own) = RosArgs::parse(["node", "--ros-args", "-p", "rate_hz:=20.0"])?;
//! let params = NodeParams::load("/n", &[defaults], &args)?; // and every --params-file
//! let config: Config = params.deserialize()?; // unknown keys rejected
//! assert_eq!(config.rate_hz, 20.0);
//! # Ok(())
//! # }
//! ```

pub mod args;
mod error;
pub mod fs;
pub mod names;
pub mod params;

pub use args::RosArgs;
pub use error::{Error, Result};
pub use names::NameResolver;
pub use params::{NodeParams, ParamFile, ParamValue};
