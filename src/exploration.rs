//! Task-space exploration: the initial exploration of a strike given for the blade where the
//! demonstration's strike passes the control puck (its position, orientation, velocity and
//! angular velocity, in m, rad, m/s and rad/s), mapped into the 14 goal parameters through the
//! arm's kinematics and the strike planner.
//!
//! The map is the sensitivity M = d b / d omega of the blade's 12-D state b at the moment of
//! passing (central differences through the executor's planner and forward kinematics, so the
//! DMP's dynamics and the limits are in it). With S the per-joint exploration as the metric of
//! omega and M_s = M S, the covariance is S (M_s^+ D M_s^+T + nu^2 (I - M_s^+ M_s)) S: exactly D
//! on the blade to first order, and nu times the per-joint exploration in the two directions of
//! omega that do not move the blade at that moment.

use anyhow::{Context, Result, bail, ensure};
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};
use robot_model::kinematics::Shape;
use robot_model::{ArmTrajectory, RobotModel};
use serde::{Deserialize, Serialize};

use crate::hockey::{HockeyTask, OMEGA_LEN};

/// Length of the blade's state: position, orientation, velocity, angular velocity.
pub const BLADE_STATE_LEN: usize = 12;
/// Time step of the blade's motion where it is followed and differentiated, s.
const BLADE_STEP_S: f64 = 0.001;
/// Central-difference step in omega, in units of the per-joint exploration.
pub(crate) const SENSITIVITY_STEP: f64 = 1e-3;

/// The initial exploration of one strike on the blade: standard deviations per axis (x, y, z of
/// the world frame), one value for all three axes or three.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(deny_unknown_fields)]
pub struct TaskSpaceStd {
    /// Task-space exploration: the blade's position where it passes the puck, m (x, y, z, or
    /// one for all).
    #[arg(long = "blade-position-std", value_delimiter = ',', default_values_t = [0.01, 0.01, 0.002])]
    pub position_m: Vec<f64>,
    /// Task-space exploration: the blade's orientation, rad (about x, y, z, or one for all).
    #[arg(long = "blade-orientation-std", value_delimiter = ',', default_values_t = [0.01])]
    pub orientation_rad: Vec<f64>,
    /// Task-space exploration: the blade's velocity, m/s (x, y, z, or one for all).
    #[arg(long = "blade-velocity-std", value_delimiter = ',', default_values_t = [0.03, 0.05, 0.02])]
    pub velocity_m_per_s: Vec<f64>,
    /// Task-space exploration: the blade's angular velocity, rad/s (about x, y, z, or one for
    /// all).
    #[arg(
        long = "blade-angular-velocity-std",
        value_delimiter = ',',
        default_values_t = [0.05]
    )]
    pub angular_velocity_rad_per_s: Vec<f64>,
    /// Task-space exploration: the directions of omega that do not move the blade as it passes,
    /// in units of the per-joint exploration.
    #[arg(long = "null-space-std", default_value_t = 0.05)]
    pub null_space: f64,
}

impl Default for TaskSpaceStd {
    /// The flags' defaults, chosen on seeds 0-9 (docs/exploration.md): each axis alone costs
    /// the demonstration's strike at most a few hundredths of reward, where the per-joint
    /// exploration moves the blade 6 cm along and 3 cm up or down.
    fn default() -> Self {
        Self {
            position_m: vec![0.01, 0.01, 0.002],
            orientation_rad: vec![0.01],
            velocity_m_per_s: vec![0.03, 0.05, 0.02],
            angular_velocity_rad_per_s: vec![0.05],
            null_space: 0.05,
        }
    }
}

impl TaskSpaceStd {
    /// The flags and their values, in the order of the blade's state.
    fn groups(&self) -> [(&'static str, &[f64]); 4] {
        [
            ("--blade-position-std", &self.position_m),
            ("--blade-orientation-std", &self.orientation_rad),
            ("--blade-velocity-std", &self.velocity_m_per_s),
            (
                "--blade-angular-velocity-std",
                &self.angular_velocity_rad_per_s,
            ),
        ]
    }

    /// The standard deviation of each entry of the blade's state (checked first).
    pub fn per_entry(&self) -> Result<[f64; BLADE_STATE_LEN]> {
        self.validate()?;
        let mut std = [0.0; BLADE_STATE_LEN];
        for (group, (_, values)) in self.groups().into_iter().enumerate() {
            for axis in 0..3 {
                std[3 * group + axis] = values[axis.min(values.len() - 1)];
            }
        }
        Ok(std)
    }

    /// Checks that each flag has one or three values, every one finite and positive.
    pub fn validate(&self) -> Result<()> {
        for (name, values) in self.groups() {
            ensure!(
                values.len() == 1 || values.len() == 3,
                "{name} takes one value or three (x, y, z), got {}",
                values.len()
            );
            if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                bail!("{name} values must be finite numbers > 0, got {v}");
            }
        }
        ensure!(
            self.null_space.is_finite() && self.null_space > 0.0,
            "--null-space-std must be a finite number > 0, got {}",
            self.null_space
        );
        Ok(())
    }

    /// The flags that give this exploration, as a command line would spell them.
    pub fn flags(&self) -> String {
        let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        let mut flags: Vec<String> = self
            .groups()
            .iter()
            .map(|(name, values)| format!("{name} {}", list(values)))
            .collect();
        flags.push(format!("--null-space-std {}", self.null_space));
        flags.join(" ")
    }
}

/// The blade's state where a strike passes the control puck's home, and its sensitivity to omega.
#[derive(Debug, Clone)]
pub struct BladeSensitivity {
    /// When the blade's centre passes closest to the control puck's home (horizontally), s.
    pub passing_time_s: f64,
    /// The blade's state then: position (m), orientation (rotation vector from the reference
    /// orientation, rad), velocity (m/s), angular velocity (rad/s), in the world frame.
    pub state: [f64; BLADE_STATE_LEN],
    /// The stick's pose then: the reference of the orientation.
    pub reference: Isometry3<f64>,
    /// d state / d omega: 12 x 14.
    pub matrix: DMatrix<f64>,
}

/// The blade: the stick link's box, whose centre is followed (in the stick link's frame).
pub fn blade_centre(robot: &RobotModel) -> Result<Point3<f64>> {
    robot
        .stick_shapes()
        .iter()
        .find(|s| matches!(s.shape, Shape::Cuboid { .. }))
        .map(|s| Point3::from(s.pose.translation.vector))
        .context("the stick link has no box (the blade) among its collision shapes")
}

/// The blade's state at time `t` of `trajectory`, its orientation relative to `reference`.
pub fn blade_state(
    robot: &RobotModel,
    trajectory: &ArmTrajectory,
    centre: Point3<f64>,
    reference: &Isometry3<f64>,
    t: f64,
) -> [f64; BLADE_STATE_LEN] {
    let pose = |t: f64| robot.stick_pose(&trajectory.position_at(t));
    let (before, now, after) = (pose(t - BLADE_STEP_S), pose(t), pose(t + BLADE_STEP_S));
    let position = now * centre;
    let orientation = (now.rotation * reference.rotation.inverse()).scaled_axis();
    let velocity = (after * centre - before * centre) / (2.0 * BLADE_STEP_S);
    let angular: Vector3<f64> =
        (after.rotation * before.rotation.inverse()).scaled_axis() / (2.0 * BLADE_STEP_S);
    let mut state = [0.0; BLADE_STATE_LEN];
    for (axis, v) in [position.coords, orientation, velocity, angular]
        .iter()
        .enumerate()
    {
        state[3 * axis..3 * axis + 3].copy_from_slice(v.as_slice());
    }
    state
}

/// When the blade's centre passes closest (horizontally) to `home` along `trajectory`, s.
fn passing_time(
    robot: &RobotModel,
    trajectory: &ArmTrajectory,
    centre: Point3<f64>,
    home: [f64; 2],
) -> f64 {
    let steps = (trajectory.duration() / BLADE_STEP_S).ceil() as usize;
    (1..steps)
        .map(|i| {
            let t = i as f64 * BLADE_STEP_S;
            let c = robot.stick_pose(&trajectory.position_at(t)) * centre;
            (t, (c.x - home[0]).hypot(c.y - home[1]))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0.0, |(t, _)| t)
}

/// The blade's state where the strike of `omega` passes the control puck, and its sensitivity
/// to omega by central differences of `step` (per entry of omega) through the planner.
pub fn blade_sensitivity(
    task: &mut HockeyTask,
    omega: &[f64],
    step: &[f64],
) -> Result<BladeSensitivity> {
    ensure!(
        omega.len() == OMEGA_LEN && step.len() == OMEGA_LEN,
        "omega and its steps need {OMEGA_LEN} values each"
    );
    let robot = task.world().robot().clone();
    let centre = blade_centre(&robot)?;
    let home = task.world().config().scene.control_home_xy_m;
    let (trajectory, _) = task.strike_trajectory(omega)?;
    let passing_time_s = passing_time(&robot, &trajectory, centre, home);
    let reference = robot.stick_pose(&trajectory.position_at(passing_time_s));
    let state = blade_state(&robot, &trajectory, centre, &reference, passing_time_s);
    let mut matrix = DMatrix::zeros(BLADE_STATE_LEN, OMEGA_LEN);
    for j in 0..OMEGA_LEN {
        let mut moved = |sign: f64| -> Result<[f64; BLADE_STATE_LEN]> {
            let mut omega = omega.to_vec();
            omega[j] += sign * step[j];
            let (trajectory, _) = task.strike_trajectory(&omega)?;
            Ok(blade_state(
                &robot,
                &trajectory,
                centre,
                &reference,
                passing_time_s,
            ))
        };
        let (plus, minus) = (moved(1.0)?, moved(-1.0)?);
        for r in 0..BLADE_STATE_LEN {
            matrix[(r, j)] = (plus[r] - minus[r]) / (2.0 * step[j]);
        }
    }
    Ok(BladeSensitivity {
        passing_time_s,
        state,
        reference,
        matrix,
    })
}

/// The covariance of omega that gives the blade `std` (to first order) through `sensitivity`,
/// the per-joint exploration `joint_std` as the metric (see the module's doc).
pub fn task_space_covariance(
    sensitivity: &DMatrix<f64>,
    std: &TaskSpaceStd,
    joint_std: &[f64],
) -> Result<DMatrix<f64>> {
    let per_entry = std.per_entry()?;
    let d = sensitivity.ncols();
    ensure!(
        joint_std.len() == d,
        "{d} per-joint exploration values needed"
    );
    let scale = DMatrix::from_diagonal(&DVector::from_column_slice(joint_std));
    let scaled = sensitivity * &scale;
    let gram_inverse = (&scaled * scaled.transpose())
        .try_inverse()
        .context("the blade's state is not controllable from omega (singular sensitivity)")?;
    let pseudo_inverse = scaled.transpose() * gram_inverse;
    let task = DMatrix::from_diagonal(&DVector::from_iterator(
        BLADE_STATE_LEN,
        per_entry.iter().map(|s| s * s),
    ));
    let null_space = DMatrix::identity(d, d) - &pseudo_inverse * &scaled;
    let inner =
        &pseudo_inverse * task * pseudo_inverse.transpose() + null_space * std.null_space.powi(2);
    let covariance = &scale * inner * &scale;
    // Symmetric to the last bit, as the learner checks it.
    Ok((&covariance + covariance.transpose()) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_covariance_gives_the_blade_the_stated_std_through_the_sensitivity() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let sensitivity = DMatrix::from_fn(BLADE_STATE_LEN, OMEGA_LEN, |_, _| {
            rng.random_range(-1.0..1.0)
        });
        let std = TaskSpaceStd {
            position_m: vec![0.02, 0.01, 0.003],
            orientation_rad: vec![0.05],
            velocity_m_per_s: vec![0.3, 0.2, 0.1],
            angular_velocity_rad_per_s: vec![0.4],
            null_space: 0.2,
        };
        let joint_std = [0.05; OMEGA_LEN];
        let covariance = task_space_covariance(&sensitivity, &std, &joint_std).unwrap();
        let blade = &sensitivity * &covariance * sensitivity.transpose();
        let wanted = std.per_entry().unwrap();
        for r in 0..BLADE_STATE_LEN {
            for c in 0..BLADE_STATE_LEN {
                let expected = if r == c { wanted[r] * wanted[r] } else { 0.0 };
                assert!(
                    (blade[(r, c)] - expected).abs() < 1e-12,
                    "({r}, {c}): {}",
                    blade[(r, c)]
                );
            }
        }
        // Positive definite: the null space explores too.
        assert!(covariance.clone().cholesky().is_some());
        assert_eq!(covariance, covariance.transpose());
    }

    #[test]
    fn the_flags_default_to_the_default() {
        #[derive(clap::Parser)]
        struct Flags {
            #[command(flatten)]
            std: TaskSpaceStd,
        }
        let parsed = <Flags as clap::Parser>::parse_from(["hockey"]);
        assert_eq!(parsed.std, TaskSpaceStd::default());
    }

    #[test]
    fn bad_task_space_values_are_named() {
        let mut std = TaskSpaceStd {
            position_m: vec![0.01, 0.02],
            orientation_rad: vec![0.02],
            velocity_m_per_s: vec![0.1],
            angular_velocity_rad_per_s: vec![0.2],
            null_space: 0.1,
        };
        let e = std.validate().unwrap_err().to_string();
        assert!(
            e.contains("--blade-position-std takes one value or three"),
            "{e}"
        );
        std.position_m = vec![0.01];
        std.velocity_m_per_s = vec![f64::NAN];
        let e = std.validate().unwrap_err().to_string();
        assert!(e.contains("--blade-velocity-std"), "{e}");
        std.velocity_m_per_s = vec![0.1];
        std.null_space = 0.0;
        let e = std.validate().unwrap_err().to_string();
        assert!(e.contains("--null-space-std"), "{e}");
    }
}
