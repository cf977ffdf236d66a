//! colav-simulator's feedback-linearising surge-heading PID (FLSH), the paper's baseline.
//!
//! ```text
//! X = (C(nu) nu)_x + (D(nu) nu)_x + m (K_p,u e_u + K_i,u int e_u)          e_u = u_d - u
//! N = I_z (K_p,psi e_psi + K_d,psi (r_d - r) + K_i,psi int e_psi)           e_psi = wrap(psi_d - psi)
//! ```
//!
//! then [`crate::dynamics::saturate`]d. The surge law cancels the model's own Coriolis and damping
//! (so the speed loop is `u' = K_p e_u + K_i int e_u` while unsaturated); the heading law does not
//! cancel the yaw damping, as in method.md section 5. It uses the velocity over ground and knows
//! nothing of the disturbance, which is why it deviates under a side current.
//!
//! Interpretations, where method.md is terse:
//! - "integrators only while |u_err| <= 1 m/s and |psi_err| <= 15 deg": outside those bands the
//!   integral is held (not reset), so it is not wound up by large transients.
//! - "clamped at 2.0 and 50 deg": the integral states themselves, `|int e_u| <= 2.0 m` and
//!   `|int e_psi| <= 50 deg s` (0.873 rad s), so the integral terms stay below `m K_i,u 2` = 796 N
//!   and `I_z K_i,psi 0.873` = 52 N m.
//! - The speed error uses the surge speed `u` (the boat's forward speed through its own axis),
//!   the heading error is wrapped to `[-pi, pi)` so the boat turns the short way.
//!
//! ```
//! use fairway_model::dynamics::{saturate, VesselState};
//! use fairway_model::params::VesselParams;
//! use fairway_model::pid::{FlshController, FlshGains};
//! let p = VesselParams::telemetron();
//! let mut pid = FlshController::new(FlshGains::default());
//! let tau = pid.compute(&p, &VesselState::default(), 0.0, 7.0, 0.0, 0.05);
//! assert_eq!(tau, saturate(&p, tau));
//! ```

use serde::{Deserialize, Serialize};

use crate::dynamics::{coriolis_damping, saturate, Tau, VesselState};
use crate::error::{non_negative, InvalidParam};
use crate::geometry::wrap_pi;
use crate::params::VesselParams;

/// FLSH gains and integrator limits; defaults are the paper's head-on own-ship values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlshGains {
    /// Surge proportional gain `K_p,u` \[1/s\] (default 3.0).
    pub kp_u: f64,
    /// Surge integral gain `K_i,u` \[1/s^2\] (default 0.1).
    pub ki_u: f64,
    /// Heading proportional gain `K_p,psi` \[1/s^2\] (default 3.0).
    pub kp_psi: f64,
    /// Heading derivative gain `K_d,psi` \[1/s\] (default 1.75).
    pub kd_psi: f64,
    /// Heading integral gain `K_i,psi` \[1/s^3\] (default 0.003).
    pub ki_psi: f64,
    /// Speed integrator runs only while `|e_u|` is at most this \[m/s\] (default 1.0).
    pub u_int_band_mps: f64,
    /// Heading integrator runs only while `|e_psi|` is at most this \[rad\] (default 15 deg).
    pub psi_int_band_rad: f64,
    /// Clamp of the speed integral `|int e_u|` \[m\] (default 2.0).
    pub u_int_max_m: f64,
    /// Clamp of the heading integral `|int e_psi|` \[rad s\] (default 50 deg s).
    pub psi_int_max_rad_s: f64,
}

impl Default for FlshGains {
    fn default() -> Self {
        Self {
            kp_u: 3.0,
            ki_u: 0.1,
            kp_psi: 3.0,
            kd_psi: 1.75,
            ki_psi: 0.003,
            u_int_band_mps: 1.0,
            psi_int_band_rad: 15.0_f64.to_radians(),
            u_int_max_m: 2.0,
            psi_int_max_rad_s: 50.0_f64.to_radians(),
        }
    }
}

impl FlshGains {
    /// Checks that every gain and limit is finite and not negative.
    ///
    /// ## Errors
    /// [`InvalidParam`] naming the first offending field.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        non_negative("FlshGains.kp_u", self.kp_u)?;
        non_negative("FlshGains.ki_u", self.ki_u)?;
        non_negative("FlshGains.kp_psi", self.kp_psi)?;
        non_negative("FlshGains.kd_psi", self.kd_psi)?;
        non_negative("FlshGains.ki_psi", self.ki_psi)?;
        non_negative("FlshGains.u_int_band_mps", self.u_int_band_mps)?;
        non_negative("FlshGains.psi_int_band_rad", self.psi_int_band_rad)?;
        non_negative("FlshGains.u_int_max_m", self.u_int_max_m)?;
        non_negative("FlshGains.psi_int_max_rad_s", self.psi_int_max_rad_s)
    }
}

/// The FLSH controller: gains plus its two integrators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlshController {
    gains: FlshGains,
    u_int_m: f64,
    psi_int_rad_s: f64,
}

impl FlshController {
    /// A controller with zero integrators.
    pub fn new(gains: FlshGains) -> Self {
        Self {
            gains,
            u_int_m: 0.0,
            psi_int_rad_s: 0.0,
        }
    }

    /// Zeroes both integrators.
    pub fn reset(&mut self) {
        self.u_int_m = 0.0;
        self.psi_int_rad_s = 0.0;
    }

    /// The gains.
    pub fn gains(&self) -> &FlshGains {
        &self.gains
    }

    /// The integrator states `(int e_u \[m\], int e_psi \[rad s\])`.
    pub fn integrators(&self) -> (f64, f64) {
        (self.u_int_m, self.psi_int_rad_s)
    }

    /// One control step: updates the integrators over `dt_s`, then returns the saturated
    /// `Tau` (sway 0) for the references `psi_des_rad`, `u_des_mps` and feed-forward yaw rate
    /// `r_des_radps` (0 for plain heading keeping).
    pub fn compute(
        &mut self,
        p: &VesselParams,
        state: &VesselState,
        psi_des_rad: f64,
        u_des_mps: f64,
        r_des_radps: f64,
        dt_s: f64,
    ) -> Tau {
        let g = &self.gains;
        let e_u = u_des_mps - state.surge_mps;
        let e_psi = wrap_pi(psi_des_rad - state.heading_rad);
        if e_u.abs() <= g.u_int_band_mps {
            self.u_int_m = (self.u_int_m + e_u * dt_s).clamp(-g.u_int_max_m, g.u_int_max_m);
        }
        if e_psi.abs() <= g.psi_int_band_rad {
            self.psi_int_rad_s = (self.psi_int_rad_s + e_psi * dt_s)
                .clamp(-g.psi_int_max_rad_s, g.psi_int_max_rad_s);
        }
        let cd = coriolis_damping(p, state.nu());
        let surge = cd[0] + p.mass_kg * (g.kp_u * e_u + g.ki_u * self.u_int_m);
        let yaw = p.inertia_z_kgm2
            * (g.kp_psi * e_psi
                + g.kd_psi * (r_des_radps - state.yaw_rate_radps)
                + g.ki_psi * self.psi_int_rad_s);
        saturate(p, Tau::control(surge, yaw))
    }
}

impl Default for FlshController {
    fn default() -> Self {
        Self::new(FlshGains::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn within_limits(p: &VesselParams, t: &Tau) -> bool {
        t.surge_n >= p.tau_surge_min_n
            && t.surge_n <= p.tau_surge_max_n
            && t.yaw_nm.abs() <= p.tau_yaw_max_nm
            && t.sway_n == 0.0
    }

    /// Closed loop at 20 Hz; returns the state after each step.
    fn closed_loop(
        x0: VesselState,
        psi_d: f64,
        u_d: f64,
        t_end: f64,
        current: [f64; 2],
    ) -> Vec<VesselState> {
        let p = VesselParams::telemetron();
        let mut pid = FlshController::default();
        let dt = 0.05;
        let mut x = x0;
        let mut out = Vec::new();
        for _ in 0..(t_end / dt).round() as usize {
            let tau = pid.compute(&p, &x, psi_d, u_d, 0.0, dt);
            assert!(within_limits(&p, &tau), "{tau:?}");
            x = x.rk4_step(&p, tau, Tau::default(), current, dt);
            out.push(x);
        }
        out
    }

    #[test]
    fn reaches_7_mps_from_rest_within_60_s() {
        let traj = closed_loop(VesselState::default(), 0.0, 7.0, 60.0, [0.0; 2]);
        let t_reach = traj
            .iter()
            .position(|s| (s.surge_mps - 7.0).abs() <= 0.1)
            .unwrap() as f64
            * 0.05;
        assert!(t_reach < 60.0);
        // Stays there for the rest of the minute.
        let tail = &traj[(t_reach / 0.05) as usize..];
        assert!(tail.iter().all(|s| (s.surge_mps - 7.0).abs() <= 0.1));
        assert!((traj.last().unwrap().surge_mps - 7.0).abs() < 0.01);
        println!("FLSH surge: within 0.1 m/s of 7 after {t_reach:.2} s");
    }

    #[test]
    fn heading_step_of_90_deg_settles_within_2_deg_in_60_s() {
        let p = VesselParams::telemetron();
        let x0 = VesselState {
            surge_mps: 7.0,
            ..Default::default()
        };
        let traj = closed_loop(x0, FRAC_PI_2, 7.0, 120.0, [0.0; 2]);
        let err = |s: &VesselState| wrap_pi(FRAC_PI_2 - s.heading_rad).abs();
        let last_out = traj
            .iter()
            .rposition(|s| err(s) > 2.0f64.to_radians())
            .unwrap_or(0);
        let t_settle = (last_out + 1) as f64 * 0.05;
        assert!(t_settle <= 60.0, "settled after {t_settle} s");
        let overshoot = traj
            .iter()
            .map(|s| s.heading_rad - FRAC_PI_2)
            .fold(f64::MIN, f64::max)
            .to_degrees();
        let r_peak = traj
            .iter()
            .map(|s| s.yaw_rate_radps.abs())
            .fold(0.0, f64::max);
        println!(
            "FLSH 90 deg step: within 2 deg from {t_settle:.2} s, overshoot {overshoot:.1} deg, \
             peak r {:.1} deg/s (r_max {:.0})",
            r_peak.to_degrees(),
            p.yaw_rate_max_radps.to_degrees()
        );
        assert!(err(traj.last().unwrap()) < 0.1f64.to_radians());
    }

    #[test]
    fn turns_the_short_way_across_the_seam() {
        let x0 = VesselState {
            heading_rad: 175f64.to_radians(),
            surge_mps: 5.0,
            ..Default::default()
        };
        let traj = closed_loop(x0, -170f64.to_radians(), 5.0, 60.0, [0.0; 2]);
        // Short way is clockwise through 180 deg: the yaw rate starts positive.
        assert!(traj[20].yaw_rate_radps > 0.0);
        assert!(wrap_pi(-170f64.to_radians() - traj.last().unwrap().heading_rad).abs() < 0.01);
    }

    #[test]
    fn integrators_respect_bands_clamps_and_reset() {
        let p = VesselParams::telemetron();
        let mut pid = FlshController::default();
        // Large errors: both held at zero.
        pid.compute(&p, &VesselState::default(), 1.0, 7.0, 0.0, 1.0);
        assert_eq!(pid.integrators(), (0.0, 0.0));
        // Small errors, long time: clamped.
        let s = VesselState {
            surge_mps: 6.5,
            heading_rad: -0.1,
            ..Default::default()
        };
        for _ in 0..1000 {
            let tau = pid.compute(&p, &s, 0.0, 7.0, 0.0, 1.0);
            assert!(within_limits(&p, &tau));
        }
        let (iu, ipsi) = pid.integrators();
        assert_eq!(iu, 2.0);
        assert!((ipsi - 50f64.to_radians()).abs() < 1e-12);
        pid.reset();
        assert_eq!(pid.integrators(), (0.0, 0.0));
    }

    #[test]
    fn feedback_linearisation_holds_speed_without_error() {
        // At u = u_d and zero integral the surge force is exactly the damping.
        let p = VesselParams::telemetron();
        let mut pid = FlshController::default();
        let s = VesselState {
            surge_mps: 7.0,
            ..Default::default()
        };
        let tau = pid.compute(&p, &s, 0.0, 7.0, 0.0, 0.05);
        assert!((tau.surge_n - 6965.0).abs() < 1e-9 && tau.yaw_nm == 0.0);
    }

    #[test]
    fn side_current_pushes_the_pid_off_its_course() {
        // Heading control only: under a 0.5 m/s side current the course over ground differs
        // from the heading by the crab angle, which the FLSH does not know about.
        let x0 = VesselState {
            surge_mps: 7.0,
            ..Default::default()
        };
        let traj = closed_loop(x0, 0.0, 7.0, 60.0, [0.0, 0.5]);
        let s = traj.last().unwrap();
        assert!(s.heading_rad.abs() < 0.01);
        assert!(s.east_m > 25.0, "drifted {} m East", s.east_m);
    }
}
