//! The project's default setup, compiled in so that every binary runs from anywhere: the files
//! in `urdf/` and `params/` at the top of the repository.

/// The arm, stick and scene (`urdf/lwr4plus_hockey.urdf`).
pub const URDF: &str = include_str!("../../../urdf/lwr4plus_hockey.urdf");
/// The simulator's parameters (`params/simulator.yaml`, ROS 2 parameter YAML of the
/// `simulator` node).
pub const SIMULATOR_PARAMS: &str = include_str!("../../../params/simulator.yaml");
/// How the `simulator` node labels [`SIMULATOR_PARAMS`], its compiled-in defaults, in messages.
pub const SIMULATOR_PARAMS_LABEL: &str = "embedded params/simulator.yaml";
/// The kinesthetic demonstration of a hitting motion (`params/demonstration.csv`).
pub const DEMONSTRATION: &str = include_str!("../../../params/demonstration.csv");
