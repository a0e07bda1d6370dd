//! ROS 2 names: validation, expansion of relative and private names, and remapping, as rcl does
//! them (`validate_topic_name.c`, `expand_topic_name.c`, `remap.c`, `node.c`) and as the design
//! article "Topic and Service name mapping to DDS" states the rules. No DDS here.
//!
//! | written in code | node `/hockey/sim` (namespace `/hockey`) |
//! |---|---|
//! | `joint_states` (relative) | `/hockey/joint_states` |
//! | `/clock` (absolute) | `/clock` |
//! | `~/debug` (private) | `/hockey/sim/debug` |
//! | `{node}/out` | `/hockey/sim/out` |
//!
//! Remap rules are then applied to the expanded name: the first `-r from:=to` whose expanded
//! `from` equals it wins (rcl's `_rcl_remap_first_match`), and its `to` is expanded the same way.

use crate::args::{RemapKind, RemapRule, RosArgs};
use crate::error::{Error, Result};

/// Longest fully qualified topic or service name (`RMW_TOPIC_MAX_NAME_LENGTH`, 255 less 8
/// reserved for DDS prefixes).
pub const MAX_TOPIC_NAME_LENGTH: usize = 247;
/// Longest node name (`RMW_NODE_NAME_MAX_NAME_LENGTH`).
pub const MAX_NODE_NAME_LENGTH: usize = 255;
/// Longest namespace (`RMW_NAMESPACE_MAX_LENGTH`, leaving room for `/` and a node name).
pub const MAX_NAMESPACE_LENGTH: usize = MAX_TOPIC_NAME_LENGTH - 2;

/// Whether a name is a topic or a service name (a remap rule can be limited to one kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NameKind {
    /// A topic name.
    Topic,
    /// A service name.
    Service,
}

fn invalid(kind: &'static str, name: &str, reason: impl Into<String>) -> Error {
    Error::InvalidName {
        kind,
        name: name.to_owned(),
        reason: reason.into(),
    }
}

/// Checks a topic or service name as written (relative, absolute, `~/private`, `{sub}`), by
/// `rcl_validate_topic_name` plus the article's "no repeated `/` or `_`" (ros2-client refuses
/// `__` too).
pub fn validate_topic_name(name: &str) -> Result<()> {
    let bad = |reason: String| Err(invalid("topic name", name, reason));
    if name.is_empty() {
        return bad("must not be empty".into());
    }
    if name.ends_with('/') {
        return bad("must not end with '/'".into());
    }
    let mut substitution: Option<usize> = None;
    for (i, c) in name.char_indices() {
        match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' | '_' => {}
            '/' if substitution.is_some() => return bad("'/' inside a {substitution}".into()),
            '/' => {}
            '~' if i == 0 => {}
            '~' => return bad("'~' is only allowed at the start".into()),
            '{' if substitution.is_some() => return bad("nested '{'".into()),
            '{' => substitution = Some(i),
            '}' => {
                let Some(start) = substitution.take() else {
                    return bad("'}' without '{'".into());
                };
                let inner = &name[start + 1..i];
                if inner.is_empty() || inner.starts_with(|c: char| c.is_ascii_digit()) {
                    return bad(format!("'{{{inner}}}' is not a substitution"));
                }
            }
            other => {
                return bad(format!(
                    "contains '{other}': only letters, digits, '_', '/', a leading '~' and \
                     {{substitutions}} are allowed"
                ));
            }
        }
    }
    if substitution.is_some() {
        return bad("'{' without '}'".into());
    }
    if name.starts_with('~') && name.len() > 1 && !name.starts_with("~/") {
        return bad("'~' must be followed by '/'".into());
    }
    if name.contains("//") {
        return bad("must not contain '//'".into());
    }
    if name.contains("__") {
        return bad("must not contain '__'".into());
    }
    if let Some(part) = name
        .split('/')
        .find(|part| part.starts_with(|c: char| c.is_ascii_digit()))
    {
        return bad(format!(
            "a name part must not start with a digit ('{part}')"
        ));
    }
    Ok(())
}

/// Checks an expanded, fully qualified topic or service name (`rmw_validate_full_topic_name`).
pub fn validate_full_name(name: &str) -> Result<()> {
    validate_topic_name(name)?;
    let bad = |reason: &str| Err(invalid("topic name", name, reason));
    if !name.starts_with('/') {
        return bad("must be absolute after expansion");
    }
    if name.contains(['~', '{', '}']) {
        return bad("must not contain '~' or substitutions after expansion");
    }
    if name.len() > MAX_TOPIC_NAME_LENGTH {
        return bad("is longer than 247 characters");
    }
    Ok(())
}

/// Checks a node name (`rmw_validate_node_name`): letters, digits and `_`, not starting with a
/// digit, at most 255 characters.
pub fn validate_node_name(name: &str) -> Result<()> {
    let bad = |reason: String| Err(invalid("node name", name, reason));
    if name.is_empty() {
        return bad("must not be empty".into());
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return bad(format!(
            "contains '{c}': only letters, digits and '_' are allowed"
        ));
    }
    if name.starts_with(|c: char| c.is_ascii_digit()) {
        return bad("must not start with a digit".into());
    }
    if name.len() > MAX_NODE_NAME_LENGTH {
        return bad("is longer than 255 characters".into());
    }
    Ok(())
}

/// Checks an absolute namespace (`rmw_validate_namespace`): `/`, or `/` followed by parts of
/// letters, digits and `_` joined by `/`, none starting with a digit.
pub fn validate_namespace(namespace: &str) -> Result<()> {
    let bad = |reason: String| Err(invalid("namespace", namespace, reason));
    if namespace == "/" {
        return Ok(());
    }
    if !namespace.starts_with('/') {
        return bad("must start with '/'".into());
    }
    if namespace.ends_with('/') {
        return bad("must not end with '/'".into());
    }
    if namespace.contains("//") {
        return bad("must not contain '//'".into());
    }
    if let Some(c) = namespace
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '/'))
    {
        return bad(format!(
            "contains '{c}': only letters, digits, '_' and '/' are allowed"
        ));
    }
    if let Some(part) = namespace
        .split('/')
        .find(|part| part.starts_with(|c: char| c.is_ascii_digit()))
    {
        return bad(format!("a part must not start with a digit ('{part}')"));
    }
    if namespace.len() > MAX_NAMESPACE_LENGTH {
        return bad("is longer than 245 characters".into());
    }
    Ok(())
}

/// The fully qualified name of a node: `/ns/node`, or `/node` in the root namespace.
pub fn node_fqn(node_name: &str, namespace: &str) -> String {
    if namespace == "/" {
        format!("/{node_name}")
    } else {
        format!("{namespace}/{node_name}")
    }
}

/// Expands a topic or service name for a node, as `rcl_expand_topic_name` does: `~` is the
/// node's fully qualified name, `{node}` its name, `{ns}` and `{namespace}` its namespace, and a
/// relative name is put in the node's namespace. The result is validated as a full name.
pub fn expand_name(name: &str, node_name: &str, namespace: &str) -> Result<String> {
    validate_topic_name(name)?;
    let private = node_fqn(node_name, namespace);
    let mut expanded = match name.strip_prefix('~') {
        Some(rest) => format!("{private}{rest}"),
        None => name.to_owned(),
    };
    while let Some(start) = expanded.find('{') {
        // Braces are balanced: validate_topic_name checked them.
        let Some(len) = expanded[start..].find('}') else {
            break;
        };
        let end = start + len;
        let replacement = match &expanded[start + 1..end] {
            "node" => node_name,
            "ns" | "namespace" => namespace,
            other => {
                return Err(invalid(
                    "topic name",
                    name,
                    format!(
                        "unknown substitution '{{{other}}}' (known: {{node}}, {{ns}}, \
                         {{namespace}})"
                    ),
                ));
            }
        };
        expanded.replace_range(start..=end, replacement);
    }
    // `{ns}/x` in the root namespace would give `//x`.
    if expanded.starts_with("//") {
        expanded.remove(0);
    }
    if !expanded.starts_with('/') {
        expanded = if namespace == "/" {
            format!("/{expanded}")
        } else {
            format!("{namespace}/{expanded}")
        };
    }
    validate_full_name(&expanded)?;
    Ok(expanded)
}

/// A namespace as given in code: empty is `/`, a relative one is made absolute (rclcpp).
fn absolute_namespace(namespace: &str) -> String {
    if namespace.starts_with('/') {
        namespace.to_owned()
    } else {
        format!("/{namespace}")
    }
}

fn rule_applies(rule: &RemapRule, node_name: &str) -> bool {
    rule.node.as_deref().is_none_or(|n| n == node_name)
}

/// A node's name and namespace after `__node`/`__ns` remapping, and the remap rules that apply
/// to its topics and services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameResolver {
    node_name: String,
    namespace: String,
    remaps: Vec<RemapRule>,
}

impl NameResolver {
    /// The node as written in code (`default_node_name`, `default_namespace`; `""` is `/`), then
    /// renamed by the first matching `__node` rule (whose `node:` prefix is compared with the
    /// name in code) and moved by the first matching `__ns` rule (prefix compared with the new
    /// name), as `rcl_node_init` does.
    pub fn new(default_node_name: &str, default_namespace: &str, args: &RosArgs) -> Result<Self> {
        validate_node_name(default_node_name)?;
        let default_namespace = absolute_namespace(default_namespace);
        validate_namespace(&default_namespace)?;
        let node_name = args
            .remaps()
            .iter()
            .find_map(|rule| match &rule.kind {
                RemapKind::NodeName(name) if rule_applies(rule, default_node_name) => {
                    Some(name.clone())
                }
                _ => None,
            })
            .unwrap_or_else(|| default_node_name.to_owned());
        let namespace = args
            .remaps()
            .iter()
            .find_map(|rule| match &rule.kind {
                RemapKind::Namespace(ns) if rule_applies(rule, &node_name) => Some(ns.clone()),
                _ => None,
            })
            .unwrap_or(default_namespace);
        let remaps = args
            .remaps()
            .iter()
            .filter(|rule| matches!(rule.kind, RemapKind::Name { .. }))
            .filter(|rule| rule_applies(rule, &node_name))
            .cloned()
            .collect();
        Ok(Self {
            node_name,
            namespace,
            remaps,
        })
    }

    /// The node's name.
    pub fn node_name(&self) -> &str {
        &self.node_name
    }

    /// The node's namespace (absolute).
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node's fully qualified name, which selects its parameter-file sections.
    pub fn fully_qualified_name(&self) -> String {
        node_fqn(&self.node_name, &self.namespace)
    }

    /// The fully qualified name a topic written as `name` in code gets.
    pub fn resolve_topic(&self, name: &str) -> Result<String> {
        self.resolve(name, NameKind::Topic)
    }

    /// The fully qualified name a service written as `name` in code gets.
    pub fn resolve_service(&self, name: &str) -> Result<String> {
        self.resolve(name, NameKind::Service)
    }

    fn resolve(&self, name: &str, kind: NameKind) -> Result<String> {
        let expanded = expand_name(name, &self.node_name, &self.namespace)?;
        for rule in &self.remaps {
            let RemapKind::Name { from, to, only } = &rule.kind else {
                continue;
            };
            if only.is_some_and(|k| k != kind) {
                continue;
            }
            if expand_name(from, &self.node_name, &self.namespace)? == expanded {
                return expand_name(to, &self.node_name, &self.namespace);
            }
        }
        Ok(expanded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolver(name: &str, namespace: &str, args: &[&str]) -> NameResolver {
        let mut argv = vec!["--ros-args"];
        argv.extend_from_slice(args);
        let (ros, _) = RosArgs::parse(argv).unwrap();
        NameResolver::new(name, namespace, &ros).unwrap()
    }

    fn topic_error(name: &str) -> String {
        validate_topic_name(name).unwrap_err().to_string()
    }

    /// The naming rules of the design article / rcl_validate_topic_name.
    #[test]
    fn topic_name_rules() {
        for ok in [
            "a", "/a/b_c", "~", "~/x", "{node}/x", "a1/b2", "_hidden", "/a/{ns}",
        ] {
            validate_topic_name(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
        assert_eq!(topic_error(""), "invalid topic name '': must not be empty");
        assert_eq!(
            topic_error("a/"),
            "invalid topic name 'a/': must not end with '/'"
        );
        assert!(topic_error("a b").contains("contains ' '"));
        assert!(topic_error("a-b").contains("contains '-'"));
        assert!(topic_error("a/~b").contains("only allowed at the start"));
        assert!(topic_error("~x").contains("followed by '/'"));
        assert!(topic_error("a//b").contains("'//'"));
        assert!(topic_error("a__b").contains("'__'"));
        assert!(topic_error("1a").contains("must not start with a digit ('1a')"));
        assert!(topic_error("/a/2b").contains("('2b')"));
        assert!(topic_error("{a").contains("without '}'"));
        assert!(topic_error("a}").contains("without '{'"));
        assert!(topic_error("{a{b}}").contains("nested"));
        assert!(topic_error("{}").contains("not a substitution"));
        assert!(topic_error("{a/b}").contains("inside a {substitution}"));
    }

    #[test]
    fn node_name_and_namespace_rules() {
        validate_node_name("sim_2").unwrap();
        assert!(validate_node_name("").is_err());
        assert!(
            validate_node_name("2sim")
                .unwrap_err()
                .to_string()
                .contains("digit")
        );
        assert!(
            validate_node_name("a/b")
                .unwrap_err()
                .to_string()
                .contains("'/'")
        );
        assert!(validate_node_name(&"a".repeat(256)).is_err());
        validate_namespace("/").unwrap();
        validate_namespace("/a/b1").unwrap();
        for bad in ["a", "/a/", "//a", "/a-b", "/1a", "/a//b"] {
            assert!(validate_namespace(bad).is_err(), "{bad}");
        }
        assert!(validate_full_name(&format!("/{}", "a".repeat(247))).is_err());
    }

    /// rcl_expand_topic_name: relative, absolute, private and substitutions.
    #[test]
    fn expansion() {
        let e = |name| expand_name(name, "sim", "/hockey").unwrap();
        assert_eq!(e("joint_states"), "/hockey/joint_states");
        assert_eq!(e("/clock"), "/clock");
        assert_eq!(e("~"), "/hockey/sim");
        assert_eq!(e("~/debug"), "/hockey/sim/debug");
        assert_eq!(e("{node}/out"), "/hockey/sim/out");
        assert_eq!(e("{ns}/x"), "/hockey/x");
        assert!(
            expand_name("/a/{namespace}", "sim", "/hockey").is_err(),
            "gives /a//hockey"
        );
        let root = |name| expand_name(name, "sim", "/").unwrap();
        assert_eq!(root("joint_states"), "/joint_states");
        assert_eq!(root("~/debug"), "/sim/debug");
        assert_eq!(root("{ns}/x"), "/x");
        assert!(
            expand_name("{nodes}/x", "sim", "/")
                .unwrap_err()
                .to_string()
                .contains("unknown substitution '{nodes}'")
        );
    }

    /// rcl_node_init: __node first (prefix = name in code), then __ns (prefix = new name); the
    /// first matching rule wins.
    #[test]
    fn node_and_namespace_remaps() {
        let r = resolver("simulator", "", &[]);
        assert_eq!((r.node_name(), r.namespace()), ("simulator", "/"));
        assert_eq!(r.fully_qualified_name(), "/simulator");
        let r = resolver(
            "simulator",
            "hockey",
            &[
                "-r",
                "other:__node:=x",
                "-r",
                "__node:=sim",
                "-r",
                "__node:=ignored",
                "-r",
                "simulator:__ns:=/no",
                "-r",
                "sim:__ns:=/lab",
            ],
        );
        assert_eq!(r.fully_qualified_name(), "/lab/sim");
        let r = resolver("simulator", "hockey", &[]);
        assert_eq!(r.fully_qualified_name(), "/hockey/simulator");
    }

    /// rcl remap.c: rules match the expanded name; first match wins; node prefixes and
    /// rostopic:// / rosservice:// restrict rules; replacements are expanded too.
    #[test]
    fn topic_remaps() {
        let r = resolver(
            "sim",
            "/hockey",
            &[
                "-r",
                "joint_states:=/arm/joint_states",
                "-r",
                "/hockey/joint_states:=never",
                "-r",
                "other:clock:=/other_clock",
                "-r",
                "sim:~/debug:=dbg",
                "-r",
                "rosservice://reset:=/world/reset",
                "-r",
                "rostopic://status:=~/status",
            ],
        );
        assert_eq!(
            r.resolve_topic("joint_states").unwrap(),
            "/arm/joint_states"
        );
        assert_eq!(
            r.resolve_topic("/hockey/joint_states").unwrap(),
            "/arm/joint_states"
        );
        assert_eq!(r.resolve_topic("clock").unwrap(), "/hockey/clock");
        assert_eq!(r.resolve_topic("~/debug").unwrap(), "/hockey/dbg");
        assert_eq!(r.resolve_topic("reset").unwrap(), "/hockey/reset");
        assert_eq!(r.resolve_service("reset").unwrap(), "/world/reset");
        assert_eq!(r.resolve_topic("status").unwrap(), "/hockey/sim/status");
        assert_eq!(r.resolve_service("status").unwrap(), "/hockey/status");
        assert!(r.resolve_topic("bad name").is_err());
    }
}
