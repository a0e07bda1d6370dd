//! Physical parameters of the hockey world, every one with its unit in its name.
//!
//! The file format is a ROS 2 parameter YAML file, read with `ros_config` exactly as the nodes
//! read theirs: the parameters of the node `/simulator` (its section `simulator:` or
//! `/simulator:`, and the wildcard sections such as `/**` that match it) are merged and
//! deserialised, other nodes' sections are skipped. A key that is no parameter here is an
//! error that names it with the file and line it came from; a value out of its physical range
//! is one of [`SimulatorConfig::validate`]. `params/simulator.yaml` holds the calibrated values.
//!
//! The `simulator` node reads the same keys from its effective parameters (its embedded
//! defaults, `--params-file` and `-p`), as [`crate::node::Config`].

use std::path::Path;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use ros_config::{NodeParams, ParamFile};
use serde::{Deserialize, Serialize};

use robot_model::kinematics::JointVector;
use robot_model::reward::RewardZones;
use robot_model::{ModelError, PlayArea};

use crate::error::SimError;

/// The play area under its earlier name in this crate (robot_model's one [`PlayArea`]).
pub use robot_model::PlayArea as AreaConfig;

/// The ROS 2 node name whose parameter section holds this configuration.
pub const NODE_NAME: &str = "simulator";

/// The fully qualified name of that node, whose parameters [`SimulatorConfig::from_ros_yaml`]
/// reads.
pub const NODE_FQN: &str = "/simulator";

/// How [`SimulatorConfig::from_ros_yaml`] labels its text in messages (`LABEL:line: ...`).
pub const TEXT_LABEL: &str = "parameter YAML";

/// All physical parameters of the simulated hockey world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulatorConfig {
    /// Integration settings.
    pub physics: PhysicsConfig,
    /// The two pucks (identical).
    pub puck: PuckConfig,
    /// Friction and restitution per pair of materials.
    pub contacts: ContactConfig,
    /// Where things are.
    pub scene: SceneConfig,
    /// When a strike ends and how it is recorded.
    pub strike: StrikeConfig,
    /// The reward zones (pure geometry; nothing in the physics sees them).
    pub reward: RewardZones,
}

/// Integration settings of the rigid-body solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Physics steps per simulated second, Hz (240: a blade at a few m/s does not tunnel
    /// through a 25 mm puck, 60 would).
    pub rate_hz: f64,
    /// Gravitational acceleration, m/s^2, pointing down (-z).
    pub gravity_m_per_s2: f64,
    /// Constraint-solver iterations per step.
    pub solver_iterations: u32,
}

/// A puck: an upright cylinder that slides on the floor, tilt locked, yaw free.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PuckConfig {
    /// Radius, m (ice-hockey puck: 0.038).
    pub radius_m: f64,
    /// Height, m (ice-hockey puck: 0.025).
    pub height_m: f64,
    /// Mass, kg (ice-hockey puck: 0.16).
    pub mass_kg: f64,
}

/// Coulomb friction coefficient and restitution of one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactPair {
    /// Coulomb friction coefficient (dimensionless).
    pub friction: f64,
    /// Coefficient of restitution (dimensionless, 0..1).
    pub restitution: f64,
}

/// Contact properties of every pair of materials that can touch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Puck sliding on the floor: the friction sets the slide distance v^2 / (2 mu g).
    pub puck_floor: ContactPair,
    /// Puck against puck (both coefficients must be positive).
    pub puck_puck: ContactPair,
    /// Puck against the stick's blade or shaft.
    pub puck_stick: ContactPair,
    /// Puck against static scene shapes (the robot base).
    pub puck_scene: ContactPair,
}

/// Placement of the pucks and the play area, in the world frame (z up, the robot base at the
/// origin, x toward the zones, the floor at z = 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// Where the control puck is put before every strike, m.
    pub control_home_xy_m: [f64; 2],
    /// Mean start position of the target puck, m.
    pub target_start_mean_xy_m: [f64; 2],
    /// Standard deviation of the target start per axis, m.
    pub target_start_std_dev_m: f64,
    /// The play area; a puck whose centre leaves it is out of play.
    pub area: PlayArea,
    /// Joint positions of the arm between strikes, rad (A1..A7); every strike's trajectory
    /// starts here, and the arm is back here after every strike.
    pub arm_rest_positions_rad: JointVector,
}

impl SceneConfig {
    /// The target puck's start drawn from a seed (what a `ResetPuck` request with `sample`
    /// carries): the mean plus N(0, std dev) per axis from `ChaCha8Rng::seed_from_u64(seed)`,
    /// so the same seed gives the same start in process, in the simulator node and at the
    /// operator's prompt on a real robot.
    pub fn target_start_from_seed(&self, seed: u64) -> [f64; 2] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let [x, y] = self.target_start_mean_xy_m;
        match Normal::new(0.0, self.target_start_std_dev_m) {
            Ok(noise) => [x + noise.sample(&mut rng), y + noise.sample(&mut rng)],
            // A negative or NaN spread is refused by validation; none is drawn here.
            Err(_) => [x, y],
        }
    }
}

/// When a strike ends and how its puck paths are sampled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrikeConfig {
    /// A puck slower than this is at rest, m/s.
    pub rest_speed_m_per_s: f64,
    /// A strike is cut off after this much simulated time, s.
    pub max_duration_s: f64,
    /// Puck positions are recorded this often, Hz.
    pub path_sample_rate_hz: f64,
    /// If a commanded pose would push the stick deeper than this into the floor, m, the arm
    /// stops where it is for the rest of the strike (as a real arm's collision detection
    /// would): the simulated floor cannot stop a kinematic stick by itself.
    pub floor_stop_depth_m: f64,
    /// Speed limit of the stick, m/s, enforced like a robot safety controller's Cartesian
    /// speed monitoring with path-preserving slow-down: where the commanded motion would move
    /// any point of the stick faster, the arm follows the same path more slowly. This bounds
    /// the hardest possible shot, whatever the joint-space motion.
    pub max_stick_speed_m_per_s: f64,
}

impl SimulatorConfig {
    /// Reads a ROS 2 parameter YAML file (see the module docs); messages name it by `path`.
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_param_file(&ParamFile::parse(path.display().to_string(), &text)?)
    }

    /// The configuration of another node's `world_params_file` parameter: that file, or the
    /// embedded `params/simulator.yaml` (what the simulator node runs on by default) for `""`.
    pub fn from_world_params_file(world_params_file: &str) -> Result<Self, SimError> {
        if world_params_file.is_empty() {
            Self::from_ros_yaml(crate::assets::SIMULATOR_PARAMS)
        } else {
            Self::from_file(Path::new(world_params_file))
        }
    }

    /// Parses ROS 2 parameter YAML text (see the module docs) and validates the values;
    /// messages name the text [`TEXT_LABEL`].
    pub fn from_ros_yaml(text: &str) -> Result<Self, SimError> {
        Self::from_param_file(&ParamFile::parse(TEXT_LABEL, text)?)
    }

    /// The configuration from one node's effective parameters (e.g. [`NodeParams::load`] with
    /// `-p` rules), validated. Every parameter must be one of this struct's: a node's own keys
    /// are errors here (the `simulator` node reads them into [`crate::node::Config`]).
    pub fn from_params(params: &NodeParams) -> Result<Self, SimError> {
        let config: Self = params.deserialize()?;
        config.validate()?;
        Ok(config)
    }

    /// The `/simulator` parameters of one file.
    fn from_param_file(file: &ParamFile) -> Result<Self, SimError> {
        let params = NodeParams::resolve(NODE_FQN, std::slice::from_ref(file), &[]);
        if params.iter().next().is_none() {
            let sections: Vec<&str> = file.section_names().collect();
            return Err(SimError::NoSimulatorSection {
                file: file.path().to_owned(),
                sections: if sections.is_empty() {
                    "none".to_owned()
                } else {
                    sections.join(", ")
                },
            });
        }
        Self::from_params(&params)
    }

    /// Checks every value against its physical range.
    pub fn validate(&self) -> Result<(), SimError> {
        fn check(
            key: &'static str,
            value: f64,
            ok: bool,
            reason: &'static str,
        ) -> Result<(), SimError> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ModelError::ConfigValue { key, value, reason }.into())
            }
        }
        fn positive(key: &'static str, value: f64) -> Result<(), SimError> {
            check(key, value, value > 0.0, "must be positive")
        }
        fn contact(
            friction_key: &'static str,
            restitution_key: &'static str,
            pair: &ContactPair,
        ) -> Result<(), SimError> {
            check(
                friction_key,
                pair.friction,
                pair.friction >= 0.0,
                "must not be negative",
            )?;
            check(
                restitution_key,
                pair.restitution,
                (0.0..=1.0).contains(&pair.restitution),
                "must be within 0..1",
            )
        }
        positive("physics.rate_hz", self.physics.rate_hz)?;
        check(
            "physics.gravity_m_per_s2",
            self.physics.gravity_m_per_s2,
            self.physics.gravity_m_per_s2 >= 0.0,
            "must not be negative",
        )?;
        check(
            "physics.solver_iterations",
            f64::from(self.physics.solver_iterations),
            self.physics.solver_iterations > 0,
            "must be positive",
        )?;
        positive("puck.radius_m", self.puck.radius_m)?;
        positive("puck.height_m", self.puck.height_m)?;
        positive("puck.mass_kg", self.puck.mass_kg)?;
        let contacts = &self.contacts;
        contact(
            "contacts.puck_floor.friction",
            "contacts.puck_floor.restitution",
            &contacts.puck_floor,
        )?;
        contact(
            "contacts.puck_puck.friction",
            "contacts.puck_puck.restitution",
            &contacts.puck_puck,
        )?;
        positive("contacts.puck_puck.friction", contacts.puck_puck.friction)?;
        positive(
            "contacts.puck_puck.restitution",
            contacts.puck_puck.restitution,
        )?;
        contact(
            "contacts.puck_stick.friction",
            "contacts.puck_stick.restitution",
            &contacts.puck_stick,
        )?;
        contact(
            "contacts.puck_scene.friction",
            "contacts.puck_scene.restitution",
            &contacts.puck_scene,
        )?;
        let scene = &self.scene;
        check(
            "scene.target_start_std_dev_m",
            scene.target_start_std_dev_m,
            scene.target_start_std_dev_m >= 0.0,
            "must not be negative",
        )?;
        let area = &scene.area;
        check(
            "scene.area.x_max_m",
            area.x_max_m,
            area.x_max_m > area.x_min_m,
            "must exceed x_min_m",
        )?;
        check(
            "scene.area.y_max_m",
            area.y_max_m,
            area.y_max_m > area.y_min_m,
            "must exceed y_min_m",
        )?;
        check(
            "scene.control_home_xy_m",
            scene.control_home_xy_m[0],
            area.contains(scene.control_home_xy_m),
            "must lie inside scene.area",
        )?;
        check(
            "scene.target_start_mean_xy_m",
            scene.target_start_mean_xy_m[0],
            area.contains(scene.target_start_mean_xy_m),
            "must lie inside scene.area",
        )?;
        positive("strike.rest_speed_m_per_s", self.strike.rest_speed_m_per_s)?;
        positive("strike.max_duration_s", self.strike.max_duration_s)?;
        positive(
            "strike.path_sample_rate_hz",
            self.strike.path_sample_rate_hz,
        )?;
        positive(
            "strike.max_stick_speed_m_per_s",
            self.strike.max_stick_speed_m_per_s,
        )?;
        check(
            "strike.floor_stop_depth_m",
            self.strike.floor_stop_depth_m,
            self.strike.floor_stop_depth_m >= 0.0,
            "must not be negative",
        )?;
        self.reward.validate().map_err(SimError::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params_text() -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/simulator.yaml");
        std::fs::read_to_string(path).expect("params/simulator.yaml is readable")
    }

    #[test]
    fn the_shipped_params_file_parses() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/simulator.yaml");
        let config = SimulatorConfig::from_file(&path).expect("params/simulator.yaml is valid");
        assert_eq!(config.physics.rate_hz, 240.0);
        assert_eq!(config.puck.radius_m, 0.038);
        assert_eq!(config.reward.edges_m, [1.4, 1.8, 2.2, 2.6]);
    }

    /// The 1-based line of the first line of `text` that contains `what`.
    fn line_of(text: &str, what: &str) -> usize {
        1 + text
            .lines()
            .position(|l| l.contains(what))
            .expect("in the text")
    }

    #[test]
    fn unknown_keys_are_rejected_by_name_file_and_line() {
        let text = params_text().replace("rest_speed_m_per_s:", "rest_sped_m_per_s:");
        let message = SimulatorConfig::from_ros_yaml(&text)
            .unwrap_err()
            .to_string();
        let line = line_of(&text, "rest_sped_m_per_s");
        let at = format!(
            "{TEXT_LABEL}:{line}: /simulator: unknown parameter 'strike.rest_sped_m_per_s'"
        );
        assert!(message.contains(&at), "{message}");
        let text = params_text().replace(
            "  ros__parameters:\n",
            "  ros__parameters:\n    colour: red\n",
        );
        let message = SimulatorConfig::from_ros_yaml(&text)
            .unwrap_err()
            .to_string();
        let line = line_of(&text, "colour");
        assert!(
            message.contains(&format!(
                "{TEXT_LABEL}:{line}: /simulator: unknown parameter 'colour'"
            )),
            "{message}"
        );
    }

    #[test]
    fn a_file_is_named_by_its_path() {
        let dir = std::env::temp_dir().join(format!("simulator-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("simulator.yaml");
        let text = params_text().replace("mass_kg: 0.16", "mass_kg: heavy");
        std::fs::write(&path, &text).unwrap();
        let message = SimulatorConfig::from_file(&path).unwrap_err().to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        let at = format!(
            "{}:{}: /simulator: parameter 'puck.mass_kg': expected f64",
            path.display(),
            line_of(&text, "mass_kg")
        );
        assert!(message.contains(&at), "{message}");
    }

    #[test]
    fn other_nodes_sections_are_skipped() {
        let text = format!(
            "learner:\n  ros__parameters:\n    seed: 3\n{}",
            params_text()
        )
        .replace("simulator:", "/simulator:");
        assert!(SimulatorConfig::from_ros_yaml(&text).is_ok());
        let message = SimulatorConfig::from_ros_yaml("learner:\n  ros__parameters: {}\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            format!(
                "{TEXT_LABEL}: no parameters for node /simulator (the file's node sections: \
                 /learner); they go under `simulator: ros__parameters:`"
            )
        );
    }

    /// As for every node: `/**` sections apply, and `use_sim_time` is always accepted.
    #[test]
    fn wildcard_sections_apply() {
        let text = format!(
            "/**:\n  ros__parameters:\n    use_sim_time: true\n    puck: {{mass_kg: 0.2}}\n{}",
            params_text().replace("      mass_kg: 0.16\n", "")
        );
        let config = SimulatorConfig::from_ros_yaml(&text).unwrap();
        assert_eq!(config.puck.mass_kg, 0.2);
    }

    #[test]
    fn out_of_range_values_are_rejected() {
        let text = params_text().replace("mass_kg: 0.16", "mass_kg: -0.16");
        assert!(matches!(
            SimulatorConfig::from_ros_yaml(&text),
            Err(SimError::Model(ModelError::ConfigValue {
                key: "puck.mass_kg",
                ..
            }))
        ));
    }
}
