//! Timed joint trajectories, as a `trajectory_msgs/JointTrajectory` carries them: time stamps
//! from the start of the motion, joint positions and optionally joint velocities; and the one
//! conversion of trajectory points into that message ([`write_points`], with the one rule for
//! times it cannot carry, [`time_from_start`]), for this crate's [`ArmTrajectory`] and the
//! DMP executor's planned trajectories alike.

use hockey_msgs::builtin_interfaces::Duration;
use hockey_msgs::std_msgs::Header;
use hockey_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};

use crate::error::ModelError;
use crate::kinematics::{JOINT_COUNT, JointVector, RobotModel};

/// Relative slack on velocity limits, so that a trajectory sampled exactly at the limit is not
/// rejected for rounding.
const VELOCITY_LIMIT_SLACK: f64 = 1e-6;

/// A trajectory time (s from the start of the motion) as the `time_from_start` of a
/// `trajectory_msgs/JointTrajectoryPoint`, rounded to the nearest nanosecond.
///
/// The one rule for a time the message cannot carry: a time that is not finite, is negative,
/// or rounds to 2^31 s or more (beyond the `i32` seconds of `builtin_interfaces/Duration`) is
/// invalid input, an error that names it, never clamped.
pub fn time_from_start(time_s: f64) -> Result<Duration, ModelError> {
    let invalid = ModelError::TimeFromStart { time: time_s };
    if time_s.is_nan() || time_s < 0.0 {
        return Err(invalid);
    }
    Duration::from_secs_f64(time_s).ok_or(invalid)
}

/// Writes one message point per `(time_s, positions, velocities)` row into `points`, reusing
/// their allocations (a sender of one trajectory after another allocates nothing per point):
/// positions and velocities as given (no velocities: an empty slice), accelerations and efforts
/// empty, `time_from_start` by [`time_from_start`]. On error `points` is partly written.
pub fn write_points<'a>(
    rows: impl IntoIterator<Item = (f64, &'a [f64], &'a [f64])>,
    points: &mut Vec<JointTrajectoryPoint>,
) -> Result<(), ModelError> {
    let mut written = 0;
    for (time_s, positions, velocities) in rows {
        if written == points.len() {
            points.push(JointTrajectoryPoint::default());
        }
        let point = &mut points[written];
        positions.clone_into(&mut point.positions);
        velocities.clone_into(&mut point.velocities);
        point.accelerations.clear();
        point.effort.clear();
        point.time_from_start = time_from_start(time_s)?;
        written += 1;
    }
    points.truncate(written);
    Ok(())
}

/// A validated timed joint trajectory (finite values, [`JOINT_COUNT`] joints, strictly increasing
/// times starting at or after 0 s, each a [`time_from_start`] a message can carry).
///
/// Between points it is interpolated by cubic Hermite segments when velocities are given and
/// linearly otherwise. Before the first point it holds the first position; after the last it
/// holds the last (the arm stops there).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTrajectory {
    times: Vec<f64>,
    positions: Vec<JointVector>,
    velocities: Option<Vec<JointVector>>,
}

impl ArmTrajectory {
    /// Validates and builds a trajectory; `positions[i]` (and `velocities[i]`) belong to
    /// `times[i]` (s from the start of the motion), joints in chain order.
    pub fn new(
        times: Vec<f64>,
        positions: &[Vec<f64>],
        velocities: Option<&[Vec<f64>]>,
    ) -> Result<Self, ModelError> {
        Self::from_rows(times, positions, velocities)
    }

    /// [`Self::new`] from rows that already hold [`JOINT_COUNT`] values each (no allocation
    /// per point, e.g. for a decoded message).
    pub fn from_joint_vectors(
        times: Vec<f64>,
        positions: &[JointVector],
        velocities: Option<&[JointVector]>,
    ) -> Result<Self, ModelError> {
        Self::from_rows(times, positions, velocities)
    }

    fn from_rows<R: AsRef<[f64]>>(
        times: Vec<f64>,
        positions: &[R],
        velocities: Option<&[R]>,
    ) -> Result<Self, ModelError> {
        if times.is_empty() {
            return Err(ModelError::EmptyTrajectory);
        }
        let mut previous = 0.0;
        for (point, &time) in times.iter().enumerate() {
            if !time.is_finite() {
                return Err(ModelError::NonFinite {
                    point,
                    what: "time".into(),
                    value: time,
                });
            }
            let increasing = if point == 0 {
                time >= 0.0
            } else {
                time > previous
            };
            if !increasing {
                return Err(ModelError::NonIncreasingTime {
                    point,
                    time,
                    previous,
                });
            }
            previous = time;
        }
        // The times increase, so the last is the one that might not fit a message.
        time_from_start(previous)?;
        let positions = joint_rows(&times, positions, "position")?;
        let velocities = velocities
            .map(|rows| joint_rows(&times, rows, "velocity"))
            .transpose()?;
        Ok(Self {
            times,
            positions,
            velocities,
        })
    }

    /// Time stamps, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Joint positions per point, rad.
    pub fn positions(&self) -> &[JointVector] {
        &self.positions
    }

    /// Joint velocities per point, rad/s, if given.
    pub fn velocities(&self) -> Option<&[JointVector]> {
        self.velocities.as_deref()
    }

    /// The trajectory as the arm topic carries it, for the joints `joint_names` (chain
    /// order): [`write_points`] of its points (velocities when it has them), a zero header
    /// stamp (start on arrival).
    pub fn to_msg(&self, joint_names: Vec<String>) -> JointTrajectory {
        let rows = self.times.iter().zip(&self.positions).enumerate();
        let rows = rows.map(|(point, (&time, positions))| {
            let velocities = self.velocities.as_ref().map_or(&[][..], |v| &v[point][..]);
            (time, &positions[..], velocities)
        });
        let mut message = JointTrajectory {
            header: Header::default(),
            joint_names,
            points: Vec::with_capacity(self.times.len()),
        };
        write_points(rows, &mut message.points)
            .expect("the times were checked with time_from_start when the trajectory was built");
        message
    }

    /// Time of the last point, s: when the arm has finished the motion.
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Joint positions at time `time` (s), interpolated as described on the type.
    pub fn position_at(&self, time: f64) -> JointVector {
        let last = self.times.len() - 1;
        if time <= self.times[0] {
            return self.positions[0];
        }
        if time >= self.times[last] {
            return self.positions[last];
        }
        let segment = self.times.partition_point(|&stamp| stamp <= time) - 1;
        let (t0, t1) = (self.times[segment], self.times[segment + 1]);
        let span = t1 - t0;
        let s = (time - t0) / span;
        let (p0, p1) = (&self.positions[segment], &self.positions[segment + 1]);
        match &self.velocities {
            None => std::array::from_fn(|joint| p0[joint] + s * (p1[joint] - p0[joint])),
            Some(velocities) => {
                let (v0, v1) = (&velocities[segment], &velocities[segment + 1]);
                let s2 = s * s;
                let s3 = s2 * s;
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                std::array::from_fn(|joint| {
                    h00 * p0[joint]
                        + h10 * span * v0[joint]
                        + h01 * p1[joint]
                        + h11 * span * v1[joint]
                })
            }
        }
    }

    /// Joint velocities at time `time` (s), rad/s: the time derivative of [`Self::position_at`]
    /// (zero before the first and after the last point, where the position is held), so that
    /// a published joint state agrees with the commanded motion.
    pub fn velocity_at(&self, time: f64) -> JointVector {
        let last = self.times.len() - 1;
        if time <= self.times[0] || time >= self.times[last] {
            return [0.0; JOINT_COUNT];
        }
        let segment = self.times.partition_point(|&stamp| stamp <= time) - 1;
        let (t0, t1) = (self.times[segment], self.times[segment + 1]);
        let span = t1 - t0;
        let s = (time - t0) / span;
        let (p0, p1) = (&self.positions[segment], &self.positions[segment + 1]);
        match &self.velocities {
            None => std::array::from_fn(|joint| (p1[joint] - p0[joint]) / span),
            Some(velocities) => {
                let (v0, v1) = (&velocities[segment], &velocities[segment + 1]);
                let s2 = s * s;
                // Derivatives of the Hermite basis with respect to s.
                let d00 = 6.0 * s2 - 6.0 * s;
                let d10 = 3.0 * s2 - 4.0 * s + 1.0;
                let d01 = -6.0 * s2 + 6.0 * s;
                let d11 = 3.0 * s2 - 2.0 * s;
                std::array::from_fn(|joint| {
                    (d00 * p0[joint] + d01 * p1[joint]) / span + d10 * v0[joint] + d11 * v1[joint]
                })
            }
        }
    }

    /// Checks the trajectory against the robot's URDF limits: every position within the
    /// position limits; every given velocity, and the mean speed between consecutive points,
    /// within the velocity limits.
    pub fn check_limits(&self, robot: &RobotModel) -> Result<(), ModelError> {
        let limits = robot.joint_limits();
        for (point, positions) in self.positions.iter().enumerate() {
            for (limit, &value) in limits.iter().zip(positions) {
                if value < limit.lower || value > limit.upper {
                    return Err(ModelError::PositionLimit {
                        point,
                        joint: limit.name.clone(),
                        value,
                        lower: limit.lower,
                        upper: limit.upper,
                    });
                }
            }
        }
        let speed_error = |point: usize, joint: usize, speed: f64| {
            let limit = &limits[joint];
            (speed > limit.velocity * (1.0 + VELOCITY_LIMIT_SLACK)).then(|| {
                ModelError::VelocityLimit {
                    point,
                    joint: limit.name.clone(),
                    speed,
                    limit: limit.velocity,
                }
            })
        };
        for point in 1..self.times.len() {
            let span = self.times[point] - self.times[point - 1];
            for joint in 0..JOINT_COUNT {
                let mean_speed =
                    (self.positions[point][joint] - self.positions[point - 1][joint]).abs() / span;
                if let Some(error) = speed_error(point, joint, mean_speed) {
                    return Err(error);
                }
            }
        }
        for (point, velocities) in self.velocities.iter().flatten().enumerate() {
            for (joint, velocity) in velocities.iter().enumerate() {
                if let Some(error) = speed_error(point, joint, velocity.abs()) {
                    return Err(error);
                }
            }
        }
        Ok(())
    }
}

fn joint_rows<R: AsRef<[f64]>>(
    times: &[f64],
    rows: &[R],
    what: &'static str,
) -> Result<Vec<JointVector>, ModelError> {
    if rows.len() != times.len() {
        return Err(ModelError::RowCountMismatch {
            times: times.len(),
            rows: rows.len(),
            what,
        });
    }
    rows.iter()
        .enumerate()
        .map(|(point, row)| {
            let row = row.as_ref();
            let values: JointVector = row.try_into().map_err(|_| ModelError::JointCount {
                point,
                expected: JOINT_COUNT,
                got: row.len(),
                what,
            })?;
            if let Some(joint) = values.iter().position(|value| !value.is_finite()) {
                return Err(ModelError::NonFinite {
                    point,
                    what: format!("{what} of joint {}", joint + 1),
                    value: values[joint],
                });
            }
            Ok(values)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::DEFAULT_STICK_LINK;

    fn robot() -> RobotModel {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../urdf/lwr4plus_hockey.urdf");
        RobotModel::from_urdf_file(&path, DEFAULT_STICK_LINK).expect("the URDF loads")
    }

    fn rows(rows: &[[f64; JOINT_COUNT]]) -> Vec<Vec<f64>> {
        rows.iter().map(|row| row.to_vec()).collect()
    }

    #[test]
    fn a_time_from_start_is_rounded_to_the_nanosecond_or_an_error_naming_it() {
        let duration = |sec, nanosec| Duration { sec, nanosec };
        assert_eq!(
            time_from_start(1.0 / 240.0).unwrap(),
            duration(0, 4_166_667)
        );
        assert_eq!(time_from_start(2.5).unwrap(), duration(2, 500_000_000));
        assert_eq!(time_from_start(0.0).unwrap(), duration(0, 0));
        let late = f64::from(i32::MAX) + 0.5;
        assert_eq!(
            time_from_start(late).unwrap(),
            duration(i32::MAX, 500_000_000)
        );
        // Longer than a Duration holds, negative (however little), or not a number at all:
        // invalid, not clamped.
        for bad in [2.0_f64.powi(31), 3e9, -1e-12, -1.0, f64::NAN, f64::INFINITY] {
            let error = time_from_start(bad).unwrap_err();
            assert!(
                matches!(error, ModelError::TimeFromStart { time } if time.to_bits() == bad.to_bits()),
                "{bad}: {error:?}"
            );
            assert!(
                error.to_string().starts_with(&format!("time {bad} s ")),
                "{error}"
            );
        }
    }

    #[test]
    fn the_message_carries_the_points_and_reuses_its_allocations() {
        let (zero, one) = ([0.0; JOINT_COUNT], [1.0; JOINT_COUNT]);
        let names: Vec<String> = (1..=JOINT_COUNT).map(|j| format!("j{j}")).collect();
        let with_velocities = ArmTrajectory::new(
            vec![0.0, 0.5],
            &rows(&[zero, one]),
            Some(&rows(&[one, zero])),
        )
        .unwrap();
        let message = with_velocities.to_msg(names.clone());
        assert_eq!(message.joint_names, names);
        assert_eq!(message.header, Header::default());
        assert_eq!(message.points.len(), 2);
        assert_eq!(message.points[1].positions, one);
        assert_eq!(message.points[0].velocities, one);
        assert_eq!(message.points[1].time_from_start.nanosec, 500_000_000);
        assert!(message.points[1].accelerations.is_empty());
        let without = ArmTrajectory::new(vec![0.25], &rows(&[one]), None).unwrap();
        assert!(
            without.to_msg(names.clone()).points[0]
                .velocities
                .is_empty()
        );

        // An earlier, longer message with accelerations is rewritten as a new one.
        let mut points = message.points.clone();
        points[0].accelerations = vec![1.0; JOINT_COUNT];
        write_points([(0.25, &one[..], &[][..])], &mut points).unwrap();
        assert_eq!(points, without.to_msg(names).points);
        let bad = write_points([(-1.0, &one[..], &[][..])], &mut points);
        assert!(matches!(bad, Err(ModelError::TimeFromStart { time: -1.0 })));
        // A trajectory is checked with the same rule when it is built.
        let too_long = ArmTrajectory::new(vec![0.0, 3e9], &rows(&[zero, zero]), None);
        assert!(matches!(
            too_long,
            Err(ModelError::TimeFromStart { time: 3e9 })
        ));
    }

    #[test]
    fn bad_trajectories_are_errors() {
        let zero = [0.0; JOINT_COUNT];
        let mut with_nan = zero;
        with_nan[3] = f64::NAN;
        assert!(matches!(
            ArmTrajectory::new(vec![], &[], None),
            Err(ModelError::EmptyTrajectory)
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![0.0, 1.0], &rows(&[zero, with_nan]), None),
            Err(ModelError::NonFinite { point: 1, .. })
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![0.0, f64::INFINITY], &rows(&[zero, zero]), None),
            Err(ModelError::NonFinite { point: 1, .. })
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![0.0], &[vec![0.0; 6]], None),
            Err(ModelError::JointCount {
                point: 0,
                got: 6,
                ..
            })
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![0.0, 1.0], &rows(&[zero]), None),
            Err(ModelError::RowCountMismatch { .. })
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![0.0, 1.0, 1.0], &rows(&[zero, zero, zero]), None),
            Err(ModelError::NonIncreasingTime { point: 2, .. })
        ));
        assert!(matches!(
            ArmTrajectory::new(vec![-0.1], &rows(&[zero]), None),
            Err(ModelError::NonIncreasingTime { point: 0, .. })
        ));
        assert!(matches!(
            ArmTrajectory::new(
                vec![0.0, 1.0],
                &rows(&[zero, zero]),
                Some(&rows(&[zero, with_nan]))
            ),
            Err(ModelError::NonFinite { point: 1, .. })
        ));
    }

    #[test]
    fn limits_are_checked_against_the_urdf() {
        let robot = robot();
        let zero = [0.0; JOINT_COUNT];
        let mut too_far = zero;
        too_far[1] = 2.2; // A2 is limited to +-120 deg = 2.094 rad
        let beyond = ArmTrajectory::new(vec![0.0, 10.0], &rows(&[zero, too_far]), None).unwrap();
        assert!(matches!(
            beyond.check_limits(&robot),
            Err(ModelError::PositionLimit { point: 1, ref joint, .. }) if joint == "lwr_joint_2"
        ));
        let mut moved = zero;
        moved[0] = 1.0;
        let too_fast = ArmTrajectory::new(vec![0.0, 0.1], &rows(&[zero, moved]), None).unwrap();
        assert!(matches!(
            too_fast.check_limits(&robot),
            Err(ModelError::VelocityLimit { point: 1, .. })
        ));
        let mut fast = zero;
        fast[6] = 100.0;
        let given_too_fast = ArmTrajectory::new(
            vec![0.0, 10.0],
            &rows(&[zero, zero]),
            Some(&rows(&[zero, fast])),
        )
        .unwrap();
        assert!(matches!(
            given_too_fast.check_limits(&robot),
            Err(ModelError::VelocityLimit { point: 1, .. })
        ));
        let fine = ArmTrajectory::new(vec![0.0, 10.0], &rows(&[zero, moved]), None).unwrap();
        assert!(fine.check_limits(&robot).is_ok());
    }

    #[test]
    fn interpolation_is_linear_or_hermite_and_holds_the_ends() {
        let mut end = [0.0; JOINT_COUNT];
        end[0] = 1.0;
        let times = vec![1.0, 2.0];
        let linear =
            ArmTrajectory::new(times.clone(), &rows(&[[0.0; JOINT_COUNT], end]), None).unwrap();
        assert_eq!(linear.position_at(0.0)[0], 0.0);
        assert_eq!(linear.position_at(1.25)[0], 0.25);
        assert_eq!(linear.position_at(3.0)[0], 1.0);
        assert_eq!(linear.duration(), 2.0);
        // Zero velocities at both ends: the cubic is the smoothstep 3s^2 - 2s^3.
        let zero_velocities = rows(&[[0.0; JOINT_COUNT], [0.0; JOINT_COUNT]]);
        let hermite = ArmTrajectory::new(
            times,
            &rows(&[[0.0; JOINT_COUNT], end]),
            Some(&zero_velocities),
        )
        .unwrap();
        assert!((hermite.position_at(1.25)[0] - (3.0 * 0.0625 - 2.0 * 0.015625)).abs() < 1e-12);
        assert_eq!(hermite.position_at(1.5)[0], 0.5);
        assert_eq!(linear.velocity_at(1.5)[0], 1.0);
        assert_eq!(linear.velocity_at(0.5), [0.0; JOINT_COUNT]);
        assert_eq!(linear.velocity_at(2.5), [0.0; JOINT_COUNT]);
        // The smoothstep's slope is 6 s (1 - s): 1.5 at the middle.
        assert!((hermite.velocity_at(1.5)[0] - 1.5).abs() < 1e-12);
        // The derivative matches a central difference of the positions.
        let h = 1e-6;
        let numeric =
            (hermite.position_at(1.3 + h)[0] - hermite.position_at(1.3 - h)[0]) / (2.0 * h);
        assert!((hermite.velocity_at(1.3)[0] - numeric).abs() < 1e-6);
    }
}
