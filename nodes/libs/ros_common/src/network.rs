//! The project's network rule, checkable from code: DDS discovery multicasts, so anything that
//! opens a participant in a test must run in a private network namespace with only `lo`.

/// The network interfaces of this process's network namespace. `/proc/net/dev` is per namespace;
/// `/sys/class/net` would still show the host's interfaces after a bare `unshare -n`.
pub fn network_interfaces() -> std::io::Result<Vec<String>> {
    let dev = std::fs::read_to_string("/proc/net/dev")?;
    Ok(dev
        .lines()
        .skip(2)
        .filter_map(|line| line.split(':').next())
        .map(|name| name.trim().to_string())
        .collect())
}

/// Panics unless this process's network namespace has only `lo`: the first line of every test
/// that opens a DDS participant, so that a plain `cargo test -- --ignored` on a networked host
/// fails before any packet is sent.
pub fn assert_loopback_only_network() {
    let interfaces = network_interfaces().expect("read /proc/net/dev");
    assert_eq!(
        interfaces,
        ["lo"],
        "DDS tests must run in a loopback-only network namespace (scripts/test.sh or \
         nodes/libs/ros_common/tests/run_in_netns.sh)"
    );
}

#[cfg(test)]
mod tests {
    #[test]
    fn loopback_is_listed() {
        let interfaces = super::network_interfaces().unwrap();
        assert!(interfaces.iter().any(|i| i == "lo"), "{interfaces:?}");
    }
}
