//! The crate's one error type.

/// Everything that can go wrong in this crate: a bad argument, name or parameter. Every message
/// names what it is about: the flag, the name, the file and line, or the parameter.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An argument inside `--ros-args` that is no ROS flag at all.
    #[error(
        "--ros-args: unknown argument '{flag}' (known flags: -r/--remap, -p/--param, \
         --params-file, --log-level, --enable-rosout-logs, --disable-rosout-logs; end the ROS \
         arguments with '--')"
    )]
    UnknownRosArg {
        /// The argument as given.
        flag: String,
    },
    /// A flag rcl knows that this crate does not implement.
    #[error("--ros-args: '{flag}' is an rcl flag that ros_common does not support")]
    UnsupportedRosArg {
        /// The flag as given.
        flag: String,
    },
    /// A `--ros-args` flag at the end of the arguments, without its value.
    #[error("--ros-args: '{flag}' needs a value after it")]
    MissingRosArgValue {
        /// The flag as given.
        flag: String,
    },
    /// A `--ros-args` rule that does not parse.
    #[error("--ros-args {flag} '{rule}': {reason}")]
    InvalidRosArg {
        /// The flag (`-r`, `-p`, `--log-level`).
        flag: String,
        /// The rule after the flag.
        rule: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An invalid topic or service name, node name or namespace.
    #[error("invalid {kind} '{name}': {reason}")]
    InvalidName {
        /// What the name names: "topic name", "node name", "namespace", ...
        kind: &'static str,
        /// The name as given.
        name: String,
        /// The ROS naming rule it breaks.
        reason: String,
    },
    /// A parameter file that cannot be read.
    #[error("{path}: cannot read parameter file: {source}")]
    ParamFileRead {
        /// The path as given to `--params-file`.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A parameter file, or a `-p` value, that is not valid ROS 2 parameter YAML.
    #[error("{location}: {reason}")]
    ParamSyntax {
        /// `file:line`, or the `-p` rule.
        location: String,
        /// What is wrong there.
        reason: String,
    },
    /// The node's effective parameters do not fit its configuration struct (unknown key, wrong
    /// type, missing key). The message names the key and where its value came from.
    #[error("{0}")]
    Config(String),
}

/// This crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
