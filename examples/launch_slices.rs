//! The control puck's launch along straight lines through omega, for a side-by-side check of
//! the simulator's strike physics against MuJoCo (`scripts/launch-physics.sh`).
//!
//! Each slice is a line omega(t) = base + t * direction, t in -0.5..=0.5 in steps of 0.01: base
//! is the demonstration plus 0.3 of the initial exploration, direction one exploration standard
//! deviation per coordinate, both drawn from a seeded RNG; slices on which fewer than
//! [`MIN_LAUNCHED`] of the 101 strikes launch the control puck are drawn again. The target puck is
//! put out of the way, so only the stick and the control puck meet.
//!
//! Writes into OUT (default `runs/launch-slices`):
//! - `rapier.csv`: `slice,t,launch_angle_rad,travel_m,replayable`, the launch direction from home
//!   (empty when the puck never left), where the control puck came to rest, and whether the
//!   strike ran as planned (the stick neither slowed by the speed limit nor stopped at the floor:
//!   only then can another engine replay the same stick motion);
//! - `stick_poses.csv`: `slice,t,time_s,x,y,z,qw,qx,qy,qz`, the stick link's pose every
//!   [`POSE_STEP_S`] of each planned strike (forward kinematics of the executor's trajectory).
//!
//! Run: `cargo run --release --example launch_slices [SLICES] [OUT]` (default 3 slices).

use anyhow::{Context, Result};
use hockey::hockey::HockeyTask;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use shared::{POSITION_STD, VELOCITY_STD, launch, norm};
use std::fmt::Write as _;
use std::path::PathBuf;

#[path = "shared/mod.rs"]
mod shared;

/// Points per slice are t = i * T_STEP for i in -T_POINTS..=T_POINTS.
const T_STEP: f64 = 0.01;
const T_POINTS: i32 = 50;
/// A slice is kept when at least this many of its strikes launch the control puck.
const MIN_LAUNCHED: usize = 90;
/// The base's distance from the demonstration, in exploration standard deviations.
const BASE_SPREAD: f64 = 0.3;
/// Where the target puck waits, out of the stick's and the control puck's way, m.
const TARGET_AWAY_XY_M: [f64; 2] = [2.5, 1.5];
/// The stick poses' time step, s (MuJoCo's time step in `scripts/mujoco_launch.py`).
const POSE_STEP_S: f64 = 0.001;
const SEED: u64 = 1;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let slices: usize = match args.next() {
        Some(text) => text
            .parse()
            .with_context(|| format!("SLICES must be a count of slices, not {text:?}"))?,
        None => 3,
    };
    let out = PathBuf::from(args.next().unwrap_or_else(|| "runs/launch-slices".into()));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    let mut task = HockeyTask::embedded()?;
    let config = task.world().config().clone();
    let home = config.scene.control_home_xy_m;
    let initial = task.initial_policy(POSITION_STD, VELOCITY_STD);
    let robot = task.world().robot().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let normal = |rng: &mut ChaCha8Rng| rng.sample::<f64, _>(StandardNormal);

    let mut outcomes = String::from("slice,t,launch_angle_rad,travel_m,replayable\n");
    let mut poses = String::from("slice,t,time_s,x,y,z,qw,qx,qy,qz\n");
    let mut kept = 0;
    while kept < slices {
        let base: Vec<f64> = (initial.mean.iter().zip(&initial.std))
            .map(|(m, sd)| m + BASE_SPREAD * sd * normal(&mut rng))
            .collect();
        let direction: Vec<f64> = initial.std.iter().map(|sd| sd * normal(&mut rng)).collect();
        let (mut slice_outcomes, mut slice_poses, mut launched) = (String::new(), String::new(), 0);
        for i in -T_POINTS..=T_POINTS {
            let t = f64::from(i) * T_STEP;
            let omega: Vec<f64> = (base.iter().zip(&direction))
                .map(|(b, d)| b + t * d)
                .collect();
            let (trajectory, _) = task.strike_trajectory(&omega)?;
            let steps = (trajectory.duration() / POSE_STEP_S).ceil() as usize;
            for k in 0..=steps {
                let time_s = k as f64 * POSE_STEP_S;
                let pose = robot.stick_pose(&trajectory.position_at(time_s));
                let (p, q) = (pose.translation.vector, pose.rotation.quaternion());
                writeln!(
                    slice_poses,
                    "{kept},{t:.2},{time_s:.3},{:.6},{:.6},{:.6},{:.7},{:.7},{:.7},{:.7}",
                    p.x, p.y, p.z, q.w, q.i, q.j, q.k
                )?;
            }
            task.start_episode(TARGET_AWAY_XY_M);
            let path = task.strike(&omega)?.paths.control.clone();
            let strike = task
                .world()
                .last_strike()
                .context("the world keeps the strike it just ran")?;
            let replayable = strike.floor_stop_s.is_none()
                && strike.peak_stick_speed_m_per_s < config.strike.max_stick_speed_m_per_s;
            let angle = launch(&path, home, config.strike.path_sample_rate_hz)
                .map_or(String::new(), |(angle, _)| format!("{angle:.5}"));
            launched += usize::from(!angle.is_empty());
            let rest = path.last().copied().unwrap_or(home);
            let travel = norm([rest[0] - home[0], rest[1] - home[1]]);
            writeln!(
                slice_outcomes,
                "{kept},{t:.2},{angle},{travel:.4},{replayable}"
            )?;
        }
        if launched >= MIN_LAUNCHED {
            outcomes.push_str(&slice_outcomes);
            poses.push_str(&slice_poses);
            kept += 1;
        }
    }
    for (name, text) in [("rapier.csv", &outcomes), ("stick_poses.csv", &poses)] {
        let path = out.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    println!("{slices} slices written to {}", out.display());
    Ok(())
}
