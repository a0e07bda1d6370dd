//! The [`Link`] the remote task and policy run over ([`crate::remote`]): publish a message,
//! receive the next one within a timeout, call the reset service, read the clock; the
//! messages each way ([`Outbound`], [`Inbound`]) and what a remote step can fail with
//! ([`RemoteError`]). The DDS adapter implements [`Link`] (`ros`); tests use an in-memory one.

use std::time::Duration;

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::{
    DecisionRequest, EpisodeResult, ExecutorStatus, PrimitiveParameters, StrikeResult,
};
use hockey_msgs::srv::{ResetPuckRequest, ResetPuckResponse};

/// What the transport under the remote task could not do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// A message was not published.
    #[error("publishing on {topic}: {detail}")]
    Publish {
        /// The topic.
        topic: String,
        /// The transport's account of it.
        detail: String,
    },
    /// The reset service did not answer.
    #[error("reset: {detail}")]
    Reset {
        /// The transport's account of it.
        detail: String,
    },
}

/// Why the other nodes' part of a step failed: only that episode is lost.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RemoteError {
    /// The transport failed.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The world refused the reset.
    #[error("reset refused: {message}")]
    ResetRefused {
        /// The service's reason.
        message: String,
    },
    /// No usable state observation came in time.
    #[error(
        "no target puck observation stamped at or after {since_s:.3} s ({after}) within \
         {timeout_s} s"
    )]
    NoObservation {
        /// The stamp it had to be at or after (s).
        since_s: f64,
        /// After what: `after the reset`, `after the strike`.
        after: &'static str,
        /// The wait (s).
        timeout_s: f64,
    },
    /// The executor refused the primitive (e.g. beyond the arm's limits in reject mode).
    #[error("the executor rejected the primitive: {reason}")]
    Rejected {
        /// The executor's reason.
        reason: String,
    },
    /// The world moved without a decision (a restarted executor replaying an old command):
    /// no reward of this episode can be trusted.
    #[error("a strike ran that was not asked for (step {step}; asked up to {asked_up_to:?})")]
    UnaskedStrike {
        /// The strike's step.
        step: u32,
        /// The step in flight, if any.
        asked_up_to: Option<u32>,
    },
    /// No strike result came in time.
    #[error("no strike result for episode {episode} step {step} within {timeout_s} s")]
    NoStrikeResult {
        /// The episode.
        episode: u64,
        /// The step.
        step: usize,
        /// The wait (s).
        timeout_s: f64,
    },
    /// The referee judged the strike invalid.
    #[error("strike failed: {reason}")]
    StrikeFailed {
        /// The referee's reason.
        reason: String,
    },
    /// The learner did not answer in time.
    #[error("no primitive parameters for episode {episode} step {step} within {timeout_s} s")]
    NoPrimitive {
        /// The episode.
        episode: u64,
        /// The step.
        step: usize,
        /// The wait (s).
        timeout_s: f64,
    },
    /// A message that does not validate.
    #[error("{what}: {error}")]
    Malformed {
        /// Which message: `strike result`, `primitive parameters`.
        what: &'static str,
        /// What is wrong with it.
        error: hockey_msgs::ValidationError,
    },
    /// Primitive parameters of the wrong length.
    #[error("primitive parameters have {got} values, expected {expected}")]
    PrimitiveLength {
        /// Values received.
        got: usize,
        /// The omega dimension.
        expected: usize,
    },
}

/// A message the episode manager receives.
#[derive(Debug, Clone, PartialEq)]
pub enum Inbound {
    /// The learner's answer to a decision request.
    Primitive(PrimitiveParameters),
    /// The referee's (simulator's) outcome of a strike.
    Strike(StrikeResult),
    /// What the executor did with a primitive.
    Executor(ExecutorStatus),
    /// A state observation: the target puck.
    Target(PointStamped),
    /// An observation of the control puck (used by the tracker referee).
    Control(PointStamped),
}

/// A message the episode manager publishes.
#[derive(Debug, Clone, PartialEq)]
pub enum Outbound {
    /// Asks the learner for step `k`'s primitive.
    Decision(DecisionRequest),
    /// The manager's account of one strike (with its reward).
    Strike(StrikeResult),
    /// One finished (or failed) episode.
    Episode(EpisodeResult),
}

/// The transport under the remote task and policy.
pub trait Link {
    /// Publishes `message`.
    fn send(&mut self, message: Outbound) -> Result<(), LinkError>;
    /// The next received message, or `None` once `timeout` has passed without one.
    fn receive(&mut self, timeout: Duration) -> Option<Inbound>;
    /// Calls the reset service; the error says why there was no answer in `timeout`.
    fn reset_puck(
        &mut self,
        request: ResetPuckRequest,
        timeout: Duration,
    ) -> Result<ResetPuckResponse, LinkError>;
    /// The time to stamp outgoing messages with (simulation time under `use_sim_time`).
    fn now(&self) -> Time;
}
