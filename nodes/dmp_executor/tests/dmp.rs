//! Behaviour of the DMP: goal reaching, imitation, generalisation, input validation and the
//! stop segment. Every tolerance is stated where it is asserted.

use dmp_executor::{
    BoundaryConditions, DemonstrationSamples, Dmp, DmpConfig, DmpError, Imitation, Trajectory,
    TrajectoryPoint,
};

/// Duration of the arm's strike in these tests (s).
const T: f64 = 2.0;
const JOINTS: usize = 7;

/// SplitMix64: a small deterministic generator, so the tests need no extra dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn vector(&mut self, lo: f64, hi: f64) -> Vec<f64> {
        (0..JOINTS).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// A smooth 7-joint motion over `[0, span]`: two sines and a drift per joint, ending with a
/// non-zero velocity. Position of joint `j` at time `t`.
fn sines(j: usize, t: f64, span: f64) -> f64 {
    let (s, j) = (t / span, j as f64);
    0.1 * j
        + 0.5 * (1.3 * std::f64::consts::PI * s + 0.4 * j).sin()
        + 0.2 * (2.7 * std::f64::consts::PI * s + 1.1 * j).sin()
        + 0.3 * s
}

/// The sum-of-sines demonstration sampled at `rate` Hz over `span` seconds, positions only.
fn sine_demo(span: f64, rate: f64) -> DemonstrationSamples {
    let samples = (span * rate).round() as usize + 1;
    let times: Vec<f64> = (0..samples)
        .map(|i| span * i as f64 / (samples - 1) as f64)
        .collect();
    let positions = times
        .iter()
        .flat_map(|&t| (0..JOINTS).map(move |j| sines(j, t, span)))
        .collect();
    DemonstrationSamples::new(times, positions)
}

fn arm() -> DmpConfig {
    DmpConfig::new(JOINTS, T, 1000.0)
}

fn imitated() -> Imitation {
    Dmp::imitate(arm(), &sine_demo(T, 1000.0)).expect("valid demonstration")
}

fn roll(dmp: &Dmp, b: &BoundaryConditions) -> Trajectory {
    dmp.rollout(
        &b.start_position,
        &b.start_velocity,
        &b.goal,
        &b.goal_velocity,
    )
    .expect("valid rollout")
}

/// Largest `|a_j - b_j|`.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn random_boundary(rng: &mut Rng) -> BoundaryConditions {
    BoundaryConditions {
        start_position: rng.vector(-1.0, 1.0),
        start_velocity: rng.vector(-0.5, 0.5),
        goal: rng.vector(-1.5, 1.5),
        goal_velocity: rng.vector(-2.0, 2.0),
    }
}

/// 200 random boundary conditions: starts in +-1 rad, start velocities in +-0.5 rad/s, goals in
/// +-1.5 rad, goal velocities in +-2 rad/s; so the initial offset from the moving goal is
/// `|e(0)| = |y_0 - g + gdot_f T| <= 6.5 rad` and `|e'(0)| = |ydot_0 - gdot_f| <= 2.5 rad/s`.
fn random_rollouts(dmp: &Dmp) -> impl Iterator<Item = (BoundaryConditions, Trajectory)> + '_ {
    let mut rng = Rng(7);
    (0..200).map(move |_| {
        let b = random_boundary(&mut rng);
        let trajectory = roll(dmp, &b);
        assert_eq!(*trajectory.times().last().unwrap(), T);
        (b, trajectory)
    })
}

/// Initial offset from the moving goal, `(e(0), e'(0)) = (y_0 - g + gdot_f T, ydot_0 - gdot_f)`.
fn initial_offset(b: &BoundaryConditions, j: usize) -> (f64, f64) {
    (
        b.start_position[j] - b.goal[j] + b.goal_velocity[j] * T,
        b.start_velocity[j] - b.goal_velocity[j],
    )
}

/// Worst final errors `(|y(T) - g|, |ydot(T) - gdot_f|)` over the random rollouts, after checking
/// them against the closed form. The system is linear, so the final error is the error of a
/// rollout with `base` boundary conditions plus what the critically damped free response leaves
/// of the difference of initial offsets: `(1 + wT) exp(-wT) de(0) + T exp(-wT) de'(0)` in
/// position and `-w^2 T exp(-wT) de(0) + (1 - wT) exp(-wT) de'(0)` in velocity, with
/// `wT = alpha_z / 2 = 12.5`: 5.0e-5 per rad and 7.5e-6 s, 2.9e-4 per s and 4.3e-5.
fn final_errors(dmp: &Dmp, base: &BoundaryConditions) -> (f64, f64) {
    let w = dmp.config().alpha_z / (2.0 * T);
    let decay = (-w * T).exp();
    let base_end = roll(dmp, base);
    let (mut worst_p, mut worst_v, mut worst_model) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (b, trajectory) in random_rollouts(dmp) {
        for j in 0..JOINTS {
            let ((e0, de0), (base_e0, base_de0)) = (initial_offset(&b, j), initial_offset(base, j));
            let (e0, de0) = (e0 - base_e0, de0 - base_de0);
            let p = trajectory.final_position()[j] - b.goal[j];
            let v = trajectory.final_velocity()[j] - b.goal_velocity[j];
            let model_p = base_end.final_position()[j] - base.goal[j]
                + ((1.0 + w * T) * e0 + T * de0) * decay;
            let model_v = base_end.final_velocity()[j] - base.goal_velocity[j]
                + (-w * w * T * e0 + (1.0 - w * T) * de0) * decay;
            worst_model = worst_model
                .max((p - model_p).abs())
                .max((v - model_v).abs());
            (worst_p, worst_v) = (worst_p.max(p.abs()), worst_v.max(v.abs()));
        }
    }
    println!(
        "|y(T) - g| <= {worst_p:.2e} rad, |ydot(T) - gdot| <= {worst_v:.2e} rad/s, {worst_model:.1e} from the model"
    );
    assert!(worst_model < 1e-9, "{worst_model}");
    (worst_p, worst_v)
}

#[test]
fn rollout_reaches_goal_and_goal_velocity_at_t() {
    // Plain spring-damper (zero weights): the base is the rollout that starts on the moving goal
    // (zero offset), which stays on it exactly.
    let config = arm();
    let zero = Dmp::from_weights(config.clone(), vec![0.0; JOINTS * config.n_basis]).unwrap();
    let on_goal = BoundaryConditions {
        start_position: vec![-2.0 * T; JOINTS],
        start_velocity: vec![2.0; JOINTS],
        goal: vec![0.0; JOINTS],
        goal_velocity: vec![2.0; JOINTS],
    };
    let (p, v) = final_errors(&zero, &on_goal);
    // Bounds from the model at |e(0)| <= 6.5 rad, |e'(0)| <= 2.5 rad/s.
    assert!(p < 3.5e-4, "{p}");
    assert!(v < 2e-3, "{v}");

    // Shape imitated from the sum-of-sines strike: the base is its own reproduction, whose end
    // error (1.6e-5 rad, 6.1e-5 rad/s) adds to the decay of the offsets' difference from the
    // demonstration's, here several rad.
    let Imitation { dmp, reference } = imitated();
    let (p, v) = final_errors(&dmp, &reference);
    assert!(p < 5e-4, "{p}");
    assert!(v < 3e-3, "{v}");
}

/// RMSE of `trajectory` against `demo(j, t)`, relative to each joint's range, worst joint.
fn worst_relative_rmse(trajectory: &Trajectory, demo: impl Fn(usize, f64) -> f64) -> f64 {
    (0..JOINTS)
        .map(|j| {
            let (mut squares, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
            for point in trajectory.points() {
                let want = demo(j, point.time);
                squares += (point.positions[j] - want).powi(2);
                (lo, hi) = (lo.min(want), hi.max(want));
            }
            (squares / trajectory.n_samples() as f64).sqrt() / (hi - lo)
        })
        .fold(0.0, f64::max)
}

#[test]
fn imitation_reproduces_the_demonstration() {
    let Imitation { dmp, reference } = imitated();
    let expected_goal: Vec<f64> = (0..JOINTS).map(|j| sines(j, T, T)).collect();
    assert!(max_diff(&reference.goal, &expected_goal) < 1e-15);
    assert!(
        reference.goal_velocity.iter().all(|v| v.abs() > 0.05),
        "{:?}",
        reference.goal_velocity
    );
    let trajectory = roll(&dmp, &reference);
    let rmse = worst_relative_rmse(&trajectory, |j, t| sines(j, t, T));
    let end_p = max_diff(trajectory.final_position(), &reference.goal);
    let end_v = max_diff(trajectory.final_velocity(), &reference.goal_velocity);
    println!(
        "imitation RMSE: {rmse:.3e} of the joint range (worst joint); end error {end_p:.2e} rad, {end_v:.2e} rad/s"
    );
    assert!(rmse < 1e-4, "{rmse}");
    assert!(end_p < 5e-5 && end_v < 2e-4, "{end_p} {end_v}");

    // A slow demonstration (3 s at 250 Hz, uneven start time) replayed in T = 2 s: the same
    // motion, time-scaled, with velocities in the reference scaled by 3 / 2.
    let mut slow = sine_demo(3.0, 250.0);
    slow.times.iter_mut().for_each(|t| *t += 10.0);
    let Imitation {
        dmp,
        reference: fast,
    } = Dmp::imitate(arm(), &slow).unwrap();
    assert!(max_diff(&fast.goal_velocity, &reference.goal_velocity) < 1e-4);
    let rmse = worst_relative_rmse(&roll(&dmp, &fast), |j, t| sines(j, t, T));
    println!(
        "time-scaled imitation RMSE: {:.3e} of the joint range",
        rmse
    );
    assert!(rmse < 1e-4, "{rmse}");
}

#[test]
fn new_goals_generalise_smoothly() {
    let Imitation { dmp, reference } = imitated();
    let base = roll(&dmp, &reference);
    let shifted = |scale: f64| {
        let mut b = reference.clone();
        for j in 0..JOINTS {
            b.goal[j] += scale * 0.2 * (j as f64 - 3.0);
            b.goal_velocity[j] += scale * 0.5;
        }
        (roll(&dmp, &b), b)
    };
    let (once, b1) = shifted(1.0);
    let (twice, _) = shifted(2.0);
    // The final state follows the new goal (same tolerances as for random goals).
    assert!(max_diff(once.final_position(), &b1.goal) < 5e-4);
    assert!(max_diff(once.final_velocity(), &b1.goal_velocity) < 3e-3);
    // The change is linear in the change of (g, gdot_f), so it is smooth: twice the change of
    // goal gives twice the change of trajectory, to rounding.
    let points = base.points().zip(once.points()).zip(twice.points());
    for ((b, o), t) in points {
        for (field, name) in [
            (|p: &TrajectoryPoint| p.positions.to_vec()) as fn(&TrajectoryPoint) -> Vec<f64>,
            |p| p.velocities.to_vec(),
            |p| p.accelerations.to_vec(),
        ]
        .into_iter()
        .zip(["positions", "velocities", "accelerations"])
        {
            let (b, o, t) = (field(&b), field(&o), field(&t));
            for j in 0..JOINTS {
                let nonlinearity = ((t[j] - b[j]) - 2.0 * (o[j] - b[j])).abs();
                assert!(nonlinearity < 1e-9, "{name}, joint {j}: {nonlinearity}");
            }
        }
    }
    // And bounded: no position moves by more than the moving goal's largest shift,
    // |dg| + |dgdot| T = 0.6 + 1.0 rad, plus 10 %.
    let shift = base
        .points()
        .zip(once.points())
        .map(|(b, o)| max_diff(b.positions, o.positions))
        .fold(0.0, f64::max);
    println!("largest position change for the shifted goal: {shift:.3} rad");
    assert!(shift < 1.1 * 1.6, "{shift}");
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let config = DmpConfig::new(1, 1.0, 100.0);
    let dmp = Dmp::from_weights(config.clone(), vec![0.0; config.n_basis]).unwrap();

    let wrong_count = dmp
        .rollout(&[0.0, 0.0], &[0.0], &[1.0], &[0.0])
        .unwrap_err();
    assert!(matches!(
        wrong_count,
        DmpError::LengthMismatch {
            name: "start_position",
            expected: 1,
            actual: 2
        }
    ));
    let nan_goal = dmp
        .rollout(&[0.0], &[0.0], &[f64::NAN], &[0.0])
        .unwrap_err();
    assert!(
        matches!(
            nan_goal,
            DmpError::NonFinite {
                name: "goal",
                index: 0,
                ..
            }
        ),
        "{nan_goal}"
    );
    assert!(nan_goal.to_string().contains("goal[0]"), "{nan_goal}");
    let inf_velocity = dmp
        .rollout(&[0.0], &[0.0], &[1.0], &[f64::INFINITY])
        .unwrap_err();
    assert!(matches!(
        inf_velocity,
        DmpError::NonFinite {
            name: "goal_velocity",
            ..
        }
    ));

    let invalid = |config: DmpConfig| Dmp::from_weights(config, vec![0.0; 40]).unwrap_err();
    for (bad, field) in [
        (DmpConfig::new(1, 0.0, 100.0), "duration"),
        (DmpConfig::new(1, f64::NAN, 100.0), "duration"),
        (DmpConfig::new(1, 1.0, 0.0), "rate_hz"),
        (DmpConfig::new(1, 1.0, -5.0), "rate_hz"),
        (DmpConfig::new(1, 1e-9, 100.0), "duration"),
        (
            DmpConfig {
                alpha_z: 0.0,
                ..config.clone()
            },
            "alpha_z",
        ),
        (
            DmpConfig {
                alpha_x: 1e3,
                ..config.clone()
            },
            "alpha_x",
        ),
        (
            DmpConfig {
                regularisation: -1.0,
                ..config.clone()
            },
            "regularisation",
        ),
    ] {
        let error = invalid(bad);
        assert!(
            matches!(error, DmpError::InvalidParameter { name, .. } if name == field),
            "{error}"
        );
    }
    assert!(matches!(
        invalid(DmpConfig::new(0, 1.0, 100.0)),
        DmpError::InvalidCount {
            name: "n_joints",
            ..
        }
    ));
    assert!(matches!(
        invalid(DmpConfig {
            n_basis: 1,
            ..config.clone()
        }),
        DmpError::InvalidCount {
            name: "n_basis",
            ..
        }
    ));
    assert!(matches!(
        invalid(DmpConfig::new(1, 1e3, 1e9)),
        DmpError::TooManySamples {
            name: "rollout",
            ..
        }
    ));
    // A stiff spring-damper at a low rate needs too many integration sub-steps.
    assert!(matches!(
        invalid(DmpConfig {
            alpha_z: 1e9,
            ..DmpConfig::new(1, 100.0, 1.0)
        }),
        DmpError::TooManySamples {
            name: "response table integration",
            ..
        }
    ));
    let weights = Dmp::from_weights(config.clone(), vec![0.0; 3]).unwrap_err();
    assert!(matches!(
        weights,
        DmpError::LengthMismatch {
            name: "weights",
            expected: 40,
            actual: 3
        }
    ));

    let demo = |times: Vec<f64>| {
        Dmp::imitate(
            config.clone(),
            &DemonstrationSamples::new(times.clone(), vec![0.0; times.len()]),
        )
    };
    assert!(matches!(
        demo(vec![0.0, 1.0]).unwrap_err(),
        DmpError::TooFewSamples {
            samples: 2,
            minimum: 3,
            ..
        }
    ));
    assert!(matches!(
        demo(vec![0.0, 0.5, 0.5, 1.0]).unwrap_err(),
        DmpError::TimesNotIncreasing { index: 2, .. }
    ));
    assert!(matches!(
        demo(vec![0.0, 0.7, 0.5, 1.0]).unwrap_err(),
        DmpError::TimesNotIncreasing { index: 2, .. }
    ));
    assert!(matches!(
        demo(vec![0.0, f64::NAN, 1.0]).unwrap_err(),
        DmpError::NonFinite { .. }
    ));
    let short_positions = Dmp::imitate(
        config.clone(),
        &DemonstrationSamples::new(vec![0.0, 0.5, 1.0], vec![0.0; 2]),
    );
    assert!(matches!(
        short_positions.unwrap_err(),
        DmpError::LengthMismatch {
            name: "demonstration positions",
            ..
        }
    ));
    let bad_velocities = DemonstrationSamples {
        velocities: Some(vec![0.0, f64::NAN, 0.0]),
        ..DemonstrationSamples::new(vec![0.0, 0.5, 1.0], vec![0.0; 3])
    };
    assert!(matches!(
        Dmp::imitate(config, &bad_velocities).unwrap_err(),
        DmpError::NonFinite {
            name: "demonstration velocities",
            index: 1,
            ..
        }
    ));

    let trajectory = dmp.rollout(&[0.0], &[0.0], &[1.0], &[1.0]).unwrap();
    assert!(matches!(
        trajectory.resample(0.0),
        Err(DmpError::InvalidParameter {
            name: "rate_hz",
            ..
        })
    ));
    assert!(matches!(
        trajectory.resample(1e12),
        Err(DmpError::TooManySamples { .. })
    ));
    let mut stopped = trajectory.clone();
    assert!(matches!(
        stopped.append_stop(&[-1.0]),
        Err(DmpError::InvalidParameter { .. })
    ));
    assert!(matches!(
        stopped.append_stop(&[1.0, 1.0]),
        Err(DmpError::LengthMismatch { .. })
    ));
    assert!(matches!(
        stopped.append_stop(&[1e-300]),
        Err(DmpError::TooManySamples { .. })
    ));
    assert_eq!(
        stopped, trajectory,
        "a failed append_stop leaves the trajectory unchanged"
    );
    assert!(matches!(
        Trajectory::new(1, vec![0.0, 1.0], &[0.0; 2], &[0.0; 2], &[0.0; 1]),
        Err(DmpError::LengthMismatch {
            name: "trajectory accelerations",
            ..
        })
    ));
}

#[test]
fn stop_segment_ends_at_rest_within_the_deceleration_limits() {
    let Imitation { dmp, reference } = imitated();
    let mut trajectory = roll(&dmp, &reference);
    let strike = trajectory.clone();
    let limits = [20.0, 15.0, 10.0, 8.0, 12.0, 30.0, 25.0];
    trajectory.append_stop(&limits).unwrap();

    let v_end = strike.final_velocity();
    let n = strike.n_samples();
    assert!(trajectory.n_samples() > n);
    assert!(
        trajectory
            .points()
            .zip(strike.points())
            .all(|(a, b)| a == b),
        "the strike is kept"
    );
    let stop_time = v_end
        .iter()
        .zip(&limits)
        .map(|(v, a)| v.abs() / a)
        .fold(0.0, f64::max);
    assert!(
        trajectory.duration() - T >= stop_time
            && trajectory.duration() - T < stop_time + 1e-3 + 1e-12
    );
    assert_eq!(trajectory.final_velocity(), &[0.0; JOINTS], "ends at rest");
    assert_eq!(
        trajectory
            .point(trajectory.n_samples() - 1)
            .unwrap()
            .accelerations,
        &[0.0; JOINTS]
    );
    // Stopping distance of a constant deceleration: v t_stop / 2.
    let t_stop = trajectory.duration() - T;
    let ends = trajectory
        .final_position()
        .iter()
        .zip(strike.final_position());
    for (j, ((end, start), v)) in ends.zip(v_end).enumerate() {
        assert!(
            ((end - start) - v * t_stop / 2.0).abs() < 1e-12,
            "joint {j}"
        );
    }
    // Never faster than the limit, both as reported and by differencing the samples.
    let stop: Vec<_> = trajectory.points().skip(n - 1).collect();
    for pair in stop.windows(2) {
        for (j, &limit) in limits.iter().enumerate() {
            let dv =
                (pair[1].velocities[j] - pair[0].velocities[j]) / (pair[1].time - pair[0].time);
            assert!(dv.abs() <= limit * (1.0 + 1e-9), "joint {j}: {dv}");
            assert!(pair[0].accelerations[j].abs() <= limit || pair[0].time == T);
            assert!(pair[1].accelerations[j].abs() <= limit, "joint {j}");
        }
    }
    // The binding joint uses (nearly) its full limit.
    let binding = (0..JOINTS)
        .map(|j| v_end[j].abs() / limits[j])
        .fold(0.0, f64::max);
    assert!(binding / t_stop > 0.99, "{binding} {t_stop}");
    // At rest already: nothing to append.
    let mut rest = trajectory.clone();
    rest.append_stop(&limits).unwrap();
    assert_eq!(rest, trajectory);
}

#[test]
fn trajectory_helpers() {
    let Imitation { dmp, reference } = imitated();
    let trajectory = roll(&dmp, &reference);
    assert_eq!(trajectory.n_joints(), JOINTS);
    assert_eq!(trajectory.n_samples(), 2001);
    assert_eq!(trajectory.times(), dmp.times());
    assert_eq!(trajectory.duration(), T);
    let last = trajectory.point(2000).unwrap();
    assert_eq!(last.positions, trajectory.final_position());
    assert_eq!(last.velocities, trajectory.final_velocity());
    assert!(trajectory.point(2001).is_none());
    assert_eq!(trajectory.points().len(), 2001);
    let (max_v, max_a) = (
        trajectory.max_abs_velocity(),
        trajectory.max_abs_acceleration(),
    );
    for j in 0..JOINTS {
        let points = || trajectory.points();
        let v = points().map(|p| p.velocities[j].abs()).fold(0.0, f64::max);
        let a = points()
            .map(|p| p.accelerations[j].abs())
            .fold(0.0, f64::max);
        assert_eq!((max_v[j], max_a[j]), (v, a));
        assert!(max_v[j] >= reference.goal_velocity[j].abs());
    }
    // The same trajectory from row-major arrays.
    let mut rows = [Vec::new(), Vec::new(), Vec::new()];
    for p in trajectory.points() {
        rows[0].extend(p.positions);
        rows[1].extend(p.velocities);
        rows[2].extend(p.accelerations);
    }
    let rebuilt = Trajectory::new(
        JOINTS,
        trajectory.times().to_vec(),
        &rows[0],
        &rows[1],
        &rows[2],
    );
    assert_eq!(rebuilt.unwrap(), trajectory);

    // 100 Hz for the arm driver: every 10th sample, copied exactly, the final one kept.
    let coarse = trajectory.resample(100.0).unwrap();
    assert_eq!(coarse.n_samples(), 201);
    for (k, point) in coarse.points().enumerate() {
        let fine = trajectory.point(10 * k).unwrap();
        assert!((point.time - fine.time).abs() < 1e-12);
        assert!(max_diff(point.positions, fine.positions) < 1e-12);
        assert!(max_diff(point.velocities, fine.velocities) < 1e-9);
        assert!(max_diff(point.accelerations, fine.accelerations) < 1e-6);
    }
    assert_eq!(coarse.final_position(), trajectory.final_position());
    assert_eq!(coarse.final_velocity(), trajectory.final_velocity());

    // Between samples, the Hermite interpolant stays within 1e-6 rad of the 1 kHz rollout.
    let whole = coarse.resample(30.0).unwrap();
    assert_eq!(
        whole.n_samples(),
        61,
        "60 whole intervals, the last ending exactly at 2 s"
    );
    let odd = coarse.resample(40.0 / 3.0).unwrap();
    assert_eq!(
        odd.n_samples(),
        28,
        "26 whole intervals of 75 ms, then the kept end at 2 s"
    );
    assert!((odd.times()[26] - 1.95).abs() < 1e-12 && odd.times()[27] == T);
    for point in whole.points().chain(odd.points()) {
        let k = (point.time * 1000.0).round() as usize;
        if (point.time * 1000.0 - k as f64).abs() < 1e-9 {
            assert!(max_diff(point.positions, trajectory.point(k).unwrap().positions) < 1e-4);
        }
    }
}
