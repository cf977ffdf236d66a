//! The one percentile definition of the run files: **nearest rank**.
//!
//! The p-th percentile (0 <= p <= 1) of n values is the smallest of them with at least a
//! fraction p of the values at or below it: sorted ascending, the value of rank
//! `ceil(p * n)` (1-based, at least 1). It is always a value that was measured (a solve time, a
//! position error), never an interpolation between two; p = 0.5 of an even count is the lower
//! of the two middle values, p = 1 the maximum. Every `p50`, `p95` and `p99` of `summary.json`,
//! of the experiments' report and tables and of the JSON of `nmpc-bench` and `tracking-eval`
//! is this one.
//!
//! ```
//! use fairway_runfiles::stats::{nearest_rank, Percentiles};
//! let v: Vec<f64> = (1..=20).map(f64::from).collect();
//! assert_eq!(nearest_rank(&v, 0.95), Some(19.0)); // rank ceil(0.95 * 20) = 19
//! assert_eq!(nearest_rank(&v, 0.5), Some(10.0));
//! assert_eq!(nearest_rank(&[] as &[f64], 0.5), None);
//! let p = Percentiles::of(&[3.0, f64::NAN, 1.0, 2.0]);
//! assert_eq!((p.p50, p.p99, p.max), (2.0, 3.0, 3.0));
//! ```

use serde::{Deserialize, Serialize};

/// The nearest-rank percentile `p` (0..=1) of `sorted` (ascending); `None` for no values or a
/// `p` outside 0..=1.
///
/// The rank is computed with a tolerance of 1e-9 so that a product like `0.07 * 100` (which
/// is 7.000000000000001 in binary floating point) still gives rank 7.
pub fn nearest_rank<T: Copy>(sorted: &[T], p: f64) -> Option<T> {
    if sorted.is_empty() || !(0.0..=1.0).contains(&p) {
        return None;
    }
    let rank = (p * sorted.len() as f64 - 1e-9).ceil().max(1.0) as usize;
    Some(sorted[rank.min(sorted.len()) - 1])
}

/// The finite values of `values`, sorted ascending (NaN and infinities left out).
pub fn sorted_finite(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Median, 99th percentile and maximum (nearest rank); all 0 for no values.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl Percentiles {
    /// Of the finite `values`.
    pub fn of(values: &[f64]) -> Self {
        let v = sorted_finite(values.iter().copied());
        let at = |p| nearest_rank(&v, p).unwrap_or(0.0);
        Self {
            p50: at(0.5),
            p99: at(0.99),
            max: at(1.0),
        }
    }
}

/// Median and maximum of a count (nearest rank); both 0 for no values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CountStats {
    /// Median.
    pub p50: u32,
    /// Maximum.
    pub max: u32,
}

impl CountStats {
    /// Of `values`.
    pub fn of(values: &[u32]) -> Self {
        let mut v = values.to_vec();
        v.sort_unstable();
        Self {
            p50: nearest_rank(&v, 0.5).unwrap_or(0),
            max: nearest_rank(&v, 1.0).unwrap_or(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_is_a_measured_value_at_the_right_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let p = Percentiles::of(&v);
        assert_eq!((p.p50, p.p99, p.max), (50.0, 99.0, 100.0));
        assert_eq!(nearest_rank(&v, 0.0), Some(1.0));
        assert_eq!(nearest_rank(&v, 0.95), Some(95.0));
        // 0.07 * 100 is a hair above 7 in floating point: still rank 7.
        assert_eq!(nearest_rank(&v, 0.07), Some(7.0));
        assert_eq!(nearest_rank(&v, 0.071), Some(8.0));
        assert_eq!(nearest_rank(&v, 1.5), None);
        assert_eq!(nearest_rank(&v, f64::NAN), None);
        // Even count: the lower middle value, no interpolation.
        assert_eq!(nearest_rank(&[1.0, 2.0, 3.0, 4.0], 0.5), Some(2.0));
        assert_eq!(Percentiles::of(&[]), Percentiles::default());
        assert_eq!(Percentiles::of(&[3.0]).p99, 3.0);
        assert_eq!(CountStats::of(&[7, 5, 6, 9]), CountStats { p50: 6, max: 9 });
        assert_eq!(CountStats::of(&[]), CountStats::default());
    }

    #[test]
    fn non_finite_values_are_left_out() {
        assert_eq!(
            sorted_finite([2.0, f64::INFINITY, -1.0, f64::NAN]),
            [-1.0, 2.0]
        );
        assert_eq!(Percentiles::of(&[f64::NAN]), Percentiles::default());
    }
}
