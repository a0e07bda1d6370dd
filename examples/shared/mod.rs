//! What the examples share: the control puck's launch read off its sampled path.

/// The initial exploration of `hockey train` (its --position-std and --velocity-std defaults).
pub const POSITION_STD: f64 = 0.05;
pub const VELOCITY_STD: f64 = 0.25;

/// The control puck counts as launched once it is this far from home, m.
pub const LAUNCHED_M: f64 = 0.08;

/// The control puck's launch on its `path`, sampled at `rate_hz`: the direction from `home` of
/// the first sample beyond [`LAUNCHED_M`] (rad) and the speed to the next sample (m/s); `None`
/// if it never left.
pub fn launch(path: &[[f64; 2]], home: [f64; 2], rate_hz: f64) -> Option<(f64, f64)> {
    let from_home = |p: &[f64; 2]| [p[0] - home[0], p[1] - home[1]];
    let i = path
        .iter()
        .position(|p| norm(from_home(p)) > LAUNCHED_M)
        .filter(|&i| i + 1 < path.len())?;
    let d = from_home(&path[i]);
    let step = [path[i + 1][0] - path[i][0], path[i + 1][1] - path[i][1]];
    Some((d[1].atan2(d[0]), norm(step) * rate_hz))
}

pub fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}
