//! The 3-DOF manoeuvring model (Fossen 2011) of the Telemetron, as pure functions.
//!
//! State `x = \[north_m, east_m, heading_rad, surge_mps, sway_mps, yaw_rate_radps\]`
//! (`eta = \[x, y, psi\]` in NED, `nu = \[u, v, r\]` in body). Kinematics and kinetics:
//!
//! ```text
//! eta' = R(psi) nu
//! M nu' = tau + d - C(nu_r) nu_r - D(nu_r) nu_r + M nu_c'      nu_r = nu - nu_c
//! ```
//!
//! with `M = diag(m, m, I_z)`, `C(nu) nu = \[-m v r, m u r, 0\]`,
//! `D(nu) nu = \[(X_u + X_|u|u |u|) u, (Y_v + Y_|v|v |v|) v, (N_r + N_rrr r^2) r\]`, `tau` the applied
//! force, `d` any further generalised force (wind, waves, an observer's estimate) and `nu_c` the
//! current in body axes. All functions take their inputs as plain arrays and hold nothing, so an
//! NMPC can differentiate them (see also [`state_jacobian`]) and tests can run them twice.
//!
//! **Current.** `nu_c = R(psi)^T \[V_c cos b_c, V_c sin b_c, 0\]` for a current that is constant in
//! NED. Its body-frame derivative `nu_c' = \[r v_c, -r u_c, 0\]` is kept, as in colav-simulator's
//! Telemetron model that the paper ran: without it a boat turning while drifting would leave the
//! water it floats in. With `M` diagonal and equal in surge and sway the Coriolis terms then
//! collapse, `-C(nu_r) nu_r + M nu_c' = -C(nu) nu`, so only the damping sees the relative velocity.
//!
//! ```
//! use fairway_model::dynamics::{rk4_step, steady_surge_speed};
//! use fairway_model::params::VesselParams;
//! let p = VesselParams::telemetron();
//! let mut x = [0.0; 6];
//! for _ in 0..(120.0 / 0.05) as usize {
//!     x = rk4_step(&p, &x, [13_100.0, 0.0, 0.0], [0.0; 3], [0.0; 2], 0.05);
//! }
//! assert!((x[3] - steady_surge_speed(&p, 13_100.0)).abs() < 1e-3);
//! ```

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::geometry::{rotate_ned_to_body, wrap_pi};
use crate::params::VesselParams;

/// Own-ship state: position and heading in NED, velocities in body axes (over ground).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VesselState {
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// Heading, clockwise from North \[rad\].
    pub heading_rad: f64,
    /// Surge (forward) velocity over ground \[m/s\].
    pub surge_mps: f64,
    /// Sway (starboard) velocity over ground \[m/s\].
    pub sway_mps: f64,
    /// Yaw rate, clockwise positive \[rad/s\].
    pub yaw_rate_radps: f64,
}

impl VesselState {
    /// `[north, east, heading, surge, sway, yaw_rate]`.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.north_m,
            self.east_m,
            self.heading_rad,
            self.surge_mps,
            self.sway_mps,
            self.yaw_rate_radps,
        ]
    }

    /// Inverse of [`VesselState::to_array`].
    pub fn from_array(x: [f64; 6]) -> Self {
        Self {
            north_m: x[0],
            east_m: x[1],
            heading_rad: x[2],
            surge_mps: x[3],
            sway_mps: x[4],
            yaw_rate_radps: x[5],
        }
    }

    /// Body velocity `nu = \[u, v, r\]`.
    pub fn nu(&self) -> [f64; 3] {
        [self.surge_mps, self.sway_mps, self.yaw_rate_radps]
    }

    /// Position `[north, east]` \[m\].
    pub fn position(&self) -> [f64; 2] {
        [self.north_m, self.east_m]
    }

    /// One RK4 step of [`rk4_step`]; the returned heading is wrapped to `[-pi, pi)`.
    ///
    /// `tau` is applied as given (saturate it first if it comes from a controller), `d` is any
    /// further body-frame generalised force, `current_ned_mps` the current `[north, east]`.
    pub fn rk4_step(
        &self,
        p: &VesselParams,
        tau: Tau,
        d: Tau,
        current_ned_mps: [f64; 2],
        dt_s: f64,
    ) -> Self {
        let mut x = rk4_step(
            p,
            &self.to_array(),
            tau.to_array(),
            d.to_array(),
            current_ned_mps,
            dt_s,
        );
        x[2] = wrap_pi(x[2]);
        Self::from_array(x)
    }
}

/// Generalised force in body axes: surge force, sway force, yaw moment.
///
/// The actuators give no sway force (the boat is under-actuated), so a control input has
/// `sway_n = 0`; disturbances use all three.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Tau {
    /// Surge force \[N\].
    pub surge_n: f64,
    /// Sway force \[N\].
    pub sway_n: f64,
    /// Yaw moment, clockwise positive \[N m\].
    pub yaw_nm: f64,
}

impl Tau {
    /// A control input: surge force and yaw moment, no sway.
    pub fn control(surge_n: f64, yaw_nm: f64) -> Self {
        Self {
            surge_n,
            sway_n: 0.0,
            yaw_nm,
        }
    }

    /// `[surge, sway, yaw]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.surge_n, self.sway_n, self.yaw_nm]
    }

    /// Inverse of [`Tau::to_array`].
    pub fn from_array(t: [f64; 3]) -> Self {
        Self {
            surge_n: t[0],
            sway_n: t[1],
            yaw_nm: t[2],
        }
    }
}

/// Coriolis and centripetal force `C(nu) nu = \[-m v r, m u r, 0\]`.
pub fn coriolis(p: &VesselParams, nu: [f64; 3]) -> [f64; 3] {
    let m = p.mass_kg;
    [-m * nu[1] * nu[2], m * nu[0] * nu[2], 0.0]
}

/// Damping force `D(nu) nu` (positive coefficients, so it opposes the motion).
pub fn damping(p: &VesselParams, nu: [f64; 3]) -> [f64; 3] {
    let [u, v, r] = nu;
    [
        (p.surge_damping_linear + p.surge_damping_quadratic * u.abs()) * u,
        (p.sway_damping_linear + p.sway_damping_quadratic * v.abs()) * v,
        (p.yaw_damping_linear + p.yaw_damping_cubic * r * r) * r,
    ]
}

/// `C(nu) nu + D(nu) nu`, the left-hand-side velocity terms of the current-free model.
pub fn coriolis_damping(p: &VesselParams, nu: [f64; 3]) -> [f64; 3] {
    (Vector3::from(coriolis(p, nu)) + Vector3::from(damping(p, nu))).into()
}

/// Body-frame derivative of a current that is constant in NED: `nu_c' = \[r v_c, -r u_c, 0\]`.
fn current_body_rate(nu: [f64; 3], nu_c: [f64; 3]) -> [f64; 3] {
    [nu[2] * nu_c[1], -nu[2] * nu_c[0], 0.0]
}

/// Body acceleration `nu'` from `M nu' = tau + d - C(nu_r) nu_r - D(nu_r) nu_r + M nu_c'`.
///
/// `nu` is the velocity over ground, `nu_current_body` the current `[u_c, v_c, r_c]` in body axes
/// (`r_c = 0` for the irrotational current of [`state_derivative`]), `tau` the applied force and
/// `d` further generalised forces, all in body axes. With `nu_current_body = 0` this is the
/// current-free model `M nu' = tau + d - C(nu) nu - D(nu) nu` that the observer and the NMPC use.
pub fn nu_dot(
    p: &VesselParams,
    nu: [f64; 3],
    nu_current_body: [f64; 3],
    tau: [f64; 3],
    d: [f64; 3],
) -> [f64; 3] {
    let nu_r = Vector3::from(nu) - Vector3::from(nu_current_body);
    let cd = Vector3::from(coriolis_damping(p, nu_r.into()));
    let ncd = Vector3::from(current_body_rate(nu, nu_current_body));
    let m = Vector3::from(p.mass_diagonal());
    ((Vector3::from(tau) + Vector3::from(d) - cd).component_div(&m) + ncd).into()
}

/// `x'` for the state `x = \[north, east, psi, u, v, r\]`.
///
/// `tau`, `d` in body axes; `current_ned_mps = \[north, east\]` is rotated into body axes with the
/// state's own heading, so the current stays fixed in NED while the boat turns.
pub fn state_derivative(
    p: &VesselParams,
    x: &[f64; 6],
    tau: [f64; 3],
    d: [f64; 3],
    current_ned_mps: [f64; 2],
) -> [f64; 6] {
    let psi = x[2];
    let (s, c) = psi.sin_cos();
    let nu = [x[3], x[4], x[5]];
    let cb = rotate_ned_to_body(psi, current_ned_mps);
    let a = nu_dot(p, nu, [cb[0], cb[1], 0.0], tau, d);
    [
        c * nu[0] - s * nu[1],
        s * nu[0] + c * nu[1],
        nu[2],
        a[0],
        a[1],
        a[2],
    ]
}

/// Jacobian `A[i][j] = d x'_i / d x_j` of [`state_derivative`] (it does not depend on `tau`, `d`).
///
/// Uses the collapsed form `M nu' = tau + d - C(nu) nu - D(nu_r) nu_r` (see the module docs); the
/// input Jacobian is [`input_jacobian`]. The `|u|` in the quadratic damping has no derivative at
/// 0; the formula takes the continuous one-sided value `X_u + 2 X_|u|u |u|`.
#[allow(non_snake_case)]
pub fn state_jacobian(p: &VesselParams, x: &[f64; 6], current_ned_mps: [f64; 2]) -> [[f64; 6]; 6] {
    let psi = x[2];
    let (s, c) = psi.sin_cos();
    let (u, v, r) = (x[3], x[4], x[5]);
    let [uc, vc] = rotate_ned_to_body(psi, current_ned_mps);
    let (ur, vr) = (u - uc, v - vc);
    let m = p.mass_kg;
    let Iz = p.inertia_z_kgm2;
    let dXdu = p.surge_damping_linear + 2.0 * p.surge_damping_quadratic * ur.abs();
    let dYdv = p.sway_damping_linear + 2.0 * p.sway_damping_quadratic * vr.abs();
    let dNdr = p.yaw_damping_linear + 3.0 * p.yaw_damping_cubic * r * r;
    // d u_c / d psi = v_c and d v_c / d psi = -u_c (the current turns against the boat).
    let mut A = [[0.0; 6]; 6];
    A[0][2] = -u * s - v * c;
    A[0][3] = c;
    A[0][4] = -s;
    A[1][2] = u * c - v * s;
    A[1][3] = s;
    A[1][4] = c;
    A[2][5] = 1.0;
    A[3][2] = dXdu * vc / m;
    A[3][3] = -dXdu / m;
    A[3][4] = r;
    A[3][5] = v;
    A[4][2] = -dYdv * uc / m;
    A[4][3] = -r;
    A[4][4] = -dYdv / m;
    A[4][5] = -u;
    A[5][5] = -dNdr / Iz;
    A
}

/// Input Jacobian `B[i][j] = d x'_i / d tau_j` (equal for `d`): `[0; M^-1]`.
pub fn input_jacobian(p: &VesselParams) -> [[f64; 3]; 6] {
    let mut b = [[0.0; 3]; 6];
    b[3][0] = 1.0 / p.mass_kg;
    b[4][1] = 1.0 / p.mass_kg;
    b[5][2] = 1.0 / p.inertia_z_kgm2;
    b
}

/// One classical Runge-Kutta step of [`state_derivative`] with `tau`, `d` and the current held
/// constant over the step. The heading is not wrapped, so it stays continuous along a horizon.
///
/// RK4 is accurate to millimetres over 30 s at the NMPC's 0.5 s step (tested); explicit Euler needs
/// `dt <= ~0.1 s` (vessel.md).
pub fn rk4_step(
    p: &VesselParams,
    x: &[f64; 6],
    tau: [f64; 3],
    d: [f64; 3],
    current_ned_mps: [f64; 2],
    dt_s: f64,
) -> [f64; 6] {
    let f =
        |s: Vector6<f64>| Vector6::from(state_derivative(p, &s.into(), tau, d, current_ned_mps));
    let x = Vector6::from(*x);
    let k1 = f(x);
    let k2 = f(x + k1 * (0.5 * dt_s));
    let k3 = f(x + k2 * (0.5 * dt_s));
    let k4 = f(x + k3 * dt_s);
    (x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt_s / 6.0)).into()
}

/// Clamps a commanded force to what the actuators can give: surge in
/// `[tau_surge_min_n, tau_surge_max_n]`, yaw in `[-tau_yaw_max_nm, tau_yaw_max_nm]`, sway 0.
///
/// A non-finite component (NaN from a failed solver, say) becomes 0, so the actuator never sees
/// a NaN.
pub fn saturate(p: &VesselParams, tau: Tau) -> Tau {
    let clean = |x: f64| if x.is_finite() { x } else { 0.0 };
    Tau {
        surge_n: clean(tau.surge_n).clamp(p.tau_surge_min_n, p.tau_surge_max_n),
        sway_n: 0.0,
        yaw_nm: clean(tau.yaw_nm).clamp(-p.tau_yaw_max_nm, p.tau_yaw_max_nm),
    }
}

/// The generalised disturbance `tau_d` that makes the current-free model
/// `M nu' + C(nu) nu + D(nu) nu = tau + tau_d` reproduce the plant with current and
/// environmental force `tau_env` (wind + waves).
///
/// `tau_d = tau_env + C(nu) nu + D(nu) nu - C(nu_r) nu_r - D(nu_r) nu_r + M nu_c'`; the last term is
/// the current's body-frame rate (module docs), and for an irrotational current the whole
/// expression equals `tau_env + D(nu) nu - D(nu_r) nu_r`. This is what the disturbance observer
/// estimates and what the recorder compares its estimate against.
pub fn equivalent_disturbance(
    p: &VesselParams,
    nu: [f64; 3],
    nu_current_body: [f64; 3],
    tau_env: [f64; 3],
) -> [f64; 3] {
    let nu_r = [
        nu[0] - nu_current_body[0],
        nu[1] - nu_current_body[1],
        nu[2] - nu_current_body[2],
    ];
    let a = coriolis_damping(p, nu);
    let b = coriolis_damping(p, nu_r);
    let ncd = current_body_rate(nu, nu_current_body);
    let m = p.mass_diagonal();
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = tau_env[i] + a[i] - b[i] + m[i] * ncd[i];
    }
    out
}

/// Steady surge speed for a constant surge force in calm water (`v = r = 0`): the root of
/// `X_u u + X_|u|u |u| u = tau`, with the sign of `tau` \[m/s\].
///
/// 13 100 N gives 9.67 m/s and -6550 N gives -6.78 m/s. Without any damping the speed is
/// unbounded and the result is `+-inf` (or 0 for `tau = 0`).
pub fn steady_surge_speed(p: &VesselParams, tau_surge_n: f64) -> f64 {
    let (a, b) = (p.surge_damping_quadratic, p.surge_damping_linear);
    let t = tau_surge_n.abs();
    let u = if a > 0.0 {
        // Rationalised root of a u^2 + b u - t = 0, exact also for small a.
        2.0 * t / (b + (b * b + 4.0 * a * t).sqrt())
    } else if b > 0.0 {
        t / b
    } else if t > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    u.copysign(tau_surge_n)
}

/// Surge force that holds speed `u` in calm water: `X_u u + X_|u|u |u| u` \[N\] (7 m/s: 6965 N).
pub fn surge_force_for_speed(p: &VesselParams, u_mps: f64) -> f64 {
    (p.surge_damping_linear + p.surge_damping_quadratic * u_mps.abs()) * u_mps
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotate_body_to_ned;

    fn p() -> VesselParams {
        VesselParams::telemetron()
    }

    fn simulate(x0: [f64; 6], tau: [f64; 3], current: [f64; 2], dt: f64, t_end: f64) -> [f64; 6] {
        let p = p();
        let mut x = x0;
        let n = (t_end / dt).round() as usize;
        for _ in 0..n {
            x = rk4_step(&p, &x, tau, [0.0; 3], current, dt);
        }
        x
    }

    #[test]
    fn steady_surge_closed_forms() {
        let p = p();
        let fwd = steady_surge_speed(&p, 13_100.0);
        let rev = steady_surge_speed(&p, -6550.0);
        assert!((fwd - 9.67).abs() < 0.01, "{fwd}");
        assert!((rev + 6.78).abs() < 0.01, "{rev}");
        assert!((surge_force_for_speed(&p, 7.0) - 6965.0).abs() < 1.0);
        assert!((surge_force_for_speed(&p, fwd) - 13_100.0).abs() < 1e-6);
        assert_eq!(steady_surge_speed(&p, 0.0), 0.0);
    }

    #[test]
    fn full_thrust_from_rest_converges_to_9_67() {
        let x = simulate([0.0; 6], [13_100.0, 0.0, 0.0], [0.0; 2], 0.05, 120.0);
        assert!((x[3] - 9.67).abs() < 0.01, "{}", x[3]);
        assert!(x[4].abs() < 1e-12 && x[5].abs() < 1e-12 && x[1].abs() < 1e-9);
    }

    #[test]
    fn yaw_time_constant_is_15_4_s() {
        let p = p();
        assert!((p.inertia_z_kgm2 / p.yaw_damping_linear - 15.4).abs() < 0.05);
        // Small moment, so the cubic term is negligible: r reaches 63.2 % of its final value
        // after one time constant.
        let tau_r = 10.0;
        let r_ss = tau_r / p.yaw_damping_linear;
        let dt = 0.01;
        let mut x = [0.0; 6];
        let mut t = 0.0;
        while x[5] < (1.0 - (-1.0f64).exp()) * r_ss {
            x = rk4_step(&p, &x, [0.0, 0.0, tau_r], [0.0; 3], [0.0; 2], dt);
            t += dt;
        }
        assert!((t - 15.4).abs() < 0.1, "{t}");
    }

    #[test]
    fn steady_yaw_rate_at_full_moment_is_0_787() {
        let p = p();
        let x = simulate(
            [0.0; 6],
            [0.0, 0.0, p.tau_yaw_max_nm],
            [0.0; 2],
            0.05,
            300.0,
        );
        assert!((x[5] - 0.787).abs() < 0.001, "{}", x[5]);
        assert!(x[5] > p.yaw_rate_max_radps);
    }

    #[test]
    fn linearised_surge_time_constant_at_7_mps() {
        let p = p();
        let h = 1e-5;
        let f = |u: f64| nu_dot(&p, [u, 0.0, 0.0], [0.0; 3], [6965.0, 0.0, 0.0], [0.0; 3])[0];
        let slope = (f(7.0 + h) - f(7.0 - h)) / (2.0 * h);
        let t = -1.0 / slope;
        assert!((t - 2.05).abs() < 0.01, "{t}");
    }

    #[test]
    fn current_abeam_gives_600_n_equivalent_side_force() {
        let p = p();
        // Heading North at rest, current 0.5 m/s towards East (to starboard).
        let cb = rotate_ned_to_body(0.0, [0.0, 0.5]);
        let d = equivalent_disturbance(&p, [0.0; 3], [cb[0], cb[1], 0.0], [0.0; 3]);
        assert!((d[1] - 600.0).abs() < 0.15 * 600.0, "{d:?}");
        assert!(d[1] > 0.0 && d[0].abs() < 1e-9 && d[2].abs() < 1e-9);
    }

    #[test]
    fn equivalent_disturbance_reproduces_the_plant() {
        let p = p();
        let nu = [6.3, -0.4, 0.12];
        let nu_c = [-0.3, 0.45, 0.0];
        let tau = [9000.0, 0.0, -1500.0];
        let env = [120.0, -700.0, 350.0];
        let plant = nu_dot(&p, nu, nu_c, tau, env);
        let d = equivalent_disturbance(&p, nu, nu_c, env);
        let model = nu_dot(&p, nu, [0.0; 3], tau, d);
        for i in 0..3 {
            assert!((plant[i] - model[i]).abs() < 1e-12, "{plant:?} {model:?}");
        }
        // Irrotational current: only the damping sees the relative velocity.
        let dn = damping(&p, nu);
        let dr = damping(&p, [nu[0] - nu_c[0], nu[1] - nu_c[1], nu[2]]);
        for i in 0..3 {
            assert!((d[i] - (env[i] + dn[i] - dr[i])).abs() < 1e-9);
        }
    }

    #[test]
    fn a_turning_boat_drifts_with_the_water() {
        // Zero velocity through the water while turning at a constant rate: the boat must move
        // exactly with the current, whatever its heading does.
        let p = p();
        let current = [0.3, -0.4];
        let r = 0.2;
        let tau = [0.0, 0.0, damping(&p, [0.0, 0.0, r])[2]];
        let cb = rotate_ned_to_body(0.0, current);
        let mut x = [0.0, 0.0, 0.0, cb[0], cb[1], r];
        let dt = 0.02;
        let t_end = 60.0;
        for _ in 0..(t_end / dt) as usize {
            x = rk4_step(&p, &x, tau, [0.0; 3], current, dt);
        }
        assert!((x[0] - current[0] * t_end).abs() < 1e-3, "{x:?}");
        assert!((x[1] - current[1] * t_end).abs() < 1e-3, "{x:?}");
        let over_ground = rotate_body_to_ned(x[2], [x[3], x[4]]);
        assert!((over_ground[0] - current[0]).abs() < 1e-6);
        assert!((over_ground[1] - current[1]).abs() < 1e-6);
    }

    #[test]
    fn rk4_matches_a_fine_reference() {
        let x0 = [0.0, 0.0, 0.3, 5.0, 0.2, 0.0];
        let tau = [11_000.0, 0.0, 2000.0];
        let cur = [0.2, 0.5];
        let coarse = simulate(x0, tau, cur, 0.1, 30.0);
        let fine = simulate(x0, tau, cur, 0.001, 30.0);
        let pos_err = (coarse[0] - fine[0]).hypot(coarse[1] - fine[1]);
        assert!(pos_err < 1e-3, "{pos_err}");
        for i in 2..6 {
            assert!(
                (coarse[i] - fine[i]).abs() < 1e-5,
                "{i}: {coarse:?} {fine:?}"
            );
        }
        // The NMPC's 0.5 s step is still accurate to millimetres over 30 s of turning.
        let nmpc = simulate(x0, tau, cur, 0.5, 30.0);
        let nmpc_err = (nmpc[0] - fine[0]).hypot(nmpc[1] - fine[1]);
        println!(
            "rk4 position error after 30 s: dt 0.1 s {pos_err:.2e} m, dt 0.5 s {nmpc_err:.2e} m"
        );
        assert!(nmpc_err < 0.01);
    }

    #[test]
    fn rk4_at_20_ms_is_stable_under_bang_bang_inputs() {
        let p = p();
        let mut x = [0.0; 6];
        let dt = 0.02;
        for k in 0..(600.0 / dt) as usize {
            let t = k as f64 * dt;
            let surge = if ((t / 40.0) as usize).is_multiple_of(2) {
                p.tau_surge_max_n
            } else {
                p.tau_surge_min_n
            };
            let yaw = if ((t / 7.0) as usize).is_multiple_of(2) {
                p.tau_yaw_max_nm
            } else {
                -p.tau_yaw_max_nm
            };
            x = rk4_step(
                &p,
                &x,
                [surge, 0.0, yaw],
                [300.0, -500.0, 200.0],
                [0.5, 0.5],
                dt,
            );
            assert!(x.iter().all(|v| v.is_finite()));
            // Sway reaches ~3 m/s in a full-rudder turn at speed: m u r is ~16 kN with no added
            // mass and only the sway damping to resist it.
            assert!(
                x[3].abs() < 10.5 && x[4].abs() < 6.0 && x[5].abs() < 0.9,
                "{t}: {x:?}"
            );
        }
    }

    #[test]
    fn saturation_clamps_and_removes_sway_and_nan() {
        let p = p();
        let t = saturate(
            &p,
            Tau {
                surge_n: 1e6,
                sway_n: 500.0,
                yaw_nm: -1e6,
            },
        );
        assert_eq!(
            t,
            Tau {
                surge_n: 13_100.0,
                sway_n: 0.0,
                yaw_nm: -2580.0
            }
        );
        let t = saturate(
            &p,
            Tau {
                surge_n: -1e6,
                sway_n: 0.0,
                yaw_nm: 1e6,
            },
        );
        assert_eq!(t, Tau::control(-6550.0, 2580.0));
        let t = saturate(
            &p,
            Tau {
                surge_n: f64::NAN,
                sway_n: 0.0,
                yaw_nm: f64::INFINITY,
            },
        );
        assert_eq!(t, Tau::control(0.0, 0.0));
        let t = saturate(&p, Tau::control(1234.0, -56.0));
        assert_eq!(t, Tau::control(1234.0, -56.0));
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let p = p();
        let x = [10.0, -4.0, 0.7, 6.0, -0.3, 0.15];
        let tau = [8000.0, 0.0, 900.0];
        let d = [100.0, 300.0, -50.0];
        let cur = [0.4, -0.3];
        let a = state_jacobian(&p, &x, cur);
        for j in 0..6 {
            let h = 1e-6;
            let mut xp = x;
            let mut xm = x;
            xp[j] += h;
            xm[j] -= h;
            let fp = state_derivative(&p, &xp, tau, d, cur);
            let fm = state_derivative(&p, &xm, tau, d, cur);
            for i in 0..6 {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - a[i][j]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "A[{i}][{j}] {fd} vs {}",
                    a[i][j]
                );
            }
        }
        let b = input_jacobian(&p);
        let f0 = state_derivative(&p, &x, tau, d, cur);
        let f1 = state_derivative(&p, &x, [tau[0], tau[1], tau[2] + 1.0], d, cur);
        assert!((f1[5] - f0[5] - b[5][2]).abs() < 1e-12);
    }

    #[test]
    fn state_wrapper_round_trips_and_wraps() {
        let p = p();
        let s = VesselState::from_array([1.0, 2.0, 3.1, 4.0, 0.5, 0.6]);
        assert_eq!(VesselState::from_array(s.to_array()), s);
        assert_eq!(s.nu(), [4.0, 0.5, 0.6]);
        assert_eq!(s.position(), [1.0, 2.0]);
        let n = s.rk4_step(&p, Tau::control(0.0, 2580.0), Tau::default(), [0.0; 2], 0.5);
        let raw = rk4_step(
            &p,
            &s.to_array(),
            [0.0, 0.0, 2580.0],
            [0.0; 3],
            [0.0; 2],
            0.5,
        );
        assert!(raw[2] > std::f64::consts::PI);
        assert!((n.heading_rad - wrap_pi(raw[2])).abs() < 1e-12);
        assert_eq!(Tau::from_array([1.0, 2.0, 3.0]).to_array(), [1.0, 2.0, 3.0]);
    }
}
