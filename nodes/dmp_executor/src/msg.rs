//! Planned trajectories as ROS messages, and the time quantisation of the wire.
//!
//! A `trajectory_msgs/JointTrajectory` carries times as whole nanoseconds, and its reader (the
//! simulator node, a joint_trajectory_controller) turns them back into seconds as
//! `sec + nanosec * 1e-9`. So that an in-process run executes exactly what the node set
//! executes, it runs [`round_trip_times`] of the planned trajectory: the times a reader of the
//! message gets, bit for bit.

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::std_msgs::Header;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use robot_model::ModelError;
use robot_model::trajectory::{time_from_start, write_points};
use serde::{Deserialize, Serialize};

use crate::{DmpError, MotionLimits, Trajectory};

/// Why a trajectory cannot become a message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MsgError {
    /// A time the message cannot carry (negative, not finite, or beyond the `i32` seconds of
    /// `builtin_interfaces/Duration`): robot_model's one rule, [`time_from_start`].
    #[error(transparent)]
    Time(#[from] ModelError),
    /// The joint names do not match the trajectory's joints.
    #[error("{names} joint names for a trajectory of {joints} joints")]
    JointNames {
        /// Names given.
        names: usize,
        /// Joints of the trajectory.
        joints: usize,
    },
    /// The rounded times do not make a trajectory (two samples in the same nanosecond).
    #[error("rounded to nanoseconds: {0}")]
    Trajectory(#[from] DmpError),
}

/// The seconds a reader of the message gets for `secs`: [`time_from_start`], then
/// `sec + nanosec * 1e-9`. Idempotent, so the message of a round-tripped trajectory carries the
/// same durations as that of the original.
pub fn wire_secs(secs: f64) -> Result<f64, MsgError> {
    Ok(time_from_start(secs)?.as_secs_f64())
}

/// `trajectory` with every time replaced by [`wire_secs`] of it.
pub fn round_trip_times(trajectory: Trajectory) -> Result<Trajectory, MsgError> {
    let times = trajectory
        .times()
        .iter()
        .map(|&t| wire_secs(t))
        .collect::<Result<Vec<f64>, MsgError>>()?;
    Ok(trajectory.with_times(times)?)
}

/// Why a planned trajectory is not sent: see [`as_sent`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SendError {
    /// Its times do not fit the message.
    #[error(transparent)]
    Wire(#[from] MsgError),
    /// With the times the message carries, it breaks a limit.
    #[error("final limit check: {0}")]
    Limits(DmpError),
}

/// What the executor node sends for a planned `trajectory`: [`round_trip_times`] of it, checked
/// against `limits` once more, because the rounding moves the velocity changes between samples
/// (a slowed-down trajectory sits at its acceleration limit). The in-process run uses it too,
/// so that it refuses exactly what the node refuses.
pub fn as_sent(trajectory: Trajectory, limits: &MotionLimits) -> Result<Trajectory, SendError> {
    let rounded = round_trip_times(trajectory)?;
    limits.check(&rounded).map_err(SendError::Limits)?;
    Ok(rounded)
}

/// The message of `trajectory` for the joints `joint_names` (the trajectory's joint order):
/// positions and velocities per point, accelerations and efforts empty (joint_trajectory_controller
/// then interpolates cubically, as the simulator does), `time_from_start` by
/// [`time_from_start`] (robot_model's one conversion, [`write_points`]), and the given header
/// stamp (zero: start on arrival).
pub fn to_joint_trajectory(
    trajectory: &Trajectory,
    joint_names: &[String],
    stamp: Time,
) -> Result<JointTrajectory, MsgError> {
    let mut message = JointTrajectory::default();
    write_joint_trajectory(trajectory, joint_names, stamp, &mut message)?;
    Ok(message)
}

/// [`to_joint_trajectory`] into `message`, reusing its allocations: a sender of one
/// trajectory after another allocates nothing per point. On error `message` is partly written.
pub fn write_joint_trajectory(
    trajectory: &Trajectory,
    joint_names: &[String],
    stamp: Time,
    message: &mut JointTrajectory,
) -> Result<(), MsgError> {
    if joint_names.len() != trajectory.n_joints() {
        return Err(MsgError::JointNames {
            names: joint_names.len(),
            joints: trajectory.n_joints(),
        });
    }
    message.header = header(stamp);
    joint_names.clone_into(&mut message.joint_names);
    let rows = trajectory
        .points()
        .map(|point| (point.time, point.positions, point.velocities));
    Ok(write_points(rows, &mut message.points)?)
}

/// The trajectory without points that joint_trajectory_controller reads as "stop now and hold".
pub fn stop_trajectory(joint_names: &[String], stamp: Time) -> JointTrajectory {
    JointTrajectory {
        header: header(stamp),
        joint_names: joint_names.to_vec(),
        points: Vec::new(),
    }
}

fn header(stamp: Time) -> Header {
    Header {
        stamp,
        frame_id: String::new(),
    }
}

/// `std_msgs/Bool`, for `~/safety_stop`. Defined here because `hockey_msgs` has no `Bool` yet;
/// it belongs in `hockey_msgs::std_msgs` (type hash from rosbags, Jazzy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

impl hockey_msgs::RosMessage for Bool {
    const PACKAGE: &'static str = "std_msgs";
    const NAME: &'static str = "Bool";
    const ROS_TYPE: &'static str = "std_msgs/msg/Bool";
    const DDS_TYPE: &'static str = "std_msgs::msg::dds_::Bool_";
    const TYPE_HASH: &'static str =
        "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9";
    const MSG_TEXT: &'static str = "bool data\n";

    fn dependencies(_out: &mut Vec<hockey_msgs::Dependency>) {}
}

#[cfg(test)]
mod tests {
    use hockey_msgs::builtin_interfaces::Duration;
    use hockey_msgs::{Validate, cdr};

    use super::*;

    fn trajectory() -> Trajectory {
        let times = vec![0.0, 1.0 / 240.0, 2.0 / 240.0, 0.1 + 0.2];
        let positions = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
        let velocities = [1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 0.0, 0.0];
        Trajectory::new(2, times, &positions, &velocities, &[0.5; 8]).unwrap()
    }

    #[test]
    fn what_is_sent_is_checked_with_the_times_the_message_carries() {
        let limits = MotionLimits {
            lower: vec![-1.0],
            upper: vec![1.0],
            velocity: vec![1.0],
            acceleration: vec![1.0],
        };
        // The velocity change at exactly 1 rad/s^2 over 100400.4 ns, which the message carries
        // as 100400 ns: 4e-6 faster, beyond the limit.
        let t = 100_400.4e-9;
        let at_the_limit = Trajectory::new(1, vec![0.0, t], &[0.0, 0.0], &[0.0, t], &[0.0, 0.0]);
        let at_the_limit = at_the_limit.unwrap();
        assert!(limits.check(&at_the_limit).is_ok());
        let e = as_sent(at_the_limit, &limits).unwrap_err();
        assert!(matches!(e, SendError::Limits(_)), "{e}");
        assert!(e.to_string().starts_with("final limit check: "), "{e}");
        // Within the limits after the rounding too: the rounded trajectory.
        let sent = as_sent(
            trajectory(),
            &MotionLimits {
                lower: vec![-9.0; 2],
                upper: vec![9.0; 2],
                velocity: vec![9.0; 2],
                acceleration: vec![1e4; 2],
            },
        )
        .unwrap();
        assert_eq!(
            sent.times(),
            round_trip_times(trajectory()).unwrap().times()
        );
    }

    #[test]
    fn times_are_rounded_to_whole_nanoseconds() {
        assert_eq!(wire_secs(1.0 / 240.0).unwrap(), 4_166_667.0 * 1e-9);
        assert!(matches!(
            wire_secs(f64::NAN),
            Err(MsgError::Time(ModelError::TimeFromStart { time })) if time.is_nan()
        ));
        let e = wire_secs(3e9).unwrap_err();
        assert!(e.to_string().starts_with("time 3000000000 s "), "{e}");
    }

    #[test]
    fn the_message_carries_positions_velocities_and_rounded_times() {
        let names = vec!["a".to_owned(), "b".to_owned()];
        let stamp = Time { sec: 3, nanosec: 7 };
        let message = to_joint_trajectory(&trajectory(), &names, stamp).unwrap();
        message.validate().unwrap();
        assert_eq!(message.header.stamp, stamp);
        assert_eq!(message.joint_names, names);
        assert_eq!(message.points.len(), 4);
        let last = &message.points[3];
        assert_eq!(last.positions, [0.7, 0.8]);
        assert_eq!(last.velocities, [0.0, 0.0]);
        assert!(last.accelerations.is_empty() && last.effort.is_empty());
        assert_eq!(
            last.time_from_start,
            Duration {
                sec: 0,
                nanosec: 300_000_000
            }
        );
        let e = to_joint_trajectory(&trajectory(), &names[..1], stamp).unwrap_err();
        assert_eq!(e.to_string(), "1 joint names for a trajectory of 2 joints");
    }

    #[test]
    fn a_reused_message_is_written_as_a_new_one() {
        let names = vec!["a".to_owned(), "b".to_owned()];
        // An earlier message with more points, other names, a stamp and accelerations.
        let times = vec![0.0, 1.0, 2.0, 3.0, 4.0];
        let longer = Trajectory::new(2, times, &[9.0; 10], &[9.0; 10], &[0.0; 10]).unwrap();
        let other_names = ["x".to_owned(), "y".to_owned()];
        let stamp = Time { sec: 1, nanosec: 0 };
        let mut message = to_joint_trajectory(&longer, &other_names, stamp).unwrap();
        message.points[0].accelerations = vec![1.0, 2.0];
        write_joint_trajectory(&trajectory(), &names, Time::default(), &mut message).unwrap();
        assert_eq!(
            message,
            to_joint_trajectory(&trajectory(), &names, Time::default()).unwrap()
        );
    }

    #[test]
    fn round_tripped_times_are_what_a_reader_decodes() {
        let names = vec!["a".to_owned(), "b".to_owned()];
        let rounded = round_trip_times(trajectory()).unwrap();
        let message = to_joint_trajectory(&rounded, &names, Time::default()).unwrap();
        let original = to_joint_trajectory(&trajectory(), &names, Time::default()).unwrap();
        assert_eq!(message, original, "rounding twice changes nothing");
        let decoded: JointTrajectory = cdr::decode(&cdr::encode(&message).unwrap()).unwrap();
        for (point, &t) in decoded.points.iter().zip(rounded.times()) {
            let d = point.time_from_start;
            // The simulator's conversion, written out.
            assert_eq!(
                (d.sec as f64 + d.nanosec as f64 * 1e-9).to_bits(),
                t.to_bits()
            );
        }
    }

    #[test]
    fn stop_is_an_empty_trajectory_and_bool_is_std_msgs_bool() {
        let stop = stop_trajectory(&["a".to_owned()], Time::default());
        assert!(stop.points.is_empty());
        stop.validate().unwrap();
        // rosbags' CDR of std_msgs/Bool(data=True).
        assert_eq!(
            cdr::encode(&Bool { data: true }).unwrap(),
            [0x00, 0x01, 0x00, 0x00, 0x01]
        );
        assert_eq!(
            <Bool as hockey_msgs::RosMessage>::definition(),
            "bool data\n"
        );
    }
}
