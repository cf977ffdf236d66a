//! Angles, frame rotations, distances and closest point of approach.
//!
//! NED convention: a planar point is `[north_m, east_m]`, an angle is measured clockwise from
//! North, body vectors are `[surge, sway]` (forward, starboard).
//!
//! ```
//! use fairway_model::geometry::{rotate_body_to_ned, wrap_pi};
//! use std::f64::consts::FRAC_PI_2;
//! // Heading East, moving forward at 2 m/s: 2 m/s East.
//! let ne = rotate_body_to_ned(FRAC_PI_2, [2.0, 0.0]);
//! assert!(ne[0].abs() < 1e-12 && (ne[1] - 2.0).abs() < 1e-12);
//! assert!((wrap_pi(3.0 * FRAC_PI_2) + FRAC_PI_2).abs() < 1e-12);
//! ```

use std::f64::consts::{PI, TAU};

/// Wraps an angle to `[-pi, pi)`.
pub fn wrap_pi(a_rad: f64) -> f64 {
    let mut w = a_rad - TAU * ((a_rad + PI) / TAU).floor();
    // Rounding in the floor above can land exactly on the open end.
    if w >= PI {
        w -= TAU;
    } else if w < -PI {
        w += TAU;
    }
    w
}

/// Wraps an angle to `[0, 2 pi)`.
pub fn wrap_2pi(a_rad: f64) -> f64 {
    let mut w = a_rad - TAU * (a_rad / TAU).floor();
    if w >= TAU {
        w -= TAU;
    } else if w < 0.0 {
        w += TAU;
    }
    w
}

/// Rotates a body-frame planar vector `[u, v]` (forward, starboard) into NED `[north, east]`.
pub fn rotate_body_to_ned(psi_rad: f64, body: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi_rad.sin_cos();
    [c * body[0] - s * body[1], s * body[0] + c * body[1]]
}

/// Rotates an NED planar vector `[north, east]` into the body frame `[forward, starboard]`.
pub fn rotate_ned_to_body(psi_rad: f64, ned: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi_rad.sin_cos();
    [c * ned[0] + s * ned[1], -s * ned[0] + c * ned[1]]
}

/// Euclidean distance between two planar points \[m\].
pub fn distance_m(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance from `p` to the segment `a`-`b`.
///
/// Returns `(distance, closest_point, t)` with `closest_point = a + t (b - a)`, `t` in `[0, 1]`.
/// A degenerate segment (`a == b`) gives `t = 0`.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2], f64) {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * ab[0], a[1] + t * ab[1]];
    (distance_m(p, c), c, t)
}

/// Closest point of approach under constant velocities (method.md section 9).
///
/// `rel_pos` is the target's position minus own position, `rel_vel` the target's velocity minus
/// own velocity (both NED). Returns `(tcpa_s, dcpa_m)` with `TCPA = -(p . v) / |v|^2` and
/// `DCPA = |p + v TCPA|`.
///
/// TCPA is clamped at `>= 0`: when the pair is already opening (or the relative velocity is
/// zero) the closest approach is now, so `tcpa_s = 0` and `dcpa_m = |rel_pos|`. A negative TCPA
/// would report a CPA in the past, which no caller (risk assessment, scores) wants.
pub fn cpa(rel_pos: [f64; 2], rel_vel: [f64; 2]) -> (f64, f64) {
    let v2 = rel_vel[0] * rel_vel[0] + rel_vel[1] * rel_vel[1];
    // Below 1e-12 (m/s)^2 the pair is relatively at rest; the division would only amplify noise.
    let t = if v2 > 1e-12 {
        (-(rel_pos[0] * rel_vel[0] + rel_pos[1] * rel_vel[1]) / v2).max(0.0)
    } else {
        0.0
    };
    let d = (rel_pos[0] + rel_vel[0] * t).hypot(rel_pos[1] + rel_vel[1] * t);
    (t, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn wrap_ranges() {
        assert_eq!(wrap_pi(PI), -PI);
        assert_eq!(wrap_pi(-PI), -PI);
        assert!((wrap_pi(3.0 * PI) + PI).abs() < 1e-12);
        assert!((wrap_pi(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_pi(-7.0) - (-7.0 + TAU)).abs() < 1e-12);
        for i in -1000..1000 {
            let a = i as f64 * 0.0137 * PI;
            let w = wrap_pi(a);
            assert!((-PI..PI).contains(&w), "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
            let w2 = wrap_2pi(a);
            assert!((0.0..TAU).contains(&w2), "{a} -> {w2}");
        }
        assert_eq!(wrap_2pi(TAU), 0.0);
        assert!((wrap_2pi(-FRAC_PI_2) - 1.5 * PI).abs() < 1e-12);
    }

    #[test]
    fn rotations_are_inverse_and_clockwise() {
        // Heading East: starboard points South.
        let s = rotate_body_to_ned(FRAC_PI_2, [0.0, 1.0]);
        assert!((s[0] + 1.0).abs() < 1e-12 && s[1].abs() < 1e-12);
        let v = [1.3, -0.4];
        for psi in [-2.0, 0.3, 1.0, 3.0] {
            let b = rotate_ned_to_body(psi, rotate_body_to_ned(psi, v));
            assert!((b[0] - v[0]).abs() < 1e-12 && (b[1] - v[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn segment_distance() {
        let (d, c, t) = point_segment_distance([1.0, 5.0], [0.0, 0.0], [10.0, 0.0]);
        assert!((d - 5.0).abs() < 1e-12 && (c[0] - 1.0).abs() < 1e-12 && (t - 0.1).abs() < 1e-12);
        let (d, c, t) = point_segment_distance([-3.0, 4.0], [0.0, 0.0], [10.0, 0.0]);
        assert!((d - 5.0).abs() < 1e-12 && c == [0.0, 0.0] && t == 0.0);
        let (d, _, t) = point_segment_distance([13.0, 4.0], [0.0, 0.0], [10.0, 0.0]);
        assert!((d - 5.0).abs() < 1e-12 && t == 1.0);
        let (d, _, t) = point_segment_distance([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]);
        assert!((d - 5.0).abs() < 1e-12 && t == 0.0);
    }

    #[test]
    fn cpa_cases() {
        // Target 1000 m North, coming South at 5 m/s, passing 100 m East.
        let (t, d) = cpa([1000.0, 100.0], [-5.0, 0.0]);
        assert!((t - 200.0).abs() < 1e-9 && (d - 100.0).abs() < 1e-9);
        // Opening: CPA is now.
        let (t, d) = cpa([1000.0, 100.0], [5.0, 0.0]);
        assert_eq!(t, 0.0);
        assert!((d - distance_m([0.0, 0.0], [1000.0, 100.0])).abs() < 1e-9);
        // Same velocity: CPA is now.
        let (t, d) = cpa([30.0, 40.0], [0.0, 0.0]);
        assert_eq!(t, 0.0);
        assert!((d - 50.0).abs() < 1e-12);
    }
}
