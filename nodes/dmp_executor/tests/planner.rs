//! The planner is the strike planner `HockeyTask::strike_trajectory` used before it moved here:
//! the old code, written out below as it was, gives bit-identical trajectories.
#![cfg(feature = "assets")]

use dmp_executor::msg::as_sent;
use dmp_executor::{
    DemonstrationSamples, Dmp, DmpConfig, LimitMode, MotionLimits, PlannerSettings, StrikePlanner,
    Trajectory,
};
use proptest::prelude::*;
use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::{JOINT_COUNT, RobotModel};

/// `HockeyTask::new` + `strike_trajectory` before the planner existed (src/hockey.rs).
struct OldTask {
    dmp: Dmp,
    limits: MotionLimits,
}

impl OldTask {
    fn embedded() -> Self {
        let robot =
            RobotModel::from_urdf_str(robot_model::assets::URDF, DEFAULT_STICK_LINK).unwrap();
        let demonstration =
            robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION).unwrap();
        let limits = MotionLimits {
            lower: robot.joint_limits().iter().map(|l| l.lower).collect(),
            upper: robot.joint_limits().iter().map(|l| l.upper).collect(),
            velocity: robot
                .joint_limits()
                .iter()
                .map(|l| l.velocity * 0.97)
                .collect(),
            acceleration: vec![60.0; JOINT_COUNT],
        };
        let demo = demonstration.trajectory();
        let samples = DemonstrationSamples::new(
            demo.times().to_vec(),
            demo.positions().iter().flatten().copied().collect(),
        );
        let config = DmpConfig::new(JOINT_COUNT, demo.duration(), 240.0);
        let dmp = Dmp::imitate(config, &samples).unwrap().dmp;
        Self { dmp, limits }
    }

    fn strike(&self, rest: &[f64], omega: &[f64]) -> (Trajectory, f64) {
        let (mut goal, mut goal_velocity) =
            (omega[..JOINT_COUNT].to_vec(), omega[JOINT_COUNT..].to_vec());
        self.limits.clamp_goal(&mut goal, &mut goal_velocity);
        let mut rollout = self
            .dmp
            .rollout(rest, &[0.0; JOINT_COUNT], &goal, &goal_velocity)
            .unwrap();
        rollout.append_stop(&[20.0; JOINT_COUNT]).unwrap();
        let (limited, report) = self.limits.enforce(&rollout, LimitMode::Clamp).unwrap();
        (limited, report.time_scale)
    }
}

fn bits(t: &Trajectory) -> Vec<u64> {
    t.points()
        .flat_map(|p| {
            std::iter::once(p.time)
                .chain(p.positions.iter().copied())
                .chain(p.velocities.iter().copied())
                .chain(p.accelerations.iter().copied())
        })
        .map(f64::to_bits)
        .collect()
}

fn demonstration() -> robot_model::Demonstration {
    robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION).unwrap()
}

#[test]
fn the_demonstration_strike_is_bit_identical() {
    let old = OldTask::embedded();
    let (planner, names) = StrikePlanner::embedded(&PlannerSettings::default()).unwrap();
    assert_eq!(names.len(), JOINT_COUNT);
    assert_eq!(planner.limits(), &old.limits);
    let demo = demonstration();
    let rest = demo.start_positions();
    let (expected, scale) = old.strike(&rest, &demo.omega());
    let (planned, report) = planner
        .plan(&rest, &demo.omega(), LimitMode::Clamp)
        .unwrap();
    assert_eq!(bits(&planned), bits(&expected));
    assert_eq!(report.time_scale.to_bits(), scale.to_bits());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random goals (+-1.5 rad around the demonstration's, +-3 rad/s) and starts (+-0.3 rad
    /// around the rest pose): the same bits as the old code. Where slowing down and clamping
    /// leaves a limit broken (a clamped position, or the rounding to nanoseconds), `enforce`
    /// follows the motion within the limits instead, on both sides alike; the result is within
    /// the limits as sent.
    #[test]
    fn random_strikes_are_bit_identical(
        offsets in proptest::collection::vec(-1.5..1.5f64, 2 * JOINT_COUNT),
        start in proptest::collection::vec(-0.3..0.3f64, JOINT_COUNT),
    ) {
        let old = OldTask::embedded();
        let (planner, _) = StrikePlanner::embedded(&PlannerSettings::default()).unwrap();
        let demo = demonstration();
        let omega: Vec<f64> = demo.omega().iter().zip(&offsets).map(|(o, d)| o + 2.0 * d).collect();
        let rest: Vec<f64> = demo.start_positions().iter().zip(&start).map(|(r, d)| r + d).collect();
        let (expected, scale) = old.strike(&rest, &omega);
        let (planned, report) = planner.plan(&rest, &omega, LimitMode::Clamp).unwrap();
        prop_assert_eq!(bits(&planned), bits(&expected));
        prop_assert_eq!(report.time_scale.to_bits(), scale.to_bits());
        as_sent(planned, planner.limits()).unwrap();
    }
}
