//! Deadlines on inputs: how a consumer judges a received sample's age (time passed in).
//!
//! A consumer keeps one [`Deadline`] per input and asks it, every cycle, whether the newest
//! sample is fresh: its header's simulated time no more than the deadline before the consumer's
//! own time (its newest own-ship state). A stale sample is refused (the consumer applies its
//! documented reaction instead), counted in [`Deadline::stale_total`] (which goes into the
//! heartbeat's `stale_samples`), and the change to and from stale is logged once each. An input
//! never received is stale once the deadline has passed since the consumer's first cycle, so a
//! producer that never starts is noticed as well.

use fairway_types::SampleHeader;

/// One input's deadline.
#[derive(Debug, Clone)]
pub struct Deadline {
    name: &'static str,
    deadline_ns: u64,
    started_ns: Option<u64>,
    stale: bool,
    stale_total: u64,
}

impl Deadline {
    /// A deadline of `deadline_ns` on the input `name` (for the log).
    pub fn new(name: &'static str, deadline_ns: u64) -> Self {
        Self {
            name,
            deadline_ns,
            started_ns: None,
            stale: false,
            stale_total: 0,
        }
    }

    /// Whether the input whose newest sample carries `header` (`None`: none yet) is fresh at
    /// `now_ns`. Counts and logs stale uses.
    pub fn fresh(&mut self, header: Option<&SampleHeader>, now_ns: u64) -> bool {
        self.fresh_age(header.map(|h| now_ns.saturating_sub(h.sim_time_ns)), now_ns)
    }

    /// As [`Deadline::fresh`] for an age the caller measured (`None`: nothing received yet).
    pub fn fresh_age(&mut self, age_ns: Option<u64>, now_ns: u64) -> bool {
        let started = *self.started_ns.get_or_insert(now_ns);
        let age_ns = age_ns.unwrap_or(now_ns.saturating_sub(started));
        let stale = age_ns > self.deadline_ns;
        if stale {
            self.stale_total += 1;
        }
        if stale != self.stale {
            self.stale = stale;
            let t_s = now_ns as f64 * 1e-9;
            if stale {
                tracing::warn!(
                    "t = {t_s:.2} s: {} is stale ({:.2} s old, deadline {:.2} s)",
                    self.name,
                    age_ns as f64 * 1e-9,
                    self.deadline_ns as f64 * 1e-9
                );
            } else {
                tracing::info!("t = {t_s:.2} s: {} is fresh again", self.name);
            }
        }
        !stale
    }

    /// The newest sample if it is fresh ([`Deadline::fresh`]), else `None`.
    pub fn filter<T: Copy>(
        &mut self,
        sample: Option<(SampleHeader, T)>,
        now_ns: u64,
    ) -> Option<(SampleHeader, T)> {
        let fresh = self.fresh(sample.as_ref().map(|(h, _)| h), now_ns);
        sample.filter(|_| fresh)
    }

    /// The age of the newest sample of the process's own time base (the own-ship state) in
    /// simulated ns, from the wall time since it was published scaled by `time_scale`: how a
    /// realtime consumer notices that the plant's state stopped (in lockstep it cannot: the
    /// state of a tick is published before the tick).
    pub fn wall_age_ns(header: &SampleHeader, time_scale: f64) -> u64 {
        let wall = crate::mono_now_ns().saturating_sub(header.publish_mono_ns);
        (wall as f64 * time_scale) as u64
    }

    /// Whether the last check found the input stale.
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Stale uses refused so far.
    pub fn stale_total(&self) -> u64 {
        self.stale_total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    fn at(t_ns: u64) -> SampleHeader {
        SampleHeader {
            sim_time_ns: t_ns,
            ..Default::default()
        }
    }

    #[test]
    fn ages_are_judged_against_the_deadline_and_stale_uses_counted() {
        let mut d = Deadline::new("tracks", S);
        assert!(d.fresh(Some(&at(0)), S), "exactly the deadline is fresh");
        assert!(!d.fresh(Some(&at(0)), S + 1));
        assert!(d.is_stale());
        assert!(!d.fresh(Some(&at(0)), 2 * S));
        assert_eq!(d.stale_total(), 2);
        assert!(d.fresh(Some(&at(2 * S)), 2 * S));
        assert!(!d.is_stale());
        assert_eq!(d.filter(Some((at(0), 5)), 3 * S), None);
        assert_eq!(
            d.filter(Some((at(3 * S), 5)), 3 * S).map(|(_, v)| v),
            Some(5)
        );
    }

    #[test]
    fn an_input_never_received_goes_stale_after_the_deadline_from_the_start() {
        let mut d = Deadline::new("tracks", S);
        assert!(d.fresh(None, 10 * S), "the first cycle starts the clock");
        assert!(d.fresh(None, 11 * S));
        assert!(!d.fresh(None, 11 * S + 1));
    }
}
