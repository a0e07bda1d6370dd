//! The hockey world end to end: the demonstration strike, determinism, world reuse and the
//! arm-side safety behaviour.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::{ArmTrajectory, Demonstration, JOINT_COUNT, RobotModel, TrajectoryArm};
use simulator::{HockeyWorld, PuckEnd, SimError, SimulatorConfig, StrikeEnd};

fn workspace_file(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

fn config() -> SimulatorConfig {
    SimulatorConfig::from_file(&workspace_file("params/simulator.yaml")).expect("params parse")
}

fn world() -> HockeyWorld {
    let robot = RobotModel::from_urdf_file(
        &workspace_file("urdf/lwr4plus_hockey.urdf"),
        DEFAULT_STICK_LINK,
    )
    .expect("the URDF loads");
    HockeyWorld::new(config(), robot).expect("the world builds")
}

fn demonstration() -> Demonstration {
    Demonstration::from_csv_file(&workspace_file("params/demonstration.csv"))
        .expect("the demonstration loads")
}

#[test]
fn the_demonstration_hits_the_control_puck_into_the_target_puck() {
    let mut world = world();
    let demonstration = demonstration();
    assert_eq!(demonstration.start_positions(), world.rest_positions());
    let home = world.config().scene.control_home_xy_m;
    let target_start = world.config().scene.target_start_mean_xy_m;
    world.reset_episode(target_start);

    let result = world
        .strike(demonstration.trajectory())
        .expect("the strike runs");

    assert_eq!(result.end, StrikeEnd::Settled);
    assert_eq!(
        (result.control_end, result.target_end),
        (PuckEnd::AtRest, PuckEnd::AtRest)
    );
    assert_eq!(
        result.min_distance_m, 0.0,
        "the control puck reaches the target puck"
    );
    assert_eq!(result.floor_stop_s, None);
    assert!(result.control_final_xy_m[0] > home[0] + 0.5);
    let target_travel = result.target_final_xy_m[0] - target_start[0];
    assert!(
        target_travel > 0.1,
        "the target puck moved {target_travel} m"
    );
    assert!(
        result.target_final_xy_m[1].abs() < 0.05,
        "the shot goes straight"
    );
    assert_eq!(world.target_xy_m(), result.target_final_xy_m);
    let first = result.path.first().expect("the path has samples");
    let last = result.path.last().expect("the path has samples");
    assert_eq!((first.time_s, first.control_xy_m), (0.0, home));
    assert_eq!(
        (last.time_s, last.target_xy_m),
        (result.duration_s, result.target_final_xy_m)
    );

    let omega = demonstration.omega();
    assert_eq!(&omega[..JOINT_COUNT], &demonstration.final_positions());
    let goal_speed = omega[JOINT_COUNT..]
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    assert!(
        goal_speed > 0.5,
        "the demonstration ends moving ({goal_speed} rad/s)"
    );
}

#[test]
fn same_inputs_give_bit_identical_strikes_whatever_ran_before() {
    let demonstration = demonstration();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut reused = world();
    let target_start = reused.sample_target_start(&mut rng);
    assert_eq!(
        target_start,
        reused.sample_target_start(&mut ChaCha8Rng::seed_from_u64(7))
    );

    // An episode of two strikes on one world...
    reused.reset_episode(target_start);
    let first = reused.strike(demonstration.trajectory()).unwrap();
    let second = reused.strike(demonstration.trajectory()).unwrap();
    // ...equals the same strikes on fresh worlds, bit for bit.
    let mut fresh = world();
    fresh.reset_episode(target_start);
    assert_eq!(
        format!("{first:?}"),
        format!("{:?}", fresh.strike(demonstration.trajectory()).unwrap())
    );
    let mut fresh = world();
    fresh.reset_episode(first.target_final_xy_m);
    assert_eq!(
        format!("{second:?}"),
        format!("{:?}", fresh.strike(demonstration.trajectory()).unwrap())
    );
}

#[test]
fn the_arm_trait_runs_strikes_from_the_rest_pose() {
    let mut world = world();
    let demonstration = demonstration();
    assert_eq!(
        TrajectoryArm::joint_positions(&world),
        demonstration.start_positions()
    );
    world
        .execute(demonstration.trajectory())
        .expect("the strike runs");
    assert!(world.last_strike().is_some());

    let mut elsewhere = demonstration.start_positions();
    elsewhere[0] += 0.1;
    let away = ArmTrajectory::new(vec![0.0], &[elsewhere.to_vec()], None).unwrap();
    assert!(matches!(
        world.execute(&away),
        Err(SimError::StartAwayFromRest { ref joint, .. }) if joint == "lwr_joint_1"
    ));
}

#[test]
fn the_stick_speed_is_limited_and_the_floor_stops_the_arm() {
    let mut world = world();
    let limit = world.config().strike.max_stick_speed_m_per_s;
    let velocity_limits: Vec<f64> = world
        .robot()
        .joint_limits()
        .iter()
        .map(|limit| limit.velocity)
        .collect();
    let rest = world.rest_positions();
    // Every joint at 99 % of its speed limit for 0.4 s, lifting the arm: far faster at the stick
    // than allowed.
    let directions = [1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0];
    let swing_end: Vec<f64> = (0..JOINT_COUNT)
        .map(|joint| rest[joint] + 0.99 * velocity_limits[joint] * 0.4 * directions[joint])
        .collect();
    let swing = ArmTrajectory::new(vec![0.0, 0.4], &[rest.to_vec(), swing_end], None).unwrap();
    let result = world.strike(&swing).unwrap();
    assert!(
        result.peak_stick_speed_m_per_s <= limit * 1.01,
        "{}",
        result.peak_stick_speed_m_per_s
    );
    assert!(
        result.peak_stick_speed_m_per_s >= limit * 0.95,
        "{}",
        result.peak_stick_speed_m_per_s
    );

    // Pushing the blade down through the floor: the arm stops before it gets there.
    let mut down = rest;
    down[1] -= 0.3;
    let into_floor =
        ArmTrajectory::new(vec![0.0, 1.0], &[rest.to_vec(), down.to_vec()], None).unwrap();
    let result = world.strike(&into_floor).unwrap();
    let stop = result.floor_stop_s.expect("the floor stops the arm");
    assert!(stop > 0.0 && stop < 1.0);
    assert_eq!(result.end, StrikeEnd::Settled);
}

#[test]
fn a_puck_leaving_the_area_is_out_of_play() {
    let mut config = config();
    config.scene.area.x_max_m = 1.3;
    let robot = world().robot().clone();
    let mut world = HockeyWorld::new(config, robot).unwrap();
    world.reset_episode([1.2, 0.0]);
    let result = world.strike(demonstration().trajectory()).unwrap();
    assert_eq!(result.end, StrikeEnd::Settled);
    assert_eq!(result.target_end, PuckEnd::LeftArea);
    let [x, _] = result.target_final_xy_m;
    assert!(
        (1.3..1.32).contains(&x),
        "the target puck is out where it crossed, x = {x}"
    );
    assert!(!world.target_in_play());
    // Out of play for the rest of the episode: the next strike leaves it where it is.
    let next = world.strike(demonstration().trajectory()).unwrap();
    assert_eq!(next.target_end, PuckEnd::LeftArea);
    assert_eq!(next.target_final_xy_m, result.target_final_xy_m);
}
