//! Property tests: the pure parsers never panic, whatever the arguments or YAML text; what they
//! accept keeps their contract (arguments split into sections as rcl does, names valid after
//! expansion, parameters deserialised to exactly the values read), and what they refuse is
//! refused with a message naming the argument, name, file or parameter at fault. A generated
//! parameter file reads back the values written into it.

use std::collections::BTreeMap;

use proptest::prelude::*;
use ros_config::args::RemapKind;
use ros_config::names::{self, NameResolver};
use ros_config::{Error, NodeParams, ParamFile, ParamValue, RosArgs};
use serde_json::Value;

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

/// Argument vectors; half of them open a ROS section first, so that the flags are read as such.
fn args() -> impl Strategy<Value = Vec<String>> {
    (any::<bool>(), prop::collection::vec(arg(), 0..12)).prop_map(|(ros, mut args)| {
        if ros {
            args.insert(0, "--ros-args".to_owned());
        }
        args
    })
}

/// Topic names: arbitrary strings of the characters names are made of, and names built by the
/// naming rules (relative, absolute, private, with substitutions), which are mostly valid.
fn topic_name() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z_~/{}0-9 .-]{0,12}",
        "(/|~/|\\{ns\\}/)?[a-z_][a-z0-9_]{0,4}(/[a-z_][a-z0-9_]{0,4}|/\\{node\\}){0,2}",
    ]
}

/// Namespaces: arbitrary strings of their characters, and absolute ones of valid parts.
fn namespace() -> impl Strategy<Value = String> {
    prop_oneof!["[a-z_/0-9]{0,8}", "(/[a-z_][a-z0-9_]{0,3}){0,3}"]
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

/// The flags that take the next argument as their value inside `--ros-args`.
const WITH_VALUE: [&str; 6] = [
    "-r",
    "--remap",
    "-p",
    "--param",
    "--params-file",
    "--log-level",
];

/// What rcl's section rules alone say about `args`: the arguments outside `--ros-args ... --`
/// (in order), and per flag the values given to it inside. [`RosArgs::parse`] must agree
/// whenever it accepts `args`.
struct Sections {
    rest: Vec<String>,
    values: BTreeMap<&'static str, Vec<String>>,
}

fn sections(args: &[String]) -> Sections {
    let mut rest = Vec::new();
    let mut values: BTreeMap<&'static str, Vec<String>> = BTreeMap::new();
    let mut in_ros = false;
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        match (in_ros, arg.as_str()) {
            (false, "--ros-args") => in_ros = true,
            (false, _) => rest.push(arg.clone()),
            (true, "--") => in_ros = false,
            (true, flag) => {
                if let Some(&flag) = WITH_VALUE.iter().find(|f| **f == flag) {
                    let flag = match flag {
                        "--remap" => "-r",
                        "--param" => "-p",
                        other => other,
                    };
                    values.entry(flag).or_default().extend(args.next().cloned());
                }
            }
        }
    }
    Sections { rest, values }
}

/// An error of [`RosArgs::parse`] names what is wrong in `args`.
fn check_args_error(args: &[String], error: &Error) -> Result<(), TestCaseError> {
    let after = |flag: &str, rule: &str| args.windows(2).any(|w| w[0] == flag && w[1] == rule);
    match error {
        Error::UnknownRosArg { flag } | Error::UnsupportedRosArg { flag } => {
            prop_assert!(args.contains(flag), "{error}: no such argument");
        }
        Error::MissingRosArgValue { flag } => {
            prop_assert_eq!(args.last(), Some(flag), "{}: not the last argument", error);
        }
        Error::InvalidRosArg { flag, rule, reason } => {
            prop_assert!(after(flag, rule), "{error}: no such flag and rule");
            prop_assert!(!reason.is_empty(), "{error}: no reason");
        }
        Error::ParamSyntax { location, reason } => {
            let rule = location
                .strip_prefix("--ros-args ")
                .and_then(|r| r.split_once(' '));
            prop_assert!(
                rule.is_some_and(
                    |(flag, rule)| ["-p", "--param"].contains(&flag) && after(flag, rule)
                ),
                "{error}: not at a -p rule of the arguments"
            );
            prop_assert!(!reason.is_empty(), "{error}: no reason");
        }
        other => return Err(TestCaseError::fail(format!("unexpected error: {other:?}"))),
    }
    Ok(())
}

/// A name error names the name and says which rule it breaks.
fn check_name_error(error: &Error, kind: &str) -> Result<(), TestCaseError> {
    match error {
        Error::InvalidName {
            kind: found,
            name,
            reason,
        } => {
            prop_assert_eq!(*found, kind, "{}", error);
            prop_assert!(!reason.is_empty(), "{error}: no reason");
            prop_assert!(error.to_string().contains(&format!("'{name}'")), "{error}");
        }
        other => return Err(TestCaseError::fail(format!("not a name error: {other:?}"))),
    }
    Ok(())
}

/// A parameter as the untyped deserialisation must give it (JSON has no NaN or infinity, which
/// serde_json's `Value` takes as null).
fn json(value: &ParamValue) -> Value {
    match value {
        ParamValue::Bool(b) => Value::from(*b),
        ParamValue::Integer(i) => Value::from(*i),
        ParamValue::Double(x) => Value::from(*x),
        ParamValue::String(s) => Value::from(s.as_str()),
        ParamValue::BoolArray(v) => Value::from(v.clone()),
        ParamValue::IntegerArray(v) => Value::from(v.clone()),
        ParamValue::DoubleArray(v) => Value::Array(v.iter().map(|x| Value::from(*x)).collect()),
        ParamValue::StringArray(v) => Value::from(v.clone()),
    }
}

/// The leaves of a JSON tree by dotted name.
fn leaves(prefix: &str, value: &Value, out: &mut BTreeMap<String, Value>) {
    match value {
        Value::Object(map) => {
            for (key, child) in map {
                leaves(&format!("{prefix}{key}."), child, out);
            }
        }
        leaf => {
            out.insert(prefix.trim_end_matches('.').to_owned(), leaf.clone());
        }
    }
}

/// A deserialisation error names one of `keys` (`'key'`).
fn check_config_error(error: &Error, keys: &[String]) -> Result<(), TestCaseError> {
    let Error::Config(message) = error else {
        return Err(TestCaseError::fail(format!(
            "not a config error: {error:?}"
        )));
    };
    prop_assert!(
        keys.iter().any(|key| message.contains(&format!("'{key}'"))),
        "{} names none of {:?}",
        message,
        keys
    );
    Ok(())
}

/// Deserializes into untyped values (the deserializer's `deserialize_any` paths) and a typed
/// struct (its typed and error paths), and checks each result: the untyped tree holds exactly
/// the flat parameters; the typed struct holds exactly their values and no key it lacks; a
/// refusal names the parameter at fault.
fn deserialize_all(params: &NodeParams) -> Result<(), TestCaseError> {
    let flat: BTreeMap<String, ParamValue> = params
        .iter()
        .map(|(k, v)| (k.to_owned(), v.clone()))
        .collect();
    let names: Vec<String> = flat.keys().cloned().collect();
    let tree = params.deserialize::<Value>();
    let map = params.deserialize::<BTreeMap<String, Value>>();
    match (&tree, &map) {
        (Ok(tree), Ok(map)) => {
            prop_assert_eq!(tree, &Value::Object(map.clone().into_iter().collect()));
            let mut read = BTreeMap::new();
            leaves("", tree, &mut read);
            let expected: BTreeMap<String, Value> =
                flat.iter().map(|(k, v)| (k.clone(), json(v))).collect();
            prop_assert_eq!(read, expected);
        }
        (Err(tree), Err(map)) => {
            prop_assert_eq!(tree.to_string(), map.to_string());
            check_config_error(tree, &names)?;
        }
        _ => {
            return Err(TestCaseError::fail(format!(
                "a tree and a map disagree: {tree:?} / {map:?}"
            )));
        }
    }
    match params.deserialize::<Typed>() {
        Ok(typed) => {
            let known = ["a", "b", "c.d", "c.e", "use_sim_time"];
            prop_assert!(
                names.iter().all(|n| known.contains(&n.as_str())),
                "accepted unknown keys: {:?}",
                names
            );
            match &flat["a"] {
                ParamValue::Integer(i) => prop_assert_eq!(typed.a, *i as f64),
                ParamValue::Double(x) => prop_assert!(
                    typed.a.to_bits() == x.to_bits() || (typed.a.is_nan() && x.is_nan())
                ),
                other => {
                    return Err(TestCaseError::fail(format!(
                        "a = {other} read as {}",
                        typed.a
                    )));
                }
            }
            prop_assert_eq!(&ParamValue::StringArray(typed.b), &flat["b"]);
            match typed.c {
                Some(inner) => {
                    prop_assert_eq!(
                        flat.get("c.d"),
                        Some(&ParamValue::IntegerArray(inner.d.map(i64::from).to_vec()))
                    );
                    prop_assert_eq!(flat.get("c.e"), Some(&ParamValue::Bool(inner.e)));
                }
                None => prop_assert!(!flat.keys().any(|k| k.starts_with("c.") || k == "c")),
            }
        }
        Err(e) => {
            let mut keys = names;
            keys.extend(["a", "b", "c.*", "c.d", "c.e"].map(str::to_owned));
            check_config_error(&e, &keys)?;
        }
    }
    Ok(())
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

/// The refusals the generators reach only rarely, each checked as the properties check them.
#[test]
fn rare_refusals_name_what_is_wrong() {
    let strings = |args: &[&str]| -> Vec<String> { args.iter().map(|a| (*a).to_owned()).collect() };
    let refused = |args: &[&str]| {
        let args = strings(args);
        let error = RosArgs::parse(args.clone()).expect_err("refused");
        check_args_error(&args, &error).unwrap_or_else(|e| panic!("{e}"));
        error
    };
    let parsed = |args: &[&str]| {
        RosArgs::parse(strings(args))
            .unwrap_or_else(|e| panic!("{e}"))
            .0
    };

    assert!(matches!(
        refused(&["n", "--ros-args", "-r"]),
        Error::MissingRosArgValue { .. }
    ));
    assert!(matches!(
        refused(&["--ros-args", "-p", "x:=[1, [2]]"]),
        Error::ParamSyntax { .. }
    ));
    assert!(matches!(
        refused(&["--ros-args", "--param", "x:="]),
        Error::ParamSyntax { .. }
    ));
    assert!(matches!(
        refused(&["--ros-args", "-r", "a"]),
        Error::InvalidRosArg { .. }
    ));
    assert!(matches!(
        refused(&["--ros-args", "--bogus"]),
        Error::UnknownRosArg { .. }
    ));

    // A remap rule with an unknown substitution parses, and refuses every name it is matched
    // against.
    let resolver = NameResolver::new("node", "/ns", &parsed(&["--ros-args", "-r", "{x}:=y"]))
        .unwrap_or_else(|e| panic!("{e}"));
    let error = resolver
        .resolve_topic("t")
        .expect_err("an unknown substitution");
    check_name_error(&error, "topic name").unwrap_or_else(|e| panic!("{e}"));

    // A name both a value and a group: both untyped forms refuse it, naming it.
    let clash = parsed(&["--ros-args", "-p", "a:=1", "-p", "a.b:=2"]);
    let params = NodeParams::resolve("/n", &[], clash.params());
    assert!(params.deserialize::<Value>().is_err());
    deserialize_all(&params).unwrap_or_else(|e| panic!("{e}"));

    // The typed struct: a missing, a mistyped and an unknown parameter.
    for rules in [
        &["a:=1.5"][..],
        &["a:=x", "b:=[p]"],
        &["a:=1", "b:=[p]", "z:=0"],
    ] {
        let mut args = vec!["--ros-args"];
        for rule in rules {
            args.extend(["-p", rule]);
        }
        let params = NodeParams::resolve("/n", &[], parsed(&args).params());
        assert!(params.deserialize::<Typed>().is_err(), "{rules:?}");
        deserialize_all(&params).unwrap_or_else(|e| panic!("{rules:?}: {e}"));
    }
    let accepted = parsed(&[
        "--ros-args",
        "-p",
        "a:=1",
        "-p",
        "b:=[p, q]",
        "-p",
        "c.d:=[3, 4]",
        "-p",
        "c.e:=on",
    ]);
    let params = NodeParams::resolve("/n", &[], accepted.params());
    assert!(params.deserialize::<Typed>().is_ok());
    deserialize_all(&params).unwrap_or_else(|e| panic!("{e}"));

    // A namespace may hold `__` (rmw_validate_namespace allows it); a topic name here may not
    // (ros2-client refuses it), so the node's own name in such a namespace is no valid name.
    assert!(names::validate_namespace("/a__b").is_ok());
    let error = names::validate_full_name(&names::node_fqn("node", "/a__b")).expect_err("`__`");
    check_name_error(&error, "topic name").unwrap_or_else(|e| panic!("{e}"));

    // use_sim_time must be a bool.
    let file = ParamFile::parse("t.yaml", "/**:\n  ros__parameters:\n    use_sim_time: 1\n")
        .unwrap_or_else(|e| panic!("{e}"));
    let error = NodeParams::resolve("/n", &[file], &[])
        .use_sim_time()
        .expect_err("not a bool");
    check_config_error(&error, &["use_sim_time".to_owned()]).unwrap_or_else(|e| panic!("{e}"));
}

proptest! {
    #[test]
    fn argument_vectors_never_panic(args in args()) {
        match RosArgs::parse(args.clone()) {
            Ok((ros, rest)) => {
                let expected = sections(&args);
                prop_assert_eq!(rest, expected.rest);
                let given = |flag: &str| expected.values.get(flag).map_or(0, Vec::len);
                prop_assert_eq!(ros.remaps().len(), given("-r"));
                let rules: Vec<&str> = ros.params().iter().map(|p| p.rule.as_str()).collect();
                let given_rules: Vec<&str> =
                    expected.values.get("-p").into_iter().flatten().map(String::as_str).collect();
                prop_assert_eq!(rules, given_rules);
                let files: Vec<String> =
                    ros.params_files().iter().map(|p| p.display().to_string()).collect();
                let given_files = expected.values.get("--params-file").cloned().unwrap_or_default();
                prop_assert_eq!(files, given_files);

                // Every rule that parses is valid, so the node can always be named.
                let resolver = NameResolver::new("node", "/ns", &ros).map_err(|e| {
                    TestCaseError::fail(format!("arguments accepted, node refused: {e}"))
                })?;
                prop_assert!(names::validate_node_name(resolver.node_name()).is_ok());
                prop_assert!(names::validate_namespace(resolver.namespace()).is_ok());
                let renames =
                    ros.remaps().iter().any(|r| matches!(r.kind, RemapKind::Name { .. }));
                for name in ["t", "~/s"] {
                    let expanded =
                        names::expand_name(name, resolver.node_name(), resolver.namespace());
                    for resolved in [resolver.resolve_topic(name), resolver.resolve_service(name)] {
                        match resolved {
                            Ok(full) => {
                                let valid = names::validate_full_name(&full).is_ok();
                                prop_assert!(valid, "{name} -> {full}");
                                if !renames {
                                    prop_assert_eq!(Some(full), expanded.as_ref().ok().cloned());
                                }
                            }
                            Err(e) => {
                                prop_assert!(renames, "{name} refused without a remap rule: {e}");
                                check_name_error(&e, "topic name")?;
                            }
                        }
                    }
                }
                let fqn = resolver.fully_qualified_name();
                let params = NodeParams::resolve(&fqn, &[], ros.params());
                deserialize_all(&params)?;
            }
            Err(e) => check_args_error(&args, &e)?,
        }
    }

    #[test]
    fn yaml_text_never_panics(text in yamlish()) {
        match ParamFile::parse("fuzz.yaml", &text) {
            Ok(file) => {
                for section in file.section_names() {
                    prop_assert!(section.starts_with('/'), "section {section}");
                }
                for node in ["/n", "/ns/n", "/a"] {
                    let params = NodeParams::resolve(node, std::slice::from_ref(&file), &[]);
                    deserialize_all(&params)?;
                    match (params.get("use_sim_time"), params.use_sim_time()) {
                        (None, Ok(false)) => {}
                        (Some(ParamValue::Bool(b)), Ok(read)) => prop_assert_eq!(*b, read),
                        (Some(other), Err(e)) if !matches!(other, ParamValue::Bool(_)) => {
                            check_config_error(&e, &["use_sim_time".to_owned()])?;
                        }
                        (value, read) => {
                            let read = format!("use_sim_time {value:?} read as {read:?}");
                            return Err(TestCaseError::fail(read));
                        }
                    }
                }
            }
            Err(Error::ParamSyntax { location, reason }) => {
                let line =
                    location.strip_prefix("fuzz.yaml:").and_then(|l| l.parse::<usize>().ok());
                prop_assert!(line.is_some(), "not a fuzz.yaml line: {location}");
                prop_assert!(!reason.is_empty(), "{location}: no reason");
            }
            Err(other) => {
                return Err(TestCaseError::fail(format!("unexpected error: {other:?}")));
            }
        }
    }

    #[test]
    fn names_never_panic(name in topic_name(), ns in namespace()) {
        match names::expand_name(&name, "node", &ns) {
            Ok(full) => {
                prop_assert!(names::validate_full_name(&full).is_ok(), "{name} -> {full}");
            }
            Err(e) => check_name_error(&e, "topic name")?,
        }
        match names::validate_full_name(&name) {
            Ok(()) => {
                let absolute = name.starts_with('/') && !name.contains(['~', '{', '}']);
                prop_assert!(absolute, "{name}");
                // A full name expands to itself, in any namespace.
                let expanded = names::expand_name(&name, "node", "/ns");
                prop_assert_eq!(expanded.ok(), Some(name.clone()));
            }
            Err(e) => check_name_error(&e, "topic name")?,
        }
        match names::validate_namespace(&ns) {
            Ok(()) => {
                // A node's name in a valid namespace is a valid full name, unless the namespace
                // has a `__`: rmw_validate_namespace allows that, topic names here do not.
                let fqn = names::node_fqn("node", &ns);
                let valid = names::validate_full_name(&fqn);
                prop_assert_eq!(valid.is_ok(), !ns.contains("__"), "{} -> {}: {:?}", ns, fqn, valid);
            }
            Err(e) => check_name_error(&e, "namespace")?,
        }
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
