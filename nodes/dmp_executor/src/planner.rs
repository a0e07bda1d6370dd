//! The strike planner: the learner's omega (goal positions, then goal velocities) turned into
//! the joint trajectory an arm may run. Written once, so that the in-process run (`hockey`) and
//! the `dmp_executor` node plan bit-identical strikes from the same start and omega.

use serde::{Deserialize, Serialize};

use robot_model::kinematics::JointLimits;

use crate::{
    DemonstrationSamples, Dmp, DmpConfig, DmpError, LimitMode, LimitReport, MotionLimits,
    Trajectory, check,
};

/// Deceleration of the follow-through that brings a strike to rest (rad/s^2 per joint).
pub const STOP_DECELERATION: f64 = 20.0;
/// Acceleration bound of the executor (rad/s^2 per joint).
pub const MAX_ACCELERATION: f64 = 60.0;
/// The executor keeps joint speeds below this fraction of the URDF limits, so that finite
/// differences between samples stay inside them too.
pub const VELOCITY_MARGIN: f64 = 0.97;
/// Rate of the executed trajectory (Hz).
pub const TRAJECTORY_RATE_HZ: f64 = 240.0;

/// The numbers a [`StrikePlanner`] adds to the URDF and the demonstration; the defaults are the
/// constants of this module.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerSettings {
    /// Acceleration bound of every joint (rad/s^2).
    pub max_acceleration: f64,
    /// Fraction of the URDF velocity limits the trajectory may use, in (0, 1].
    pub velocity_margin: f64,
    /// Deceleration of the stop segment (rad/s^2 per joint).
    pub stop_deceleration: f64,
    /// Sampling rate of the trajectory (Hz).
    pub rate_hz: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            max_acceleration: MAX_ACCELERATION,
            velocity_margin: VELOCITY_MARGIN,
            stop_deceleration: STOP_DECELERATION,
            rate_hz: TRAJECTORY_RATE_HZ,
        }
    }
}

/// The demonstration's DMP, the joint limits and the stop segment: plans one strike per omega.
#[derive(Clone, Debug)]
pub struct StrikePlanner {
    dmp: Dmp,
    limits: MotionLimits,
    stop_deceleration: Vec<f64>,
}

impl StrikePlanner {
    /// Imitates `demonstration` (one joint per entry of `urdf_limits`, in that order) at
    /// `settings.rate_hz` over the demonstration's own span, and derives the limits: URDF
    /// positions, URDF speeds times `velocity_margin`, `max_acceleration` for every joint.
    pub fn new(
        settings: &PlannerSettings,
        urdf_limits: &[JointLimits],
        demonstration: &DemonstrationSamples,
    ) -> Result<Self, DmpError> {
        check::within(
            "velocity_margin",
            settings.velocity_margin,
            f64::MIN_POSITIVE..=1.0,
            "in (0, 1]",
        )?;
        check::positive("max_acceleration", settings.max_acceleration)?;
        check::positive("stop_deceleration", settings.stop_deceleration)?;
        let n = urdf_limits.len();
        let limits = MotionLimits {
            lower: urdf_limits.iter().map(|l| l.lower).collect(),
            upper: urdf_limits.iter().map(|l| l.upper).collect(),
            velocity: urdf_limits
                .iter()
                .map(|l| l.velocity * settings.velocity_margin)
                .collect(),
            acceleration: vec![settings.max_acceleration; n],
        };
        limits.validate()?;
        let times = &demonstration.times;
        check::sample_times("demonstration times", times, 3)?;
        let span = times[times.len() - 1] - times[0];
        let config = DmpConfig::new(n, span, settings.rate_hz);
        let dmp = Dmp::imitate(config, demonstration)?.dmp;
        Ok(Self {
            dmp,
            limits,
            stop_deceleration: vec![settings.stop_deceleration; n],
        })
    }

    /// Number of joints (omega has twice as many values).
    pub fn n_joints(&self) -> usize {
        self.limits.n_joints()
    }

    /// Duration of the DMP part of every strike (s): the demonstration's span.
    pub fn duration(&self) -> f64 {
        self.dmp.config().duration
    }

    /// The limits every planned trajectory keeps (speeds already reduced by the margin).
    pub fn limits(&self) -> &MotionLimits {
        &self.limits
    }

    /// The strike of `omega` (goal positions, then goal velocities, joint order of the limits)
    /// from `start_positions` at rest: the goal clamped into the limits, the DMP rollout, a stop
    /// segment, then the limits enforced per `mode` (clamp: slowed down and clamped, or followed
    /// within the limits, so that every finite omega gives a strike within them also as sent;
    /// reject: an error naming the first violation). The report lists every clamped goal value
    /// too.
    pub fn plan(
        &self,
        start_positions: &[f64],
        omega: &[f64],
        mode: LimitMode,
    ) -> Result<(Trajectory, LimitReport), DmpError> {
        let n = self.n_joints();
        check::finite_vector("omega", omega, 2 * n)?;
        let (mut goal, mut goal_velocity) = (omega[..n].to_vec(), omega[n..].to_vec());
        let clamped_goals = self.limits.clamp_goal(&mut goal, &mut goal_velocity);
        let mut rollout =
            self.dmp
                .rollout(start_positions, &vec![0.0; n], &goal, &goal_velocity)?;
        rollout.append_stop(&self.stop_deceleration)?;
        let (limited, mut report) = self.limits.enforce(&rollout, mode)?;
        report.clamped_goals = clamped_goals;
        Ok((limited, report))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn planner() -> StrikePlanner {
        let times: Vec<f64> = (0..=100).map(|i| f64::from(i) / 100.0).collect();
        let positions = times.iter().flat_map(|t| [0.5 * t * t, -t]).collect();
        let limit = JointLimits {
            name: "j".into(),
            lower: -2.0,
            upper: 2.0,
            velocity: 2.0,
        };
        StrikePlanner::new(
            &PlannerSettings::default(),
            &[limit.clone(), limit],
            &DemonstrationSamples::new(times, positions),
        )
        .unwrap()
    }

    #[test]
    fn a_strike_stays_within_the_limits_and_ends_at_rest() {
        let planner = planner();
        assert_eq!((planner.n_joints(), planner.duration()), (2, 1.0));
        assert_eq!(planner.limits().velocity, [2.0 * VELOCITY_MARGIN; 2]);
        let (trajectory, report) = planner
            .plan(&[0.0, 0.0], &[1.9, -1.0, 3.0, -1.0], LimitMode::Clamp)
            .unwrap();
        planner.limits().check(&trajectory).unwrap();
        assert_eq!(trajectory.final_velocity(), [0.0, 0.0]);
        assert_eq!(report.clamped_goals.len(), 1, "{report:?}");
        assert_eq!(report.clamped_goals[0].what, "goal velocity");
        assert!(report.changed());
    }

    #[test]
    fn bad_omega_and_settings_are_named() {
        let planner = planner();
        let e = planner.plan(&[0.0; 2], &[0.0; 3], LimitMode::Clamp);
        assert!(e.unwrap_err().to_string().contains("omega has 3 values"));
        let e = planner.plan(&[0.0; 2], &[0.0, f64::NAN, 0.0, 0.0], LimitMode::Clamp);
        assert!(e.unwrap_err().to_string().contains("omega[1]"));
        let settings = PlannerSettings {
            velocity_margin: 1.5,
            ..PlannerSettings::default()
        };
        let limit = JointLimits {
            name: "j".into(),
            lower: 0.0,
            upper: 1.0,
            velocity: 1.0,
        };
        let demo = DemonstrationSamples::new(vec![0.0, 1.0, 2.0], vec![0.0; 3]);
        let e = StrikePlanner::new(&settings, &[limit], &demo).unwrap_err();
        assert!(e.to_string().contains("velocity_margin"), "{e}");
    }
}
