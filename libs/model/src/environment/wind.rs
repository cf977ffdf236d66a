//! Wind loads (Fossen 2011 eqs. 8.23 and 8.32-8.35, as colav-simulator applies them).

use crate::dynamics::VesselState;
use crate::geometry::rotate_ned_to_body;
use crate::params::VesselParams;
use std::f64::consts::FRAC_PI_2;

/// Wind force and moment on the hull in body axes `[X_n, Y_n, N_nm]`.
///
/// `wind_dir_rad` is the NED direction the wind blows TOWARDS (so `pi/2` pushes the boat East),
/// as vessel.md's `nu_w = R(psi)^T \[V cos b, V sin b, 0\]` implies; it is not the meteorological
/// "from" direction. The relative wind is taken against the velocity over ground `nu`.
///
/// The formula is applied literally over the whole `gamma` range `[-pi, pi]`, as colav-simulator
/// does: its yaw coefficient `C_N = (s_L/L - 0.18 (gamma - pi/2)) C_Y` is therefore not mirror
/// symmetric (wind on the port beam gives a larger moment than on the starboard beam).
pub fn wind_force_body(
    p: &VesselParams,
    state: &VesselState,
    wind_speed_mps: f64,
    wind_dir_rad: f64,
) -> [f64; 3] {
    let w = &p.wind;
    let (sb, cb) = wind_dir_rad.sin_cos();
    let nu_w = rotate_ned_to_body(
        state.heading_rad,
        [wind_speed_mps * cb, wind_speed_mps * sb],
    );
    let u_rw = state.surge_mps - nu_w[0];
    let v_rw = state.sway_mps - nu_w[1];
    let v2 = u_rw * u_rw + v_rw * v_rw;
    if v2 == 0.0 {
        return [0.0; 3];
    }
    // Angle of attack of the relative wind: 0 is head-on, +pi/2 wind from port (blowing to
    // starboard).
    let gamma = -v_rw.atan2(u_rw);
    let area_ratio = w.area_lateral_m2 / w.area_frontal_m2;
    let cd_l_af = if gamma.abs() <= FRAC_PI_2 {
        w.cd_l_af_0
    } else {
        w.cd_l_af_pi
    };
    let cd_l = cd_l_af / area_ratio;
    let s2g = (2.0 * gamma).sin();
    let den = 1.0 - 0.5 * w.delta_cross * (1.0 - cd_l / w.cd_t) * s2g * s2g;
    let c_x = -cd_l * area_ratio * gamma.cos() / den;
    let c_y = w.cd_t * gamma.sin() / den;
    let c_n = (w.s_l_m / p.length_m - 0.18 * (gamma - FRAC_PI_2)) * c_y;
    let q = 0.5 * w.rho_air_kgpm3 * v2;
    [
        q * c_x * w.area_frontal_m2,
        q * c_y * w.area_lateral_m2,
        q * c_n * w.area_lateral_m2 * p.length_m,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn at_rest_north() -> VesselState {
        VesselState::default()
    }

    #[test]
    fn ten_mps_abeam_gives_about_700_n() {
        let p = VesselParams::telemetron();
        // Blowing towards East onto a boat heading North: pushes it to starboard.
        let f = wind_force_body(&p, &at_rest_north(), 10.0, FRAC_PI_2);
        assert!((f[1] - 700.0).abs() < 0.15 * 700.0, "{f:?}");
        assert!(f[1] > 0.0 && f[0].abs() < 1e-9);
        // Centroid of the lateral area aft of midship: the stern goes downwind, the bow turns to
        // port (negative yaw).
        assert!(f[2] < 0.0);
        let port = wind_force_body(&p, &at_rest_north(), 10.0, -FRAC_PI_2);
        assert!((port[1] + f[1]).abs() < 1e-9);
    }

    #[test]
    fn head_and_tail_wind_and_apparent_wind() {
        let p = VesselParams::telemetron();
        // Boat at 10 m/s in still air feels a 10 m/s head wind: drag.
        let moving = VesselState {
            surge_mps: 10.0,
            ..Default::default()
        };
        let drag = wind_force_body(&p, &moving, 0.0, 0.0);
        let head = wind_force_body(&p, &at_rest_north(), 10.0, PI);
        assert!(drag[0] < 0.0 && (drag[0] - head[0]).abs() < 1e-9);
        let expected = -0.5 * 1.225 * 100.0 * 0.55 * p.wind.area_frontal_m2;
        assert!((drag[0] - expected).abs() < 1e-6);
        // Following wind pushes forward, with the astern coefficient.
        let tail = wind_force_body(&p, &at_rest_north(), 10.0, 0.0);
        assert!((tail[0] - 0.5 * 1.225 * 100.0 * 0.60 * p.wind.area_frontal_m2).abs() < 1e-6);
        // Moving with the wind at its speed: no relative wind, no force.
        let with = wind_force_body(&p, &moving, 10.0, 0.0);
        assert_eq!(with, [0.0; 3]);
    }

    #[test]
    fn force_follows_the_heading() {
        let p = VesselParams::telemetron();
        // Heading East, wind towards South: from port to starboard again.
        let s = VesselState {
            heading_rad: FRAC_PI_2,
            ..Default::default()
        };
        let f = wind_force_body(&p, &s, 10.0, PI);
        let g = wind_force_body(&p, &at_rest_north(), 10.0, FRAC_PI_2);
        for i in 0..3 {
            assert!((f[i] - g[i]).abs() < 1e-9);
        }
    }
}
