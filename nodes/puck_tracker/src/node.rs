//! The ROS 2 side of the tracker without DDS: the node's parameters ([`Config`]) and the
//! per-message logic ([`TrackerNode`]) that turns `sensor_msgs/CameraInfo` and
//! `sensor_msgs/Image` into `geometry_msgs/PointStamped` puck positions. The DDS runner
//! (`ros` module, feature `ros`) only moves messages between topics and this type, so that
//! everything here is unit-testable without a network.
//!
//! Rules (see [`TrackerNode::on_image`]):
//! - frames are skipped until the first valid camera_info ([`FrameProblem::NoCameraInfo`]);
//! - encodings `16UC1` (millimetres, 0 = invalid) and `32FC1` (metres, NaN = invalid), either
//!   endianness, rows padded to `step`; anything else is a [`FrameProblem`], never a panic;
//! - the image stamp must increase strictly from frame to frame;
//! - only a [`PuckObservation::Visible`] puck yields a point (z = 0, frame = the base frame);
//!   a puck that is not visible yields nothing but a line in [`FrameOutput::status`].

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::sensor_msgs::{CameraInfo, Image};
use hockey_msgs::std_msgs::Header;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use robot_model::camera::{DEFAULT_CAMERA_ORIENTATION_XYZW, DEFAULT_CAMERA_POSITION_M};
use serde::Deserialize;

use crate::{
    DepthImage, DetectorConfig, Intrinsics, PuckObservation, PuckTracker, TrackerConfig,
    TrackerError,
};

/// Parameters the tracker node cannot run with (the message names the parameter).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A camera coordinate that is NaN or infinite.
    #[error("{0} must be finite")]
    NotFinite(&'static str),
    /// Both ways of giving the camera's orientation.
    #[error("give camera.orientation_xyzw or camera.rpy_rad, not both")]
    TwoOrientations,
    /// An orientation that is no rotation.
    #[error("camera.orientation_xyzw must be a finite, non-zero quaternion (x, y, z, w)")]
    Quaternion,
    /// Tracker or detector knobs the tracker refuses.
    #[error("invalid parameters: {0}")]
    Tracker(TrackerError),
    /// No frame to publish the points in.
    #[error("base_frame_id must not be empty")]
    NoBaseFrame,
}

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "puck_tracker";
/// `params/puck_tracker.yaml`, compiled in: every key is optional, its default that of
/// [`Config::default`], so the file sets none (it says why `params/kinect.yaml` is not it).
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/puck_tracker.yaml");

/// The node's parameters (all optional; unknown keys are rejected by ros_common).
///
/// ```yaml
/// puck_tracker:
///   ros__parameters:
///     base_frame_id: base_link
///     control_home_xy_m: [0.6, 0.0]
///     publish_status: true
///     camera:
///       position_m: [1.7, 0.0, 2.2]
///       orientation_xyzw: [1.0, 0.0, 0.0, 0.0]   # or rpy_rad: [3.14159265, 0.0, 0.0]
///     tracker:
///       gate_m: 0.05
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Frame of the published points (the robot base; z up, floor z = 0).
    pub base_frame_id: String,
    /// Where the control puck starts, base frame, m.
    pub control_home_xy_m: [f64; 2],
    /// Whether to publish `~/status` (std_msgs/String) on frames where a puck is not visible.
    pub publish_status: bool,
    /// Pose of the camera's optical frame (z forward, x right, y down) in the base frame.
    pub camera: CameraPoseConfig,
    /// Tracker and detector knobs.
    pub tracker: TrackerKnobs,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            base_frame_id: "base_link".into(),
            control_home_xy_m: TrackerConfig::default().control_home_xy_m,
            publish_status: true,
            camera: CameraPoseConfig::default(),
            tracker: TrackerKnobs::default(),
        }
    }
}

/// The camera pose parameters: a position and one of two orientation forms.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraPoseConfig {
    /// Position, base frame, m (default [`DEFAULT_CAMERA_POSITION_M`]).
    pub position_m: Option<[f64; 3]>,
    /// Orientation as a quaternion x, y, z, w (normalised here; default
    /// [`DEFAULT_CAMERA_ORIENTATION_XYZW`]).
    pub orientation_xyzw: Option<[f64; 4]>,
    /// Orientation as roll, pitch, yaw, rad (fixed axes x, y, z, as tf2's `setRPY`); not
    /// together with `orientation_xyzw`.
    pub rpy_rad: Option<[f64; 3]>,
}

impl CameraPoseConfig {
    /// The pose, or a message naming the bad parameter.
    pub fn pose(&self) -> Result<Isometry3<f64>, ConfigError> {
        let [x, y, z] = self.position_m.unwrap_or(DEFAULT_CAMERA_POSITION_M);
        if ![x, y, z].iter().all(|c| c.is_finite()) {
            return Err(ConfigError::NotFinite("camera.position_m"));
        }
        let rotation = match (self.orientation_xyzw, self.rpy_rad) {
            (Some(_), Some(_)) => return Err(ConfigError::TwoOrientations),
            (None, Some([roll, pitch, yaw])) => {
                if ![roll, pitch, yaw].iter().all(|c| c.is_finite()) {
                    return Err(ConfigError::NotFinite("camera.rpy_rad"));
                }
                UnitQuaternion::from_euler_angles(roll, pitch, yaw)
            }
            (q, None) => {
                let [qx, qy, qz, qw] = q.unwrap_or(DEFAULT_CAMERA_ORIENTATION_XYZW);
                let q = Quaternion::new(qw, qx, qy, qz);
                let norm = q.norm();
                if !(norm.is_finite() && norm > 1e-6) {
                    return Err(ConfigError::Quaternion);
                }
                UnitQuaternion::from_quaternion(q)
            }
        };
        Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
    }
}

/// The cheap [`TrackerConfig`] / [`DetectorConfig`] knobs; defaults are the library's.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerKnobs {
    /// Puck radius, m.
    pub puck_radius_m: f64,
    /// Puck height, m.
    pub puck_height_m: f64,
    /// Gate around the control puck's home before it has been seen, m.
    pub home_gate_m: f64,
    /// Gate around a puck's last position, m.
    pub gate_m: f64,
    /// Fastest puck the gate allows, m/s.
    pub max_speed_m_per_s: f64,
    /// Frames in the velocity estimate.
    pub velocity_frames: usize,
    /// A puck slower than this is at rest, m/s.
    pub rest_speed_m_per_s: f64,
    /// Consecutive slow frames before a puck is at rest.
    pub rest_frames: usize,
}

impl Default for TrackerKnobs {
    fn default() -> Self {
        let t = TrackerConfig::default();
        Self {
            puck_radius_m: t.detector.puck_radius_m,
            puck_height_m: t.detector.puck_height_m,
            home_gate_m: t.home_gate_m,
            gate_m: t.gate_m,
            max_speed_m_per_s: t.max_speed_m_per_s,
            velocity_frames: t.velocity_frames,
            rest_speed_m_per_s: t.rest_speed_m_per_s,
            rest_frames: t.rest_frames,
        }
    }
}

impl Config {
    /// The library's tracker configuration. The detector's height band is scaled with the
    /// puck height (the library's defaults are half and 1.6 times it).
    pub fn tracker_config(&self) -> TrackerConfig {
        let k = &self.tracker;
        let defaults = DetectorConfig::default();
        let scale = k.puck_height_m / defaults.puck_height_m;
        TrackerConfig {
            detector: DetectorConfig {
                puck_radius_m: k.puck_radius_m,
                puck_height_m: k.puck_height_m,
                min_height_m: defaults.min_height_m * scale,
                max_height_m: defaults.max_height_m * scale,
                ..defaults
            },
            control_home_xy_m: self.control_home_xy_m,
            home_gate_m: k.home_gate_m,
            gate_m: k.gate_m,
            max_speed_m_per_s: k.max_speed_m_per_s,
            velocity_frames: k.velocity_frames,
            rest_speed_m_per_s: k.rest_speed_m_per_s,
            rest_frames: k.rest_frames,
        }
    }
}

/// The output topics, as written in code (private names: `/puck_tracker/...` for a node named
/// `puck_tracker` in `/`; remappable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    /// `~/target_puck`: the target puck (the learner's state).
    TargetPuck,
    /// `~/control_puck`: the control puck (the one the stick hits).
    ControlPuck,
}

impl Topic {
    /// The name as written in code.
    pub const fn name(self) -> &'static str {
        match self {
            Self::TargetPuck => TARGET_TOPIC,
            Self::ControlPuck => CONTROL_TOPIC,
        }
    }
}

/// Depth image topic (relative: remap it to the driver's, e.g. `/kinect/depth/image_raw`).
pub const IMAGE_TOPIC: &str = "depth/image_raw";
/// Camera info topic (relative).
pub const CAMERA_INFO_TOPIC: &str = "depth/camera_info";
/// Target puck topic.
pub const TARGET_TOPIC: &str = "~/target_puck";
/// Control puck topic.
pub const CONTROL_TOPIC: &str = "~/control_puck";
/// Status topic (std_msgs/String), on frames where a puck is not visible.
pub const STATUS_TOPIC: &str = "~/status";

/// Why a frame or a camera_info was not used. Each is logged by the runner and the message
/// skipped; the node carries on with the next one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameProblem {
    /// No valid camera_info has arrived yet.
    #[error("no valid depth/camera_info received yet: skipping depth frames until one arrives")]
    NoCameraInfo,
    /// The encoding is neither 16UC1 nor 32FC1.
    #[error(
        "depth image encoding '{0}' is not supported (expected 16UC1 millimetres or 32FC1 metres)"
    )]
    Encoding(String),
    /// Image size differs from the camera_info's.
    #[error("depth image is {width}x{height}, camera_info says {info_width}x{info_height}")]
    Size {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// camera_info width.
        info_width: usize,
        /// camera_info height.
        info_height: usize,
    },
    /// The row step is shorter than a row of pixels.
    #[error("depth image step {step} bytes is less than width {width} x {bytes_per_pixel} bytes")]
    Step {
        /// `step`.
        step: u32,
        /// `width`.
        width: u32,
        /// Bytes per pixel of the encoding.
        bytes_per_pixel: u32,
    },
    /// `data` is not `step * height` bytes.
    #[error("depth image data has {actual} bytes, step x height = {expected}")]
    DataLength {
        /// `step * height`.
        expected: u64,
        /// `data.len()`.
        actual: usize,
    },
    /// The stamp does not increase.
    #[error(
        "depth image stamp {sec}.{nanosec:09} s is not after the previous frame's \
         {previous_sec}.{previous_nanosec:09} s"
    )]
    Stamp {
        /// Seconds of the offending stamp.
        sec: i32,
        /// Nanoseconds of the offending stamp.
        nanosec: u32,
        /// Seconds of the previous stamp.
        previous_sec: i32,
        /// Nanoseconds of the previous stamp.
        previous_nanosec: u32,
    },
    /// A camera_info the tracker cannot use (e.g. zero focal length).
    #[error("depth/camera_info ignored: {0}")]
    CameraInfo(String),
    /// The tracker refused the frame.
    #[error("tracker: {0}")]
    Tracker(#[from] TrackerError),
}

impl FrameProblem {
    /// A short name of the kind of problem, for throttling repeated warnings.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::NoCameraInfo => "no_camera_info",
            Self::Encoding(_) => "encoding",
            Self::Size { .. } => "size",
            Self::Step { .. } => "step",
            Self::DataLength { .. } => "data_length",
            Self::Stamp { .. } => "stamp",
            Self::CameraInfo(_) => "camera_info",
            Self::Tracker(_) => "tracker",
        }
    }
}

/// What one depth frame produced.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameOutput {
    /// One point per visible puck, for its topic.
    pub points: Vec<(Topic, PointStamped)>,
    /// Set when a puck is not visible: e.g. `target_puck not visible`.
    pub status: Option<String>,
}

/// The node's logic: camera_info and depth frames in, puck points out. No DDS.
#[derive(Debug)]
pub struct TrackerNode {
    config: Config,
    tracker_config: TrackerConfig,
    camera_pose: Isometry3<f64>,
    intrinsics: Option<Intrinsics>,
    tracker: Option<PuckTracker>,
    last_stamp: Option<Time>,
    millimetres: Vec<u16>,
    metres: Vec<f32>,
}

impl TrackerNode {
    /// Checks the configuration (camera pose and tracker knobs, with Kinect v1 intrinsics as a
    /// stand-in until camera_info arrives).
    pub fn new(config: Config) -> Result<Self, ConfigError> {
        let camera_pose = config.camera.pose()?;
        let tracker_config = config.tracker_config();
        PuckTracker::new(tracker_config.clone(), Intrinsics::kinect_v1(), camera_pose)
            .map_err(ConfigError::Tracker)?;
        if config.base_frame_id.is_empty() {
            return Err(ConfigError::NoBaseFrame);
        }
        Ok(Self {
            config,
            tracker_config,
            camera_pose,
            intrinsics: None,
            tracker: None,
            last_stamp: None,
            millimetres: Vec::new(),
            metres: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The camera pose in use.
    pub fn camera_pose(&self) -> &Isometry3<f64> {
        &self.camera_pose
    }

    /// The intrinsics in use, once a camera_info has been accepted.
    pub fn intrinsics(&self) -> Option<&Intrinsics> {
        self.intrinsics.as_ref()
    }

    /// Takes fx, fy, cx, cy and the size from a camera_info. Returns `Ok(true)` if the
    /// intrinsics changed (the tracker then starts over: both identities are forgotten), `Ok(false)`
    /// if they are the ones in use. An unusable camera_info leaves the previous one in use.
    pub fn on_camera_info(&mut self, info: &CameraInfo) -> Result<bool, FrameProblem> {
        let intrinsics = Intrinsics {
            width: info.width as usize,
            height: info.height as usize,
            fx: info.k[0],
            fy: info.k[4],
            cx: info.k[2],
            cy: info.k[5],
        };
        if self.intrinsics == Some(intrinsics) {
            return Ok(false);
        }
        let tracker = PuckTracker::new(self.tracker_config.clone(), intrinsics, self.camera_pose)
            .map_err(|e| FrameProblem::CameraInfo(e.to_string()))?;
        self.intrinsics = Some(intrinsics);
        self.tracker = Some(tracker);
        self.last_stamp = None;
        Ok(true)
    }

    /// Processes one depth frame: the points of the visible pucks, stamped with the image's
    /// stamp, in the base frame, z = 0; or why the frame was skipped.
    pub fn on_image(&mut self, image: &Image) -> Result<FrameOutput, FrameProblem> {
        let (Some(tracker), Some(intrinsics)) = (self.tracker.as_mut(), self.intrinsics) else {
            return Err(FrameProblem::NoCameraInfo);
        };
        let bytes_per_pixel = match image.encoding.as_str() {
            "16UC1" => 2,
            "32FC1" => 4,
            other => return Err(FrameProblem::Encoding(other.to_owned())),
        };
        if image.width as usize != intrinsics.width || image.height as usize != intrinsics.height {
            return Err(FrameProblem::Size {
                width: image.width,
                height: image.height,
                info_width: intrinsics.width,
                info_height: intrinsics.height,
            });
        }
        let row_bytes = u64::from(image.width) * bytes_per_pixel;
        if u64::from(image.step) < row_bytes {
            return Err(FrameProblem::Step {
                step: image.step,
                width: image.width,
                bytes_per_pixel: bytes_per_pixel as u32,
            });
        }
        let expected = u64::from(image.step) * u64::from(image.height);
        if image.data.len() as u64 != expected {
            return Err(FrameProblem::DataLength {
                expected,
                actual: image.data.len(),
            });
        }
        let stamp = image.header.stamp;
        if let Some(previous) = self.last_stamp
            && stamp.as_nanos() <= previous.as_nanos()
        {
            return Err(FrameProblem::Stamp {
                sec: stamp.sec,
                nanosec: stamp.nanosec,
                previous_sec: previous.sec,
                previous_nanosec: previous.nanosec,
            });
        }
        let big_endian = image.is_bigendian != 0;
        let rows = image
            .data
            .chunks_exact(image.step as usize)
            .map(|row| &row[..row_bytes as usize]);
        let depth = if bytes_per_pixel == 2 {
            self.millimetres.clear();
            for row in rows {
                self.millimetres.extend(row.chunks_exact(2).map(|b| {
                    let b = [b[0], b[1]];
                    if big_endian {
                        u16::from_be_bytes(b)
                    } else {
                        u16::from_le_bytes(b)
                    }
                }));
            }
            DepthImage::Millimetres(&self.millimetres)
        } else {
            self.metres.clear();
            for row in rows {
                self.metres.extend(row.chunks_exact(4).map(|b| {
                    let b = [b[0], b[1], b[2], b[3]];
                    if big_endian {
                        f32::from_be_bytes(b)
                    } else {
                        f32::from_le_bytes(b)
                    }
                }));
            }
            DepthImage::Metres(&self.metres)
        };
        let output = tracker.update(stamp.as_secs_f64(), depth)?;
        self.last_stamp = Some(stamp);

        let mut result = FrameOutput::default();
        let mut missing = Vec::new();
        for (topic, observation, label) in [
            (Topic::TargetPuck, output.target, "target_puck"),
            (Topic::ControlPuck, output.control, "control_puck"),
        ] {
            match observation {
                PuckObservation::Visible(state) => result.points.push((
                    topic,
                    PointStamped {
                        header: Header {
                            stamp,
                            frame_id: self.config.base_frame_id.clone(),
                        },
                        point: Point {
                            x: state.xy_m[0],
                            y: state.xy_m[1],
                            z: 0.0,
                        },
                    },
                )),
                PuckObservation::NotVisible => missing.push(label),
            }
        }
        if !missing.is_empty() {
            result.status = Some(format!(
                "{} not visible at {}.{:09} s ({} puck-sized detections, floor {})",
                missing.join(" and "),
                stamp.sec,
                stamp.nanosec,
                output.detections,
                if output.floor.is_some() {
                    "found"
                } else {
                    "not found"
                },
            ));
        }
        Ok(result)
    }
}

/// Decides which problems to log, so that a wrong stream at 30 Hz does not flood the log: the
/// first of each kind, then every `every`-th of that kind; [`FrameProblem::NoCameraInfo`] only
/// once until a camera_info arrives.
#[derive(Debug, Clone, Default)]
pub struct WarnThrottle {
    counts: std::collections::BTreeMap<&'static str, u64>,
}

impl WarnThrottle {
    /// Repeats of one kind between two logged warnings.
    pub const EVERY: u64 = 300;

    /// Whether to log this problem; counts it.
    pub fn should_log(&mut self, problem: &FrameProblem) -> bool {
        let count = self.counts.entry(problem.kind()).or_insert(0);
        *count += 1;
        if matches!(problem, FrameProblem::NoCameraInfo) {
            *count == 1
        } else {
            (*count - 1).is_multiple_of(Self::EVERY)
        }
    }

    /// A camera_info arrived: a later lack of one is news again.
    pub fn camera_info_arrived(&mut self) {
        self.counts.remove(FrameProblem::NoCameraInfo.kind());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded file changes nothing: the node runs on [`Config::default`], as it did
    /// without one.
    #[test]
    fn the_embedded_defaults_are_the_config_defaults() {
        let file = ros_common::ParamFile::parse("embedded", DEFAULT_PARAMS).unwrap();
        let params = ros_common::NodeParams::resolve(&format!("/{NODE_NAME}"), &[file], &[]);
        assert_eq!(params.iter().count(), 0);
        assert_eq!(params.deserialize::<Config>().unwrap(), Config::default());
    }
}
