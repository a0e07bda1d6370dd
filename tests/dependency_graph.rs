//! The nodes that need the robot but not the physics build without it: dmp_executor,
//! episode_manager and puck_tracker (default features, so with their DDS runners) have neither
//! rapier3d nor the simulator among their normal dependencies, and robot_model has neither the
//! physics nor DDS; the episode loop has neither the learner nor DDS, and the episode manager
//! does not link the learner. Read from `cargo tree --offline` (the lock file and the local
//! registry cache; no network, no build).

use std::collections::BTreeSet;
use std::process::Command;

/// The names of the packages `cargo tree --offline --prefix none <args>` lists.
fn tree(args: &[&str]) -> BTreeSet<String> {
    let output = Command::new(env!("CARGO"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["tree", "--offline", "--prefix", "none"])
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `cargo tree {args:?}`: {e}"));
    assert!(
        output.status.success(),
        "`cargo tree {args:?}` failed ({}):\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout)
        .expect("cargo tree prints UTF-8")
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

/// The names of the packages in the normal-dependency tree of `package` (itself included), with
/// its default features.
fn normal_dependencies(package: &str) -> BTreeSet<String> {
    let names = tree(&["-e", "normal", "-p", package]);
    assert!(
        names.contains(package),
        "`cargo tree -p {package}` does not list {package} itself: {names:?}"
    );
    names
}

#[test]
fn nodes_without_physics_do_not_pull_in_rapier3d() {
    for package in ["dmp_executor", "episode_manager", "puck_tracker"] {
        let names = normal_dependencies(package);
        // The default features were in effect: the DDS runner (`ros`) is there.
        assert!(
            names.contains("ros2-client"),
            "{package}: no ros2-client, so not the default features: {names:?}"
        );
        assert!(names.contains("robot_model"), "{package}: {names:?}");
        for unwanted in ["rapier3d", "simulator"] {
            assert!(
                !names.contains(unwanted),
                "{package} depends on {unwanted} (cargo tree -e normal -p {package} -i {unwanted})"
            );
        }
    }
}

#[test]
fn robot_model_has_neither_physics_nor_dds() {
    let names = normal_dependencies("robot_model");
    for unwanted in ["rapier3d", "ros2-client", "simulator", "serde_yaml"] {
        assert!(
            !names.contains(unwanted),
            "robot_model depends on {unwanted} (cargo tree -e normal -p robot_model -i {unwanted})"
        );
    }
}

/// The episode loop is what the episode manager and the learner share: it links neither the
/// learner nor DDS.
#[test]
fn the_episode_loop_has_neither_the_learner_nor_dds() {
    let names = normal_dependencies("episode_loop");
    for unwanted in ["learner", "ros2-client", "rustdds", "ros_common"] {
        assert!(
            !names.contains(unwanted),
            "episode_loop depends on {unwanted} (cargo tree -e normal -p episode_loop -i {unwanted})"
        );
    }
}

/// The episode manager runs the loop against a learner behind a transport: it does not link the
/// learner (its tests do).
#[test]
fn the_episode_manager_does_not_link_the_learner() {
    let names = normal_dependencies("episode_manager");
    assert!(names.contains("episode_loop"), "{names:?}");
    assert!(
        !names.contains("learner"),
        "episode_manager depends on the learner (cargo tree -e normal -p episode_manager -i learner)"
    );
}

/// One YAML reader for parameter files (ros_config's, rcl's rules): serde_yaml (archived, other
/// typing rules) is nowhere in the workspace, not even among the tests' dependencies.
#[test]
fn the_workspace_has_no_serde_yaml() {
    let names = tree(&["--workspace", "-e", "normal,dev,build"]);
    assert!(names.contains("ros_config"), "{names:?}");
    assert!(
        !names.contains("serde_yaml"),
        "serde_yaml is back (cargo tree --workspace -e normal,dev,build -i serde_yaml)"
    );
}
