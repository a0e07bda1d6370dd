//! The task-space exploration moves the blade by the stated distance: strikes sampled from the
//! initial policy, planned by the executor's planner, the blade followed by forward kinematics
//! where the demonstration's strike passes the control puck. The sample standard deviations are
//! compared with the stated ones (first order: the error is the map's curvature plus sampling).

use hockey::exploration::{BLADE_STATE_LEN, TaskSpaceStd, blade_centre, blade_state};
use hockey::hockey::HockeyTask;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Strikes sampled.
const STRIKES: usize = 400;

#[test]
fn sampled_strikes_move_the_blade_by_the_stated_std() {
    let std = TaskSpaceStd::default();
    let mut task = HockeyTask::embedded().unwrap();
    let policy = task.task_space_initial_policy(&std, 0.05, 0.25).unwrap();
    let covariance = policy.covariance_matrix().unwrap();
    let factor = covariance.clone().cholesky().unwrap().l();
    let demonstration = task.demonstration_omega();
    let passing = task.demonstration_sensitivity(0.05, 0.25).unwrap();
    let robot = task.world().robot().clone();
    let centre = blade_centre(&robot).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let states: Vec<(f64, [f64; BLADE_STATE_LEN])> = (0..STRIKES)
        .map(|_| {
            let z = DVector::from_fn(demonstration.len(), |_, _| StandardNormal.sample(&mut rng));
            let omega = DVector::from_column_slice(&demonstration) + &factor * z;
            let (trajectory, time_scale) = task.strike_trajectory(omega.as_slice()).unwrap();
            (
                time_scale,
                blade_state(
                    &robot,
                    &trajectory,
                    centre,
                    &passing.reference,
                    passing.passing_time_s,
                ),
            )
        })
        .collect();
    // A strike the executor slowed down to keep the joint speed limits is off the linear map
    // (its whole motion is stretched in time); the rest must follow it.
    let slowed = states.iter().filter(|(scale, _)| *scale > 1.0).count();
    let states: Vec<[f64; BLADE_STATE_LEN]> = states
        .into_iter()
        .filter(|(scale, _)| *scale == 1.0)
        .map(|(_, state)| state)
        .collect();
    eprintln!("{slowed} of {STRIKES} sampled strikes slowed down by the joint speed limits");
    assert!(
        slowed < STRIKES / 2,
        "{slowed} of {STRIKES} strikes slowed down"
    );
    let kept = states.len();
    let samples = DMatrix::from_fn(kept, BLADE_STATE_LEN, |i, r| states[i][r]);
    let wanted = std.per_entry().unwrap();
    let names = ["position", "orientation", "velocity", "angular velocity"];
    let mut worst: f64 = 0.0;
    for r in 0..BLADE_STATE_LEN {
        let column = samples.column(r);
        let mean = column.mean();
        let sd = (column.map(|v| (v - mean).powi(2)).sum() / (kept - 1) as f64).sqrt();
        let error = sd / wanted[r] - 1.0;
        eprintln!(
            "{} {}: stated {:.4}, sampled {:.4} ({:+.1}%)",
            names[r / 3],
            ["x", "y", "z"][r % 3],
            wanted[r],
            sd,
            100.0 * error
        );
        worst = worst.max(error.abs());
    }
    // ~400 samples: a standard deviation is known to about 3.5%; the rest is curvature.
    assert!(worst < 0.15, "a sampled std is {:.1}% off", 100.0 * worst);
}

#[test]
fn the_paper_faithful_exploration_stays_per_joint() {
    let task = HockeyTask::embedded().unwrap();
    let policy = task.initial_policy(0.05, 0.25);
    assert_eq!(policy.covariance, None);
    assert_eq!(policy.std[..7], [0.05; 7]);
    assert_eq!(policy.std[7..], [0.25; 7]);
}

/// params/real_robot.yaml's learner section holds what `hockey exploration --params` prints for
/// this repository's URDF and demonstration, and the real-robot preset's update settings.
#[test]
fn the_real_robot_preset_holds_the_task_space_exploration_it_states() {
    use ros_common::{NodeParams, ParamFile};
    let defaults = ParamFile::parse("embedded", learner::node::DEFAULT_PARAMS).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/params/real_robot.yaml");
    let file = ParamFile::parse(path, &std::fs::read_to_string(path).unwrap()).unwrap();
    let config: learner::node::Config = NodeParams::resolve("/learner", &[defaults, file], &[])
        .deserialize()
        .unwrap();
    let mut task = HockeyTask::embedded().unwrap();
    let expected = task
        .task_space_initial_policy(&TaskSpaceStd::default(), 0.05, 0.25)
        .unwrap();
    let stored = config.initial_policy();
    assert_eq!(stored.mean, expected.mean);
    let (stored, expected) = (
        stored.covariance_matrix().unwrap(),
        expected.covariance_matrix().unwrap(),
    );
    let error = (&stored - &expected).abs().max() / expected.abs().max();
    assert!(
        error < 1e-12,
        "stale initial_covariance: relative error {error:e}"
    );
    assert_eq!(config.hireps.episodes_per_iteration, 10);
    assert_eq!(config.hireps.reuse_iterations, 5);
    assert!(config.hireps.step_size_adaptation);
    // The rest of the preset is the embedded one.
    assert_eq!(
        config.hireps.epsilon,
        learner::node::hockey_preset().unwrap().epsilon
    );
}
