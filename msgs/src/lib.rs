//! ROS 2 message types of hockey-hireps, and the standard ROS 2 (Jazzy) types it uses, as serde
//! structs that serialise to the same CDR bytes as rosidl-generated code.
//!
//! CDR is positional: every struct lists its fields in exactly the order of its `.msg` file, and
//! the golden-byte tests (`tests/golden.rs`, fixtures made with the `rosbags` Python library)
//! prove it. The project's own interfaces are real ROS 2 `.msg`/`.srv` files in `msg/` and `srv/`
//! beside this crate (the ROS package `hockey_msgs`, built by `colcon build`); their Rust types
//! are in [`msg`] and [`srv`]. The standard types sit in one module per ROS package
//! ([`builtin_interfaces`], [`std_msgs`], [`geometry_msgs`], [`trajectory_msgs`],
//! [`sensor_msgs`], [`rosgraph_msgs`], [`std_srvs`], [`tf2_msgs`], [`visualization_msgs`]).
//!
//! Every message type implements [`RosMessage`] (its ROS and DDS type names, RIHS01 type hash and
//! `ros2msg` definition); every service implements [`RosService`]. [`cdr`] encodes and decodes
//! payloads with the 4-byte encapsulation header; [`Validate`] checks a received message
//! (lengths, finite numbers, monotonic times) before a node acts on it.
//!
//! Names follow the paper (Daniel, Neumann, Kroemer, Peters, ICRA 2013): decision step `k`
//! (0-based here), option `o`, primitive parameters `omega`.
//!
//! ```
//! use hockey_msgs::{RosMessage, Validate, cdr, trajectory_msgs::JointTrajectory};
//! assert_eq!(JointTrajectory::DDS_TYPE, "trajectory_msgs::msg::dds_::JointTrajectory_");
//! let bytes = cdr::encode(&JointTrajectory::default()).unwrap();
//! assert_eq!(&bytes[..4], &cdr::ENCAPSULATION_CDR_LE);
//! let trajectory: JointTrajectory = cdr::decode(&bytes).unwrap();
//! assert!(trajectory.validate().is_err(), "no joint names");
//! ```

pub mod builtin_interfaces;
pub mod cdr;
pub mod geometry_msgs;
pub mod msg;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod srv;
pub mod std_msgs;
pub mod std_srvs;
pub mod tf2_msgs;
pub mod trajectory_msgs;
mod validate;
pub mod visualization_msgs;

pub use validate::{Validate, ValidationError};

use serde::{Serialize, de::DeserializeOwned};

/// The line of 80 `=` that separates the definitions in a `ros2msg` text.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================\n";

/// One dependency in a [`RosMessage::definition`]: a nested type and its own `.msg` text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dependency {
    /// The nested type's package ([`RosMessage::PACKAGE`]).
    pub package: &'static str,
    /// The nested type's name ([`RosMessage::NAME`]); the `MSG:` line writes `package/name`.
    pub name: &'static str,
    /// The nested type's own `.msg` text ([`RosMessage::MSG_TEXT`]).
    pub text: &'static str,
}

/// A ROS 2 message type: the names DDS and tools know it by, and its definition.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// ROS package, e.g. `trajectory_msgs` (what ros2-client's `MessageTypeName::new` takes).
    const PACKAGE: &'static str;
    /// Type name within the package, e.g. `JointTrajectory` (`Trigger_Request` for a service
    /// request).
    const NAME: &'static str;
    /// Full ROS type name, e.g. `trajectory_msgs/msg/JointTrajectory`.
    const ROS_TYPE: &'static str;
    /// DDS type name, e.g. `trajectory_msgs::msg::dds_::JointTrajectory_`.
    const DDS_TYPE: &'static str;
    /// RIHS01 type hash (REP 2011), as rosidl and rosbags compute it.
    const TYPE_HASH: &'static str;
    /// This type's own `.msg` text: empty, or lines each ending in `\n`.
    const MSG_TEXT: &'static str;

    /// Appends the nested types this one uses, transitively, depth first in field order, each
    /// once: the order rosbags writes them in. Types already in `out` are skipped.
    fn dependencies(out: &mut Vec<Dependency>);

    /// The complete definition in the concatenated `ros2msg` form of MCAP schemas and rosbag2:
    /// [`Self::MSG_TEXT`], then for each dependency [`DEFINITION_SEPARATOR`], `MSG: pkg/Type`
    /// and its text.
    fn definition() -> String {
        let mut dependencies = Vec::new();
        Self::dependencies(&mut dependencies);
        let mut text = String::from(Self::MSG_TEXT);
        for dependency in dependencies {
            text.push_str(DEFINITION_SEPARATOR);
            text.push_str("MSG: ");
            text.push_str(dependency.package);
            text.push('/');
            text.push_str(dependency.name);
            text.push('\n');
            text.push_str(dependency.text);
        }
        text
    }
}

/// A ROS 2 service type: its request and response messages and its names.
pub trait RosService {
    /// The request message (`<Service>_Request`).
    type Request: RosMessage;
    /// The response message (`<Service>_Response`).
    type Response: RosMessage;
    /// ROS package, e.g. `std_srvs` (what ros2-client's `ServiceTypeName::new` takes).
    const PACKAGE: &'static str;
    /// Service name within the package, e.g. `Trigger`.
    const NAME: &'static str;
    /// Full ROS type name, e.g. `std_srvs/srv/Trigger`.
    const ROS_TYPE: &'static str;
}

/// Adds `T` and, after it, its own dependencies to `out`, unless `T` is there already.
fn push_dependency<T: RosMessage>(out: &mut Vec<Dependency>) {
    let known = |d: &Dependency| d.package == T::PACKAGE && d.name == T::NAME;
    if !out.iter().any(known) {
        out.push(Dependency {
            package: T::PACKAGE,
            name: T::NAME,
            text: T::MSG_TEXT,
        });
        T::dependencies(out);
    }
}

/// Splits a `.srv` text at its `---` line into the request and response texts, at compile time.
const fn split_srv(text: &'static str) -> (&'static str, &'static str) {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i + 4 <= bytes.len() {
        let line_start = i == 0 || bytes[i - 1] == b'\n';
        if line_start && matches!(bytes.split_at(i).1, [b'-', b'-', b'-', b'\n', ..]) {
            let (request, rest) = text.split_at(i);
            return (request, rest.split_at(4).1);
        }
        i += 1;
    }
    panic!("a .srv text needs a `---` line")
}

/// Implements [`RosMessage`] for a struct:
/// `ros_message!(Type, "pkg", "msg", "Name", "RIHS01_...", TEXT, [Dep1, Dep2])`, where the
/// dependencies are the direct nested types in field order.
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $kind:literal, $name:literal, $hash:literal, $text:expr,
     [$($dep:ty),*]) => {
        $crate::ros_message!(@impl $ty, $pkg, $kind, $name, "", $hash, $text, [$($dep),*]);
    };
    (@impl $ty:ty, $pkg:literal, $kind:literal, $name:literal, $suffix:literal, $hash:literal,
     $text:expr, [$($dep:ty),*]) => {
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = concat!($name, $suffix);
            const ROS_TYPE: &'static str = concat!($pkg, "/", $kind, "/", $name, $suffix);
            const DDS_TYPE: &'static str =
                concat!($pkg, "::", $kind, "::dds_::", $name, $suffix, "_");
            const TYPE_HASH: &'static str = $hash;
            const MSG_TEXT: &'static str = $text;

            fn dependencies(_out: &mut Vec<$crate::Dependency>) {
                $($crate::push_dependency::<$dep>(_out);)*
            }
        }
    };
}

/// Implements [`RosService`] for a marker type and [`RosMessage`] for its request and response
/// structs, whose texts are the two halves of the `.srv` text:
/// `ros_service!(Service, Request, Response, "pkg", "Name", SRV_TEXT,
/// request: "RIHS01_..." [deps], response: "RIHS01_..." [deps])`.
macro_rules! ros_service {
    ($srv:ty, $request:ty, $response:ty, $pkg:literal, $name:literal, $text:expr,
     request: $request_hash:literal [$($request_dep:ty),*],
     response: $response_hash:literal [$($response_dep:ty),*]) => {
        impl $crate::RosService for $srv {
            type Request = $request;
            type Response = $response;
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const ROS_TYPE: &'static str = concat!($pkg, "/srv/", $name);
        }
        $crate::ros_message!(@impl $request, $pkg, "srv", $name, "_Request", $request_hash,
            $crate::split_srv($text).0, [$($request_dep),*]);
        $crate::ros_message!(@impl $response, $pkg, "srv", $name, "_Response", $response_hash,
            $crate::split_srv($text).1, [$($response_dep),*]);
    };
}

pub(crate) use {ros_message, ros_service};
