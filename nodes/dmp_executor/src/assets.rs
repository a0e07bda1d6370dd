//! A [`StrikePlanner`] from the texts of a URDF and a demonstration CSV (feature `assets`). The
//! parsing is the robot_model crate's (`RobotModel`, `Demonstration`), the project's one URDF and
//! CSV reader; the planner itself takes plain numbers.

use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::{Demonstration, ModelError, RobotModel};

use crate::{DemonstrationSamples, DmpError, PlannerSettings, StrikePlanner};

/// Why the planner could not be built from its files.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AssetError {
    /// The URDF does not parse or has no usable chain to the stick.
    #[error("robot description: {0}")]
    Urdf(#[source] ModelError),
    /// The demonstration CSV does not parse.
    #[error("demonstration: {0}")]
    Demonstration(#[source] ModelError),
    /// The settings or the demonstration do not make a DMP.
    #[error("planner: {0}")]
    Planner(#[from] DmpError),
}

/// The demonstration's samples in the layout [`DemonstrationSamples`] wants (positions only).
pub fn demonstration_samples(demonstration: &Demonstration) -> DemonstrationSamples {
    let recorded = demonstration.trajectory();
    DemonstrationSamples::new(
        recorded.times().to_vec(),
        recorded.positions().iter().flatten().copied().collect(),
    )
}

impl StrikePlanner {
    /// The planner of a URDF text and a demonstration CSV text (header `time_s` and one column
    /// per joint), with the URDF's joint names in chain order (the order of omega).
    pub fn from_texts(
        settings: &PlannerSettings,
        urdf: &str,
        demonstration_csv: &str,
    ) -> Result<(Self, Vec<String>), AssetError> {
        let robot =
            RobotModel::from_urdf_str(urdf, DEFAULT_STICK_LINK).map_err(AssetError::Urdf)?;
        let demonstration =
            Demonstration::from_csv_str(demonstration_csv).map_err(AssetError::Demonstration)?;
        let planner = Self::new(
            settings,
            robot.joint_limits(),
            &demonstration_samples(&demonstration),
        )?;
        Ok((planner, robot.joint_names().map(str::to_owned).collect()))
    }

    /// The planner of the project's embedded URDF and demonstration (`robot_model::assets`).
    pub fn embedded(settings: &PlannerSettings) -> Result<(Self, Vec<String>), AssetError> {
        Self::from_texts(
            settings,
            robot_model::assets::URDF,
            robot_model::assets::DEMONSTRATION,
        )
    }
}
