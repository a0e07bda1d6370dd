//! `hockey exploration`: the task-space exploration of a strike, as the blade sees it, and the
//! learner parameters that give it (for a learner node started by hand, e.g. on a real arm).

use anyhow::Result;
use nalgebra::DMatrix;

use crate::exploration::{BLADE_STATE_LEN, TaskSpaceStd};
use crate::hockey::HockeyTask;

/// The flags of `hockey exploration`.
#[derive(clap::Args, Debug)]
pub struct ExplorationArgs {
    /// The per-joint exploration of the goal positions (rad): the paper's, and the metric of
    /// omega for the task-space one.
    #[arg(long, default_value_t = 0.05)]
    pub position_std: f64,
    /// The per-joint exploration of the goal velocities (rad/s).
    #[arg(long, default_value_t = 0.25)]
    pub velocity_std: f64,
    /// The task-space exploration.
    #[command(flatten)]
    pub task_space: TaskSpaceStd,
    /// Print the learner's `initial_std` and `initial_covariance` as a ROS 2 parameter file
    /// instead of the report.
    #[arg(long)]
    pub params: bool,
}

/// The blade's standard deviation per axis group (position, orientation, velocity, angular
/// velocity) under the covariance `omega` of omega, to first order through `sensitivity`.
fn blade_std(sensitivity: &DMatrix<f64>, omega: &DMatrix<f64>) -> [[f64; 3]; 4] {
    let blade = sensitivity * omega * sensitivity.transpose();
    let mut std = [[0.0; 3]; 4];
    for r in 0..BLADE_STATE_LEN {
        std[r / 3][r % 3] = blade[(r, r)].sqrt();
    }
    std
}

/// Runs `hockey exploration` as its flags say.
pub fn run(args: &ExplorationArgs) -> Result<()> {
    let mut task = HockeyTask::embedded()?;
    let per_joint = task.initial_policy(args.position_std, args.velocity_std);
    let sensitivity = task.demonstration_sensitivity(args.position_std, args.velocity_std)?;
    let policy = task.task_space_policy(
        &sensitivity,
        &args.task_space,
        args.position_std,
        args.velocity_std,
    )?;
    let covariance = policy.covariance_matrix()?;
    if args.params {
        // Shortest round-trip form, with a mantissa point so that every YAML reads a float.
        let float = |x: &f64| {
            let text = format!("{x:e}");
            match text.split_once('e') {
                Some((mantissa, exponent)) if !mantissa.contains('.') => {
                    format!("{mantissa}.0e{exponent}")
                }
                _ => text,
            }
        };
        let list = |v: &[f64]| v.iter().map(float).collect::<Vec<_>>().join(", ");
        println!(
            "# hockey exploration --position-std {} --velocity-std {} {} --params",
            args.position_std,
            args.velocity_std,
            args.task_space.flags()
        );
        println!("learner:\n  ros__parameters:");
        println!("    initial_std: [{}]", list(&policy.std));
        // One row of the (symmetric) matrix per line.
        let rows: Vec<String> = covariance
            .row_iter()
            .map(|row| list(&row.iter().copied().collect::<Vec<_>>()))
            .collect();
        println!(
            "    initial_covariance: [\n      {}]",
            rows.join(",\n      ")
        );
        return Ok(());
    }
    let s = &sensitivity.state;
    println!(
        "the demonstration's blade passes the control puck at t = {:.3} s: position ({:.3}, {:.3}, {:.3}) m, velocity ({:.2}, {:.2}, {:.2}) m/s",
        sensitivity.passing_time_s, s[0], s[1], s[2], s[6], s[7], s[8]
    );
    let diagonal = per_joint.covariance_matrix()?;
    let names = [
        "position (m)",
        "orientation (rad)",
        "velocity (m/s)",
        "angular velocity (rad/s)",
    ];
    for (label, omega_covariance) in [
        ("per-joint exploration", &diagonal),
        ("task-space exploration", &covariance),
    ] {
        println!("blade std per axis (x, y, z), first order, under the {label}:");
        for (name, std) in names
            .iter()
            .zip(blade_std(&sensitivity.matrix, omega_covariance))
        {
            println!("  {name:<26} {:.4} {:.4} {:.4}", std[0], std[1], std[2]);
        }
    }
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "per-joint std of omega, per-joint exploration: {}",
        list(&per_joint.std)
    );
    println!(
        "per-joint std of omega, task-space exploration: {}",
        list(&policy.std)
    );
    Ok(())
}
