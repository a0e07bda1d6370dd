//! params/learner.yaml (compiled into the node) parses into the node's configuration and agrees
//! with the assets the rest of the system uses: the demonstration and the URDF.

use learner::node::{Algorithm, Config, DEFAULT_PARAMS};
use learner::{HirepsConfig, ModelConfig};
use robot_model::kinematics::DEFAULT_STICK_LINK;
use robot_model::{Demonstration, RobotModel, assets};
use ros_common::{NodeParams, ParamFile, RosArgs};

fn config(args: &[&str]) -> anyhow::Result<Config> {
    let file = ParamFile::parse("params/learner.yaml", DEFAULT_PARAMS)?;
    let (args, _) = RosArgs::parse(args.iter().copied())?;
    Ok(NodeParams::resolve("/learner", &[file], args.params()).deserialize()?)
}

#[test]
fn params_file_matches_the_demonstration_and_the_urdf() -> anyhow::Result<()> {
    let config = config(&[])?;
    let demonstration = Demonstration::from_csv_str(assets::DEMONSTRATION)?;
    assert_eq!(config.initial_mean, demonstration.omega().to_vec());
    let robot = RobotModel::from_urdf_str(assets::URDF, DEFAULT_STICK_LINK)?;
    let joints: Vec<&str> = robot.joint_names().collect();
    assert_eq!(config.joint_names, joints);
    assert_eq!(
        config.primitive_duration_s,
        demonstration.trajectory().duration()
    );
    assert_eq!(config.initial_std, [[0.05; 7], [0.25; 7]].concat());
    assert_eq!(config.algorithm, Algorithm::TimeIndexed);
    assert_eq!((config.steps, config.state_dim), (3, 2));
    assert_eq!(config.option_spread, 0.3);
    // The hockey preset's choices that the results of docs/learning.md were measured with.
    let preset = learner::node::hockey_preset()?;
    assert_eq!(config.hireps, preset);
    assert_eq!(
        (
            preset.options,
            preset.episodes_per_iteration,
            preset.reuse_iterations
        ),
        (1, 50, 2)
    );
    assert_eq!(
        (preset.feature_degree, preset.covariance_shrinkage),
        (4, 0.3)
    );
    assert_eq!(config.model, ModelConfig::default());
    assert_eq!(config.checkpoint_dir, "");
    Ok(())
}

/// The model group over -p, as the launcher passes a model-based run's settings.
#[test]
fn model_keys_are_read_and_checked() -> anyhow::Result<()> {
    let config = config(&[
        "--ros-args",
        "-p",
        "algorithm:=model-based",
        "-p",
        "model.virtual_episodes:=40",
        "-p",
        "model.zone_reward.edges_m:=[1.0, 2.0]",
    ])?;
    assert_eq!(config.algorithm, Algorithm::ModelBased);
    assert_eq!(config.model.virtual_episodes, 40);
    assert_eq!(config.model.zone_reward.edges_m, [1.0, 2.0]);
    let e = config_error(&["--ros-args", "-p", "model.virtual_episode:=4"]);
    assert!(e.contains("virtual_episode"), "{e}");
    Ok(())
}

/// The `hireps` group takes the hockey preset for each key it leaves out, and names a key it
/// does not know.
#[test]
fn hireps_keys_override_the_hockey_preset_one_by_one() -> anyhow::Result<()> {
    let config = config(&[
        "--ros-args",
        "-p",
        "hireps.epsilon:=0.3",
        "-p",
        "algorithm:=episodic",
        "-p",
        "seed:=42",
    ])?;
    assert_eq!(
        config.hireps,
        HirepsConfig {
            epsilon: 0.3,
            ..learner::node::hockey_preset()?
        }
    );
    assert_eq!(config.algorithm, Algorithm::Episodic);
    assert_eq!(config.seed, 42);
    let e = config_error(&["--ros-args", "-p", "hireps.epsilonn:=0.3"]);
    assert!(e.contains("epsilonn"), "{e}");
    let e = config_error(&["--ros-args", "-p", "sed:=1"]);
    assert!(e.contains("unknown parameter 'sed'"), "{e}");
    let e = config_error(&["--ros-args", "-p", "algorithm:=greedy"]);
    assert!(e.contains("greedy"), "{e}");
    Ok(())
}

fn config_error(args: &[&str]) -> String {
    config(args)
        .map(|c| format!("{c:?}"))
        .unwrap_or_else(|e| e.to_string())
}
