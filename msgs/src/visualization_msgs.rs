//! `visualization_msgs` (Jazzy): [`Marker`], [`MarkerArray`] and the two small types a marker
//! holds, [`UVCoordinate`] and [`MeshFile`]. What RViz's and Foxglove's marker displays draw.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::ros_message;
use crate::sensor_msgs::CompressedImage;
use crate::std_msgs::{ColorRGBA, Header};

/// `visualization_msgs/UVCoordinate`: a texture coordinate of a triangle-list vertex.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UVCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/MeshFile`: a mesh sent inline (for `MESH_RESOURCE` markers).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshFile {
    /// The file's name (its extension tells the format).
    pub filename: String,
    /// The file's bytes.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker`: one shape, identified by (`ns`, `id`); a later marker with the
/// same pair replaces it. Field order as in Jazzy's `.msg` (CDR is positional).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    /// Time and the frame of `pose` and `points`.
    pub header: Header,
    /// Namespace: with `id`, the marker's identity.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// One of the type constants ([`Marker::CYLINDER`], ...).
    #[serde(rename = "type")]
    pub type_: i32,
    /// [`Marker::ADD`] (also modify), [`Marker::DELETE`] or [`Marker::DELETEALL`].
    pub action: i32,
    /// Pose of the shape in `header.frame_id`.
    pub pose: Pose,
    /// Size (m); its meaning depends on the type (for line strips `x` is the width, for text
    /// `z` the height of a capital letter).
    pub scale: Vector3,
    /// Colour of the whole marker.
    pub color: ColorRGBA,
    /// How long the marker lives; zero: until replaced or deleted.
    pub lifetime: Duration,
    /// Whether the marker moves with its frame after it was received.
    pub frame_locked: bool,
    /// Vertices of line strips, lists and points (in the marker's pose).
    pub points: Vec<Point>,
    /// Per-vertex colours (empty: `color` for all).
    pub colors: Vec<ColorRGBA>,
    /// A texture's URI (triangle lists).
    pub texture_resource: String,
    /// A texture sent inline.
    pub texture: CompressedImage,
    /// Texture coordinates per vertex.
    pub uv_coordinates: Vec<UVCoordinate>,
    /// The text of `TEXT_VIEW_FACING` markers.
    pub text: String,
    /// A mesh's URI (`MESH_RESOURCE`).
    pub mesh_resource: String,
    /// A mesh sent inline.
    pub mesh_file: MeshFile,
    /// Whether a mesh keeps its own materials.
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    /// An arrow.
    pub const ARROW: i32 = 0;
    /// A box.
    pub const CUBE: i32 = 1;
    /// A sphere (an ellipsoid by `scale`).
    pub const SPHERE: i32 = 2;
    /// A cylinder along its z axis; `scale.x`, `scale.y` are diameters, `scale.z` the height.
    pub const CYLINDER: i32 = 3;
    /// A polyline through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Line segments between pairs of `points`.
    pub const LINE_LIST: i32 = 5;
    /// A box at each of `points`.
    pub const CUBE_LIST: i32 = 6;
    /// A sphere at each of `points`.
    pub const SPHERE_LIST: i32 = 7;
    /// A square at each of `points`.
    pub const POINTS: i32 = 8;
    /// `text`, always facing the viewer.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// A mesh.
    pub const MESH_RESOURCE: i32 = 10;
    /// Triangles, three `points` each.
    pub const TRIANGLE_LIST: i32 = 11;
    /// Arrows along `points`.
    pub const ARROW_STRIP: i32 = 12;
    /// Add the marker, or replace the one of the same `ns` and `id`.
    pub const ADD: i32 = 0;
    /// The same as [`Marker::ADD`].
    pub const MODIFY: i32 = 0;
    /// Delete the marker of this `ns` and `id`.
    pub const DELETE: i32 = 2;
    /// Delete every marker (of this `ns`, if given).
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`: markers sent together.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

const MARKER_TEXT: &str = "int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11
int32 ARROW_STRIP=12
int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3
std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
visualization_msgs/UVCoordinate[] uv_coordinates
string text
string mesh_resource
visualization_msgs/MeshFile mesh_file
bool mesh_use_embedded_materials
";

ros_message!(
    UVCoordinate,
    "visualization_msgs",
    "msg",
    "UVCoordinate",
    "RIHS01_f27f7ed21fe360c6066944f856b801a0c0d1e94e815b6886444b42d90b196a26",
    "float32 u\nfloat32 v\n",
    []
);
ros_message!(
    MeshFile,
    "visualization_msgs",
    "msg",
    "MeshFile",
    "RIHS01_7710ece15a148fb7c9b546364cfb215bb06098087bd6394fe5b73a493508f8c4",
    "string filename\nuint8[] data\n",
    []
);
ros_message!(
    Marker,
    "visualization_msgs",
    "msg",
    "Marker",
    "RIHS01_45b13ccf791f225962bf74e746f9644518855d783a6f42ba0cc14fde2b4f3ce0",
    MARKER_TEXT,
    [
        Header,
        Pose,
        Vector3,
        ColorRGBA,
        Duration,
        Point,
        CompressedImage,
        UVCoordinate,
        MeshFile
    ]
);
ros_message!(
    MarkerArray,
    "visualization_msgs",
    "msg",
    "MarkerArray",
    "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf",
    "visualization_msgs/Marker[] markers\n",
    [Marker]
);
