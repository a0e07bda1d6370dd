//! ROS 2 parameter YAML, parsed the way `rcl_yaml_param_parser` (`src/parse.c`) does, on the
//! event stream of `saphyr-parser`.

use saphyr_parser::{Event, Parser, ScalarStyle, Span, Tag};

use super::{ParamValue, Section};
use crate::error::{Error, Result};
use crate::names;

/// The key under a node name that holds its parameters.
const PARAMS_KEY: &str = "ros__parameters";

/// One scalar of a parameter value, typed as rcl types it.
#[derive(Debug, Clone, PartialEq)]
enum Scalar {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
}

impl Scalar {
    fn kind(&self) -> &'static str {
        match self {
            Scalar::Bool(_) => "bool",
            Scalar::Integer(_) => "integer",
            Scalar::Double(_) => "double",
            Scalar::String(_) => "string",
        }
    }
}

/// Types a scalar like rcl's `get_value()`: quoted scalars (and `!!str`) are strings; plain ones
/// are tried as a YAML 1.1 bool word, then as a C `strtol(.., 0)` integer (so `0x1F` is hex and
/// `010` is octal, as in rcl), then as a `strtod` double (`1e3`, `.5`, `inf`, `nan`, `.inf`,
/// `-.inf`, `.nan`), and are strings otherwise (`~`, `null` and `yes please` are strings).
/// Block scalars (`|`, `>`) go through the same tests as plain ones, as in rcl.
fn type_scalar(text: &str, style: ScalarStyle, tag: Option<&Tag>) -> Scalar {
    let quoted = matches!(style, ScalarStyle::SingleQuoted | ScalarStyle::DoubleQuoted);
    let str_tag = tag.is_some_and(|t| t.is_yaml_core_schema() && t.suffix == "str");
    if quoted || str_tag {
        return Scalar::String(text.to_owned());
    }
    match text {
        "Y" | "y" | "yes" | "Yes" | "YES" | "true" | "True" | "TRUE" | "on" | "On" | "ON" => {
            return Scalar::Bool(true);
        }
        "N" | "n" | "no" | "No" | "NO" | "false" | "False" | "FALSE" | "off" | "Off" | "OFF" => {
            return Scalar::Bool(false);
        }
        _ => {}
    }
    if let Some(i) = strtol(text) {
        return Scalar::Integer(i);
    }
    if let Some(x) = strtod(text) {
        return Scalar::Double(x);
    }
    Scalar::String(text.to_owned())
}

/// C's `isspace`.
fn is_c_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\x0b' | '\x0c' | '\r')
}

/// C `strtol(text, &end, 0)` on a 64-bit `long`, accepted only if it consumes all of `text` and
/// does not overflow (rcl's test): optional leading space and sign, `0x` hex, `0` octal, decimal.
fn strtol(text: &str) -> Option<i64> {
    let s = text.trim_start_matches(is_c_space);
    let (negative, s) = match s.as_bytes().first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let hex_digits = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X"));
    let (radix, digits) = match hex_digits {
        Some(h) if h.starts_with(|c: char| c.is_ascii_hexdigit()) => (16, h),
        _ if s.len() > 1 && s.starts_with('0') => (8, &s[1..]),
        _ => (10, s),
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return None;
    }
    // Accumulate the magnitude in i128 so that i64::MIN parses and overflow is detected.
    let mut magnitude: i128 = 0;
    for c in digits.chars() {
        magnitude = magnitude * i128::from(radix) + i128::from(c.to_digit(radix)?);
        if magnitude > i128::from(i64::MAX) + 1 {
            return None;
        }
    }
    let value = if negative { -magnitude } else { magnitude };
    i64::try_from(value).ok()
}

/// C `strtod`, accepted only if it consumes all of `text` without a range error, as rcl requires,
/// plus rcl's YAML spellings `.nan`, `.inf`, `+.inf`, `-.inf` (in three letter cases each).
/// Hexadecimal floats (`0x1p3`) are not recognised: they stay strings.
fn strtod(text: &str) -> Option<f64> {
    const YAML_SPECIAL: [&str; 12] = [
        ".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf",
        "-.Inf", "-.INF",
    ];
    if YAML_SPECIAL.contains(&text) {
        let value = if text.ends_with(['n', 'N']) {
            f64::NAN
        } else {
            f64::INFINITY
        };
        return Some(if text.starts_with('-') { -value } else { value });
    }
    let s = text.trim_start_matches(is_c_space);
    // Rust's parser takes what strtod takes except hex floats, `nan(...)` and leading space.
    let value: f64 = s.parse().ok()?;
    let unsigned = s.trim_start_matches(['+', '-']).to_ascii_lowercase();
    let literal_infinity = unsigned == "inf" || unsigned == "infinity";
    let has_nonzero_digit = unsigned
        .split(['e', 'E'])
        .next()
        .is_some_and(|m| m.chars().any(|c| c.is_ascii_digit() && c != '0'));
    let overflow = value.is_infinite() && !literal_infinity;
    let underflow = value.is_finite()
        && (value.abs() < f64::MIN_POSITIVE)
        && (value != 0.0 || has_nonzero_digit);
    (!overflow && !underflow).then_some(value)
}

/// Builds an array value from a YAML sequence's scalars: all of one type, as rcl requires.
fn array_value(items: Vec<(Scalar, usize)>, name: &str) -> Result<ParamValue, (String, usize)> {
    let Some((first, _)) = items.first() else {
        return Err((
            format!(
                "parameter '{name}' is an empty list: ROS 2 parameter files cannot give an \
                 empty list a type"
            ),
            0,
        ));
    };
    let first_kind = first.kind();
    if let Some((odd, line)) = items.iter().find(|(s, _)| s.kind() != first_kind) {
        return Err((
            format!(
                "list '{name}' mixes types: it starts with {first_kind} values but has {} {} \
                 (all items of a list must have one type; quote strings, write 1.0 for doubles)",
                odd.kind(),
                describe_scalar(odd)
            ),
            *line,
        ));
    }
    macro_rules! collect {
        ($variant:ident, $array:ident) => {
            ParamValue::$array(
                items
                    .into_iter()
                    .filter_map(|(s, _)| match s {
                        Scalar::$variant(v) => Some(v),
                        _ => None,
                    })
                    .collect(),
            )
        };
    }
    Ok(match first {
        Scalar::Bool(_) => collect!(Bool, BoolArray),
        Scalar::Integer(_) => collect!(Integer, IntegerArray),
        Scalar::Double(_) => collect!(Double, DoubleArray),
        Scalar::String(_) => collect!(String, StringArray),
    })
}

fn describe_scalar(s: &Scalar) -> String {
    match s {
        Scalar::String(v) => format!("'{v}'"),
        Scalar::Bool(v) => v.to_string(),
        Scalar::Integer(v) => v.to_string(),
        Scalar::Double(v) => v.to_string(),
    }
}

fn scalar_value(s: Scalar) -> ParamValue {
    match s {
        Scalar::Bool(v) => ParamValue::Bool(v),
        Scalar::Integer(v) => ParamValue::Integer(v),
        Scalar::Double(v) => ParamValue::Double(v),
        Scalar::String(v) => ParamValue::String(v),
    }
}

/// Where the parser is: in a mapping of node names (before `ros__parameters`), in a mapping of
/// parameters, or in the list value of one parameter.
enum Frame {
    /// `path` is the node-name keys that lead to this mapping.
    Nodes {
        path: Vec<String>,
        key: Option<(String, usize)>,
    },
    /// `prefix` is the dotted parameter namespace of this mapping (empty, or ending in `.`).
    Params {
        section: usize,
        prefix: String,
        key: Option<(String, usize)>,
        count: usize,
        line: usize,
    },
    List {
        section: usize,
        name: String,
        line: usize,
        items: Vec<(Scalar, usize)>,
    },
}

/// Validates and normalises a node-name section (rcl's `__validate_name`, then rclcpp's
/// `parameter_map_from`, which adds the leading `/`): `/**`, `[ns/]node`, `/**/node`,
/// `ns/*` and `/**/*`.
fn section_name(path: &[String], line: usize, file: &str) -> Result<String> {
    let joined = path.join("/");
    let name = if joined.starts_with('/') {
        joined
    } else {
        format!("/{joined}")
    };
    if name == "/**" {
        return Ok(name);
    }
    let (namespace, node) = name.rsplit_once('/').unwrap_or(("", &name));
    let namespace = if namespace.is_empty() { "/" } else { namespace };
    let checked = (if namespace == "/**" {
        Ok(())
    } else {
        names::validate_namespace(namespace)
    })
    .and_then(|()| {
        if node == "*" {
            Ok(())
        } else {
            names::validate_node_name(node)
        }
    });
    checked.map_err(|e| Error::ParamSyntax {
        location: format!("{file}:{line}"),
        reason: format!(
            "'{name}' is not a node name for parameters ({e}); use /**, [/ns/]node, /**/node \
             or /ns/*"
        ),
    })?;
    Ok(name)
}

/// Parses a parameter file into its node sections, in file order.
pub(super) fn parse_file(text: &str, file: &str) -> Result<Vec<Section>> {
    let syntax = |line: usize, reason: String| Error::ParamSyntax {
        location: format!("{file}:{line}"),
        reason,
    };
    let mut sections: Vec<Section> = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    for event in Parser::new_from_str(text) {
        let (event, span): (Event, Span) =
            event.map_err(|e| syntax(e.marker().line(), format!("YAML: {}", e.info())))?;
        let line = span.start.line();
        match event {
            Event::Nothing
            | Event::StreamStart
            | Event::StreamEnd
            | Event::DocumentStart(_)
            | Event::DocumentEnd => {}
            Event::Alias(_) => {
                return Err(syntax(line, "YAML aliases are not supported".into()));
            }
            Event::MappingStart(..) => {
                let frame = match stack.last_mut() {
                    None => Frame::Nodes {
                        path: Vec::new(),
                        key: None,
                    },
                    Some(Frame::Nodes {
                        path,
                        key: Some((key, key_line)),
                    }) => {
                        if key == PARAMS_KEY {
                            if path.is_empty() {
                                return Err(syntax(
                                    *key_line,
                                    format!("no node name before {PARAMS_KEY}"),
                                ));
                            }
                            let name = section_name(path, *key_line, file)?;
                            sections.push(Section {
                                name,
                                params: Vec::new(),
                            });
                            Frame::Params {
                                section: sections.len() - 1,
                                prefix: String::new(),
                                key: None,
                                count: 0,
                                line,
                            }
                        } else {
                            let mut path = path.clone();
                            path.push(key.clone());
                            Frame::Nodes { path, key: None }
                        }
                    }
                    Some(Frame::Params {
                        section,
                        prefix,
                        key: Some((key, _)),
                        ..
                    }) => Frame::Params {
                        section: *section,
                        prefix: format!("{prefix}{key}."),
                        key: None,
                        count: 0,
                        line,
                    },
                    Some(Frame::List { name, .. }) => {
                        return Err(syntax(
                            line,
                            format!("list '{name}' holds a map: lists may hold only scalars"),
                        ));
                    }
                    Some(_) => return Err(syntax(line, "a map cannot be a key".into())),
                };
                stack.push(frame);
            }
            Event::MappingEnd => {
                if let Some(Frame::Params {
                    prefix,
                    count: 0,
                    line,
                    ..
                }) = stack.last()
                    && !prefix.is_empty()
                {
                    let name = prefix.trim_end_matches('.');
                    return Err(syntax(*line, format!("parameter '{name}' has no value")));
                }
                // A group's parameters count for the enclosing group too.
                if let Some(Frame::Params { count: inner, .. }) = stack.pop()
                    && let Some(Frame::Params { count, .. }) = stack.last_mut()
                {
                    *count += inner;
                }
                clear_key(&mut stack);
            }
            Event::SequenceStart(..) => {
                let frame = match stack.last() {
                    Some(Frame::Params {
                        section,
                        prefix,
                        key: Some((key, _)),
                        ..
                    }) => Frame::List {
                        section: *section,
                        name: format!("{prefix}{key}"),
                        line,
                        items: Vec::new(),
                    },
                    Some(Frame::List { name, .. }) => {
                        return Err(syntax(
                            line,
                            format!("list '{name}' holds a list: nested lists are not supported"),
                        ));
                    }
                    Some(Frame::Nodes { key: Some(_), .. }) | None => {
                        return Err(syntax(
                            line,
                            format!(
                                "a list outside {PARAMS_KEY}: the file must map node names to \
                                 {PARAMS_KEY}"
                            ),
                        ));
                    }
                    Some(_) => return Err(syntax(line, "a list cannot be a key".into())),
                };
                stack.push(frame);
            }
            Event::SequenceEnd => {
                if let Some(Frame::List {
                    section,
                    name,
                    line,
                    items,
                }) = stack.pop()
                {
                    let value = array_value(items, &name).map_err(|(reason, item_line)| {
                        syntax(if item_line == 0 { line } else { item_line }, reason)
                    })?;
                    sections[section].params.push((name, value, line));
                    if let Some(Frame::Params { count, .. }) = stack.last_mut() {
                        *count += 1;
                    }
                }
                clear_key(&mut stack);
            }
            Event::Scalar(text, style, _, tag) => {
                let empty_plain = text.is_empty() && style == ScalarStyle::Plain;
                match stack.last_mut() {
                    None => {
                        // A document that is empty (or `~`/`null`) holds no parameters.
                        if !(empty_plain || text == "~" || text == "null") {
                            return Err(syntax(
                                line,
                                format!(
                                    "the file must be a map of node names to {PARAMS_KEY}, \
                                     not a scalar"
                                ),
                            ));
                        }
                    }
                    Some(Frame::Nodes {
                        key: key @ None, ..
                    })
                    | Some(Frame::Params {
                        key: key @ None, ..
                    }) => {
                        if text.is_empty() {
                            return Err(syntax(line, "empty key".into()));
                        }
                        *key = Some((text.into_owned(), line));
                    }
                    Some(Frame::Nodes {
                        key: Some((key, _)),
                        ..
                    }) => {
                        let reason = if key == PARAMS_KEY {
                            format!(
                                "{PARAMS_KEY} must be a map of parameters (`{PARAMS_KEY}: {{}}` \
                                 for none)"
                            )
                        } else {
                            format!(
                                "'{key}' has a value outside {PARAMS_KEY}: parameters go \
                                 under <node_name>: {PARAMS_KEY}:"
                            )
                        };
                        return Err(syntax(line, reason));
                    }
                    Some(Frame::Params {
                        section,
                        prefix,
                        key: key @ Some(_),
                        count,
                        ..
                    }) => {
                        let (name, _) = key.take().unwrap_or_default();
                        let name = format!("{prefix}{name}");
                        if empty_plain {
                            return Err(syntax(line, format!("parameter '{name}' has no value")));
                        }
                        let value = scalar_value(type_scalar(&text, style, tag.as_deref()));
                        sections[*section].params.push((name, value, line));
                        *count += 1;
                    }
                    Some(Frame::List { name, items, .. }) => {
                        if empty_plain {
                            return Err(syntax(line, format!("list '{name}' has an empty item")));
                        }
                        items.push((type_scalar(&text, style, tag.as_deref()), line));
                    }
                }
            }
        }
    }
    Ok(sections)
}

/// After a value (map or list) ends, its key in the enclosing mapping is used up.
fn clear_key(stack: &mut [Frame]) {
    match stack.last_mut() {
        Some(Frame::Nodes { key, .. }) | Some(Frame::Params { key, .. }) => *key = None,
        Some(Frame::List { .. }) | None => {}
    }
}

/// Parses the value of a `-p name:=value` rule as rcl's `rcl_parse_yaml_value` does: one scalar,
/// or a flow or block list of scalars of one type.
pub(crate) fn parse_value(text: &str, name: &str, location: &str) -> Result<ParamValue> {
    let syntax = |reason: String| Error::ParamSyntax {
        location: location.to_owned(),
        reason,
    };
    let mut value = None;
    let mut list: Option<Vec<(Scalar, usize)>> = None;
    for event in Parser::new_from_str(text) {
        let (event, _) = event.map_err(|e| syntax(format!("YAML: {}", e.info())))?;
        match event {
            Event::Nothing
            | Event::StreamStart
            | Event::StreamEnd
            | Event::DocumentStart(_)
            | Event::DocumentEnd => {}
            Event::Scalar(text, style, _, tag) => {
                if text.is_empty() && style == ScalarStyle::Plain {
                    return Err(syntax("no value after ':='".into()));
                }
                let scalar = type_scalar(&text, style, tag.as_deref());
                match (&mut list, &value) {
                    (Some(items), _) => items.push((scalar, 0)),
                    (None, None) => value = Some(scalar_value(scalar)),
                    (None, Some(_)) => return Err(syntax("more than one value".into())),
                }
            }
            Event::SequenceStart(..) if list.is_none() && value.is_none() => {
                list = Some(Vec::new());
            }
            Event::SequenceStart(..) => {
                return Err(syntax("nested lists are not supported".into()));
            }
            Event::SequenceEnd => {
                let items = list.take().unwrap_or_default();
                value = Some(array_value(items, name).map_err(|(reason, _)| syntax(reason))?);
            }
            Event::MappingStart(..) | Event::MappingEnd => {
                return Err(syntax(
                    "a map is not a parameter value: set each key, e.g. -p group.key:=value".into(),
                ));
            }
            Event::Alias(_) => return Err(syntax("YAML aliases are not supported".into())),
        }
    }
    value.ok_or_else(|| syntax("no value after ':='".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(text: &str) -> Scalar {
        type_scalar(text, ScalarStyle::Plain, None)
    }

    /// rcl `get_value()`: the YAML 1.1 bool words, case variants as listed there.
    #[test]
    fn bool_words_follow_rcl() {
        for t in [
            "true", "True", "TRUE", "yes", "Yes", "YES", "y", "Y", "on", "On", "ON",
        ] {
            assert_eq!(plain(t), Scalar::Bool(true), "{t}");
        }
        for f in [
            "false", "False", "FALSE", "no", "No", "NO", "n", "N", "off", "Off", "OFF",
        ] {
            assert_eq!(plain(f), Scalar::Bool(false), "{f}");
        }
        // Not in rcl's list: strings.
        assert_eq!(plain("tRUE"), Scalar::String("tRUE".into()));
        assert_eq!(plain("~"), Scalar::String("~".into()));
        assert_eq!(plain("null"), Scalar::String("null".into()));
        // Quoted or !!str: always strings.
        assert_eq!(
            type_scalar("true", ScalarStyle::SingleQuoted, None),
            Scalar::String("true".into())
        );
        assert_eq!(
            type_scalar("42", ScalarStyle::DoubleQuoted, None),
            Scalar::String("42".into())
        );
    }

    /// rcl types integers with `strtol(value, &end, 0)`: hex, octal, sign, no overflow.
    #[test]
    fn integers_follow_strtol_base_0() {
        assert_eq!(plain("42"), Scalar::Integer(42));
        assert_eq!(plain("-7"), Scalar::Integer(-7));
        assert_eq!(plain("+7"), Scalar::Integer(7));
        assert_eq!(plain("0x1F"), Scalar::Integer(31));
        assert_eq!(plain("-0x10"), Scalar::Integer(-16));
        assert_eq!(plain("010"), Scalar::Integer(8));
        assert_eq!(plain("0"), Scalar::Integer(0));
        assert_eq!(plain("-9223372036854775808"), Scalar::Integer(i64::MIN));
        // Overflow sets ERANGE, so rcl falls through to strtod.
        assert_eq!(
            plain("9223372036854775808"),
            Scalar::Double(9.223_372_036_854_776e18)
        );
        // "09" is no octal number; strtod reads it as 9.0.
        assert_eq!(plain("09"), Scalar::Double(9.0));
        assert_eq!(plain("1_000"), Scalar::String("1_000".into()));
        assert_eq!(plain("0x"), Scalar::String("0x".into()));
    }

    /// rcl types doubles with `strtod` plus the YAML `.inf`/`.nan` spellings.
    #[test]
    fn doubles_follow_strtod() {
        assert_eq!(plain("1.5"), Scalar::Double(1.5));
        assert_eq!(plain("1e3"), Scalar::Double(1000.0));
        assert_eq!(plain(".5"), Scalar::Double(0.5));
        assert_eq!(plain("5."), Scalar::Double(5.0));
        assert_eq!(plain("-.inf"), Scalar::Double(f64::NEG_INFINITY));
        assert_eq!(plain("+.INF"), Scalar::Double(f64::INFINITY));
        assert_eq!(plain("inf"), Scalar::Double(f64::INFINITY));
        assert!(matches!(plain(".NaN"), Scalar::Double(x) if x.is_nan()));
        assert!(matches!(plain("nan"), Scalar::Double(x) if x.is_nan()));
        // ERANGE: overflow and underflow are strings in rcl.
        assert_eq!(plain("1e999"), Scalar::String("1e999".into()));
        assert_eq!(plain("1e-999"), Scalar::String("1e-999".into()));
        assert_eq!(plain("0.0"), Scalar::Double(0.0));
        assert_eq!(plain("1.5 m"), Scalar::String("1.5 m".into()));
    }

    #[test]
    fn value_rules_parse_scalars_and_lists() {
        let p = |t| parse_value(t, "x", "-p x");
        assert_eq!(p("0.3").unwrap(), ParamValue::Double(0.3));
        assert_eq!(
            p("[1, 2, 3]").unwrap(),
            ParamValue::IntegerArray(vec![1, 2, 3])
        );
        assert_eq!(
            p("[a, 'b']").unwrap(),
            ParamValue::StringArray(vec!["a".into(), "b".into()])
        );
        assert_eq!(
            p("'hello world'").unwrap(),
            ParamValue::String("hello world".into())
        );
        let mixed = p("[1, 2.5]").unwrap_err().to_string();
        assert!(mixed.contains("mixes types"), "{mixed}");
        assert!(p("").is_err());
        assert!(p("[]").unwrap_err().to_string().contains("empty list"));
        assert!(
            p("{a: 1}")
                .unwrap_err()
                .to_string()
                .contains("not a parameter value")
        );
        assert!(p("[[1]]").unwrap_err().to_string().contains("nested"));
    }
}
