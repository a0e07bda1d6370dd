//! The simulated arm behind the hardware seam [`TrajectoryArm`].

use robot_model::TrajectoryArm;
use robot_model::kinematics::JointVector;
use robot_model::trajectory::ArmTrajectory;

use crate::error::SimError;
use crate::world::HockeyWorld;

impl TrajectoryArm for HockeyWorld {
    type Error = SimError;

    /// The rest pose: between strikes the simulated arm is back at rest.
    fn joint_positions(&self) -> JointVector {
        self.rest_positions()
    }

    /// Runs a whole strike; its result is then [`HockeyWorld::last_strike`].
    fn execute(&mut self, trajectory: &ArmTrajectory) -> Result<(), SimError> {
        self.strike(trajectory).map(|_| ())
    }
}
