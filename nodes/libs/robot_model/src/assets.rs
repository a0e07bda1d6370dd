//! The robot's default setup, compiled in so that every binary runs from anywhere: the files in
//! `urdf/` and `params/` at the top of the repository. (The simulator's own parameters are the
//! simulator crate's `assets::SIMULATOR_PARAMS`.)

/// The arm, stick and scene (`urdf/lwr4plus_hockey.urdf`).
pub const URDF: &str = include_str!("../../../../urdf/lwr4plus_hockey.urdf");
/// The kinesthetic demonstration of a hitting motion (`params/demonstration.csv`).
pub const DEMONSTRATION: &str = include_str!("../../../../params/demonstration.csv");
