//! A demonstrated hitting motion, recorded as joint positions over time, the way a kinesthetic
//! demonstration on the LWR is recorded (arm in gravity compensation, joint positions logged at
//! a fixed rate).
//!
//! The file `params/demonstration.csv` has the header
//! `time_s,lwr_joint_1_rad,...,lwr_joint_7_rad` and one row per sample (100 Hz). Its motion:
//! from the rest pose the stick is drawn back and up (backswing), then swung forward and down
//! so that the blade sweeps the floor through the control puck's home toward the target puck's
//! mean position, and the recording stops just after the hit, while the arm still moves: the
//! final joint velocity is the DMP goal velocity. Executed as-is by the simulator, it shoots the
//! control puck into the target puck at its mean start.

use std::path::Path;

use crate::error::ModelError;
use crate::kinematics::{JOINT_COUNT, JointVector};
use crate::trajectory::ArmTrajectory;

/// Number of primitive parameters: goal positions and goal velocities of all joints.
pub const OMEGA_LEN: usize = 2 * JOINT_COUNT;

/// Name of the time column of a demonstration CSV file.
pub const TIME_COLUMN: &str = "time_s";

/// A recorded demonstration (positions only, as recorded).
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    trajectory: ArmTrajectory,
}

impl Demonstration {
    /// Reads a demonstration CSV file (format in the module docs).
    pub fn from_csv_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_csv_str(&text)
    }

    /// Parses demonstration CSV text: a header whose first column is [`TIME_COLUMN`] followed
    /// by [`JOINT_COUNT`] joint columns, then at least three rows of numbers.
    pub fn from_csv_str(text: &str) -> Result<Self, ModelError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty());
        let header_error =
            |line: usize, message: String| ModelError::Demonstration { line, message };
        let (header_index, header) = lines
            .next()
            .ok_or_else(|| header_error(1, "the file is empty".into()))?;
        let columns: Vec<&str> = header.split(',').map(str::trim).collect();
        if columns.len() != JOINT_COUNT + 1 || columns[0] != TIME_COLUMN {
            return Err(header_error(
                header_index + 1,
                format!("expected a header `{TIME_COLUMN}` and {JOINT_COUNT} joint columns"),
            ));
        }
        let mut times = Vec::new();
        let mut positions = Vec::new();
        for (index, line) in lines {
            let values = line
                .split(',')
                .map(|field| field.trim().parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|error| header_error(index + 1, format!("not a number: {error}")))?;
            if values.len() != JOINT_COUNT + 1 {
                return Err(header_error(
                    index + 1,
                    format!("expected {} values, got {}", JOINT_COUNT + 1, values.len()),
                ));
            }
            times.push(values[0]);
            positions.push(values[1..].to_vec());
        }
        if times.len() < 3 {
            return Err(header_error(
                header_index + 1,
                "needs at least three samples (the final velocity is a 3-point difference)".into(),
            ));
        }
        let trajectory = ArmTrajectory::new(times, &positions, None)?;
        Ok(Self { trajectory })
    }

    /// The recording as a trajectory (linearly interpolated between samples).
    pub fn trajectory(&self) -> &ArmTrajectory {
        &self.trajectory
    }

    /// The first sample: the rest pose the demonstration starts from, rad.
    pub fn start_positions(&self) -> JointVector {
        self.trajectory.positions()[0]
    }

    /// The last sample: the DMP goal positions, rad.
    pub fn final_positions(&self) -> JointVector {
        *self
            .trajectory
            .positions()
            .last()
            .unwrap_or_else(|| unreachable!("a demonstration has at least three samples"))
    }

    /// Joint velocities at the last sample, rad/s, by the second-order backward difference
    /// `(3 q[n] - 4 q[n-1] + q[n-2]) / (t[n] - t[n-2])` (exact for motions quadratic in time;
    /// assumes the last two sample intervals are equal, as in a fixed-rate recording).
    pub fn final_velocities(&self) -> JointVector {
        let times = self.trajectory.times();
        let positions = self.trajectory.positions();
        let n = times.len() - 1;
        let span = times[n] - times[n - 2];
        std::array::from_fn(|joint| {
            (3.0 * positions[n][joint] - 4.0 * positions[n - 1][joint] + positions[n - 2][joint])
                / span
        })
    }

    /// The demonstration's own primitive parameters omega: the 7 final joint positions (rad)
    /// followed by the 7 final joint velocities (rad/s).
    pub fn omega(&self) -> [f64; OMEGA_LEN] {
        let positions = self.final_positions();
        let velocities = self.final_velocities();
        std::array::from_fn(|index| {
            if index < JOINT_COUNT {
                positions[index]
            } else {
                velocities[index - JOINT_COUNT]
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "time_s,a1,a2,a3,a4,a5,a6,a7\n";

    #[test]
    fn omega_holds_final_positions_and_velocities() {
        // Joint 1 moves as q = t^2: at t = 0.2 s, q = 0.04 rad and dq/dt = 0.4 rad/s (the
        // 3-point difference is exact for quadratics).
        let mut text = String::from(HEADER);
        for step in 0..=2 {
            let time = 0.1 * f64::from(step);
            text.push_str(&format!("{time},{},0,0,0,0,0,0.5\n", time * time));
        }
        let demonstration = Demonstration::from_csv_str(&text).unwrap();
        let omega = demonstration.omega();
        assert!((omega[0] - 0.04).abs() < 1e-12);
        assert_eq!(omega[6], 0.5);
        assert!((omega[JOINT_COUNT] - 0.4).abs() < 1e-12);
        assert!(omega[JOINT_COUNT + 6].abs() < 1e-12);
        assert_eq!(demonstration.start_positions()[6], 0.5);
    }

    #[test]
    fn malformed_files_are_errors_with_line_numbers() {
        let short = format!("{HEADER}0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n");
        assert!(matches!(
            Demonstration::from_csv_str(&short),
            Err(ModelError::Demonstration { line: 3, .. })
        ));
        let words = format!("{HEADER}0,0,0,0,0,zero,0,0\n");
        assert!(matches!(
            Demonstration::from_csv_str(&words),
            Err(ModelError::Demonstration { line: 2, .. })
        ));
        assert!(matches!(
            Demonstration::from_csv_str("t,a1\n"),
            Err(ModelError::Demonstration { line: 1, .. })
        ));
        let too_few = format!("{HEADER}0,0,0,0,0,0,0,0\n");
        assert!(Demonstration::from_csv_str(&too_few).is_err());
        let backwards = format!("{HEADER}0,0,0,0,0,0,0,0\n0.2,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0\n");
        assert!(matches!(
            Demonstration::from_csv_str(&backwards),
            Err(ModelError::NonIncreasingTime { point: 2, .. })
        ));
    }
}
