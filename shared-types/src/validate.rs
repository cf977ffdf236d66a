//! Plausibility of received samples: one check per wire type, used by every consumer.
//!
//! A sample that fails [`Validate::check`] is malformed: the consumer counts it, logs the field
//! and skips it (never a panic, never silently used). The limits are physical, far outside what
//! a surface vessel of this size meets, so they only catch corrupt data: NaN, infinities,
//! positions of 1e300, counts beyond a list's capacity.

use crate::{
    AisReports, AppliedForces, BodyForce, ControlCommand, DisturbanceEstimate, GroundingPoints,
    GuidanceReference, RadarScan, TrackList, VesselStateSample, MAX_AIS_REPORTS,
    MAX_GROUNDING_POINTS, MAX_RADAR_DETECTIONS, MAX_TRACKS,
};

/// Largest accepted position coordinate \[m\] (UTM northings are below 1e7).
pub const MAX_POSITION_M: f64 = 1e8;
/// Largest accepted speed \[m/s\].
pub const MAX_SPEED_MPS: f64 = 100.0;
/// Largest accepted angle magnitude \[rad\] (plans carry unwrapped headings).
pub const MAX_ANGLE_RAD: f64 = 1e3;
/// Largest accepted yaw rate \[rad/s\].
pub const MAX_YAW_RATE_RADPS: f64 = 10.0;
/// Largest accepted force or moment \[N\], \[N m\].
pub const MAX_FORCE_N: f64 = 1e7;
/// Largest accepted distance \[m\] other than the "none" marker `f64::MAX`.
pub const MAX_DISTANCE_M: f64 = 1e8;

/// Why a sample was rejected: the first field out of its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InvalidField(pub &'static str);

impl core::fmt::Display for InvalidField {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} is not finite or out of range", self.0)
    }
}

/// A received sample's plausibility check.
pub trait Validate {
    /// `Ok` when every field is finite and within its physical range.
    ///
    /// # Errors
    /// [`InvalidField`] naming the first bad field.
    fn check(&self) -> Result<(), InvalidField>;

    /// Whether [`Validate::check`] passes.
    fn is_valid(&self) -> bool {
        self.check().is_ok()
    }
}

fn within(name: &'static str, v: f64, max_abs: f64) -> Result<(), InvalidField> {
    if v.is_finite() && v.abs() <= max_abs {
        Ok(())
    } else {
        Err(InvalidField(name))
    }
}

fn count(name: &'static str, n: u32, cap: usize) -> Result<(), InvalidField> {
    if n as usize <= cap {
        Ok(())
    } else {
        Err(InvalidField(name))
    }
}

impl Validate for VesselStateSample {
    fn check(&self) -> Result<(), InvalidField> {
        within("north_m", self.north_m, MAX_POSITION_M)?;
        within("east_m", self.east_m, MAX_POSITION_M)?;
        within("heading_rad", self.heading_rad, MAX_ANGLE_RAD)?;
        within("surge_mps", self.surge_mps, MAX_SPEED_MPS)?;
        within("sway_mps", self.sway_mps, MAX_SPEED_MPS)?;
        within("yaw_rate_radps", self.yaw_rate_radps, MAX_YAW_RATE_RADPS)?;
        within("course_rad", self.course_rad, MAX_ANGLE_RAD)?;
        within(
            "speed_over_ground_mps",
            self.speed_over_ground_mps,
            MAX_SPEED_MPS,
        )
    }
}

impl Validate for BodyForce {
    fn check(&self) -> Result<(), InvalidField> {
        within("surge_n", self.surge_n, MAX_FORCE_N)?;
        within("sway_n", self.sway_n, MAX_FORCE_N)?;
        within("yaw_nm", self.yaw_nm, MAX_FORCE_N)
    }
}

impl Validate for ControlCommand {
    fn check(&self) -> Result<(), InvalidField> {
        within("tau_surge_n", self.tau_surge_n, MAX_FORCE_N)?;
        within("tau_yaw_nm", self.tau_yaw_nm, MAX_FORCE_N)?;
        within("heading_ref_rad", self.heading_ref_rad, MAX_ANGLE_RAD)?;
        within("surge_ref_mps", self.surge_ref_mps, MAX_SPEED_MPS)?;
        within(
            "yaw_rate_ref_radps",
            self.yaw_rate_ref_radps,
            MAX_YAW_RATE_RADPS,
        )
    }
}

impl Validate for AppliedForces {
    fn check(&self) -> Result<(), InvalidField> {
        self.applied.check()?;
        self.commanded.check()
    }
}

impl Validate for GuidanceReference {
    fn check(&self) -> Result<(), InvalidField> {
        within("heading_des_rad", self.heading_des_rad, MAX_ANGLE_RAD)?;
        within("surge_des_mps", self.surge_des_mps, MAX_SPEED_MPS)?;
        within(
            "yaw_rate_des_radps",
            self.yaw_rate_des_radps,
            MAX_YAW_RATE_RADPS,
        )?;
        // mu is clamped by its consumer; only NaN and infinities are corrupt.
        within("weight_mu", self.weight_mu, f64::MAX)?;
        // `d_min_m` encodes "no obstacle" as f64::MAX: finite and non-negative is all it needs.
        if !(self.d_min_m.is_finite() && self.d_min_m >= 0.0) {
            return Err(InvalidField("d_min_m"));
        }
        within("cross_track_m", self.cross_track_m, MAX_DISTANCE_M)?;
        within("course_los_rad", self.course_los_rad, MAX_ANGLE_RAD)
    }
}

impl Validate for DisturbanceEstimate {
    fn check(&self) -> Result<(), InvalidField> {
        self.tau_hat.check()
    }
}

impl Validate for TrackList {
    fn check(&self) -> Result<(), InvalidField> {
        count("count", self.count, MAX_TRACKS)?;
        for t in self.valid() {
            within("tracks.north_m", t.north_m, MAX_POSITION_M)?;
            within("tracks.east_m", t.east_m, MAX_POSITION_M)?;
            within("tracks.vel_north_mps", t.vel_north_mps, MAX_SPEED_MPS)?;
            within("tracks.vel_east_mps", t.vel_east_mps, MAX_SPEED_MPS)?;
            let covs = t
                .cov_position_m2
                .iter()
                .chain(&t.cov_velocity_m2ps2)
                .chain(&t.cov_cross_m2ps);
            for c in covs {
                within("tracks.cov", *c, f64::MAX)?;
            }
            within("tracks.length_m", t.length_m, 1e4)?;
        }
        Ok(())
    }
}

impl Validate for GroundingPoints {
    fn check(&self) -> Result<(), InvalidField> {
        count("count", self.count, MAX_GROUNDING_POINTS)?;
        within("own_north_m", self.own_north_m, MAX_POSITION_M)?;
        within("own_east_m", self.own_east_m, MAX_POSITION_M)?;
        for p in self.valid() {
            within("points.north_m", p.north_m, MAX_POSITION_M)?;
            within("points.east_m", p.east_m, MAX_POSITION_M)?;
            within("points.distance_m", p.distance_m, MAX_DISTANCE_M)?;
        }
        Ok(())
    }
}

impl Validate for RadarScan {
    fn check(&self) -> Result<(), InvalidField> {
        count("count", self.count, MAX_RADAR_DETECTIONS)?;
        within("own_north_m", self.own_north_m, MAX_POSITION_M)?;
        within("own_east_m", self.own_east_m, MAX_POSITION_M)?;
        for d in self.valid() {
            within("detections.north_m", d.north_m, MAX_POSITION_M)?;
            within("detections.east_m", d.east_m, MAX_POSITION_M)?;
        }
        Ok(())
    }
}

impl Validate for AisReports {
    fn check(&self) -> Result<(), InvalidField> {
        count("count", self.count, MAX_AIS_REPORTS)?;
        for r in self.valid() {
            within("reports.north_m", r.north_m, MAX_POSITION_M)?;
            within("reports.east_m", r.east_m, MAX_POSITION_M)?;
            within("reports.sog_mps", r.sog_mps, MAX_SPEED_MPS)?;
            within("reports.cog_rad", r.cog_rad, MAX_ANGLE_RAD)?;
            // Heading is NaN when the target does not send one.
            if !(r.heading_rad.is_nan() || r.heading_rad.abs() <= MAX_ANGLE_RAD) {
                return Err(InvalidField("reports.heading_rad"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corrupt_fields_are_named() {
        assert!(VesselStateSample::default().is_valid());
        let s = VesselStateSample {
            north_m: 1e300,
            ..Default::default()
        };
        assert_eq!(s.check(), Err(InvalidField("north_m")));
        let c = ControlCommand {
            tau_yaw_nm: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.check(), Err(InvalidField("tau_yaw_nm")));
        let g = GuidanceReference {
            d_min_m: f64::MAX,
            ..Default::default()
        };
        assert!(g.is_valid(), "f64::MAX is the 'no obstacle' marker");
        let t = TrackList {
            count: 99,
            ..Default::default()
        };
        assert_eq!(t.check(), Err(InvalidField("count")));
        let d = DisturbanceEstimate {
            tau_hat: BodyForce {
                surge_n: f64::INFINITY,
                ..Default::default()
            },
            ..Default::default()
        };
        assert!(!d.is_valid());
    }
}
