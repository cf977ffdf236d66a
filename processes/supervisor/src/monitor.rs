//! What the supervisor does while a run goes: shows simulated time and watches the heartbeats.

use crate::progress::ProgressBar;
use crate::HeartbeatWatch;
use fairway_transport::{Bus, BusError, Sub};
use fairway_types::{services, ClockTick, Heartbeat};
use std::time::{Duration, Instant};

/// A process silent this long is reported (it may be hung: alive, but not working).
pub const HEARTBEAT_TIMEOUT: Duration = Duration::from_secs(5);

/// How long one [`Monitor::wait`] waits for a clock tick.
const WAKE: Duration = Duration::from_millis(100);

/// The run monitor: the progress bar on the plant's clock and the heartbeat watch. Without a
/// bus (it could not be opened) it only paces the supervision loop.
pub struct Monitor {
    clock: Option<Sub<ClockTick>>,
    health: Option<Sub<Heartbeat>>,
    watch: HeartbeatWatch,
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
            watch: HeartbeatWatch::default(),
            bar: ProgressBar::new(duration_s, progress),
        }
    }

    /// Waits up to 100 ms for the next tick, shows its time and reports processes that have
    /// gone silent.
    pub fn wait(&mut self) {
        match self.clock.as_mut() {
            Some(c) => {
                c.wait(WAKE);
                if let Ok(Some((_, t))) = c.latest() {
                    self.bar.update(t.sim_time_ns as f64 * 1e-9);
                }
            }
            None => std::thread::sleep(WAKE),
        }
        if let Some(h) = self.health.as_mut() {
            let now = Instant::now();
            let watch = &mut self.watch;
            let _ = h.drain(|_, beat| watch.beat(beat.role, now));
            for role in watch.newly_silent(now, HEARTBEAT_TIMEOUT) {
                tracing::warn!(
                    "{} has sent no heartbeat for {HEARTBEAT_TIMEOUT:?}",
                    role.name()
                );
            }
        }
    }

    /// Ends the progress line.
    pub fn finish(&mut self) {
        self.bar.finish();
    }
}
