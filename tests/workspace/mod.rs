//! The workspace's packages as `cargo metadata --no-deps` describes them (offline: the lock
//! file and the local registry cache), for the tests that check the manifests.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// The `packages` of `cargo metadata`: each workspace package's name, manifest path,
/// description, dependencies and targets.
pub fn packages() -> Vec<Value> {
    let output = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let mut metadata: Value =
        serde_json::from_slice(&output.stdout).expect("cargo metadata is JSON");
    match metadata["packages"].take() {
        Value::Array(packages) => packages,
        other => panic!("cargo metadata: packages is {other}"),
    }
}
