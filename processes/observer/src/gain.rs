//! The observer's gain matrix `T = d mu / d nu` and the coupling factor `sigma` (paper, section
//! "Nonlinear Disturbance Observer"), for a general 3-DOF mass matrix.
//!
//! With `kappa_ij` the entries of `M^-1` and surge decoupled from sway and yaw (a hull that is
//! symmetric port to starboard: `kappa_12 = kappa_13 = kappa_21 = kappa_31 = 0`):
//!
//! ```text
//! sigma = 1 - kappa_23 kappa_32 / (kappa_22 kappa_33)
//!
//!     [ Gamma_1 sigma / kappa_11   0                                      0                          ]
//! T = [ 0                          Gamma_2 / kappa_22                    -Gamma_2 kappa_23 / (kappa_22 kappa_33) ]
//!     [ 0                         -Gamma_3 kappa_32 / (kappa_22 kappa_33)  Gamma_3 / kappa_33         ]
//! ```
//!
//! so that `T M^-1 = diag(Gamma sigma)`: the error `z = tau_d - tau_hat` of a constant disturbance
//! obeys `z' = -diag(Gamma sigma) z`. (Written out, `T = diag(Gamma) sigma M`.) For the
//! Telemetron, `M = diag(m, m, I_z)`, so `sigma = 1` and `T = diag(Gamma_1 m, Gamma_2 m, Gamma_3 I_z)`.
//!
//! ```
//! use fairway_observer::gain::{GainMatrix, Mat3};
//! let m = Mat3::from_diagonal(&[3980.0, 3980.0, 19703.0].into());
//! let g = GainMatrix::new(&m, [0.2; 3]).unwrap();
//! assert_eq!(g.sigma, 1.0);
//! assert!((g.t[(2, 2)] - 3940.6).abs() < 1e-9);
//! ```

use nalgebra::Matrix3;

/// A 3x3 matrix (nalgebra's fixed-size type: no allocation, `Copy`).
pub type Mat3 = Matrix3<f64>;

/// The gain matrix could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainMatrixError {
    /// The mass matrix has a non-finite entry or no inverse.
    #[error("the mass matrix is singular or not finite (det = {det})")]
    Singular {
        /// Its determinant.
        det: f64,
    },
    /// Surge is coupled to sway or yaw in `M^-1`; the paper's `T` assumes it is not.
    #[error("the paper's T needs surge decoupled from sway and yaw; M^-1 has kappa_{row}{col} = {value}")]
    SurgeCoupled {
        /// Row of the coupling entry (1-based, as in the paper).
        row: usize,
        /// Column (1-based).
        col: usize,
        /// Its value.
        value: f64,
    },
    /// `sigma <= 0`: the error dynamics would not decay (impossible for a positive definite M).
    #[error("sigma = {sigma} <= 0: the mass matrix is not positive definite")]
    NonPositiveSigma {
        /// The value found.
        sigma: f64,
    },
}

/// `T`, `sigma` and `M^-1` of one mass matrix and set of gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainMatrix {
    /// `T` \[kg/s, kg m/s, kg m^2/s per axis\].
    pub t: Mat3,
    /// The coupling factor `sigma` (1 for a diagonal `M`).
    pub sigma: f64,
    /// `M^-1`.
    pub m_inv: Mat3,
}

impl GainMatrix {
    /// `T` and `sigma` of the mass matrix `mass` for the gains `[Gamma_1, Gamma_2, Gamma_3]` \[1/s\].
    ///
    /// # Errors
    /// [`GainMatrixError`] when `M` is singular, couples surge to sway or yaw (relative size
    /// above 1e-12), or gives `sigma <= 0`.
    #[allow(non_snake_case)]
    pub fn new(mass: &Mat3, gains_per_s: [f64; 3]) -> Result<Self, GainMatrixError> {
        let K = mass
            .try_inverse()
            .filter(|k| k.iter().all(|x| x.is_finite()))
            .ok_or(GainMatrixError::Singular {
                det: mass.determinant(),
            })?;
        let scale = K.amax();
        for (row, col) in [(0, 1), (0, 2), (1, 0), (2, 0)] {
            if K[(row, col)].abs() > 1e-12 * scale {
                return Err(GainMatrixError::SurgeCoupled {
                    row: row + 1,
                    col: col + 1,
                    value: K[(row, col)],
                });
            }
        }
        let (k11, k22, k23, k32, k33) = (K[(0, 0)], K[(1, 1)], K[(1, 2)], K[(2, 1)], K[(2, 2)]);
        let sigma = 1.0 - k23 * k32 / (k22 * k33);
        if sigma.is_nan() || sigma <= 0.0 {
            return Err(GainMatrixError::NonPositiveSigma { sigma });
        }
        let [g1, g2, g3] = gains_per_s;
        #[rustfmt::skip]
        let T = Mat3::new(
            g1 * sigma / k11, 0.0,                       0.0,
            0.0,              g2 / k22,                  -g2 * k23 / (k22 * k33),
            0.0,              -g3 * k32 / (k22 * k33),   g3 / k33,
        );
        Ok(Self {
            t: T,
            sigma,
            m_inv: K,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        a.iter()
            .zip(b.iter())
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
    }

    fn diag(d: [f64; 3]) -> Mat3 {
        Mat3::from_diagonal(&d.into())
    }

    #[test]
    fn diagonal_mass_gives_the_papers_diagonal_t() {
        let g = GainMatrix::new(&diag([3980.0, 3980.0, 19703.0]), [0.2; 3]).unwrap();
        assert_eq!(g.sigma, 1.0);
        // method.md: diag(796, 796, 3940.6) for Gamma = 0.2.
        assert!(
            close(&g.t, &diag([796.0, 796.0, 3940.6]), 1e-12),
            "{:?}",
            g.t
        );
        let g = GainMatrix::new(&diag([3980.0, 3980.0, 19703.0]), [1.0, 2.0, 3.0]).unwrap();
        assert!(close(&g.t, &diag([3980.0, 7960.0, 59109.0]), 1e-12));
    }

    #[test]
    fn coupled_sway_yaw_gives_error_dynamics_gamma_sigma() {
        // Added mass with sway-yaw coupling (a typical hull: Y_r' = N_v' != 0).
        #[rustfmt::skip]
        let m = Mat3::new(
            4300.0, 0.0, 0.0,
            0.0, 5200.0, 900.0,
            0.0, 900.0, 24000.0,
        );
        let gains = [0.5, 1.0, 2.0];
        let g = GainMatrix::new(&m, gains).unwrap();
        assert!(g.sigma > 0.0 && g.sigma < 1.0, "{}", g.sigma);
        let k = m.try_inverse().unwrap();
        let expected_sigma = 1.0 - k[(1, 2)] * k[(2, 1)] / (k[(1, 1)] * k[(2, 2)]);
        assert!((g.sigma - expected_sigma).abs() < 1e-15);
        // T M^-1 = diag(Gamma sigma): the decoupled error dynamics of the paper.
        let tk = g.t * g.m_inv;
        assert!(
            close(&tk, &diag(gains.map(|x| x * g.sigma)), 1e-12),
            "{tk:?}"
        );
        // And T = diag(Gamma) sigma M.
        let expected = diag(gains.map(|x| x * g.sigma)) * m;
        assert!(close(&g.t, &expected, 1e-12));
    }

    #[test]
    fn surge_coupling_and_singular_mass_are_refused() {
        #[rustfmt::skip]
        let m = Mat3::new(
            4000.0, 100.0, 0.0,
            100.0, 4000.0, 0.0,
            0.0, 0.0, 20000.0,
        );
        assert!(matches!(
            GainMatrix::new(&m, [1.0; 3]),
            Err(GainMatrixError::SurgeCoupled { row: 1, col: 2, .. })
        ));
        assert!(matches!(
            GainMatrix::new(&diag([1.0, 0.0, 1.0]), [1.0; 3]),
            Err(GainMatrixError::Singular { .. })
        ));
        assert!(matches!(
            GainMatrix::new(&diag([1.0, f64::NAN, 1.0]), [1.0; 3]),
            Err(GainMatrixError::Singular { .. })
        ));
    }
}
