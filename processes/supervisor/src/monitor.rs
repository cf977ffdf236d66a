//! What the supervisor sees of a run while it goes: simulated time (for the progress bar and
//! the fault schedule in realtime) and every process's last heartbeat.

use crate::progress::ProgressBar;
use fairway_transport::{Bus, BusError, Sub};
use fairway_types::{services, ClockTick, Heartbeat, ProcessRole};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The run monitor: the progress bar on the plant's clock and the heartbeats. Without a bus
/// (it could not be opened) it only paces the supervision loop.
pub struct Monitor {
    clock: Option<Sub<ClockTick>>,
    health: Option<Sub<Heartbeat>>,
    beats: BTreeMap<(u32, u32), (Heartbeat, Instant)>,
    sim_time_s: Option<f64>,
    bar: ProgressBar,
}

impl Monitor {
    /// A monitor on the supervisor's `bus` for a run of `duration_s`; `progress = false` shows
    /// no bar.
    pub fn new(bus: &Result<Bus, BusError>, duration_s: f64, progress: bool) -> Self {
        let clock = match bus {
            Ok(b) => b.subscriber(services::CLOCK, 1).ok(),
            Err(e) => {
                tracing::warn!("no progress display: {e}");
                None
            }
        };
        let health = bus.as_ref().ok().and_then(|b| {
            b.subscriber(services::HEALTH, services::RECORDER_BUFFER)
                .ok()
        });
        Self {
            clock,
            health,
            beats: BTreeMap::new(),
            sim_time_s: None,
            bar: ProgressBar::new(duration_s, progress),
        }
    }

    /// Waits up to `timeout` for the next tick, then [`Monitor::poll`]s.
    pub fn wait(&mut self, timeout: Duration) {
        match self.clock.as_mut() {
            Some(c) => {
                c.wait(timeout);
            }
            None => std::thread::sleep(timeout),
        }
        self.poll();
    }

    /// Takes the newest tick (shown on the bar) and the heartbeats, without waiting.
    pub fn poll(&mut self) {
        if let Some(c) = self.clock.as_mut() {
            if let Ok(Some((_, t))) = c.latest() {
                let sim_s = t.sim_time_ns as f64 * 1e-9;
                self.sim_time_s = Some(sim_s);
                self.bar.update(sim_s);
            }
        }
        if let Some(h) = self.health.as_mut() {
            let now = Instant::now();
            let beats = &mut self.beats;
            let _ = h.drain(|_, beat| {
                beats.insert((beat.role, beat.pid), (*beat, now));
            });
        }
    }

    /// Simulated time of the newest tick; `None` before the first.
    pub fn sim_time_s(&self) -> Option<f64> {
        self.sim_time_s
    }

    /// The last heartbeat of `role` from process `pid`, with the wall time it arrived.
    pub fn last_beat(&self, role: ProcessRole, pid: u32) -> Option<(Heartbeat, Instant)> {
        self.beats.get(&(role as u32, pid)).copied()
    }

    /// Ends the progress line.
    pub fn finish(&mut self) {
        self.bar.finish();
    }
}
