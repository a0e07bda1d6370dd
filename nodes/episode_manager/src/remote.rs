//! The episode loop's [`Task`] and [`Policy`] when world and learner are other nodes: the
//! sequencing of `docs/nodes.md` over a [`Link`]. No DDS here.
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
use hockey_msgs::srv::ResetPuckRequest;
use hockey_msgs::std_msgs::Header;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use robot_model::reward::{RewardZones, strike_reward};

use crate::link::{Inbound, Link, LinkError, Outbound, RemoteError};
use crate::node::Timeouts;
use crate::referee::{RefereeConfig, RefereeSource, TrackedStrike, point_xy};

fn seconds(s: f64) -> Duration {
    Duration::from_secs_f64(s)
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
    use hockey_msgs::srv::ResetPuckResponse;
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
}
