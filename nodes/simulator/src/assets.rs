//! The simulator's default parameters, compiled in so that every binary runs from anywhere (the
//! URDF and the demonstration are `robot_model::assets`).

/// The simulator's parameters (`params/simulator.yaml`, ROS 2 parameter YAML of the
/// `simulator` node).
pub const SIMULATOR_PARAMS: &str = include_str!("../../../params/simulator.yaml");
