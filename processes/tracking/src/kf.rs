//! A constant-velocity Kalman filter on `x = [N, E, V_N, V_E]` (NED metres, m/s).
//!
//! Model (white-noise acceleration of intensity `q` \[m^2/s^3\], method.md section 7):
//!
//! ```text
//! x_{k+1} = F x_k + w,   F = [[I, dt I], [0, I]],
//! Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]
//! ```
//!
//! Measurements are two-dimensional blocks of the state: the position (radar plots, AIS
//! positions) or the velocity (AIS speed and course turned into a velocity). An AIS report's
//! position and velocity errors are independent, so updating the two blocks one after the other
//! is exactly the joint update with a block-diagonal R, and every update is a 2x2 inversion.
//!
//! nalgebra's fixed-size types (no allocation, `Copy`); the wire's `Track` stays plain arrays.
//! The products keep the order of summation of the hand-written ones they replaced, so the
//! results are bit for bit the same.

use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

/// A 2x2 symmetric matrix `[[a, b], [b, c]]` as `[a, b, c]`.
pub type Sym2 = [f64; 3];

/// The state block a measurement observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// `[N, E]`.
    Position,
    /// `[V_N, V_E]`.
    Velocity,
}

impl Block {
    /// Index of the block's first state.
    fn start(self) -> usize {
        match self {
            Block::Position => 0,
            Block::Velocity => 2,
        }
    }
}

/// Filter state and covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvFilter {
    /// `[N, E, V_N, V_E]` \[m, m, m/s, m/s\].
    pub x: Vector4<f64>,
    /// Covariance.
    pub p: Matrix4<f64>,
}

fn sym2(s: Sym2) -> Matrix2<f64> {
    Matrix2::new(s[0], s[1], s[1], s[2])
}

/// The inverse of a symmetric 2x2 matrix, or `None` when it is singular or not finite.
pub fn inverse2(s: Sym2) -> Option<Sym2> {
    let det = s[0] * s[2] - s[1] * s[1];
    if !(det.is_finite() && det > 1e-300) {
        return None;
    }
    Some([s[2] / det, -s[1] / det, s[0] / det])
}

impl CvFilter {
    /// A filter at `x` with a diagonal covariance `p_diag`.
    pub fn new(x: [f64; 4], p_diag: [f64; 4]) -> Self {
        Self {
            x: x.into(),
            p: Matrix4::from_diagonal(&p_diag.into()),
        }
    }

    /// Predicts `dt_s` ahead with process noise intensity `q` (no-op for `dt_s <= 0`).
    pub fn predict(&mut self, dt_s: f64, q: f64) {
        if dt_s.is_nan() || dt_s <= 0.0 {
            return;
        }
        *self = self.predicted(dt_s, q);
    }

    /// The prediction `dt_s` ahead, leaving `self` as it is.
    pub fn predicted(&self, dt_s: f64, q: f64) -> Self {
        if dt_s.is_nan() || dt_s <= 0.0 {
            return *self;
        }
        let dt = dt_s;
        #[rustfmt::skip]
        let f = Matrix4::new(
            1.0, 0.0, dt, 0.0,
            0.0, 1.0, 0.0, dt,
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
        );
        let (q11, q12, q22) = (q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt);
        #[rustfmt::skip]
        let q = Matrix4::new(
            q11, 0.0, q12, 0.0,
            0.0, q11, 0.0, q12,
            q12, 0.0, q22, 0.0,
            0.0, q12, 0.0, q22,
        );
        Self {
            x: f * self.x,
            p: f * self.p * f.transpose() + q,
        }
    }

    /// Innovation `z - H x` and its covariance `S = H P H^T + R` for a measurement of `block`.
    pub fn innovation(&self, block: Block, z: [f64; 2], r: Sym2) -> ([f64; 2], Sym2) {
        let i = block.start();
        let v = Vector2::from(z) - self.x.fixed_rows::<2>(i);
        let hph = self.p.fixed_view::<2, 2>(i, i);
        let s = (hph + hph.transpose()) * 0.5 + sym2(r);
        (v.into(), [s[(0, 0)], s[(0, 1)], s[(1, 1)]])
    }

    /// Squared Mahalanobis distance of `z` (a measurement of `block` with covariance `r`) from
    /// the filter's prediction; infinite when the innovation covariance is singular.
    pub fn mahalanobis2(&self, block: Block, z: [f64; 2], r: Sym2) -> f64 {
        let (v, s) = self.innovation(block, z, r);
        match inverse2(s) {
            Some(si) => {
                let v = Vector2::from(v);
                v.dot(&(sym2(si) * v))
            }
            None => f64::INFINITY,
        }
    }

    /// The Kalman update with a measurement `z` of `block` with covariance `r`. Returns false
    /// (and changes nothing) when the innovation covariance is singular or the result would not
    /// be finite.
    pub fn update(&mut self, block: Block, z: [f64; 2], r: Sym2) -> bool {
        let i = block.start();
        let (v, s) = self.innovation(block, z, r);
        let Some(si) = inverse2(s) else {
            return false;
        };
        // K = P H^T S^-1 (4x2), with P H^T the block's columns of P.
        let k = self.p.fixed_columns::<2>(i) * sym2(si);
        let x = self.x + k * Vector2::from(v);
        // Joseph form (I - K H) P (I - K H)^T + K R K^T: stays symmetric positive definite.
        let mut a = Matrix4::identity();
        let mut a_block = a.fixed_columns_mut::<2>(i);
        a_block -= k;
        let r = sym2(r);
        let p = a * self.p * a.transpose() + k * (r * k.transpose());
        let p = (p + p.transpose()) * 0.5;
        if !(x.iter().all(|v| v.is_finite()) && p.iter().all(|v| v.is_finite())) {
            return false;
        }
        self.x = x;
        self.p = p;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prediction_moves_the_state_and_adds_the_documented_q() {
        let f = CvFilter::new([0.0, 0.0, 2.0, -1.0], [49.0, 49.0, 0.5, 0.5]);
        let g = f.predicted(2.0, 0.3);
        assert_eq!(g.x, Vector4::new(4.0, -2.0, 2.0, -1.0));
        // P_nn = 49 + dt^2 * 0.5 + q dt^3 / 3
        assert!((g.p[(0, 0)] - (49.0 + 4.0 * 0.5 + 0.3 * 8.0 / 3.0)).abs() < 1e-12);
        // P_n,vn = dt * 0.5 + q dt^2 / 2
        assert!((g.p[(0, 2)] - (2.0 * 0.5 + 0.3 * 2.0)).abs() < 1e-12);
        assert!((g.p[(2, 2)] - (0.5 + 0.3 * 2.0)).abs() < 1e-12);
        assert_eq!(g.p[(0, 1)], 0.0);
        assert_eq!(f.predicted(0.0, 0.3), f);
    }

    #[test]
    fn scalar_update_matches_the_closed_form() {
        // Position variance 49, measurement variance 30: gain 49 / 79.
        let mut f = CvFilter::new([0.0; 4], [49.0, 49.0, 1.0, 1.0]);
        assert!(f.update(Block::Position, [10.0, -5.0], [30.0, 0.0, 30.0]));
        let k = 49.0 / 79.0;
        assert!((f.x[0] - 10.0 * k).abs() < 1e-12);
        assert!((f.x[1] + 5.0 * k).abs() < 1e-12);
        assert!((f.p[(0, 0)] - 49.0 * 30.0 / 79.0).abs() < 1e-9);
        assert_eq!(f.x[2], 0.0, "no correlation yet: the velocity is untouched");
    }

    #[test]
    fn converges_on_a_constant_velocity_target() {
        let mut f = CvFilter::new([0.0, 0.0, 0.0, 0.0], [49.0, 49.0, 100.0, 100.0]);
        // Noise-free plots of a target at (3, -4) m/s from (100, 200).
        for k in 1..=60 {
            f.predict(1.0, 0.2);
            let t = k as f64;
            assert!(f.update(
                Block::Position,
                [100.0 + 3.0 * t, 200.0 - 4.0 * t],
                [30.0, 0.0, 30.0]
            ));
        }
        assert!(
            (f.x[2] - 3.0).abs() < 0.05 && (f.x[3] + 4.0).abs() < 0.05,
            "{:?}",
            f.x
        );
        // Steady state of q = 0.2 against R = 30 at 1 Hz: about 0.9 (m/s)^2.
        assert!(f.p[(2, 2)] < 1.0, "{:?}", f.p);
        let d2 = f.mahalanobis2(Block::Position, [f.x[0] + 100.0, f.x[1]], [30.0, 0.0, 30.0]);
        assert!(d2 > 100.0, "a far plot is far: {d2}");
    }

    #[test]
    fn singular_or_non_finite_updates_are_refused() {
        let mut f = CvFilter::new([0.0; 4], [0.0; 4]);
        let before = f;
        assert!(!f.update(Block::Velocity, [1.0, 1.0], [0.0, 0.0, 0.0]));
        assert!(!f.update(Block::Position, [f64::NAN, 1.0], [1.0, 0.0, 1.0]));
        assert_eq!(f, before);
        assert_eq!(inverse2([1.0, 1.0, 1.0]), None);
    }
}
