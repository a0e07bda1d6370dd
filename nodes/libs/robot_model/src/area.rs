//! The play area: the rectangle on the floor a puck must stay in to be in play. The simulator
//! takes a puck that leaves it out of the world; the episode manager's tracker referee judges
//! the target puck by it.

use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle on the floor, in the world frame (the robot base at the origin,
/// x toward the zones), m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayArea {
    /// Smallest x, m.
    pub x_min_m: f64,
    /// Largest x, m.
    pub x_max_m: f64,
    /// Smallest y, m.
    pub y_min_m: f64,
    /// Largest y, m.
    pub y_max_m: f64,
}

impl PlayArea {
    /// The rectangle between its lower corner `min_xy_m` and its upper corner `max_xy_m`.
    pub fn from_corners(min_xy_m: [f64; 2], max_xy_m: [f64; 2]) -> Self {
        Self {
            x_min_m: min_xy_m[0],
            x_max_m: max_xy_m[0],
            y_min_m: min_xy_m[1],
            y_max_m: max_xy_m[1],
        }
    }

    /// Whether the point lies inside the rectangle (its border included).
    pub fn contains(&self, [x, y]: [f64; 2]) -> bool {
        (self.x_min_m..=self.x_max_m).contains(&x) && (self.y_min_m..=self.y_max_m).contains(&y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_border_is_inside_and_nan_is_outside() {
        let area = PlayArea::from_corners([-0.5, -1.6], [3.5, 1.6]);
        assert_eq!(area.x_max_m, 3.5);
        assert_eq!(area.y_min_m, -1.6);
        assert!(area.contains([0.0, 0.0]));
        assert!(area.contains([3.5, -1.6]));
        assert!(!area.contains([3.5 + 1e-9, 0.0]));
        assert!(!area.contains([0.0, 1.7]));
        assert!(!area.contains([f64::NAN, 0.0]));
    }
}
