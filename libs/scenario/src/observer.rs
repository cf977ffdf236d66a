//! `[observer]`: settings of the disturbance observer process (method.md section 1).
//!
//! Every key is optional; the defaults suit an observer that runs at the plant's rate:
//!
//! ```toml
//! [observer]
//! gamma_surge_per_s = 1.0    # Gamma_1: error time constant 1 / Gamma = 1 s
//! gamma_sway_per_s = 1.0     # Gamma_2
//! gamma_yaw_per_s = 1.0      # Gamma_3
//! # rate_hz = 2.0            # absent: update on every plant tick
//! max_abs_surge_n = 50000.0  # an estimate beyond this is "exploding": reset
//! max_abs_sway_n = 50000.0
//! max_abs_yaw_nm = 50000.0
//! # settle_time_s = 5.0      # absent: 5 / (smallest gamma)
//! ```
//!
//! The paper ran Gamma = 0.2 /s at h = 0.5 s (`rate_hz = 2.0`); its error pole `1 - Gamma h` must
//! stay inside the unit circle, so a slow observer needs small gains. At the plant's 50 Hz the
//! pole of Gamma = 1 /s is 0.98, far from the limit, so the default trades a 1 s lag (a step is
//! recovered to 0.7 % in 5 s) against measurement noise, which reaches the estimate as about
//! `Gamma m sigma_v` (200 N per 0.05 m/s of surge or sway noise). [`ObserverConfig::validate`]
//! checks `Gamma h < 2` against the plant rate; the observer checks it again when it is built.

use crate::check::{InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// `[observer]` (see the module docs for the defaults and why).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverConfig {
    /// Surge gain Gamma_1 \[1/s\] (default 1.0): the surge estimate error decays as `e^(-Gamma t)`.
    pub gamma_surge_per_s: f64,
    /// Sway gain Gamma_2 \[1/s\] (default 1.0).
    pub gamma_sway_per_s: f64,
    /// Yaw gain Gamma_3 \[1/s\] (default 1.0).
    pub gamma_yaw_per_s: f64,
    /// Update (and publication) rate \[Hz\]; absent (the default): every plant tick. At most the
    /// plant rate; a lower rate averages the applied forces of the plant steps in between.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// Largest plausible |surge estimate| \[N\] (default 50 000, about 4x the largest thrust; the
    /// scenario ranges of wind, current and waves stay far below it). Beyond it: reset.
    pub max_abs_surge_n: f64,
    /// Largest plausible |sway estimate| \[N\] (default 50 000).
    pub max_abs_sway_n: f64,
    /// Largest plausible |yaw estimate| \[N m\] (default 50 000, about 20x the largest rudder
    /// moment).
    pub max_abs_yaw_nm: f64,
    /// Time after a (re)start or reset before the estimate is reported healthy \[s\]; absent (the
    /// default): five time constants of the slowest axis, `5 / min(gamma)` (5 s at the default
    /// gains), by which a step error has decayed to 0.7 %.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settle_time_s: Option<f64>,
}

impl Default for ObserverConfig {
    fn default() -> Self {
        Self {
            gamma_surge_per_s: 1.0,
            gamma_sway_per_s: 1.0,
            gamma_yaw_per_s: 1.0,
            rate_hz: None,
            max_abs_surge_n: 50_000.0,
            max_abs_sway_n: 50_000.0,
            max_abs_yaw_nm: 50_000.0,
            settle_time_s: None,
        }
    }
}

impl ObserverConfig {
    /// `[Gamma_1, Gamma_2, Gamma_3]` \[1/s\].
    pub fn gains_per_s(&self) -> [f64; 3] {
        [
            self.gamma_surge_per_s,
            self.gamma_sway_per_s,
            self.gamma_yaw_per_s,
        ]
    }

    /// `[surge N, sway N, yaw N m]`: the plausible bound per axis.
    pub fn max_abs_estimate(&self) -> [f64; 3] {
        [
            self.max_abs_surge_n,
            self.max_abs_sway_n,
            self.max_abs_yaw_nm,
        ]
    }

    /// The settle time in force \[s\]: the configured one or `5 / min(gamma)`.
    pub fn effective_settle_time_s(&self) -> f64 {
        self.settle_time_s.unwrap_or_else(|| {
            let slowest = self.gains_per_s().into_iter().fold(f64::INFINITY, f64::min);
            5.0 / slowest
        })
    }

    /// The interval between updates for a plant of `plant_rate_hz` \[s\]: `1 / rate_hz`, or the
    /// plant step when no rate is set.
    pub fn update_period_s(&self, plant_rate_hz: f64) -> f64 {
        1.0 / self.rate_hz.unwrap_or(plant_rate_hz)
    }

    /// Checks ranges, and what needs the plant rate: `rate_hz` at most `plant_rate_hz`, and the
    /// stability condition `Gamma h < 2` of the explicit update at the interval `h` between
    /// updates (the observer checks it again when it is built). Keys relative to `[observer]`.
    ///
    /// # Errors
    /// [`InvalidValue`] for the first key out of range: gains in \[0.001, 100\] /s, `rate_hz` in
    /// \[0.01, `plant_rate_hz`\], bounds in (0, 1e7\], `settle_time_s` in \[0, 3600\].
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        // Below 1e-3 /s the default settle time 5 / gamma is more than 80 min, or infinite.
        let gain = Range::at_least(1e-3).at_most(100.0);
        gain.check("gamma_surge_per_s", self.gamma_surge_per_s)?;
        gain.check("gamma_sway_per_s", self.gamma_sway_per_s)?;
        gain.check("gamma_yaw_per_s", self.gamma_yaw_per_s)?;
        if let Some(r) = self.rate_hz {
            crate::process_rate("rate_hz", r, plant_rate_hz)?;
        }
        let bound = Range::above(0.0).at_most(1e7);
        bound.check("max_abs_surge_n", self.max_abs_surge_n)?;
        bound.check("max_abs_sway_n", self.max_abs_sway_n)?;
        bound.check("max_abs_yaw_nm", self.max_abs_yaw_nm)?;
        if let Some(s) = self.settle_time_s {
            Range::at_least(0.0)
                .at_most(3600.0)
                .check("settle_time_s", s)?;
        }
        let h_s = self.update_period_s(plant_rate_hz);
        let stable = Range::above(0.0).below(2.0 / h_s);
        for (key, g) in [
            ("gamma_surge_per_s", self.gamma_surge_per_s),
            ("gamma_sway_per_s", self.gamma_sway_per_s),
            ("gamma_yaw_per_s", self.gamma_yaw_per_s),
        ] {
            stable.check(key, g).map_err(|e| {
                e.because(&format!("gamma * h < 2 at the update interval h = {h_s} s"))
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_documented_values() {
        let c = ObserverConfig::default();
        c.validate(50.0).unwrap();
        assert_eq!(c.gains_per_s(), [1.0; 3]);
        assert_eq!(c.rate_hz, None);
        assert_eq!(c.effective_settle_time_s(), 5.0);
        assert_eq!(c.update_period_s(50.0), 0.02);
    }

    #[test]
    fn parses_with_defaults_and_refuses_unknown_keys() {
        let c: ObserverConfig = toml::from_str("gamma_yaw_per_s = 0.5\nrate_hz = 10.0\n").unwrap();
        assert_eq!(c.gains_per_s(), [1.0, 1.0, 0.5]);
        assert_eq!(c.rate_hz, Some(10.0));
        assert_eq!(c.effective_settle_time_s(), 10.0);
        assert_eq!(c.max_abs_estimate(), [50_000.0; 3]);
        let e = toml::from_str::<ObserverConfig>("gamma = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("unknown field `gamma`"), "{e}");
        // The resolved scenario written by the supervisor reads back the same.
        let text = toml::to_string(&c).unwrap();
        assert_eq!(toml::from_str::<ObserverConfig>(&text).unwrap(), c);
    }

    #[test]
    fn out_of_range_names_key() {
        let c = ObserverConfig {
            gamma_sway_per_s: 0.0,
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "gamma_sway_per_s");
        let c = ObserverConfig {
            max_abs_yaw_nm: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "max_abs_yaw_nm");
        let c = ObserverConfig {
            settle_time_s: Some(-1.0),
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "settle_time_s");
    }

    #[test]
    fn rate_checks_against_the_plant() {
        // The paper: 0.2 at 0.5 s is fine, 5 at 0.5 s is not.
        let paper = ObserverConfig {
            gamma_surge_per_s: 0.2,
            gamma_sway_per_s: 0.2,
            gamma_yaw_per_s: 0.2,
            rate_hz: Some(2.0),
            ..Default::default()
        };
        paper.validate(50.0).unwrap();
        assert_eq!(paper.effective_settle_time_s(), 25.0);
        let unstable = ObserverConfig {
            gamma_yaw_per_s: 5.0,
            ..paper
        };
        let e = unstable.validate(50.0).unwrap_err();
        assert_eq!(e.key, "gamma_yaw_per_s");
        let too_fast = ObserverConfig {
            rate_hz: Some(100.0),
            ..Default::default()
        };
        assert_eq!(too_fast.validate(50.0).unwrap_err().key, "rate_hz");
    }
}
