//! Joint limits as a decorator on trajectories: every trajectory is checked against position,
//! velocity and acceleration limits before it may reach an arm, and either brought within them
//! (slowed down uniformly, positions clamped; where that is not enough, followed joint by joint
//! under the limits) or rejected with the first violation named.

use crate::msg::round_trip_times;
use crate::{DmpError, Trajectory, check};
use serde::{Deserialize, Serialize};

/// What to do with a trajectory that breaks a limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitMode {
    /// Slow the whole trajectory down until velocities and accelerations fit, and clamp
    /// positions into their range (that sample's velocity and acceleration become 0). If the
    /// result still breaks a limit, also with its times rounded to whole nanoseconds as a
    /// message carries them (a clamped joint stopped dead between two samples, or a velocity
    /// change at the acceleration limit made steeper by the rounding), the slowed-down motion
    /// is instead followed joint by joint within all limits, braking in time for the position
    /// limits, and brought to rest at its end.
    Clamp,
    /// Refuse it; the error names the joint, the sample and the limit.
    Reject,
}

/// The bounds a sent motion keeps, per joint (rad, rad/s, rad/s^2): derived from the robot's
/// own joint limits ([`robot_model::kinematics::JointLimits`], the URDF's, their one owner) by
/// the planner, with a speed margin and an acceleration bound the URDF does not have.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionLimits {
    /// Lowest positions.
    pub lower: Vec<f64>,
    /// Highest positions.
    pub upper: Vec<f64>,
    /// Largest speeds.
    pub velocity: Vec<f64>,
    /// Largest accelerations.
    pub acceleration: Vec<f64>,
}

/// One limit that changed a value: which joint, which limit, the value before and the limit.
/// Kept so that a node can say why it changed a motion, naming the joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitHit {
    /// The joint index.
    pub joint: usize,
    /// "goal position", "goal velocity", "position", "velocity", "acceleration" or
    /// "acceleration between samples".
    pub what: &'static str,
    /// The value before the limit was applied.
    pub value: f64,
    /// The limit it was brought to (the bound the value was beyond).
    pub limit: f64,
}

/// What [`MotionLimits::enforce`] (and [`MotionLimits::clamp_goal`], for a planner that records
/// it) changed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LimitReport {
    /// The trajectory now takes this many times as long (1 = unchanged).
    pub time_scale: f64,
    /// The velocity or acceleration peak that set `time_scale`; `None` if not slowed down.
    pub slowed_by: Option<LimitHit>,
    /// Position values that were clamped into their range.
    pub clamped_positions: usize,
    /// The first clamped position of each joint that had one, by joint.
    pub position_clamps: Vec<LimitHit>,
    /// Goal positions and velocities clamped before the rollout (empty from `enforce` itself).
    pub clamped_goals: Vec<LimitHit>,
    /// The limit that slowing down and clamping still broke, so that the motion was followed
    /// joint by joint under the limits instead; `None` if it was not.
    pub reshaped_for: Option<LimitHit>,
}

impl LimitReport {
    /// Whether anything was changed.
    pub fn changed(&self) -> bool {
        self.time_scale > 1.0
            || self.clamped_positions > 0
            || !self.clamped_goals.is_empty()
            || self.reshaped_for.is_some()
    }
}

/// Relative slack so a trajectory exactly at a limit is not slowed by rounding.
const SLACK: f64 = 1e-9;

/// For every sample interval k, in time order: k and `(v[k+1] - v[k]) / (t[k+1] - t[k])` of
/// each joint, in joint order.
fn stepwise_accelerations(
    trajectory: &Trajectory,
) -> impl Iterator<Item = (usize, impl Iterator<Item = f64> + '_)> + '_ {
    let intervals = trajectory.points().zip(trajectory.points().skip(1));
    intervals.enumerate().map(|(k, (a, b))| {
        let dt = b.time - a.time;
        let joints = a.velocities.iter().zip(b.velocities);
        (k, joints.map(move |(va, vb)| (vb - va) / dt))
    })
}

impl MotionLimits {
    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.lower.len()
    }

    /// Checks the limits themselves: equal lengths, finite, lower <= upper, positive rates.
    pub fn validate(&self) -> Result<(), DmpError> {
        let n = self.lower.len();
        check::finite_vector("limits.upper", &self.upper, n)?;
        check::finite_vector("limits.lower", &self.lower, n)?;
        check::finite_vector("limits.velocity", &self.velocity, n)?;
        check::finite_vector("limits.acceleration", &self.acceleration, n)?;
        for (lo, hi) in self.lower.iter().zip(&self.upper) {
            if lo > hi {
                return Err(DmpError::InvalidParameter {
                    name: "limits.lower",
                    value: *lo,
                    requirement: "at most limits.upper",
                });
            }
        }
        for &v in self.velocity.iter().chain(&self.acceleration) {
            check::positive("limits.velocity/acceleration", v)?;
        }
        Ok(())
    }

    /// Clamps a target (e.g. a DMP goal) into the position range and a goal velocity into the
    /// velocity range; returns what it changed, in joint order, positions first.
    pub fn clamp_goal(&self, goal: &mut [f64], goal_velocity: &mut [f64]) -> Vec<LimitHit> {
        let mut hits = Vec::new();
        let mut clamp = |joint: usize, what, value: &mut f64, lo: f64, hi: f64| {
            let inside = value.clamp(lo, hi);
            if inside != *value {
                hits.push(LimitHit {
                    joint,
                    what,
                    value: *value,
                    limit: inside,
                });
                *value = inside;
            }
        };
        for (j, g) in goal.iter_mut().enumerate() {
            clamp(j, "goal position", g, self.lower[j], self.upper[j]);
        }
        for (j, v) in goal_velocity.iter_mut().enumerate() {
            clamp(j, "goal velocity", v, -self.velocity[j], self.velocity[j]);
        }
        hits
    }

    /// Fails unless `trajectory` has as many joints as these limits.
    fn check_joint_count(&self, trajectory: &Trajectory) -> Result<(), DmpError> {
        let n = self.n_joints();
        check::count("trajectory joints", trajectory.n_joints(), n, n)
    }

    /// The first limit `trajectory` breaks, as an error naming it.
    pub fn check(&self, trajectory: &Trajectory) -> Result<(), DmpError> {
        self.check_joint_count(trajectory)?;
        for (k, point) in trajectory.points().enumerate() {
            for j in 0..self.n_joints() {
                let p = point.positions[j];
                // Written so that NaN fails every test.
                let within = |value: f64, limit: f64| value.abs() <= limit * (1.0 + SLACK);
                let bad = if !(p >= self.lower[j] && p <= self.upper[j]) {
                    Some((
                        "position",
                        p,
                        if p < self.lower[j] {
                            self.lower[j]
                        } else {
                            self.upper[j]
                        },
                    ))
                } else if !within(point.velocities[j], self.velocity[j]) {
                    Some(("velocity", point.velocities[j], self.velocity[j]))
                } else if !within(point.accelerations[j], self.acceleration[j]) {
                    Some(("acceleration", point.accelerations[j], self.acceleration[j]))
                } else {
                    None
                };
                if let Some((what, value, limit)) = bad {
                    return Err(DmpError::LimitExceeded {
                        what,
                        joint: j,
                        sample: k,
                        value,
                        limit,
                    });
                }
            }
        }
        // What the arm sees between samples: the velocity change over the interval, which may
        // exceed the accelerations at the samples (e.g. where a position was clamped).
        for (k, accelerations) in stepwise_accelerations(trajectory) {
            for (j, a) in accelerations.enumerate() {
                if a.is_nan() || a.abs() > self.acceleration[j] * (1.0 + SLACK) {
                    return Err(DmpError::LimitExceeded {
                        what: "acceleration between samples",
                        joint: j,
                        sample: k,
                        value: a,
                        limit: self.acceleration[j],
                    });
                }
            }
        }
        Ok(())
    }

    /// Brings `trajectory` within the limits (or rejects it, per `mode`). In clamp mode the
    /// result keeps every limit [`check`](Self::check) tests also with its times rounded to
    /// whole nanoseconds (`msg::as_sent`), unless a time does not fit a message at all.
    pub fn enforce(
        &self,
        trajectory: &Trajectory,
        mode: LimitMode,
    ) -> Result<(Trajectory, LimitReport), DmpError> {
        if mode == LimitMode::Reject {
            self.check(trajectory)?;
            return Ok((
                trajectory.clone(),
                LimitReport {
                    time_scale: 1.0,
                    ..LimitReport::default()
                },
            ));
        }
        self.check_joint_count(trajectory)?;
        // Slowing down by s divides velocities by s and accelerations (also those between
        // samples) by s^2: `slowdown` turns |value| / limit into the s that value needs.
        let mut scale: f64 = 1.0;
        let mut slowed_by = None;
        let mut demand = |what, joint, value: f64, limit: f64, slowdown: fn(f64) -> f64| {
            // Within its limit a value needs no slow-down (|value| / limit <= 1 <= scale, after
            // rounding too), so most values skip the division.
            if value.abs() <= limit {
                return;
            }
            let needed = slowdown(value.abs() / limit);
            if needed > scale {
                scale = needed;
                slowed_by = Some(LimitHit {
                    joint,
                    what,
                    value,
                    limit,
                });
            }
        };
        for point in trajectory.points() {
            for j in 0..self.n_joints() {
                let (v, a) = (point.velocities[j], point.accelerations[j]);
                demand("velocity", j, v, self.velocity[j], |ratio| ratio);
                demand("acceleration", j, a, self.acceleration[j], f64::sqrt);
            }
        }
        for (_, accelerations) in stepwise_accelerations(trajectory) {
            for (j, a) in accelerations.enumerate() {
                let what = "acceleration between samples";
                demand(what, j, a, self.acceleration[j], f64::sqrt);
            }
        }
        let mut clamped_positions = 0;
        let mut position_clamps: Vec<LimitHit> = Vec::new();
        let limited = trajectory.slowed_down(scale, |j, p| {
            let inside = p.clamp(self.lower[j], self.upper[j]);
            if inside == p {
                return None;
            }
            clamped_positions += 1;
            if !position_clamps.iter().any(|hit| hit.joint == j) {
                position_clamps.push(LimitHit {
                    joint: j,
                    what: "position",
                    value: p,
                    limit: inside,
                });
            }
            Some(inside)
        })?;
        let report = LimitReport {
            time_scale: scale,
            slowed_by,
            clamped_positions,
            position_clamps,
            clamped_goals: Vec::new(),
            reshaped_for: None,
        };
        // Kept unless it breaks a limit, as planned or as sent; only then followed instead.
        let Some(broken) = self.broken_as_sent(&limited)? else {
            return Ok((limited, report));
        };
        let reference = trajectory.slowed_down(scale, |_, _| None)?;
        let report = LimitReport {
            reshaped_for: Some(broken),
            ..report
        };
        Ok((self.track(&reference)?, report))
    }

    /// The first limit `trajectory` breaks, as planned or with its times rounded as a message
    /// carries them. Times that do not fit a message are left to the sender to refuse.
    fn broken_as_sent(&self, trajectory: &Trajectory) -> Result<Option<LimitHit>, DmpError> {
        let first_hit = |t: &Trajectory| match self.check(t) {
            Ok(()) => Ok(None),
            Err(DmpError::LimitExceeded {
                what,
                joint,
                value,
                limit,
                ..
            }) => Ok(Some(LimitHit {
                joint,
                what,
                value,
                limit,
            })),
            Err(e) => Err(e),
        };
        match first_hit(trajectory)? {
            Some(hit) => Ok(Some(hit)),
            None => round_trip_times(trajectory.clone()).map_or(Ok(None), |sent| first_hit(&sent)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> MotionLimits {
        MotionLimits {
            lower: vec![-1.0, -2.0],
            upper: vec![1.0, 2.0],
            velocity: vec![1.0, 1.0],
            acceleration: vec![4.0, 4.0],
        }
    }

    /// Two joints moving at 2 and 0.5 rad/s; joint 0 ends beyond its upper limit.
    fn fast() -> Trajectory {
        let times: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
        let positions: Vec<f64> = times
            .iter()
            .flat_map(|t| [2.0 * t - 0.5, 0.5 * t])
            .collect();
        let velocities: Vec<f64> = times.iter().flat_map(|_| [2.0, 0.5]).collect();
        let accelerations = vec![0.0; positions.len()];
        Trajectory::new(2, times, &positions, &velocities, &accelerations).unwrap()
    }

    #[test]
    fn reject_names_the_first_violation() {
        let err = limits().enforce(&fast(), LimitMode::Reject).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("velocity") && text.contains("joint 0"),
            "{text}"
        );
    }

    #[test]
    fn clamp_slows_down_and_clamps_into_the_limits() {
        let (limited, report) = limits().enforce(&fast(), LimitMode::Clamp).unwrap();
        assert!((report.time_scale - 2.0).abs() < 1e-12, "{report:?}");
        let slowed_by = report.slowed_by.unwrap();
        assert_eq!((slowed_by.joint, slowed_by.what), (0, "velocity"));
        assert_eq!(report.position_clamps.len(), 1);
        let clamp = report.position_clamps[0];
        assert_eq!((clamp.joint, clamp.limit), (0, 1.0));
        assert!(
            (clamp.value - 1.1).abs() < 1e-12,
            "first clamped sample at 0.8 s"
        );
        assert_eq!(
            report.clamped_positions, 3,
            "1.1, 1.3 and 1.5 rad exceed 1.0"
        );
        // Clamped, the velocity of joint 0 would drop to 0 from one sample to the next, an
        // acceleration the arm must not get: the motion is followed within the limits instead.
        let reshaped_for = report.reshaped_for.unwrap();
        assert_eq!(
            (reshaped_for.joint, reshaped_for.what),
            (0, "acceleration between samples")
        );
        let sent = round_trip_times(limited.clone()).unwrap();
        limits().check(&limited).unwrap();
        limits().check(&sent).unwrap();
        assert_eq!(limited.final_velocity(), [0.0, 0.0]);
        // Joint 0 braked to rest at its upper limit; joint 1 arrived where the reference ends.
        let end = limited.final_position();
        assert!(end[0] <= 1.0 && end[0] > 0.99, "{end:?}");
        assert!((end[1] - 0.5).abs() < 1e-5, "{end:?}");
    }

    #[test]
    fn a_trajectory_within_the_limits_is_kept_as_it_is() {
        let slow = fast()
            .slowed_down(4.0, |_, p| (p > 0.9).then_some(0.9))
            .unwrap();
        let (kept, report) = limits().enforce(&slow, LimitMode::Clamp).unwrap();
        assert_eq!(kept, slow);
        assert!(!report.changed(), "{report:?}");
    }

    #[test]
    fn goals_are_clamped() {
        let (mut g, mut v) = (vec![5.0, -5.0], vec![3.0, -0.2]);
        let hits = limits().clamp_goal(&mut g, &mut v);
        assert_eq!((g, v), (vec![1.0, -2.0], vec![1.0, -0.2]));
        let named: Vec<_> = hits.iter().map(|h| (h.joint, h.what, h.limit)).collect();
        assert_eq!(
            named,
            [
                (0, "goal position", 1.0),
                (1, "goal position", -2.0),
                (0, "goal velocity", 1.0)
            ]
        );
    }
}
