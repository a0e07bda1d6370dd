//! Clamp mode's last resort: a trajectory that slowing down and clamping positions does not bring
//! within the limits (a joint stopped dead where its position was clamped, or a velocity change
//! that the rounding of the times to nanoseconds makes too steep) is followed joint by joint
//! under the limits instead, each joint braking in time for its position limits.

use crate::{DmpError, MAX_SAMPLES, MotionLimits, Trajectory, TrajectoryPoint, check};

/// A message carries times in whole nanoseconds: every velocity change is planned for an interval
/// this much (s) shorter than it is, so that rounding both of its ends cannot make it steeper.
const ROUNDING_MARGIN_S: f64 = 2e-9;
/// Time constant (s) with which a joint that fell behind the reference (held back by a limit)
/// catches up with it; at least one interval, below which the catching up would oscillate.
const CATCH_UP_S: f64 = 0.05;
/// A joint has arrived at the reference's end when it is this close (rad) and braking to rest
/// moves it at most this much further.
const ARRIVED_RAD: f64 = 1e-6;

/// The largest speed `v >= 0` with `v^2 / (2 a) + v lead <= room`: braking at `a` from `lead`
/// seconds on, a joint that fast still stops within `room` (rad).
fn stoppable_speed(room: f64, lead: f64, a: f64) -> f64 {
    let room = room.max(0.0);
    // a (sqrt(lead^2 + 2 room / a) - lead), written without cancellation.
    2.0 * room / (lead + (lead * lead + 2.0 * room / a).sqrt())
}

/// One joint's limits on the tracking grid of interval `h`.
struct Joint {
    lower: f64,
    upper: f64,
    velocity: f64,
    /// The deceleration it brakes with, reduced by the rounding margin (rad/s^2).
    acceleration: f64,
    h: f64,
}

impl Joint {
    /// The velocity at the end of the next interval from `(p, v)`, as close to `wanted` as the
    /// limits allow. Invariant: from the result the joint can still stop within its range by
    /// braking at `acceleration`, so some result always fits all limits.
    fn next_velocity(&self, p: f64, v: f64, wanted: f64) -> f64 {
        // The position after the interval is p + h (v + next) / 2.
        let half = p + self.h * v / 2.0;
        let up = stoppable_speed(self.upper - half, self.h, self.acceleration);
        let down = stoppable_speed(half - self.lower, self.h, self.acceleration);
        let step = self.acceleration * self.h;
        // Velocity and acceleration last: the limits the final check tests with rounding slack
        // only (positions are clamped exactly).
        let safe = wanted.min(up).max(-down);
        safe.max(v - step)
            .min(v + step)
            .max(-self.velocity)
            .min(self.velocity)
    }
}

/// The tracked joints' state and the samples so far (one row per sample, as [`Trajectory`]).
struct Tracker {
    joints: Vec<Joint>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    samples: Vec<f64>,
}

impl Tracker {
    fn push_sample(&mut self) {
        self.samples.extend_from_slice(&self.positions);
        self.samples.extend_from_slice(&self.velocities);
        // Set by the next interval; the last sample keeps 0.
        self.samples
            .extend(std::iter::repeat_n(0.0, self.joints.len()));
    }

    /// One interval at constant acceleration per joint towards `wanted(joint, p, v)`; the
    /// acceleration is recorded at the interval's first sample.
    fn advance(&mut self, wanted: impl Fn(usize, f64, f64) -> f64) {
        let accelerations = self.samples.len() - self.joints.len();
        for (j, joint) in self.joints.iter().enumerate() {
            let (p, v) = (self.positions[j], self.velocities[j]);
            let next = joint.next_velocity(p, v, wanted(j, p, v));
            self.samples[accelerations + j] = (next - v) / joint.h;
            let moved = p + joint.h * (v + next) / 2.0;
            self.positions[j] = moved.clamp(joint.lower, joint.upper);
            self.velocities[j] = next;
        }
        self.push_sample();
    }
}

impl MotionLimits {
    /// `reference` followed by every joint within these limits, positions included, on a
    /// uniform grid of the reference's longest sample interval (constant acceleration over each
    /// interval), then brought to rest at the reference's end. Where the reference's position is
    /// out of range the joint aims at the range's end; a joint held back catches up. Velocity
    /// changes keep the acceleration limits also with the times rounded to whole nanoseconds.
    pub(crate) fn track(&self, reference: &Trajectory) -> Result<Trajectory, DmpError> {
        let h = check::within(
            "tracking interval",
            reference.max_interval(),
            (2.0 * ROUNDING_MARGIN_S)..=f64::MAX,
            "longer than the rounding margin",
        )?;
        let grid = reference.resample(1.0 / h)?;
        let n = self.n_joints();
        let joints: Vec<Joint> = (0..n)
            .map(|j| Joint {
                lower: self.lower[j],
                upper: self.upper[j],
                velocity: self.velocity[j],
                acceleration: self.acceleration[j] * (1.0 - ROUNDING_MARGIN_S / h),
                h,
            })
            .collect();
        let points: Vec<TrajectoryPoint> = grid.points().collect();
        // Where a joint aims: the reference's position clamped into range, still where clamped.
        let target = |k: usize, j: usize| {
            let p = points[k].positions[j];
            let inside = p.clamp(self.lower[j], self.upper[j]);
            (
                inside,
                if inside == p {
                    points[k].velocities[j]
                } else {
                    0.0
                },
            )
        };
        let catch_up = CATCH_UP_S.max(h);
        // The velocity that moves at `tv` and closes the distance to `tp` in `catch_up`.
        let aim =
            |tp: f64, tv: f64, p: f64, v: f64| tv + (tp - (p + h * (v + tv) / 2.0)) / catch_up;
        let follow = |k: usize| {
            move |j: usize, p: f64, v: f64| {
                let (tp, tv) = target(k, j);
                aim(tp, tv, p, v)
            }
        };
        // The start as the reference's, at a speed from which every joint can still stop.
        let (positions, velocities) = joints
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let (p, v) = target(0, j);
                let up = stoppable_speed(joint.upper - p, h / 2.0, joint.acceleration);
                let down = stoppable_speed(p - joint.lower, h / 2.0, joint.acceleration);
                (
                    p,
                    v.min(up).max(-down).clamp(-joint.velocity, joint.velocity),
                )
            })
            .unzip();
        let mut tracker = Tracker {
            joints,
            positions,
            velocities,
            samples: Vec::new(),
        };
        tracker.push_sample();
        let last = grid.n_samples() - 1;
        for k in 1..=last {
            tracker.advance(follow(k));
        }
        // Come to the reference's end and stay (for at most as long as the reference took).
        let end: Vec<f64> = (0..n).map(|j| target(last, j).0).collect();
        for _ in 0..last {
            let arrived = (0..n).all(|j| {
                let off = (end[j] - tracker.positions[j]).abs();
                off <= ARRIVED_RAD && tracker.velocities[j].abs() * h <= ARRIVED_RAD
            });
            if arrived {
                break;
            }
            tracker.advance(|j, p, v| aim(end[j], 0.0, p, v));
        }
        // Each interval takes a full braking step off every speed until it is exactly 0.
        while tracker.velocities.iter().any(|&v| v != 0.0) {
            tracker.advance(|_, _, _| 0.0);
        }
        let rows = tracker.samples.len() / (3 * n);
        check::sample_count("tracked trajectory", rows as f64, MAX_SAMPLES)?;
        let t0 = reference.times()[0];
        let times = (0..rows).map(|k| t0 + k as f64 * h).collect();
        Ok(Trajectory::from_parts(n, times, tracker.samples))
    }
}
