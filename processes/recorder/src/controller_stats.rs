//! Summary blocks of the NMPC and the observer (`nmpc`, `observer` in `summary.json`).

use fairway_observer::summary::{error_summary, ErrorSample, ObserverErrorSummary};
use fairway_types::{
    ControllerKind, DisturbanceEstimate, NmpcStatus, SolverOutcome, TrueDisturbance,
};
use serde::Serialize;
use std::collections::BTreeMap;

/// Percentile by linear interpolation between closest ranks; `None` for no data.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let k = (sorted.len() - 1) as f64 * p / 100.0;
    let (lo, hi) = (k.floor() as usize, k.ceil() as usize);
    Some(sorted[lo] + (sorted[hi] - sorted[lo]) * (k - lo as f64))
}

/// `nmpc.solve_ms`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveMs {
    /// Median solve time \[ms\].
    pub p50: f64,
    /// 99th percentile \[ms\].
    pub p99: f64,
    /// Maximum \[ms\].
    pub max: f64,
}

/// `nmpc.iterations`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iterations {
    /// Median interior-point iterations per solve.
    pub p50: f64,
    /// Maximum.
    pub max: u32,
}

/// The `nmpc` block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NmpcSummary {
    /// Solve times over every solve that ran.
    pub solve_ms: SolveMs,
    /// Iterations over every solve that ran.
    pub iterations: Iterations,
    /// Solves whose result was not applied (any status but Solved and AlmostSolved).
    pub solves: usize,
    /// Failed solves.
    pub failures: usize,
    /// NMPC steps with the baseline in charge.
    pub fallback_steps: usize,
}

/// The `nmpc` block from every status the NMPC published; `None` when it never ran.
pub fn nmpc_summary(statuses: &[NmpcStatus]) -> Option<NmpcSummary> {
    let ran: Vec<&NmpcStatus> = statuses
        .iter()
        .filter(|s| s.solver_status != SolverOutcome::NotRun as u32)
        .collect();
    if statuses.is_empty() {
        return None;
    }
    let mut ms: Vec<f64> = ran.iter().map(|s| s.solve_time_ns as f64 * 1e-6).collect();
    ms.sort_by(f64::total_cmp);
    let mut it: Vec<f64> = ran.iter().map(|s| f64::from(s.iterations)).collect();
    it.sort_by(f64::total_cmp);
    let applied = |s: &&NmpcStatus| {
        s.solver_status == SolverOutcome::Solved as u32
            || s.solver_status == SolverOutcome::AlmostSolved as u32
    };
    Some(NmpcSummary {
        solve_ms: SolveMs {
            p50: percentile(&ms, 50.0).unwrap_or(0.0),
            p99: percentile(&ms, 99.0).unwrap_or(0.0),
            max: ms.last().copied().unwrap_or(0.0),
        },
        iterations: Iterations {
            p50: percentile(&it, 50.0).unwrap_or(0.0),
            max: ran.iter().map(|s| s.iterations).max().unwrap_or(0),
        },
        solves: ran.len(),
        failures: ran.iter().filter(|s| !applied(s)).count(),
        fallback_steps: statuses
            .iter()
            .filter(|s| s.in_charge == ControllerKind::Pid as u32)
            .count(),
    })
}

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
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), Some(2.5));
        assert_eq!(percentile(&v, 100.0), Some(4.0));
        assert_eq!(percentile(&[], 50.0), None);
    }

    #[test]
    fn nmpc_block_counts_failures_and_fallback() {
        let s = |status: SolverOutcome, ns: u64, it: u32, charge: ControllerKind| NmpcStatus {
            solver_status: status as u32,
            solve_time_ns: ns,
            iterations: it,
            in_charge: charge as u32,
            ..Default::default()
        };
        let all = [
            s(SolverOutcome::Solved, 1_000_000, 10, ControllerKind::Nmpc),
            s(
                SolverOutcome::AlmostSolved,
                3_000_000,
                20,
                ControllerKind::Nmpc,
            ),
            s(
                SolverOutcome::Infeasible,
                2_000_000,
                30,
                ControllerKind::Pid,
            ),
            s(SolverOutcome::NotRun, 0, 0, ControllerKind::Pid),
        ];
        let b = nmpc_summary(&all).unwrap();
        assert_eq!(b.solves, 3);
        assert_eq!(b.failures, 1);
        assert_eq!(b.fallback_steps, 2);
        assert_eq!(b.solve_ms.p50, 2.0);
        assert_eq!(b.solve_ms.max, 3.0);
        assert_eq!(b.iterations.max, 30);
        assert!(nmpc_summary(&[]).is_none());
    }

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
