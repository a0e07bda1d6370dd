//! The `simulator` ROS 2 node: the rapier hockey world behind the arm driver topic, the source
//! of `/clock`. See the `simulator::ros` and `simulator::node` modules.
//!
//! ```text
//! simulator --ros-args --params-file params/simulator.yaml -p publish_depth:=true
//! ```
//!
//! Without a parameter file it runs with the embedded `params/simulator.yaml`.

fn main() -> std::process::ExitCode {
    ros_common::node_main("simulator", &["simulator"], simulator::ros::run_node)
}
