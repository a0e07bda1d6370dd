//! Sampled joint trajectories: accessors, resampling and the stop (follow-through) segment.

use crate::{DmpError, MAX_JOINTS, MAX_SAMPLES, check};

/// Fraction of a sample interval within which a resampled time is taken as equal to the
/// trajectory's last time.
const TIME_TOLERANCE: f64 = 1e-6;

/// Times, positions, velocities and accelerations of all joints.
///
/// Samples are stored one after the other, each as the positions of all joints, then their
/// velocities, then their accelerations: the content of a ROS `trajectory_msgs/JointTrajectory`
/// point, which [`Trajectory::points`] yields as [`TrajectoryPoint`]s. A trajectory always has at
/// least two samples with strictly increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    n_joints: usize,
    times: Vec<f64>,
    /// `3 * n_joints` values per sample: positions, velocities, accelerations.
    samples: Vec<f64>,
}

/// One sample of a [`Trajectory`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryPoint<'a> {
    /// Time in seconds (from the start of a rollout).
    pub time: f64,
    /// Joint positions (rad), one per joint.
    pub positions: &'a [f64],
    /// Joint velocities (rad/s).
    pub velocities: &'a [f64],
    /// Joint accelerations (rad/s^2).
    pub accelerations: &'a [f64],
}

impl Trajectory {
    /// A trajectory of `1..=MAX_JOINTS` joints from at least two finite, strictly increasing
    /// `times` and row-major arrays
    /// (`positions[k * n_joints + j]` is joint `j` at `times[k]`) of `times.len() * n_joints`
    /// finite values each.
    pub fn new(
        n_joints: usize,
        times: Vec<f64>,
        positions: &[f64],
        velocities: &[f64],
        accelerations: &[f64],
    ) -> Result<Self, DmpError> {
        check::count("n_joints", n_joints, 1, MAX_JOINTS)?;
        check::sample_times("trajectory times", &times, 2)?;
        let len = times.len().saturating_mul(n_joints);
        check::finite_vector("trajectory positions", positions, len)?;
        check::finite_vector("trajectory velocities", velocities, len)?;
        check::finite_vector("trajectory accelerations", accelerations, len)?;
        let (p, v, a) = (
            positions.chunks_exact(n_joints),
            velocities.chunks_exact(n_joints),
            accelerations.chunks_exact(n_joints),
        );
        let samples = p
            .zip(v)
            .zip(a)
            .flat_map(|((p, v), a)| [p, v, a])
            .flatten()
            .copied()
            .collect();
        Ok(Self::from_parts(n_joints, times, samples))
    }

    /// Assembles a trajectory whose invariants the caller guarantees.
    pub(crate) fn from_parts(n_joints: usize, times: Vec<f64>, samples: Vec<f64>) -> Self {
        debug_assert!(times.len() >= 2 && samples.len() == times.len() * 3 * n_joints);
        Self {
            n_joints,
            times,
            samples,
        }
    }

    /// The same samples at other `times` (e.g. rounded to whole nanoseconds, as a message
    /// carries them): one finite time per sample, strictly increasing.
    pub fn with_times(mut self, times: Vec<f64>) -> Result<Self, DmpError> {
        check::finite_vector("trajectory times", &times, self.times.len())?;
        check::sample_times("trajectory times", &times, 2)?;
        self.times = times;
        Ok(self)
    }

    /// The trajectory taking `scale` (>= 1) times as long: times multiplied by `scale`,
    /// velocities divided by it, accelerations by its square; where `clamp(joint, position)`
    /// returns a (finite) position, the joint is held there at rest instead. `clamp` sees the
    /// samples in time order, the joints of each in order.
    pub(crate) fn slowed_down(
        &self,
        scale: f64,
        mut clamp: impl FnMut(usize, f64) -> Option<f64>,
    ) -> Result<Self, DmpError> {
        let times: Vec<f64> = self.times.iter().map(|t| t * scale).collect();
        // A huge scale can make times infinite or equal; the values stay finite (a finite value
        // divided by at least 1, or 0 for an infinite scale).
        check::sample_times("trajectory times", &times, 2)?;
        let n = self.n_joints;
        let mut samples = Vec::with_capacity(self.samples.len());
        for point in self.points() {
            let row = samples.len();
            samples.extend_from_slice(point.positions);
            samples.extend(point.velocities.iter().map(|v| v / scale));
            samples.extend(point.accelerations.iter().map(|a| a / (scale * scale)));
            for (j, &p) in point.positions.iter().enumerate() {
                if let Some(inside) = clamp(j, p) {
                    samples[row + j] = inside;
                    samples[row + n + j] = 0.0;
                    samples[row + 2 * n + j] = 0.0;
                }
            }
        }
        Ok(Self::from_parts(n, times, samples))
    }

    /// The longest time between two consecutive samples (s).
    pub(crate) fn max_interval(&self) -> f64 {
        self.times
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(0.0, f64::max)
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// Number of samples (at least 2).
    pub fn n_samples(&self) -> usize {
        self.times.len()
    }

    /// Sample times in seconds.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Sample `k`, or `None` past the end.
    pub fn point(&self, k: usize) -> Option<TrajectoryPoint<'_>> {
        (k < self.n_samples()).then(|| self.sample(k))
    }

    /// All samples in time order.
    pub fn points(&self) -> impl ExactSizeIterator<Item = TrajectoryPoint<'_>> + '_ {
        (0..self.n_samples()).map(|k| self.sample(k))
    }

    /// Sample `k < n_samples()`.
    fn sample(&self, k: usize) -> TrajectoryPoint<'_> {
        let n = self.n_joints;
        let row = &self.samples[3 * n * k..3 * n * (k + 1)];
        TrajectoryPoint {
            time: self.times[k],
            positions: &row[..n],
            velocities: &row[n..2 * n],
            accelerations: &row[2 * n..],
        }
    }

    fn last(&self) -> TrajectoryPoint<'_> {
        self.sample(self.n_samples() - 1)
    }

    /// Time from the first to the last sample, in seconds.
    pub fn duration(&self) -> f64 {
        self.last().time - self.times[0]
    }

    /// Positions at the last sample.
    pub fn final_position(&self) -> &[f64] {
        self.last().positions
    }

    /// Velocities at the last sample.
    pub fn final_velocity(&self) -> &[f64] {
        self.last().velocities
    }

    /// Largest `|velocity|` of each joint over all samples.
    pub fn max_abs_velocity(&self) -> Vec<f64> {
        self.max_abs(|p| p.velocities)
    }

    /// Largest `|acceleration|` of each joint over all samples.
    pub fn max_abs_acceleration(&self) -> Vec<f64> {
        self.max_abs(|p| p.accelerations)
    }

    fn max_abs(&self, field: impl for<'a> Fn(TrajectoryPoint<'a>) -> &'a [f64]) -> Vec<f64> {
        self.points()
            .fold(vec![0.0; self.n_joints], |mut max, point| {
                max.iter_mut()
                    .zip(field(point))
                    .for_each(|(m, v)| *m = m.max(v.abs()));
                max
            })
    }

    /// The trajectory sampled at `rate_hz` from its first time on, always keeping its last
    /// sample (so the final interval may be shorter). Positions and velocities follow the cubic
    /// Hermite interpolant of the positions and velocities, accelerations are interpolated
    /// linearly; samples at the times of original ones are copied exactly.
    pub fn resample(&self, rate_hz: f64) -> Result<Self, DmpError> {
        let rate = check::positive("rate_hz", rate_hz)?;
        let whole_intervals = (self.duration() * rate + TIME_TOLERANCE).floor();
        let intervals =
            check::sample_count("resampled trajectory", whole_intervals + 2.0, MAX_SAMPLES)? - 2;
        let (t0, t_end) = (self.times[0], self.last().time);
        let mut times: Vec<f64> = (0..=intervals).map(|k| t0 + k as f64 / rate).collect();
        if times.len() > 1 && t_end - times[intervals] < TIME_TOLERANCE / rate {
            times.pop();
        }
        times.push(t_end);

        let mut samples = Vec::with_capacity(times.len() * 3 * self.n_joints);
        let mut i = 0;
        for &t in &times {
            while i + 2 < self.n_samples() && self.times[i + 1] <= t {
                i += 1;
            }
            let (a, b) = (self.sample(i), self.sample(i + 1));
            let h = b.time - a.time;
            let s = ((t - a.time) / h).clamp(0.0, 1.0);
            let (s2, s3) = (s * s, s * s * s);
            // Cubic Hermite weights of the end values (w) and end slopes (m), and their
            // derivatives with respect to s.
            let (w0, w1) = (2.0 * s3 - 3.0 * s2 + 1.0, 3.0 * s2 - 2.0 * s3);
            let (m0, m1) = (s3 - 2.0 * s2 + s, s3 - s2);
            let (dw, dm0, dm1) = (6.0 * (s - s2), 3.0 * s2 - 4.0 * s + 1.0, 3.0 * s2 - 2.0 * s);
            let ends = || {
                a.positions
                    .iter()
                    .zip(b.positions)
                    .zip(a.velocities.iter().zip(b.velocities))
            };
            samples.extend(
                ends().map(|((p0, p1), (v0, v1))| w0 * p0 + w1 * p1 + h * (m0 * v0 + m1 * v1)),
            );
            samples.extend(
                ends().map(|((p0, p1), (v0, v1))| dw * (p1 - p0) / h + dm0 * v0 + dm1 * v1),
            );
            samples.extend(
                a.accelerations
                    .iter()
                    .zip(b.accelerations)
                    .map(|(a0, a1)| (1.0 - s) * a0 + s * a1),
            );
        }
        Ok(Self::from_parts(self.n_joints, times, samples))
    }

    /// Appends a follow-through segment that brings every joint to rest, for a trajectory that
    /// ends moving (e.g. a strike with a non-zero goal velocity).
    ///
    /// All joints decelerate at constant rates and stop together, so the segment continues along
    /// the final joint-space direction: joint `j` decelerates at `|v_j| / t_stop` with
    /// `t_stop = max_j |v_j| / max_deceleration[j]` rounded up to whole sample intervals (the
    /// largest interval of the trajectory), so no joint exceeds its `max_deceleration` (rad/s^2,
    /// finite and > 0, one per joint). The last appended sample has exactly zero velocity and
    /// acceleration. The acceleration jumps at the junction (infinite jerk). Nothing is appended
    /// if the trajectory already ends at rest; on error the trajectory is unchanged.
    pub fn append_stop(&mut self, max_deceleration: &[f64]) -> Result<(), DmpError> {
        let n = self.n_joints;
        check::finite_vector("max_deceleration", max_deceleration, n)?;
        for &a in max_deceleration {
            check::positive("max_deceleration", a)?;
        }
        let end = self.last();
        let (t_end, p_end, v_end) = (end.time, end.positions.to_vec(), end.velocities.to_vec());
        let stop_time = v_end
            .iter()
            .zip(max_deceleration)
            .map(|(v, a)| v.abs() / a)
            .fold(0.0, f64::max);
        if stop_time == 0.0 {
            return Ok(());
        }
        let dt = self.max_interval();
        let intervals = check::sample_count("stop segment", (stop_time / dt).ceil(), MAX_SAMPLES)?;
        let stop_time = intervals as f64 * dt;
        self.times.reserve(intervals);
        self.samples.reserve(intervals * 3 * n);
        for k in 1..=intervals {
            let elapsed = k as f64 * dt;
            let remaining = 1.0 - elapsed / stop_time;
            self.times.push(t_end + elapsed);
            // v(s) = v (1 - s / t_stop), p(s) = p + v s - v s^2 / (2 t_stop).
            let ends = || p_end.iter().zip(&v_end);
            self.samples
                .extend(ends().map(|(p, v)| p + v * elapsed * (1.0 + remaining) / 2.0));
            self.samples.extend(v_end.iter().map(|v| v * remaining));
            self.samples.extend(
                v_end
                    .iter()
                    .map(|v| if k < intervals { -v / stop_time } else { 0.0 }),
            );
        }
        Ok(())
    }
}
