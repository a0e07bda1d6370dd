//! The game as RViz and Foxglove show it: a `visualization_msgs/MarkerArray` on
//! `/game_markers/markers` and the pucks as tf frames on `/tf`, from the topics the node set
//! already has (see [`node`] for the namespaces and the rules).
//!
//! [`node`] holds the logic without DDS ([`GameMarkers`]); `ros` (feature `ros`, default) is
//! the DDS runner, the `game_markers` binary its `main`.

pub mod node;
#[cfg(feature = "ros")]
pub mod ros;

pub use node::{GameMarkers, Geometry, InputProblem, Output, PathSource, Puck, Source};
