//! Statistics of solves: percentiles, and the `nmpc` object of a run's `summary.json`.

use fairway_types::{ControllerKind, NmpcStatus, SolverOutcome};
use serde::Serialize;

/// Median, 99th percentile and maximum (nearest rank; 0 for no values).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl Percentiles {
    /// Of `values` (NaN ignored).
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        Self {
            p50: nearest_rank(&v, 0.5),
            p99: nearest_rank(&v, 0.99),
            max: v[v.len() - 1],
        }
    }
}

/// The nearest-rank percentile of sorted `v`: the smallest value with at least `p` of the
/// values at or below it.
fn nearest_rank(v: &[f64], p: f64) -> f64 {
    let rank = (p * v.len() as f64).ceil().max(1.0) as usize;
    v[rank.min(v.len()) - 1]
}

/// Median and maximum of a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct CountStats {
    /// Median (nearest rank).
    pub p50: u32,
    /// Maximum.
    pub max: u32,
}

impl CountStats {
    /// Of `values`.
    pub fn of(values: &[u32]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v = values.to_vec();
        v.sort_unstable();
        let rank = (0.5 * v.len() as f64).ceil().max(1.0) as usize;
        Self {
            p50: v[rank - 1],
            max: v[v.len() - 1],
        }
    }
}

/// `summary.json`'s `nmpc` object.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct NmpcSummary {
    /// Wall time per solve \[ms\], over the statuses of solves that ran.
    pub solve_ms: Percentiles,
    /// Interior-point iterations per solve (summed over SQP iterations).
    pub iterations: CountStats,
    /// Solves that ran.
    pub solves: u32,
    /// Solves whose outcome was not applied (infeasible, limit, failed).
    pub failures: u32,
    /// Statuses (NMPC samples) with the baseline in charge.
    pub fallback_steps: u32,
}

/// Summarises the `NmpcStatus` samples of a run (one per NMPC sample, in any order).
///
/// Solves that did not run (`NotRun`: no data yet) count in neither the timing nor the
/// failures; `fallback_steps` counts the statuses whose `in_charge` is the baseline (`Pid`).
///
/// ```
/// use fairway_nmpc::summary::summarize;
/// use fairway_types::{ControllerKind, NmpcStatus, SolverOutcome};
/// let ok = NmpcStatus { solver_status: SolverOutcome::Solved as u32, solve_time_ns: 1_000_000, iterations: 6, in_charge: ControllerKind::Nmpc as u32, ..Default::default() };
/// let bad = NmpcStatus { solver_status: SolverOutcome::Infeasible as u32, in_charge: ControllerKind::Pid as u32, ..ok };
/// let s = summarize(&[ok, ok, bad]);
/// assert_eq!((s.failures, s.fallback_steps, s.iterations.max), (1, 1, 6));
/// assert_eq!(s.solve_ms.p50, 1.0);
/// ```
pub fn summarize(statuses: &[NmpcStatus]) -> NmpcSummary {
    let ran: Vec<&NmpcStatus> = statuses
        .iter()
        .filter(|s| s.solver_status != SolverOutcome::NotRun as u32)
        .collect();
    let ms: Vec<f64> = ran.iter().map(|s| s.solve_time_ns as f64 * 1e-6).collect();
    let its: Vec<u32> = ran.iter().map(|s| s.iterations).collect();
    let failures = ran
        .iter()
        .filter(|s| {
            !SolverOutcome::from_u32(s.solver_status).is_some_and(SolverOutcome::is_solution)
        })
        .count() as u32;
    let fallback_steps = statuses
        .iter()
        .filter(|s| s.in_charge == ControllerKind::Pid as u32)
        .count() as u32;
    NmpcSummary {
        solve_ms: Percentiles::of(&ms),
        iterations: CountStats::of(&its),
        solves: ran.len() as u32,
        failures,
        fallback_steps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let p = Percentiles::of(&v);
        assert_eq!((p.p50, p.p99, p.max), (50.0, 99.0, 100.0));
        assert_eq!(Percentiles::of(&[]), Percentiles::default());
        assert_eq!(Percentiles::of(&[3.0]).p99, 3.0);
        assert_eq!(CountStats::of(&[7, 5, 6, 9]), CountStats { p50: 6, max: 9 });
    }

    #[test]
    fn not_run_counts_neither_time_nor_failure() {
        let nr = NmpcStatus {
            solver_status: SolverOutcome::NotRun as u32,
            solve_time_ns: 9_000_000,
            ..Default::default()
        };
        let s = summarize(&[nr]);
        assert_eq!(s.failures, 0);
        assert_eq!(s.solve_ms.max, 0.0);
    }
}
