//! `[radar]`, `[ais]` and `[tracking]`: the plant's target sensors and the tracking process
//! (method.md section 7, colav-simulator's values).
//!
//! Every key is optional; the defaults turn both sensors on:
//!
//! ```toml
//! [radar]
//! enabled = true
//! range_m = 2000.0              # instrumented range
//! rate_hz = 1.0                 # one scan per second
//! position_std_m = 5.0          # 25 m^2 per axis
//! detection_probability = 1.0   # < 1: seeded missed detections
//! seed = 3
//!
//! [ais]
//! enabled = true
//! range_m = 5000.0
//! noise = [26.3, 26.3, 0.1, 0.1] # variances: north, east [m^2], v_north, v_east [(m/s)^2]
//! seed = 4
//!
//! [tracking]
//! rate_hz = 5.0                 # TRACKS and HAZARDS publication
//! process_noise_q = 0.2         # q of the constant-velocity model [m^2/s^3]
//! gate_chi2 = 9.21              # 2 degrees of freedom, 99 %
//! confirm_hits = 3              # radar-initiated tracks: updates before confirmation
//! ```
//!
//! The AIS model's report intervals follow the class A rules by speed (10 s at up to 14 kn,
//! 6 s up to 23 kn, 2 s above) and are not configurable: they are the standard.

use crate::check::{InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// `[radar]`: the plant's radar model.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RadarConfig {
    /// Whether the plant publishes radar scans (default true).
    pub enabled: bool,
    /// Targets farther than this from the own ship are not seen \[m\] (default 2000).
    pub range_m: f64,
    /// Scans per second \[Hz\] (default 1; at most the plant rate).
    pub rate_hz: f64,
    /// Plot position noise per axis, 1 sigma \[m\] (default 5: 25 m^2).
    pub position_std_m: f64,
    /// Probability that a target in range gives a plot in a scan (default 1: no misses).
    pub detection_probability: f64,
    /// Seed of the noise and of the missed detections (default 3).
    pub seed: u64,
}

impl Default for RadarConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            range_m: 2000.0,
            rate_hz: 1.0,
            position_std_m: 5.0,
            detection_probability: 1.0,
            seed: 3,
        }
    }
}

/// `[ais]`: the plant's AIS model (every target is a class A transponder).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct AisConfig {
    /// Whether the plant publishes AIS reports (default true).
    pub enabled: bool,
    /// Reports from targets farther than this are not received \[m\] (default 5000).
    pub range_m: f64,
    /// Noise variances `[north m^2, east m^2, v_north (m/s)^2, v_east (m/s)^2]` (default
    /// colav-simulator's `[26.3, 26.3, 0.1, 0.1]`). The velocity noise is added to the true
    /// velocity over ground; the reported SOG and COG are taken from the noisy velocity.
    pub noise: [f64; 4],
    /// Seed of the noise (default 4).
    pub seed: u64,
}

impl Default for AisConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            range_m: 5000.0,
            noise: [26.3, 26.3, 0.1, 0.1],
            seed: 4,
        }
    }
}

/// `[tracking]`: the tracking process (Kalman filter, association, track management, chart
/// lookup).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TrackingConfig {
    /// Publication rate of tracks and grounding points \[Hz\] (default 5; at most the plant
    /// rate). Measurements are filtered when they arrive, whatever this rate.
    pub rate_hz: f64,
    /// Process noise intensity q of the constant-velocity model \[m^2/s^3\] (default 0.2, within
    /// method.md's 0.1 to 0.4).
    pub process_noise_q: f64,
    /// Radar plot variance per axis the tracker assumes \[m^2\] (default 30; the radar model's
    /// 25 plus margin, as colav-simulator does).
    pub radar_var_m2: f64,
    /// AIS position variance per axis the tracker assumes \[m^2\] (default 26.3).
    pub ais_position_var_m2: f64,
    /// AIS speed-over-ground variance \[(m/s)^2\] (default 0.1); the course variance is taken
    /// as this over the squared speed (the same velocity noise across the track), and both are
    /// turned into a velocity covariance by the Jacobian of `v = sog [cos cog, sin cog]`.
    pub ais_sog_var_m2ps2: f64,
    /// Velocity standard deviation of a radar-initiated track \[m/s\] (default 10: the first
    /// plot says nothing about the velocity, the second and third pin it down).
    pub init_velocity_std_mps: f64,
    /// Chi-square gate on the Mahalanobis distance of a plot or AIS position to a track (default
    /// 9.21: 99 % for 2 degrees of freedom).
    pub gate_chi2: f64,
    /// Updates a radar-initiated track needs before it is confirmed (default 3). An AIS report
    /// confirms a track at once: the MMSI names a real transmitter.
    pub confirm_hits: u32,
    /// A tentative track not updated for this long is dropped, a confirmed radar-only one is
    /// reported coasting \[s\] (default 3.5: three missed scans at 1 Hz).
    pub tentative_drop_after_s: f64,
    /// A track with an MMSI not updated for this long is reported coasting, a radar-only one is
    /// dropped \[s\] (default 12: longer than the slowest class A interval, so an AIS track does
    /// not flicker between reports).
    pub coast_after_s: f64,
    /// A track with an MMSI not updated for this long is dropped \[s\] (default 30).
    pub drop_after_s: f64,
    /// Grounding points are searched within this radius of the own ship \[m\] (default 1000).
    pub grounding_radius_m: f64,
    /// Number of grounding points (distinct hazards) published (default 4, at most 8).
    pub grounding_points: usize,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        Self {
            rate_hz: 5.0,
            process_noise_q: 0.2,
            radar_var_m2: 30.0,
            ais_position_var_m2: 26.3,
            ais_sog_var_m2ps2: 0.1,
            init_velocity_std_mps: 10.0,
            gate_chi2: 9.21,
            confirm_hits: 3,
            tentative_drop_after_s: 3.5,
            coast_after_s: 12.0,
            drop_after_s: 30.0,
            grounding_radius_m: 1000.0,
            grounding_points: 4,
        }
    }
}

impl RadarConfig {
    /// Checks ranges; the key of an error is relative to `[radar]`.
    ///
    /// # Errors
    /// [`InvalidValue`] for the first key out of range: `range_m` in (0, 1e5\], `rate_hz` in
    /// \[0.01, `plant_rate_hz`\], `position_std_m` in \[0, 1000\], `detection_probability` in
    /// \[0, 1\].
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        Range::above(0.0)
            .at_most(1e5)
            .check("range_m", self.range_m)?;
        crate::process_rate("rate_hz", self.rate_hz, plant_rate_hz)?;
        Range::at_least(0.0)
            .at_most(1000.0)
            .check("position_std_m", self.position_std_m)?;
        Range::at_least(0.0)
            .at_most(1.0)
            .check("detection_probability", self.detection_probability)
    }
}

impl AisConfig {
    /// Checks ranges; the key of an error is relative to `[ais]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: `range_m` in (0, 1e6\], each `noise` variance in \[0, 1e4\].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::above(0.0)
            .at_most(1e6)
            .check("range_m", self.range_m)?;
        for (i, v) in self.noise.iter().enumerate() {
            Range::at_least(0.0)
                .at_most(1e4)
                .check(&format!("noise[{i}]"), *v)?;
        }
        Ok(())
    }
}

impl TrackingConfig {
    /// Checks ranges; the key of an error is relative to `[tracking]`.
    ///
    /// # Errors
    /// [`InvalidValue`] for the first key out of range (see the field docs; the times grow
    /// `tentative_drop_after_s <= coast_after_s <= drop_after_s`, `grounding_points` is 0 to 8).
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        crate::process_rate("rate_hz", self.rate_hz, plant_rate_hz)?;
        Range::above(0.0)
            .at_most(100.0)
            .check("process_noise_q", self.process_noise_q)?;
        let variance = Range::above(0.0).at_most(1e6);
        variance.check("radar_var_m2", self.radar_var_m2)?;
        variance.check("ais_position_var_m2", self.ais_position_var_m2)?;
        Range::above(0.0)
            .at_most(100.0)
            .check("ais_sog_var_m2ps2", self.ais_sog_var_m2ps2)?;
        Range::above(0.0)
            .at_most(100.0)
            .check("init_velocity_std_mps", self.init_velocity_std_mps)?;
        Range::above(0.0)
            .at_most(1e4)
            .check("gate_chi2", self.gate_chi2)?;
        Range::at_least(1)
            .at_most(100)
            .check("confirm_hits", self.confirm_hits)?;
        Range::above(0.0)
            .at_most(3600.0)
            .check("tentative_drop_after_s", self.tentative_drop_after_s)?;
        Range::above(0.0)
            .at_most(3600.0)
            .check("drop_after_s", self.drop_after_s)?;
        Range::at_least(self.tentative_drop_after_s)
            .at_most(self.drop_after_s)
            .check("coast_after_s", self.coast_after_s)
            .map_err(|e| e.because("from tentative_drop_after_s to drop_after_s"))?;
        Range::above(0.0)
            .at_most(1e5)
            .check("grounding_radius_m", self.grounding_radius_m)?;
        Range::at_least(0)
            .at_most(fairway_types::MAX_GROUNDING_POINTS)
            .check("grounding_points", self.grounding_points)
            .map_err(|e| e.because("the wire capacity"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_turn_both_sensors_on() {
        let (r, a, t) = (
            RadarConfig::default(),
            AisConfig::default(),
            TrackingConfig::default(),
        );
        r.validate(50.0).unwrap();
        a.validate().unwrap();
        t.validate(50.0).unwrap();
        assert!(r.enabled && a.enabled);
        assert_eq!(r.position_std_m * r.position_std_m, 25.0);
    }

    #[test]
    fn parses_with_defaults_and_refuses_unknown_keys() {
        let r: RadarConfig = toml::from_str("range_m = 1500.0\nenabled = false\n").unwrap();
        assert_eq!(r.range_m, 1500.0);
        assert!(!r.enabled);
        assert_eq!(r.rate_hz, 1.0);
        let e = toml::from_str::<AisConfig>("noise_std = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("unknown field `noise_std`"), "{e}");
        let t: TrackingConfig = toml::from_str("confirm_hits = 2\n").unwrap();
        assert_eq!(t.confirm_hits, 2);
        let text = toml::to_string(&t).unwrap();
        assert_eq!(toml::from_str::<TrackingConfig>(&text).unwrap(), t);
    }

    #[test]
    fn out_of_range_names_key() {
        let r = RadarConfig {
            detection_probability: 1.5,
            ..Default::default()
        };
        assert_eq!(r.validate(50.0).unwrap_err().key, "detection_probability");
        let r = RadarConfig {
            rate_hz: 100.0,
            ..Default::default()
        };
        assert_eq!(r.validate(50.0).unwrap_err().key, "rate_hz");
        let a = AisConfig {
            noise: [1.0, 1.0, -0.1, 0.1],
            ..Default::default()
        };
        assert_eq!(a.validate().unwrap_err().key, "noise[2]");
        let t = TrackingConfig {
            grounding_points: 9,
            ..Default::default()
        };
        assert_eq!(t.validate(50.0).unwrap_err().key, "grounding_points");
        let t = TrackingConfig {
            coast_after_s: 40.0,
            ..Default::default()
        };
        assert_eq!(t.validate(50.0).unwrap_err().key, "coast_after_s");
        let t = TrackingConfig {
            coast_after_s: 2.0,
            ..Default::default()
        };
        assert_eq!(t.validate(50.0).unwrap_err().key, "coast_after_s");
        let t = TrackingConfig {
            confirm_hits: 0,
            ..Default::default()
        };
        assert_eq!(t.validate(50.0).unwrap_err().key, "confirm_hits");
    }
}
