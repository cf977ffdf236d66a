//! Who should drive the boat when solves fail, by the NMPC's own count: plain logic, fed with
//! one outcome per solve. The helm applies the same rule to the proposals and decides; the
//! NMPC uses its count to drop a plan that says nothing any more and reports it in its status.
//!
//! ```text
//!                 success: apply the solution
//!              +-------+
//!              v       |
//!          +--------------+  failure n < 3: apply the shifted previous plan's next input
//!          | NMPC in      | ------+
//!          | charge       | <-----+
//!          +--------------+
//!   2 successes |    ^  3rd failure in a row
//!   in a row    |    |  (the baseline's command from then on)
//!               |    v
//!          +--------------+  failure, or fewer than 2 successes in a row:
//!          | baseline in  |  the helm forwards the baseline's proposal
//!          | charge       |
//!          +--------------+
//! ```
//!
//! The thresholds are `[nmpc] failures_to_fallback` (3) and `successes_to_recover` (2).

/// Who is in charge of the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InCharge {
    /// The NMPC (its solution, or its shifted previous plan after a failure).
    Nmpc,
    /// The baseline LOS + PID (the helm forwards its proposal).
    Baseline,
}

/// What to apply after a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// The new solution's first input.
    ApplySolution,
    /// The shifted previous plan's next input.
    ApplyPreviousPlan,
    /// The baseline's command (the NMPC proposes its shifted plan, marked as a failure).
    ApplyBaseline,
}

/// Thresholds of the state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FallbackPolicy {
    /// Failures in a row after which the baseline takes over (>= 1).
    pub failures_to_fallback: u32,
    /// Successes in a row after which the NMPC takes back over (>= 1).
    pub successes_to_recover: u32,
}

impl Default for FallbackPolicy {
    fn default() -> Self {
        Self {
            failures_to_fallback: 3,
            successes_to_recover: 2,
        }
    }
}

/// The state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fallback {
    policy: FallbackPolicy,
    failures: u32,
    successes: u32,
    in_charge: InCharge,
}

impl Fallback {
    /// NMPC in charge, no history.
    pub fn new(policy: FallbackPolicy) -> Self {
        Self {
            policy,
            failures: 0,
            successes: 0,
            in_charge: InCharge::Nmpc,
        }
    }

    /// Records one solve (`applied`: Solved or AlmostSolved) and says what to apply.
    pub fn on_solve(&mut self, applied: bool) -> Action {
        if applied {
            self.failures = 0;
            self.successes = self.successes.saturating_add(1);
            if self.in_charge == InCharge::Baseline
                && self.successes >= self.policy.successes_to_recover
            {
                self.in_charge = InCharge::Nmpc;
            }
        } else {
            self.successes = 0;
            self.failures = self.failures.saturating_add(1);
            if self.failures >= self.policy.failures_to_fallback {
                self.in_charge = InCharge::Baseline;
            }
        }
        match (self.in_charge, applied) {
            (InCharge::Baseline, _) => Action::ApplyBaseline,
            (InCharge::Nmpc, true) => Action::ApplySolution,
            (InCharge::Nmpc, false) => Action::ApplyPreviousPlan,
        }
    }

    /// Who is in charge now.
    pub fn in_charge(&self) -> InCharge {
        self.in_charge
    }

    /// Failed solves in a row.
    pub fn consecutive_failures(&self) -> u32 {
        self.failures
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_failures_hand_over_and_two_successes_take_back() {
        let mut f = Fallback::new(FallbackPolicy::default());
        assert_eq!(f.on_solve(true), Action::ApplySolution);
        assert_eq!(f.on_solve(false), Action::ApplyPreviousPlan);
        assert_eq!(f.on_solve(false), Action::ApplyPreviousPlan);
        assert_eq!(f.in_charge(), InCharge::Nmpc);
        assert_eq!(f.on_solve(false), Action::ApplyBaseline);
        assert_eq!(f.in_charge(), InCharge::Baseline);
        assert_eq!(f.consecutive_failures(), 3);
        // One success is not enough, a failure resets the count.
        assert_eq!(f.on_solve(true), Action::ApplyBaseline);
        assert_eq!(f.on_solve(false), Action::ApplyBaseline);
        assert_eq!(f.on_solve(true), Action::ApplyBaseline);
        assert_eq!(f.on_solve(true), Action::ApplySolution);
        assert_eq!(f.in_charge(), InCharge::Nmpc);
    }

    #[test]
    fn a_success_resets_the_failure_count() {
        let mut f = Fallback::new(FallbackPolicy::default());
        for _ in 0..10 {
            assert_eq!(f.on_solve(false), Action::ApplyPreviousPlan);
            assert_eq!(f.on_solve(false), Action::ApplyPreviousPlan);
            assert_eq!(f.on_solve(true), Action::ApplySolution);
        }
        assert_eq!(f.in_charge(), InCharge::Nmpc);
    }
}
