//! ROS 2 parameters: parameter YAML files, the effective parameters of one node, and their
//! deserialisation into the node's typed configuration struct. No DDS here.
//!
//! # File format
//!
//! As `rcl_yaml_param_parser` reads it (`rcl_yaml_param_parser/src/parse.c`):
//!
//! ```yaml
//! /simulator:              # or `simulator`, `/ns/simulator`, `ns: {simulator: ...}`
//!   ros__parameters:
//!     friction: 0.3
//!     arm:                 # nested keys are flattened with `.`: `arm.max_velocity`
//!       max_velocity: 1.5
//!     zones: [1.4, 1.8, 2.2, 2.6]
//! /**:                     # every node
//!   ros__parameters:
//!     use_sim_time: true
//! ```
//!
//! Node names: `/**` (every node), `/**/name` (that name in any namespace), `/ns/*` (any node
//! directly in `/ns`), `/**/*`, or a plain name (a leading `/` is implied, as rclcpp's
//! `parameter_map_from` adds it). Values are typed as rcl types them (see [`ParamValue`]):
//! quoted scalars are strings, lists must hold one type and must not be empty, aliases are
//! rejected.
//!
//! # Precedence
//!
//! [`NodeParams::resolve`] applies, later winning: each `--params-file` in command-line order,
//! and within one file first the `/**` sections, then the other wildcard sections (`/**/name`,
//! `/ns/*`), then the node's exact name, each group in file order; then all `-p` rules, those
//! for every node before those with a `node:` prefix. So a later file overrides an earlier one
//! even where the earlier one names the node exactly. rclcpp (`resolve_parameter_overrides.cpp`
//! with `parameter_map_from`'s wildcard regex) merges all sections of all files in the order
//! their node names first appeared and parses `-p` rules into the same table in command-line
//! order, so there a `-p` given before a `--params-file` loses to it; here `-p` always wins.
//!
//! # Typed configuration
//!
//! [`NodeParams::deserialize`] builds the node's config struct from the flat names (`arm.gain`
//! is field `gain` of field `arm`), as if every struct had `#[serde(deny_unknown_fields)]`: a
//! key the struct does not have, a value of the wrong type, or a missing key stops with a message
//! that names the key, the file and line it came from, and what was expected:
//!
//! ```text
//! params/sim.yaml:4: /simulator: unknown parameter 'frictoin' (expected one of: friction, arm)
//! ```
//!
//! `use_sim_time` is always accepted at the top level (see [`NodeParams::use_sim_time`]). An
//! integer is accepted where a float is expected (`friction: 1`); rclcpp would refuse it.
//!
//! [`to_params`] is the way back: a configuration struct as the parameters of one group
//! (`hireps.epsilon`, ...), which a launcher passes to a node as `-p` rules and the node reads
//! into the same struct.
//!
//! The deserializer is written by hand (`params/de.rs`) rather than as a value tree fed to the
//! derived `Deserialize` through `serde_path_to_error`. That pair would give the dotted path of
//! a bad value (its file and line could then be looked up by name), and serde's own number
//! visitors already widen integers to floats; but it would not reject unknown keys in a struct
//! without `#[serde(deny_unknown_fields)]` (only a deserializer sees the field list, in
//! `deserialize_struct`, and can name the expected ones), nor accept `use_sim_time` in every
//! config struct, nor place an error about a whole group: a missing key (named with the files
//! it is missing from and the `-p` rule that would set it), or a group that fits no enum variant
//! (at the file and line of its first parameter). The tree of dotted names is built here
//! anyway, so a path crate would add a dependency and remove none of this code.
//!
//! # YAML crate
//!
//! The parser is `saphyr-parser`, the maintained event-level parser of the saphyr project (the
//! successor of yaml-rust/yaml-rust2, pure Rust, two small dependencies). An event parser is
//! needed to do what rcl does: rcl types each scalar from its raw text and quoting style (YAML
//! 1.1 bool words such as `on`, `strtol` base-0 integers such as `0x10`, quoted scalars always
//! strings), and reports line numbers. serde-level crates (`serde_yaml` 0.9, which is archived and
//! deprecated, or its fork `serde_norway`) resolve types with the YAML 1.2 core schema instead, so
//! `yes` would be a string and `"42"` would be indistinguishable from `42` after loading.

mod de;
mod ser;
mod yaml;

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::de::DeserializeOwned;

use crate::args::RosArgs;
use crate::error::{Error, Result};

pub use ser::to_params;

/// How messages name the parameter file compiled into the node `node_name` (as written in
/// code): `embedded params/<node_name>.yaml`, after the file of the repository it is made from,
/// so that it is not mistaken for a `--params-file` of the same name.
pub fn embedded_params_label(node_name: &str) -> String {
    format!("embedded params/{node_name}.yaml")
}
pub(crate) use yaml::parse_value;

/// A ROS 2 parameter value, with the types a parameter file or `-p` rule can give
/// (`rcl_variant_t` without byte arrays, which YAML cannot express).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// `true`, `yes`, `on`, ... (rcl's YAML 1.1 bool words).
    Bool(bool),
    /// An integer (`strtol` base 0: `42`, `-7`, `0x1F`, `010` = 8).
    Integer(i64),
    /// A double (`1.5`, `1e3`, `.inf`, `.nan`).
    Double(f64),
    /// Anything else, and every quoted scalar.
    String(String),
    /// A list of bools.
    BoolArray(Vec<bool>),
    /// A list of integers.
    IntegerArray(Vec<i64>),
    /// A list of doubles.
    DoubleArray(Vec<f64>),
    /// A list of strings.
    StringArray(Vec<String>),
}

impl ParamValue {
    /// The ROS 2 type name (`rcl_interfaces/msg/ParameterType` spelling, lower case).
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::BoolArray(_) => "bool_array",
            ParamValue::IntegerArray(_) => "integer_array",
            ParamValue::DoubleArray(_) => "double_array",
            ParamValue::StringArray(_) => "string_array",
        }
    }
}

impl fmt::Display for ParamValue {
    /// As YAML that a parameter file or `-p` rule reads back as the same value: `0.3`, `1.0`
    /// (a double keeps its decimal point and full precision), `'it''s'` (strings quoted, so
    /// `'true'` stays a string), `[1, 2]`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn quoted(text: &str) -> String {
            format!("'{}'", text.replace('\'', "''"))
        }
        fn list<T>(f: &mut fmt::Formatter<'_>, items: &[T], one: fn(&T) -> String) -> fmt::Result {
            let items: Vec<String> = items.iter().map(one).collect();
            write!(f, "[{}]", items.join(", "))
        }
        match self {
            ParamValue::Bool(v) => write!(f, "{v}"),
            ParamValue::Integer(v) => write!(f, "{v}"),
            ParamValue::Double(v) => write!(f, "{v:?}"),
            ParamValue::String(v) => f.write_str(&quoted(v)),
            ParamValue::BoolArray(v) => list(f, v, |x| x.to_string()),
            ParamValue::IntegerArray(v) => list(f, v, |x| x.to_string()),
            ParamValue::DoubleArray(v) => list(f, v, |x| format!("{x:?}")),
            ParamValue::StringArray(v) => list(f, v, |x| quoted(x)),
        }
    }
}

/// Where a parameter value came from; its `Display` starts every error message about it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A parameter file.
    File {
        /// The path as given to `--params-file` (or to [`ParamFile::parse`]).
        path: String,
        /// The node-name section, normalised (`/simulator`, `/**`).
        section: String,
        /// The 1-based line of the value.
        line: usize,
    },
    /// A `-p` rule.
    CommandLine {
        /// The rule after `-p`, e.g. `friction:=0.3`.
        rule: String,
    },
}

impl fmt::Display for Origin {
    /// `params/sim.yaml:4: /simulator` or `--ros-args -p friction:=0.3`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File {
                path,
                section,
                line,
            } => write!(f, "{path}:{line}: {section}"),
            Origin::CommandLine { rule } => write!(f, "--ros-args -p {rule}"),
        }
    }
}

/// One `-p [node:]name:=value` rule.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamOverride {
    /// The `node:` prefix: the rule then applies only to the node whose fully qualified name is
    /// `/node` (rclcpp matches the prefix as a node-name section, so a node in a namespace is
    /// not reached by it). Without a prefix the rule applies to every node.
    pub node: Option<String>,
    /// The dotted parameter name.
    pub name: String,
    /// The value, typed as in a parameter file.
    pub value: ParamValue,
    /// The rule as given, for messages.
    pub rule: String,
}

/// One node-name section of a parameter file.
#[derive(Debug, Clone, PartialEq)]
struct Section {
    /// Normalised node name or pattern.
    name: String,
    /// Flattened parameters in file order, with their lines.
    params: Vec<(String, ParamValue, usize)>,
}

/// How specific a section name is: `/**` < other wildcards < an exact name.
fn specificity(pattern: &str) -> u8 {
    if pattern == "/**" {
        return 0;
    }
    let (namespace, node) = pattern.rsplit_once('/').unwrap_or(("", pattern));
    u8::from(namespace != "/**") + u8::from(node != "*")
}

/// Whether a normalised section name applies to the node `fqn` (rclcpp's `parameter_map_from`:
/// `/**` is any namespace, `*` is any one node name).
fn section_matches(pattern: &str, fqn: &str) -> bool {
    if pattern == "/**" {
        return true;
    }
    let split = |name: &str| -> (String, String) {
        let (namespace, node) = name.rsplit_once('/').unwrap_or(("", name));
        let namespace = if namespace.is_empty() { "/" } else { namespace };
        (namespace.to_owned(), node.to_owned())
    };
    let (pattern_ns, pattern_node) = split(pattern);
    let (ns, node) = split(fqn);
    (pattern_ns == "/**" || pattern_ns == ns) && (pattern_node == "*" || pattern_node == node)
}

/// A parsed ROS 2 parameter file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamFile {
    path: String,
    sections: Vec<Section>,
}

impl ParamFile {
    /// Parses the text of a parameter file; `path` only labels messages and [`Origin`]s.
    pub fn parse(path: impl Into<String>, text: &str) -> Result<Self> {
        let path = path.into();
        let sections = yaml::parse_file(text, &path)?;
        Ok(Self { path, sections })
    }

    /// Reads and parses a parameter file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let label = path.as_ref().display().to_string();
        let text =
            std::fs::read_to_string(path.as_ref()).map_err(|source| Error::ParamFileRead {
                path: label.clone(),
                source,
            })?;
        Self::parse(label, &text)
    }

    /// The path the file was read from.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The node-name sections in file order, normalised (`/simulator`, `/**`); a section given
    /// twice is listed twice.
    pub fn section_names(&self) -> impl Iterator<Item = &str> {
        self.sections.iter().map(|s| s.name.as_str())
    }
}

/// The effective parameters of one node: every matching section of every file and every
/// applicable `-p` rule, merged (see the module docs for the precedence).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    node: String,
    values: BTreeMap<String, (ParamValue, Origin)>,
    files: Vec<String>,
}

impl NodeParams {
    /// Merges the parameters for the node with fully qualified name `node_fqn`.
    pub fn resolve(node_fqn: &str, files: &[ParamFile], overrides: &[ParamOverride]) -> Self {
        let mut values = BTreeMap::new();
        for file in files {
            let mut sections: Vec<&Section> = file
                .sections
                .iter()
                .filter(|s| section_matches(&s.name, node_fqn))
                .collect();
            sections.sort_by_key(|s| specificity(&s.name));
            for section in sections {
                for (name, value, line) in &section.params {
                    let origin = Origin::File {
                        path: file.path.clone(),
                        section: section.name.clone(),
                        line: *line,
                    };
                    values.insert(name.clone(), (value.clone(), origin));
                }
            }
        }
        let mut rules: Vec<&ParamOverride> = overrides
            .iter()
            .filter(|o| match &o.node {
                None => true,
                Some(node) => section_matches(&format!("/{node}"), node_fqn),
            })
            .collect();
        rules.sort_by_key(|o| o.node.is_some());
        for rule in rules {
            let origin = Origin::CommandLine {
                rule: rule.rule.clone(),
            };
            values.insert(rule.name.clone(), (rule.value.clone(), origin));
        }
        Self {
            node: node_fqn.to_owned(),
            values,
            files: files.iter().map(|f| f.path.clone()).collect(),
        }
    }

    /// Reads the `--params-file`s of `args` and merges them with its `-p` rules for `node_fqn`,
    /// over `defaults` (files compiled into the node, lowest precedence).
    pub fn load(node_fqn: &str, defaults: &[ParamFile], args: &RosArgs) -> Result<Self> {
        let mut files = defaults.to_vec();
        for path in args.params_files() {
            files.push(ParamFile::read(path)?);
        }
        Ok(Self::resolve(node_fqn, &files, args.params()))
    }

    /// The fully qualified node name these parameters are for.
    pub fn node(&self) -> &str {
        &self.node
    }

    /// One parameter's value.
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.get(name).map(|(value, _)| value)
    }

    /// Where one parameter's value came from.
    pub fn origin(&self, name: &str) -> Option<&Origin> {
        self.values.get(name).map(|(_, origin)| origin)
    }

    /// All parameters, by name.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &ParamValue)> {
        self.values
            .iter()
            .map(|(name, (value, _))| (name.as_str(), value))
    }

    /// The `use_sim_time` parameter (default `false`); it must be a bool, as rclcpp requires.
    pub fn use_sim_time(&self) -> Result<bool> {
        match self.values.get("use_sim_time") {
            None => Ok(false),
            Some((ParamValue::Bool(b), _)) => Ok(*b),
            Some((other, origin)) => Err(Error::Config(format!(
                "{origin}: parameter 'use_sim_time' must be a bool, found {} {other}",
                other.type_name()
            ))),
        }
    }

    /// Deserialises the parameters into the node's configuration struct, rejecting unknown keys
    /// (see the module docs).
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T> {
        de::from_params(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(path: &str, text: &str) -> ParamFile {
        ParamFile::parse(path, text).unwrap_or_else(|e| panic!("{e}"))
    }

    fn double(params: &NodeParams, name: &str) -> f64 {
        match params.get(name) {
            Some(ParamValue::Double(x)) => *x,
            other => panic!("{name}: {other:?}"),
        }
    }

    fn syntax_error(text: &str) -> String {
        ParamFile::parse("bad.yaml", text).unwrap_err().to_string()
    }

    /// rcl: nested maps under `ros__parameters` are flattened with `.`.
    #[test]
    fn nested_keys_flatten_with_dots() {
        let f = file(
            "p.yaml",
            "simulator:\n  ros__parameters:\n    friction: 0.3\n    arm:\n      gains: [1, 2]\n      limits: {vel: 1.5, name: lwr}\n",
        );
        let p = NodeParams::resolve("/simulator", &[f], &[]);
        let names: Vec<&str> = p.iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            ["arm.gains", "arm.limits.name", "arm.limits.vel", "friction"]
        );
        assert_eq!(
            p.get("arm.gains"),
            Some(&ParamValue::IntegerArray(vec![1, 2]))
        );
        assert_eq!(
            p.get("arm.limits.name"),
            Some(&ParamValue::String("lwr".into()))
        );
        assert_eq!(
            p.origin("arm.limits.vel"),
            Some(&Origin::File {
                path: "p.yaml".into(),
                section: "/simulator".into(),
                line: 6
            })
        );
    }

    /// rcl's namespace tracker: node-name keys before `ros__parameters` nest as namespaces;
    /// rclcpp adds the leading `/`.
    #[test]
    fn node_names_nest_and_normalise() {
        let f = file(
            "p.yaml",
            "ns:\n  sim:\n    ros__parameters: {a: 1}\n/abs/sim2:\n  ros__parameters: {a: 2}\nplain:\n  ros__parameters: {a: 3}\n",
        );
        let names: Vec<&str> = f.section_names().collect();
        assert_eq!(names, ["/ns/sim", "/abs/sim2", "/plain"]);
        let p = NodeParams::resolve("/ns/sim", std::slice::from_ref(&f), &[]);
        assert_eq!(p.get("a"), Some(&ParamValue::Integer(1)));
        assert_eq!(NodeParams::resolve("/sim", &[f], &[]).get("a"), None);
    }

    /// rclcpp `parameter_map_from`: `/**` any node, `/**/name` that name anywhere, `/ns/*` any
    /// node in `/ns`; specific sections override wildcards regardless of order in the file.
    #[test]
    fn wildcards_match_and_yield_to_specific_sections() {
        let f = file(
            "p.yaml",
            "/simulator:\n  ros__parameters: {x: 3.0}\n/**:\n  ros__parameters: {x: 1.0, y: 1.0, z: 1.0}\n/**/simulator:\n  ros__parameters: {x: 2.0, y: 2.0}\n/hw/*:\n  ros__parameters: {w: 4.0}\n",
        );
        let p = NodeParams::resolve("/simulator", std::slice::from_ref(&f), &[]);
        assert_eq!(double(&p, "x"), 3.0);
        assert_eq!(double(&p, "y"), 2.0);
        assert_eq!(double(&p, "z"), 1.0);
        assert_eq!(p.get("w"), None);
        let q = NodeParams::resolve("/hw/simulator", std::slice::from_ref(&f), &[]);
        assert_eq!(double(&q, "x"), 2.0);
        assert_eq!(double(&q, "w"), 4.0);
        let r = NodeParams::resolve("/hw/deep/simulator", &[f], &[]);
        assert_eq!(r.get("w"), None, "/hw/* is one level only");
        assert_eq!(double(&r, "x"), 2.0);
    }

    /// Later files win, even over a more specific section of an earlier file; -p wins over files;
    /// node-prefixed -p over plain -p; `node:` matches `/node` only (rclcpp section semantics).
    #[test]
    fn precedence_files_in_order_then_command_line() {
        let a = file(
            "a.yaml",
            "/sim:\n  ros__parameters: {x: 1.0, y: 1.0, z: 1.0}\n",
        );
        let b = file("b.yaml", "/**:\n  ros__parameters: {x: 2.0, y: 2.0}\n");
        let rule = |node: Option<&str>, name: &str, value: f64| ParamOverride {
            node: node.map(str::to_owned),
            name: name.into(),
            value: ParamValue::Double(value),
            rule: format!("{name}:={value}"),
        };
        let overrides = [
            rule(Some("sim"), "y", 4.0),
            rule(None, "y", 3.0),
            rule(Some("other"), "z", 9.0),
        ];
        let p = NodeParams::resolve("/sim", &[a.clone(), b.clone()], &overrides);
        assert_eq!(double(&p, "x"), 2.0);
        assert_eq!(double(&p, "y"), 4.0);
        assert_eq!(double(&p, "z"), 1.0);
        assert_eq!(
            p.origin("y"),
            Some(&Origin::CommandLine {
                rule: "y:=4".into()
            })
        );
        let q = NodeParams::resolve("/ns/sim", &[a, b], &overrides);
        assert_eq!(double(&q, "y"), 3.0, "sim: prefix does not reach /ns/sim");
    }

    #[test]
    fn use_sim_time_must_be_bool() {
        let f = file("p.yaml", "/**:\n  ros__parameters: {use_sim_time: 1}\n");
        let e = NodeParams::resolve("/n", &[f], &[])
            .use_sim_time()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.yaml:2: /**: parameter 'use_sim_time' must be a bool, found integer 1"
        );
        let g = file("p.yaml", "/**:\n  ros__parameters: {use_sim_time: on}\n");
        assert!(NodeParams::resolve("/n", &[g], &[]).use_sim_time().unwrap());
        assert!(!NodeParams::resolve("/n", &[], &[]).use_sim_time().unwrap());
    }

    #[test]
    fn empty_files_and_documents_hold_nothing() {
        assert!(file("e.yaml", "").section_names().next().is_none());
        assert!(
            file("e.yaml", "# only a comment\n---\n")
                .section_names()
                .next()
                .is_none()
        );
        assert!(
            file("e.yaml", "sim:\n  ros__parameters: {}\n")
                .section_names()
                .eq(["/sim"])
        );
    }

    /// rcl's parse errors, each naming file and line.
    #[test]
    fn syntax_errors_name_file_and_line() {
        assert_eq!(
            syntax_error("sim:\n  ros__parameters:\n    a: [1, 2.5]\n"),
            "bad.yaml:3: list 'a' mixes types: it starts with integer values but has double 2.5 \
             (all items of a list must have one type; quote strings, write 1.0 for doubles)"
        );
        assert_eq!(
            syntax_error("sim:\n  friction: 0.3\n"),
            "bad.yaml:2: 'friction' has a value outside ros__parameters: parameters go under \
             <node_name>: ros__parameters:"
        );
        assert_eq!(
            syntax_error("ros__parameters:\n  a: 1\n"),
            "bad.yaml:1: no node name before ros__parameters"
        );
        assert!(
            syntax_error("sim:\n  ros__parameters:\n    a:\n")
                .starts_with("bad.yaml:3: parameter 'a' has no value")
        );
        assert!(syntax_error("sim:\n  ros__parameters:\n").contains("must be a map of parameters"));
        assert!(syntax_error("sim:\n  ros__parameters:\n    a: []\n").contains("empty list"));
        assert!(syntax_error("sim:\n  ros__parameters:\n    a: [[1]]\n").contains("nested lists"));
        assert!(
            syntax_error("sim:\n  ros__parameters:\n    a: [{b: 1}]\n").contains("holds a map")
        );
        assert!(syntax_error("sim:\n  ros__parameters:\n    a: {}\n").contains("'a' has no value"));
        assert!(
            syntax_error("sim:\n  ros__parameters:\n    a: &v 1\n    b: *v\n").contains("aliases")
        );
        assert!(syntax_error("- a\n- b\n").starts_with("bad.yaml:1: a list outside"));
        assert!(syntax_error("just text\n").contains("not a scalar"));
        assert!(syntax_error("sim:\n  ros__parameters:\n    a: [1\n").starts_with("bad.yaml:"));
        let bad_node = syntax_error("9sim:\n  ros__parameters: {a: 1}\n");
        assert!(
            bad_node.starts_with("bad.yaml:2: '/9sim' is not a node name"),
            "{bad_node}"
        );
        let bad_wild = syntax_error("/*/sim:\n  ros__parameters: {a: 1}\n");
        assert!(
            bad_wild.contains("'/*/sim' is not a node name"),
            "{bad_wild}"
        );
    }

    #[test]
    fn missing_file_names_the_path() {
        let e = ParamFile::read("/nonexistent/params.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("/nonexistent/params.yaml: cannot read parameter file"),
            "{e}"
        );
    }

    #[test]
    fn values_display_like_yaml() {
        assert_eq!(ParamValue::Double(1.0).to_string(), "1.0");
        assert_eq!(ParamValue::String("a".into()).to_string(), "'a'");
        assert_eq!(ParamValue::IntegerArray(vec![1, 2]).to_string(), "[1, 2]");
        assert_eq!(
            ParamValue::StringArray(vec!["x".into()]).to_string(),
            "['x']"
        );
        assert_eq!(
            ParamValue::DoubleArray(vec![0.5]).type_name(),
            "double_array"
        );
    }
}
