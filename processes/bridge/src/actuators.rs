//! How the stack's forces map onto the set-points of the command sentences, and back.
//!
//! The controllers output a surge force and a yaw moment; a boat's interfaces take a rudder
//! angle and a propulsion lever. Both maps are linear in the Telemetron's limits
//! ([`VesselParams`]), so the emulator applies exactly the force the bridge was asked for:
//! - rudder \[deg, + starboard\] = `tau_yaw / tau_yaw_max * max_rudder_deg`, clamped;
//! - lever \[%\] = `tau_surge / tau_surge_max * 100` ahead, `tau_surge / |tau_surge_min| * 100`
//!   astern, clamped to +-100.
//!
//! Printed to 0.1 deg and 0.1 %, the round trip is within 0.05 / 35 * 2580 = 3.7 N m and
//! 0.05 % * 13 100 = 6.6 N.

use fairway_model::params::VesselParams;

/// Rudder angle at full yaw moment \[deg\] (the Telemetron's hard-over).
pub const MAX_RUDDER_DEG: f64 = 35.0;

/// The rudder angle for a yaw moment \[deg\].
pub fn rudder_deg_for(p: &VesselParams, tau_yaw_nm: f64) -> f64 {
    (tau_yaw_nm / p.tau_yaw_max_nm * MAX_RUDDER_DEG).clamp(-MAX_RUDDER_DEG, MAX_RUDDER_DEG)
}

/// The yaw moment of a rudder angle \[N m\].
pub fn yaw_moment_for(p: &VesselParams, rudder_deg: f64) -> f64 {
    rudder_deg.clamp(-MAX_RUDDER_DEG, MAX_RUDDER_DEG) / MAX_RUDDER_DEG * p.tau_yaw_max_nm
}

/// The lever demand for a surge force \[%\].
pub fn lever_pct_for(p: &VesselParams, tau_surge_n: f64) -> f64 {
    let pct = if tau_surge_n >= 0.0 {
        tau_surge_n / p.tau_surge_max_n
    } else {
        tau_surge_n / p.tau_surge_min_n.abs()
    } * 100.0;
    pct.clamp(-100.0, 100.0)
}

/// The surge force of a lever demand \[N\].
pub fn surge_force_for(p: &VesselParams, lever_pct: f64) -> f64 {
    let x = lever_pct.clamp(-100.0, 100.0) / 100.0;
    if x >= 0.0 {
        x * p.tau_surge_max_n
    } else {
        x * p.tau_surge_min_n.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_invert_each_other_within_limits() {
        let p = VesselParams::telemetron();
        for tau in [-6550.0, -100.0, 0.0, 4000.0, 13_100.0] {
            assert!((surge_force_for(&p, lever_pct_for(&p, tau)) - tau).abs() < 1e-9);
        }
        for m in [-2580.0, -10.0, 0.0, 1290.0] {
            assert!((yaw_moment_for(&p, rudder_deg_for(&p, m)) - m).abs() < 1e-9);
        }
        assert_eq!(lever_pct_for(&p, 1e6), 100.0);
        assert_eq!(rudder_deg_for(&p, -1e6), -MAX_RUDDER_DEG);
        assert!((rudder_deg_for(&p, 1290.0) - 17.5).abs() < 1e-12);
    }
}
