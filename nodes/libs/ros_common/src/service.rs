//! Typed ROS 2 services on a [`RosNode`]: [`create_server`] and [`create_client`] for a
//! [`RosService`] of `hockey_msgs`, with the name resolved and remapped like a topic's.
//!
//! ros2-client's service endpoints take their own `Message` trait, which hockey_msgs' types
//! cannot implement here (orphan rule), so requests and responses travel in [`Wire`], a
//! transparent wrapper: the CDR bytes are the message's own. The mapping is
//! `ServiceMapping::Enhanced` (rmw_fastrtps, Jazzy's default; measured here: a Cyclone client
//! can call such a server, and Rust-Rust calls take 0.3-0.7 ms).

use std::time::Duration;

use hockey_msgs::{RosMessage, RosService};
use ros2_client::service::{Client, Server};
use ros2_client::{Message, Name, QosProfile, RmwRequestId, ServiceMapping, ServiceTypeName};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::node::RosNode;

/// A message as ros2-client's service endpoints carry it; serialises exactly as `T`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Wire<T>(pub T);

impl<T: RosMessage> Message for Wire<T> {}

/// The server side of service `S`.
pub struct ServiceServer<S: RosService> {
    server: Server<Wire<S::Request>, Wire<S::Response>>,
    name: String,
}

/// The client side of service `S`.
pub struct ServiceClient<S: RosService> {
    client: Client<Wire<S::Request>, Wire<S::Response>>,
    name: String,
}

/// Checks that ros2-client will spell the request and response DDS types as hockey_msgs does
/// (`pkg::srv::dds_::Name_Request_`): a wrong type name matches but delivers nothing.
fn service_type<S: RosService>() -> Result<ServiceTypeName> {
    let base = format!("{}::srv::dds_::{}", S::PACKAGE, S::NAME);
    for (ours, ros_type, suffix) in [
        (
            <S::Request as RosMessage>::DDS_TYPE,
            <S::Request as RosMessage>::ROS_TYPE,
            "_Request_",
        ),
        (
            <S::Response as RosMessage>::DDS_TYPE,
            <S::Response as RosMessage>::ROS_TYPE,
            "_Response_",
        ),
    ] {
        let theirs = format!("{base}{suffix}");
        if theirs != ours {
            return Err(Error::TypeName {
                ros_type,
                ros2_client: theirs,
                ours,
            });
        }
    }
    Ok(ServiceTypeName::new(S::PACKAGE, S::NAME))
}

/// The service name written `name` in code, resolved and remapped, as ros2-client takes it.
fn service_name(node: &RosNode, name: &str) -> Result<(Name, String)> {
    let resolved = node.names().resolve_service(name)?;
    let parsed = Name::parse(&resolved).map_err(|e| ros_config::Error::InvalidName {
        kind: "service name",
        name: resolved.clone(),
        reason: e.to_string(),
    })?;
    Ok((parsed, resolved))
}

fn dds_error(what: String, e: impl std::fmt::Debug) -> Error {
    Error::Dds {
        what,
        reason: format!("{e:?}"),
    }
}

/// Serves `S` as `name` (e.g. `~/reset_puck`), requests and responses with `qos` (rclcpp's
/// service default is [`crate::qos::reliable`]`(10)`).
pub fn create_server<S>(
    node: &mut RosNode,
    name: &str,
    qos: &QosProfile,
) -> Result<ServiceServer<S>>
where
    S: RosService,
    S::Request: Clone + 'static,
    S::Response: 'static,
{
    let type_name = service_type::<S>()?;
    let (service, resolved) = service_name(node, name)?;
    let server = node
        .ros_node_mut()
        .create_server(
            ServiceMapping::Enhanced,
            &service,
            &type_name,
            qos.clone(),
            qos.clone(),
        )
        .map_err(|e| dds_error(format!("server of {resolved}"), e))?;
    Ok(ServiceServer {
        server,
        name: resolved,
    })
}

/// A client of `S` at `name` (e.g. `/simulator/reset_puck`), with `qos` both ways.
pub fn create_client<S>(
    node: &mut RosNode,
    name: &str,
    qos: &QosProfile,
) -> Result<ServiceClient<S>>
where
    S: RosService,
    S::Request: Clone + 'static,
    S::Response: 'static,
{
    let type_name = service_type::<S>()?;
    let (service, resolved) = service_name(node, name)?;
    let client = node
        .ros_node_mut()
        .create_client(
            ServiceMapping::Enhanced,
            &service,
            &type_name,
            qos.clone(),
            qos.clone(),
        )
        .map_err(|e| dds_error(format!("client of {resolved}"), e))?;
    Ok(ServiceClient {
        client,
        name: resolved,
    })
}

impl<S> ServiceServer<S>
where
    S: RosService,
    S::Request: 'static,
    S::Response: 'static,
{
    /// The resolved service name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Waits for the next request (cancel-safe: a request is taken only when returned).
    pub async fn receive(&self) -> Result<(RmwRequestId, S::Request)> {
        self.server
            .async_receive_request()
            .await
            .map(|(id, Wire(request))| (id, request))
            .map_err(|e| dds_error(format!("request on {}", self.name), e))
    }

    /// Answers the request `id`.
    pub async fn respond(&self, id: RmwRequestId, response: S::Response) -> Result<()> {
        self.server
            .async_send_response(id, Wire(response))
            .await
            .map_err(|e| dds_error(format!("response on {}", self.name), e))
    }
}

impl<S> ServiceClient<S>
where
    S: RosService,
    S::Request: 'static,
    S::Response: 'static,
{
    /// The resolved service name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Waits until a server has matched both of the service's topics (needs the node's
    /// spinner, which [`RosNode`] runs).
    pub async fn wait_for_server(&self, node: &RosNode) {
        self.client.wait_for_service(node.ros_node()).await;
    }

    /// Sends `request` and waits up to `timeout` for its response. The first request right
    /// after matching was seen lost against a Cyclone server (docs/dds-notes.md), so a caller
    /// that must succeed retries on a timeout.
    pub async fn call(&self, request: S::Request, timeout: Duration) -> Result<S::Response> {
        match tokio::time::timeout(timeout, self.client.async_call_service(Wire(request))).await {
            Ok(Ok(Wire(response))) => Ok(response),
            Ok(Err(e)) => Err(dds_error(format!("call of {}", self.name), e)),
            Err(_) => Err(Error::Dds {
                what: format!("call of {}", self.name),
                reason: format!("no response within {timeout:?}"),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use hockey_msgs::srv::{ResetPuck, ResetPuckRequest};
    use hockey_msgs::std_srvs::Trigger;

    use super::*;

    #[test]
    fn service_type_names_match_hockey_msgs() {
        assert_eq!(
            service_type::<ResetPuck>().unwrap().type_name(),
            "ResetPuck"
        );
        assert_eq!(
            service_type::<Trigger>().unwrap().package_name(),
            "std_srvs"
        );
    }

    #[test]
    fn the_wire_wrapper_adds_no_bytes() {
        let request = ResetPuckRequest {
            sample: true,
            seed: 9,
            episode: 2,
            ..ResetPuckRequest::default()
        };
        assert_eq!(
            hockey_msgs::cdr::encode(&Wire(request)).unwrap(),
            hockey_msgs::cdr::encode(&request).unwrap()
        );
    }
}
