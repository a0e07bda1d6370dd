//! `hockey evaluate`: the simulator as a black box for any optimiser. One JSON object per input
//! line, `{"seed": S, "omega": [...]}` with omega either 42 numbers or three arrays of 14; one
//! JSON line out per input line; `"start": [x, y]` puts the target puck there instead. A bad line gets `{"line": n, "error": "..."}` and the stream
//! goes on.

use crate::hockey::{HockeyTask, OMEGA_LEN, STRIKES};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::reward::strike_reward;
use serde::Deserialize;
use serde_json::{Value, json};
use std::io::{BufRead, Write};

/// Why a request line got no answer (its message is the line's `"error"`).
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// Not a request object.
    #[error("bad request: {0}")]
    Json(#[from] serde_json::Error),
    /// A flat omega of the wrong length.
    #[error(
        "omega has {got} numbers; expected {} (3 strikes of 14) or 3 arrays of 14",
        STRIKES * OMEGA_LEN
    )]
    OmegaLength {
        /// Numbers given.
        got: usize,
    },
    /// Not three strikes.
    #[error("omega has {got} strikes, expected {STRIKES}")]
    StrikeCount {
        /// Strikes given.
        got: usize,
    },
    /// A strike of the wrong length.
    #[error("strike {strike} has {got} numbers, expected {OMEGA_LEN}")]
    StrikeLength {
        /// The strike (1-based).
        strike: usize,
        /// Numbers given.
        got: usize,
    },
    /// A start that is no position.
    #[error("start {0:?} is not finite")]
    Start([f64; 2]),
    /// The world refused a strike (its whole chain of causes).
    #[error("strike {strike}: {error:#}")]
    Strike {
        /// The strike (1-based).
        strike: usize,
        /// Why.
        error: anyhow::Error,
    },
}

/// One request.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    /// Seeds the target puck's start.
    seed: u64,
    /// Puts the target puck here instead of where the seed draws it (m): e.g. the held-out
    /// starts of `hockey evaluate --print-heldout-starts`.
    #[serde(default)]
    start: Option<[f64; 2]>,
    /// 42 numbers, or 3 arrays of 14.
    omega: Omega,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Omega {
    Flat(Vec<f64>),
    PerStrike(Vec<Vec<f64>>),
}

impl Omega {
    fn strikes(self) -> Result<Vec<Vec<f64>>, RequestError> {
        let strikes = match self {
            Omega::Flat(v) if v.len() == STRIKES * OMEGA_LEN => {
                v.chunks(OMEGA_LEN).map(<[f64]>::to_vec).collect()
            }
            Omega::Flat(v) => return Err(RequestError::OmegaLength { got: v.len() }),
            Omega::PerStrike(v) => v,
        };
        if strikes.len() != STRIKES {
            return Err(RequestError::StrikeCount { got: strikes.len() });
        }
        if let Some((k, s)) = strikes
            .iter()
            .enumerate()
            .find(|(_, s)| s.len() != OMEGA_LEN)
        {
            return Err(RequestError::StrikeLength {
                strike: k + 1,
                got: s.len(),
            });
        }
        Ok(strikes)
    }
}

/// Evaluates one request line.
pub fn evaluate_line(task: &mut HockeyTask, line: &str) -> Result<Value, RequestError> {
    let request: Request = serde_json::from_str(line)?;
    let strikes = request.omega.strikes()?;
    let mut rng = ChaCha8Rng::seed_from_u64(request.seed);
    let start = match request.start {
        Some(start) if start.iter().all(|v| v.is_finite()) => start,
        Some(start) => return Err(RequestError::Start(start)),
        None => task.episode_start(&mut rng),
    };
    task.start_episode(start);
    let mut strike_rewards = Vec::with_capacity(STRIKES);
    for (k, omega) in strikes.iter().enumerate() {
        let outcome = task.strike(omega).map_err(|error| RequestError::Strike {
            strike: k + 1,
            error,
        })?;
        strike_rewards.push(strike_reward(outcome.min_distance_m));
    }
    let target_final = task.strikes().last().map_or(start, |s| s.target_final_xy_m);
    let zone = task.zone_reward(target_final);
    let total = strike_rewards.iter().sum::<f64>() + f64::from(zone);
    Ok(json!({
        "seed": request.seed,
        "strike_rewards": strike_rewards,
        "zone_reward": zone,
        "reward": total,
        "target_start": start,
        "target_final": target_final,
    }))
}

/// Reads requests from `input` until its end, answering each on `output`.
pub fn evaluate_stream(
    task: &mut HockeyTask,
    input: impl BufRead,
    mut output: impl Write,
) -> std::io::Result<()> {
    for (n, line) in input.lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let answer = evaluate_line(task, &line)
            .unwrap_or_else(|error| json!({ "line": n + 1, "error": error.to_string() }));
        writeln!(output, "{answer}")?;
        output.flush()?;
    }
    Ok(())
}
