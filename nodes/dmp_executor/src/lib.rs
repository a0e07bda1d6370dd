//! Dynamic movement primitives (DMPs) with goal position and goal velocity, after Kober et al.
//! (2010) as used by Daniel et al. (ICRA 2013) for robot hockey. Plain library: no DDS, no ROS.
//!
//! ```
//! use dmp_executor::{DemonstrationSamples, Dmp, DmpConfig};
//!
//! // A one-joint demonstration: 1.5 s at 100 Hz, ending with a non-zero velocity.
//! let times: Vec<f64> = (0..=150).map(|i| i as f64 / 100.0).collect();
//! let positions = times.iter().map(|t| (1.2 * t).sin()).collect();
//! let imitation = Dmp::imitate(DmpConfig::new(1, 1.0, 1000.0), &DemonstrationSamples::new(times, positions))?;
//!
//! // Strike to a new goal, arriving at 0.9 rad moving at 1.5 rad/s after T = 1 s ...
//! let mut strike = imitation.dmp.rollout(&[0.0], &[0.0], &[0.9], &[1.5])?;
//! assert!((strike.final_position()[0] - 0.9).abs() < 1e-3);
//! assert!((strike.final_velocity()[0] - 1.5).abs() < 1e-2);
//! // ... follow through to rest at no more than 10 rad/s^2, and send 100 Hz points.
//! strike.append_stop(&[10.0])?;
//! let points = strike.resample(100.0)?;
//! assert_eq!(points.final_velocity(), &[0.0]);
//! assert!(points.max_abs_velocity()[0] >= 1.5);
//! # Ok::<(), dmp_executor::DmpError>(())
//! ```
//!
//! # Equations
//!
//! Names as in `docs/hireps.md`, which also has the learner's side. Per joint, with duration `T`
//! and time constant `tau = T`:
//!
//! ```text
//! phase:            tau * x'  = -alpha_x * x,  x(0) = 1        =>  x(t) = exp(-alpha_x t / T)
//! moving goal:      g_m(t)    = g - gdot_f * (T - t)              (g_m(T) = g, g_m' = gdot_f)
//! transformation:   tau * z'  = alpha_z * (beta_z * (g_m - y) + tau * gdot_f - z) + f(x)
//!                   tau * y'  = z
//! forcing term:     f(x)      = x * sum_j psi_j(x) v_j / sum_j psi_j(x)
//! basis:            psi_j(x)  = exp(-h_j (x - c_j)^2),  c_j = exp(-alpha_x t_j / T),
//!                   t_j = j T / (n_basis - 1),  h_j = ln 2 / (c_j - c_{j+1})^2
//! ```
//!
//! `g` (goal) and `gdot_f` (goal velocity) are the 2 x 7 numbers the learner adapts per strike
//! (the paper's `omega`); the shape weights `v` come from one demonstration ([`Dmp::imitate`]) or
//! are set directly ([`Dmp::from_weights`]). Neighbouring basis functions overlap by half
//! (`psi_j(c_{j+1}) = 1/2`). Defaults ([`DmpConfig::default`]): `alpha_z = 25`,
//! `beta_z = alpha_z / 4` (critically damped), `alpha_x = ln 100 = 4.605` so that the phase has
//! decayed to `x(T) = 0.01`, 40 basis functions, 1 kHz.
//!
//! # How a rollout is computed
//!
//! The error `e = y - g_m` obeys the linear system
//! `tau^2 e'' + alpha_z tau e' + alpha_z beta_z e = f(x(t))`, whose input depends on time only (the
//! phase is analytic). So `e` is the response `e_f` to the forcing term from rest plus the free
//! responses `E_1` (from `e = 1, e' = 0`) and `E_2` (from `e = 0, e' = 1`) weighted by the
//! initial offset `e(0) = y_0 - g_m(0)` and `e'(0) = ydot_0 - gdot_f`.
//! Building a [`Dmp`] integrates these responses once on the output grid (classical RK4 with the
//! forcing term evaluated analytically at every stage, sub-stepped to at most 1/100 of the
//! fastest time scale); [`Dmp::rollout`] then evaluates
//! `y = g_m + e_f + e(0) E_1 + e'(0) E_2` and its derivatives per sample, without integrating
//! or allocating beyond the output buffer. The tables agree with the closed-form critically
//! damped solution to < 1e-9 (tested), even at a few Hz.
//!
//! # Accuracy at `T`
//!
//! The DMP does not hit `(g, gdot_f)` exactly. The free responses have decayed only to
//! `(1 + wT) exp(-wT)` with `wT = alpha_z / 2 = 12.5`, so an initial offset `e(0)` leaves
//! `5.0e-5 e(0)` in position and `w^2 T exp(-wT) e(0) = 2.9e-4 e(0) / s` in velocity at
//! `T = 2 s` (plus `7.5e-6 s * e'(0)` and `4.3e-5 e'(0)`). With imitated weights, the error
//! of reproducing the demonstration's own end adds to that, and the offset that counts is the
//! difference from the demonstration's. The tests (`tests/dmp.rs`) check this model to 1e-9
//! and state the outcome. For 7 joints, `T = 2 s` at 1 kHz, and 200 random starts (+-1 rad,
//! +-0.5 rad/s), goals (+-1.5 rad) and goal velocities (+-2 rad/s), that is
//! `|e(0)| <= 6.5 rad`:
//!
//! | weights | worst `\|y(T) - g\|` | worst `\|ydot(T) - gdot_f\|` | asserted |
//! |---|---|---|---|
//! | zero (spring-damper only) | 3.0e-4 rad | 1.8e-3 rad/s | 3.5e-4, 2e-3 |
//! | imitated sum-of-sines strike | 4.4e-4 rad | 2.6e-3 rad/s | 5e-4, 3e-3 |
//!
//! Reproducing that demonstration itself (range about 1.4 rad per joint, 40 basis functions)
//! gives an RMSE of 5.4e-6 of the joint range and ends 1.6e-5 rad and 6.1e-5 rad/s off the
//! demonstration's final state (asserted: RMSE < 1e-4 of the range, 5e-5 rad, 2e-4 rad/s).
//! Replaying it time-scaled from a 3 s, 250 Hz demonstration gives an RMSE of 1.1e-5.
//!
//! # Post-processing
//!
//! [`Trajectory`] stores one sample after the other, each as the positions, velocities and
//! accelerations of all joints (the content of a ROS `JointTrajectory` point), with
//! final-state accessors, per-joint maxima, [`Trajectory::resample`] for the arm driver's rate
//! and [`Trajectory::append_stop`] to bring a strike that ends moving to rest.
//!
//! # The executor
//!
//! [`StrikePlanner`] is the one strike planner (demonstration DMP, joint limits, stop segment)
//! of both the in-process run and the node; [`msg`] turns its trajectories into
//! `trajectory_msgs/JointTrajectory` and rounds times as the wire does; [`node`] is the
//! `dmp_executor` node's logic without DDS, and `ros` (feature `ros`) its DDS runner. Feature
//! `assets` reads a URDF and a demonstration CSV into a planner (with the robot_model crate's
//! parsers).

#[cfg(feature = "assets")]
mod assets;
mod basis;
mod check;
mod config;
mod dmp;
mod error;
mod imitation;
mod limits;
pub mod msg;
pub mod node;
pub mod planner;
#[cfg(feature = "ros")]
pub mod ros;
pub mod safety;
mod tracking;
mod trajectory;

#[cfg(feature = "assets")]
pub use assets::{AssetError, demonstration_samples};

pub use config::{DmpConfig, MAX_BASIS, MAX_JOINTS, MAX_SAMPLES};
pub use dmp::Dmp;
pub use error::DmpError;
pub use imitation::{BoundaryConditions, DemonstrationSamples, Imitation};
pub use limits::{LimitHit, LimitMode, LimitReport, MotionLimits};
pub use planner::{PlannerSettings, StrikePlanner};
pub use safety::{LatchError, SafetyLatch};
pub use trajectory::{Trajectory, TrajectoryPoint};
