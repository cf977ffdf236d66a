//! The `observer` block of `summary.json` (the `nmpc` block is `fairway_nmpc::summary`).

use fairway_observer::summary::{error_summary, ErrorSample, ObserverErrorSummary};
use fairway_types::{DisturbanceEstimate, TrueDisturbance};
use std::collections::BTreeMap;

/// The `observer` block: the observer's own error statistics (healthy estimates only) over the
/// estimates paired by tick with the true generalised disturbance.
pub fn observer_summary(
    estimates: &BTreeMap<u64, DisturbanceEstimate>,
    truth: &BTreeMap<u64, TrueDisturbance>,
) -> Option<ObserverErrorSummary> {
    let pairs = estimates
        .iter()
        .filter_map(|(tick, e)| truth.get(tick).map(|t| ErrorSample::from_wire(e, t)));
    error_summary(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::BodyForce;

    #[test]
    fn observer_block_pairs_by_tick() {
        let est = |x: f64| DisturbanceEstimate {
            tau_hat: BodyForce {
                surge_n: x,
                sway_n: 0.0,
                yaw_nm: 0.0,
            },
            healthy: 1,
            resets: 0,
        };
        let truth = TrueDisturbance {
            total_equivalent: BodyForce {
                surge_n: 10.0,
                sway_n: 0.0,
                yaw_nm: 0.0,
            },
            ..Default::default()
        };
        let e = BTreeMap::from([(1, est(13.0)), (2, est(6.0)), (9, est(1e9))]);
        let t = BTreeMap::from([(1, truth), (2, truth)]);
        let b = observer_summary(&e, &t).unwrap();
        assert_eq!(b.samples, 2);
        assert!((b.rmse_n[0] - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(b.max_abs_n[0], 4.0);
        assert!(observer_summary(&BTreeMap::new(), &t).is_none());
    }
}
