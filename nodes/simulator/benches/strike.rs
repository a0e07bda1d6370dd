//! Wall time of simulated strikes and episodes (`cargo bench -p simulator`).
//!
//! One strike = the demonstration swing against the target puck at its mean start, from
//! putting the control puck home to both pucks at rest. One episode = reset + 3 strikes.
//! Also times building the world once, which strikes do not repeat.

use std::path::Path;
use std::time::{Duration, Instant};

use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::{Demonstration, RobotModel};
use simulator::{HockeyWorld, SimulatorConfig};

const RUNS: usize = 200;

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let config = SimulatorConfig::from_file(&root.join("params/simulator.yaml"))?;
    let urdf = std::fs::read_to_string(root.join("urdf/lwr4plus_hockey.urdf"))?;
    let demonstration = Demonstration::from_csv_file(&root.join("params/demonstration.csv"))?;
    let strike = demonstration.trajectory();
    let target_start = config.scene.target_start_mean_xy_m;

    let builds: Vec<Duration> = (0..20)
        .map(|_| {
            let start = Instant::now();
            let robot = RobotModel::from_urdf_str(&urdf, DEFAULT_STICK_LINK).expect("URDF loads");
            let world = HockeyWorld::new(config.clone(), robot).expect("world builds");
            std::hint::black_box(&world);
            start.elapsed()
        })
        .collect();
    println!(
        "world build (URDF parse + rapier scene), median: {:?}",
        median(builds)
    );

    let robot = RobotModel::from_urdf_str(&urdf, DEFAULT_STICK_LINK)?;
    let mut world = HockeyWorld::new(config, robot)?;
    let mut simulated_s = 0.0;
    let strikes: Vec<Duration> = (0..RUNS)
        .map(|_| {
            world.reset_episode(target_start);
            let start = Instant::now();
            let result = world.strike(strike).expect("the demonstration strike runs");
            let elapsed = start.elapsed();
            simulated_s = result.duration_s;
            elapsed
        })
        .collect();
    let strike_median = median(strikes);
    println!(
        "one strike ({simulated_s:.2} s simulated), median: {strike_median:?} \
         ({:.0}x real time)",
        simulated_s / strike_median.as_secs_f64()
    );

    let episodes: Vec<Duration> = (0..RUNS / 4)
        .map(|_| {
            let start = Instant::now();
            world.reset_episode(target_start);
            for _ in 0..3 {
                world.strike(strike).expect("the demonstration strike runs");
            }
            start.elapsed()
        })
        .collect();
    let episode_median = median(episodes);
    println!(
        "one episode (3 strikes), median: {episode_median:?} = {:.1} episodes/s on one core",
        1.0 / episode_median.as_secs_f64()
    );
    Ok(())
}
