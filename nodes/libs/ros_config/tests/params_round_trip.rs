//! `params::to_params` and `NodeParams::deserialize` are each other's inverse: a configuration
//! struct written as the `-p` rules a launcher passes (`name:=value`, the value by
//! `ParamValue`'s `Display`) and read back by the node is the same struct, every double to
//! the bit (but subnormal doubles, which rcl's parser refuses and `to_params` too).

use proptest::prelude::*;
use ros_config::params::to_params;
use ros_config::{NodeParams, RosArgs};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum KappaMode {
    Absolute,
    RelativeToCurrent,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Start {
    Random,
    Fixed { x_m: f64, y_m: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Zones {
    centre: Vec<f64>,
    edges: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Model {
    virtual_episodes: usize,
    max_latent_fraction: f64,
    pool_steps: bool,
    zones: Zones,
    /// Left out when `None`: ROS 2 parameters have no null.
    label: Option<String>,
    limit: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    epsilon: f64,
    kappa_mode: KappaMode,
    start: Start,
    seed: u64,
    offsets: Vec<i64>,
    joints: Vec<String>,
    flags: Vec<bool>,
    model: Model,
}

fn config() -> Config {
    Config {
        epsilon: 0.5,
        kappa_mode: KappaMode::RelativeToCurrent,
        start: Start::Fixed {
            x_m: 1.2,
            y_m: -0.1,
        },
        seed: 7,
        offsets: vec![-3, 0, 12],
        joints: vec!["lwr_joint_1".into(), "it's".into(), "true".into()],
        flags: vec![true, false],
        model: Model {
            virtual_episodes: 150,
            max_latent_fraction: 0.9,
            pool_steps: true,
            zones: Zones {
                centre: vec![0.0, 0.0],
                edges: vec![1.4, 1.8, 2.2, 2.6],
            },
            label: None,
            limit: Some(1.0),
        },
    }
}

/// `config` as the group `group` of `-p` rules, read back by the node `/node`.
fn round_trip<T: Serialize + DeserializeOwned>(config: &T) -> T {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Node<T> {
        group: T,
    }
    let params = to_params("group", config).unwrap_or_else(|e| panic!("{e}"));
    let mut argv = vec!["node".to_owned(), "--ros-args".to_owned()];
    for (name, value) in &params {
        argv.extend(["-p".to_owned(), format!("{name}:={value}")]);
    }
    let (args, _) = RosArgs::parse(argv).unwrap_or_else(|e| panic!("{e}"));
    let node: Node<T> = NodeParams::load("/node", &[], &args)
        .and_then(|params| params.deserialize())
        .unwrap_or_else(|e| panic!("{e}"));
    node.group
}

#[test]
fn a_configuration_comes_back_as_it_went() {
    let config = config();
    assert_eq!(round_trip(&config), config);
    let random = Config {
        start: Start::Random,
        kappa_mode: KappaMode::Absolute,
        ..config
    };
    assert_eq!(round_trip(&random), random);
}

#[test]
fn none_is_left_out_and_read_back_as_none() {
    let params = to_params("group", &config()).unwrap();
    let names: Vec<&str> = params.iter().map(|(name, _)| name.as_str()).collect();
    assert!(!names.contains(&"group.model.label"), "{names:?}");
    assert!(names.contains(&"group.model.limit"), "{names:?}");
}

proptest! {
    // A failing case is printed; there is no lib.rs beside this test to keep it in.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_double_and_integer_comes_back_to_the_bit(
        epsilon in any::<f64>().prop_filter("a double rcl reads", |x| x.is_finite() && !x.is_subnormal()),
        edge in -1e300..1e300_f64,
        seed in 0..=i64::MAX as u64,
        offset in any::<i64>(),
    ) {
        let mut config = config();
        config.epsilon = epsilon;
        config.model.zones.edges = vec![edge, -edge];
        config.seed = seed;
        config.offsets = vec![offset];
        let back = round_trip(&config);
        prop_assert_eq!(back.epsilon.to_bits(), epsilon.to_bits());
        prop_assert_eq!(&back, &config);
    }
}
