//! Heartbeats: every process reports liveness and counters on `fairway/health` about ten times
//! per wall second, whatever its own rate.

use crate::{mono_now_ns, Bus, BusError, Pub, Stamp};
use fairway_types::{services, HealthState, Heartbeat};
use std::time::{Duration, Instant};

/// Wall-clock period of heartbeats.
pub const HEARTBEAT_PERIOD: Duration = Duration::from_millis(100);

/// Publishes this process's [`Heartbeat`] when one is due.
pub struct HealthReporter {
    publisher: Pub<Heartbeat>,
    beat: Heartbeat,
    last: Option<Instant>,
}

impl HealthReporter {
    /// Opens the health service for this bus's role.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn new(bus: &Bus) -> Result<Self, BusError> {
        Ok(Self {
            publisher: bus.publisher(services::HEALTH)?,
            beat: Heartbeat {
                role: bus.role() as u32,
                state: HealthState::Starting as u32,
                pid: std::process::id(),
                ..Default::default()
            },
            last: None,
        })
    }

    /// Counters, to be updated by the process.
    pub fn counters(&mut self) -> &mut Heartbeat {
        &mut self.beat
    }

    /// Sets the reported state and publishes at once if it changed.
    pub fn set_state(&mut self, state: HealthState) {
        if self.beat.state != state as u32 {
            self.beat.state = state as u32;
            self.last = None;
        }
    }

    /// Records one cycle (its wall duration) and publishes if a heartbeat is due.
    /// A failed send is counted, never fatal: health must not take the process down.
    pub fn cycle(&mut self, sim_time_ns: u64, cycle: Duration) {
        self.beat.cycles += 1;
        self.beat.sim_time_ns = sim_time_ns;
        self.beat.last_cycle_ns = cycle.as_nanos() as u64;
        self.publish_if_due();
    }

    /// Publishes if a heartbeat is due.
    pub fn publish_if_due(&mut self) {
        if self.last.is_some_and(|t| t.elapsed() < HEARTBEAT_PERIOD) {
            return;
        }
        self.last = Some(Instant::now());
        let stamp = Stamp {
            sim_time_ns: self.beat.sim_time_ns,
            origin_mono_ns: mono_now_ns(),
            ..Default::default()
        };
        if self.publisher.send(stamp, &self.beat).is_err() {
            self.beat.errors += 1;
        }
    }
}
