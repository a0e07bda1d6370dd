//! The DDS side: [`RosNode`], one ros2-client node on its own context, with resolved names,
//! parameters, a spinner and a clock; and [`shutdown_signal`].
//!
//! Measured with ros2-client 0.12.1 here (docs/dds-notes.md): each node gets its own `Context`
//! (several nodes on one context lose match events), `ROS_DOMAIN_ID` is read here because
//! `Context::new()` ignores it, and the spinner runs on tokio because parameter services,
//! graph events and `wait_for_*` need it.

use std::collections::BTreeMap;
use std::sync::Arc;

use futures::StreamExt;
use hockey_msgs::RosMessage;
use hockey_msgs::rosgraph_msgs::Clock as ClockMsg;
use ros2_client::dds::rustdds::{DomainParticipant, Topic};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, ParameterValue,
    Publisher, QosProfile, Subscription,
};
use serde::de::DeserializeOwned;
use tokio::task::JoinHandle;

use crate::args::RosArgs;
use crate::clock::{Clock, SimClock, WallClock};
use crate::error::{Error, Result};
use crate::names::NameResolver;
use crate::params::{NodeParams, ParamFile, ParamValue, embedded_params_label};
use crate::qos;

/// Highest DDS domain: the RTPS ports (7400 + 250 * id + offsets) must fit in 16 bits.
pub const MAX_DOMAIN_ID: u16 = 232;

const DOMAIN_RANGE: &str =
    "out of range: DDS domains are 0 to 232 (the RTPS ports must fit in 16 bits)";

/// Parses a `ROS_DOMAIN_ID` value: unset or empty is domain 0 (as in rcl's
/// `rcl_get_default_domain_id`); otherwise a decimal number up to [`MAX_DOMAIN_ID`].
pub fn parse_domain_id(value: Option<&str>) -> Result<u16> {
    let Some(text) = value.filter(|v| !v.is_empty()) else {
        return Ok(0);
    };
    let bad = |reason: String| Error::DomainId {
        origin: "ROS_DOMAIN_ID",
        value: text.to_owned(),
        reason,
    };
    if !text.chars().all(|c| c.is_ascii_digit()) {
        return Err(bad("not a decimal number".into()));
    }
    match text.parse::<u16>() {
        Ok(id) if id <= MAX_DOMAIN_ID => Ok(id),
        _ => Err(bad(DOMAIN_RANGE.into())),
    }
}

/// The domain from the `ROS_DOMAIN_ID` environment variable (see [`parse_domain_id`]).
pub fn domain_id_from_env() -> Result<u16> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(value) => parse_domain_id(Some(&value)),
        Err(std::env::VarError::NotPresent) => Ok(0),
        Err(std::env::VarError::NotUnicode(value)) => Err(Error::DomainId {
            origin: "ROS_DOMAIN_ID",
            value: value.to_string_lossy().into_owned(),
            reason: "not valid UTF-8".into(),
        }),
    }
}

/// ros2-client's type name for `M`, checked against [`RosMessage::DDS_TYPE`]: a wrong DDS type
/// name still matches on the topic name but delivers nothing.
pub fn message_type_name<M: RosMessage>() -> Result<MessageTypeName> {
    let type_name = MessageTypeName::new(M::PACKAGE, M::NAME);
    let dds = type_name.dds_msg_type();
    if dds != M::DDS_TYPE {
        return Err(Error::TypeName {
            ros_type: M::ROS_TYPE,
            ros2_client: dds,
            ours: M::DDS_TYPE,
        });
    }
    Ok(type_name)
}

/// Makes every reader and writer of `M` in this process announce `M`'s RIHS01 type hash in its
/// DDS USER_DATA, as rmw_fastrtps and rmw_cyclonedds do since Iron (`typehash=RIHS01_<hex>;`,
/// rmw_dds_common's encoding): without it `ros2 topic info -v` says "Topic type hash:
/// INVALID" for the endpoint. Needs the patched rustdds of `vendor/`.
pub fn announce_type_hash<M: RosMessage>() {
    ros2_client::dds::rustdds::discovery::set_type_user_data(
        M::DDS_TYPE,
        type_hash_user_data(M::TYPE_HASH).as_bytes(),
    );
}

/// The USER_DATA text that announces `type_hash`.
fn type_hash_user_data(type_hash: &str) -> String {
    format!("typehash={type_hash};")
}

fn dds_error(what: impl Into<String>, e: impl std::fmt::Display) -> Error {
    Error::Dds {
        what: what.into(),
        reason: e.to_string(),
    }
}

fn ros_value(value: &ParamValue) -> ParameterValue {
    match value {
        ParamValue::Bool(v) => ParameterValue::Boolean(*v),
        ParamValue::Integer(v) => ParameterValue::Integer(*v),
        ParamValue::Double(v) => ParameterValue::Double(*v),
        ParamValue::String(v) => ParameterValue::String(v.clone()),
        ParamValue::BoolArray(v) => ParameterValue::BooleanArray(v.clone()),
        ParamValue::IntegerArray(v) => ParameterValue::IntegerArray(v.clone()),
        ParamValue::DoubleArray(v) => ParameterValue::DoubleArray(v.clone()),
        ParamValue::StringArray(v) => ParameterValue::StringArray(v.clone()),
    }
}

/// A validator that accepts only the values a node started with: it read its configuration at
/// start-up, so a remote `ros2 param set` must fail rather than silently do nothing.
fn read_only(
    params: &NodeParams,
) -> impl Fn(&str, &ParameterValue) -> std::result::Result<(), String> + Send + Sync + 'static {
    // Compared by their Debug text so that a NaN equals itself.
    let declared: BTreeMap<String, String> = params
        .iter()
        .map(|(name, value)| (name.to_owned(), format!("{:?}", ros_value(value))))
        .collect();
    move |name, value| {
        if declared.get(name) == Some(&format!("{value:?}")) {
            Ok(())
        } else {
            Err(format!(
                "parameter '{name}' is read at start-up only: restart the node with -p \
                 {name}:=VALUE"
            ))
        }
    }
}

/// Declares the effective parameters, so that `ros2 param list/get` show them, read-only.
fn node_options(params: &NodeParams, rosout: bool) -> NodeOptions {
    let mut options = NodeOptions::new().enable_rosout(rosout);
    for (name, value) in params.iter() {
        options = options.declare_parameter(name, ros_value(value));
    }
    options.parameter_validator(Box::new(read_only(params)))
}

/// Aborts a task when dropped.
struct AbortOnDrop(JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Builds a [`RosNode`]; see [`RosNode::builder`].
#[derive(Debug, Clone)]
#[must_use]
pub struct RosNodeBuilder {
    name: String,
    namespace: String,
    args: RosArgs,
    domain_id: Option<u16>,
    defaults: Vec<ParamFile>,
}

impl RosNodeBuilder {
    /// The node's parameter file compiled into it (its `params/<name>.yaml`, with
    /// `include_str!`), read before every `--params-file`, so that the node runs without one
    /// and a file or `-p` overrides single keys. Messages name it
    /// [`embedded_params_label`] of the node's name as written in code.
    pub fn embedded_defaults(mut self, text: &str) -> Result<Self> {
        let label = embedded_params_label(&self.name);
        self.defaults.push(ParamFile::parse(label, text)?);
        Ok(self)
    }

    /// The namespace as written in code (default `/`); `-r __ns:=` overrides it.
    pub fn namespace(mut self, namespace: &str) -> Self {
        self.namespace = namespace.to_owned();
        self
    }

    /// The ROS arguments (default: none). Usually `RosArgs::from_env()?.0`.
    pub fn args(mut self, args: RosArgs) -> Self {
        self.args = args;
        self
    }

    /// The DDS domain, instead of `ROS_DOMAIN_ID`.
    pub fn domain_id(mut self, domain_id: u16) -> Self {
        self.domain_id = Some(domain_id);
        self
    }

    /// Resolves name and parameters, reads the parameter files, opens a DDS participant (a new
    /// context) and spawns the spinner (and, with `use_sim_time`, the `/clock` subscription)
    /// on the current tokio runtime.
    pub fn build(self) -> Result<RosNode> {
        let runtime = tokio::runtime::Handle::try_current()
            .map_err(|_| Error::NoRuntime("RosNode::build"))?;
        let names = NameResolver::new(&self.name, &self.namespace, &self.args)?;
        let fqn = names.fully_qualified_name();
        let params = NodeParams::load(&fqn, &self.defaults, &self.args)?;
        let use_sim_time = params.use_sim_time()?;
        let domain_id = match self.domain_id {
            Some(id) if id <= MAX_DOMAIN_ID => id,
            Some(id) => {
                return Err(Error::DomainId {
                    origin: "RosNodeBuilder::domain_id",
                    value: id.to_string(),
                    reason: DOMAIN_RANGE.into(),
                });
            }
            None => domain_id_from_env()?,
        };
        let context = Context::with_options(ContextOptions::new().domain_id(domain_id))
            .map_err(|e| dds_error(format!("DDS participant in domain {domain_id}"), e))?;
        let node_name = NodeName::new(names.namespace(), names.node_name())
            .map_err(|e| dds_error(format!("node name {fqn}"), e))?;
        let options = node_options(&params, self.args.rosout().unwrap_or(true));
        // The spinner's own /clock reader (vendor/ros2-client) is a rosgraph_msgs/Clock reader.
        announce_type_hash::<ClockMsg>();
        let mut node = context
            .new_node(node_name, options)
            .map_err(|e| dds_error(format!("node {fqn}"), e))?;
        let spinner = node
            .spinner()
            .map_err(|e| dds_error(format!("spinner of {fqn}"), e))?;
        let spinner_fqn = fqn.clone();
        let spinner = runtime.spawn(async move {
            if let Err(e) = spinner.spin().await {
                log::error!("{spinner_fqn}: spinner stopped: {e}");
            }
        });
        let mut ros_node = RosNode {
            clock_task: None,
            node,
            spinner,
            context,
            names,
            params,
            clock: Arc::new(WallClock),
            sim_clock: None,
            domain_id,
        };
        if use_sim_time {
            let subscription = ros_node.create_subscription::<ClockMsg>("/clock", &qos::clock())?;
            let sim_clock = Arc::new(SimClock::new());
            let feed = Arc::clone(&sim_clock);
            let task = runtime.spawn(async move {
                let stream = subscription.async_stream();
                futures::pin_mut!(stream);
                while let Some(message) = stream.next().await {
                    match message {
                        Ok((message, _)) => feed.set(message.clock),
                        Err(e) => log::warn!("{fqn}: /clock: {e:?}"),
                    }
                }
            });
            ros_node.clock_task = Some(AbortOnDrop(task));
            ros_node.clock = Arc::clone(&sim_clock) as Arc<dyn Clock>;
            ros_node.sim_clock = Some(sim_clock);
        }
        Ok(ros_node)
    }
}

/// One ROS 2 node: a ros2-client `Node` on its own DDS participant, with its spinner running,
/// its names resolved and remapped, its parameters loaded, and its clock.
///
/// Dropping it (or [`RosNode::shutdown`]) removes the node from `ros_discovery_info` and stops
/// the spinner; drop the publishers and subscriptions made from it first, as they keep the DDS
/// participant alive.
pub struct RosNode {
    // Drop order matters: the /clock task first, then the node (which stops the spinner and
    // leaves ros_discovery_info), then the context.
    clock_task: Option<AbortOnDrop>,
    node: Node,
    spinner: JoinHandle<()>,
    context: Context,
    names: NameResolver,
    params: NodeParams,
    clock: Arc<dyn Clock>,
    sim_clock: Option<Arc<SimClock>>,
    domain_id: u16,
}

impl RosNode {
    /// Starts building the node named `name` (as written in code; `-r __node:=` overrides it).
    pub fn builder(name: &str) -> RosNodeBuilder {
        RosNodeBuilder {
            name: name.to_owned(),
            namespace: "/".to_owned(),
            args: RosArgs::default(),
            domain_id: None,
            defaults: Vec::new(),
        }
    }

    /// The node's names and remap rules.
    pub fn names(&self) -> &NameResolver {
        &self.names
    }

    /// The node's fully qualified name after remapping.
    pub fn fully_qualified_name(&self) -> String {
        self.names.fully_qualified_name()
    }

    /// The node's effective parameters.
    pub fn params(&self) -> &NodeParams {
        &self.params
    }

    /// The node's typed configuration, from its parameters (unknown keys are errors).
    pub fn config<T: DeserializeOwned>(&self) -> Result<T> {
        Ok(self.params.deserialize()?)
    }

    /// The clock to inject into node logic: the `/clock` time with `use_sim_time`, else the
    /// wall clock.
    pub fn clock(&self) -> Arc<dyn Clock> {
        Arc::clone(&self.clock)
    }

    /// The simulation clock, with `use_sim_time` (e.g. to wait for the first `/clock` tick).
    pub fn sim_clock(&self) -> Option<Arc<SimClock>> {
        self.sim_clock.clone()
    }

    /// The DDS domain the node is in.
    pub fn domain_id(&self) -> u16 {
        self.domain_id
    }

    /// The ros2-client node, for what this type does not wrap (services, `wait_for_*`, counts).
    pub fn ros_node(&self) -> &Node {
        &self.node
    }

    /// The ros2-client node, mutably.
    pub fn ros_node_mut(&mut self) -> &mut Node {
        &mut self.node
    }

    /// The topic written `name` in code, resolved and remapped, and as ros2-client names it.
    fn topic_name(&self, name: &str) -> Result<(String, Name)> {
        let resolved = self.names.resolve_topic(name)?;
        let ros_name = Name::parse(&resolved).map_err(|e| ros_config::Error::InvalidName {
            kind: "topic name",
            name: resolved.clone(),
            reason: e.to_string(),
        })?;
        Ok((resolved, ros_name))
    }

    fn topic<M: RosMessage>(&self, name: &str, qos: &QosProfile) -> Result<(Topic, String)> {
        let (resolved, ros_name) = self.topic_name(name)?;
        let type_name = message_type_name::<M>()?;
        announce_type_hash::<M>();
        let topic = self
            .node
            .create_topic(&ros_name, type_name, qos)
            .map_err(|e| dds_error(format!("topic {resolved}"), e))?;
        Ok((topic, resolved))
    }

    /// The writers this node's participant discovers on the topic written `topic` in code
    /// (resolved and remapped), counted as `ros2_client::Node::publisher_count` counts them,
    /// through a handle that the node's task can own (it cannot borrow the node).
    pub fn discovered_writers(&self, topic: &str) -> Result<DiscoveredWriters> {
        let (resolved, ros_name) = self.topic_name(topic)?;
        let node_name = NodeName::new(self.names.namespace(), self.names.node_name())
            .map_err(|e| dds_error(format!("node name {}", self.fully_qualified_name()), e))?;
        Ok(DiscoveredWriters {
            participant: self.context.domain_participant(),
            dds_topic: ros_name.to_dds_name("rt", &node_name, ""),
            topic: resolved,
        })
    }

    /// A publisher of `M` on the topic written `topic` in code (resolved and remapped), with
    /// one of the [`qos`] profiles.
    pub fn create_publisher<M: RosMessage>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Publisher<M>> {
        let (dds_topic, resolved) = self.topic::<M>(topic, qos)?;
        self.node
            .create_publisher(&dds_topic, Some(qos.clone()))
            .map_err(|e| dds_error(format!("publisher on {resolved}"), e))
    }

    /// A subscription to `M` on the topic written `topic` in code (resolved and remapped),
    /// with one of the [`qos`] profiles.
    pub fn create_subscription<M: RosMessage + 'static>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Subscription<M>> {
        let (dds_topic, resolved) = self.topic::<M>(topic, qos)?;
        self.node
            .create_subscription(&dds_topic, Some(qos.clone()))
            .map_err(|e| dds_error(format!("subscription to {resolved}"), e))
    }

    /// Leaves the ROS graph: stops the `/clock` task, drops the node (it leaves
    /// `ros_discovery_info` at once), waits for the spinner to end, then closes the participant.
    pub async fn shutdown(self) {
        let RosNode {
            clock_task,
            node,
            spinner,
            context,
            ..
        } = self;
        drop(clock_task);
        let fqn = node.fully_qualified_name();
        drop(node);
        if let Err(e) = spinner.await {
            log::warn!("{fqn}: spinner task: {e}");
        }
        drop(context);
    }
}

/// The writers discovered on one topic ([`RosNode::discovered_writers`]). It holds the DDS
/// participant: drop it before the node shuts down (with the node's task).
#[derive(Clone)]
pub struct DiscoveredWriters {
    participant: DomainParticipant,
    /// The topic as DDS names it (`rt/...`).
    dds_topic: String,
    /// The topic as resolved.
    topic: String,
}

impl DiscoveredWriters {
    /// How many writers on the topic the participant has discovered now, matched or not.
    pub fn count(&self) -> usize {
        self.participant
            .discovered_writers()
            .iter()
            .filter(|w| w.publication_topic_data.topic_name == self.dds_topic)
            .count()
    }

    /// The topic, resolved and remapped.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// Waits for Ctrl-C (SIGINT) or SIGTERM and says which came; then drop the nodes (or call
/// [`RosNode::shutdown`]) so that they leave the graph at once instead of lingering as ghosts
/// until their DDS lease ends (about 50 s with RustDDS).
pub async fn shutdown_signal() -> Result<&'static str> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut interrupt = signal(SignalKind::interrupt()).map_err(|source| Error::Signal {
        signal: "SIGINT",
        source,
    })?;
    let mut terminate = signal(SignalKind::terminate()).map_err(|source| Error::Signal {
        signal: "SIGTERM",
        source,
    })?;
    let which = futures::future::select(Box::pin(interrupt.recv()), Box::pin(terminate.recv()));
    Ok(match which.await {
        futures::future::Either::Left(_) => "SIGINT",
        futures::future::Either::Right(_) => "SIGTERM",
    })
}

#[cfg(test)]
mod tests {
    use hockey_msgs::geometry_msgs::PointStamped;
    use hockey_msgs::std_srvs::TriggerRequest;

    use super::*;

    /// rcl_get_default_domain_id: unset or empty is 0; we also refuse what DDS cannot use.
    #[test]
    fn domain_ids() {
        assert_eq!(parse_domain_id(None).unwrap(), 0);
        assert_eq!(parse_domain_id(Some("")).unwrap(), 0);
        assert_eq!(parse_domain_id(Some("42")).unwrap(), 42);
        assert_eq!(parse_domain_id(Some("232")).unwrap(), 232);
        assert_eq!(
            parse_domain_id(Some("233")).unwrap_err().to_string(),
            format!("ROS_DOMAIN_ID='233': {DOMAIN_RANGE}")
        );
        assert!(parse_domain_id(Some("99999")).is_err());
        for bad in ["x", "-1", " 7", "0x10", "1.5"] {
            let e = parse_domain_id(Some(bad)).unwrap_err().to_string();
            assert!(e.contains("not a decimal number"), "{bad}: {e}");
        }
    }

    #[test]
    fn type_names_are_checked_against_hockey_msgs() {
        let t = message_type_name::<PointStamped>().unwrap();
        assert_eq!(t.dds_msg_type(), "geometry_msgs::msg::dds_::PointStamped_");
        let e = message_type_name::<TriggerRequest>()
            .unwrap_err()
            .to_string();
        assert!(e.contains("std_srvs::srv::dds_::Trigger_Request_"), "{e}");
    }

    /// rmw_dds_common's `encode_type_hash_for_user_data_qos`.
    #[test]
    fn the_type_hash_is_announced_as_rmw_dds_common_encodes_it() {
        assert_eq!(
            type_hash_user_data(PointStamped::TYPE_HASH),
            format!("typehash={};", PointStamped::TYPE_HASH)
        );
        assert!(PointStamped::TYPE_HASH.starts_with("RIHS01_"));
        assert_eq!(PointStamped::TYPE_HASH.len(), "RIHS01_".len() + 64);
    }

    #[test]
    fn declared_parameters_are_read_only() {
        let (args, _) = RosArgs::parse(["--ros-args", "-p", "x:=.nan", "-p", "k:=[1, 2]"]).unwrap();
        let params = NodeParams::resolve("/n", &[], args.params());
        let check = read_only(&params);
        assert_eq!(check("x", &ParameterValue::Double(f64::NAN)), Ok(()));
        assert_eq!(
            check("k", &ParameterValue::IntegerArray(vec![1, 2])),
            Ok(())
        );
        let e = check("k", &ParameterValue::IntegerArray(vec![3])).unwrap_err();
        assert!(e.contains("read at start-up only"), "{e}");
        assert!(check("new", &ParameterValue::Boolean(true)).is_err());
    }

    #[test]
    fn nodes_can_move_between_tasks() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<RosNode>();
        send_sync::<RosNodeBuilder>();
        send_sync::<DiscoveredWriters>();
    }

    #[test]
    fn embedded_defaults_are_named_after_the_node() {
        let builder = RosNode::builder("learner")
            .embedded_defaults("learner:\n  ros__parameters: {seed: 3}\n")
            .unwrap();
        assert_eq!(builder.defaults[0].path(), "embedded params/learner.yaml");
        let e = RosNode::builder("learner")
            .embedded_defaults("learner: [")
            .unwrap_err()
            .to_string();
        assert!(e.contains("embedded params/learner.yaml"), "{e}");
    }

    #[test]
    fn build_needs_a_runtime() {
        let e = RosNode::builder("n").build().err().map(|e| e.to_string());
        assert_eq!(
            e.as_deref(),
            Some("RosNode::build must be called inside a tokio runtime")
        );
    }
}
