//! The game markers' logic without DDS: its parameters ([`Config`]), the world's geometry
//! ([`Geometry`], from the simulator's parameters) and [`GameMarkers`], which takes the pucks,
//! decisions and results of the node set and says what to publish ([`Output`]).
//!
//! The `MarkerArray`, every marker in `frame_id` (the pucks in their messages' frame), lifetime
//! zero (each stays until replaced), each array complete, so that any one message (a late
//! joiner, a bag opened in the middle) shows the whole game. Each array is the game at its
//! stamp: every puck at its latest sample stamped at or before it, the path up to it. The
//! simulator publishes a strike's samples in a burst after simulating it, and DDS does not
//! order two topics, so the arrays of puck samples follow the path source's slower puck: one
//! array per `publish_period_s` of the time both its pucks have reached (a bag replayed by
//! header stamps then shows the strike as it happened). A decision or a result gives an array
//! at its own stamp once the path source's pucks have reached it (a result can arrive before the
//! last samples of its strike; the array then waits for them, so it shows where the pucks came
//! to rest).
//!
//! | namespace | id | type | what |
//! |---|---|---|---|
//! | `zones` | 0 | CYLINDER | the area inside the first zone border (no reward), a flat disc |
//! | `zones` | k = 1..3 | CYLINDER | zone k: a flat disc of the diameter of its outer border, centred on the robot base; the discs are stacked, each smaller one 1 mm higher, so each zone shows as a ring |
//! | `pucks_tracked` | 0 target, 1 control | CYLINDER | the tracker's estimate (`/puck_tracker/*_puck`), the puck's radius and height |
//! | `pucks_truth` | 0 target, 1 control | CYLINDER | the simulator's truth (`/simulator/*_puck`), translucent |
//! | `target_path` | 0 | LINE_STRIP | the target puck since the current episode's first decision (its state s_0, then every sample of `path_source`) |
//! | `status` | 0 | TEXT_VIEW_FACING | "episode e, strike k: reward r" and the last finished episode's reward and zone |
//!
//! A puck not seen yet has no marker; a path of fewer than two points none.
//!
//! tf frames (parent: the puck message's frame): `target_puck`, `control_puck` (tracked),
//! `target_puck_truth`, `control_puck_truth` (simulator), at the puck's centre on the floor
//! (z as published), one transform per new stamp (a repeat of a frame's last stamp gives none:
//! tf2 drops it with a `TF_REPEATED_DATA` warning).
//!
//! Malformed input (NaN, empty frame, a result of the wrong shape) is an [`InputProblem`],
//! never a panic.

use std::collections::VecDeque;

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{
    Point, PointStamped, Pose, Quaternion, Transform, TransformStamped, Vector3,
};
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, StrikeResult};
use hockey_msgs::std_msgs::{ColorRGBA, Header};
use hockey_msgs::tf2_msgs::TFMessage;
use hockey_msgs::visualization_msgs::{Marker, MarkerArray};
use robot_model::reward::RewardZones;
use serde::Deserialize;
use simulator::SimulatorConfig;

/// Namespace of the zone discs.
pub const ZONES_NS: &str = "zones";
/// Namespace of the tracker's pucks.
pub const TRACKED_NS: &str = "pucks_tracked";
/// Namespace of the simulator's pucks.
pub const TRUTH_NS: &str = "pucks_truth";
/// Namespace of the target's path.
pub const PATH_NS: &str = "target_path";
/// Namespace of the score text.
pub const STATUS_NS: &str = "status";
/// Thickness of a zone disc, m.
const ZONE_THICKNESS_M: f64 = 0.001;
/// Width of the path's line, m.
const PATH_WIDTH_M: f64 = 0.01;
/// Height of the score text's capitals, m.
const TEXT_HEIGHT_M: f64 = 0.12;
/// Samples kept per puck and source (a strike's path at 30 Hz is about 70).
const HISTORY: usize = 512;
/// A stamp this far before a puck's last one is a restarted clock (a new simulator), ns.
const CLOCK_RESTART_NS: i128 = 1_000_000_000;
/// Arrays waiting for the pucks at most; an older one is published as it is (and counted in
/// [`Output::published_early`]). Seven arrays an episode (three decisions, three strikes, the
/// result): this covers a puck stream stalled for about 70 episodes, which a reliable reader
/// waiting for a repair on a loaded machine does for seconds while the results keep coming.
pub const MAX_PENDING: usize = 512;

/// Which puck.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Puck {
    /// The target puck (id 0).
    Target = 0,
    /// The control puck (id 1).
    Control = 1,
}

/// Who says where a puck is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The puck tracker's estimate.
    Tracker = 0,
    /// The simulator's truth.
    Simulator = 1,
}

impl Source {
    fn namespace(self) -> &'static str {
        match self {
            Source::Tracker => TRACKED_NS,
            Source::Simulator => TRUTH_NS,
        }
    }
}

/// The frame name of a puck from a source.
pub fn puck_frame(puck: Puck, source: Source) -> &'static str {
    match (puck, source) {
        (Puck::Target, Source::Tracker) => "target_puck",
        (Puck::Control, Source::Tracker) => "control_puck",
        (Puck::Target, Source::Simulator) => "target_puck_truth",
        (Puck::Control, Source::Simulator) => "control_puck_truth",
    }
}

/// Whose target puck the path follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathSource {
    /// The simulator's truth.
    Simulator,
    /// The tracker's estimate (on a real robot).
    Tracker,
}

/// The node's name as written in code: its binary and its section in the parameter files.
pub const NODE_NAME: &str = "game_markers";
/// `params/game_markers.yaml`, compiled in: the node's defaults, below every `--params-file`.
pub const DEFAULT_PARAMS: &str = include_str!("../../../params/game_markers.yaml");

/// The node's parameters (`params/game_markers.yaml`; all optional, unknown keys rejected).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Frame of the zones.
    pub frame_id: String,
    /// A simulator parameter file for the geometry; empty: the embedded one.
    pub world_params_file: String,
    /// At most one array per this much message time while pucks move, s.
    pub publish_period_s: f64,
    /// Whose target puck the path follows.
    pub path_source: PathSource,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            frame_id: "world".into(),
            world_params_file: String::new(),
            publish_period_s: 0.1,
            path_source: PathSource::Simulator,
        }
    }
}

/// What the node cannot start with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The simulator's parameters do not load.
    #[error("world_params_file: {0}")]
    World(#[from] simulator::SimError),
    /// A parameter out of range.
    #[error("{0}")]
    Value(&'static str),
}

/// Why an input gave nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputProblem {
    /// The message is malformed.
    #[error("refused: {0}")]
    Invalid(#[from] hockey_msgs::ValidationError),
    /// A puck without a frame.
    #[error("a puck position without a frame_id")]
    NoFrame,
}

/// The world's geometry the markers draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// The reward zones.
    pub zones: RewardZones,
    /// Puck radius, m.
    pub puck_radius_m: f64,
    /// Puck height, m.
    pub puck_height_m: f64,
}

impl Geometry {
    /// From the simulator's configuration.
    pub fn from_simulator(config: &SimulatorConfig) -> Self {
        Self {
            zones: config.reward.clone(),
            puck_radius_m: config.puck.radius_m,
            puck_height_m: config.puck.height_m,
        }
    }

    /// From a simulator parameter file, or the embedded `params/simulator.yaml` for `""`.
    pub fn load(world_params_file: &str) -> Result<Self, ConfigError> {
        let config = SimulatorConfig::from_world_params_file(world_params_file)?;
        Ok(Self::from_simulator(&config))
    }
}

/// What to publish after an input.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Output {
    /// The arrays due, in order.
    pub markers: Vec<MarkerArray>,
    /// Puck frames.
    pub tf: Option<TFMessage>,
    /// How many of `markers` went out before the path source's pucks reached their stamp
    /// (more than [`MAX_PENDING`] were waiting): their pucks and path may end short.
    pub published_early: usize,
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

const TARGET_COLOR: [f32; 3] = [1.0, 0.45, 0.0];
const CONTROL_COLOR: [f32; 3] = [0.1, 0.35, 1.0];
const ZONE_COLORS: [[f32; 3]; 4] = [
    [0.8, 0.8, 0.78],
    [0.75, 0.9, 0.6],
    [0.45, 0.75, 0.35],
    [0.2, 0.55, 0.2],
];

fn nanos(time: Time) -> i128 {
    i128::from(time.sec) * 1_000_000_000 + i128::from(time.nanosec)
}

/// The last strike the manager judged.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StrikeScore {
    episode: u64,
    step: u32,
    reward: f64,
}

/// The last finished episode.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EpisodeScore {
    episode: u64,
    reward: f64,
    zone_reward: f64,
    valid: bool,
}

/// What an array shows besides the pucks: the score text and the episode's path so far.
#[derive(Debug, Clone, PartialEq)]
struct View {
    text: Option<String>,
    path: Vec<(Time, Point)>,
    path_start: Time,
}

/// The node set's messages in, markers and puck frames out (see the module docs).
#[derive(Debug, Clone)]
pub struct GameMarkers {
    config: Config,
    geometry: Geometry,
    /// [source][puck]: the recent samples, in arrival order.
    pucks: [[VecDeque<PointStamped>; 2]; 2],
    /// [source][puck]: the stamp of the last transform published.
    tf_stamps: [[Option<Time>; 2]; 2],
    episode: Option<u64>,
    path: Vec<(Time, Point)>,
    path_start: Time,
    strike: Option<StrikeScore>,
    finished: Option<EpisodeScore>,
    last_published: Option<Time>,
    pending: VecDeque<(Time, View)>,
}

impl GameMarkers {
    /// The logic with its geometry.
    pub fn new(config: Config, geometry: Geometry) -> Result<Self, ConfigError> {
        if !(config.publish_period_s.is_finite() && config.publish_period_s >= 0.0) {
            return Err(ConfigError::Value(
                "publish_period_s must be finite and >= 0",
            ));
        }
        if config.frame_id.is_empty() {
            return Err(ConfigError::Value("frame_id must not be empty"));
        }
        geometry
            .zones
            .validate()
            .map_err(|_| ConfigError::Value("the world's reward zones are invalid"))?;
        Ok(Self {
            config,
            geometry,
            pucks: Default::default(),
            tf_stamps: Default::default(),
            episode: None,
            path: Vec::new(),
            path_start: Time::default(),
            strike: None,
            finished: None,
            last_published: None,
            pending: VecDeque::new(),
        })
    }

    /// The geometry drawn.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// A puck position from `source`.
    pub fn on_puck(
        &mut self,
        puck: Puck,
        source: Source,
        message: &PointStamped,
    ) -> Result<Output, InputProblem> {
        message.validate()?;
        if message.header.frame_id.is_empty() {
            return Err(InputProblem::NoFrame);
        }
        let stamp = message.header.stamp;
        let restarted = self.pucks[source as usize][puck as usize]
            .back()
            .is_some_and(|last| nanos(last.header.stamp) - nanos(stamp) > CLOCK_RESTART_NS);
        if restarted {
            // A restarted clock: what came before is another run's.
            self.pucks[source as usize][puck as usize].clear();
            self.last_published = None;
            self.path.retain(|(t, _)| nanos(*t) <= nanos(stamp));
        }
        let history = &mut self.pucks[source as usize][puck as usize];
        // The simulator repeats its resting state while idle.
        if history.back() != Some(message) {
            if history.len() == HISTORY {
                history.pop_front();
            }
            history.push_back(message.clone());
        }
        let follows = source == self.path_source();
        if follows
            && puck == Puck::Target
            && self.episode.is_some()
            && nanos(stamp) >= nanos(self.path_start)
        {
            let point = self.floor_point(message.point.x, message.point.y);
            if self.path.last().map(|(_, p)| p) != Some(&point) {
                self.path.push((stamp, point));
            }
        }
        let tf = self.puck_transform(puck, source, message);
        let (mut markers, published_early) = self.flush();
        if follows && self.pending.is_empty() {
            let period_ns = (self.config.publish_period_s * 1e9) as i128;
            let due = self.reached().filter(|t| {
                self.last_published
                    .is_none_or(|last| nanos(*t) - nanos(last) >= period_ns)
            });
            if let Some(t) = due {
                let view = self.view();
                markers.push(self.render(t, &view));
            }
        }
        Ok(Output {
            markers,
            tf,
            published_early,
        })
    }

    /// The source whose target the path follows (and whose samples make the arrays).
    fn path_source(&self) -> Source {
        match self.config.path_source {
            PathSource::Simulator => Source::Simulator,
            PathSource::Tracker => Source::Tracker,
        }
    }

    /// The time both pucks of the path source have reached (one puck's, if only it was seen).
    fn reached(&self) -> Option<Time> {
        self.pucks[self.path_source() as usize]
            .iter()
            .filter_map(|history| history.back().map(|m| m.header.stamp))
            .min_by_key(|t| nanos(*t))
    }

    /// The latest sample of a puck stamped at or before `stamp`.
    fn puck_at(&self, source: Source, puck: Puck, stamp: Time) -> Option<&PointStamped> {
        self.pucks[source as usize][puck as usize]
            .iter()
            .rev()
            .find(|m| nanos(m.header.stamp) <= nanos(stamp))
    }

    /// A decision request: the first of a new episode starts its path at the request's state.
    pub fn on_decision(&mut self, request: &DecisionRequest) -> Result<Output, InputProblem> {
        request.validate()?;
        if request.step == 0 && self.episode != Some(request.episode) {
            self.episode = Some(request.episode);
            // The start is the sample the manager took as s_0 when it is one (ground truth:
            // the reset's), else the request's time.
            let start = request.state.get(..2).and_then(|xy| {
                self.pucks[self.path_source() as usize][Puck::Target as usize]
                    .iter()
                    .rev()
                    .find(|m| m.point.x == xy[0] && m.point.y == xy[1])
                    .map(|m| m.header.stamp)
            });
            self.path_start = start.unwrap_or(request.header.stamp);
            self.path = match request.state.as_slice() {
                [x, y, ..] => vec![(request.header.stamp, self.floor_point(*x, *y))],
                _ => Vec::new(),
            };
            self.strike = None;
        }
        Ok(self.now(request.header.stamp))
    }

    /// A strike judged by the episode manager.
    pub fn on_strike(&mut self, result: &StrikeResult) -> Result<Output, InputProblem> {
        result.validate()?;
        let newer = self
            .strike
            .is_none_or(|s| (result.episode, result.step) >= (s.episode, s.step));
        if newer && result.valid {
            self.strike = Some(StrikeScore {
                episode: result.episode,
                step: result.step,
                reward: result.reward,
            });
        }
        Ok(self.now(result.header.stamp))
    }

    /// An episode's result.
    pub fn on_episode(&mut self, result: &EpisodeResult) -> Result<Output, InputProblem> {
        result.validate()?;
        if self.finished.is_none_or(|f| result.episode >= f.episode) {
            self.finished = Some(EpisodeScore {
                episode: result.episode,
                reward: result.reward,
                zone_reward: result.zone_reward,
                valid: result.valid,
            });
        }
        Ok(self.now(result.header.stamp))
    }

    /// The array of a decision or a result at `stamp`, once the pucks have reached it.
    fn now(&mut self, stamp: Time) -> Output {
        let view = self.view();
        self.pending.push_back((stamp, view));
        let (markers, published_early) = self.flush();
        Output {
            markers,
            tf: None,
            published_early,
        }
    }

    /// The pending arrays the pucks have reached, in order, and how many of them went out
    /// before the pucks reached them.
    fn flush(&mut self) -> (Vec<MarkerArray>, usize) {
        let reached = self.reached();
        let mut out = Vec::new();
        let mut early = 0;
        while let Some((stamp, view)) = self.pending.pop_front() {
            let reached = reached.is_none_or(|r| nanos(r) >= nanos(stamp));
            // The bound counts the one just taken out.
            let overflow = self.pending.len() >= MAX_PENDING;
            if !reached && !overflow {
                self.pending.push_front((stamp, view));
                break;
            }
            early += usize::from(!reached);
            out.push(self.render(stamp, &view));
        }
        (out, early)
    }

    fn view(&self) -> View {
        View {
            text: self.status_text(),
            path: self.path.clone(),
            path_start: self.path_start,
        }
    }

    /// The path of `view` up to `stamp`: its points, then the samples that came since.
    fn path_points(&self, view: &View, stamp: Time) -> Vec<Point> {
        let mut points: Vec<Point> = view
            .path
            .iter()
            .enumerate()
            .filter(|(i, (t, _))| *i == 0 || nanos(*t) <= nanos(stamp))
            .map(|(_, (_, p))| *p)
            .collect();
        let Some((last, _)) = view.path.last() else {
            return points;
        };
        let after = nanos(*last).max(nanos(view.path_start) - 1);
        let samples = self.pucks[self.path_source() as usize][Puck::Target as usize].iter();
        for m in samples.filter(|m| {
            let t = nanos(m.header.stamp);
            t > after && t <= nanos(stamp)
        }) {
            let point = self.floor_point(m.point.x, m.point.y);
            if points.last() != Some(&point) {
                points.push(point);
            }
        }
        points
    }

    fn floor_point(&self, x: f64, y: f64) -> Point {
        // Just above the zone discs.
        let z = ZONE_THICKNESS_M * (self.geometry.zones.edges_m.len() as f64 + 1.0);
        Point { x, y, z }
    }

    fn puck_transform(
        &mut self,
        puck: Puck,
        source: Source,
        message: &PointStamped,
    ) -> Option<TFMessage> {
        let last = &mut self.tf_stamps[source as usize][puck as usize];
        if *last == Some(message.header.stamp) {
            return None;
        }
        *last = Some(message.header.stamp);
        let p = message.point;
        Some(TFMessage {
            transforms: vec![TransformStamped {
                header: message.header.clone(),
                child_frame_id: puck_frame(puck, source).to_owned(),
                transform: Transform {
                    translation: Vector3 {
                        x: p.x,
                        y: p.y,
                        z: p.z,
                    },
                    rotation: Quaternion::default(),
                },
            }],
        })
    }

    fn marker(&self, stamp: Time, frame_id: &str, ns: &str, id: i32, type_: i32) -> Marker {
        Marker {
            header: Header {
                stamp,
                frame_id: frame_id.to_owned(),
            },
            ns: ns.to_owned(),
            id,
            type_,
            action: Marker::ADD,
            ..Marker::default()
        }
    }

    /// The complete array at `stamp`; remembers it as published.
    fn render(&mut self, stamp: Time, view: &View) -> MarkerArray {
        self.last_published = Some(stamp);
        let frame = self.config.frame_id.clone();
        let zones = &self.geometry.zones;
        let [bx, by] = zones.base_xy_m;
        let edges = &zones.edges_m;
        let mut markers = Vec::new();
        // The widest disc lowest: id 0 is the inner area (radius edges[0]), id k zone k.
        for (id, radius) in edges.iter().enumerate() {
            let layer = (edges.len() - id) as f64;
            let [r, g, b] = ZONE_COLORS[id.min(ZONE_COLORS.len() - 1)];
            let mut disc = self.marker(stamp, &frame, ZONES_NS, id as i32, Marker::CYLINDER);
            disc.pose.position = Point {
                x: bx,
                y: by,
                z: ZONE_THICKNESS_M * (layer - 0.5),
            };
            disc.scale = Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: ZONE_THICKNESS_M,
            };
            disc.color = color(r, g, b, 0.7);
            markers.push(disc);
        }
        for source in [Source::Tracker, Source::Simulator] {
            for puck in [Puck::Target, Puck::Control] {
                let Some(message) = self.puck_at(source, puck, stamp) else {
                    continue;
                };
                let mut marker = self.marker(
                    stamp,
                    &message.header.frame_id,
                    source.namespace(),
                    puck as i32,
                    Marker::CYLINDER,
                );
                let height = self.geometry.puck_height_m;
                marker.pose = Pose {
                    position: Point {
                        x: message.point.x,
                        y: message.point.y,
                        z: message.point.z.max(height / 2.0),
                    },
                    orientation: Quaternion::default(),
                };
                let diameter = 2.0 * self.geometry.puck_radius_m;
                marker.scale = Vector3 {
                    x: diameter,
                    y: diameter,
                    z: height,
                };
                let [r, g, b] = match puck {
                    Puck::Target => TARGET_COLOR,
                    Puck::Control => CONTROL_COLOR,
                };
                let alpha = match source {
                    Source::Tracker => 1.0,
                    Source::Simulator => 0.5,
                };
                marker.color = color(r, g, b, alpha);
                markers.push(marker);
            }
        }
        // The start (the decision's state) always; then the samples up to the stamp.
        let points = self.path_points(view, stamp);
        if points.len() >= 2 {
            let mut path = self.marker(stamp, &frame, PATH_NS, 0, Marker::LINE_STRIP);
            path.scale.x = PATH_WIDTH_M;
            let [r, g, b] = TARGET_COLOR;
            path.color = color(r, g, b, 0.8);
            path.points = points;
            markers.push(path);
        }
        if let Some(text) = view.text.clone() {
            let mut status = self.marker(stamp, &frame, STATUS_NS, 0, Marker::TEXT_VIEW_FACING);
            let middle = (edges[0] + edges[edges.len() - 1]) / 2.0;
            status.pose.position = Point {
                x: bx + middle,
                y: by,
                z: 1.0,
            };
            status.scale.z = TEXT_HEIGHT_M;
            status.color = color(1.0, 1.0, 1.0, 1.0);
            status.text = text;
            markers.push(status);
        }
        MarkerArray { markers }
    }

    fn status_text(&self) -> Option<String> {
        let mut lines = Vec::new();
        if let Some(episode) = self.episode {
            lines.push(match self.strike.filter(|s| s.episode == episode) {
                Some(s) => format!(
                    "episode {episode}, strike {}: reward {:.3}",
                    s.step + 1,
                    s.reward
                ),
                None => format!("episode {episode}"),
            });
        }
        if let Some(f) = self.finished {
            lines.push(if f.valid {
                format!(
                    "episode {}: reward {:.2} (zone {})",
                    f.episode, f.reward, f.zone_reward
                )
            } else {
                format!("episode {}: invalid", f.episode)
            });
        }
        (!lines.is_empty()).then(|| lines.join("\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn markers() -> GameMarkers {
        let geometry = Geometry::load("").expect("the embedded simulator parameters load");
        GameMarkers::new(Config::default(), geometry).unwrap()
    }

    fn time(sec: i32, nanosec: u32) -> Time {
        Time { sec, nanosec }
    }

    fn puck_at(stamp: Time, x: f64, y: f64) -> PointStamped {
        PointStamped {
            header: Header {
                stamp,
                frame_id: "world".into(),
            },
            point: Point { x, y, z: 0.0125 },
        }
    }

    fn decision(episode: u64, step: u32, stamp: Time, state: [f64; 2]) -> DecisionRequest {
        DecisionRequest {
            header: Header {
                stamp,
                frame_id: "world".into(),
            },
            episode,
            step,
            state: state.to_vec(),
            episodes_recorded: episode,
        }
    }

    fn find<'a>(array: &'a MarkerArray, ns: &str, id: i32) -> Option<&'a Marker> {
        array.markers.iter().find(|m| m.ns == ns && m.id == id)
    }

    #[test]
    fn zones_and_pucks_have_the_worlds_sizes() {
        let config = SimulatorConfig::from_ros_yaml(simulator::assets::SIMULATOR_PARAMS).unwrap();
        let mut game = markers();
        let out = game
            .on_puck(
                Puck::Target,
                Source::Simulator,
                &puck_at(time(1, 0), 1.25, -0.05),
            )
            .unwrap();
        let array = out
            .markers
            .first()
            .cloned()
            .expect("the first puck publishes");
        for (id, edge) in config.reward.edges_m.iter().enumerate() {
            let disc = find(&array, ZONES_NS, id as i32).unwrap();
            assert_eq!(disc.type_, Marker::CYLINDER);
            assert_eq!(disc.scale.x / 2.0, *edge, "zone disc {id}");
            assert_eq!(disc.pose.position.x, config.reward.base_xy_m[0]);
        }
        let zone_discs = array.markers.iter().filter(|m| m.ns == ZONES_NS).count();
        assert_eq!(zone_discs, 4);
        let truth = find(&array, TRUTH_NS, 0).unwrap();
        assert_eq!(truth.scale.x, 2.0 * config.puck.radius_m);
        assert_eq!(truth.scale.z, config.puck.height_m);
        assert_eq!(
            (truth.pose.position.x, truth.pose.position.y),
            (1.25, -0.05)
        );
        assert!(
            find(&array, TRACKED_NS, 0).is_none(),
            "no tracker message yet"
        );
        assert!(find(&array, PATH_NS, 0).is_none() && find(&array, STATUS_NS, 0).is_none());
        let tf = out.tf.unwrap();
        assert_eq!(tf.transforms[0].child_frame_id, "target_puck_truth");
        assert_eq!(tf.transforms[0].header.frame_id, "world");
        assert_eq!(tf.transforms[0].transform.translation.x, 1.25);
    }

    #[test]
    fn the_path_is_the_episodes_and_the_text_the_score() {
        let mut game = markers();
        // A sample of the previous episode, then the new episode's first decision.
        game.on_puck(
            Puck::Target,
            Source::Simulator,
            &puck_at(time(1, 0), 2.0, 0.0),
        )
        .unwrap();
        game.on_decision(&decision(7, 0, time(2, 0), [1.2, 0.1]))
            .unwrap();
        // A late sample from before the episode is not on its path; the tracker's neither.
        game.on_puck(
            Puck::Target,
            Source::Simulator,
            &puck_at(time(1, 5), 2.1, 0.0),
        )
        .unwrap();
        game.on_puck(
            Puck::Target,
            Source::Tracker,
            &puck_at(time(2, 1), 9.0, 0.0),
        )
        .unwrap();
        for (i, x) in [1.2, 1.3, 1.4, 1.4].iter().enumerate() {
            game.on_puck(
                Puck::Target,
                Source::Simulator,
                &puck_at(time(2, 10 + i as u32), *x, 0.1),
            )
            .unwrap();
        }
        let strike = StrikeResult {
            header: Header {
                stamp: time(4, 0),
                frame_id: "world".into(),
            },
            episode: 7,
            step: 0,
            min_distance: 0.0,
            reward: -0.0126,
            target_final: Point::default(),
            control_final: Point::default(),
            target_in_play: true,
            valid: true,
            failure_reason: String::new(),
        };
        // The result came before its strike's last samples: its array waits for them.
        assert!(game.on_strike(&strike).unwrap().markers.is_empty());
        let out = game
            .on_puck(
                Puck::Target,
                Source::Simulator,
                &puck_at(time(4, 0), 1.45, 0.1),
            )
            .unwrap();
        let array = out
            .markers
            .last()
            .cloned()
            .expect("the pucks reached the result");
        assert_eq!(array.markers[0].header.stamp, time(4, 0));
        assert_eq!(find(&array, TRUTH_NS, 0).unwrap().pose.position.x, 1.45);
        let path = find(&array, PATH_NS, 0).unwrap();
        let xs: Vec<f64> = path.points.iter().map(|p| p.x).collect();
        assert_eq!(
            xs,
            [1.2, 1.3, 1.4, 1.45],
            "s_0, then new samples, repeats dropped"
        );
        assert_eq!(
            find(&array, STATUS_NS, 0).unwrap().text,
            "episode 7, strike 1: reward -0.013"
        );
        let episode = EpisodeResult {
            header: strike.header.clone(),
            episode: 7,
            seed: 1,
            strike_rewards: vec![-0.0126, 0.0, 0.0],
            zone_reward: 2.0,
            reward: 1.9874,
            target_initial: Point::default(),
            target_final: Point::default(),
            state_dim: 2,
            states: vec![1.2, 0.1, 1.3, 0.1, 1.4, 0.1, 1.4, 0.1],
            omega_dim: 1,
            omegas: vec![0.0; 3],
            options: vec![0; 3],
            valid: true,
            failure_reason: String::new(),
        };
        let array = game.on_episode(&episode).unwrap().markers.pop().unwrap();
        assert_eq!(
            find(&array, STATUS_NS, 0).unwrap().text,
            "episode 7, strike 1: reward -0.013\nepisode 7: reward 1.99 (zone 2)"
        );
        // The next episode starts a new path, at the reset's sample.
        game.on_puck(
            Puck::Target,
            Source::Simulator,
            &puck_at(time(5, 0), 1.1, 0.0),
        )
        .unwrap();
        let array = game
            .on_decision(&decision(8, 0, time(5, 0), [1.1, 0.0]))
            .unwrap()
            .markers
            .pop()
            .unwrap();
        assert!(find(&array, PATH_NS, 0).is_none(), "one point so far");
        assert_eq!(
            find(&array, STATUS_NS, 0).unwrap().text.lines().next(),
            Some("episode 8")
        );
    }

    #[test]
    fn arrays_are_snapshots_at_the_time_both_pucks_reached() {
        let mut game = markers();
        let truth = Source::Simulator;
        let ms = |n: u32| time(1, n * 1_000_000);
        let first = game
            .on_puck(Puck::Target, truth, &puck_at(ms(0), 1.2, 0.0))
            .unwrap();
        assert!(!first.markers.is_empty(), "the first sample");
        assert_eq!(
            first.tf.unwrap().transforms[0].child_frame_id,
            "target_puck_truth"
        );
        let out = game
            .on_puck(Puck::Control, truth, &puck_at(ms(0), 0.6, 0.0))
            .unwrap();
        assert!(out.markers.is_empty(), "the same time");
        // A burst of the target's samples ahead of the control's: no array yet.
        for (i, x) in [1.25, 1.3, 1.35].iter().enumerate() {
            let out = game
                .on_puck(
                    Puck::Target,
                    truth,
                    &puck_at(ms(50 * (i as u32 + 1)), *x, 0.0),
                )
                .unwrap();
            assert!(out.markers.is_empty() && out.tf.is_some());
        }
        let out = game
            .on_puck(Puck::Control, truth, &puck_at(ms(50), 0.7, 0.0))
            .unwrap();
        assert!(out.markers.is_empty(), "both reached 50 ms only");
        let out = game
            .on_puck(Puck::Control, truth, &puck_at(ms(100), 0.8, 0.0))
            .unwrap();
        let array = out.markers.first().cloned().expect("both reached 100 ms");
        assert_eq!(array.markers[0].header.stamp, ms(100));
        assert_eq!(
            find(&array, TRUTH_NS, 0).unwrap().pose.position.x,
            1.3,
            "at 100 ms"
        );
        assert_eq!(find(&array, TRUTH_NS, 1).unwrap().pose.position.x, 0.8);
        let repeat = game
            .on_puck(Puck::Control, truth, &puck_at(ms(100), 0.8, 0.0))
            .unwrap();
        assert!(repeat.tf.is_none() && repeat.markers.is_empty());
        // The tracker's samples are frames, and in the next array, but make none.
        let tracked = game
            .on_puck(Puck::Control, Source::Tracker, &puck_at(ms(100), 0.81, 0.0))
            .unwrap();
        assert!(tracked.markers.is_empty());
        assert_eq!(
            tracked.tf.unwrap().transforms[0].child_frame_id,
            "control_puck"
        );
        // A clock that went back (a restarted simulator) publishes at once.
        let back = game
            .on_puck(Puck::Target, truth, &puck_at(time(0, 0), 1.2, 0.0))
            .unwrap();
        let array = back.markers.first().cloned().expect("a new clock");
        assert_eq!(find(&array, TRUTH_NS, 0).unwrap().pose.position.x, 1.2);
        assert!(
            find(&array, TRUTH_NS, 1).is_none(),
            "no control sample of the new clock yet"
        );
    }

    #[test]
    fn a_stalled_puck_stream_holds_the_arrays_until_it_catches_up() {
        let mut game = markers();
        let truth = Source::Simulator;
        for puck in [Puck::Target, Puck::Control] {
            game.on_puck(puck, truth, &puck_at(time(1, 0), 1.2, 0.0))
                .unwrap();
        }
        // The decisions and results of many episodes come while the pucks wait for a repair.
        for k in 0..MAX_PENDING as u32 {
            let out = game
                .on_decision(&decision(
                    u64::from(k),
                    0,
                    time(2 + k as i32, 0),
                    [1.2, 0.0],
                ))
                .unwrap();
            assert!(out.markers.is_empty(), "array {k} waits for its pucks");
        }
        let over = game
            .on_decision(&decision(9999, 0, time(9999, 0), [1.2, 0.0]))
            .unwrap();
        assert_eq!(
            (over.markers.len(), over.published_early),
            (1, 1),
            "one more than the bound sends the oldest as it is, counted"
        );
        let mut stamps = Vec::new();
        for (puck, sec) in [
            (Puck::Target, 3),
            (Puck::Control, 3),
            (Puck::Target, 10_000),
        ] {
            let out = game
                .on_puck(puck, truth, &puck_at(time(sec, 0), 1.2, 0.0))
                .unwrap();
            assert_eq!(out.published_early, 0);
            stamps.extend(out.markers.iter().map(|a| a.markers[0].header.stamp.sec));
        }
        assert_eq!(stamps, [3], "the control puck reached 3 s only");
        let out = game
            .on_puck(Puck::Control, truth, &puck_at(time(10_000, 0), 1.2, 0.0))
            .unwrap();
        stamps.extend(out.markers.iter().map(|a| a.markers[0].header.stamp.sec));
        let expected: Vec<i32> = (3..MAX_PENDING as i32 + 2).chain([9999, 10_000]).collect();
        assert_eq!(stamps, expected, "the rest in order, then the samples' own");
    }

    #[test]
    fn bad_input_is_refused() {
        let mut game = markers();
        let mut nan = puck_at(time(1, 0), f64::NAN, 0.0);
        assert!(matches!(
            game.on_puck(Puck::Target, Source::Simulator, &nan),
            Err(InputProblem::Invalid(_))
        ));
        nan.point.x = 1.0;
        nan.header.frame_id.clear();
        assert_eq!(
            game.on_puck(Puck::Target, Source::Simulator, &nan),
            Err(InputProblem::NoFrame)
        );
        let mut request = decision(1, 0, time(1, 0), [1.0, 0.0]);
        request.state = vec![f64::INFINITY, 0.0];
        assert!(game.on_decision(&request).is_err());
        let bad = Config {
            publish_period_s: f64::NAN,
            ..Config::default()
        };
        assert!(GameMarkers::new(bad, game.geometry().clone()).is_err());
        assert!(Geometry::load("/no/such/file.yaml").is_err());
    }

    #[test]
    fn the_parameter_file_is_the_defaults() {
        let file =
            ros_config::ParamFile::parse("params/game_markers.yaml", DEFAULT_PARAMS).unwrap();
        let params = ros_config::NodeParams::resolve(&format!("/{NODE_NAME}"), &[file], &[]);
        let config: Config = params.deserialize().unwrap();
        assert_eq!(config, Config::default());
    }
}
