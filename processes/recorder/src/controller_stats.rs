//! The `nmpc` and `observer` blocks of `summary.json`, from the NMPC's statuses and the
//! observer's estimates paired with the plant's truth.

use fairway_runfiles::stats::{CountStats, Percentiles};
use fairway_runfiles::summary::{NmpcSummary, ObserverSummary};
use fairway_types::{
    ControllerKind, DisturbanceEstimate, NmpcStatus, SolverOutcome, TrueDisturbance,
};
use std::collections::BTreeMap;

/// Summarises the `NmpcStatus` samples of a run (one per NMPC sample, in any order); `None`
/// without any.
///
/// Solves that did not run (`NotRun`: no data yet) count in neither the timing nor the
/// failures; `failures` are the solves whose outcome was not applied (anything but `Solved`
/// and `AlmostSolved`); `fallback_steps` counts the statuses with the baseline (`Pid`) in
/// charge. `solve_ms` are the wall-clock solve times the NMPC measured.
pub fn nmpc_summary<'a>(statuses: impl IntoIterator<Item = &'a NmpcStatus>) -> Option<NmpcSummary> {
    let is = |s: &NmpcStatus, o: SolverOutcome| s.solver_status == o as u32;
    let statuses: Vec<&NmpcStatus> = statuses.into_iter().collect();
    if statuses.is_empty() {
        return None;
    }
    let ran: Vec<&NmpcStatus> = statuses
        .iter()
        .copied()
        .filter(|s| !is(s, SolverOutcome::NotRun))
        .collect();
    let ms: Vec<f64> = ran.iter().map(|s| s.solve_time_ns as f64 * 1e-6).collect();
    let its: Vec<u32> = ran.iter().map(|s| s.iterations).collect();
    let failures = ran
        .iter()
        .filter(|s| !is(s, SolverOutcome::Solved) && !is(s, SolverOutcome::AlmostSolved))
        .count() as u32;
    let fallback_steps = statuses
        .iter()
        .filter(|s| s.in_charge == ControllerKind::Pid as u32)
        .count() as u32;
    Some(NmpcSummary {
        solve_ms: Percentiles::of(&ms),
        iterations: CountStats::of(&its),
        solves: ran.len() as u32,
        failures,
        fallback_steps,
    })
}

/// The `observer` block: error statistics of the estimates paired by tick with the true
/// generalised disturbance (the estimate of plant tick k is stamped from that tick's state),
/// over the healthy, finite pairs; `None` when there is none.
pub fn observer_summary(
    estimates: &BTreeMap<u64, DisturbanceEstimate>,
    truth: &BTreeMap<u64, TrueDisturbance>,
) -> Option<ObserverSummary> {
    let mut sum_sq = [0.0; 3];
    let mut max_abs: [f64; 3] = [0.0; 3];
    let (mut n, mut unhealthy, mut non_finite) = (0usize, 0usize, 0usize);
    for (tick, e) in estimates {
        let Some(t) = truth.get(tick) else {
            continue;
        };
        if e.healthy == 0 {
            unhealthy += 1;
            continue;
        }
        let (estimate, truth) = (e.tau_hat.to_array(), t.total_equivalent.to_array());
        if !estimate.iter().chain(&truth).all(|x| x.is_finite()) {
            non_finite += 1;
            continue;
        }
        for i in 0..3 {
            let d = estimate[i] - truth[i];
            sum_sq[i] += d * d;
            max_abs[i] = max_abs[i].max(d.abs());
        }
        n += 1;
    }
    (n > 0).then(|| ObserverSummary {
        rmse_n: sum_sq.map(|s| (s / n as f64).sqrt()),
        max_abs_n: max_abs,
        samples: n,
        unhealthy_skipped: unhealthy,
        non_finite_skipped: non_finite,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::BodyForce;

    fn status(outcome: SolverOutcome, ms: u64, in_charge: ControllerKind) -> NmpcStatus {
        NmpcStatus {
            solve_time_ns: ms * 1_000_000,
            iterations: 6,
            solver_status: outcome as u32,
            in_charge: in_charge as u32,
            ..Default::default()
        }
    }

    #[test]
    fn nmpc_block_counts_failures_fallback_and_nearest_rank_times() {
        let ok = status(SolverOutcome::Solved, 1, ControllerKind::Nmpc);
        let almost = status(SolverOutcome::AlmostSolved, 3, ControllerKind::Nmpc);
        let bad = status(SolverOutcome::Infeasible, 2, ControllerKind::Pid);
        let s = nmpc_summary(&[ok, ok, almost, bad]).unwrap();
        assert_eq!((s.solves, s.failures, s.fallback_steps), (4, 1, 1));
        assert_eq!(s.iterations, CountStats { p50: 6, max: 6 });
        // Nearest rank over [1, 1, 2, 3] ms: the 2nd value is the median.
        assert_eq!(
            (s.solve_ms.p50, s.solve_ms.p99, s.solve_ms.max),
            (1.0, 3.0, 3.0)
        );
        assert_eq!(nmpc_summary(&[]), None);
    }

    #[test]
    fn not_run_counts_neither_time_nor_failure() {
        let nr = status(SolverOutcome::NotRun, 9, ControllerKind::Pid);
        let s = nmpc_summary(&[nr]).unwrap();
        assert_eq!((s.solves, s.failures, s.fallback_steps), (0, 0, 1));
        assert_eq!(s.solve_ms.max, 0.0);
    }

    fn est(x: f64, healthy: u32) -> DisturbanceEstimate {
        DisturbanceEstimate {
            tau_hat: BodyForce::from_array([x, -x, 2.0 * x]),
            healthy,
            resets: 0,
        }
    }

    fn truth(x: f64) -> TrueDisturbance {
        TrueDisturbance {
            total_equivalent: BodyForce::from_array([x, -x, 2.0 * x]),
            ..Default::default()
        }
    }

    #[test]
    fn observer_block_pairs_by_tick_over_healthy_finite_estimates() {
        let e = BTreeMap::from([
            (1, est(13.0, 1)),
            (2, est(6.0, 1)),
            (3, est(500.0, 0)),
            (4, est(f64::NAN, 1)),
            (9, est(1e9, 1)),
        ]);
        let t = BTreeMap::from([
            (1, truth(10.0)),
            (2, truth(10.0)),
            (3, truth(0.0)),
            (4, truth(0.0)),
        ]);
        let b = observer_summary(&e, &t).unwrap();
        assert_eq!(
            (b.samples, b.unhealthy_skipped, b.non_finite_skipped),
            (2, 1, 1)
        );
        // Errors 3 and -4 (and their multiples on the other axes).
        assert!((b.rmse_n[0] - 12.5f64.sqrt()).abs() < 1e-12);
        assert!((b.rmse_n[2] - 50.0f64.sqrt()).abs() < 1e-12);
        assert_eq!(b.max_abs_n, [4.0, 4.0, 8.0]);
        assert!(observer_summary(&BTreeMap::new(), &t).is_none());
        let all_unhealthy = BTreeMap::from([(1, est(1.0, 0))]);
        assert!(observer_summary(&all_unhealthy, &t).is_none());
    }
}
