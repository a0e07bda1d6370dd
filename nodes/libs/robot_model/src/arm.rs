//! The hardware seam: an arm that executes timed joint trajectories.

use crate::kinematics::JointVector;
use crate::trajectory::ArmTrajectory;

/// An arm that executes a timed joint trajectory and reports when it is done.
///
/// The simulator crate's `HockeyWorld` implements it in simulation; a ros2_control
/// joint_trajectory_controller client for a real KUKA LWR 4+ would implement it over DDS.
pub trait TrajectoryArm {
    /// What can go wrong while executing.
    type Error: std::error::Error;

    /// Joint positions now, rad, A1..A7.
    fn joint_positions(&self) -> JointVector;

    /// Executes `trajectory` (which starts at [`Self::joint_positions`]) and returns once the
    /// motion is finished.
    fn execute(&mut self, trajectory: &ArmTrajectory) -> Result<(), Self::Error>;
}
