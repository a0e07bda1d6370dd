//! The robot read from URDF: the 7-joint chain from the world to the hockey stick, its limits,
//! forward kinematics, and the collision shapes the physics needs (the stick and the static scene).
//!
//! Forward kinematics is written here on nalgebra: each joint contributes its URDF `origin`
//! transform followed by a rotation of the joint angle about its `axis`.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::ModelError;

/// Number of actuated joints of the KUKA LWR 4+.
pub const JOINT_COUNT: usize = 7;

/// One value per actuated joint, in chain order from the base (A1) to the flange (A7).
pub type JointVector = [f64; JOINT_COUNT];

/// Name of the link whose collision shapes form the hockey stick in `urdf/lwr4plus_hockey.urdf`.
pub const DEFAULT_STICK_LINK: &str = "hockey_stick";

/// Limits of one actuated joint, from its URDF `<limit>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// URDF joint name.
    pub name: String,
    /// Lowest position, rad.
    pub lower: f64,
    /// Highest position, rad.
    pub upper: f64,
    /// Largest speed, rad/s.
    pub velocity: f64,
}

/// A primitive collision shape in the frame of the link (or world) it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with the given half extents along x, y, z, m.
    Cuboid {
        /// Half extents, m.
        half_extents: [f64; 3],
    },
    /// A cylinder along the local z axis (URDF convention).
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Half of the length along z, m.
        half_length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
}

/// A collision shape placed in some frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedShape {
    /// Pose of the shape's own frame in the frame it is expressed in.
    pub pose: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

impl PlacedShape {
    /// The 8 corners of the shape's bounding box, in the frame the shape is expressed in.
    fn box_corners(&self) -> Vec<Point3<f64>> {
        let half = match self.shape {
            Shape::Cuboid { half_extents } => Vector3::from(half_extents),
            Shape::Cylinder {
                radius,
                half_length,
            } => Vector3::new(radius, radius, half_length),
            Shape::Sphere { radius } => Vector3::repeat(radius),
        };
        (0..8)
            .map(|corner| {
                let sign = |bit: u32| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
                self.pose * Point3::new(sign(0) * half.x, sign(1) * half.y, sign(2) * half.z)
            })
            .collect()
    }

    /// Height of the shape's lowest point when its frame sits at `frame_pose`, m.
    pub fn lowest_z(&self, frame_pose: &Isometry3<f64>) -> f64 {
        let pose = frame_pose * self.pose;
        let centre_z = pose.translation.vector.z;
        let rotation = pose.rotation.to_rotation_matrix();
        // Row z of the rotation: how much each local axis points up.
        let up = rotation.matrix().row(2).transpose();
        match self.shape {
            Shape::Cuboid { half_extents } => {
                centre_z
                    - (0..3)
                        .map(|axis| up[axis].abs() * half_extents[axis])
                        .sum::<f64>()
            }
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                let axis_up = up[2].abs().min(1.0);
                centre_z - axis_up * half_length - radius * (1.0 - axis_up * axis_up).sqrt()
            }
            Shape::Sphere { radius } => centre_z - radius,
        }
    }
}

/// One step of the chain from the URDF root to the stick link.
#[derive(Debug, Clone, PartialEq)]
struct ChainStep {
    /// The URDF joint origin (pose of the child frame in the parent frame at zero angle).
    origin: Isometry3<f64>,
    /// The rotation axis and the index into the joint vector, for actuated joints.
    actuated: Option<(Unit<Vector3<f64>>, usize)>,
}

/// One joint of the URDF's whole tree: the edge from its parent link's frame to its child
/// link's frame, as `robot_state_publisher` publishes it on `/tf` (moving joints) or
/// `/tf_static` (fixed joints). Links off the chain to the stick (the floor, say) are here too.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeJoint {
    /// URDF joint name.
    pub name: String,
    /// The parent link (the transform's `frame_id`).
    pub parent: String,
    /// The child link (the transform's `child_frame_id`).
    pub child: String,
    step: ChainStep,
}

impl TreeJoint {
    /// Whether the joint is fixed (its transform never changes).
    pub fn is_fixed(&self) -> bool {
        self.step.actuated.is_none()
    }

    /// The index of the joint in a [`JointVector`], for actuated joints.
    pub fn joint_index(&self) -> Option<usize> {
        self.step.actuated.map(|(_, index)| index)
    }

    /// Pose of the child link's frame in the parent link's frame at `positions` (the forward
    /// kinematics of one joint: the URDF origin, then the rotation about the axis).
    pub fn child_pose(&self, positions: &JointVector) -> Isometry3<f64> {
        step_transform(&self.step, positions)
    }
}

/// The hockey robot: the actuated chain, its limits, the stick and the static scene shapes.
#[derive(Debug, Clone)]
pub struct RobotModel {
    chain: Vec<ChainStep>,
    tree: Vec<TreeJoint>,
    root: String,
    limits: Vec<JointLimits>,
    stick_shapes: Vec<PlacedShape>,
    /// Corners of the stick shapes' bounding boxes in the stick frame: the points whose speed
    /// bounds the speed of every point of the stick.
    stick_corners: Vec<Point3<f64>>,
    scene_shapes: Vec<PlacedShape>,
}

impl RobotModel {
    /// Reads a URDF file; `stick_link` names the link whose collision shapes are the stick.
    pub fn from_urdf_file(path: &Path, stick_link: &str) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_urdf_str(&text, stick_link)
    }

    /// Parses URDF text; `stick_link` names the link whose collision shapes are the stick.
    ///
    /// The chain from the root link to `stick_link` must hold exactly [`JOINT_COUNT`] revolute
    /// joints (any number of fixed ones). Collision shapes of links attached to the root by fixed
    /// joints only become static scene obstacles; all other links' collisions are ignored (only
    /// the stick touches the pucks).
    pub fn from_urdf_str(text: &str, stick_link: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text)?;
        let joint_by_child: HashMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|joint| (joint.child.link.as_str(), joint))
            .collect();
        let links: HashMap<&str, &urdf_rs::Link> = robot
            .links
            .iter()
            .map(|link| (link.name.as_str(), link))
            .collect();
        let stick = links.get(stick_link).ok_or_else(|| {
            ModelError::UrdfModel(format!("there is no link named `{stick_link}`"))
        })?;

        let mut joints_root_to_stick = Vec::new();
        let mut link = stick_link;
        while let Some(joint) = joint_by_child.get(link) {
            if joints_root_to_stick.len() > robot.joints.len() {
                return Err(ModelError::UrdfModel("the joint graph has a cycle".into()));
            }
            joints_root_to_stick.push(*joint);
            link = joint.parent.link.as_str();
        }
        joints_root_to_stick.reverse();

        let mut chain = Vec::with_capacity(joints_root_to_stick.len());
        let mut chain_names = Vec::with_capacity(joints_root_to_stick.len());
        let mut limits = Vec::with_capacity(JOINT_COUNT);
        for joint in joints_root_to_stick {
            let actuated = match joint.joint_type {
                urdf_rs::JointType::Fixed => None,
                urdf_rs::JointType::Revolute => {
                    let axis =
                        Unit::try_new(Vector3::from(joint.axis.xyz.0), 1e-9).ok_or_else(|| {
                            ModelError::UrdfModel(format!("joint `{}` has a zero axis", joint.name))
                        })?;
                    let limit = &joint.limit;
                    if !(limit.lower < limit.upper && limit.velocity > 0.0) {
                        return Err(ModelError::UrdfModel(format!(
                            "joint `{}` needs lower < upper and a positive velocity limit",
                            joint.name
                        )));
                    }
                    limits.push(JointLimits {
                        name: joint.name.clone(),
                        lower: limit.lower,
                        upper: limit.upper,
                        velocity: limit.velocity,
                    });
                    Some((axis, limits.len() - 1))
                }
                ref other => {
                    return Err(ModelError::UrdfModel(format!(
                        "joint `{}` is {other:?}; only revolute and fixed joints are supported",
                        joint.name
                    )));
                }
            };
            chain.push(ChainStep {
                origin: urdf_pose(&joint.origin),
                actuated,
            });
            chain_names.push(joint.name.as_str());
        }
        if limits.len() != JOINT_COUNT {
            return Err(ModelError::UrdfModel(format!(
                "the chain to `{stick_link}` has {} revolute joints, expected {JOINT_COUNT}",
                limits.len()
            )));
        }
        if stick.collision.is_empty() {
            return Err(ModelError::UrdfModel(format!(
                "link `{stick_link}` has no collision shapes"
            )));
        }
        let stick_shapes = placed_shapes(stick, &Isometry3::identity())?;
        let stick_corners = stick_shapes
            .iter()
            .flat_map(PlacedShape::box_corners)
            .collect();

        let root = link;
        let tree = robot
            .joints
            .iter()
            .map(|joint| {
                let step = match chain_names.iter().position(|name| *name == joint.name) {
                    Some(at) => chain[at].clone(),
                    None if joint.joint_type == urdf_rs::JointType::Fixed => ChainStep {
                        origin: urdf_pose(&joint.origin),
                        actuated: None,
                    },
                    None => {
                        return Err(ModelError::UrdfModel(format!(
                            "joint `{}` moves but is not on the chain to `{stick_link}`",
                            joint.name
                        )));
                    }
                };
                Ok(TreeJoint {
                    name: joint.name.clone(),
                    parent: joint.parent.link.clone(),
                    child: joint.child.link.clone(),
                    step,
                })
            })
            .collect::<Result<Vec<_>, ModelError>>()?;
        let mut scene_shapes = Vec::new();
        let mut fixed_to_root = vec![(root, Isometry3::identity())];
        while let Some((name, pose)) = fixed_to_root.pop() {
            if let Some(link) = links.get(name) {
                scene_shapes.extend(placed_shapes(link, &pose)?);
            }
            for joint in robot.joints.iter().filter(|joint| {
                joint.parent.link == name && joint.joint_type == urdf_rs::JointType::Fixed
            }) {
                fixed_to_root.push((joint.child.link.as_str(), pose * urdf_pose(&joint.origin)));
            }
        }

        Ok(Self {
            chain,
            tree,
            root: root.to_owned(),
            limits,
            stick_shapes,
            stick_corners,
            scene_shapes,
        })
    }

    /// Every joint of the URDF, in file order: the edges of the tf tree.
    pub fn tree_joints(&self) -> &[TreeJoint] {
        &self.tree
    }

    /// The URDF's root link (`world` in `urdf/lwr4plus_hockey.urdf`), the frame of
    /// [`RobotModel::stick_pose`].
    pub fn root_link(&self) -> &str {
        &self.root
    }

    /// Limits of the actuated joints in chain order.
    pub fn joint_limits(&self) -> &[JointLimits] {
        &self.limits
    }

    /// URDF names of the actuated joints in chain order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.limits.iter().map(|limit| limit.name.as_str())
    }

    /// Pose of the stick link frame in the world frame.
    pub fn stick_pose(&self, positions: &JointVector) -> Isometry3<f64> {
        self.chain.iter().fold(Isometry3::identity(), |pose, step| {
            pose * step_transform(step, positions)
        })
    }

    /// Pose of the child frame of the last actuated joint (the LWR flange) in the world frame.
    pub fn flange_pose(&self, positions: &JointVector) -> Isometry3<f64> {
        let last_actuated = self
            .chain
            .iter()
            .rposition(|step| step.actuated.is_some())
            .unwrap_or(0);
        self.chain[..=last_actuated]
            .iter()
            .fold(Isometry3::identity(), |pose, step| {
                pose * step_transform(step, positions)
            })
    }

    /// Height of the lowest point of the stick's collision shapes above z = 0, m.
    pub fn stick_lowest_z(&self, positions: &JointVector) -> f64 {
        let stick_pose = self.stick_pose(positions);
        self.stick_shapes
            .iter()
            .map(|placed| placed.lowest_z(&stick_pose))
            .fold(f64::INFINITY, f64::min)
    }

    /// How far the fastest point of the stick moves between two arm poses, m (the largest
    /// displacement of a corner of the stick shapes' bounding boxes).
    pub fn stick_displacement(&self, from: &JointVector, to: &JointVector) -> f64 {
        let (from_pose, to_pose) = (self.stick_pose(from), self.stick_pose(to));
        self.stick_corners
            .iter()
            .map(|corner| (to_pose * corner - from_pose * corner).norm())
            .fold(0.0, f64::max)
    }

    /// Axis-aligned box around the stick in the world frame, as (min corner, max corner), m.
    pub fn stick_bounds(&self, positions: &JointVector) -> (Point3<f64>, Point3<f64>) {
        let pose = self.stick_pose(positions);
        let start = (
            Point3::from([f64::INFINITY; 3]),
            Point3::from([f64::NEG_INFINITY; 3]),
        );
        self.stick_corners
            .iter()
            .fold(start, |(low, high), corner| {
                let point = pose * corner;
                (low.inf(&point), high.sup(&point))
            })
    }

    /// The stick's collision shapes in the stick link frame.
    pub fn stick_shapes(&self) -> &[PlacedShape] {
        &self.stick_shapes
    }

    /// Collision shapes of links fixed to the world (robot base, scene), in the world frame.
    pub fn scene_shapes(&self) -> &[PlacedShape] {
        &self.scene_shapes
    }
}

fn step_transform(step: &ChainStep, positions: &JointVector) -> Isometry3<f64> {
    match step.actuated {
        None => step.origin,
        Some((axis, index)) => {
            step.origin * UnitQuaternion::from_axis_angle(&axis, positions[index])
        }
    }
}

/// URDF `<origin xyz rpy>`: translation, then rotation Rz(yaw) Ry(pitch) Rx(roll).
fn urdf_pose(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

fn placed_shapes(
    link: &urdf_rs::Link,
    link_pose: &Isometry3<f64>,
) -> Result<Vec<PlacedShape>, ModelError> {
    link.collision
        .iter()
        .map(|collision| {
            let shape = match collision.geometry {
                urdf_rs::Geometry::Box { ref size } => Shape::Cuboid {
                    half_extents: size.0.map(|extent| extent / 2.0),
                },
                urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                    radius,
                    half_length: length / 2.0,
                },
                urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius },
                ref other => {
                    return Err(ModelError::UrdfModel(format!(
                        "link `{}`: collision geometry {other:?} is not supported \
                         (use box, cylinder or sphere)",
                        link.name
                    )));
                }
            };
            Ok(PlacedShape {
                pose: link_pose * urdf_pose(&collision.origin),
                shape,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn urdf_text() -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../urdf/lwr4plus_hockey.urdf");
        std::fs::read_to_string(path).expect("the URDF is readable")
    }

    fn robot() -> RobotModel {
        RobotModel::from_urdf_str(&urdf_text(), DEFAULT_STICK_LINK).expect("the URDF loads")
    }

    fn assert_near(actual: Vector3<f64>, expected: [f64; 3]) {
        let error = (actual - Vector3::from(expected)).norm();
        assert!(error < 1e-9, "{actual:?} != {expected:?}");
    }

    #[test]
    fn urdf_has_the_lwr_chain_and_limits() {
        let robot = robot();
        let names: Vec<&str> = robot.joint_names().collect();
        let expected: Vec<String> = (1..=7).map(|joint| format!("lwr_joint_{joint}")).collect();
        assert_eq!(names, expected);
        let degrees: Vec<f64> = robot
            .joint_limits()
            .iter()
            .map(|limit| limit.upper.to_degrees().round())
            .collect();
        assert_eq!(degrees, [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0]);
        assert_eq!(robot.stick_shapes().len(), 2);
        // Pedestal and robot base.
        assert_eq!(robot.scene_shapes().len(), 2);
    }

    #[test]
    fn forward_kinematics_matches_hand_computed_poses() {
        let robot = robot();
        // Zero configuration: the arm points straight up from the 0.6 m pedestal:
        // 0.6 + 0.31 + 0.40 + 0.39 + 0.078 = 1.778 m.
        let zero = [0.0; JOINT_COUNT];
        let flange = robot.flange_pose(&zero);
        assert_near(flange.translation.vector, [0.0, 0.0, 1.778]);
        assert!(flange.rotation.angle() < 1e-12);
        // The shaft starts at the flange and points up: its lower end is the lowest point.
        assert!((robot.stick_lowest_z(&zero) - 1.778).abs() < 1e-9);

        // A2 = -90 deg (axis -y): everything above the shoulder (0.91 m) points along +x.
        let mut reach_forward = zero;
        reach_forward[1] = -FRAC_PI_2;
        let flange = robot.flange_pose(&reach_forward);
        assert_near(flange.translation.vector, [0.868, 0.0, 0.91]);
        assert_near(flange.rotation * Vector3::z(), [1.0, 0.0, 0.0]);
        // The stick tip (blade lower edge) is 0.40 m further along the flange z axis.
        let tip = robot.stick_pose(&reach_forward) * Point3::new(0.0, 0.0, 0.40);
        assert_near(tip.coords, [1.268, 0.0, 0.91]);

        // A1 = 90 deg turns A4's axis (+y) to world -x; A4 = 90 deg then points the forearm
        // along world +y from the elbow at 1.31 m.
        let mut elbow_sideways = zero;
        elbow_sideways[0] = FRAC_PI_2;
        elbow_sideways[3] = FRAC_PI_2;
        let flange = robot.flange_pose(&elbow_sideways);
        assert_near(flange.translation.vector, [0.0, 0.468, 1.31]);
        assert_near(flange.rotation * Vector3::z(), [0.0, 1.0, 0.0]);
    }

    #[test]
    fn the_tree_composes_to_the_chain() {
        let robot = robot();
        assert_eq!(robot.root_link(), "world");
        let joints = robot.tree_joints();
        // world -> floor, world -> pedestal, pedestal -> base, 7 revolute joints, the stick.
        assert_eq!(joints.len(), 11);
        assert_eq!(joints.iter().filter(|j| !j.is_fixed()).count(), JOINT_COUNT);
        let indices: Vec<usize> = joints.iter().filter_map(TreeJoint::joint_index).collect();
        assert_eq!(indices, (0..JOINT_COUNT).collect::<Vec<_>>());
        let positions = [0.3, -1.2, 0.4, 1.5, -0.2, -0.1, 0.7];
        // Walk from the stick up to the root through the parents.
        let mut pose = Isometry3::identity();
        let mut link = DEFAULT_STICK_LINK.to_owned();
        while let Some(joint) = joints.iter().find(|j| j.child == link) {
            pose = joint.child_pose(&positions) * pose;
            link = joint.parent.clone();
        }
        assert_eq!(link, "world");
        let chain = robot.stick_pose(&positions);
        assert!((pose.translation.vector - chain.translation.vector).norm() < 1e-12);
        assert!(pose.rotation.angle_to(&chain.rotation) < 1e-12);
        let floor = joints.iter().find(|j| j.child == "floor").unwrap();
        assert!(floor.is_fixed() && floor.parent == "world");
    }

    #[test]
    fn unusable_urdfs_are_errors() {
        let text = urdf_text();
        assert!(matches!(
            RobotModel::from_urdf_str(&text, "no_such_link"),
            Err(ModelError::UrdfModel(message)) if message.contains("no_such_link")
        ));
        assert!(matches!(
            RobotModel::from_urdf_str(&text, "lwr_link_4"),
            Err(ModelError::UrdfModel(message)) if message.contains("4 revolute joints")
        ));
        let prismatic = text.replacen(
            r#"name="lwr_joint_3" type="revolute""#,
            r#"name="lwr_joint_3" type="prismatic""#,
            1,
        );
        assert!(matches!(
            RobotModel::from_urdf_str(&prismatic, DEFAULT_STICK_LINK),
            Err(ModelError::UrdfModel(message)) if message.contains("lwr_joint_3")
        ));
        assert!(matches!(
            RobotModel::from_urdf_str("<robot", DEFAULT_STICK_LINK),
            Err(ModelError::UrdfParse(_))
        ));
    }
}
