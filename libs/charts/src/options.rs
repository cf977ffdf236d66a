//! Chart loading options: the vessel's draft and clearance, and the projection of WGS84 charts.

use crate::error::ChartOptionsError;
use crate::projection::UtmZone;

/// How to read a chart and for which vessel. Config-friendly: unknown keys are refused, every
/// key has a default.
///
/// ```
/// let o = fairway_charts::ChartOptions { draft_m: 2.0, ..Default::default() };
/// assert_eq!(o.safety_depth_m(), 2.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChartOptions {
    /// The vessel's draft \[m\] (default 0.5, the Telemetron's).
    pub draft_m: f64,
    /// Water wanted under the keel on top of the draft \[m\] (default 0.5).
    pub under_keel_clearance_m: f64,
    /// UTM zone for charts in longitude/latitude (S-57, WGS84 GeoJSON); `None` (default) takes
    /// the zone of the chart's centre. Metric charts keep the frame they declare.
    pub utm_zone: Option<UtmZone>,
    /// S-57: apply the update files `.001`, `.002`, ... beside the base cell (default true).
    pub apply_updates: bool,
}

impl Default for ChartOptions {
    fn default() -> Self {
        Self {
            draft_m: 0.5,
            under_keel_clearance_m: 0.5,
            utm_zone: None,
            apply_updates: true,
        }
    }
}

impl ChartOptions {
    /// Safety depth `d_s = draft + under-keel clearance` \[m\]: water shallower than this is a
    /// grounding hazard (method.md section 8).
    pub fn safety_depth_m(&self) -> f64 {
        self.draft_m + self.under_keel_clearance_m
    }

    /// Checks the ranges.
    ///
    /// ## Errors
    /// [`ChartOptionsError::OutOfRange`] naming the key: a negative or non-finite draft or
    /// clearance, or a UTM zone outside 1..=60.
    pub fn validate(&self) -> Result<(), ChartOptionsError> {
        for (key, v) in [
            ("draft_m", self.draft_m),
            ("under_keel_clearance_m", self.under_keel_clearance_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ChartOptionsError::OutOfRange {
                    key,
                    expected: "a finite number >= 0 (metres)",
                    found: v.to_string(),
                });
            }
        }
        if let Some(z) = self.utm_zone {
            if !(1..=60).contains(&z.zone) {
                return Err(ChartOptionsError::OutOfRange {
                    key: "utm_zone.zone",
                    expected: "a UTM zone 1..=60",
                    found: z.zone.to_string(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_validation() {
        let o = ChartOptions::default();
        assert_eq!(o.safety_depth_m(), 1.0);
        assert!(o.validate().is_ok());
        let bad = ChartOptions { draft_m: -1.0, ..o };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("draft_m"), "{e}");
        let bad = ChartOptions {
            utm_zone: Some(UtmZone {
                zone: 61,
                north: true,
            }),
            ..o
        };
        assert!(bad.validate().is_err());
        let parsed: ChartOptions = serde_json::from_str(r#"{"draft_m": 2.0}"#).unwrap();
        assert_eq!(parsed.safety_depth_m(), 2.5);
        assert!(serde_json::from_str::<ChartOptions>(r#"{"draught": 2.0}"#).is_err());
    }
}
