//! Puck positions from Kinect v1 depth images, as a plain library without DDS.
//!
//! Depth has no colour, so the pucks are found by height above the floor and told apart by
//! tracking. Per frame ([`Detector`]):
//!
//! 1. back-project the valid pixels (16UC1 mm or 32FC1 m, [`DepthImage`]) with the
//!    [`Intrinsics`];
//! 2. fit the floor by RANSAC on a pixel grid, candidates constrained to lie near the floor
//!    expected from the camera pose (z = 0 only as a prior), then refine by least squares on
//!    the inliers ([`FloorPlane`]);
//! 3. box-filter the heights above that floor (5x5, valid pixels only) and keep the pixels
//!    12.5-40 mm above it;
//! 4. label 4-connected components in the image; drop those touching the image border
//!    (partly out of view) or something taller than a puck (partly hidden, e.g. under the
//!    stick) and those whose pixel count fits neither one puck at their range nor two (pucks
//!    in contact, split by 2-means);
//! 5. cut each pixel's ray with the top plane of the puck, take the centroid and correct it to
//!    the cylinder axis (the visible side wall stretches the blob toward the camera's nadir).
//!
//! Over frames ([`PuckTracker`]) detections are assigned to the control and the target puck
//! by gated nearest neighbour; velocities come from a least-squares fit over the last frames,
//! a puck is at rest after several slow frames, and a puck without a detection is
//! [`PuckObservation::NotVisible`], never a guessed position.
//!
//! The ROS 2 node (`puck_tracker` binary) is a thin adapter: [`node`] holds its parameters
//! and per-message logic without DDS, `ros` (feature `ros`, default) the DDS runner.
//!
//! Frames: base (z up, floor z = 0, x toward the zones) and the camera's optical frame (z
//! forward, x right, y down); the camera pose is the optical frame's pose in the base frame.

pub mod detect;
pub mod error;
pub mod node;
#[cfg(feature = "ros")]
pub mod ros;
pub mod track;

pub use detect::{DepthImage, Detection, Detector, DetectorConfig, FloorPlane, Frame, Intrinsics};
pub use error::TrackerError;
pub use track::{PuckObservation, PuckState, PuckTracker, TrackerConfig, TrackerOutput};
