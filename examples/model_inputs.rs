//! Where the model-based learner's prediction error comes from: the strike physics split at the
//! control puck's launch.
//!
//! Runs time-indexed HiREPS (the hockey preset) in process and records every strike: the state
//! s_k, omega_k, the control puck's launch (its direction from home and its speed, measured on
//! the simulator's 30 Hz path) and s_{k+1}. Then it fits the learner's own Gaussian process
//! (`learner::gp`, ARD kernel, marginal-likelihood hyperparameters) to the strikes of episodes
//! 300-599 (the three strikes pooled, as the model-based learner pools them) and predicts the
//! state change of episodes 600-659 from four inputs:
//!
//! - (s, omega): what `learner::ModelBased` uses;
//! - (s, launch, impact offset): the observed launch and the target's offset from its line (the
//!   physics-structured model's best case: the launch known);
//! - launch from omega: how well omega predicts the launch direction, and how well the blade's
//!   motion where it passes the puck (forward kinematics of the planned strike) predicts it;
//! - (s, predicted launch, offset): the chain a physics-structured model would need for
//!   imagined omegas;
//!
//! and probes how rough omega -> launch is: the launch direction's change when omega moves by a
//! tenth of the initial exploration, in the simulator and by a linear fit to the same data.
//!
//! Run: `cargo run --release --example model_inputs [SEEDS]` (default 5 seeds: 0-4).

use anyhow::{Context, Result, ensure};
use episode_loop::Task;
use hockey::hockey::HockeyTask;
use learner::gp::{GaussianProcess, Hyperparameters};
use learner::{Algorithm, Learner};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use robot_model::{ArmTrajectory, RobotModel};
use shared::{POSITION_STD, VELOCITY_STD, launch, norm};

#[path = "shared/mod.rs"]
mod shared;

/// Training episodes of the model, then the held-out ones (as in docs/model-based.md's offline check).
const TRAIN: std::ops::Range<u64> = 300..600;
const TEST: std::ops::Range<u64> = 600..660;
/// The GP's hyperparameters are learnt on this many of the newest training strikes.
const HYPERPARAMETER_POINTS: usize = 300;
const HYPERPARAMETER_ITERATIONS: usize = 40;
/// Both pucks' radii: the control puck touches the target when the target's centre lies within
/// this of the launch line, m.
const CONTACT_M: f64 = 2.0 * 0.038;
/// The sensitivity probe: omega moved by this fraction of the initial exploration, on this many
/// held-out strikes.
const PROBE_STEP: f64 = 0.1;
const PROBE_STRIKES: usize = 40;
/// The blade's centre in the stick link's frame (urdf/lwr4plus_hockey.urdf: the 0.02 x 0.16 x
/// 0.05 m box), and the time step its motion is followed on, s.
const BLADE_CENTRE: Point3<f64> = Point3::new(0.0, 0.0, 0.375);
const BLADE_STEP_S: f64 = 0.001;

/// One strike as recorded.
struct Strike {
    episode: u64,
    state: [f64; 2],
    omega: Vec<f64>,
    next_state: [f64; 2],
    /// Direction of the launch from home, rad; `None` when the control puck never left home.
    launch_angle: Option<f64>,
    /// Speed between the first two samples after launch, m/s.
    launch_speed: f64,
    /// The blade's motion where it passes the puck, from omega by kinematics ([`blade_at_puck`]).
    blade: [f64; 5],
}

/// Where the control puck rests before a strike, and the rate its path is sampled at (Hz).
fn control_geometry(task: &HockeyTask) -> ([f64; 2], f64) {
    let config = task.world().config();
    (
        config.scene.control_home_xy_m,
        config.strike.path_sample_rate_hz,
    )
}

fn record_strikes(seed: u64) -> Result<(Vec<Strike>, [f64; 2])> {
    let mut task = HockeyTask::embedded()?;
    let (home, path_rate_hz) = control_geometry(&task);
    let config = learner::node::hockey_preset()?;
    let initial = task.initial_policy(POSITION_STD, VELOCITY_STD);
    let mut learner = Learner::new(
        Algorithm::TimeIndexed,
        &config,
        &task.model_config(),
        task.shape(),
        &initial,
        seed,
    )?;
    let mut strikes = Vec::new();
    // The joint trajectory of each omega as the executor plans it.
    let mut planner = HockeyTask::embedded()?;
    let robot = task.world().robot().clone();
    let mut failure = None;
    let bar = indicatif::ProgressBar::hidden();
    hockey::training::learn(&mut task, &mut learner, 50, seed, TEST.end, &bar, |t, r| {
        for (k, outcome) in t.strikes().iter().enumerate() {
            let blade = match planner.strike_trajectory(&r.sample.omegas[k]) {
                Ok((trajectory, _)) => blade_at_puck(&robot, &trajectory, home),
                Err(e) => {
                    failure.get_or_insert(e);
                    continue;
                }
            };
            let (launch_angle, launch_speed) = launch(&outcome.paths.control, home, path_rate_hz)
                .map_or((None, 0.0), |(angle, speed)| (Some(angle), speed));
            let (s, s1) = (&r.sample.states[k], &r.sample.states[k + 1]);
            strikes.push(Strike {
                episode: r.episode,
                state: [s[0], s[1]],
                omega: r.sample.omegas[k].clone(),
                next_state: [s1[0], s1[1]],
                launch_angle,
                launch_speed,
                blade,
            });
        }
    })?;
    if let Some(e) = failure {
        return Err(e.context("planning a recorded strike again"));
    }
    Ok((strikes, home))
}

/// How much the launch direction changes when omega moves by [`PROBE_STEP`] of the initial
/// exploration in a random direction, as (the simulator's, a linear map's with `gradient`):
/// RMS over the first [`PROBE_STRIKES`] of `strikes`, rad. The ratio is the roughness of
/// omega -> launch.
fn launch_sensitivity(
    strikes: &[&Strike],
    gradient: &DVector<f64>,
    seed: u64,
) -> Result<(f64, f64)> {
    let mut task = HockeyTask::embedded()?;
    let (home, path_rate_hz) = control_geometry(&task);
    let std = task.initial_policy(POSITION_STD, VELOCITY_STD).std;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut measured, mut linear) = (Vec::new(), Vec::new());
    for strike in strikes.iter().take(PROBE_STRIKES) {
        let mut angle_at = |omega: &[f64]| -> Result<Option<f64>> {
            task.start_episode(strike.state);
            Ok(
                launch(&task.strike(omega)?.paths.control, home, path_rate_hz)
                    .map(|(angle, _)| angle),
            )
        };
        let step: Vec<f64> = std
            .iter()
            .map(|sd| PROBE_STEP * sd * rng.sample::<f64, _>(StandardNormal))
            .collect();
        let moved: Vec<f64> = strike.omega.iter().zip(&step).map(|(w, d)| w + d).collect();
        if let (Some(a), Some(b)) = (angle_at(&strike.omega)?, angle_at(&moved)?) {
            measured.push(b - a);
            linear.push(gradient.iter().zip(&step).map(|(g, d)| g * d).sum::<f64>());
        }
    }
    ensure!(
        !measured.is_empty(),
        "no probed strike launched the control puck"
    );
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    Ok((rms(&measured), rms(&linear)))
}

/// The gradient of the least-squares linear fit of the launch direction to omega over
/// `strikes` (launched ones only).
fn linear_launch_gradient(strikes: &[&Strike]) -> Result<DVector<f64>> {
    let d = strikes[0].omega.len();
    let x = DMatrix::from_fn(strikes.len(), d + 1, |r, c| {
        if c == d { 1.0 } else { strikes[r].omega[c] }
    });
    let y = DVector::from_iterator(strikes.len(), strikes.iter().map(|s| launched_angle(s)));
    let fit = x
        .svd(true, true)
        .solve(&y, 1e-12)
        .map_err(|e| anyhow::anyhow!("linear fit of the launch direction: {e}"))?;
    Ok(fit.rows(0, d).into_owned())
}

/// Where the blade passes the puck's home, from the planned joint motion by forward kinematics:
/// at its closest (horizontal) approach, the puck's offset along the blade's width (m), the
/// direction its faces look (rad), its horizontal velocity (m/s) and its height (m). What a
/// task-space strike would set directly.
fn blade_at_puck(robot: &RobotModel, trajectory: &ArmTrajectory, home: [f64; 2]) -> [f64; 5] {
    let centre_at = |t: f64| robot.stick_pose(&trajectory.position_at(t)) * BLADE_CENTRE;
    let steps = (trajectory.duration() / BLADE_STEP_S).ceil() as usize;
    // One forward kinematics per time step: the distance is computed once, then compared.
    let closest = (0..=steps)
        .map(|i| {
            let t = i as f64 * BLADE_STEP_S;
            let c = centre_at(t);
            (t, (c.x - home[0]).hypot(c.y - home[1]))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0.0, |(t, _)| t);
    let pose = robot.stick_pose(&trajectory.position_at(closest));
    let centre = pose * BLADE_CENTRE;
    let (face, width) = (pose.rotation * Vector3::x(), pose.rotation * Vector3::y());
    let along_width = (home[0] - centre.x) * width.x + (home[1] - centre.y) * width.y;
    let velocity = (centre_at(closest + BLADE_STEP_S) - centre_at(closest - BLADE_STEP_S))
        / (2.0 * BLADE_STEP_S);
    [
        along_width / width.xy().norm().max(1e-9),
        face.y.atan2(face.x),
        velocity.x,
        velocity.y,
        centre.z,
    ]
}

/// The launch direction of a strike known to have launched the control puck.
fn launched_angle(strike: &Strike) -> f64 {
    strike.launch_angle.expect("launched strikes only")
}

/// The target's signed distance from the control puck's launch line, m.
fn impact_offset(state: [f64; 2], home: [f64; 2], angle: f64) -> f64 {
    let (dx, dy) = (state[0] - home[0], state[1] - home[1]);
    -angle.sin() * dx + angle.cos() * dy
}

/// Fits a GP to (inputs, targets) of `train` (dimensions x points) and predicts at `test`.
fn fit_and_predict(
    train: &DMatrix<f64>,
    targets: &DMatrix<f64>,
    test: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let n = train.ncols();
    let tuning = HYPERPARAMETER_POINTS.min(n);
    let hyper = GaussianProcess::optimise(
        &train.columns(n - tuning, tuning).into_owned(),
        &targets.columns(n - tuning, tuning).into_owned(),
        &Hyperparameters::initial(train.nrows()),
        HYPERPARAMETER_ITERATIONS,
    )?;
    Ok(GaussianProcess::fit(train, targets, &hyper)?
        .predict(test)?
        .mean)
}

/// Columns of `rows(strike)` for every strike.
fn matrix(strikes: &[&Strike], rows: impl Fn(&Strike) -> Vec<f64>) -> DMatrix<f64> {
    let columns: Vec<Vec<f64>> = strikes.iter().map(|s| rows(s)).collect();
    DMatrix::from_fn(columns[0].len(), columns.len(), |r, c| columns[c][r])
}

/// Root mean square of the columns' Euclidean norms of `predicted - truth`.
fn rmse(predicted: &DMatrix<f64>, truth: &DMatrix<f64>) -> f64 {
    let error = predicted - truth;
    (error.column_iter().map(|c| c.norm_squared()).sum::<f64>() / error.ncols() as f64).sqrt()
}

/// The held-out errors of one seed, in the order of [`COLUMNS`].
fn errors(seed: u64) -> Result<[f64; 10]> {
    let (strikes, home) = record_strikes(seed)?;
    // Strikes whose control puck never left home have no launch: left out of every input set
    // alike, so that the rows compare the same strikes.
    let launched = |range: &std::ops::Range<u64>| -> Vec<&Strike> {
        strikes
            .iter()
            .filter(|s| range.contains(&s.episode) && s.launch_angle.is_some())
            .collect()
    };
    let (train, test) = (launched(&TRAIN), launched(&TEST));
    ensure!(
        train.len() > 100 && test.len() > 20,
        "seed {seed}: too few launched strikes"
    );
    let change = |s: &Strike| vec![s.next_state[0] - s.state[0], s.next_state[1] - s.state[1]];
    let angle = launched_angle;
    let (change_train, change_test) = (matrix(&train, change), matrix(&test, change));
    let mean_change = change_train.column_mean();
    let predict_mean = DMatrix::from_fn(2, test.len(), |r, _| mean_change[r]);

    let with_omega = |s: &Strike| [s.state.to_vec(), s.omega.clone()].concat();
    let from_omega = fit_and_predict(
        &matrix(&train, with_omega),
        &change_train,
        &matrix(&test, with_omega),
    )?;

    let physical = |s: &Strike, angle: f64, speed: f64| {
        vec![
            s.state[0],
            s.state[1],
            angle,
            speed,
            impact_offset(s.state, home, angle),
        ]
    };
    let inputs_train = matrix(&train, |s| physical(s, angle(s), s.launch_speed));
    let from_launch = fit_and_predict(
        &inputs_train,
        &change_train,
        &matrix(&test, |s| physical(s, angle(s), s.launch_speed)),
    )?;

    let launch = |s: &Strike| vec![angle(s), s.launch_speed];
    let omegas = |s: &Strike| s.omega.clone();
    let predicted_launch = fit_and_predict(
        &matrix(&train, omegas),
        &matrix(&train, launch),
        &matrix(&test, omegas),
    )?;
    let launch_test = matrix(&test, launch);
    let angle_test = launch_test.rows(0, 1).into_owned();
    let blade = |s: &Strike| s.blade.to_vec();
    let angle_from_blade = fit_and_predict(
        &matrix(&train, blade),
        &matrix(&train, |s| vec![angle(s)]),
        &matrix(&test, blade),
    )?;
    let blade_angle_rmse = rmse(&angle_from_blade, &angle_test);
    let angle_rmse = rmse(&predicted_launch.rows(0, 1).into_owned(), &angle_test);
    let mean_distance = test
        .iter()
        .map(|s| norm([s.state[0] - home[0], s.state[1] - home[1]]))
        .sum::<f64>()
        / test.len() as f64;
    let chained_inputs: Vec<DVector<f64>> = test
        .iter()
        .zip(predicted_launch.column_iter())
        .map(|(s, launch)| DVector::from_vec(physical(s, launch[0], launch[1])))
        .collect();
    let chained = fit_and_predict(
        &inputs_train,
        &change_train,
        &DMatrix::from_columns(&chained_inputs),
    )?;
    let (measured_change, linear_change) =
        launch_sensitivity(&test, &linear_launch_gradient(&train)?, seed)?;
    Ok([
        rmse(&predict_mean, &change_test),
        rmse(&from_omega, &change_test),
        rmse(&from_launch, &change_test),
        angle_rmse,
        angle_rmse * mean_distance,
        blade_angle_rmse,
        rmse(&chained, &change_test),
        linear_change,
        measured_change,
        measured_change / linear_change,
    ])
}

const COLUMNS: [&str; 10] = [
    "state change, predicting the mean (m)",
    "state change from (s, omega) (m)",
    "state change from (s, observed launch, offset) (m)",
    "launch direction from omega (rad)",
    "  the same as an offset at the target (m)",
    "launch direction from the blade's motion at the puck (rad)",
    "state change from (s, launch predicted from omega, offset) (m)",
    "launch direction's change, omega moved by 0.1 exploration: linear fit (rad)",
    "  the same in the simulator (rad)",
    "  ratio (1 = as smooth as the linear fit)",
];

fn main() -> Result<()> {
    let seeds: u64 = match std::env::args().nth(1) {
        Some(text) => text
            .parse()
            .with_context(|| format!("SEEDS must be a count of seeds, not {text:?}"))?,
        None => 5,
    };
    let per_seed: Vec<[f64; 10]> = (0..seeds).map(errors).collect::<Result<_>>()?;
    println!(
        "held-out error of episodes {}-{} (GP fitted to episodes {}-{}), seeds 0-{}:",
        TEST.start,
        TEST.end - 1,
        TRAIN.start,
        TRAIN.end - 1,
        seeds - 1
    );
    for (c, name) in COLUMNS.iter().enumerate() {
        let values: Vec<String> = per_seed.iter().map(|e| format!("{:.3}", e[c])).collect();
        let mean = per_seed.iter().map(|e| e[c]).sum::<f64>() / seeds as f64;
        println!("  {name:76} mean {mean:.3}   per seed {}", values.join(" "));
    }
    println!("  (the control puck touches the target within {CONTACT_M:.3} m of its line)");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOME: [f64; 2] = [0.6, 0.0];
    const RATE_HZ: f64 = 30.0;

    /// A puck resting at home for `rest` samples, then sliding at `speed` m/s along `angle`.
    fn sliding_path(rest: usize, angle: f64, speed: f64) -> Vec<[f64; 2]> {
        (0..rest + 10)
            .map(|i| {
                let d = speed * i.saturating_sub(rest) as f64 / RATE_HZ;
                [HOME[0] + d * angle.cos(), HOME[1] + d * angle.sin()]
            })
            .collect()
    }

    #[test]
    fn launch_reads_direction_and_speed_off_the_path() {
        let (angle, speed) = launch(&sliding_path(4, 0.3, 2.0), HOME, RATE_HZ).expect("launched");
        assert!((angle - 0.3).abs() < 1e-12, "angle {angle}");
        assert!((speed - 2.0).abs() < 1e-9, "speed {speed}");
    }

    #[test]
    fn a_puck_that_stays_home_has_no_launch() {
        assert_eq!(launch(&sliding_path(4, 0.3, 0.0), HOME, RATE_HZ), None);
        assert_eq!(launch(&[], HOME, RATE_HZ), None);
    }

    #[test]
    fn impact_offset_is_the_signed_distance_from_the_launch_line() {
        assert!(impact_offset([1.6, 0.0], HOME, 0.0).abs() < 1e-12);
        assert!((impact_offset([1.6, 0.05], HOME, 0.0) - 0.05).abs() < 1e-12);
        // Launched 45 degrees to the left: a target straight ahead lies to its right.
        let right = impact_offset([1.6, 0.0], HOME, std::f64::consts::FRAC_PI_4);
        assert!((right + 1.0 / 2f64.sqrt()).abs() < 1e-12, "offset {right}");
    }
}
