//! The state publisher's logic without DDS: its parameters ([`Config`]) and
//! [`StatePublisher`], which turns a `sensor_msgs/JointState` into the `tf2_msgs/TFMessage` of
//! the URDF's moving joints and knows the static transforms and the robot description.
//!
//! Rules (see [`StatePublisher::on_joint_state`]), as `robot_state_publisher` has them:
//! - each moving joint of the URDF named in the joint state gives one transform, parent link
//!   -> child link, stamped with the joint state's stamp; names the URDF does not know are
//!   ignored;
//! - a joint state that fails validation (lengths, NaN, duplicate names), that has no
//!   positions or names no joint of the URDF is a [`JointStateProblem`], never a panic;
//! - a joint state with the stamp of the last one published gives nothing (tf2 drops a
//!   transform repeated at the same time with a `TF_REPEATED_DATA` warning; the simulator
//!   repeats its resting state while idle).

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::std_msgs::{Header, String as StringMsg};
use hockey_msgs::tf2_msgs::TFMessage;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use robot_model::ModelError;
use robot_model::camera::{
    DEFAULT_CAMERA_ORIENTATION_XYZW, DEFAULT_CAMERA_POSITION_M, OPTICAL_FRAME_ID,
};
use robot_model::kinematics::{DEFAULT_STICK_LINK, JOINT_COUNT, JointVector, RobotModel};
use serde::Deserialize;

/// Parameters the node cannot run with (the message names the parameter).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The URDF does not load into the robot model.
    #[error("robot description: {0}")]
    Model(#[from] ModelError),
    /// A camera pose that is not finite, or no rotation.
    #[error("{0} must be finite (and the quaternion non-zero)")]
    Camera(&'static str),
    /// A frame name that is empty.
    #[error("{0} must not be empty")]
    EmptyFrame(&'static str),
}

/// Why a joint state gave no transforms.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum JointStateProblem {
    /// The message is malformed.
    #[error("joint state refused: {0}")]
    Invalid(#[from] hockey_msgs::ValidationError),
    /// No positions.
    #[error("joint state has no positions")]
    NoPositions,
    /// None of the names is a moving joint of the URDF.
    #[error("joint state names no joint of the robot description ({0:?})")]
    NoKnownJoint(Vec<String>),
}

/// The depth camera's frame on `/tf_static`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraFrameConfig {
    /// The optical frame's name (as the depth images' `frame_id`).
    pub frame_id: String,
    /// Position in the URDF's root frame, m.
    pub position_m: [f64; 3],
    /// Orientation (quaternion x, y, z, w; normalised here) in the root frame.
    pub orientation_xyzw: [f64; 4],
}

impl Default for CameraFrameConfig {
    fn default() -> Self {
        Self {
            frame_id: OPTICAL_FRAME_ID.to_owned(),
            position_m: DEFAULT_CAMERA_POSITION_M,
            orientation_xyzw: DEFAULT_CAMERA_ORIENTATION_XYZW,
        }
    }
}

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "state_publisher";
/// `params/state_publisher.yaml`, compiled in: the node's defaults, below every `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/state_publisher.yaml");

/// The node's parameters (`params/state_publisher.yaml`; all optional, unknown keys rejected).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// URDF path; empty: the embedded `urdf/lwr4plus_hockey.urdf`.
    pub robot_description_file: String,
    /// The link whose collision shapes are the stick (where `robot_model`'s chain ends).
    pub stick_link: String,
    /// A frame published as the root frame itself (identity); empty: none.
    pub base_frame_alias: String,
    /// The depth camera's optical frame.
    pub camera: CameraFrameConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            robot_description_file: String::new(),
            stick_link: DEFAULT_STICK_LINK.to_owned(),
            base_frame_alias: "base_link".to_owned(),
            camera: CameraFrameConfig::default(),
        }
    }
}

/// A pose as a `geometry_msgs/Transform`.
pub fn transform(pose: &Isometry3<f64>) -> Transform {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    Transform {
        translation: Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        rotation: Quaternion {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        },
    }
}

fn stamped(stamp: Time, parent: &str, child: &str, pose: &Isometry3<f64>) -> TransformStamped {
    TransformStamped {
        header: Header {
            stamp,
            frame_id: parent.to_owned(),
        },
        child_frame_id: child.to_owned(),
        transform: transform(pose),
    }
}

/// Joint states in, transforms out (see the module docs).
#[derive(Debug, Clone)]
pub struct StatePublisher {
    model: RobotModel,
    description: String,
    config: Config,
    camera_pose: Isometry3<f64>,
    last_stamp: Option<Time>,
}

impl StatePublisher {
    /// The publisher of the URDF `description` (published verbatim on `/robot_description`).
    pub fn new(description: String, config: Config) -> Result<Self, ConfigError> {
        let model = RobotModel::from_urdf_str(&description, &config.stick_link)?;
        let camera = &config.camera;
        if camera.frame_id.is_empty() {
            return Err(ConfigError::EmptyFrame("camera.frame_id"));
        }
        let [x, y, z] = camera.position_m;
        let [qx, qy, qz, qw] = camera.orientation_xyzw;
        let finite = [x, y, z, qx, qy, qz, qw].iter().all(|v| v.is_finite());
        let rotation = nalgebra::Quaternion::new(qw, qx, qy, qz);
        if !finite || rotation.norm() < 1e-9 {
            return Err(ConfigError::Camera(
                "camera.position_m and camera.orientation_xyzw",
            ));
        }
        let camera_pose = Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(rotation),
        );
        Ok(Self {
            model,
            description,
            config,
            camera_pose,
            last_stamp: None,
        })
    }

    /// The robot model the transforms come from.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The `/robot_description` message: the URDF text as given.
    pub fn robot_description(&self) -> StringMsg {
        StringMsg {
            data: self.description.clone(),
        }
    }

    /// The `/tf_static` message: every fixed joint of the URDF, then the camera's optical frame
    /// and the base frame alias in the root frame, all stamped `stamp`.
    pub fn static_transforms(&self, stamp: Time) -> TFMessage {
        let zero = [0.0; JOINT_COUNT];
        let mut transforms: Vec<TransformStamped> = self
            .model
            .tree_joints()
            .iter()
            .filter(|joint| joint.is_fixed())
            .map(|joint| stamped(stamp, &joint.parent, &joint.child, &joint.child_pose(&zero)))
            .collect();
        let root = self.model.root_link();
        transforms.push(stamped(
            stamp,
            root,
            &self.config.camera.frame_id,
            &self.camera_pose,
        ));
        if !self.config.base_frame_alias.is_empty() {
            transforms.push(stamped(
                stamp,
                root,
                &self.config.base_frame_alias,
                &Isometry3::identity(),
            ));
        }
        TFMessage { transforms }
    }

    /// The `/tf` message of a joint state: `Ok(None)` for a repeat of the last stamp.
    pub fn on_joint_state(
        &mut self,
        state: &JointState,
    ) -> Result<Option<TFMessage>, JointStateProblem> {
        state.validate()?;
        if state.position.is_empty() {
            return Err(JointStateProblem::NoPositions);
        }
        let mut positions: JointVector = [0.0; JOINT_COUNT];
        let mut given = [false; JOINT_COUNT];
        for (name, &position) in state.name.iter().zip(&state.position) {
            if let Some(index) = self
                .model
                .joint_names()
                .position(|joint| joint == name.as_str())
            {
                positions[index] = position;
                given[index] = true;
            }
        }
        if !given.iter().any(|&g| g) {
            return Err(JointStateProblem::NoKnownJoint(state.name.clone()));
        }
        let stamp = state.header.stamp;
        if self.last_stamp == Some(stamp) {
            return Ok(None);
        }
        self.last_stamp = Some(stamp);
        let transforms = self
            .model
            .tree_joints()
            .iter()
            .filter(|joint| joint.joint_index().is_some_and(|index| given[index]))
            .map(|joint| {
                stamped(
                    stamp,
                    &joint.parent,
                    &joint.child,
                    &joint.child_pose(&positions),
                )
            })
            .collect();
        Ok(Some(TFMessage { transforms }))
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use robot_model::assets::URDF;

    use super::*;

    fn publisher() -> StatePublisher {
        StatePublisher::new(URDF.to_owned(), Config::default()).expect("the URDF loads")
    }

    fn joint_state(stamp: Time, positions: &JointVector) -> JointState {
        JointState {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            name: (1..=7).map(|i| format!("lwr_joint_{i}")).collect(),
            position: positions.to_vec(),
            velocity: vec![],
            effort: vec![],
        }
    }

    fn pose(t: &TransformStamped) -> Isometry3<f64> {
        let (v, q) = (&t.transform.translation, &t.transform.rotation);
        Isometry3::from_parts(
            Translation3::new(v.x, v.y, v.z),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
        )
    }

    /// The pose of `frame` in `root`, composed from the edges as tf2 would.
    fn lookup(edges: &[TransformStamped], root: &str, frame: &str) -> Isometry3<f64> {
        let by_child: HashMap<&str, &TransformStamped> = edges
            .iter()
            .map(|t| (t.child_frame_id.as_str(), t))
            .collect();
        let mut result = Isometry3::identity();
        let mut link = frame;
        while link != root {
            let edge = by_child
                .get(link)
                .unwrap_or_else(|| panic!("no edge to {link}"));
            result = pose(edge) * result;
            link = &edge.header.frame_id;
        }
        result
    }

    #[test]
    fn the_stick_in_world_is_the_models_forward_kinematics() {
        let mut publisher = publisher();
        let stamp = Time {
            sec: 12,
            nanosec: 5,
        };
        let statics = publisher.static_transforms(Time::default());
        let positions = [0.4, -1.3, 0.2, 1.4, -0.3, -0.2, 1.1];
        let moving = publisher
            .on_joint_state(&joint_state(stamp, &positions))
            .unwrap()
            .expect("a first joint state gives transforms");
        assert_eq!(moving.transforms.len(), JOINT_COUNT);
        assert!(moving.transforms.iter().all(|t| t.header.stamp == stamp));
        let edges: Vec<TransformStamped> = statics
            .transforms
            .iter()
            .chain(&moving.transforms)
            .cloned()
            .collect();
        let stick = lookup(&edges, "world", "hockey_stick");
        let expected = publisher.model().stick_pose(&positions);
        let error = (stick.translation.vector - expected.translation.vector).norm();
        assert!(error < 1e-12, "{error} m");
        assert!(stick.rotation.angle_to(&expected.rotation) < 1e-12);
        // Every link of the URDF is in the tree, once.
        let children: Vec<&str> = edges.iter().map(|t| t.child_frame_id.as_str()).collect();
        for link in [
            "floor",
            "pedestal",
            "lwr_base_link",
            "lwr_link_7",
            "hockey_stick",
        ] {
            assert_eq!(children.iter().filter(|c| **c == link).count(), 1, "{link}");
        }
    }

    #[test]
    fn static_transforms_hold_the_fixed_joints_the_camera_and_the_alias() {
        let statics = publisher().static_transforms(Time { sec: 3, nanosec: 0 });
        let pairs: Vec<(&str, &str)> = statics
            .transforms
            .iter()
            .map(|t| (t.header.frame_id.as_str(), t.child_frame_id.as_str()))
            .collect();
        assert_eq!(
            pairs,
            [
                ("world", "floor"),
                ("world", "pedestal"),
                ("pedestal", "lwr_base_link"),
                ("lwr_link_7", "hockey_stick"),
                ("world", OPTICAL_FRAME_ID),
                ("world", "base_link"),
            ]
        );
        let camera = pose(&statics.transforms[4]);
        let expected = robot_model::camera::default_pose();
        assert!((camera.translation.vector - expected.translation.vector).norm() < 1e-12);
        assert!(camera.rotation.angle_to(&expected.rotation) < 1e-12);
        assert_eq!(statics.transforms[2].transform.translation.z, 0.6);
    }

    #[test]
    fn repeats_unknown_names_and_bad_states() {
        let mut publisher = publisher();
        let stamp = Time { sec: 1, nanosec: 0 };
        let state = joint_state(stamp, &[0.0; JOINT_COUNT]);
        assert!(publisher.on_joint_state(&state).unwrap().is_some());
        assert_eq!(publisher.on_joint_state(&state), Ok(None), "same stamp");
        let mut partial = joint_state(Time { sec: 2, nanosec: 0 }, &[0.0; JOINT_COUNT]);
        partial.name[0] = "gripper".into();
        let message = publisher.on_joint_state(&partial).unwrap().unwrap();
        assert_eq!(
            message.transforms.len(),
            JOINT_COUNT - 1,
            "the unknown name ignored"
        );
        assert!(
            message
                .transforms
                .iter()
                .all(|t| t.child_frame_id != "lwr_link_1")
        );
        let mut nan = joint_state(Time { sec: 3, nanosec: 0 }, &[0.0; JOINT_COUNT]);
        nan.position[2] = f64::NAN;
        assert!(matches!(
            publisher.on_joint_state(&nan),
            Err(JointStateProblem::Invalid(_))
        ));
        let mut short = nan.clone();
        short.position.truncate(3);
        assert!(publisher.on_joint_state(&short).is_err());
        let mut empty = short.clone();
        empty.position.clear();
        assert_eq!(
            publisher.on_joint_state(&empty),
            Err(JointStateProblem::NoPositions)
        );
        let mut strangers = joint_state(Time { sec: 4, nanosec: 0 }, &[0.0; JOINT_COUNT]);
        strangers.name = (0..7).map(|i| format!("other_{i}")).collect();
        assert!(matches!(
            publisher.on_joint_state(&strangers),
            Err(JointStateProblem::NoKnownJoint(_))
        ));
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut config = Config::default();
        config.camera.orientation_xyzw = [0.0; 4];
        let e = StatePublisher::new(URDF.to_owned(), config)
            .unwrap_err()
            .to_string();
        assert!(e.contains("camera.orientation_xyzw"), "{e}");
        let config = Config {
            stick_link: "nothing".into(),
            ..Config::default()
        };
        let e = StatePublisher::new(URDF.to_owned(), config)
            .unwrap_err()
            .to_string();
        assert!(e.contains("nothing"), "{e}");
        assert!(StatePublisher::new("<robot".into(), Config::default()).is_err());
    }

    #[test]
    fn the_description_is_the_urdf_verbatim() {
        assert_eq!(publisher().robot_description().data, URDF);
    }

    #[test]
    fn the_parameter_file_is_the_defaults() {
        let file =
            ros_config::ParamFile::parse("params/state_publisher.yaml", DEFAULT_PARAMS).unwrap();
        let params = ros_config::NodeParams::resolve(&format!("/{NODE_NAME}"), &[file], &[]);
        let config: Config = params.deserialize().unwrap();
        assert_eq!(config, Config::default());
    }
}
