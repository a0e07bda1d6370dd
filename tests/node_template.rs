//! The node template (docs/architecture.md, "The node template"): every node crate of the set
//! has the same items with the same types, so that a node that leaves the template does not
//! compile here. At run time each node's embedded parameter file is read into its `Config` as
//! the node reads it (through ros_config, without DDS), and each `NODE_NAME` is checked against
//! the crate's binary in `cargo metadata`.

mod workspace;

use std::future::Future;

use ros_common::{NodeParams, NodeTask, ParamFile, RosArgs, RosNode, RosNodeBuilder};

/// Holds a node's `ros::run_node` to its signature: an async fn of the ROS arguments and the
/// others, as `ros_common::node_main` runs it.
fn run_node_signature<F, Fut>(_run_node: F)
where
    F: FnOnce(RosArgs, Vec<String>) -> Fut,
    Fut: Future<Output = anyhow::Result<()>>,
{
}

/// The node's configuration on its embedded defaults alone, as `RosNode::config` reads it:
/// the file under the label its builder gives it, then the (empty) `--ros-args`.
fn embedded_config<T: serde::de::DeserializeOwned>(node_name: &str, defaults: &str) -> T {
    let file = ParamFile::parse(
        ros_common::params::embedded_params_label(node_name),
        defaults,
    )
    .unwrap_or_else(|e| panic!("{node_name}: {e}"));
    NodeParams::load(&format!("/{node_name}"), &[file], &RosArgs::default())
        .and_then(|params| params.deserialize())
        .unwrap_or_else(|e| panic!("{node_name}: {e}"))
}

/// The binaries of the workspace package `package`, from `cargo metadata`.
fn binaries(package: &str) -> Vec<String> {
    let packages = workspace::packages();
    let found = packages
        .iter()
        .find(|p| p["name"] == package)
        .unwrap_or_else(|| panic!("no workspace package {package}"));
    found["targets"]
        .as_array()
        .expect("targets")
        .iter()
        .filter(|t| {
            t["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "bin"))
        })
        .filter_map(|t| t["name"].as_str().map(str::to_owned))
        .collect()
}

macro_rules! node_template {
    ($($krate:ident),+ $(,)?) => {
        /// Compiles only while every crate has the template's items with their types.
        #[test]
        fn every_node_crate_has_the_items_of_the_template() {
            $(
                let _: fn(RosArgs) -> ros_common::Result<RosNodeBuilder> = $krate::ros::builder;
                let _: fn(&mut RosNode) -> anyhow::Result<NodeTask<anyhow::Error>> =
                    $krate::ros::start;
                run_node_signature($krate::ros::run_node);
                let _: &str = $krate::node::DEFAULT_PARAMS;
                let _: &str = $krate::node::NODE_NAME;
                let _: fn(&str, &str) -> $krate::node::Config = embedded_config;
            )+
        }

        #[test]
        fn every_node_runs_on_its_embedded_defaults_alone() {
            $(
                let _: $krate::node::Config =
                    embedded_config($krate::node::NODE_NAME, $krate::node::DEFAULT_PARAMS);
            )+
        }

        #[test]
        fn every_node_name_is_its_binary() {
            $(
                assert_eq!(
                    binaries(stringify!($krate)),
                    [$krate::node::NODE_NAME],
                    "the binaries of {}",
                    stringify!($krate)
                );
            )+
        }
    };
}

node_template!(
    learner,
    dmp_executor,
    episode_manager,
    simulator,
    puck_tracker,
    state_publisher,
    game_markers,
    operator,
);
