//! The `dmp_executor` node without DDS: its parameters ([`Config`]), the per-message logic
//! ([`ExecutorNode`]) that turns `hockey_msgs/PrimitiveParameters` and the latest
//! `sensor_msgs/JointState` into a `trajectory_msgs/JointTrajectory` for the arm driver and a
//! `hockey_msgs/ExecutorStatus`, and the hold of a command that came before the first contact
//! with the arm ([`CommandHold`]). The DDS runner (`ros` module) only moves messages, so every
//! decision here is unit-testable.
//!
//! Rules (see [`ExecutorNode::on_parameters`]):
//! - each `(episode, step)` is answered once, in increasing order; one at or before the last
//!   answered (a transient-local replay, an old answer re-sent by a restarted learner) or more
//!   than [`MAX_EPISODE_JUMP`] episodes ahead is [`Response::Duplicate`] and gets no answer;
//! - parameters are rejected (status `REJECTED`, nothing sent to the arm) while the safety stop
//!   is engaged, when malformed (not finite, `omega` not 2 values per joint, `duration` not > 0),
//!   when `joint_names` are not exactly the URDF's joints (any order: omega is reordered), when
//!   `duration` is not the demonstration's, before a usable `/joint_states`, or when the limits
//!   refuse the trajectory (`limit_mode: reject`);
//! - otherwise the strike is planned from the measured positions at rest and sent, `ACCEPTED`
//!   or `CLAMPED` (the reason names each joint and limit). Whatever is sent has passed
//!   [`MotionLimits::check`](crate::MotionLimits::check) after its times were rounded to
//!   nanoseconds, so nothing outside the limits reaches the arm topic.

use std::time::{Duration, Instant};

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{ExecutorStatus, PrimitiveParameters};
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::std_msgs::Header;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use serde::Deserialize;

use crate::msg::{SendError, as_sent, stop_trajectory, to_joint_trajectory};
use crate::{DmpError, LimitHit, LimitMode, LimitReport, PlannerSettings, StrikePlanner};

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "dmp_executor";
/// `params/dmp_executor.yaml`, compiled in: the node's defaults, below every `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/dmp_executor.yaml");

/// Parameters subscribed (commands QoS).
pub const PARAMETERS_TOPIC: &str = "/learner/primitive_parameters";
/// Measured joint positions (sensor_data QoS).
pub const JOINT_STATES_TOPIC: &str = "/joint_states";
/// `std_msgs/Bool`: true halts the arm and refuses all parameters until false
/// (`ros_common::qos::safety_stop()`: best-effort, volatile, so that every writer matches;
/// latched in a file, [`crate::safety`]).
pub const SAFETY_STOP_TOPIC: &str = "~/safety_stop";
/// The arm driver's trajectory topic (reliable(10)).
pub const TRAJECTORY_TOPIC: &str = "/joint_trajectory_controller/joint_trajectory";
/// `hockey_msgs/ExecutorStatus`, one per answered parameters message (results QoS).
pub const STATUS_TOPIC: &str = "~/status";

/// Largest difference between a message's `duration` and the demonstration's that still counts
/// as the same (s): allows for a duration that went through text.
pub const DURATION_TOLERANCE_S: f64 = 1e-6;

/// The node's parameters (all optional; unknown keys are rejected by ros_common). Defaults are
/// the constants of [`crate::planner`], as in `params/dmp_executor.yaml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// `clamp` (slow down and clamp into the limits) or `reject` (refuse a trajectory that
    /// breaks one).
    pub limit_mode: LimitMode,
    /// Acceleration bound of every joint (rad/s^2).
    pub max_acceleration_rad_per_s2: f64,
    /// Fraction of the URDF velocity limits a trajectory may use, in (0, 1].
    pub velocity_margin: f64,
    /// Deceleration of the stop segment after the strike (rad/s^2).
    pub stop_deceleration_rad_per_s2: f64,
    /// Sampling rate of the sent trajectory (Hz).
    pub rate_hz: f64,
    /// URDF file with the joint limits; empty: the embedded `urdf/lwr4plus_hockey.urdf`.
    pub robot_description_file: String,
    /// Demonstration CSV; empty: the embedded `params/demonstration.csv`.
    pub demonstration_file: String,
    /// The safety stop's latch file ([`crate::safety`]); empty: under the ROS home
    /// (`$ROS_HOME`, else `~/.ros`), `hockey_hireps/<node name>.safety_stop`.
    pub safety_stop_file: String,
}

impl Default for Config {
    fn default() -> Self {
        let settings = PlannerSettings::default();
        Self {
            limit_mode: LimitMode::Clamp,
            max_acceleration_rad_per_s2: settings.max_acceleration,
            velocity_margin: settings.velocity_margin,
            stop_deceleration_rad_per_s2: settings.stop_deceleration,
            rate_hz: settings.rate_hz,
            robot_description_file: String::new(),
            demonstration_file: String::new(),
            safety_stop_file: String::new(),
        }
    }
}

impl Config {
    /// The planner's share of the parameters.
    pub fn planner_settings(&self) -> PlannerSettings {
        PlannerSettings {
            max_acceleration: self.max_acceleration_rad_per_s2,
            velocity_margin: self.velocity_margin,
            stop_deceleration: self.stop_deceleration_rad_per_s2,
            rate_hz: self.rate_hz,
        }
    }
}

/// Why an [`ExecutorNode`] could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SetupError {
    /// The joint names do not fit the planner.
    #[error("{names} distinct joint names needed for a planner of {joints} joints")]
    JointNames {
        /// Distinct names given.
        names: usize,
        /// Joints of the planner.
        joints: usize,
    },
    /// The URDF or the demonstration could not be read into a planner.
    #[cfg(feature = "assets")]
    #[error(transparent)]
    Assets(#[from] crate::AssetError),
}

/// How far ahead of the last answered episode a command may be (invalid episodes count too).
pub const MAX_EPISODE_JUMP: u64 = 10_000;

/// Why parameters were refused; its text is the `REJECTED` status's reason.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    /// The safety stop is engaged.
    #[error("safety stop engaged")]
    SafetyStop,
    /// Not finite, or omega not two values per joint, or no positive duration.
    #[error("malformed parameters: {0}")]
    Malformed(hockey_msgs::ValidationError),
    /// `joint_names` are not exactly the URDF's joints.
    #[error(
        "joint_names must be the URDF's joints in any order: missing [{missing}], unknown [{unknown}]"
    )]
    JointNames {
        /// The URDF's joints not named, comma-separated.
        missing: String,
        /// Names that are no URDF joint, comma-separated.
        unknown: String,
    },
    /// Not the demonstration's duration.
    #[error(
        "duration {given} s is not the demonstration's {expected} s (this executor plays the \
         demonstration's DMP at its own duration)"
    )]
    Duration {
        /// The message's duration (s).
        given: f64,
        /// The demonstration's (s).
        expected: f64,
    },
    /// No joint state yet: the strike would start from an unknown pose.
    #[error("no {JOINT_STATES_TOPIC} received yet")]
    NoJointState,
    /// The latest joint state cannot be used (its reason).
    #[error("{0}")]
    ArmUnusable(String),
    /// The planner or the limits refused (in words, with joint names).
    #[error("{0}")]
    Planner(String),
    /// The rounded trajectory failed the last limit check (in words).
    #[error("final limit check: {0}")]
    FinalLimit(String),
    /// The trajectory does not fit the message.
    #[error(transparent)]
    Send(SendError),
    /// The message to send does not validate.
    #[error("final message check: {0}")]
    FinalMessage(hockey_msgs::ValidationError),
}

/// What to do with a parameters message as it arrives ([`ExecutorNode::on_arrival`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrival {
    /// Written before this executor started: never run it.
    Stale,
    /// No joint state yet: hold it for a moment (the first one is usually on its way).
    HoldForArm,
    /// Answer it now ([`ExecutorNode::on_parameters`]).
    Answer,
}

/// What to do with one parameters message.
#[derive(Debug, Clone, PartialEq)]
pub enum Response {
    /// This `(episode, step)` is at or before the last answered (a replay), or implausibly far
    /// ahead of it: nothing to publish (log it).
    Duplicate {
        /// Episode of the repeat.
        episode: u64,
        /// Step of the repeat.
        step: u32,
    },
    /// Publish `trajectory` on the arm topic (if any), then `status`.
    Answer {
        /// The trajectory; `None` when rejected.
        trajectory: Option<JointTrajectory>,
        /// ACCEPTED, CLAMPED or REJECTED, with the reason.
        status: ExecutorStatus,
    },
}

/// What the node knows of the arm's positions.
#[derive(Debug, Clone, PartialEq)]
enum ArmState {
    /// No `/joint_states` with our joints yet.
    Unknown,
    /// The latest usable positions, URDF order.
    Known(Vec<f64>),
    /// The latest `/joint_states` with our joints could not be used, and why.
    Unusable(String),
}

/// The executor's logic: parameters and joint states in, trajectories and statuses out. No DDS.
#[derive(Debug)]
pub struct ExecutorNode {
    planner: StrikePlanner,
    joint_names: Vec<String>,
    mode: LimitMode,
    arm: ArmState,
    last_answered: Option<(u64, u32)>,
    safety_stop: bool,
}

impl ExecutorNode {
    /// The node over `planner`, whose joints are named `joint_names` (URDF order, distinct).
    pub fn new(
        planner: StrikePlanner,
        joint_names: Vec<String>,
        mode: LimitMode,
    ) -> Result<Self, SetupError> {
        let distinct: std::collections::BTreeSet<&String> = joint_names.iter().collect();
        if distinct.len() != planner.n_joints() || joint_names.len() != planner.n_joints() {
            return Err(SetupError::JointNames {
                names: distinct.len(),
                joints: planner.n_joints(),
            });
        }
        Ok(Self {
            planner,
            joint_names,
            mode,
            arm: ArmState::Unknown,
            last_answered: None,
            safety_stop: false,
        })
    }

    /// The node of `params` over the texts of a URDF and a demonstration CSV.
    #[cfg(feature = "assets")]
    pub fn from_texts(
        params: &Config,
        urdf: &str,
        demonstration_csv: &str,
    ) -> Result<Self, SetupError> {
        let (planner, names) =
            StrikePlanner::from_texts(&params.planner_settings(), urdf, demonstration_csv)?;
        Self::new(planner, names, params.limit_mode)
    }

    /// The planner (the same one the in-process run uses).
    pub fn planner(&self) -> &StrikePlanner {
        &self.planner
    }

    /// The URDF's joint names, the order of every sent trajectory.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Whether the safety stop is engaged.
    pub fn safety_stop_engaged(&self) -> bool {
        self.safety_stop
    }

    /// Takes the positions of our joints from a `/joint_states` message (names in any order).
    /// A message with none of our joints (another device's) is ignored. Returns a line to log
    /// when the usability of the joint states changes, so a bad stream does not flood the log.
    pub fn on_joint_state(&mut self, message: &JointState) -> Option<String> {
        let next = match self.read_joint_state(message) {
            None => return None,
            Some(Ok(positions)) => ArmState::Known(positions),
            Some(Err(reason)) => ArmState::Unusable(reason),
        };
        let news = match (&self.arm, &next) {
            (ArmState::Known(_), ArmState::Known(_)) => None,
            (_, ArmState::Known(_)) => Some(format!("{JOINT_STATES_TOPIC}: usable")),
            (ArmState::Unusable(old), ArmState::Unusable(new)) if old == new => None,
            (_, ArmState::Unusable(reason)) => Some(reason.clone()),
            (_, ArmState::Unknown) => None,
        };
        self.arm = next;
        news
    }

    /// Our joints' positions in URDF order; `None` if the message has none of our joints.
    fn read_joint_state(&self, message: &JointState) -> Option<Result<Vec<f64>, String>> {
        let indices: Vec<Option<usize>> = self
            .joint_names
            .iter()
            .map(|joint| message.name.iter().position(|name| name == joint))
            .collect();
        if indices.iter().all(Option::is_none) {
            return None;
        }
        if let Err(e) = message.validate() {
            return Some(Err(format!("{JOINT_STATES_TOPIC} is malformed: {e}")));
        }
        let missing: Vec<&str> = self
            .joint_names
            .iter()
            .zip(&indices)
            .filter(|(_, index)| index.is_none())
            .map(|(name, _)| name.as_str())
            .collect();
        if !missing.is_empty() {
            return Some(Err(format!(
                "{JOINT_STATES_TOPIC} lacks the joints {}",
                missing.join(", ")
            )));
        }
        if message.position.is_empty() {
            return Some(Err(format!("{JOINT_STATES_TOPIC} has no positions")));
        }
        Some(Ok(indices
            .iter()
            .flatten()
            .map(|&i| message.position[i])
            .collect()))
    }

    /// Engages (`true`) or releases (`false`) the safety stop. Engaging returns the empty
    /// trajectory that stops the arm at once (sent again for every `true`, to be sure).
    pub fn on_safety_stop(&mut self, engaged: bool) -> Option<JointTrajectory> {
        self.safety_stop = engaged;
        engaged.then(|| stop_trajectory(&self.joint_names, Time::default()))
    }

    /// Whether any `/joint_states` with our joints has arrived (usable or not).
    pub fn has_heard_the_arm(&self) -> bool {
        !matches!(self.arm, ArmState::Unknown)
    }

    /// The stale-command rule, a safety rule: a message written (by the DDS source clock, ns)
    /// before this executor started (`started_ns`) is transient-local history replayed to a
    /// (re)started executor, a motion meant for an arm state long gone, and is never run; one
    /// without a source time is taken as live. A live one waits for the first joint state.
    pub fn on_arrival(&self, sent_ns: Option<i64>, started_ns: i64) -> Arrival {
        if sent_ns.is_some_and(|sent| sent < started_ns) {
            Arrival::Stale
        } else if self.has_heard_the_arm() {
            Arrival::Answer
        } else {
            Arrival::HoldForArm
        }
    }

    /// Answers one parameters message at time `now` (the status stamp); see the module docs.
    pub fn on_parameters(&mut self, message: &PrimitiveParameters, now: Time) -> Response {
        let key = (message.episode, message.step);
        // Commands move forward: (episode, step) only grows in a run, so one at or before the
        // last answered is a replay (a restarted learner re-sending an old answer), and one
        // implausibly far ahead is not of this run (it would make every real one look old).
        if let Some(last) = self.last_answered
            && (key <= last || key.0 > last.0.saturating_add(MAX_EPISODE_JUMP))
        {
            return Response::Duplicate {
                episode: key.0,
                step: key.1,
            };
        }
        self.last_answered = Some(key);
        let status = |status, reason| ExecutorStatus {
            header: Header {
                stamp: now,
                frame_id: String::new(),
            },
            episode: message.episode,
            step: message.step,
            status,
            reason,
        };
        match self.plan(message) {
            Ok((trajectory, report)) => {
                let reason = self.describe(&report);
                let code = if report.changed() {
                    ExecutorStatus::STATUS_CLAMPED
                } else {
                    ExecutorStatus::STATUS_ACCEPTED
                };
                Response::Answer {
                    trajectory: Some(trajectory),
                    status: status(code, reason),
                }
            }
            Err(refusal) => Response::Answer {
                trajectory: None,
                status: status(ExecutorStatus::STATUS_REJECTED, refusal.to_string()),
            },
        }
    }

    /// The message to send for `message`, or why there is none.
    fn plan(
        &self,
        message: &PrimitiveParameters,
    ) -> Result<(JointTrajectory, LimitReport), Refusal> {
        if self.safety_stop {
            return Err(Refusal::SafetyStop);
        }
        message.validate().map_err(Refusal::Malformed)?;
        let order = self.omega_order(&message.joint_names)?;
        let duration = self.planner.duration();
        if (message.duration - duration).abs() > DURATION_TOLERANCE_S {
            return Err(Refusal::Duration {
                given: message.duration,
                expected: duration,
            });
        }
        let start = match &self.arm {
            ArmState::Known(positions) => positions,
            ArmState::Unknown => return Err(Refusal::NoJointState),
            ArmState::Unusable(reason) => return Err(Refusal::ArmUnusable(reason.clone())),
        };
        let n = self.joint_names.len();
        let omega: Vec<f64> = order
            .iter()
            .map(|&i| message.omega[i])
            .chain(order.iter().map(|&i| message.omega[n + i]))
            .collect();
        let (trajectory, report) = self
            .planner
            .plan(start, &omega, self.mode)
            .map_err(|e| Refusal::Planner(self.describe_error(&e)))?;
        // The last word before the arm: whatever the planner did, check what is sent.
        let rounded = as_sent(trajectory, self.planner.limits()).map_err(|e| match e {
            SendError::Limits(e) => Refusal::FinalLimit(self.describe_error(&e)),
            e => Refusal::Send(e),
        })?;
        let sent = to_joint_trajectory(&rounded, &self.joint_names, Time::default())
            .map_err(|e| Refusal::Send(e.into()))?;
        sent.validate().map_err(Refusal::FinalMessage)?;
        Ok((sent, report))
    }

    /// For each URDF joint, its index in `names`; an error unless `names` are exactly the
    /// URDF's joints (they are distinct: the message was validated).
    fn omega_order(&self, names: &[String]) -> Result<Vec<usize>, Refusal> {
        let order: Option<Vec<usize>> = self
            .joint_names
            .iter()
            .map(|joint| names.iter().position(|name| name == joint))
            .collect();
        match order {
            Some(order) if names.len() == order.len() => Ok(order),
            _ => {
                let absent = |from: &[String], of: &[String]| {
                    from.iter()
                        .filter(|name| !of.contains(name))
                        .map(String::as_str)
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                Err(Refusal::JointNames {
                    missing: absent(&self.joint_names, names),
                    unknown: absent(names, &self.joint_names),
                })
            }
        }
    }

    fn name(&self, joint: usize) -> &str {
        self.joint_names.get(joint).map_or("?", String::as_str)
    }

    /// A planner error in words, with joint names instead of indices.
    fn describe_error(&self, error: &DmpError) -> String {
        match error {
            DmpError::LimitExceeded {
                what,
                joint,
                sample,
                value,
                limit,
            } => format!(
                "{what} of {} at sample {sample} is {value}, beyond the limit {limit} \
                 (limit_mode: {})",
                self.name(*joint),
                match self.mode {
                    LimitMode::Clamp => "clamp",
                    LimitMode::Reject => "reject",
                }
            ),
            other => other.to_string(),
        }
    }

    /// What the limits changed, naming each joint and limit; empty when nothing.
    fn describe(&self, report: &LimitReport) -> String {
        let hit = |h: &LimitHit| {
            let unit = match h.what {
                "goal velocity" | "velocity" => "rad/s",
                "acceleration" | "acceleration between samples" => "rad/s^2",
                _ => "rad",
            };
            format!(
                "{} of {} {} (limit {} {unit})",
                h.what,
                self.name(h.joint),
                h.value,
                h.limit
            )
        };
        let mut parts: Vec<String> = report
            .clamped_goals
            .iter()
            .map(|h| format!("clamped {}", hit(h)))
            .collect();
        if let Some(h) = &report.slowed_by {
            parts.push(format!(
                "slowed down {:.3}x for {}",
                report.time_scale,
                hit(h)
            ));
        }
        parts.extend(
            report
                .position_clamps
                .iter()
                .map(|h| format!("clamped {}", hit(h))),
        );
        if let Some(h) = &report.reshaped_for {
            parts.push(format!(
                "followed within the limits, as slowing down and clamping left {}",
                hit(h)
            ));
        }
        parts.join("; ")
    }
}

/// How long a command may wait for the first contact with the arm ([`CommandHold`]): the
/// first `/joint_states` after the executor started, and the trajectory writer's first match
/// with the arm's (or the simulator's) reader.
pub const FIRST_CONTACT_WAIT: Duration = Duration::from_secs(2);

/// Whether the executor is in contact with the arm, both ways.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contact {
    /// A joint state has come ([`ExecutorNode::has_heard_the_arm`]).
    pub heard_the_arm: bool,
    /// The trajectory writer has matched a reader (a volatile trajectory written before that
    /// reaches no arm; the two matches of a new peer can be seconds apart when a discovery
    /// message is lost).
    pub writer_matched: bool,
}

impl Contact {
    /// Both: a command can be answered.
    pub fn is_made(self) -> bool {
        self.heard_the_arm && self.writer_matched
    }
}

/// A held command let go by [`CommandHold::release`].
#[derive(Debug, Clone, PartialEq)]
pub struct Released<M> {
    /// The command, to answer now (with no joint state [`ExecutorNode::on_parameters`]
    /// rejects it and says why).
    pub command: M,
    /// Out of time with no reader matched: the trajectory may reach no arm (warn).
    pub no_reader: bool,
}

/// The one command that came before the first contact with the arm, held until contact or
/// until [`FIRST_CONTACT_WAIT`] after it came. The caller passes the time (`now`), so the rule
/// is tested without a clock.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandHold<M> {
    wait: Duration,
    held: Option<(M, Instant)>,
}

impl<M> Default for CommandHold<M> {
    fn default() -> Self {
        Self::new(FIRST_CONTACT_WAIT)
    }
}

impl<M> CommandHold<M> {
    /// A hold that lets a command wait `wait` at most.
    pub fn new(wait: Duration) -> Self {
        Self { wait, held: None }
    }

    /// A live command (not [`Arrival::Stale`]) arrives at `now`: returned to be answered at
    /// once when in contact, else held (in place of one held before, which is dropped).
    pub fn on_command(&mut self, command: M, contact: Contact, now: Instant) -> Option<M> {
        if contact.is_made() {
            return Some(command);
        }
        self.held = Some((command, now + self.wait));
        None
    }

    /// Whether a command is held (the runner then looks again every few milliseconds, since
    /// the writer's match has no event of its own).
    pub fn is_holding(&self) -> bool {
        self.held.is_some()
    }

    /// At `now`, after a joint state or a look again: the held command when in contact or out
    /// of time.
    pub fn release(&mut self, contact: Contact, now: Instant) -> Option<Released<M>> {
        let out_of_time = self.held.as_ref().is_some_and(|(_, until)| now >= *until);
        if !(out_of_time || contact.is_made()) {
            return None;
        }
        self.held.take().map(|(command, _)| Released {
            command,
            no_reader: out_of_time && !contact.writer_matched,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NONE: Contact = Contact {
        heard_the_arm: false,
        writer_matched: false,
    };
    const HEARD: Contact = Contact {
        heard_the_arm: true,
        writer_matched: false,
    };
    const MATCHED: Contact = Contact {
        heard_the_arm: false,
        writer_matched: true,
    };
    const BOTH: Contact = Contact {
        heard_the_arm: true,
        writer_matched: true,
    };

    #[test]
    fn a_command_in_contact_is_answered_at_once() {
        let mut hold = CommandHold::default();
        assert_eq!(hold.on_command(1, BOTH, Instant::now()), Some(1));
        assert!(!hold.is_holding());
    }

    #[test]
    fn a_command_is_held_until_both_contacts_are_made() {
        let start = Instant::now();
        let mut hold = CommandHold::default();
        assert_eq!(hold.on_command(1, HEARD, start), None);
        assert!(hold.is_holding());
        let soon = start + Duration::from_millis(20);
        for contact in [NONE, HEARD, MATCHED] {
            assert_eq!(hold.release(contact, soon), None, "{contact:?}");
        }
        assert_eq!(
            hold.release(BOTH, soon),
            Some(Released {
                command: 1,
                no_reader: false
            })
        );
        assert!(!hold.is_holding());
        assert_eq!(hold.release(BOTH, soon), None);
    }

    #[test]
    fn a_held_command_is_let_go_after_its_wait() {
        let start = Instant::now();
        let mut hold = CommandHold::default();
        assert_eq!(hold.on_command(1, MATCHED, start), None);
        let almost = start + FIRST_CONTACT_WAIT - Duration::from_millis(1);
        assert_eq!(hold.release(MATCHED, almost), None);
        // No joint state but a reader: answered (and rejected for the missing joint state).
        assert_eq!(
            hold.release(MATCHED, start + FIRST_CONTACT_WAIT),
            Some(Released {
                command: 1,
                no_reader: false
            })
        );
        // No reader: answered too, with a warning that the trajectory may reach no arm.
        assert_eq!(hold.on_command(2, HEARD, start), None);
        assert_eq!(
            hold.release(HEARD, start + FIRST_CONTACT_WAIT),
            Some(Released {
                command: 2,
                no_reader: true
            })
        );
    }

    #[test]
    fn a_later_command_takes_the_place_of_the_held_one_and_its_wait_starts_again() {
        let start = Instant::now();
        let mut hold = CommandHold::new(Duration::from_secs(1));
        assert_eq!(hold.on_command(1, NONE, start), None);
        let later = start + Duration::from_millis(500);
        assert_eq!(hold.on_command(2, NONE, later), None);
        assert_eq!(hold.release(NONE, start + Duration::from_secs(1)), None);
        assert_eq!(
            hold.release(NONE, later + Duration::from_secs(1)),
            Some(Released {
                command: 2,
                no_reader: true
            })
        );
    }
}
