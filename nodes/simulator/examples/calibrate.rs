//! Measures the calibration property of the hockey task and writes the demonstration.
//!
//! `cargo run --release -p simulator --example calibrate` searches strikes that swing the
//! stick through the control puck at the URDF joint-speed limits, over a family of hit poses
//! (stick tilt) and joint-velocity directions (blade rising at several slopes), and prints
//! the largest single-shot travel of the target puck from its mean start, then the same best
//! strikes against a target puck already pushed to 1.8-2.1 m (the second strike of a tap-push
//! strategy).
//!
//! `... --example calibrate -- --write-demonstration params/demonstration.csv` writes the
//! demonstration instead (a level sweep at a fraction of the joint-speed maximum), and
//! `... -- --rest-pose` prints the rest pose of `params/simulator.yaml` (the stick hanging 12 cm
//! behind and 6 cm above its hit position).

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use robot_model::kinematics::{DEFAULT_STICK_LINK, Shape};
use robot_model::{ArmTrajectory, Demonstration, JOINT_COUNT, JointVector, RobotModel};
use simulator::{HockeyWorld, SimulatorConfig};

/// Sample rate of generated trajectories (and of the demonstration recording), Hz.
const SAMPLE_RATE_HZ: f64 = 100.0;
/// Duration of the forward swing from the backswing turning point to the hit, s.
const FORWARD_SWING_S: f64 = 0.5;
/// Duration of the motion after the hit until the recording stops, s.
const FOLLOW_THROUGH_S: f64 = 0.05;
/// Stick tilt at the hit of the demonstration, rad (blade trailing the hands).
const DEMONSTRATION_TILT_RAD: f64 = 0.0;
/// Fraction of the horizontal-sweep speed limit the demonstration swings with.
const DEMONSTRATION_SPEED_FRACTION: f64 = 0.85;
/// Height of the blade's lower edge at the hit, m.
const HIT_BLADE_BOTTOM_Z_M: f64 = 0.004;

fn workspace_file(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = SimulatorConfig::from_file(&workspace_file("params/simulator.yaml"))?;
    let robot = RobotModel::from_urdf_file(
        &workspace_file("urdf/lwr4plus_hockey.urdf"),
        DEFAULT_STICK_LINK,
    )?;
    let design = SwingDesign::new(&robot, &config);
    let arguments: Vec<String> = std::env::args().skip(1).collect();
    match arguments.as_slice() {
        [flag, path] if flag == "--write-demonstration" => {
            write_demonstration(&design, Path::new(path))
        }
        [] => measure(&design, config, robot.clone()),
        [flag] if flag == "--rest-pose" => {
            let rest = design.planar_pose(design.hit_point + Vector3::new(-0.12, 0.0, 0.06), 0.0);
            println!("{rest:?}");
            Ok(())
        }
        _ => Err("usage: calibrate [--write-demonstration PATH | --rest-pose]".into()),
    }
}

/// Geometry of a straight swing of the stick through the control puck's home.
struct SwingDesign<'a> {
    robot: &'a RobotModel,
    rest: JointVector,
    /// Blade centre in the stick frame (distance along the stick), m.
    blade_offset_m: f64,
    /// Where the blade centre is at the hit, m.
    hit_point: Vector3<f64>,
    velocity_limits: JointVector,
}

impl<'a> SwingDesign<'a> {
    fn new(robot: &'a RobotModel, config: &SimulatorConfig) -> Self {
        let (blade_offset_m, blade_half) = robot
            .stick_shapes()
            .iter()
            .find_map(|placed| match placed.shape {
                Shape::Cuboid { half_extents } => {
                    Some((placed.pose.translation.vector.z, half_extents))
                }
                _ => None,
            })
            .expect("the stick has a box blade");
        let [home_x, home_y] = config.scene.control_home_xy_m;
        let hit_point = Vector3::new(
            home_x - config.puck.radius_m - blade_half[0],
            home_y,
            HIT_BLADE_BOTTOM_Z_M + blade_half[2],
        );
        let velocity_limits = std::array::from_fn(|joint| robot.joint_limits()[joint].velocity);
        Self {
            robot,
            rest: config.scene.arm_rest_positions_rad,
            blade_offset_m,
            hit_point,
            velocity_limits,
        }
    }

    fn blade_centre(&self, positions: &JointVector) -> Vector3<f64> {
        let pose = self.robot.stick_pose(positions);
        pose.translation.vector + pose.rotation * Vector3::new(0.0, 0.0, self.blade_offset_m)
    }

    /// Tilt of the stick from pointing straight down, rad, positive with the blade behind
    /// the hands (toward -x).
    fn tilt(&self, positions: &JointVector) -> f64 {
        let along = self.robot.stick_pose(positions).rotation * Vector3::z();
        (-along.x).atan2(-along.z)
    }

    /// Hit pose: blade centre `raise` m above the hit point, stick tilted by `tilt` rad.
    fn hit_pose(&self, tilt: f64, raise: f64) -> Option<JointVector> {
        self.planar_pose(self.hit_point + Vector3::new(0.0, 0.0, raise), tilt)
    }

    /// Planar pose (A1, A3, A5, A7 at 0) with the blade centre at `point` and the stick tilted
    /// by `tilt` rad. Newton iterations on A2, A4, A6 from an elbow-up seed.
    fn planar_pose(&self, point: Vector3<f64>, tilt: f64) -> Option<JointVector> {
        let mut q: JointVector = [0.0, -1.75, 0.0, 1.3, 0.0, -0.2, 0.0];
        let pitch_joints = [1, 3, 5];
        let residual = |q: &JointVector| {
            let centre = self.blade_centre(q);
            Vector3::new(centre.x - point.x, centre.z - point.z, self.tilt(q) - tilt)
        };
        for _ in 0..50 {
            let r = residual(&q);
            if r.norm() < 1e-10 {
                let limits = self.robot.joint_limits();
                let within =
                    (0..JOINT_COUNT).all(|j| (limits[j].lower..=limits[j].upper).contains(&q[j]));
                return within.then_some(q);
            }
            let mut jacobian = Matrix3::zeros();
            for (column, &joint) in pitch_joints.iter().enumerate() {
                let mut shifted = q;
                shifted[joint] += 1e-7;
                jacobian.set_column(column, &((residual(&shifted) - r) / 1e-7));
            }
            let step = jacobian.lu().solve(&(-r))?;
            for (column, &joint) in pitch_joints.iter().enumerate() {
                q[joint] += step[column].clamp(-0.3, 0.3);
            }
        }
        None
    }

    /// Blade-centre velocity per unit joint velocity at `q` (columns: joints).
    fn blade_jacobian(&self, q: &JointVector) -> [Vector3<f64>; JOINT_COUNT] {
        let centre = self.blade_centre(q);
        std::array::from_fn(|joint| {
            let mut shifted = *q;
            shifted[joint] += 1e-7;
            (self.blade_centre(&shifted) - centre) / 1e-7
        })
    }

    /// Joint velocity within the limits that maximises the blade's forward (x) speed at `q`
    /// while its vertical speed is `rise` times the forward speed, using the pitch joints.
    /// Solved as a small linear program by enumerating vertices.
    fn fastest_direction(&self, q: &JointVector, rise: f64) -> Option<(JointVector, f64)> {
        let jacobian = self.blade_jacobian(q);
        // Constraint: sum_j (J_z - rise J_x)_j u_j = 0 over joints 1, 3, 5 with |u_j| <= limit_j.
        let pitch = [1, 3, 5];
        let constraint = |joint: usize| jacobian[joint].z - rise * jacobian[joint].x;
        let mut best: Option<(JointVector, f64)> = None;
        for (free_index, &free) in pitch.iter().enumerate() {
            let fixed: Vec<usize> = pitch
                .iter()
                .enumerate()
                .filter(|&(index, _)| index != free_index)
                .map(|(_, &joint)| joint)
                .collect();
            for signs in [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]] {
                let mut u = [0.0; JOINT_COUNT];
                for (&joint, sign) in fixed.iter().zip(signs) {
                    u[joint] = sign * self.velocity_limits[joint];
                }
                let rest_sum: f64 = fixed
                    .iter()
                    .map(|&joint| constraint(joint) * u[joint])
                    .sum();
                if constraint(free).abs() < 1e-12 {
                    continue;
                }
                u[free] = -rest_sum / constraint(free);
                if u[free].abs() > self.velocity_limits[free] {
                    continue;
                }
                let forward: f64 = (0..JOINT_COUNT)
                    .map(|joint| jacobian[joint].x * u[joint])
                    .sum();
                if best.as_ref().is_none_or(|(_, speed)| forward > *speed) {
                    best = Some((u, forward));
                }
            }
        }
        best
    }

    /// Rest pose -> backswing (minimum jerk) -> forward swing reaching `u` at `hit`
    /// (smoothstep velocity profile along the joint-space line through the hit) -> a short
    /// follow-through at constant velocity. Sampled at [`SAMPLE_RATE_HZ`].
    fn swing(&self, hit: &JointVector, u: &JointVector) -> Vec<(f64, JointVector)> {
        let back: JointVector = std::array::from_fn(|j| hit[j] - u[j] * FORWARD_SWING_S / 2.0);
        let backswing_s = (0..JOINT_COUNT)
            .map(|j| 1.875 * (back[j] - self.rest[j]).abs() / self.velocity_limits[j] * 1.1)
            .fold(0.8, f64::max);
        let step = 1.0 / SAMPLE_RATE_HZ;
        let backswing_samples = (backswing_s * SAMPLE_RATE_HZ).ceil() as usize;
        let backswing_s = backswing_samples as f64 * step;
        let forward_samples = (FORWARD_SWING_S * SAMPLE_RATE_HZ).round() as usize;
        let follow_samples = (FOLLOW_THROUGH_S * SAMPLE_RATE_HZ).round() as usize;
        let mut samples = Vec::new();
        for i in 0..=backswing_samples {
            let s = i as f64 / backswing_samples as f64;
            let blend = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            samples.push((
                i as f64 * step,
                std::array::from_fn(|j| self.rest[j] + blend * (back[j] - self.rest[j])),
            ));
        }
        for i in 1..=forward_samples {
            let tau = i as f64 / forward_samples as f64;
            let travelled = FORWARD_SWING_S * (tau.powi(3) - tau.powi(4) / 2.0);
            samples.push((
                backswing_s + i as f64 * step,
                std::array::from_fn(|j| back[j] + u[j] * travelled),
            ));
        }
        let hit_s = backswing_s + FORWARD_SWING_S;
        for i in 1..=follow_samples {
            let after = i as f64 * step;
            samples.push((
                hit_s + after,
                std::array::from_fn(|j| hit[j] + u[j] * after),
            ));
        }
        samples
    }
}

fn trajectory(samples: &[(f64, JointVector)]) -> Result<ArmTrajectory, robot_model::ModelError> {
    let times = samples.iter().map(|(time, _)| *time).collect();
    let positions: Vec<Vec<f64>> = samples.iter().map(|(_, q)| q.to_vec()).collect();
    ArmTrajectory::new(times, &positions, None)
}

fn measure(
    design: &SwingDesign,
    config: SimulatorConfig,
    robot: RobotModel,
) -> Result<(), Box<dyn std::error::Error>> {
    let target_start = config.scene.target_start_mean_xy_m;
    let zones = config.reward.clone();
    let mut world = HockeyWorld::new(config, robot)?;
    let mut strikes = Vec::new();
    for raise in [0.0, 0.004, 0.008] {
        for tilt_deg in (-20..=30).step_by(5) {
            let Some(hit) = design.hit_pose(f64::from(tilt_deg).to_radians(), raise) else {
                continue;
            };
            for rise in [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3] {
                let Some((u, blade_speed)) = design.fastest_direction(&hit, rise) else {
                    continue;
                };
                let samples = design.swing(&hit, &u);
                let Ok(strike) = trajectory(&samples) else {
                    continue;
                };
                world.reset_episode(target_start);
                let result = match world.strike(&strike) {
                    Ok(result) => result,
                    Err(error) => {
                        println!(
                            "raise {raise} tilt {tilt_deg:3} deg rise {rise:.2}: rejected: {error}"
                        );
                        continue;
                    }
                };
                let [x, y] = result.target_final_xy_m;
                let travel = (x - target_start[0]).hypot(y - target_start[1]);
                println!(
                    "raise {raise} tilt {tilt_deg:3} deg rise {rise:.2}: blade {blade_speed:.2} m/s \
                 (stick peak {:.2}), target travel {travel:.3} m, gap {:.3} m, floor stop {:?}",
                    result.peak_stick_speed_m_per_s, result.min_distance_m, result.floor_stop_s
                );
                strikes.push((travel, tilt_deg, rise, strike));
            }
        }
    }
    let demonstration = Demonstration::from_csv_file(&workspace_file("params/demonstration.csv"))?;
    world.reset_episode(target_start);
    let demonstrated = world.strike(demonstration.trajectory())?;
    println!(
        "demonstration: target puck from {:.3} to {:.3} m from the base, stick peak {:.2} m/s",
        zones.distance_from_base(target_start),
        zones.distance_from_base(demonstrated.target_final_xy_m),
        demonstrated.peak_stick_speed_m_per_s
    );
    strikes.sort_by(|a, b| b.0.total_cmp(&a.0));
    let Some((max_travel, tilt, rise, _)) = strikes.first() else {
        return Err("no strike could be simulated".into());
    };
    println!("maximum single-shot travel: {max_travel:.3} m (tilt {tilt} deg, rise {rise})");
    for start_x in [1.8, 1.9, 2.0, 2.1] {
        let best_final = strikes
            .iter()
            .take(5)
            .filter_map(|(_, _, _, strike)| {
                world.reset_episode([start_x, 0.0]);
                world.strike(strike).ok()
            })
            .map(|result| zones.distance_from_base(result.target_final_xy_m))
            .fold(0.0, f64::max);
        println!("target from {start_x:.1} m: pushed to at most {best_final:.3} m");
    }
    Ok(())
}

fn write_demonstration(
    design: &SwingDesign,
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let hit = design
        .hit_pose(DEMONSTRATION_TILT_RAD, 0.0)
        .ok_or("no hit pose for the demonstration tilt")?;
    let (fastest, speed) = design
        .fastest_direction(&hit, 0.0)
        .ok_or("no horizontal sweep direction")?;
    let u = fastest.map(|velocity| velocity * DEMONSTRATION_SPEED_FRACTION);
    let samples = design.swing(&hit, &u);
    let mut text = String::from("time_s");
    for joint in 1..=JOINT_COUNT {
        text.push_str(&format!(",lwr_joint_{joint}_rad"));
    }
    text.push('\n');
    for (time, q) in &samples {
        text.push_str(&format!("{time:.2}"));
        for value in q {
            text.push_str(&format!(",{value:.6}"));
        }
        text.push('\n');
    }
    std::fs::write(path, text)?;
    println!(
        "wrote {} samples to {}: blade {:.2} m/s at the hit, hit pose {hit:?}",
        samples.len(),
        path.display(),
        speed * DEMONSTRATION_SPEED_FRACTION
    );
    Ok(())
}
