//! `[deadlines]`: how old each consumer's inputs may be, in simulated seconds, before the
//! consumer treats them as stale and reacts (documented in config/scenarios/README.md and the
//! README's "Faults and safety"). A sample's age is the consumer's time (its newest own-ship
//! state) minus the sample header's simulated time.
//!
//! ```toml
//! [deadlines]
//! state_s = 0.5       # own-ship state (50 Hz, realtime): the NMPC proposes nothing
//! guidance_s = 0.5    # guidance (10 Hz): no NMPC proposal; the baseline on its own LOS, slow
//! tracks_s = 1.0      # tracks (5 Hz): guidance slows to [helm] safe_speed_mps
//! hazards_s = 1.0     # grounding points (5 Hz, with a chart): guidance slows likewise
//! estimate_s = 1.0    # disturbance estimate: the NMPC uses d = 0
//! ```
//!
//! The observer needs no deadline of its own: it joins the state and the applied forces per
//! plant tick, so a tick without either is no update.

use crate::check::{first_error, InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// `[deadlines]`, every value in seconds of simulated time.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DeadlinesConfig {
    /// Own-ship state (default 0.5).
    pub state_s: f64,
    /// Guidance reference, for the NMPC and the baseline (default 0.5).
    pub guidance_s: f64,
    /// Tracks, for guidance (default 1.0).
    pub tracks_s: f64,
    /// Grounding points, for guidance on a chart scenario (default 1.0).
    pub hazards_s: f64,
    /// Disturbance estimate, for the NMPC (default 1.0).
    pub estimate_s: f64,
}

impl Default for DeadlinesConfig {
    fn default() -> Self {
        Self {
            state_s: 0.5,
            guidance_s: 0.5,
            tracks_s: 1.0,
            hazards_s: 1.0,
            estimate_s: 1.0,
        }
    }
}

impl DeadlinesConfig {
    /// Checks ranges; keys relative to `[deadlines]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: every deadline in (0, 600\].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        let r = Range::above(0.0).at_most(600.0);
        first_error([
            ("", r.check("state_s", self.state_s)),
            ("", r.check("guidance_s", self.guidance_s)),
            ("", r.check("tracks_s", self.tracks_s)),
            ("", r.check("hazards_s", self.hazards_s)),
            ("", r.check("estimate_s", self.estimate_s)),
        ])
    }

    /// Seconds to nanoseconds.
    pub fn ns(s: f64) -> u64 {
        (s * 1e9).round() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_a_bad_one_is_named() {
        assert!(DeadlinesConfig::default().validate().is_ok());
        let bad = DeadlinesConfig {
            tracks_s: -1.0,
            ..Default::default()
        };
        assert_eq!(bad.validate().unwrap_err().key, "tracks_s");
    }
}
