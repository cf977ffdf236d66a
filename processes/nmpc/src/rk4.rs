//! One RK4 shooting interval of the NMPC's model and its exact Jacobians.
//!
//! The dynamics are `fairway_model::dynamics::state_derivative` with no current (the NMPC's model
//! is current-free; the current's effect arrives through the disturbance `d`), and the
//! continuous-time Jacobians are the model's `state_jacobian` / `input_jacobian`. The discrete
//! Jacobians follow RK4's stages by the chain rule, so they are exact derivatives of the very
//! numbers `fairway_model::dynamics::rk4_step` returns (tested against finite differences):
//!
//! ```text
//! k1 = f(x)                 K1 = J(x)                    L1 = Bc
//! k2 = f(x + h/2 k1)        K2 = J(x2) (I + h/2 K1)      L2 = J(x2) h/2 L1 + Bc
//! k3 = f(x + h/2 k2)        K3 = J(x3) (I + h/2 K2)      L3 = J(x3) h/2 L2 + Bc
//! k4 = f(x + h k3)          K4 = J(x4) (I + h K3)        L4 = J(x4) h L3 + Bc
//! F  = x + h/6 (k1 + 2 k2 + 2 k3 + k4),  dF/dx = I + h/6 (K1 + 2K2 + 2K3 + K4),  dF/dtau likewise
//! ```
// Index loops mirror the math (x_k[i], A[i][j]); iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use fairway_model::dynamics::{input_jacobian, state_derivative, state_jacobian};
use fairway_model::params::VesselParams;

/// State dimension `[x, y, psi, u, v, r]`.
pub const NX: usize = 6;
/// Input dimension `[tau_u, tau_r]`.
pub const NU: usize = 2;

/// No current in the NMPC's model.
const NO_CURRENT: [f64; 2] = [0.0, 0.0];

/// The generalised force `[tau_u, 0, tau_r]` of a control input (under-actuated: no sway).
pub fn tau3(tau: [f64; NU]) -> [f64; 3] {
    [tau[0], 0.0, tau[1]]
}

/// One interval: the next state and the Jacobians with respect to the state and the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// `F(x, tau)`, the state after one RK4 step.
    pub next: [f64; NX],
    /// `dF/dx`.
    pub dx: [[f64; NX]; NX],
    /// `dF/dtau` per newton (`tau = [tau_u, tau_r]` in N, N m).
    pub dtau: [[f64; NU]; NX],
}

fn axpy(x: &[f64; NX], h: f64, k: &[f64; NX]) -> [f64; NX] {
    let mut o = *x;
    for i in 0..NX {
        o[i] += h * k[i];
    }
    o
}

/// `J (I + h K)` for the state sensitivities.
fn stage_dx(j: &[[f64; NX]; NX], h: f64, k: &[[f64; NX]; NX]) -> [[f64; NX]; NX] {
    let mut o = [[0.0; NX]; NX];
    for r in 0..NX {
        for c in 0..NX {
            let mut s = j[r][c];
            for m in 0..NX {
                s += h * j[r][m] * k[m][c];
            }
            o[r][c] = s;
        }
    }
    o
}

/// `J h L + Bc` for the input sensitivities.
fn stage_du(
    j: &[[f64; NX]; NX],
    h: f64,
    l: &[[f64; NU]; NX],
    bc: &[[f64; NU]; NX],
) -> [[f64; NU]; NX] {
    let mut o = *bc;
    for r in 0..NX {
        for c in 0..NU {
            let mut s = 0.0;
            for m in 0..NX {
                s += j[r][m] * l[m][c];
            }
            o[r][c] += h * s;
        }
    }
    o
}

/// The control columns `[tau_u, tau_r]` of the model's input Jacobian.
fn control_jacobian(p: &VesselParams) -> [[f64; NU]; NX] {
    let b = input_jacobian(p);
    let mut o = [[0.0; NU]; NX];
    for r in 0..NX {
        o[r] = [b[r][0], b[r][2]];
    }
    o
}

/// The next state only (line searches, forward simulation); equal to
/// `fairway_model::dynamics::rk4_step` with no current.
pub fn step(p: &VesselParams, x: &[f64; NX], tau: [f64; NU], d: [f64; 3], h: f64) -> [f64; NX] {
    fairway_model::dynamics::rk4_step(p, x, tau3(tau), d, NO_CURRENT, h)
}

/// One RK4 interval of length `h` with its exact Jacobians; `d` is held constant.
pub fn interval(p: &VesselParams, x: &[f64; NX], tau: [f64; NU], d: [f64; 3], h: f64) -> Interval {
    let t = tau3(tau);
    let f = |s: &[f64; NX]| state_derivative(p, s, t, d, NO_CURRENT);
    let jac = |s: &[f64; NX]| state_jacobian(p, s, NO_CURRENT);
    let bc = control_jacobian(p);
    let mut eye = [[0.0; NX]; NX];
    for (i, row) in eye.iter_mut().enumerate() {
        row[i] = 1.0;
    }

    let k1 = f(x);
    let a1 = jac(x);
    let x2 = axpy(x, 0.5 * h, &k1);
    let k2 = f(&x2);
    let a2 = jac(&x2);
    let x3 = axpy(x, 0.5 * h, &k2);
    let k3 = f(&x3);
    let a3 = jac(&x3);
    let x4 = axpy(x, h, &k3);
    let k4 = f(&x4);
    let a4 = jac(&x4);

    let s1 = a1;
    let s2 = stage_dx(&a2, 0.5 * h, &s1);
    let s3 = stage_dx(&a3, 0.5 * h, &s2);
    let s4 = stage_dx(&a4, h, &s3);
    let l1 = bc;
    let l2 = stage_du(&a2, 0.5 * h, &l1, &bc);
    let l3 = stage_du(&a3, 0.5 * h, &l2, &bc);
    let l4 = stage_du(&a4, h, &l3, &bc);

    // The same expression order as `rk4_step`, so `next` is bit-identical to it.
    let mut next = *x;
    let mut dx = eye;
    let mut dtau = [[0.0; NU]; NX];
    for i in 0..NX {
        next[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        for c in 0..NX {
            dx[i][c] += h / 6.0 * (s1[i][c] + 2.0 * s2[i][c] + 2.0 * s3[i][c] + s4[i][c]);
        }
        for c in 0..NU {
            dtau[i][c] = h / 6.0 * (l1[i][c] + 2.0 * l2[i][c] + 2.0 * l3[i][c] + l4[i][c]);
        }
    }
    Interval { next, dx, dtau }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> VesselParams {
        VesselParams::telemetron().with_model_error(1.05)
    }

    /// Central differences of `rk4_step` against the chained Jacobians, at states with every
    /// coupling active (turning, drifting, disturbed), reversing and at rest.
    #[test]
    fn jacobians_match_finite_differences_of_rk4_step() {
        let p = p();
        let cases = [
            (
                [10.0, -4.0, 0.7, 6.0, -0.3, 0.15],
                [8000.0, 900.0],
                [150.0, 500.0, -80.0],
            ),
            (
                [6.9e6, 4.0e5, -3.0, -1.5, 0.4, -0.2],
                [-5000.0, -2500.0],
                [0.0, -300.0, 40.0],
            ),
            ([0.0, 0.0, 0.0, 0.3, 0.0, 0.0], [0.0, 0.0], [0.0; 3]),
        ];
        for (x, tau, d) in cases {
            let h = 0.5;
            let iv = interval(&p, &x, tau, d, h);
            assert_eq!(iv.next, step(&p, &x, tau, d, h), "next state is rk4_step's");
            for j in 0..NX {
                let e = if j < 2 { 1e-3 } else { 1e-6 };
                let mut xp = x;
                let mut xm = x;
                xp[j] += e;
                xm[j] -= e;
                let fp = step(&p, &xp, tau, d, h);
                let fm = step(&p, &xm, tau, d, h);
                for i in 0..NX {
                    let fd = (fp[i] - fm[i]) / (2.0 * e);
                    // Truncation is negligible at these steps; round-off of UTM-sized
                    // positions is not, so it is allowed for explicitly.
                    let roundoff = 4.0 * f64::EPSILON * fp[i].abs() / (2.0 * e);
                    let tol = 1e-6 * (1.0 + fd.abs()) + roundoff;
                    assert!(
                        (fd - iv.dx[i][j]).abs() < tol,
                        "dF{i}/dx{j}: fd {fd} vs {}",
                        iv.dx[i][j]
                    );
                }
            }
            for j in 0..NU {
                let e = 1e-2;
                let mut tp = tau;
                let mut tm = tau;
                tp[j] += e;
                tm[j] -= e;
                let fp = step(&p, &x, tp, d, h);
                let fm = step(&p, &x, tm, d, h);
                for i in 0..NX {
                    let fd = (fp[i] - fm[i]) / (2.0 * e);
                    let roundoff = 4.0 * f64::EPSILON * fp[i].abs() / (2.0 * e);
                    assert!(
                        (fd - iv.dtau[i][j]).abs() < 1e-9 + 1e-6 * fd.abs() + roundoff,
                        "dF{i}/dtau{j}: fd {fd} vs {}",
                        iv.dtau[i][j]
                    );
                }
            }
        }
    }

    /// Without current, position never feeds back and the yaw rate depends on itself alone:
    /// the fast formulation relies on these zeros being exact.
    #[test]
    fn structural_zeros_are_exact() {
        let p = p();
        let iv = interval(
            &p,
            &[5.0, 5.0, 1.0, 5.0, 0.5, 0.1],
            [7000.0, 1000.0],
            [100.0, 400.0, 30.0],
            0.5,
        );
        for i in 2..NX {
            assert_eq!(iv.dx[i][0], 0.0);
            assert_eq!(iv.dx[i][1], 0.0);
        }
        // u, v, r do not depend on psi; r on nothing but r and tau_r; psi not on u, v, tau_u.
        for i in 3..NX {
            assert_eq!(iv.dx[i][2], 0.0);
        }
        assert_eq!(iv.dx[5][3], 0.0);
        assert_eq!(iv.dx[5][4], 0.0);
        assert_eq!(iv.dtau[5][0], 0.0);
        assert_eq!(iv.dx[2][3], 0.0);
        assert_eq!(iv.dx[2][4], 0.0);
        assert_eq!(iv.dtau[2][0], 0.0);
    }
}
