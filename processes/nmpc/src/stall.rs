//! The `stall_solve` fault: the first solve at or after `at_s` takes `duration_s` longer.
//!
//! Realtime: the solve really is slower (the process sleeps `duration_s / time_scale` wall
//! seconds before it). Lockstep: the result of the solve is held back and published at the first
//! tick `duration_s` of simulated time later, and the NMPC publishes nothing meanwhile, so the
//! run stays deterministic and still shows a late, stale solve. Either way the other processes
//! go on as usual.

use fairway_scenario::faults::FaultKind;
use fairway_scenario::{ClockMode, Scenario};
use fairway_types::ProcessRole;
use std::time::Duration;

/// The stalls of one run, and the held-back result of the current one (lockstep).
#[derive(Debug)]
pub struct SolveStall<T> {
    /// (start, length) \[ns\], pending ones only, earliest first.
    pending: Vec<(u64, u64)>,
    lockstep: bool,
    time_scale: f64,
    busy_until_ns: Option<u64>,
    held: Option<T>,
}

/// What the caller does with this cycle (lockstep; realtime always gets `Go`).
#[derive(Debug, PartialEq)]
pub enum Stall<T> {
    /// Work as usual.
    Go,
    /// Still "solving": do nothing this cycle.
    Busy,
    /// The held result is due: publish it, then work as usual.
    Release(T),
}

impl<T> SolveStall<T> {
    /// No stalls.
    pub fn none() -> Self {
        Self {
            pending: Vec::new(),
            lockstep: false,
            time_scale: 1.0,
            busy_until_ns: None,
            held: None,
        }
    }

    /// The NMPC's `stall_solve` faults of `scenario`.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let mut pending: Vec<(u64, u64)> = scenario
            .faults
            .iter()
            .filter(|f| f.kind == FaultKind::StallSolve && f.role() == Some(ProcessRole::Nmpc))
            .map(|f| {
                (
                    (f.at_s * 1e9).round() as u64,
                    (f.duration_s.unwrap_or(0.0) * 1e9).round() as u64,
                )
            })
            .collect();
        pending.sort_unstable();
        Self {
            pending,
            lockstep: scenario.clock.mode == ClockMode::Lockstep,
            time_scale: scenario.clock.time_scale,
            busy_until_ns: None,
            held: None,
        }
    }

    /// Called at the start of every cycle at simulated time `t_ns`.
    pub fn cycle(&mut self, t_ns: u64) -> Stall<T> {
        match self.busy_until_ns {
            Some(until) if t_ns < until => Stall::Busy,
            Some(_) => {
                self.busy_until_ns = None;
                self.held.take().map_or(Stall::Go, Stall::Release)
            }
            None => Stall::Go,
        }
    }

    /// Called before a solve due at `t_ns`: true when its result is to be handed to
    /// [`SolveStall::hold`] instead of published (lockstep). In realtime it sleeps instead.
    pub fn stalls(&mut self, t_ns: u64) -> bool {
        let Some(&(at_ns, length_ns)) = self.pending.first() else {
            return false;
        };
        if t_ns < at_ns {
            return false;
        }
        self.pending.remove(0);
        tracing::warn!(
            "fault: the solve at t = {:.2} s takes {:.2} s longer",
            t_ns as f64 * 1e-9,
            length_ns as f64 * 1e-9
        );
        if self.lockstep {
            self.busy_until_ns = Some(t_ns + length_ns);
            true
        } else {
            std::thread::sleep(Duration::from_secs_f64(
                length_ns as f64 * 1e-9 / self.time_scale,
            ));
            false
        }
    }

    /// Keeps a stalled solve's result until the stall is over.
    pub fn hold(&mut self, result: T) {
        self.held = Some(result);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lockstep_stall_holds_the_result_back_for_its_duration() {
        let mut s: SolveStall<u32> = SolveStall {
            pending: vec![(2_000_000_000, 3_000_000_000)],
            lockstep: true,
            time_scale: 1.0,
            busy_until_ns: None,
            held: None,
        };
        assert_eq!(s.cycle(1_000_000_000), Stall::Go);
        assert!(!s.stalls(1_000_000_000));
        assert_eq!(s.cycle(2_000_000_000), Stall::Go);
        assert!(s.stalls(2_000_000_000));
        s.hold(7);
        assert_eq!(s.cycle(4_980_000_000), Stall::Busy);
        assert_eq!(s.cycle(5_000_000_000), Stall::Release(7));
        assert_eq!(s.cycle(5_020_000_000), Stall::Go);
        assert!(!s.stalls(5_020_000_000), "once");
    }
}
