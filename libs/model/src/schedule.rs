//! Fixed-rate schedules on simulated time (the caller passes the time in).

/// Steps due at 0, T, 2T, ... of simulated time. A step taken late consumes every slot up to its
/// time instead of catching up in a burst, so the schedule stays on its grid whatever the
/// caller's tick jitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RateGrid {
    period_ns: u64,
    next_due_ns: u64,
    last_ns: Option<u64>,
}

impl RateGrid {
    /// A grid of `rate_hz` (validated positive by the scenario), starting at time 0.
    pub fn from_rate_hz(rate_hz: f64) -> Self {
        Self {
            period_ns: (1e9 / rate_hz).round().max(1.0) as u64,
            next_due_ns: 0,
            last_ns: None,
        }
    }

    /// Whether a step is due at `t_ns`.
    pub fn due(&self, t_ns: u64) -> bool {
        t_ns >= self.next_due_ns
    }

    /// Takes the step at `t_ns`: consumes every slot up to it and returns the time since the
    /// previous step \[s\] (0 for the first).
    pub fn step(&mut self, t_ns: u64) -> f64 {
        let dt_s = self
            .last_ns
            .map_or(0.0, |t| t_ns.saturating_sub(t) as f64 * 1e-9);
        self.last_ns = Some(t_ns);
        while self.next_due_ns <= t_ns {
            self.next_due_ns += self.period_ns;
        }
        dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_stay_on_the_grid_and_report_the_elapsed_time() {
        let mut g = RateGrid::from_rate_hz(10.0);
        assert!(g.due(0));
        assert_eq!(g.step(0), 0.0);
        assert!(!g.due(50_000_000) && g.due(100_000_000));
        // Late by 30 ms: the next slot is still 200 ms, not 230 ms.
        assert!((g.step(130_000_000) - 0.13).abs() < 1e-12);
        assert!(!g.due(199_999_999) && g.due(200_000_000));
        // Far late: the missed slots are skipped, not replayed.
        g.step(1_050_000_000);
        assert!(!g.due(1_099_000_000) && g.due(1_100_000_000));
    }
}
