//! Line-of-sight path following (Fossen 2003; colav-simulator's LOS with method.md's values).
//!
//! For the active leg from waypoint `k` to `k + 1` with bearing `a_k`:
//!
//! ```text
//! e     = -(x - x_k) sin(a_k) + (y - y_k) cos(a_k)         cross-track, + when right of the leg
//! s     =  (x - x_k) cos(a_k) + (y - y_k) sin(a_k)         along-track from waypoint k
//! chi_d = a_k + atan(-(K_p e + K_i int e)),   K_p = 1/Delta
//! ```
//!
//! The leg switches when the boat is within `R_a` of waypoint `k + 1`, or has passed it: the
//! angle between the leg and the line from the boat to waypoint `k + 1` exceeds the pass angle
//! (80 deg), i.e. the waypoint is abeam or behind. Several legs can switch in one update. As in
//! colav-simulator, a boat far off to the side (offset above `tan(80 deg)`, about 5.7 times the
//! distance still to go along the leg) also counts as having passed.
//!
//! ```
//! use fairway_model::los::{LosGuidance, LosParams};
//! let mut los = LosGuidance::new(
//!     vec![[0.0, 0.0], [1000.0, 0.0]],
//!     vec![7.0, 7.0],
//!     LosParams::default(),
//! )
//! .unwrap();
//! let out = los.update([100.0, 20.0], 0.1); // 20 m East of a North-going leg
//! assert!(out.cross_track_m > 0.0 && out.course_des_rad < 0.0);
//! ```

use serde::{Deserialize, Serialize};
use std::fmt;

use crate::error::{non_negative, positive, InvalidParam};
use crate::geometry::wrap_pi;

/// LOS parameters. Defaults: method.md's `Delta = 66.7 m` (the head-on scenario uses 41.7 m),
/// `R_a = 15 m`, pass angle 80 deg, no integral action.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LosParams {
    /// Lookahead distance `Delta`; `K_p = 1/Delta` \[m\].
    pub lookahead_m: f64,
    /// Integral gain `K_i` \[1/(m s)\] (default 0).
    pub k_i: f64,
    /// Clamp of the cross-track integral `|int e|` (anti-windup) \[m s\] (default 1000).
    pub cross_track_int_max_m_s: f64,
    /// The integral only runs while `|e|` is below this (default 50, colav-simulator's) \[m\].
    pub cross_track_int_threshold_m: f64,
    /// Acceptance radius `R_a` \[m\].
    pub acceptance_radius_m: f64,
    /// Pass angle of the passed-waypoint test \[rad\] (default 80 deg).
    pub pass_angle_rad: f64,
}

impl Default for LosParams {
    fn default() -> Self {
        Self {
            lookahead_m: 66.7,
            k_i: 0.0,
            cross_track_int_max_m_s: 1000.0,
            cross_track_int_threshold_m: 50.0,
            acceptance_radius_m: 15.0,
            pass_angle_rad: 80.0_f64.to_radians(),
        }
    }
}

impl LosParams {
    /// Checks signs.
    ///
    /// ## Errors
    /// [`InvalidParam`] for a lookahead `<= 0`, negative gains, clamps or radius, or a pass angle
    /// outside `(0, pi]`.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        positive("LosParams.lookahead_m", self.lookahead_m)?;
        non_negative("LosParams.k_i", self.k_i)?;
        non_negative(
            "LosParams.cross_track_int_max_m_s",
            self.cross_track_int_max_m_s,
        )?;
        non_negative(
            "LosParams.cross_track_int_threshold_m",
            self.cross_track_int_threshold_m,
        )?;
        non_negative("LosParams.acceptance_radius_m", self.acceptance_radius_m)?;
        positive("LosParams.pass_angle_rad", self.pass_angle_rad)?;
        if self.pass_angle_rad > std::f64::consts::PI {
            return Err(InvalidParam::new(
                "LosParams.pass_angle_rad",
                "<= pi",
                self.pass_angle_rad,
            ));
        }
        Ok(())
    }
}

/// Why [`LosGuidance::new`] refused a path.
#[derive(Debug, Clone, PartialEq)]
pub enum LosNewError {
    /// Fewer than two waypoints: there is no leg.
    TooFewWaypoints(usize),
    /// `speeds` must have one entry per waypoint.
    SpeedCountMismatch {
        /// Number of waypoints.
        waypoints: usize,
        /// Number of speeds.
        speeds: usize,
    },
    /// A waypoint or speed is NaN or infinite.
    NonFinite {
        /// Index into the waypoints or speeds.
        index: usize,
    },
    /// Waypoints `index` and `index + 1` coincide, so the leg has no bearing.
    ZeroLengthLeg {
        /// Index of the leg's first waypoint.
        index: usize,
    },
    /// The parameters failed [`LosParams::validate`].
    InvalidParams(InvalidParam),
}

impl fmt::Display for LosNewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewWaypoints(n) => write!(f, "need at least 2 waypoints, got {n}"),
            Self::SpeedCountMismatch { waypoints, speeds } => {
                write!(
                    f,
                    "{speeds} speeds for {waypoints} waypoints (need one each)"
                )
            }
            Self::NonFinite { index } => write!(f, "waypoint or speed {index} is not finite"),
            Self::ZeroLengthLeg { index } => {
                write!(f, "waypoints {index} and {} coincide", index + 1)
            }
            Self::InvalidParams(e) => write!(f, "invalid LOS parameters: {e}"),
        }
    }
}

impl std::error::Error for LosNewError {}

/// One LOS update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LosOutput {
    /// Desired course `chi_d`, wrapped to `[-pi, pi)` \[rad\]. The paper feeds it to the heading
    /// controller as `psi_LOS`.
    pub course_des_rad: f64,
    /// Signed cross-track error `e`, positive when the boat is to the right (starboard side) of
    /// the leg's direction \[m\].
    pub cross_track_m: f64,
    /// Along-track distance from the leg's first waypoint \[m\] (beyond the leg's length once past).
    pub along_track_m: f64,
    /// Index `k` of the active leg, from `waypoints\[k\]` to `waypoints\[k + 1\]`; stays at the last
    /// leg after the end.
    pub active_leg: usize,
    /// Speed of the active leg, `speeds\[k + 1\]` \[m/s\].
    pub speed_des_mps: f64,
    /// The last waypoint has been reached or passed.
    pub finished: bool,
}

/// LOS guidance along a waypoint path, with its leg counter and cross-track integral.
#[derive(Debug, Clone)]
pub struct LosGuidance {
    waypoints: Vec<[f64; 2]>,
    speeds: Vec<f64>,
    params: LosParams,
    leg: usize,
    finished: bool,
    e_int_m_s: f64,
}

impl LosGuidance {
    /// A path through `waypoints` (`[north, east]`, starting at the first one; pass the start
    /// position first if the boat should begin there). `speeds\[i\]` is the speed for the leg that
    /// ends at waypoint `i`, so `speeds\[0\]` is not used.
    ///
    /// ## Errors
    /// [`LosNewError`] for fewer than two waypoints, a speed count that differs from the waypoint
    /// count, non-finite values, coinciding consecutive waypoints or invalid parameters.
    pub fn new(
        waypoints: Vec<[f64; 2]>,
        speeds: Vec<f64>,
        params: LosParams,
    ) -> Result<Self, LosNewError> {
        params.validate().map_err(LosNewError::InvalidParams)?;
        if waypoints.len() < 2 {
            return Err(LosNewError::TooFewWaypoints(waypoints.len()));
        }
        if speeds.len() != waypoints.len() {
            return Err(LosNewError::SpeedCountMismatch {
                waypoints: waypoints.len(),
                speeds: speeds.len(),
            });
        }
        for (i, (w, s)) in waypoints.iter().zip(&speeds).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && s.is_finite()) {
                return Err(LosNewError::NonFinite { index: i });
            }
        }
        for (i, w) in waypoints.windows(2).enumerate() {
            if (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) < 1e-6 {
                return Err(LosNewError::ZeroLengthLeg { index: i });
            }
        }
        Ok(Self {
            waypoints,
            speeds,
            params,
            leg: 0,
            finished: false,
            e_int_m_s: 0.0,
        })
    }

    /// Starts the path again from the first leg with a zero integral.
    pub fn reset(&mut self) {
        self.leg = 0;
        self.finished = false;
        self.e_int_m_s = 0.0;
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[[f64; 2]] {
        &self.waypoints
    }

    /// The parameters.
    pub fn params(&self) -> &LosParams {
        &self.params
    }

    /// Index of the active leg.
    pub fn active_leg(&self) -> usize {
        self.leg
    }

    /// The cross-track integral `int e dt` \[m s\].
    pub fn cross_track_integral_m_s(&self) -> f64 {
        self.e_int_m_s
    }

    fn leg_bearing(&self, k: usize) -> f64 {
        let (a, b) = (self.waypoints[k], self.waypoints[k + 1]);
        (b[1] - a[1]).atan2(b[0] - a[0])
    }

    /// Within `R_a` of the leg's end, or the end is more than the pass angle off the leg's
    /// direction as seen from the boat.
    fn leg_done(&self, k: usize, pos: [f64; 2]) -> bool {
        let end = self.waypoints[k + 1];
        let to_end = [end[0] - pos[0], end[1] - pos[1]];
        let dist = to_end[0].hypot(to_end[1]);
        if dist <= self.params.acceptance_radius_m {
            return true;
        }
        let a = self.leg_bearing(k);
        let cos_angle = (to_end[0] * a.cos() + to_end[1] * a.sin()) / dist;
        cos_angle < self.params.pass_angle_rad.cos()
    }

    /// Updates the leg and the integral for the boat at `pos = \[north, east\]` and returns the
    /// references. `dt_s` is the time since the previous update (for the integral).
    ///
    /// After the last waypoint the boat keeps following the last leg's line extended beyond its
    /// end (so the course stays the last leg's bearing once on the line) and `finished` is set;
    /// stopping is the caller's decision.
    pub fn update(&mut self, pos: [f64; 2], dt_s: f64) -> LosOutput {
        let last = self.waypoints.len() - 2;
        while !self.finished && self.leg_done(self.leg, pos) {
            if self.leg == last {
                self.finished = true;
            } else {
                self.leg += 1;
            }
        }
        let k = self.leg;
        let a = self.leg_bearing(k);
        let (s, c) = a.sin_cos();
        let start = self.waypoints[k];
        let (dx, dy) = (pos[0] - start[0], pos[1] - start[1]);
        let e = -dx * s + dy * c;
        let along = dx * c + dy * s;
        let p = &self.params;
        if p.k_i > 0.0 && e.abs() <= p.cross_track_int_threshold_m {
            self.e_int_m_s = (self.e_int_m_s + e * dt_s)
                .clamp(-p.cross_track_int_max_m_s, p.cross_track_int_max_m_s);
        }
        let chi_d = a + (-(e / p.lookahead_m + p.k_i * self.e_int_m_s)).atan();
        LosOutput {
            course_des_rad: wrap_pi(chi_d),
            cross_track_m: e,
            along_track_m: along,
            active_leg: k,
            speed_des_mps: self.speeds[k + 1],
            finished: self.finished,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn north_then_east() -> LosGuidance {
        LosGuidance::new(
            vec![[0.0, 0.0], [500.0, 0.0], [500.0, 500.0]],
            vec![0.0, 7.0, 5.0],
            LosParams::default(),
        )
        .unwrap()
    }

    #[test]
    fn cross_track_sign_and_course_back_to_the_path() {
        let mut los = north_then_east();
        let east = los.update([100.0, 20.0], 0.1);
        assert!((east.cross_track_m - 20.0).abs() < 1e-12);
        assert!((east.along_track_m - 100.0).abs() < 1e-12);
        let expected = (-20.0f64 / 66.7).atan();
        assert!((east.course_des_rad - expected).abs() < 1e-12);
        assert!(east.course_des_rad < 0.0, "points West, back to the path");
        let west = los.update([100.0, -20.0], 0.1);
        assert!(west.cross_track_m < 0.0 && west.course_des_rad > 0.0);
        let on = los.update([200.0, 0.0], 0.1);
        assert_eq!(on.course_des_rad, 0.0);
        assert_eq!(
            (on.active_leg, on.speed_des_mps, on.finished),
            (0, 7.0, false)
        );
        // Far off the path the course approaches perpendicular (1 km off, still short of the
        // pass angle).
        let far = los.update([200.0, 1000.0], 0.1);
        assert_eq!(far.active_leg, 0);
        assert!((far.course_des_rad + FRAC_PI_2).abs() < 0.07);
    }

    #[test]
    fn switches_by_acceptance_radius() {
        let mut los = north_then_east();
        assert_eq!(los.update([480.0, 0.0], 0.1).active_leg, 0);
        let o = los.update([486.0, 0.0], 0.1);
        assert_eq!((o.active_leg, o.speed_des_mps), (1, 5.0));
        // Now on the East-going leg and 14 m South of it, its right side: e = +14, and the
        // course turns from East towards North.
        assert!((o.cross_track_m - 14.0).abs() < 1e-9);
        assert!(o.course_des_rad < FRAC_PI_2 && o.course_des_rad > 0.0);
    }

    #[test]
    fn switches_when_the_waypoint_is_passed() {
        let mut los = north_then_east();
        // 40 m to the side, still short of the waypoint: no switch.
        assert_eq!(los.update([480.0, -40.0], 0.1).active_leg, 0);
        // Abeam of the waypoint, 40 m away (outside R_a): 90 deg > 80 deg, passed.
        let o = los.update([500.0, -40.0], 0.1);
        assert_eq!(o.active_leg, 1);
        // The boundary: just under 80 deg is not passed.
        let mut los = north_then_east();
        let y = 40.0;
        let x_short = 500.0 - y / (79.0f64.to_radians()).tan();
        assert_eq!(los.update([x_short, -y], 0.1).active_leg, 0);
        let x_past = 500.0 - y / (81.0f64.to_radians()).tan();
        assert_eq!(los.update([x_past, -y], 0.1).active_leg, 1);
    }

    #[test]
    fn finishes_and_keeps_the_last_bearing() {
        let mut los = north_then_east();
        // A jump past both waypoints switches both legs in one update.
        let o = los.update([500.0, 600.0], 0.1);
        assert!(o.finished && o.active_leg == 1);
        assert!((o.course_des_rad - FRAC_PI_2).abs() < 1e-12);
        assert_eq!(o.speed_des_mps, 5.0);
        // 10 m North (left) of the extended last leg: steer back to starboard of East.
        let o = los.update([510.0, 700.0], 0.1);
        assert!((o.cross_track_m + 10.0).abs() < 1e-9 && (o.along_track_m - 700.0).abs() < 1e-9);
        assert!(o.finished && o.course_des_rad > FRAC_PI_2 && o.course_des_rad < PI);
        los.reset();
        assert_eq!(los.update([10.0, 0.0], 0.1).active_leg, 0);
    }

    #[test]
    fn integral_action_with_anti_windup() {
        let params = LosParams {
            k_i: 1e-4,
            cross_track_int_max_m_s: 100.0,
            ..Default::default()
        };
        let mut los =
            LosGuidance::new(vec![[0.0, 0.0], [1e4, 0.0]], vec![7.0, 7.0], params).unwrap();
        for _ in 0..1000 {
            los.update([100.0, 10.0], 1.0);
        }
        assert_eq!(los.cross_track_integral_m_s(), 100.0);
        let o = los.update([100.0, 10.0], 1.0);
        let expected = (-(10.0 / 66.7 + 1e-4 * 100.0f64)).atan();
        assert!((o.course_des_rad - expected).abs() < 1e-12);
        // Beyond the threshold the integral holds.
        los.update([100.0, -80.0], 1.0);
        assert_eq!(los.cross_track_integral_m_s(), 100.0);
    }

    #[test]
    fn bearing_wraps_for_a_south_west_leg() {
        let mut los = LosGuidance::new(
            vec![[0.0, 0.0], [-100.0, -1.0]],
            vec![3.0, 3.0],
            LosParams::default(),
        )
        .unwrap();
        let o = los.update([-10.0, 5.0], 0.1);
        assert!((-PI..PI).contains(&o.course_des_rad));
        // East of a South-going leg is its left side: e < 0, and the course turns from the
        // leg's bearing (about -179.4 deg) towards West, back onto the line.
        let a = (-1.0f64).atan2(-100.0);
        assert!(o.cross_track_m < 0.0);
        assert!(o.course_des_rad > a && o.course_des_rad < -FRAC_PI_2);
    }

    #[test]
    fn rejects_bad_paths() {
        let p = LosParams::default();
        assert_eq!(
            LosGuidance::new(vec![[0.0, 0.0]], vec![1.0], p).unwrap_err(),
            LosNewError::TooFewWaypoints(1)
        );
        assert!(matches!(
            LosGuidance::new(vec![[0.0, 0.0], [1.0, 0.0]], vec![1.0], p),
            Err(LosNewError::SpeedCountMismatch { .. })
        ));
        assert_eq!(
            LosGuidance::new(vec![[0.0, 0.0], [0.0, 0.0]], vec![1.0, 1.0], p).unwrap_err(),
            LosNewError::ZeroLengthLeg { index: 0 }
        );
        assert_eq!(
            LosGuidance::new(vec![[0.0, f64::NAN], [1.0, 0.0]], vec![1.0, 1.0], p).unwrap_err(),
            LosNewError::NonFinite { index: 0 }
        );
        let bad = LosParams {
            lookahead_m: 0.0,
            ..p
        };
        assert!(matches!(
            LosGuidance::new(vec![[0.0, 0.0], [1.0, 0.0]], vec![1.0, 1.0], bad),
            Err(LosNewError::InvalidParams(_))
        ));
    }
}
