//! `std_msgs`: [`Header`], [`String`] and [`ColorRGBA`].

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_message;

/// `std_msgs/Header`: when and in which frame data was taken.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// Coordinate frame (tf name) of the data.
    pub frame_id: std::string::String,
}

/// `std_msgs/String`: one string.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct String {
    /// The string.
    pub data: std::string::String,
}

/// `std_msgs/ColorRGBA`: a colour, each component 0..1 (`a` = 1 is opaque).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}

ros_message!(
    Header,
    "std_msgs",
    "msg",
    "Header",
    "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01",
    "builtin_interfaces/Time stamp\nstring frame_id\n",
    [Time]
);
ros_message!(
    String,
    "std_msgs",
    "msg",
    "String",
    "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
    "string data\n",
    []
);
ros_message!(
    ColorRGBA,
    "std_msgs",
    "msg",
    "ColorRGBA",
    "RIHS01_77a7a5b9ae477306097665106e0413ba74440245b1f3d0c6d6405fe5c7813fe8",
    "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    []
);
