//! An in-process closed loop for the bench and the tests: the fairway-model plant at a fine
//! step with a constant disturbance, and a turning, speed-changing reference.
// Index loops mirror the math (x_k[i], A[i][j]); iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use crate::ocp::{OcpInstance, OcpSettings};
use crate::rk4::{tau3, NU, NX};
use crate::solver::{Nmpc, SolveReport};
use fairway_model::dynamics::{equivalent_disturbance, rk4_step, saturate, Tau};
use fairway_model::geometry::{rotate_ned_to_body, wrap_pi};
use fairway_model::params::VesselParams;

/// The simulated vessel and its environment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    /// True parameters.
    pub params: VesselParams,
    /// Integration step \[s\].
    pub dt_s: f64,
    /// Current `[north, east]` [m/s].
    pub current_ned_mps: [f64; 2],
    /// Constant environmental force in body axes `[X, Y, N]`.
    pub force_body: [f64; 3],
    /// State `[x, y, psi, u, v, r]`, heading wrapped.
    pub x: [f64; NX],
}

impl Plant {
    /// The bench's plant: the Telemetron at 50 Hz with 500 N of sway force to port and a
    /// 0.5 m/s current setting east, starting at 6 m/s heading north.
    pub fn bench() -> Self {
        Self {
            params: VesselParams::telemetron(),
            dt_s: 0.02,
            current_ned_mps: [0.0, 0.5],
            force_body: [0.0, -500.0, 0.0],
            x: [0.0, 0.0, 0.0, 6.0, 0.0, 0.0],
        }
    }

    /// Calm water, same start.
    pub fn calm() -> Self {
        Self {
            current_ned_mps: [0.0, 0.0],
            force_body: [0.0; 3],
            ..Self::bench()
        }
    }

    /// The generalised disturbance the current-free model misses right now (what an ideal
    /// observer estimates), for the controller's model `p`.
    pub fn equivalent_disturbance(&self, p: &VesselParams) -> [f64; 3] {
        let cb = rotate_ned_to_body(self.x[2], self.current_ned_mps);
        equivalent_disturbance(
            p,
            [self.x[3], self.x[4], self.x[5]],
            [cb[0], cb[1], 0.0],
            self.force_body,
        )
    }

    /// Integrates `duration_s` under the saturated input `tau`; calls `each` after every step.
    pub fn advance(&mut self, tau: [f64; NU], duration_s: f64, mut each: impl FnMut(&[f64; NX])) {
        let t = saturate(&self.params, Tau::control(tau[0], tau[1]));
        let steps = (duration_s / self.dt_s).round().max(1.0) as usize;
        for _ in 0..steps {
            self.x = rk4_step(
                &self.params,
                &self.x,
                tau3([t.surge_n, t.yaw_nm]),
                self.force_body,
                self.current_ned_mps,
                self.dt_s,
            );
            self.x[2] = wrap_pi(self.x[2]);
            each(&self.x);
        }
    }
}

/// A piecewise-constant reference: `(from_s, heading_deg, surge_mps)`, sorted by time.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule(pub Vec<(f64, f64, f64)>);

impl Schedule {
    /// The bench's reference over 120 s: 0 deg, a 90 deg turn, across +-180 deg, back through
    /// west to north, speeds between 3 and 8 m/s.
    pub fn bench() -> Self {
        Self(vec![
            (0.0, 0.0, 7.0),
            (15.0, 90.0, 7.0),
            (35.0, 175.0, 4.0),
            (50.0, -170.0, 5.0),
            (65.0, -90.0, 8.0),
            (85.0, 0.0, 6.0),
            (100.0, 45.0, 3.0),
        ])
    }

    /// `(heading_rad, surge_mps)` at `t_s`.
    pub fn at(&self, t_s: f64) -> (f64, f64) {
        let mut cur = self.0[0];
        for seg in &self.0 {
            if seg.0 <= t_s {
                cur = *seg;
            }
        }
        (cur.1.to_radians(), cur.2)
    }
}

/// What one closed-loop sample recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t_s: f64,
    /// State at the sample.
    pub x: [f64; NX],
    /// Reference heading and surge.
    pub reference: (f64, f64),
    /// Applied input.
    pub tau: [f64; NU],
    /// The solve.
    pub report: SolveReport,
}

/// Disturbance handed to the NMPC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisturbanceFeed {
    /// The plant's true equivalent disturbance (an ideal observer).
    Ideal,
    /// Zero (the no-observer NMPC).
    Zero,
}

/// Runs `steps` samples of `nmpc` on `plant` tracking `schedule`; `each` sees every sample and
/// the NMPC before the input is applied (the bench solves side problems there), and
/// `fine` every plant step.
pub fn run_closed_loop(
    nmpc: &mut Nmpc,
    plant: &mut Plant,
    schedule: &Schedule,
    feed: DisturbanceFeed,
    steps: usize,
    mut each: impl FnMut(&Sample, &OcpInstance, &Nmpc),
    mut fine: impl FnMut(&[f64; NX]),
) {
    let s: OcpSettings = nmpc.settings().clone();
    for k in 0..steps {
        let t_s = k as f64 * s.dt_s;
        let (psi_des, u_des) = schedule.at(t_s);
        let d = match feed {
            DisturbanceFeed::Ideal => plant.equivalent_disturbance(&s.model),
            DisturbanceFeed::Zero => [0.0; 3],
        };
        let inst = OcpInstance::new(plant.x, psi_des, u_des, 0.0, d);
        let report = nmpc.solve(&inst);
        let tau = nmpc.plan().inputs[0];
        let sample = Sample {
            t_s,
            x: plant.x,
            reference: (psi_des, u_des),
            tau,
            report,
        };
        each(&sample, &inst, nmpc);
        plant.advance(tau, s.dt_s, &mut fine);
    }
}
