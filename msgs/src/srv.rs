//! The project's own services (ROS package `hockey_msgs`, `srv/` beside this crate).

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::Point;
use crate::validate::finite;
use crate::{Validate, ValidationError, ros_service};

/// `hockey_msgs/srv/ResetPuck` (`srv/ResetPuck.srv`): put the target puck at rest at a given or
/// a sampled position between episodes; the control puck returns home.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ResetPuck;

/// `hockey_msgs/srv/ResetPuck_Request`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResetPuckRequest {
    /// True: draw the position from the configured initial distribution (`x`, `y` ignored).
    pub sample: bool,
    /// Requested x of the target puck (m), world frame (robot base), when `sample` is false.
    pub x: f64,
    /// Requested y of the target puck (m), world frame (robot base), when `sample` is false.
    pub y: f64,
    /// Seed of the draw when `sample` is true: the same seed gives the same position.
    pub seed: u64,
    /// Episode counter the simulator labels the following strikes' results with.
    pub episode: u64,
}

/// `hockey_msgs/srv/ResetPuck_Response`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResetPuckResponse {
    /// True if the puck was placed.
    pub success: bool,
    /// Why the reset failed, or empty.
    pub message: String,
    /// Where the target puck is after the reset (m), world frame.
    pub position: Point,
    /// When the puck was at rest in place (simulation time under `use_sim_time`).
    pub stamp: Time,
}

impl Validate for ResetPuckRequest {
    /// A requested (not sampled) position is finite.
    fn validate(&self) -> Result<(), ValidationError> {
        if self.sample {
            Ok(())
        } else {
            finite("x, y", &[self.x, self.y])
        }
    }
}

ros_service!(
    ResetPuck,
    ResetPuckRequest,
    ResetPuckResponse,
    "hockey_msgs",
    "ResetPuck",
    include_str!("../srv/ResetPuck.srv"),
    request: "RIHS01_f7556037e98e38742c8f42d00cf6484c4209f217ac098fe69b8d7cf79be3cc58" [],
    response: "RIHS01_eda24f180c96a616331e9601f15c5d7dae5aabbb362415240dd5759343bf7ee7" [Point, Time]
);
