//! Property tests: the pure parsers never panic, whatever the arguments or YAML text, and a
//! generated parameter file reads back the values written into it.

use std::collections::BTreeMap;

use proptest::prelude::*;
use ros_config::names::{self, NameResolver};
use ros_config::{NodeParams, ParamFile, ParamValue, RosArgs};

/// Arguments mixing ROS flags with rule-like and arbitrary strings.
fn arg() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::sample::select(vec![
            "--ros-args", "--", "-r", "--remap", "-p", "--param", "--params-file", "--log-level",
            "--enable-rosout-logs", "-e", "__node:=n", "__ns:=/a/b", "a:=b", "x:=[1, 2.5]",
            "n:x:=on", "~/p:=q", "rostopic://t:=u", "debug", "x:=", ":=",
        ])
        .prop_map(str::to_owned),
        4 => "[a-z_~/{}:=*.,\\[\\] 0-9'\"\\\\-]{0,16}",
        1 => any::<String>(),
    ]
}

/// A valid parameter file, for mutation.
const SAMPLE: &str = "\
/simulator:
  ros__parameters:
    friction: 0.3
    arm: {gains: [1, 2], name: 'lwr', on: yes}
    zones:
      - 1.4
      - 1.8
/**:
  ros__parameters:
    use_sim_time: true
ns:
  n:
    ros__parameters: {c: {d: [3, 4], e: off}, a: 1e3, b: [x, z]}
";

/// YAML-ish text: the characters YAML gives meaning to, with line breaks and indentation; any
/// text; and the valid sample with a few characters replaced, to reach the deeper states.
fn yamlish() -> impl Strategy<Value = String> {
    let edits = prop::collection::vec((0..SAMPLE.len(), "[ -~\n]"), 1..4);
    prop_oneof![
        3 => "([a-z_/*]{0,6}(: |:\n  |- |, |\\[|\\]|\\{|\\}|'|\"|&a |\\*a|!!str |\\|\n  |#|~|\n| ){1,3}){0,30}",
        1 => any::<String>(),
        1 => prop::collection::vec("[ -~\n]", 0..200).prop_map(|c| c.concat()),
        3 => edits.prop_map(|edits| {
            let mut text = SAMPLE.to_owned();
            for (at, with) in edits {
                // SAMPLE and the replacements are ASCII, so every index is a char boundary.
                text.replace_range(at..=at, &with);
            }
            text
        }),
    ]
}

/// Deserializes into untyped values (the deserializer's `deserialize_any` paths) and a typed
/// struct (its typed and error paths).
fn deserialize_all(params: &NodeParams) {
    let _ = params.deserialize::<serde_json::Value>();
    let _ = params.deserialize::<BTreeMap<String, serde_json::Value>>();
    if let Ok(typed) = params.deserialize::<Typed>() {
        let _ = (typed.a, typed.b, typed.c.map(|inner| (inner.d, inner.e)));
    }
}

#[derive(Debug, serde::Deserialize)]
struct Typed {
    a: f64,
    b: Vec<String>,
    c: Option<Inner>,
}

#[derive(Debug, serde::Deserialize)]
struct Inner {
    d: [i32; 2],
    e: bool,
}

#[test]
fn sample_is_valid() {
    let file = ParamFile::parse("sample.yaml", SAMPLE).unwrap_or_else(|e| panic!("{e}"));
    let sections: Vec<&str> = file.section_names().collect();
    assert_eq!(sections, ["/simulator", "/**", "/ns/n"]);
    let params = NodeParams::resolve("/ns/n", &[file], &[]);
    assert_eq!(params.get("c.e"), Some(&ParamValue::Bool(false)));
    assert_eq!(params.get("a"), Some(&ParamValue::Double(1000.0)));
}

proptest! {
    #[test]
    fn argument_vectors_never_panic(args in prop::collection::vec(arg(), 0..12)) {
        let n = args.len();
        if let Ok((ros, rest)) = RosArgs::parse(args) {
            prop_assert!(rest.len() <= n);
            if let Ok(resolver) = NameResolver::new("node", "/ns", &ros) {
                let _ = resolver.resolve_topic("t");
                let _ = resolver.resolve_service("~/s");
                let params = NodeParams::resolve(&resolver.fully_qualified_name(), &[], ros.params());
                deserialize_all(&params);
            }
        }
    }

    #[test]
    fn yaml_text_never_panics(text in yamlish()) {
        if let Ok(file) = ParamFile::parse("fuzz.yaml", &text) {
            for node in ["/n", "/ns/n", "/a"] {
                let params = NodeParams::resolve(node, std::slice::from_ref(&file), &[]);
                deserialize_all(&params);
                let _ = params.use_sim_time();
            }
        }
    }

    #[test]
    fn names_never_panic(name in "[a-z_~/{}0-9 .-]{0,12}", ns in "[a-z_/0-9]{0,8}") {
        let _ = names::expand_name(&name, "node", &ns);
        let _ = names::validate_full_name(&name);
        let _ = names::validate_namespace(&ns);
    }

    #[test]
    fn generated_files_read_back(
        values in prop::collection::btree_map(
            "[a-z][a-z0-9_]{0,5}(\\.[a-z][a-z0-9_]{0,5})?",
            prop_oneof![
                any::<i64>().prop_map(ParamValue::Integer),
                (-1e12f64..1e12).prop_map(ParamValue::Double),
                any::<bool>().prop_map(ParamValue::Bool),
                "[a-z ]{0,8}".prop_map(ParamValue::String),
                prop::collection::vec(any::<i64>(), 1..4).prop_map(ParamValue::IntegerArray),
            ],
            0..8,
        )
    ) {
        let mut text = String::from("/n:\n  ros__parameters:");
        text.push_str(if values.is_empty() { " {}\n" } else { "\n" });
        for (name, value) in &values {
            let yaml = match value {
                ParamValue::Double(x) => format!("{x:?}"),
                ParamValue::String(s) => format!("'{s}'"),
                other => other.to_string(),
            };
            text.push_str(&format!("    {name}: {yaml}\n"));
        }
        let file = ParamFile::parse("gen.yaml", &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let params = NodeParams::resolve("/n", &[file], &[]);
        let read: BTreeMap<String, ParamValue> =
            params.iter().map(|(k, v)| (k.to_owned(), v.clone())).collect();
        prop_assert_eq!(read, values);
    }
}
