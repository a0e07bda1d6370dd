//! The crate's one error type.

/// Everything that can go wrong in this crate. Every message names what it is about: the flag,
/// the name, the file and line, or the parameter.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A bad `--ros-args` argument, name, parameter file or parameter (see [`ros_config::Error`]).
    #[error(transparent)]
    Config(#[from] ros_config::Error),
    /// Arguments outside `--ros-args` given to a node that takes none.
    #[error("unexpected arguments {args:?}: node options go after --ros-args (-p name:=value)")]
    UnexpectedArgs {
        /// The arguments after the program name.
        args: Vec<String>,
    },
    /// A node's task panicked or was cancelled.
    #[error("{fqn}: the node's task failed: {reason}")]
    TaskFailed {
        /// The node's fully qualified name.
        fqn: String,
        /// tokio's join error.
        reason: String,
    },
    /// A `ROS_DOMAIN_ID` (or a domain given in code) that is no valid DDS domain.
    #[error("{origin}='{value}': {reason}")]
    DomainId {
        /// Where the value came from: `ROS_DOMAIN_ID` or `RosNodeBuilder::domain_id`.
        origin: &'static str,
        /// The value.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A function that spawns tasks was called outside a tokio runtime.
    #[error("{0} must be called inside a tokio runtime")]
    NoRuntime(&'static str),
    /// ros2-client (RustDDS) could not create a context, node, topic or endpoint.
    #[error("{what}: {reason}")]
    Dds {
        /// What was being created, e.g. "publisher on /joint_states".
        what: String,
        /// ros2-client's error message.
        reason: String,
    },
    /// A message type whose DDS type name ros2-client would spell differently.
    #[error(
        "message type {ros_type}: ros2-client would use DDS type '{ros2_client}', not '{ours}'"
    )]
    TypeName {
        /// The ROS type, e.g. `std_srvs/srv/Trigger_Request`.
        ros_type: &'static str,
        /// The type name ros2-client derives from package and name.
        ros2_client: String,
        /// [`hockey_msgs::RosMessage::DDS_TYPE`].
        ours: &'static str,
    },
    /// A signal handler could not be installed.
    #[error("cannot listen for {signal}: {source}")]
    Signal {
        /// The signal, "SIGINT" or "SIGTERM".
        signal: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// This crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
