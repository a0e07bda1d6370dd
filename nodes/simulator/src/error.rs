//! The one error type of this crate.

use robot_model::ModelError;

/// Everything that can go wrong while loading the hockey world or running a strike: the robot
/// model's errors ([`ModelError`]: URDF, trajectories, configuration values, files) and the
/// simulator's own.
///
/// Bad inputs (files, configs, trajectories) are reported here, never by a panic.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The robot model, a trajectory, a file or a configuration value is unusable.
    #[error(transparent)]
    Model(#[from] ModelError),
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
}
