//! Plain-file outputs of a run: episodes.csv, updates.csv (the learner's health) and learning
//! curves as SVG images.

use anyhow::{Context, Result};
use episode_loop::EpisodeRecord;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Writes one row per episode: `episode,reward,final_reward,step_reward_1..K,option_1..K`, then
/// `extra` columns named by `extra_header` (values per episode from `extra`).
pub fn write_episodes_csv(
    path: &Path,
    records: &[EpisodeRecord],
    extra_header: &[&str],
    extra: impl Fn(&EpisodeRecord) -> Vec<String>,
) -> Result<()> {
    let steps = records.first().map_or(0, |r| r.sample.step_rewards.len());
    let mut out = String::from("episode,reward,final_reward");
    for k in 1..=steps {
        write!(out, ",step_reward_{k}")?;
    }
    for k in 1..=steps {
        write!(out, ",option_{k}")?;
    }
    for h in extra_header {
        write!(out, ",{h}")?;
    }
    out.push('\n');
    for r in records {
        let s = &r.sample;
        write!(out, "{},{},{}", r.episode, s.total_reward(), s.final_reward)?;
        for v in &s.step_rewards {
            write!(out, ",{v}")?;
        }
        for o in &s.options {
            write!(out, ",{o}")?;
        }
        for v in extra(r) {
            write!(out, ",{v}")?;
        }
        out.push('\n');
    }
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// Writes the learner's health report of every update, one row each.
pub fn write_updates_csv(path: &Path, records: &[EpisodeRecord]) -> Result<()> {
    // The model-based learner's runs get the model's health too; the others keep their columns.
    let with_model = records
        .iter()
        .any(|r| r.update.as_ref().is_some_and(|h| h.model.is_some()));
    let mut out = String::from(
        "iteration,episode,samples,applied,kl,entropy,effective_sample_size,exploration,feature_mismatch,dual_value,solver_evaluations,eta,xi,reason",
    );
    if with_model {
        out.push_str(
            ",model_heldout_state_rmse,model_heldout_reward_rmse,model_predictive_std,virtual_episodes,virtual_dropped,virtual_mean_reward,model_reason",
        );
    }
    out.push('\n');
    let join = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.5}"))
            .collect::<Vec<_>>()
            .join(";")
    };
    for r in records {
        if let Some(h) = &r.update {
            write!(
                out,
                "{},{},{},{},{},{},{},{},{:.3e},{:.6},{},{},{},\"{}\"",
                h.iteration,
                r.episode,
                h.samples,
                h.applied,
                join(&h.kl),
                join(&h.entropy),
                join(&h.effective_sample_size),
                join(&h.exploration),
                h.feature_mismatch,
                h.dual_value,
                h.solver_evaluations,
                join(&h.eta),
                join(&h.xi),
                h.reason.clone().unwrap_or_default().replace('"', "'")
            )?;
            if let (true, Some(m)) = (with_model, &h.model) {
                write!(
                    out,
                    ",{},{},{},{},{},{:.5},\"{}\"",
                    join(&m.heldout_state_rmse),
                    join(&m.heldout_reward_rmse),
                    join(&m.predictive_std),
                    m.virtual_episodes,
                    m.virtual_dropped,
                    m.virtual_mean_reward,
                    m.reason.clone().unwrap_or_default().replace('"', "'")
                )?;
            } else if with_model {
                out.push_str(",,,,,,,");
            }
            out.push('\n');
        }
    }
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// A learning curve: mean reward per bin of episodes, with its spread over seeds.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Bin centres (episodes).
    pub episodes: Vec<f64>,
    /// Mean over seeds of the bin's mean reward.
    pub mean: Vec<f64>,
    /// Standard deviation over seeds (0 for one seed).
    pub std: Vec<f64>,
}

impl Curve {
    /// Bins each run's rewards by `bin` episodes and averages the runs (all the same length).
    pub fn from_runs(label: &str, runs: &[Vec<f64>], bin: usize) -> Self {
        let bins = runs.iter().map(Vec::len).min().unwrap_or(0) / bin.max(1);
        let per_run: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| {
                (0..bins)
                    .map(|b| r[b * bin..(b + 1) * bin].iter().sum::<f64>() / bin as f64)
                    .collect()
            })
            .collect();
        let (mut mean, mut std) = (Vec::with_capacity(bins), Vec::with_capacity(bins));
        for b in 0..bins {
            let (m, s) = mean_std(&per_run.iter().map(|r| r[b]).collect::<Vec<_>>());
            mean.push(m);
            std.push(s);
        }
        Self {
            label: label.to_string(),
            episodes: (0..bins)
                .map(|b| (b * bin) as f64 + bin as f64 / 2.0)
                .collect(),
            mean,
            std,
        }
    }
}

/// Mean and (population) standard deviation.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Draws curves (mean line, +-1 std band) into an SVG file.
pub fn plot_learning_curves(
    path: &Path,
    title: &str,
    y_label: &str,
    curves: &[Curve],
) -> Result<()> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let x_max = curves
        .iter()
        .flat_map(|c| c.episodes.last().copied())
        .fold(1.0, f64::max);
    let (mut y_min, mut y_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in curves {
        for (m, s) in c.mean.iter().zip(&c.std) {
            y_min = y_min.min(m - s);
            y_max = y_max.max(m + s);
        }
    }
    if !y_min.is_finite() {
        (y_min, y_max) = (0.0, 1.0);
    }
    let pad = 0.05 * (y_max - y_min).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max * 1.02, (y_min - pad)..(y_max + pad))?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .y_desc(y_label)
        .draw()?;
    let palette = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (i, c) in curves.iter().enumerate() {
        let color = palette[i % palette.len()];
        let band: Vec<(f64, f64)> = c
            .episodes
            .iter()
            .zip(c.mean.iter().zip(&c.std))
            .map(|(x, (m, s))| (*x, m + s))
            .chain(
                c.episodes
                    .iter()
                    .zip(c.mean.iter().zip(&c.std))
                    .rev()
                    .map(|(x, (m, s))| (*x, m - s)),
            )
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.15))))?;
        chart
            .draw_series(LineSeries::new(
                c.episodes.iter().copied().zip(c.mean.iter().copied()),
                color.stroke_width(2),
            ))?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// The puck paths of one strike, in the robot base frame (m).
#[derive(Debug, Clone, Default)]
pub struct StrikePaths {
    /// The control puck's path.
    pub control: Vec<[f64; 2]>,
    /// The target puck's path.
    pub target: Vec<[f64; 2]>,
}

/// A top-down picture of episodes, like the paper's Fig. 2: the reward zones (annuli around the
/// robot base at the origin) and, per strike, both pucks' paths with start and end marks.
/// `episodes` are (title, strikes); they are drawn side by side.
pub fn plot_episodes_top_down(
    path: &Path,
    zones: &[(f64, f64, u32)],
    episodes: &[(String, Vec<StrikePaths>)],
) -> Result<()> {
    let panel = (420u32, 620u32);
    let root = SVGBackend::new(path, (panel.0 * episodes.len().max(1) as u32, panel.1))
        .into_drawing_area();
    root.fill(&WHITE)?;
    let x_max = zones.iter().map(|z| z.1).fold(2.6, f64::max) + 0.2;
    let strike_colors = [
        RGBColor(200, 0, 120),
        RGBColor(0, 110, 200),
        RGBColor(0, 150, 60),
    ];
    for (area, (title, strikes)) in root
        .split_evenly((1, episodes.len().max(1)))
        .iter()
        .zip(episodes)
    {
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(-0.7..0.7, -0.1..x_max)?;
        chart
            .configure_mesh()
            .x_desc("y (m)")
            .y_desc("x (m), distance from the robot")
            .disable_mesh()
            .draw()?;
        // Zones: rings between inner and outer radius, shaded by reward.
        for (inner, outer, reward) in zones {
            let shade = RGBColor(255, 240 - 40 * *reward as u8, 150).mix(0.35);
            let ring: Vec<(f64, f64)> = (0..=60)
                .map(|j| {
                    let a = -0.6 + 1.2 * j as f64 / 60.0;
                    (outer * a.sin(), outer * a.cos())
                })
                .chain((0..=60).rev().map(|j| {
                    let a = -0.6 + 1.2 * j as f64 / 60.0;
                    (inner * a.sin(), inner * a.cos())
                }))
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(ring, shade)))?;
        }
        chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 6, BLACK.filled())))?;
        for (k, strike) in strikes.iter().enumerate() {
            let color = strike_colors[k % strike_colors.len()];
            for (path, filled) in [(&strike.control, false), (&strike.target, true)] {
                let points: Vec<(f64, f64)> = path.iter().map(|p| (p[1], p[0])).collect();
                let style = if filled {
                    color.stroke_width(2)
                } else {
                    color.mix(0.6).stroke_width(1)
                };
                chart.draw_series(LineSeries::new(points.clone(), style))?;
                if let (Some(first), Some(last)) = (points.first(), points.last()) {
                    let mark = if filled {
                        color.filled()
                    } else {
                        color.stroke_width(1)
                    };
                    chart.draw_series([
                        Circle::new(*first, 3, color.mix(0.5)),
                        Circle::new(*last, 5, mark),
                    ])?;
                }
            }
        }
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
