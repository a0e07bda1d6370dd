//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while reading the robot (URDF), a demonstration or reward zones,
/// or while validating a trajectory.
///
/// Bad inputs (files, configs, trajectories) are reported here, never by a panic.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The URDF text is not valid URDF.
    #[error("URDF does not parse: {0}")]
    UrdfParse(#[from] urdf_rs::UrdfError),
    /// The URDF parses but does not describe the hockey robot the hockey robot model needs.
    #[error("URDF is not a usable hockey robot: {0}")]
    UrdfModel(String),
    /// A configuration value is out of its physical range.
    #[error("configuration value `{key}` = {value} is invalid: {reason}")]
    ConfigValue {
        /// Dotted name of the parameter.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A trajectory has no points.
    #[error("the trajectory has no points")]
    EmptyTrajectory,
    /// A trajectory has a different number of velocity rows than position rows.
    #[error("the trajectory has {times} times but {rows} {what} rows")]
    RowCountMismatch {
        /// Number of time stamps.
        times: usize,
        /// Number of rows of `what`.
        rows: usize,
        /// Which rows ("position" or "velocity").
        what: &'static str,
    },
    /// A trajectory point has the wrong number of joint values.
    #[error("trajectory point {point}: expected {expected} joint {what} values, got {got}")]
    JointCount {
        /// Index of the point.
        point: usize,
        /// Number of joints of the arm.
        expected: usize,
        /// Number of values given.
        got: usize,
        /// "position" or "velocity".
        what: &'static str,
    },
    /// A time stamp or joint value is NaN or infinite.
    #[error("trajectory point {point}: {what} is not finite ({value})")]
    NonFinite {
        /// Index of the point.
        point: usize,
        /// Which value ("time", "position of joint 3", ...).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// Time stamps do not increase strictly, or the first one is negative.
    #[error("trajectory point {point}: time {time} s must be greater than {previous} s")]
    NonIncreasingTime {
        /// Index of the point.
        point: usize,
        /// Its time stamp.
        time: f64,
        /// The time stamp it must exceed (the previous point's, or 0 for the first).
        previous: f64,
    },
    /// A trajectory time that no `trajectory_msgs/JointTrajectoryPoint` can carry as its
    /// `time_from_start` (see [`crate::trajectory::time_from_start`]).
    #[error(
        "time {time} s is no time from start: it must be finite, at least 0 s and below 2^31 s \
         (the i32 seconds of builtin_interfaces/Duration)"
    )]
    TimeFromStart {
        /// The offending time, s.
        time: f64,
    },
    /// A commanded joint position is outside the URDF position limits.
    #[error(
        "trajectory point {point}: joint {joint} position {value} rad is outside [{lower}, {upper}]"
    )]
    PositionLimit {
        /// Index of the point.
        point: usize,
        /// URDF name of the joint.
        joint: String,
        /// The commanded position.
        value: f64,
        /// Lower URDF limit.
        lower: f64,
        /// Upper URDF limit.
        upper: f64,
    },
    /// A commanded (or implied, between two points) joint speed exceeds the URDF velocity limit.
    #[error(
        "trajectory point {point}: joint {joint} speed {speed} rad/s exceeds the limit {limit}"
    )]
    VelocityLimit {
        /// Index of the point.
        point: usize,
        /// URDF name of the joint.
        joint: String,
        /// The commanded or implied speed.
        speed: f64,
        /// The URDF velocity limit.
        limit: f64,
    },
    /// A demonstration CSV file is malformed.
    #[error("demonstration line {line}: {message}")]
    Demonstration {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}
