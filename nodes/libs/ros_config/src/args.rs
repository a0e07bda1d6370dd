//! ROS 2 command-line arguments (`--ros-args ... [--]`), parsed as rcl's `rcl_parse_arguments`
//! (`rcl/src/rcl/arguments.c`) does, and rejected where rclcpp would reject them. No DDS here.
//!
//! ```text
//! simulator --headless --ros-args -r __node:=sim -r __ns:=/hockey -r joint_states:=/arm/joint_states \
//!     -p friction:=0.3 -p 'zones:=[1.4, 1.8]' --params-file params/sim.yaml --log-level debug -- --seed 7
//! ```
//!
//! Everything from `--ros-args` up to `--` (or the end) is ROS arguments; there may be several
//! such sections, and `--ros-args` inside one is ignored, as in rcl. All other arguments,
//! including a `--` outside a ROS section and the program name, are returned in order for the
//! node's own command line. Unlike rcl, old-style rules outside `--ros-args` (`from:=to`,
//! `__params:=`) are not interpreted: they are returned too.
//!
//! Flags: `-r`/`--remap` (topic and service remaps, `node:from:=to`, `rostopic://` and
//! `rosservice://` prefixes, `__node:=`/`__name:=`, `__ns:=`), `-p`/`--param`
//! (`[node:]name:=yaml_value`), `--params-file FILE` (several; later files win),
//! `--log-level [logger:=]LEVEL`, `--enable-rosout-logs`, `--disable-rosout-logs`. Any other
//! argument is an error that names it, as rclcpp's `UnknownROSArgsError` is.

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::names::{self, NameKind};
use crate::params::{self, ParamOverride};

/// What a remap rule renames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RemapKind {
    /// `from:=to`: a topic or service name; `from` and `to` are as written (relative, absolute
    /// or `~/private`) and are expanded against the node's name and namespace when matched.
    Name {
        /// The name to match.
        from: String,
        /// Its replacement.
        to: String,
        /// `Some` for a `rostopic://` or `rosservice://` rule, `None` for both kinds.
        only: Option<NameKind>,
    },
    /// `__node:=name` (or `__name:=name`): the node's name.
    NodeName(String),
    /// `__ns:=/namespace`: the node's namespace.
    Namespace(String),
}

/// One `-r` rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemapRule {
    /// The `node:` prefix: the rule applies only to the node of that name. As in rcl, a
    /// `__node` rule compares it with the node's name as written in code, the other rules with
    /// the name after `__node` remapping.
    pub node: Option<String>,
    /// What the rule renames.
    pub kind: RemapKind,
}

/// An rcutils log severity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LogLevel {
    /// `UNSET`: inherit.
    Unset,
    /// `DEBUG`.
    Debug,
    /// `INFO`.
    Info,
    /// `WARN`.
    Warn,
    /// `ERROR`.
    Error,
    /// `FATAL`.
    Fatal,
}

impl LogLevel {
    /// Parses a severity name, case-insensitively (`rcutils_logging_severity_level_from_string`).
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text.to_ascii_uppercase().as_str() {
            "UNSET" => LogLevel::Unset,
            "DEBUG" => LogLevel::Debug,
            "INFO" => LogLevel::Info,
            "WARN" => LogLevel::Warn,
            "ERROR" => LogLevel::Error,
            "FATAL" => LogLevel::Fatal,
            _ => return None,
        })
    }

    /// The matching filter of the `log` crate (ros2-client logs through it); `Unset` is `None`
    /// (keep the logger's default), `Fatal` is `Error`.
    pub fn to_log_filter(self) -> Option<log::LevelFilter> {
        match self {
            LogLevel::Unset => None,
            LogLevel::Debug => Some(log::LevelFilter::Debug),
            LogLevel::Info => Some(log::LevelFilter::Info),
            LogLevel::Warn => Some(log::LevelFilter::Warn),
            LogLevel::Error | LogLevel::Fatal => Some(log::LevelFilter::Error),
        }
    }
}

/// The ROS arguments of a process.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    remaps: Vec<RemapRule>,
    params: Vec<ParamOverride>,
    params_files: Vec<PathBuf>,
    log_level: Option<LogLevel>,
    logger_levels: Vec<(String, LogLevel)>,
    rosout: Option<bool>,
}

/// rcl flags that take a value and that this crate does not implement.
const UNSUPPORTED_WITH_VALUE: [&str; 4] =
    ["-e", "--enclave", "--log-config-file", "--log-file-name"];
/// rcl flags without a value that this crate does not implement.
const UNSUPPORTED: [&str; 4] = [
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
];

/// `[A-Za-z0-9_]+`, rcl's lexer token (node-name prefixes, `-p` name parts).
fn is_token(text: &str) -> bool {
    !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Splits an optional `node:` prefix (a token followed by a colon) off a rule's left side.
fn node_prefix(left: &str) -> (Option<&str>, &str) {
    match left.split_once(':') {
        Some((node, rest)) if is_token(node) && !rest.starts_with("//") => (Some(node), rest),
        _ => (None, left),
    }
}

impl RosArgs {
    /// Parses a whole argument vector (usually starting with the program name) and returns the
    /// ROS arguments and, in order, every argument that is not one.
    pub fn parse<I, S>(args: I) -> Result<(RosArgs, Vec<String>)>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut ros = RosArgs::default();
        let mut rest = Vec::new();
        let mut in_ros = false;
        let mut args = args.into_iter().map(Into::into);
        while let Some(arg) = args.next() {
            if !in_ros {
                if arg == "--ros-args" {
                    in_ros = true;
                } else {
                    rest.push(arg);
                }
                continue;
            }
            let flag = arg.as_str();
            let mut value = |flag: &str| {
                args.next().ok_or_else(|| Error::MissingRosArgValue {
                    flag: flag.to_owned(),
                })
            };
            match flag {
                "--ros-args" => {}
                "--" => in_ros = false,
                "-r" | "--remap" => {
                    let rule = value(flag)?;
                    ros.remaps.push(parse_remap(flag, &rule)?);
                }
                "-p" | "--param" => {
                    let rule = value(flag)?;
                    ros.params.push(parse_param(flag, &rule)?);
                }
                "--params-file" => ros.params_files.push(PathBuf::from(value(flag)?)),
                "--log-level" => {
                    let rule = value(flag)?;
                    ros.parse_log_level(flag, &rule)?;
                }
                "--enable-rosout-logs" => ros.rosout = Some(true),
                "--disable-rosout-logs" => ros.rosout = Some(false),
                f if UNSUPPORTED_WITH_VALUE.contains(&f) || UNSUPPORTED.contains(&f) => {
                    return Err(Error::UnsupportedRosArg { flag: f.to_owned() });
                }
                f => return Err(Error::UnknownRosArg { flag: f.to_owned() }),
            }
        }
        Ok((ros, rest))
    }

    /// Parses this process's arguments ([`std::env::args_os`], lossily as UTF-8).
    pub fn from_env() -> Result<(RosArgs, Vec<String>)> {
        Self::parse(std::env::args_os().map(|a| a.to_string_lossy().into_owned()))
    }

    fn parse_log_level(&mut self, flag: &str, rule: &str) -> Result<()> {
        let invalid = |reason: &str| Error::InvalidRosArg {
            flag: flag.to_owned(),
            rule: rule.to_owned(),
            reason: reason.to_owned(),
        };
        let bad_level = "not a log level (debug, info, warn, error, fatal, unset)";
        match rule.split_once(":=") {
            Some((logger, level)) => {
                if logger.is_empty() {
                    return Err(invalid("no logger name before ':='"));
                }
                let level = LogLevel::parse(level).ok_or_else(|| invalid(bad_level))?;
                self.logger_levels.push((logger.to_owned(), level));
            }
            None => self.log_level = Some(LogLevel::parse(rule).ok_or_else(|| invalid(bad_level))?),
        }
        Ok(())
    }

    /// The `-r` rules, in command-line order (the first matching rule applies).
    pub fn remaps(&self) -> &[RemapRule] {
        &self.remaps
    }

    /// The `-p` rules, in command-line order.
    pub fn params(&self) -> &[ParamOverride] {
        &self.params
    }

    /// The `--params-file` paths, in command-line order (later files win).
    pub fn params_files(&self) -> &[PathBuf] {
        &self.params_files
    }

    /// The default log level from `--log-level LEVEL` (the last one given).
    pub fn log_level(&self) -> Option<LogLevel> {
        self.log_level
    }

    /// Per-logger levels from `--log-level logger:=LEVEL`, in order.
    pub fn logger_levels(&self) -> &[(String, LogLevel)] {
        &self.logger_levels
    }

    /// `Some(true)` for `--enable-rosout-logs`, `Some(false)` for `--disable-rosout-logs` (the
    /// last one given), `None` if neither was given (rosout is then on, as in rcl).
    pub fn rosout(&self) -> Option<bool> {
        self.rosout
    }
}

/// Parses a `-r` rule as rcl's `_rcl_parse_remap_begin_remap_rule` does.
fn parse_remap(flag: &str, rule: &str) -> Result<RemapRule> {
    let invalid = |reason: String| Error::InvalidRosArg {
        flag: flag.to_owned(),
        rule: rule.to_owned(),
        reason,
    };
    let (left, to) = rule
        .split_once(":=")
        .ok_or_else(|| invalid("expected from:=to".into()))?;
    let (node, from) = node_prefix(left);
    let (from, only) = if let Some(rest) = from.strip_prefix("rostopic://") {
        (rest, Some(NameKind::Topic))
    } else if let Some(rest) = from.strip_prefix("rosservice://") {
        (rest, Some(NameKind::Service))
    } else {
        (from, None)
    };
    let kind = match from {
        "__node" | "__name" if only.is_none() => {
            names::validate_node_name(to).map_err(|e| invalid(e.to_string()))?;
            RemapKind::NodeName(to.to_owned())
        }
        "__ns" if only.is_none() => {
            // rcl's lexer allows a trailing slash on the namespace; drop it.
            let ns = if to.len() > 1 {
                to.strip_suffix('/').unwrap_or(to)
            } else {
                to
            };
            if !ns.starts_with('/') {
                return Err(invalid(
                    "the namespace must be absolute (start with '/')".into(),
                ));
            }
            names::validate_namespace(ns).map_err(|e| invalid(e.to_string()))?;
            RemapKind::Namespace(ns.to_owned())
        }
        _ => {
            if from.is_empty() {
                return Err(invalid("nothing to match before ':='".into()));
            }
            if from.contains('*') {
                return Err(invalid(
                    "wildcards in remap rules are not implemented (rcl neither)".into(),
                ));
            }
            if to.contains('\\') {
                return Err(invalid(
                    "back-references are not implemented (rcl neither)".into(),
                ));
            }
            names::validate_topic_name(from).map_err(|e| invalid(e.to_string()))?;
            names::validate_topic_name(to).map_err(|e| invalid(e.to_string()))?;
            RemapKind::Name {
                from: from.to_owned(),
                to: to.to_owned(),
                only,
            }
        }
    };
    Ok(RemapRule {
        node: node.map(str::to_owned),
        kind,
    })
}

/// Parses a `-p` rule as rcl's `_rcl_parse_param_rule` does: `[node:]name:=value`, the name made
/// of tokens joined by `.`, the value YAML.
fn parse_param(flag: &str, rule: &str) -> Result<ParamOverride> {
    let invalid = |reason: String| Error::InvalidRosArg {
        flag: flag.to_owned(),
        rule: rule.to_owned(),
        reason,
    };
    let (left, value) = rule
        .split_once(":=")
        .ok_or_else(|| invalid("expected name:=value".into()))?;
    let (node, name) = node_prefix(left);
    if !name.split('.').all(is_token) {
        return Err(invalid(format!(
            "'{name}' is not a parameter name (letters, digits and '_', groups joined by '.')"
        )));
    }
    let value = params::parse_value(value, name, &format!("--ros-args {flag} {rule}"))?;
    Ok(ParamOverride {
        node: node.map(str::to_owned),
        name: name.to_owned(),
        value,
        rule: rule.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamValue;

    fn parse(args: &[&str]) -> Result<(RosArgs, Vec<String>)> {
        RosArgs::parse(args.iter().copied())
    }

    fn err(args: &[&str]) -> String {
        parse(args).unwrap_err().to_string()
    }

    /// rcl_parse_arguments: ROS sections run from --ros-args to `--`; several sections; the rest
    /// is returned in order, a `--` outside a section included.
    #[test]
    fn sections_and_the_rest() {
        let (ros, rest) = parse(&[
            "sim",
            "--headless",
            "--ros-args",
            "-r",
            "a:=b",
            "--",
            "--seed",
            "7",
            "--ros-args",
            "--ros-args",
            "-p",
            "x:=1",
            "--",
            "--",
            "tail",
        ])
        .unwrap();
        assert_eq!(rest, ["sim", "--headless", "--seed", "7", "--", "tail"]);
        assert_eq!(ros.remaps().len(), 1);
        assert_eq!(ros.params()[0].value, ParamValue::Integer(1));
        let (ros, rest) = parse(&["sim", "--ros-args", "-p", "x:=on"]).unwrap();
        assert_eq!(rest, ["sim"]);
        assert_eq!(ros.params()[0].value, ParamValue::Bool(true));
        let (ros, rest) = parse(&["sim", "a:=b", "__params:=x.yaml"]).unwrap();
        assert_eq!(ros, RosArgs::default());
        assert_eq!(rest, ["sim", "a:=b", "__params:=x.yaml"]);
    }

    #[test]
    fn remap_rules() {
        let (ros, _) = parse(&[
            "--ros-args",
            "-r",
            "joint_states:=/arm/joint_states",
            "--remap",
            "sim:~/out:=out2",
            "-r",
            "__ns:=/hockey/",
            "-r",
            "__node:=sim2",
            "-r",
            "talker:__name:=t",
            "-r",
            "rostopic://chatter:=talk",
            "-r",
            "rosservice:///reset:=/sim/reset",
        ])
        .unwrap();
        let r = ros.remaps();
        assert_eq!(
            r[0],
            RemapRule {
                node: None,
                kind: RemapKind::Name {
                    from: "joint_states".into(),
                    to: "/arm/joint_states".into(),
                    only: None
                }
            }
        );
        assert_eq!(r[1].node.as_deref(), Some("sim"));
        assert!(matches!(&r[1].kind, RemapKind::Name { from, .. } if from == "~/out"));
        assert_eq!(r[2].kind, RemapKind::Namespace("/hockey".into()));
        assert_eq!(r[3].kind, RemapKind::NodeName("sim2".into()));
        assert_eq!(r[4].node.as_deref(), Some("talker"));
        assert_eq!(r[4].kind, RemapKind::NodeName("t".into()));
        assert!(
            matches!(&r[5].kind, RemapKind::Name { only: Some(NameKind::Topic), from, .. } if from == "chatter")
        );
        assert!(
            matches!(&r[6].kind, RemapKind::Name { only: Some(NameKind::Service), from, .. } if from == "/reset")
        );
    }

    #[test]
    fn invalid_remaps_name_the_rule() {
        assert_eq!(
            err(&["--ros-args", "-r", "a=b"]),
            "--ros-args -r 'a=b': expected from:=to"
        );
        assert_eq!(
            err(&["--ros-args", "-r", "__ns:=hockey"]),
            "--ros-args -r '__ns:=hockey': the namespace must be absolute (start with '/')"
        );
        assert!(err(&["--ros-args", "-r", "__node:=my-node"]).contains("'-'"));
        assert!(err(&["--ros-args", "-r", "a:=9b"]).contains("must not start with a digit"));
        assert!(err(&["--ros-args", "-r", "/a/*:=b"]).contains("wildcards"));
        assert!(err(&["--ros-args", "-r", ":=b"]).contains("nothing to match"));
        assert!(err(&["--ros-args", "-r", "a:="]).contains("must not be empty"));
    }

    #[test]
    fn param_rules() {
        let (ros, _) = parse(&[
            "--ros-args",
            "-p",
            "arm.max_velocity:=1.5",
            "--param",
            "sim:seed:=0x10",
            "-p",
            "zones:=[1.4, 1.8]",
            "-p",
            "name:='42'",
            "-p",
            "eq:=a:=b",
        ])
        .unwrap();
        let p = ros.params();
        assert_eq!(
            (p[0].node.as_deref(), p[0].name.as_str()),
            (None, "arm.max_velocity")
        );
        assert_eq!(p[0].value, ParamValue::Double(1.5));
        assert_eq!(p[1].node.as_deref(), Some("sim"));
        assert_eq!(p[1].value, ParamValue::Integer(16));
        assert_eq!(p[2].value, ParamValue::DoubleArray(vec![1.4, 1.8]));
        assert_eq!(p[3].value, ParamValue::String("42".into()));
        assert_eq!(p[4].value, ParamValue::String("a:=b".into()));
        assert_eq!(p[4].rule, "eq:=a:=b");
    }

    #[test]
    fn invalid_params_name_the_rule() {
        assert_eq!(
            err(&["--ros-args", "-p", "x"]),
            "--ros-args -p 'x': expected name:=value"
        );
        assert!(err(&["--ros-args", "-p", "a..b:=1"]).contains("'a..b' is not a parameter name"));
        assert_eq!(
            err(&["--ros-args", "-p", "x:="]),
            "--ros-args -p x:=: no value after ':='"
        );
        assert!(
            err(&["--ros-args", "-p", "x:=[1, a]"]).starts_with("--ros-args -p x:=[1, a]: list")
        );
    }

    #[test]
    fn params_files_and_log_levels() {
        let (ros, _) = parse(&[
            "--ros-args",
            "--params-file",
            "a.yaml",
            "--params-file",
            "b.yaml",
            "--log-level",
            "DEBUG",
            "--log-level",
            "rcl:=warn",
            "--log-level",
            "info",
            "--disable-rosout-logs",
        ])
        .unwrap();
        assert_eq!(
            ros.params_files(),
            [PathBuf::from("a.yaml"), PathBuf::from("b.yaml")]
        );
        assert_eq!(ros.log_level(), Some(LogLevel::Info));
        assert_eq!(ros.logger_levels(), [("rcl".to_owned(), LogLevel::Warn)]);
        assert_eq!(ros.rosout(), Some(false));
        assert_eq!(
            LogLevel::Debug.to_log_filter(),
            Some(log::LevelFilter::Debug)
        );
        assert_eq!(LogLevel::Unset.to_log_filter(), None);
        assert!(err(&["--ros-args", "--log-level", "loud"]).contains("not a log level"));
        assert!(err(&["--ros-args", "--log-level", ":=info"]).contains("no logger name"));
    }

    /// rclcpp throws UnknownROSArgsError for anything rcl did not parse; the flag is named.
    #[test]
    fn unknown_and_unsupported_flags_are_errors() {
        assert!(
            err(&["sim", "--ros-args", "--remapp", "a:=b"])
                .starts_with("--ros-args: unknown argument '--remapp'")
        );
        assert!(err(&["--ros-args", "stray"]).contains("'stray'"));
        assert_eq!(
            err(&["--ros-args", "--enclave", "/x"]),
            "--ros-args: '--enclave' is an rcl flag that ros_common does not support"
        );
        assert_eq!(
            err(&["--ros-args", "-r"]),
            "--ros-args: '-r' needs a value after it"
        );
        assert!(err(&["--ros-args", "--params-file"]).contains("'--params-file' needs a value"));
    }
}
