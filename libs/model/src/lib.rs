//! `fairway-model`: the Telemetron's 3-DOF manoeuvring model, its environment, and the paper's
//! baseline guidance and control, as plain data and pure functions.
//!
//! - [`params`]: the vessel parameter set ([`params::VesselParams::telemetron`]).
//! - [`geometry`]: angle wrapping, NED/body rotations, distances, CPA.
//! - [`dynamics`]: `M nu' + C nu + D nu = tau + d` with current, RK4, saturation, the equivalent
//!   disturbance the observer estimates.
//! - [`environment`]: wind, current, waves, Gauss-Markov variation, and a seeded bundle of them.
//! - [`los`]: LOS path following with waypoint switching.
//! - [`pid`]: the feedback-linearising surge-heading PID (FLSH).
//! - [`mrc`]: the minimum-risk condition (no valid command: hold heading, slow, stop).
//!
//! Frames: NED (x North, y East, heading clockwise from North); body (u forward, v starboard,
//! r clockwise). Units are in the names. Nothing here does IPC or reads a clock: time and steps
//! are passed in, random processes are seeded.
//!
//! ```
//! use fairway_model::dynamics::{Tau, VesselState};
//! use fairway_model::los::{LosGuidance, LosParams};
//! use fairway_model::params::VesselParams;
//! use fairway_model::pid::FlshController;
//!
//! let p = VesselParams::telemetron();
//! let mut los = LosGuidance::new(
//!     vec![[0.0, 0.0], [400.0, 0.0], [400.0, 400.0]],
//!     vec![7.0, 7.0, 7.0],
//!     LosParams::default(),
//! )
//! .unwrap();
//! let mut pid = FlshController::default();
//! let mut x = VesselState::default();
//! let dt = 0.05;
//! for _ in 0..(200.0 / dt) as usize {
//!     let g = los.update(x.position(), dt);
//!     let tau = pid.compute(&p, &x, g.course_des_rad, g.speed_des_mps, 0.0, dt);
//!     x = x.rk4_step(&p, tau, Tau::default(), [0.0, 0.0], dt);
//! }
//! assert!(x.east_m > 400.0 && (x.north_m - 400.0).abs() < 5.0);
//! ```

pub mod dynamics;
pub mod environment;
pub mod error;
pub mod geometry;
pub mod los;
pub mod mrc;
pub mod params;
pub mod pid;
pub mod schedule;

pub use error::InvalidParam;
