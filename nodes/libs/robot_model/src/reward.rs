//! The hockey task's rewards (Daniel et al., ICRA 2013, section V-C), as pure functions.
//!
//! - After every strike: `-(minimum control-to-target puck gap during the strike)`, an incentive
//!   to shoot at the target puck ([`strike_reward`]).
//! - After the last strike of an episode: the zone the target puck rests in, judged by its
//!   distance from the robot base ([`RewardZones::zone_reward`]): 1 for 1.4-1.8 m, 2 for
//!   1.8-2.2 m, 3 for 2.2-2.6 m, 0 elsewhere (overshooting gives nothing).

use serde::{Deserialize, Serialize};

use crate::error::ModelError;

/// Reward of one strike: minus the smallest control-to-target puck gap (m) during it.
///
/// The gap is the one the simulator crate's `SimulatedStrike::min_distance_m` reports: centre distance
/// minus twice the puck radius, 0 once the pucks touch, so every hit earns 0.
pub fn strike_reward(min_distance_m: f64) -> f64 {
    -min_distance_m
}

/// Concentric reward zones around the robot base, as distances on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardZones {
    /// Floor position of the robot base, m (distances are measured from here).
    pub base_xy_m: [f64; 2],
    /// Zone borders, m, strictly increasing: zone k (reward k) spans
    /// `edges_m[k - 1] <= distance < edges_m[k]`. The paper's are `[1.4, 1.8, 2.2, 2.6]`.
    pub edges_m: Vec<f64>,
}

impl RewardZones {
    /// Distance of a floor point from the robot base, m.
    pub fn distance_from_base(&self, [x, y]: [f64; 2]) -> f64 {
        (x - self.base_xy_m[0]).hypot(y - self.base_xy_m[1])
    }

    /// Reward for a target puck at rest at `target_xy_m`: the number of its zone, 0 outside all.
    pub fn zone_reward(&self, target_xy_m: [f64; 2]) -> u32 {
        let distance = self.distance_from_base(target_xy_m);
        let zones = self.edges_m.windows(2).zip(1..);
        zones
            .filter(|(edges, _)| edges[0] <= distance && distance < edges[1])
            .map(|(_, zone)| zone)
            .next()
            .unwrap_or(0)
    }

    /// Checks that there is at least one zone and the borders are finite and increasing.
    pub fn validate(&self) -> Result<(), ModelError> {
        let first = self.edges_m.first().copied().unwrap_or(f64::NAN);
        if self.edges_m.len() < 2 || !first.is_finite() || first < 0.0 {
            return Err(ModelError::ConfigValue {
                key: "reward.edges_m",
                value: first,
                reason: "needs at least two borders, the first not negative",
            });
        }
        if let Some(edges) = self
            .edges_m
            .windows(2)
            .find(|edges| edges[1] <= edges[0] || !edges[1].is_finite())
        {
            return Err(ModelError::ConfigValue {
                key: "reward.edges_m",
                value: edges[1],
                reason: "borders must be finite and strictly increasing",
            });
        }
        if !self.base_xy_m.iter().all(|value| value.is_finite()) {
            return Err(ModelError::ConfigValue {
                key: "reward.base_xy_m",
                value: self.base_xy_m[0],
                reason: "must be finite",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_zones() -> RewardZones {
        RewardZones {
            base_xy_m: [0.0, 0.0],
            edges_m: vec![1.4, 1.8, 2.2, 2.6],
        }
    }

    #[test]
    fn zone_reward_at_every_edge() {
        let zones = paper_zones();
        let just_below = |edge: f64| edge - 1e-9;
        let cases = [
            (0.0, 0),
            (just_below(1.4), 0),
            (1.4, 1),
            (just_below(1.8), 1),
            (1.8, 2),
            (just_below(2.2), 2),
            (2.2, 3),
            (just_below(2.6), 3),
            (2.6, 0),
            (5.0, 0),
        ];
        for (distance, reward) in cases {
            assert_eq!(
                zones.zone_reward([distance, 0.0]),
                reward,
                "at {distance} m"
            );
        }
    }

    #[test]
    fn zone_distance_is_radial_from_the_base() {
        let zones = RewardZones {
            base_xy_m: [0.5, -0.5],
            ..paper_zones()
        };
        // 2.0 m from the base along a diagonal: zone 2.
        let offset = 2.0 / 2.0_f64.sqrt();
        assert_eq!(zones.zone_reward([0.5 + offset, -0.5 - offset]), 2);
    }

    #[test]
    fn strike_reward_is_minus_the_gap() {
        assert_eq!(strike_reward(0.0), 0.0);
        assert_eq!(strike_reward(0.25), -0.25);
    }

    #[test]
    fn zone_borders_must_increase() {
        let zones = RewardZones {
            edges_m: vec![1.4, 1.4, 2.2],
            ..paper_zones()
        };
        assert!(matches!(
            zones.validate(),
            Err(ModelError::ConfigValue {
                key: "reward.edges_m",
                ..
            })
        ));
        assert!(paper_zones().validate().is_ok());
    }
}
