//! `geometry_msgs`: [`Point`], [`PointStamped`], [`Pose`], [`Quaternion`], [`Vector3`],
//! [`Transform`], [`TransformStamped`].

use serde::{Deserialize, Serialize};

use crate::std_msgs::Header;
use crate::validate::finite_point;
use crate::{Validate, ValidationError, ros_message};

const XYZ_TEXT: &str = "float64 x\nfloat64 y\nfloat64 z\n";

/// `geometry_msgs/Point`: a position (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

/// `geometry_msgs/PointStamped`: a position with its time and frame (the tracker's puck
/// positions).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointStamped {
    /// Time and frame of `point`.
    pub header: Header,
    /// The position (m).
    pub point: Point,
}

/// `geometry_msgs/Quaternion`: an orientation; the default is the identity (`w = 1`), as in the
/// `.msg` file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w (the scalar part).
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/Pose`: a position and an orientation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Position (m).
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/Vector3`: a free vector (velocity, force, ...).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Transform`: a rigid transform, the translation applied after the rotation (the
/// pose of a child frame in its parent frame).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`: the pose of frame `child_frame_id` in frame
/// `header.frame_id` at time `header.stamp` (one edge of the tf tree).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformStamped {
    /// Time and parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child frame's pose in the parent frame.
    pub transform: Transform,
}

impl Validate for PointStamped {
    /// The coordinates are finite.
    fn validate(&self) -> Result<(), ValidationError> {
        finite_point("point", &self.point)
    }
}

ros_message!(
    Point,
    "geometry_msgs",
    "msg",
    "Point",
    "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881",
    XYZ_TEXT,
    []
);
ros_message!(
    PointStamped,
    "geometry_msgs",
    "msg",
    "PointStamped",
    "RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897",
    "std_msgs/Header header\ngeometry_msgs/Point point\n",
    [Header, Point]
);
ros_message!(
    Quaternion,
    "geometry_msgs",
    "msg",
    "Quaternion",
    "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684",
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    []
);
ros_message!(
    Pose,
    "geometry_msgs",
    "msg",
    "Pose",
    "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa",
    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    [Point, Quaternion]
);
ros_message!(
    Vector3,
    "geometry_msgs",
    "msg",
    "Vector3",
    "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d",
    XYZ_TEXT,
    []
);
ros_message!(
    Transform,
    "geometry_msgs",
    "msg",
    "Transform",
    "RIHS01_beb83fbe698636351461f6f35d1abb20010c43d55374d81bd041f1ba2581fddc",
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    [Vector3, Quaternion]
);
ros_message!(
    TransformStamped,
    "geometry_msgs",
    "msg",
    "TransformStamped",
    "RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206",
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    [Header, Transform]
);
