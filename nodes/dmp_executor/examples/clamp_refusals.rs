//! How many strikes clamp mode refuses: the demonstration's omega plus N(0, std) noise on all 14
//! values, planned from the rest pose and sent as the executor sends them (`as_sent`), for a few
//! noise levels; prints the refusal counts by reason. An episode is 3 strikes, so an episode is
//! lost with probability 1 - (1 - p)^3 for a strike refusal rate p.
//!
//! `cargo run --release -p dmp_executor --example clamp_refusals [STRIKES]`

use std::collections::BTreeMap;

use dmp_executor::msg::{SendError, as_sent};
use dmp_executor::planner::TRAJECTORY_RATE_HZ;
use dmp_executor::{DmpError, LimitMode, PlannerSettings, StrikePlanner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Strikes per episode of `hockey evaluate`.
const STRIKES_PER_EPISODE: usize = 3;

/// A refusal without its numbers, so that refusals of one cause count together.
fn reason(stage: &str, error: &DmpError, dmp_intervals: usize) -> String {
    match error {
        DmpError::LimitExceeded {
            what,
            sample,
            joint,
            ..
        } => {
            let part = if *sample < dmp_intervals {
                "DMP"
            } else {
                "stop"
            };
            format!("{stage}: {what} of joint {joint} in the {part} segment")
        }
        e => format!("{stage}: {e}"),
    }
}

fn main() -> anyhow::Result<()> {
    let strikes: usize = std::env::args().nth(1).map_or(Ok(3000), |s| s.parse())?;
    let (planner, _) = StrikePlanner::embedded(&PlannerSettings::default())?;
    let demonstration =
        robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION)?;
    let (rest, mean) = (demonstration.start_positions(), demonstration.omega());
    // Sample k of a between-samples acceleration is the interval from k to k + 1.
    let dmp_intervals = (planner.duration() * TRAJECTORY_RATE_HZ).round() as usize;
    for std in [0.3, 0.5, 1.0] {
        let noise = Normal::new(0.0, std)?;
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
        let mut refused_episodes = 0;
        let episodes = strikes.div_ceil(STRIKES_PER_EPISODE);
        for _ in 0..episodes {
            let mut episode_refused = false;
            for _ in 0..STRIKES_PER_EPISODE {
                let omega: Vec<f64> = mean.iter().map(|m| m + noise.sample(&mut rng)).collect();
                let refusal = match planner.plan(&rest, &omega, LimitMode::Clamp) {
                    Err(e) => Some(reason("plan", &e, dmp_intervals)),
                    Ok((planned, _)) => match as_sent(planned, planner.limits()) {
                        Err(SendError::Limits(e)) => Some(reason("as sent", &e, dmp_intervals)),
                        Err(e) => Some(format!("as sent: {e}")),
                        Ok(_) => None,
                    },
                };
                if let Some(refusal) = refusal {
                    *reasons.entry(refusal).or_default() += 1;
                    episode_refused = true;
                }
            }
            refused_episodes += usize::from(episode_refused);
        }
        let refused: usize = reasons.values().sum();
        println!(
            "N(0, {std}): {refused} of {} strikes refused, {refused_episodes} of {episodes} episodes",
            episodes * STRIKES_PER_EPISODE
        );
        for (reason, count) in &reasons {
            println!("  {count:5}  {reason}");
        }
    }
    Ok(())
}
