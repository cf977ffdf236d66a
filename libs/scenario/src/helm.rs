//! `[helm]`: the helm's deadlines and the minimum-risk condition (MRC) that the helm and the
//! plant (or a hardware bridge) apply (documented in config/scenarios/README.md).
//!
//! ```toml
//! [helm]
//! nmpc_deadline_s = 1.0       # an NMPC proposal older than this is stale: baseline in charge
//! baseline_deadline_s = 0.5   # a baseline proposal older than this is stale
//! mrc_timeout_s = 1.0         # no valid command for longer: minimum-risk condition
//! safe_speed_mps = 2.0        # MRC: slow to this, holding the last good heading ...
//! safe_speed_hold_s = 30.0    # ... for this long from its start, then stop
//! rate_hz = 10.0              # the helm publishes its decision at this rate (and on changes)
//! ```
//!
//! The NMPC's failure rule (3 failed solves in a row hand over, 2 valid ones take back) is
//! `[nmpc] failures_to_fallback` and `successes_to_recover`.

use crate::check::{first_error, InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// `[helm]`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct HelmConfig {
    /// Age of the newest NMPC proposal beyond which it is stale \[s\] (default 1.0: two NMPC
    /// periods, so a killed or stopped NMPC hands over within 1.5 s of the fault).
    pub nmpc_deadline_s: f64,
    /// Age of the newest baseline proposal beyond which it is stale \[s\] (default 0.5).
    pub baseline_deadline_s: f64,
    /// No valid command for longer than this starts the minimum-risk condition \[s\]
    /// (default 1.0; the plant applies the same rule when the helm falls silent).
    pub mrc_timeout_s: f64,
    /// MRC speed \[m/s\] (default 2.0; a slower boat is not sped up).
    pub safe_speed_mps: f64,
    /// Time at the MRC speed before the MRC stops the boat \[s\] (default 30).
    pub safe_speed_hold_s: f64,
    /// Rate of the helm's decisions \[Hz\] of simulated time (default 10).
    pub rate_hz: f64,
}

impl Default for HelmConfig {
    fn default() -> Self {
        Self {
            nmpc_deadline_s: 1.0,
            baseline_deadline_s: 0.5,
            mrc_timeout_s: 1.0,
            safe_speed_mps: 2.0,
            safe_speed_hold_s: 30.0,
            rate_hz: 10.0,
        }
    }
}

impl HelmConfig {
    /// Checks ranges; keys relative to `[helm]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: deadlines and `mrc_timeout_s` in (0, 60\], `safe_speed_mps` in
    /// \[0, 10\], `safe_speed_hold_s` in \[0, 3600\], `rate_hz` in \[[`crate::MIN_RATE_HZ`], `plant_rate_hz`\].
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        let deadline = Range::above(0.0).at_most(60.0);
        first_error([
            ("", deadline.check("nmpc_deadline_s", self.nmpc_deadline_s)),
            (
                "",
                deadline.check("baseline_deadline_s", self.baseline_deadline_s),
            ),
            ("", deadline.check("mrc_timeout_s", self.mrc_timeout_s)),
            (
                "",
                Range::at_least(0.0)
                    .at_most(10.0)
                    .check("safe_speed_mps", self.safe_speed_mps),
            ),
            (
                "",
                Range::at_least(0.0)
                    .at_most(3600.0)
                    .check("safe_speed_hold_s", self.safe_speed_hold_s),
            ),
            (
                "",
                crate::process_rate("rate_hz", self.rate_hz, plant_rate_hz),
            ),
        ])
    }

    /// The MRC rule's parameters.
    pub fn mrc(&self) -> fairway_model::mrc::MrcParams {
        fairway_model::mrc::MrcParams {
            timeout_s: self.mrc_timeout_s,
            safe_speed_mps: self.safe_speed_mps,
            safe_speed_hold_s: self.safe_speed_hold_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert!(HelmConfig::default().validate(50.0).is_ok());
        let bad = HelmConfig {
            mrc_timeout_s: 0.0,
            ..Default::default()
        };
        assert_eq!(bad.validate(50.0).unwrap_err().key, "mrc_timeout_s");
        let bad = HelmConfig {
            safe_speed_mps: f64::NAN,
            ..Default::default()
        };
        assert_eq!(bad.validate(50.0).unwrap_err().key, "safe_speed_mps");
    }
}
