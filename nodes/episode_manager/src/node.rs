//! The episode loop's [`Task`] and [`Policy`] when world and learner are other nodes: the
//! sequencing of `docs/nodes.md` over a small [`Link`] (send a message, receive the next one
//! within a timeout, call the reset service). The DDS adapter implements [`Link`]; tests use an
//! in-memory one. No DDS here.
//!
//! Robustness rules: every wait ends at a deadline; messages are matched by their
//! `(episode, step)` labels and stamps, so a repeated, late or foreign message is never taken
//! for the one awaited; a failed step invalidates only its episode.

use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::rc::Rc;
use std::time::{Duration, Instant};

use episode_loop::{
    Decision, EpisodeError, EpisodeSample, HealthReport, InvalidEpisode, Policy, ProblemShape,
    Task, TaskError, Transition,
};
use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::msg::{
    DecisionRequest, EpisodeResult, ExecutorStatus, PrimitiveParameters, StrikeResult,
};
use hockey_msgs::srv::{ResetPuckRequest, ResetPuckResponse};
use hockey_msgs::std_msgs::Header;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use robot_model::PlayArea;
use robot_model::reward::{RewardZones, strike_reward};
use serde::Deserialize;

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

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "episode_manager";
/// `params/episode_manager.yaml`, compiled in: the node's defaults, below every
/// `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/episode_manager.yaml");

/// The node's parameters (`params/episode_manager.yaml`; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Valid episodes to run; the node exits when they are done.
    pub episodes: u64,
    /// Seed of the run: episode e's world comes from `episode_rng(seed, e)`.
    pub seed: u64,
    /// Decision steps per episode (strikes).
    pub steps: usize,
    /// Dimension of the state (the target puck's x, y).
    pub state_dim: usize,
    /// Dimension of one primitive's parameters.
    pub omega_dim: usize,
    /// The reward zones.
    pub reward: RewardZones,
    /// Who judges the strikes.
    pub referee: RefereeConfig,
    /// Wall-clock waits.
    pub timeouts: Timeouts,
    /// How long to wait at start for the reset service and the learner (s).
    pub startup_timeout_s: f64,
    /// Where the target puck starts: `random` (the world draws it from the reset's seed) or
    /// `fixed` (always at `fixed_target_start_xy_m`: the paper's real-robot setting).
    #[serde(default)]
    pub target_start: TargetStartMode,
    /// The start of every episode with `target_start: fixed` (m, world frame).
    #[serde(default = "default_fixed_start")]
    pub fixed_target_start_xy_m: [f64; 2],
    /// Where the run's progress is kept (JSON, replaced atomically after every episode); a
    /// restarted manager continues from it, the episode it interrupted counted invalid.
    /// Empty: not kept.
    #[serde(default)]
    pub progress_file: String,
    /// Where every valid episode result is appended (JSON lines) before the progress moves on,
    /// so that a launcher that was down meanwhile can still have them. Empty: not kept.
    #[serde(default)]
    pub results_file: String,
}

/// Where each episode's target puck starts (the `target_start` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetStartMode {
    /// Drawn by the world from the reset's seed.
    #[default]
    Random,
    /// Always `fixed_target_start_xy_m`.
    Fixed,
}

fn default_fixed_start() -> [f64; 2] {
    [1.2, 0.0]
}

impl Config {
    /// Checks what the types do not: positive timeouts, valid zones, at least one episode.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.timeouts.validate()?;
        self.reward.validate().map_err(ConfigError::Reward)?;
        if self.episodes == 0 {
            return Err(ConfigError::NoEpisodes);
        }
        Ok(())
    }
}

/// A parameter value the episode manager cannot run with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A timeout that is not a finite positive number.
    #[error("{key} = {value}: expected a finite number > 0")]
    Timeout {
        /// The parameter.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// Reward zones that are no zones.
    #[error("parameter reward.edges_m: {0}")]
    Reward(robot_model::ModelError),
    /// Nothing to run.
    #[error("parameter 'episodes' must be at least 1")]
    NoEpisodes,
}

/// How long the manager waits for each answer (wall-clock seconds). A stalled `/clock`, a dead
/// node or a camera that stopped sending all end in one of these.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeouts {
    /// For the reset service's answer (on the real robot: the operator placing the puck).
    pub reset_s: f64,
    /// For the learner's primitive parameters.
    pub decision_s: f64,
    /// For the strike result after the primitive was sent (trajectory plus the pucks' slide).
    pub strike_s: f64,
    /// For a state observation stamped after the reset or the strike.
    pub state_s: f64,
}

impl Default for Timeouts {
    fn default() -> Self {
        Self {
            reset_s: 10.0,
            decision_s: 10.0,
            strike_s: 30.0,
            state_s: 5.0,
        }
    }
}

impl Timeouts {
    /// Checks that every timeout is finite and positive; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let keys = [
            ("timeouts.reset_s", self.reset_s),
            ("timeouts.decision_s", self.decision_s),
            ("timeouts.strike_s", self.strike_s),
            ("timeouts.state_s", self.state_s),
        ];
        match keys.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some(&(key, value)) => Err(ConfigError::Timeout { key, value }),
            None => Ok(()),
        }
    }
}

/// Who judges a strike: how it ended, the smallest puck gap, whether the target is in play.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefereeConfig {
    /// `simulator`: the simulator's `~/strike_result` (exact, every physics step). `tracker`:
    /// judged here from the tracked puck positions (a real arm and camera, no simulator).
    pub source: RefereeSource,
    /// Puck radius (m): the gap is centre distance minus two radii.
    pub puck_radius_m: f64,
    /// A puck is at rest once it moved less than this (m) ...
    pub rest_tolerance_m: f64,
    /// ... over this long (s, of observation stamps).
    pub rest_time_s: f64,
    /// The play area (m, world frame): a target puck outside it is out of play.
    pub area_min_xy_m: [f64; 2],
    /// Upper corner of the play area (m).
    pub area_max_xy_m: [f64; 2],
}

/// See [`RefereeConfig::source`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RefereeSource {
    /// The simulator's strike results.
    Simulator,
    /// The tracked pucks.
    Tracker,
}

impl RefereeConfig {
    /// The play area its two corners span.
    pub fn play_area(&self) -> PlayArea {
        PlayArea::from_corners(self.area_min_xy_m, self.area_max_xy_m)
    }
}

impl Default for RefereeConfig {
    fn default() -> Self {
        Self {
            source: RefereeSource::Simulator,
            puck_radius_m: 0.038,
            rest_tolerance_m: 0.003,
            rest_time_s: 0.5,
            area_min_xy_m: [-0.5, -1.6],
            area_max_xy_m: [3.5, 1.6],
        }
    }
}

/// Judges one strike from puck observations: the tracker referee.
#[derive(Debug, Clone)]
struct TrackedStrike {
    since: Time,
    min_gap_m: f64,
    /// The newest observation of each puck.
    target: Option<PointStamped>,
    control: Option<PointStamped>,
    /// Where each puck was when it last moved more than the tolerance, and when.
    target_still_since: Option<(Time, [f64; 2])>,
    control_still_since: Option<(Time, [f64; 2])>,
}

impl TrackedStrike {
    fn new(since: Time) -> Self {
        Self {
            since,
            min_gap_m: f64::INFINITY,
            target: None,
            control: None,
            target_still_since: None,
            control_still_since: None,
        }
    }

    /// Takes one observation (older than the strike's start, or not finite: ignored).
    fn observe(&mut self, config: &RefereeConfig, target: bool, seen: PointStamped) {
        if seen.header.stamp < self.since || seen.validate().is_err() {
            return;
        }
        let xy = point_xy(&seen.point);
        let still = if target {
            &mut self.target_still_since
        } else {
            &mut self.control_still_since
        };
        match still {
            Some((_, anchor))
                if (xy[0] - anchor[0]).hypot(xy[1] - anchor[1]) <= config.rest_tolerance_m => {}
            _ => *still = Some((seen.header.stamp, xy)),
        }
        if target {
            self.target = Some(seen);
        } else {
            self.control = Some(seen);
        }
        if let (Some(t), Some(c)) = (&self.target, &self.control) {
            let distance = (t.point.x - c.point.x).hypot(t.point.y - c.point.y);
            self.min_gap_m = self
                .min_gap_m
                .min((distance - 2.0 * config.puck_radius_m).max(0.0));
        }
    }

    /// The result once both pucks rested for `rest_time_s`, after `min_duration_s`.
    fn settled(&self, config: &RefereeConfig, min_duration_s: f64) -> Option<StrikeResult> {
        let (target, control) = (self.target.as_ref()?, self.control.as_ref()?);
        let newest = target.header.stamp.max(control.header.stamp);
        let elapsed = |from: Time| (newest.as_nanos() - from.as_nanos()) as f64 * 1e-9;
        let rested = |still: &Option<(Time, [f64; 2])>| {
            still.is_some_and(|(since, _)| elapsed(since) >= config.rest_time_s)
        };
        if elapsed(self.since) < min_duration_s
            || !rested(&self.target_still_since)
            || !rested(&self.control_still_since)
        {
            return None;
        }
        let in_play = config.play_area().contains(point_xy(&target.point));
        Some(StrikeResult {
            header: Header {
                stamp: newest,
                frame_id: target.header.frame_id.clone(),
            },
            min_distance: if self.min_gap_m.is_finite() {
                self.min_gap_m
            } else {
                0.0
            },
            target_final: target.point,
            control_final: control.point,
            target_in_play: in_play,
            valid: true,
            ..StrikeResult::default()
        })
    }
}

fn seconds(s: f64) -> Duration {
    Duration::from_secs_f64(s)
}

fn point_xy(p: &Point) -> [f64; 2] {
    [p.x, p.y]
}

/// The shared state of [`RemoteWorld`] and [`RemoteLearner`]: the link, the labels of the
/// episode in flight, and what has arrived but was not yet asked for.
struct Session<L> {
    link: L,
    timeouts: Timeouts,
    shape: ProblemShape,
    zones: RewardZones,
    referee: RefereeConfig,
    /// With the tracker referee: the strike being judged, and the stamp of the last state.
    tracked: Option<TrackedStrike>,
    last_state_stamp: Time,
    /// The stamp of the last observation or strike result used: what the manager publishes
    /// is never stamped before it (see [`Session::header`]).
    last_event_stamp: Time,
    /// Duration of the last primitive the learner sent (s).
    last_primitive_duration_s: f64,
    /// Episode in flight (from [`Task::begin_episode`]).
    episode: u64,
    /// The step whose primitive was last asked for, in the episode in flight.
    step_in_flight: Option<u32>,
    /// Something happened that no correct run produces (a strike nobody asked for): the
    /// episode in flight cannot be trusted.
    anomaly: Option<(u32, Option<u32>)>,
    /// Seed of its reset draw.
    reset_seed: u64,
    /// Valid episode results published so far.
    episodes_recorded: u64,
    /// Target puck observations not yet consumed, oldest first.
    targets: VecDeque<PointStamped>,
    primitives: BTreeMap<(u64, u32), PrimitiveParameters>,
    strikes: BTreeMap<(u64, u32), StrikeResult>,
    rejections: BTreeMap<(u64, u32), ExecutorStatus>,
    /// Of the episode in flight: start, last referee result, whether the target is in play.
    target_initial: Point,
    last_strike: Option<StrikeResult>,
    target_in_play: bool,
    /// The last episode result published.
    last_published: Option<EpisodeResult>,
    /// Where every episode's target puck starts, if not drawn by the world.
    fixed_target_start: Option<[f64; 2]>,
}

/// Observations kept while waiting: at 30 Hz this is minutes of camera frames.
const MAX_QUEUED_TARGETS: usize = 4096;

impl<L: Link> Session<L> {
    /// Files one received message; messages of finished episodes are dropped.
    fn file(&mut self, message: Inbound) {
        let current = |episode: u64| episode >= self.episode;
        match message {
            Inbound::Primitive(p) if current(p.episode) => {
                self.primitives.insert((p.episode, p.step), p);
            }
            Inbound::Strike(s) if current(s.episode) => {
                let asked = s.episode == self.episode
                    && self.step_in_flight.is_some_and(|step| s.step <= step);
                if s.episode == self.episode && !asked && self.anomaly.is_none() {
                    // E.g. a restarted executor replaying an old command: the world moved
                    // without a decision, so no reward of this episode can be trusted.
                    self.anomaly = Some((s.step, self.step_in_flight));
                }
                self.strikes.insert((s.episode, s.step), s);
            }
            Inbound::Executor(e)
                if current(e.episode) && e.status == ExecutorStatus::STATUS_REJECTED =>
            {
                self.rejections.insert((e.episode, e.step), e);
            }
            Inbound::Target(t) => {
                if let Some(strike) = self.tracked.as_mut() {
                    strike.observe(&self.referee, true, t.clone());
                }
                if self.targets.len() == MAX_QUEUED_TARGETS {
                    self.targets.pop_front();
                }
                self.targets.push_back(t);
            }
            Inbound::Control(c) => {
                if let Some(strike) = self.tracked.as_mut() {
                    strike.observe(&self.referee, false, c);
                }
            }
            _ => {}
        }
    }

    /// The strike of this episode that ran unasked, as the error it makes.
    fn anomaly(&self) -> Option<RemoteError> {
        self.anomaly
            .map(|(step, asked_up_to)| RemoteError::UnaskedStrike { step, asked_up_to })
    }

    /// Receives until `found` returns a value or `timeout` passes.
    fn wait_for<T>(
        &mut self,
        timeout: Duration,
        mut found: impl FnMut(&mut Self) -> Option<T>,
    ) -> Option<T> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(value) = found(self) {
                return Some(value);
            }
            let left = deadline.checked_duration_since(Instant::now())?;
            if let Some(message) = self.link.receive(left) {
                self.file(message);
            }
        }
    }

    /// The first valid target observation stamped at or after `since`; older ones are dropped.
    fn target_since(&mut self, since: Time, after: &'static str) -> Result<[f64; 2], RemoteError> {
        let timeout = seconds(self.timeouts.state_s);
        self.wait_for(timeout, |session| {
            while let Some(t) = session.targets.pop_front() {
                if t.header.stamp >= since && t.validate().is_ok() {
                    session.last_state_stamp = t.header.stamp;
                    session.last_event_stamp = t.header.stamp;
                    return Some(point_xy(&t.point));
                }
            }
            None
        })
        .ok_or(RemoteError::NoObservation {
            since_s: since.as_secs_f64(),
            after,
            timeout_s: self.timeouts.state_s,
        })
    }

    /// Now, and never before the last observation used: `/clock` and the pucks are two
    /// topics DDS does not order, so the clock read may still be at the strike's start when
    /// its result and the puck at rest have come (a bag replayed by stamps, or the game
    /// markers, would then show the result before the strike).
    fn header(&self) -> Header {
        Header {
            stamp: self.link.now().max(self.last_event_stamp),
            frame_id: "world".into(),
        }
    }

    fn forget_episode(&mut self) {
        let episode = self.episode;
        self.primitives.retain(|(e, _), _| *e >= episode);
        self.strikes.retain(|(e, _), _| *e >= episode);
        self.rejections.retain(|(e, _), _| *e >= episode);
    }
}

/// Both halves of the remote loop, sharing one session: pass [`RemoteWorld`] as the task and
/// [`RemoteLearner`] as the policy to [`crate::train`].
pub fn remote_pair<L: Link>(
    link: L,
    shape: ProblemShape,
    zones: RewardZones,
    referee: RefereeConfig,
    timeouts: Timeouts,
) -> (RemoteWorld<L>, RemoteLearner<L>) {
    let session = Rc::new(RefCell::new(Session {
        link,
        timeouts,
        shape,
        zones,
        referee,
        tracked: None,
        last_state_stamp: Time::default(),
        last_event_stamp: Time::default(),
        last_primitive_duration_s: 0.0,
        episode: 0,
        step_in_flight: None,
        anomaly: None,
        reset_seed: 0,
        episodes_recorded: 0,
        targets: VecDeque::new(),
        primitives: BTreeMap::new(),
        strikes: BTreeMap::new(),
        rejections: BTreeMap::new(),
        target_initial: Point::default(),
        last_strike: None,
        target_in_play: true,
        last_published: None,
        fixed_target_start: None,
    }));
    (
        RemoteWorld {
            session: Rc::clone(&session),
        },
        RemoteLearner { session },
    )
}

/// The world as other nodes provide it: the simulator's (or operator's) reset, the executor and
/// arm, the referee's strike results and the state observations.
pub struct RemoteWorld<L> {
    session: Rc<RefCell<Session<L>>>,
}

/// The learner node, asked over the link.
pub struct RemoteLearner<L> {
    session: Rc<RefCell<Session<L>>>,
}

impl<L: Link> RemoteWorld<L> {
    /// Every following episode starts with the target puck at `xy_m` instead of a position the
    /// world draws (the paper's real-robot setting, `--target-start fixed`).
    pub fn fix_target_start(&self, xy_m: [f64; 2]) {
        self.session.borrow_mut().fixed_target_start = Some(xy_m);
    }

    /// Publishes the result of an episode that failed, so that everyone (the recorder, the
    /// launcher) sees it; the learner ignores it.
    pub fn publish_invalid(&self, invalid: &InvalidEpisode) -> Result<(), LinkError> {
        let mut s = self.session.borrow_mut();
        let state_dim = s.shape.state_dim;
        let message = EpisodeResult {
            header: s.header(),
            episode: invalid.episode,
            seed: s.reset_seed,
            target_initial: s.target_initial,
            target_final: s.target_initial,
            state_dim: state_dim as u32,
            states: vec![0.0; state_dim],
            omega_dim: s.shape.omega_dim as u32,
            valid: false,
            failure_reason: invalid.reason.clone(),
            ..EpisodeResult::default()
        };
        s.link.send(Outbound::Episode(message))
    }

    /// The last valid episode result published (what a journal of the run keeps).
    pub fn last_published(&self) -> Option<EpisodeResult> {
        self.session.borrow().last_published.clone()
    }

    /// Runs `f` on the link (e.g. to read its statistics).
    pub fn with_link<T>(&self, f: impl FnOnce(&L) -> T) -> T {
        f(&self.session.borrow().link)
    }
}

impl<L: Link> Task for RemoteWorld<L> {
    fn shape(&self) -> ProblemShape {
        self.session.borrow().shape
    }

    fn begin_episode(&mut self, episode: u64) {
        let mut s = self.session.borrow_mut();
        s.episode = episode;
        s.step_in_flight = None;
        s.anomaly = None;
        s.forget_episode();
        s.last_strike = None;
        s.target_in_play = true;
    }

    /// Draws the reset seed from the episode's generator (as the in-process hockey task does),
    /// asks for the reset and waits for the first observation after it.
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        let mut s = self.session.borrow_mut();
        s.reset_seed = rng.random();
        let [x, y] = s.fixed_target_start.unwrap_or_default();
        let request = ResetPuckRequest {
            sample: s.fixed_target_start.is_none(),
            x,
            y,
            seed: s.reset_seed,
            episode: s.episode,
        };
        let timeout = seconds(s.timeouts.reset_s);
        let response = s
            .link
            .reset_puck(request, timeout)
            .map_err(RemoteError::from)?;
        if !response.success {
            return Err(RemoteError::ResetRefused {
                message: response.message,
            }
            .into());
        }
        s.target_initial = response.position;
        Ok(s.target_since(response.stamp, "after the reset")?.to_vec())
    }

    /// Waits for the referee's result of strike `k` (the learner sent the primitive to the
    /// executor itself), then for the state after it.
    fn step(&mut self, k: usize, _omega: &[f64]) -> Result<Transition, TaskError> {
        let mut s = self.session.borrow_mut();
        let key = (s.episode, k as u32);
        let timeout = seconds(s.timeouts.strike_s);
        if s.referee.source == RefereeSource::Tracker {
            let since = s.last_state_stamp;
            s.tracked = Some(TrackedStrike::new(since));
            // What arrived since the state was taken belongs to this strike.
            let queued: Vec<PointStamped> = s.targets.drain(..).collect();
            for t in queued {
                s.file(Inbound::Target(t));
            }
        }
        let min_duration_s = s.last_primitive_duration_s;
        let answer = s.wait_for(timeout, |s| {
            if let Some(rejection) = s.rejections.remove(&key) {
                return Some(Err(RemoteError::Rejected {
                    reason: rejection.reason,
                }));
            }
            match &s.tracked {
                Some(strike) => strike.settled(&s.referee, min_duration_s).map(|mut r| {
                    (r.episode, r.step) = key;
                    Ok(r)
                }),
                None => s.strikes.remove(&key).map(Ok),
            }
        });
        s.tracked = None;
        if let Some(anomaly) = s.anomaly() {
            return Err(anomaly.into());
        }
        let result = match answer {
            Some(result) => result?,
            None => {
                return Err(RemoteError::NoStrikeResult {
                    episode: key.0,
                    step: k,
                    timeout_s: s.timeouts.strike_s,
                }
                .into());
            }
        };
        result.validate().map_err(|error| RemoteError::Malformed {
            what: "strike result",
            error,
        })?;
        if !result.valid {
            return Err(RemoteError::StrikeFailed {
                reason: result.failure_reason,
            }
            .into());
        }
        let reward = strike_reward(result.min_distance);
        s.last_event_stamp = result.header.stamp;
        s.target_in_play = result.target_in_play;
        let next_state = if result.target_in_play {
            s.target_since(result.header.stamp, "after the strike")?
        } else {
            // Out of play: nothing left to observe; its zone reward is 0 whatever is seen.
            point_xy(&result.target_final)
        };
        let ours = StrikeResult {
            header: s.header(),
            reward,
            ..result.clone()
        };
        s.last_strike = Some(result);
        s.link
            .send(Outbound::Strike(ours))
            .map_err(RemoteError::from)?;
        Ok(Transition {
            reward,
            next_state: next_state.to_vec(),
        })
    }

    /// The zone of where the referee saw the target puck end (not of the observed state).
    fn final_reward(&self, _final_state: &[f64]) -> f64 {
        let s = self.session.borrow();
        match (&s.last_strike, s.target_in_play) {
            (Some(last), true) => f64::from(s.zones.zone_reward(point_xy(&last.target_final))),
            _ => 0.0,
        }
    }
}

impl<L: Link> RemoteLearner<L> {
    /// Continues a run whose first `valid` episodes the learner has already been sent.
    pub fn resume_after(&mut self, valid: u64) {
        self.session.borrow_mut().episodes_recorded = valid;
    }
}

impl<L: Link> Policy for RemoteLearner<L> {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        let mut s = self.session.borrow_mut();
        let policy_error = |error: RemoteError| EpisodeError::Policy {
            step: k,
            error: error.into(),
        };
        // File what has arrived while the previous step is still the one in flight, so that a
        // strike nobody asked for is seen as such.
        while let Some(message) = s.link.receive(Duration::ZERO) {
            s.file(message);
        }
        if let Some(anomaly) = s.anomaly() {
            return Err(EpisodeError::Task {
                step: k,
                error: anomaly.into(),
            });
        }
        s.step_in_flight = Some(k as u32);
        let request = DecisionRequest {
            header: s.header(),
            episode: s.episode,
            step: k as u32,
            state: state.to_vec(),
            episodes_recorded: s.episodes_recorded,
        };
        let key = (request.episode, request.step);
        s.link
            .send(Outbound::Decision(request))
            .map_err(|e| policy_error(e.into()))?;
        let timeout = seconds(s.timeouts.decision_s);
        let omega_dim = s.shape.omega_dim;
        let primitive = s
            .wait_for(timeout, |s| s.primitives.remove(&key))
            .ok_or_else(|| {
                policy_error(RemoteError::NoPrimitive {
                    episode: key.0,
                    step: k,
                    timeout_s: s.timeouts.decision_s,
                })
            })?;
        primitive.validate().map_err(|error| {
            policy_error(RemoteError::Malformed {
                what: "primitive parameters",
                error,
            })
        })?;
        s.last_primitive_duration_s = primitive.duration;
        if primitive.omega.len() != omega_dim {
            return Err(policy_error(RemoteError::PrimitiveLength {
                got: primitive.omega.len(),
                expected: omega_dim,
            }));
        }
        Ok(Decision {
            option: primitive.option as usize,
            omega: primitive.omega,
        })
    }

    /// Publishes the episode result; the learner node reports its updates on its own topic.
    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        let mut s = self.session.borrow_mut();
        let step = episode.options.len();
        let final_xy = s
            .last_strike
            .as_ref()
            .map_or(point_xy(&s.target_initial), |r| point_xy(&r.target_final));
        let message = EpisodeResult {
            header: s.header(),
            episode: s.episode,
            seed: s.reset_seed,
            strike_rewards: episode.step_rewards.clone(),
            zone_reward: episode.final_reward,
            reward: episode.total_reward(),
            target_initial: s.target_initial,
            target_final: Point {
                x: final_xy[0],
                y: final_xy[1],
                z: s.target_initial.z,
            },
            state_dim: s.shape.state_dim as u32,
            states: episode.states.concat(),
            omega_dim: s.shape.omega_dim as u32,
            omegas: episode.omegas.concat(),
            options: episode.options.iter().map(|&o| o as u32).collect(),
            valid: true,
            failure_reason: String::new(),
        };
        s.last_published = Some(message.clone());
        s.link
            .send(Outbound::Episode(message))
            .map_err(|e| EpisodeError::Policy {
                step,
                error: e.into(),
            })?;
        s.episodes_recorded += 1;
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use learner::{Hireps, HirepsConfig, InitialPolicy};

    use super::*;
    use episode_loop::{Outcome, train};

    const SHAPE: ProblemShape = ProblemShape {
        steps: 3,
        state_dim: 2,
        omega_dim: 2,
    };

    fn zones() -> RewardZones {
        RewardZones {
            base_xy_m: [0.0, 0.0],
            edges_m: vec![1.4, 1.8, 2.2, 2.6],
        }
    }

    /// A toy world: omega moves the puck by (omega_0, omega_1) * 0.3; the gap is how far
    /// omega_1 is from 0.1. Out of play beyond 3 m.
    fn toy_strike(target: [f64; 2], omega: &[f64]) -> ([f64; 2], f64, bool) {
        let next = [target[0] + 0.3 * omega[0], target[1] + 0.3 * omega[1]];
        let in_play = next[0].hypot(next[1]) < 3.0;
        (next, (omega[1] - 0.1).abs(), in_play)
    }

    fn start_from_seed(seed: u64) -> [f64; 2] {
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        [1.2 + 0.1 * rng.random::<f64>(), 0.1 * rng.random::<f64>()]
    }

    /// The same toy world in process.
    struct ToyTask {
        target: [f64; 2],
        in_play: bool,
    }

    impl Task for ToyTask {
        fn shape(&self) -> ProblemShape {
            SHAPE
        }

        fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
            self.target = start_from_seed(rng.random());
            self.in_play = true;
            Ok(self.target.to_vec())
        }

        fn step(&mut self, _k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
            let (next, gap, in_play) = toy_strike(self.target, omega);
            self.target = next;
            self.in_play = in_play;
            Ok(Transition {
                reward: strike_reward(gap),
                next_state: next.to_vec(),
            })
        }

        fn final_reward(&self, _final_state: &[f64]) -> f64 {
            if self.in_play {
                f64::from(zones().zone_reward(self.target))
            } else {
                0.0
            }
        }
    }

    fn learner() -> Hireps {
        let config = HirepsConfig {
            options: 2,
            episodes_per_iteration: 10,
            ..HirepsConfig::default()
        };
        let initial = InitialPolicy {
            mean: vec![0.5, 0.0],
            std: vec![0.3, 0.3],
            option_spread: 0.3,
            covariance: None,
        };
        Hireps::new(config, SHAPE, &initial, 7).unwrap()
    }

    /// The other nodes, in memory: a learner answering decision requests (only once it has
    /// the results the request counts), an executor + simulator running the toy world, and a
    /// stream of stale and foreign messages mixed in. `drop_primitive_of` loses one answer.
    struct FakeNodes {
        learner: Hireps,
        recorded: u64,
        target: [f64; 2],
        episode: u64,
        strikes: u32,
        time_ns: i64,
        inbox: VecDeque<Inbound>,
        pending: Vec<DecisionRequest>,
        published: Vec<Outbound>,
        drop_primitive_of: Option<(u64, u32)>,
        /// Runs this step's trajectory twice (a restarted executor replaying it).
        replay_strike_of: Option<(u64, u32)>,
        /// How far `/clock` lags the pucks' stamps, ns.
        clock_lag_ns: i64,
        /// The stamp of each strike's end, in order.
        strike_ends: Vec<Time>,
    }

    impl FakeNodes {
        fn new() -> Self {
            Self {
                learner: learner(),
                recorded: 0,
                target: [0.0; 2],
                episode: 0,
                strikes: 0,
                time_ns: 0,
                inbox: VecDeque::new(),
                pending: Vec::new(),
                published: Vec::new(),
                drop_primitive_of: None,
                replay_strike_of: None,
                clock_lag_ns: 0,
                strike_ends: Vec::new(),
            }
        }

        fn stamp(&mut self, advance_ns: i64) -> Time {
            self.time_ns += advance_ns;
            Time::from_nanos(self.time_ns).unwrap()
        }

        fn target_msg(&self, stamp: Time, xy: [f64; 2]) -> Inbound {
            Inbound::Target(PointStamped {
                header: Header {
                    stamp,
                    frame_id: "world".into(),
                },
                point: Point {
                    x: xy[0],
                    y: xy[1],
                    z: 0.0125,
                },
            })
        }

        fn answer_pending(&mut self) {
            let ready: Vec<DecisionRequest> = self
                .pending
                .extract_if(.., |r| r.episodes_recorded <= self.recorded)
                .collect();
            for request in ready {
                let decision = self.learner.decide(request.step as usize, &request.state);
                let decision = decision.unwrap();
                if self.drop_primitive_of == Some((request.episode, request.step)) {
                    continue;
                }
                // A stale answer of an older episode first: must be ignored.
                if let Some(older) = request.episode.checked_sub(1) {
                    self.inbox
                        .push_back(Inbound::Primitive(PrimitiveParameters {
                            episode: older,
                            step: request.step,
                            omega: vec![9.0, 9.0],
                            ..PrimitiveParameters::default()
                        }));
                }
                let primitive = PrimitiveParameters {
                    episode: request.episode,
                    step: request.step,
                    option: decision.option as u32,
                    omega: decision.omega.clone(),
                    joint_names: vec!["j".into()],
                    duration: 1.0,
                    ..PrimitiveParameters::default()
                };
                self.inbox.push_back(Inbound::Primitive(primitive));
                // The executor sends it on; the simulator strikes (twice if replayed).
                let replays =
                    1 + usize::from(self.replay_strike_of == Some((request.episode, request.step)));
                for _ in 0..replays {
                    self.strike(&decision.omega);
                }
            }
        }

        fn strike(&mut self, omega: &[f64]) {
            let (next, gap, in_play) = toy_strike(self.target, omega);
            let before = self.stamp(1_000_000);
            // An observation during the strike: older than its result, must be skipped.
            let moving = self.target_msg(before, [5.0, 5.0]);
            self.inbox.push_back(moving);
            self.target = next;
            let end = self.stamp(500_000_000);
            self.strike_ends.push(end);
            self.inbox.push_back(Inbound::Strike(StrikeResult {
                header: Header {
                    stamp: end,
                    frame_id: "world".into(),
                },
                episode: self.episode,
                step: self.strikes,
                min_distance: gap,
                reward: strike_reward(gap),
                target_final: Point {
                    x: next[0],
                    y: next[1],
                    z: 0.0125,
                },
                target_in_play: in_play,
                valid: true,
                ..StrikeResult::default()
            }));
            self.strikes += 1;
            let observed = self.target_msg(end, next);
            self.inbox.push_back(observed);
        }
    }

    impl Link for FakeNodes {
        fn send(&mut self, message: Outbound) -> Result<(), LinkError> {
            match &message {
                Outbound::Decision(request) => self.pending.push(request.clone()),
                Outbound::Episode(result) if result.valid => {
                    let k = result.options.len();
                    let sample = learner::msg::episode_sample(result);
                    assert_eq!(sample.omegas.len(), k);
                    self.learner.record(sample).unwrap();
                    self.recorded += 1;
                }
                _ => {}
            }
            self.published.push(message);
            self.answer_pending();
            Ok(())
        }

        fn receive(&mut self, _timeout: Duration) -> Option<Inbound> {
            self.inbox.pop_front()
        }

        fn reset_puck(
            &mut self,
            request: ResetPuckRequest,
            _timeout: Duration,
        ) -> Result<ResetPuckResponse, LinkError> {
            self.target = start_from_seed(request.seed);
            self.episode = request.episode;
            self.strikes = 0;
            let stamp = self.stamp(1_000_000_000);
            // The last observation of the previous episode arrives late: older than the reset.
            let late = self.target_msg(Time::from_nanos(self.time_ns - 1).unwrap(), [7.0, 7.0]);
            self.inbox.push_back(late);
            let observed = self.target_msg(stamp, self.target);
            self.inbox.push_back(observed);
            Ok(ResetPuckResponse {
                success: true,
                message: String::new(),
                position: Point {
                    x: self.target[0],
                    y: self.target[1],
                    z: 0.0125,
                },
                stamp,
            })
        }

        fn now(&self) -> Time {
            Time::from_nanos((self.time_ns - self.clock_lag_ns).max(0)).unwrap()
        }
    }

    fn remote_run(nodes: FakeNodes, episodes: u64) -> (Vec<(u64, f64)>, Vec<u64>, FakeNodes) {
        // The fake answers at once or never: a short wait is enough.
        let timeouts = Timeouts {
            decision_s: 0.2,
            ..Timeouts::default()
        };
        let (mut world, mut policy) =
            remote_pair(nodes, SHAPE, zones(), RefereeConfig::default(), timeouts);
        let mut invalid_published = Vec::new();
        let log = train(&mut world, &mut policy, 3, episodes, |world, outcome| {
            if let Outcome::Invalid(invalid) = outcome {
                world.publish_invalid(invalid).unwrap();
                invalid_published.push(invalid.episode);
            }
        })
        .unwrap();
        let rewards = log
            .records
            .iter()
            .map(|r| (r.episode, r.sample.total_reward()))
            .collect();
        drop(world);
        let nodes = Rc::try_unwrap(policy.session)
            .ok()
            .expect("the world was dropped")
            .into_inner()
            .link;
        (rewards, invalid_published, nodes)
    }

    /// The protocol gives the in-process episodes exactly, through stale answers, late
    /// observations and observations taken during a strike.
    #[test]
    fn remote_episodes_equal_in_process_episodes() {
        let (remote, invalid, nodes) = remote_run(FakeNodes::new(), 45);
        assert!(invalid.is_empty());
        let mut task = ToyTask {
            target: [0.0; 2],
            in_play: true,
        };
        let mut hireps = learner();
        let log = train(&mut task, &mut hireps, 3, 45, |_, _| {}).unwrap();
        let local: Vec<(u64, f64)> = log
            .records
            .iter()
            .map(|r| (r.episode, r.sample.total_reward()))
            .collect();
        assert_eq!(remote, local);
        assert!(hireps.iteration() >= 4, "updates happened");
        let strikes = nodes
            .published
            .iter()
            .filter(|m| matches!(m, Outbound::Strike(_)))
            .count();
        assert_eq!(strikes, 45 * 3);
    }

    /// A `/clock` that lags the pucks (two topics, unordered) never stamps a strike's account
    /// before its end, nor an episode's result before its last strike.
    #[test]
    fn a_lagging_clock_never_stamps_a_result_before_its_strike() {
        let mut nodes = FakeNodes::new();
        nodes.clock_lag_ns = 5_000_000_000;
        let (_, invalid, nodes) = remote_run(nodes, 4);
        assert!(invalid.is_empty());
        let mut last_strike = None;
        let mut strikes = nodes.strike_ends.iter();
        for message in &nodes.published {
            match message {
                Outbound::Strike(strike) => {
                    let end = strikes.next().expect("one account per strike");
                    assert!(strike.header.stamp >= *end, "{strike:?} before {end:?}");
                    last_strike = Some(strike.header.stamp);
                }
                Outbound::Episode(result) => {
                    let last = last_strike.expect("a strike before the result");
                    assert!(result.header.stamp >= last, "{result:?} before {last:?}");
                }
                Outbound::Decision(_) => {}
            }
        }
        assert!(strikes.next().is_none(), "every strike accounted for");
    }

    /// A lost answer costs that episode (published as invalid), not the run; the next episode
    /// uses the next world.
    #[test]
    fn a_lost_answer_invalidates_only_its_episode() {
        let mut nodes = FakeNodes::new();
        nodes.drop_primitive_of = Some((2, 1));
        let (rewards, invalid, nodes) = remote_run(nodes, 5);
        assert_eq!(invalid, [2]);
        let episodes: Vec<u64> = rewards.iter().map(|r| r.0).collect();
        assert_eq!(episodes, [0, 1, 3, 4, 5]);
        let failed = nodes.published.iter().find_map(|m| match m {
            Outbound::Episode(e) if !e.valid => Some(e.clone()),
            _ => None,
        });
        let failed = failed.expect("the invalid episode was published");
        assert_eq!(failed.episode, 2);
        assert!(
            failed.failure_reason.contains("no primitive parameters"),
            "{failed:?}"
        );
        assert!(failed.validate().is_ok(), "{:?}", failed.validate());
    }

    /// A strike nobody asked for (a replayed command) makes its episode invalid: no reward of
    /// a world that moved on its own is given to the learner.
    #[test]
    fn an_unrequested_strike_invalidates_its_episode() {
        let mut nodes = FakeNodes::new();
        nodes.replay_strike_of = Some((1, 0));
        let (rewards, invalid, _) = remote_run(nodes, 3);
        assert_eq!(invalid, [1]);
        assert_eq!(rewards.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 2, 3]);
    }

    /// The tracker referee: the gap of the closest approach seen, a strike over once both
    /// pucks rest, the target out of play beyond the area.
    #[test]
    fn the_tracker_referee_judges_from_tracked_pucks() {
        let config = RefereeConfig {
            source: RefereeSource::Tracker,
            ..RefereeConfig::default()
        };
        let at = |ms: i64, x: f64, y: f64| PointStamped {
            header: Header {
                stamp: Time::from_nanos(ms * 1_000_000).unwrap(),
                frame_id: "base_link".into(),
            },
            point: Point { x, y, z: 0.0 },
        };
        let mut strike = TrackedStrike::new(Time::from_nanos(1_000_000_000).unwrap());
        // Older than the strike, and not finite: ignored.
        strike.observe(&config, true, at(900, 9.0, 9.0));
        strike.observe(&config, false, at(1_100, f64::NAN, 0.0));
        // The control puck flies at the target (at 1.5, 0) and stops 0.1 m short of it.
        for i in 0..=40 {
            let ms = 1_000 + 33 * i;
            strike.observe(&config, true, at(ms, 1.5, 0.0));
            let x = (0.6 + 0.05 * f64::from(i as u32)).min(1.5 - 0.1 - 2.0 * 0.038);
            strike.observe(&config, false, at(ms, x, 0.0));
        }
        assert!(
            (strike.min_gap_m - 0.1).abs() < 1e-9,
            "{}",
            strike.min_gap_m
        );
        // Not over before the primitive's duration, nor before both rested long enough.
        assert!(strike.settled(&config, 5.0).is_none());
        let result = strike.settled(&config, 0.5).expect("both at rest");
        assert!(result.valid && result.target_in_play);
        assert!((result.min_distance - 0.1).abs() < 1e-9);
        assert_eq!(result.target_final.x, 1.5);
        // A target beyond the area is out of play.
        let mut far = TrackedStrike::new(Time::default());
        for i in 0..30 {
            far.observe(&config, true, at(33 * i, 3.9, 0.0));
            far.observe(&config, false, at(33 * i, 0.6, 0.0));
        }
        assert!(!far.settled(&config, 0.0).unwrap().target_in_play);
    }

    #[test]
    fn timeouts_must_be_positive() {
        assert!(Timeouts::default().validate().is_ok());
        let bad = Timeouts {
            strike_s: 0.0,
            ..Timeouts::default()
        };
        let message = bad.validate().unwrap_err().to_string();
        assert!(message.contains("timeouts.strike_s"), "{message}");
    }

    /// The manager's parameters as the node reads them: the shipped file, then `-p` rules.
    fn manager_config(rules: &[&str]) -> Config {
        let defaults = ros_config::ParamFile::parse("params/episode_manager.yaml", DEFAULT_PARAMS)
            .expect("the shipped file parses");
        let argv = ["episode_manager", "--ros-args"]
            .into_iter()
            .chain(rules.iter().copied());
        let (args, _) = ros_config::RosArgs::parse(argv).expect("the rules parse");
        ros_config::NodeParams::resolve("/episode_manager", &[defaults], args.params())
            .deserialize()
            .expect("the parameters fit Config")
    }

    #[test]
    fn the_shipped_parameters_make_a_valid_configuration() {
        let config = manager_config(&[]);
        config.validate().expect("the shipped values are valid");
        assert_eq!(config.steps, 3);
        assert_eq!(config.reward, zones());
        assert_eq!(config.target_start, TargetStartMode::Random);
        assert_eq!(config.referee.source, RefereeSource::Simulator);
    }

    #[test]
    fn an_unusable_configuration_is_named() {
        for (rules, named) in [
            (&["-p", "episodes:=0"][..], "'episodes'"),
            (&["-p", "timeouts.decision_s:=-1.0"], "timeouts.decision_s"),
            (&["-p", "reward.edges_m:=[2.0, 1.0]"], "reward.edges_m"),
        ] {
            let message = manager_config(rules).validate().unwrap_err().to_string();
            assert!(message.contains(named), "{rules:?}: {message}");
        }
        let fixed = manager_config(&["-p", "target_start:=fixed"]);
        assert_eq!(fixed.target_start, TargetStartMode::Fixed);
        assert_eq!(fixed.fixed_target_start_xy_m, [1.2, 0.0]);
    }
}
