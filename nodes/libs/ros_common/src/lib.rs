//! The ROS 2 plumbing shared by the hockey-hireps nodes (learner, dmp_executor, simulator,
//! puck_tracker, episode_manager, state_publisher, game_markers), on ros2-client 0.12
//! (RustDDS, Jazzy):
//!
//! - [`args`], [`params`], [`names`]: re-exported from the `ros_config` crate (no DDS there):
//!   `--ros-args` as rcl parses them; ROS 2 parameter YAML, the effective parameters of one
//!   node and its typed configuration struct with unknown keys rejected; name validation,
//!   expansion (`relative`, `/absolute`, `~/private`) and remapping;
//! - [`fs`]: re-exported from `ros_config` too: [`fs::write_durably`], the durable, atomic file
//!   replacement every node writes its state with;
//! - [`qos`]: the project's QoS profiles and which topic uses which;
//! - [`clock`]: the [`Clock`] that node logic takes (wall clock, or `/clock` under
//!   `use_sim_time`);
//! - [`RosNode`]: the DDS side, a node on its own context with a spinner on tokio;
//! - [`node_main`]: a node binary's `main` (arguments, logger, runtime, exit code), and
//!   [`serve`]: the body of every node's `ros::run_node`, which builds the node (on its
//!   [`RosNodeBuilder::embedded_defaults`]), spawns its [`NodeTask`] and stops it at Ctrl-C or
//!   SIGTERM;
//! - [`bag`] and [`recorder`]: ROS 2 bags (rosbag2 directory, MCAP storage) of a run, written
//!   directly or recorded from subscriptions.
//!
//! Everything but [`RosNode`], [`recorder`] and [`shutdown_signal`] is pure and opens no DDS
//! participant.
//!
//! A node binary:
//!
//! ```no_run
//! use hockey_msgs::geometry_msgs::PointStamped;
//! use ros_common::{RosArgs, RosNode, qos, shutdown_signal};
//!
//! #[derive(serde::Deserialize)]
//! struct Config {
//!     rate_hz: f64,
//! }
//!
//! # async fn run() -> anyhow::Result<()> {
//! let (ros_args, own_args) = RosArgs::from_env()?; // own_args: for clap
//! let mut node = RosNode::builder("puck_tracker").args(ros_args).build()?;
//! let config: Config = node.config()?; // from --params-file / -p, unknown keys rejected
//! let clock = node.clock(); // inject into the node's logic
//! let publisher = node.create_publisher::<PointStamped>("target_puck", &qos::reliable(10))?;
//! // ... spawn the work, publishing with `publisher.publish(msg)` ...
//! shutdown_signal().await?;
//! drop(publisher);
//! node.shutdown().await;
//! # let _ = (config.rate_hz, clock, own_args);
//! # Ok(())
//! # }
//! ```

pub mod bag;
pub mod clock;
mod error;
mod main_support;
mod network;
mod node;
pub mod qos;
pub mod recorder;
mod sample;
pub mod service;

pub use clock::{Clock, SimClock, WallClock};
pub use error::{Error, Result};
pub use main_support::{NodeTask, TaskEnd, node_main, node_main_with_args, serve};
pub use network::{assert_loopback_only_network, network_interfaces};
pub use node::{
    DiscoveredWriters, MAX_DOMAIN_ID, RosNode, RosNodeBuilder, announce_type_hash,
    domain_id_from_env, message_type_name, parse_domain_id, shutdown_signal,
};
pub use ros_config::{
    NameResolver, NodeParams, ParamFile, ParamValue, RosArgs, args, fs, names, params,
};
/// The ros2-client crate this one is built on, for what [`RosNode`] does not wrap.
pub use ros2_client;
pub use sample::{FALLBACK_POLL, next_sample};
