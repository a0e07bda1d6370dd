//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while loading the hockey world or running a strike.
///
/// Bad inputs (files, configs, trajectories) are reported here, never by a panic.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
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
    /// The URDF parses but does not describe the hockey robot this simulator needs.
    #[error("URDF is not a usable hockey robot: {0}")]
    UrdfModel(String),
    /// The configuration is not valid ROS 2 parameter YAML, or has an unknown, mistyped or
    /// missing key (the message names the key and the file and line, or `-p` rule, of its
    /// value).
    #[error("configuration does not parse: {0}")]
    ConfigParse(#[from] ros_config::Error),
    /// A parameter file without any parameter for the `simulator` node.
    #[error(
        "{file}: no parameters for node /simulator (the file's node sections: {sections}); \
         they go under `simulator: ros__parameters:`"
    )]
    NoSimulatorSection {
        /// The file, as labelled.
        file: String,
        /// Its node sections, normalised (`/learner, /**`), or `none`.
        sections: String,
    },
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
    /// A trajectory does not start at the arm's rest pose.
    #[error("the trajectory starts joint {joint} at {start} rad, but the arm rests at {rest} rad")]
    StartAwayFromRest {
        /// URDF name of the joint.
        joint: String,
        /// The trajectory's first position of that joint.
        start: f64,
        /// The rest position of that joint.
        rest: f64,
    },
    /// The target puck rests where the control puck's home is, so the control puck cannot be
    /// put back.
    #[error("the target puck at ({x}, {y}) m overlaps the control puck's home")]
    HomeOccupied {
        /// Target puck x.
        x: f64,
        /// Target puck y.
        y: f64,
    },
    /// A received `trajectory_msgs/JointTrajectory` is malformed (the message names the field).
    #[error("trajectory message: {0}")]
    Message(#[from] hockey_msgs::ValidationError),
    /// A trajectory message names joints the robot does not have.
    #[error("trajectory message: unknown joint names {names:?} (the robot's joints: {known:?})")]
    UnknownJoints {
        /// The names not in the URDF.
        names: Vec<String>,
        /// The robot's joint names, in URDF order.
        known: Vec<String>,
    },
    /// A trajectory message leaves out some of the robot's joints.
    #[error("trajectory message: joints {names:?} are missing (all {expected} are required)")]
    MissingJoints {
        /// The robot's joints not in the message.
        names: Vec<String>,
        /// Number of joints of the robot.
        expected: usize,
    },
    /// Some points of a trajectory message give velocities and others do not.
    #[error(
        "trajectory message: points[{point}].velocities is empty but points[{first}].velocities \
         is not: give velocities for every point or for none"
    )]
    PartialVelocities {
        /// A point without velocities.
        point: usize,
        /// A point with velocities.
        first: usize,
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
