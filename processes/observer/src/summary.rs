//! How well the estimate followed the truth: the `observer` entry of `summary.json`.
//!
//! Pure functions over paired samples, for the recorder (or any evaluation) to call. The pair of
//! plant tick k is the estimate published with tick k (stamped from that tick's state) and the
//! plant's `TrueDisturbance::total_equivalent` of tick k; [`pair_by_tick`] matches them.
//!
//! ```
//! use fairway_observer::summary::{error_summary, ErrorSample};
//! let s = error_summary([
//!     ErrorSample { estimate: [100.0, 0.0, 0.0], truth: [110.0, 0.0, 0.0], healthy: true },
//!     ErrorSample { estimate: [100.0, 0.0, 0.0], truth: [90.0, 0.0, 0.0], healthy: true },
//!     ErrorSample { estimate: [0.0; 3], truth: [500.0, 0.0, 0.0], healthy: false },
//! ])
//! .unwrap();
//! assert_eq!(s.rmse_n, [10.0, 0.0, 0.0]);
//! assert_eq!(s.max_abs_n, [10.0, 0.0, 0.0]);
//! assert_eq!((s.samples, s.unhealthy_skipped), (2, 1));
//! ```

use fairway_types::{DisturbanceEstimate, TrueDisturbance};
use serde::Serialize;

/// One estimate beside the truth of the same tick, body axes `[N, N, N m]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSample {
    /// The observer's `tau_hat`.
    pub estimate: [f64; 3],
    /// The true equivalent disturbance.
    pub truth: [f64; 3],
    /// The estimate's health flag.
    pub healthy: bool,
}

impl ErrorSample {
    /// From the wire types.
    pub fn from_wire(estimate: &DisturbanceEstimate, truth: &TrueDisturbance) -> Self {
        Self {
            estimate: estimate.tau_hat.to_array(),
            truth: truth.total_equivalent.to_array(),
            healthy: estimate.healthy != 0,
        }
    }
}

/// `summary.json` -> `observer`. Axes `[surge N, sway N, yaw N m]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObserverErrorSummary {
    /// Root mean square of `estimate - truth` per axis.
    pub rmse_n: [f64; 3],
    /// Largest `|estimate - truth|` per axis.
    pub max_abs_n: [f64; 3],
    /// Samples that entered the statistics (extra key).
    pub samples: usize,
    /// Samples left out because the estimate was unhealthy: settling after the start or a
    /// reset, when the NMPC does not use it either (extra key).
    pub unhealthy_skipped: usize,
    /// Samples left out because a value was not finite (extra key).
    pub non_finite_skipped: usize,
}

/// Error statistics over the healthy, finite samples; `None` when there is none (the summary
/// then has no `observer` entry, or a `null` one).
pub fn error_summary(
    samples: impl IntoIterator<Item = ErrorSample>,
) -> Option<ObserverErrorSummary> {
    let mut sum_sq = [0.0; 3];
    let mut max_abs: [f64; 3] = [0.0; 3];
    let (mut n, mut unhealthy, mut non_finite) = (0usize, 0usize, 0usize);
    for s in samples {
        if !s.healthy {
            unhealthy += 1;
            continue;
        }
        if !s.estimate.iter().chain(&s.truth).all(|x| x.is_finite()) {
            non_finite += 1;
            continue;
        }
        for i in 0..3 {
            let e = s.estimate[i] - s.truth[i];
            sum_sq[i] += e * e;
            max_abs[i] = max_abs[i].max(e.abs());
        }
        n += 1;
    }
    (n > 0).then(|| ObserverErrorSummary {
        rmse_n: sum_sq.map(|s| (s / n as f64).sqrt()),
        max_abs_n: max_abs,
        samples: n,
        unhealthy_skipped: unhealthy,
        non_finite_skipped: non_finite,
    })
}

/// Joins two sequences sorted by tick on equal ticks: `(tick, a)` and `(tick, b)` -> `(a, b)`.
/// Ticks present in only one of them are dropped.
pub fn pair_by_tick<A: Copy, B: Copy>(a: &[(u64, A)], b: &[(u64, B)]) -> Vec<(A, B)> {
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::with_capacity(a.len().min(b.len()));
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push((a[i].1, b[j].1));
                i += 1;
                j += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::BodyForce;

    #[test]
    fn empty_or_all_unhealthy_gives_none() {
        assert_eq!(error_summary([]), None);
        let s = ErrorSample {
            estimate: [0.0; 3],
            truth: [1.0; 3],
            healthy: false,
        };
        assert_eq!(error_summary([s, s]), None);
    }

    #[test]
    fn known_errors_give_known_statistics() {
        let e = |x: [f64; 3]| ErrorSample {
            estimate: x,
            truth: [0.0; 3],
            healthy: true,
        };
        let s =
            error_summary([e([3.0, -1.0, 0.0]), e([-3.0, 1.0, 2.0]), e([f64::NAN; 3])]).unwrap();
        assert_eq!(s.rmse_n, [3.0, 1.0, 2.0_f64.sqrt()]);
        assert_eq!(s.max_abs_n, [3.0, 1.0, 2.0]);
        assert_eq!((s.samples, s.non_finite_skipped), (2, 1));
    }

    #[test]
    fn json_has_the_contract_keys() {
        let s = error_summary([ErrorSample {
            estimate: [1.0, 2.0, 3.0],
            truth: [0.0; 3],
            healthy: true,
        }])
        .unwrap();
        let v = serde_json::to_value(s).unwrap();
        assert_eq!(v["rmse_n"], serde_json::json!([1.0, 2.0, 3.0]));
        assert_eq!(v["max_abs_n"], serde_json::json!([1.0, 2.0, 3.0]));
    }

    #[test]
    fn wire_samples_pair_by_tick() {
        let est = |x: f64| DisturbanceEstimate {
            tau_hat: BodyForce::from_array([x, 0.0, 0.0]),
            healthy: 1,
            resets: 0,
        };
        let tru = |x: f64| TrueDisturbance {
            total_equivalent: BodyForce::from_array([x, 0.0, 0.0]),
            ..Default::default()
        };
        let a = [(1, est(1.0)), (2, est(2.0)), (4, est(4.0))];
        let b = [(0, tru(0.0)), (2, tru(2.5)), (3, tru(3.0)), (4, tru(3.0))];
        let pairs = pair_by_tick(&a, &b);
        assert_eq!(pairs.len(), 2);
        let s = error_summary(pairs.iter().map(|(e, t)| ErrorSample::from_wire(e, t))).unwrap();
        assert_eq!(s.max_abs_n[0], 1.0);
        assert_eq!(s.samples, 2);
    }
}
