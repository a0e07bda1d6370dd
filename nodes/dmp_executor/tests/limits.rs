//! Every finite omega, however wild, gives in clamp mode a strike within all limits as it is
//! sent (times rounded to whole nanoseconds); in reject mode a strike within them or a refusal.
//! The limits are checked here sample by sample, not with `MotionLimits::check`.
#![cfg(feature = "assets")]

use dmp_executor::msg::as_sent;
use dmp_executor::{LimitMode, MotionLimits, PlannerSettings, StrikePlanner, Trajectory};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use robot_model::JOINT_COUNT;

/// The final check's relative slack for rates (positions have none).
const SLACK: f64 = 1e-9;

/// Fails unless every sample of `sent` keeps `limits`, including the velocity change between
/// samples over the times as sent, and the trajectory ends at rest.
fn assert_within(sent: &Trajectory, limits: &MotionLimits) -> Result<(), TestCaseError> {
    let points: Vec<_> = sent.points().collect();
    for (k, point) in points.iter().enumerate() {
        for j in 0..JOINT_COUNT {
            let (p, v, a) = (
                point.positions[j],
                point.velocities[j],
                point.accelerations[j],
            );
            prop_assert!(
                (limits.lower[j]..=limits.upper[j]).contains(&p),
                "position {p} of joint {j} at sample {k}"
            );
            prop_assert!(
                v.abs() <= limits.velocity[j] * (1.0 + SLACK),
                "velocity {v}"
            );
            let a_max = limits.acceleration[j] * (1.0 + SLACK);
            prop_assert!(
                a.abs() <= a_max,
                "acceleration {a} of joint {j} at sample {k}"
            );
            if let Some(next) = points.get(k + 1) {
                let between = (next.velocities[j] - v) / (next.time - point.time);
                prop_assert!(
                    between.abs() <= a_max,
                    "acceleration between samples {between} of joint {j} at sample {k}"
                );
            }
        }
    }
    prop_assert_eq!(sent.final_velocity(), &[0.0; JOINT_COUNT][..]);
    Ok(())
}

/// One omega value: the demonstration's plus noise of `std`, or a value at the edges of f64.
fn value(std: f64) -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        8 => Just(None),
        1 => prop::sample::select(vec![
            f64::MAX,
            f64::MIN,
            1e300,
            -1e300,
            1e6,
            -1e6,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            0.0,
            -0.0,
            std,
            -std,
        ])
        .prop_map(Some),
    ]
}

/// The demonstration's omega plus N(0, std) noise from `seed`, some values replaced by edge
/// values.
fn omega(std: f64) -> impl Strategy<Value = Vec<f64>> {
    (
        any::<u64>(),
        prop::collection::vec(value(std), 2 * JOINT_COUNT),
    )
        .prop_map(move |(seed, edges)| {
            let mean = demonstration().omega();
            let noise = Normal::new(0.0, std).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            mean.iter()
                .zip(edges)
                .map(|(m, edge)| edge.unwrap_or(m + noise.sample(&mut rng)))
                .collect()
        })
}

fn demonstration() -> robot_model::Demonstration {
    robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION).unwrap()
}

fn strike(omega: &[f64]) -> Result<(), TestCaseError> {
    let (planner, _) = StrikePlanner::embedded(&PlannerSettings::default()).unwrap();
    let rest = demonstration().start_positions();
    let limits = planner.limits();
    let (planned, _) = planner
        .plan(&rest, omega, LimitMode::Clamp)
        .map_err(|e| TestCaseError::fail(format!("clamp mode refused {omega:?}: {e}")))?;
    let sent = as_sent(planned, limits)
        .map_err(|e| TestCaseError::fail(format!("clamp mode, as sent, {omega:?}: {e}")))?;
    assert_within(&sent, limits)?;
    if let Ok((planned, _)) = planner.plan(&rest, omega, LimitMode::Reject)
        && let Ok(sent) = as_sent(planned, limits)
    {
        assert_within(&sent, limits)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn wide_omegas_are_never_refused_in_clamp_mode(omega in prop_oneof![
        omega(0.3),
        omega(0.5),
        omega(1.0),
        omega(3.0),
    ]) {
        strike(&omega)?;
    }

    /// Goals far out of range and goal velocities at any magnitude, the clamping of the goal and
    /// then of the motion included.
    #[test]
    fn huge_omegas_are_never_refused_in_clamp_mode(
        omega in prop::collection::vec(-1e3..1e3f64, 2 * JOINT_COUNT),
    ) {
        strike(&omega)?;
    }
}
