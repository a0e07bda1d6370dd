//! The tracker referee: a strike judged from the tracked puck positions (a real arm and camera,
//! no simulator): the smallest gap between the pucks, the strike over once both have rested,
//! the target in play or not. Its parameters are [`RefereeConfig`].

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::msg::StrikeResult;
use hockey_msgs::std_msgs::Header;
use robot_model::PlayArea;
use serde::Deserialize;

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
pub(crate) struct TrackedStrike {
    since: Time,
    min_distance_m: f64,
    /// The newest observation of each puck.
    target: Option<PointStamped>,
    control: Option<PointStamped>,
    /// Where each puck was when it last moved more than the tolerance, and when.
    target_still_since: Option<(Time, [f64; 2])>,
    control_still_since: Option<(Time, [f64; 2])>,
}

impl TrackedStrike {
    pub(crate) fn new(since: Time) -> Self {
        Self {
            since,
            min_distance_m: f64::INFINITY,
            target: None,
            control: None,
            target_still_since: None,
            control_still_since: None,
        }
    }

    /// Takes one observation (older than the strike's start, or not finite: ignored).
    pub(crate) fn observe(&mut self, config: &RefereeConfig, target: bool, seen: PointStamped) {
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
            self.min_distance_m = self
                .min_distance_m
                .min((distance - 2.0 * config.puck_radius_m).max(0.0));
        }
    }

    /// The result once both pucks rested for `rest_time_s`, after `min_duration_s`.
    pub(crate) fn settled(
        &self,
        config: &RefereeConfig,
        min_duration_s: f64,
    ) -> Option<StrikeResult> {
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
            min_distance: if self.min_distance_m.is_finite() {
                self.min_distance_m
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

pub(crate) fn point_xy(p: &Point) -> [f64; 2] {
    [p.x, p.y]
}

#[cfg(test)]
mod tests {
    use super::*;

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
            (strike.min_distance_m - 0.1).abs() < 1e-9,
            "{}",
            strike.min_distance_m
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
}
