//! The main loop of a periodic participant (controllers, guidance): one implementation of the
//! lockstep and the realtime schedule, so a process supplies only its step.

use crate::health::HealthReporter;
use crate::lockstep::LockstepParticipant;
use crate::{Bus, BusError, Sub};
use fairway_types::{services, ClockTick, HealthState, TICK_FLAG_FINAL};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How a periodic participant is paced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// Every plant tick, acknowledged after the step; the step decides itself whether its own
    /// (longer) period is due.
    Lockstep,
    /// Wake on an absolute schedule of this wall period, never waiting for anyone.
    Realtime(Duration),
}

impl Pace {
    /// Lockstep, or realtime at `rate_hz` of simulated time on a clock running `time_scale`
    /// times faster than the wall.
    pub fn for_rate(lockstep: bool, rate_hz: f64, time_scale: f64) -> Self {
        if lockstep {
            Self::Lockstep
        } else {
            Self::Realtime(Duration::from_secs_f64(1.0 / rate_hz / time_scale))
        }
    }
}

/// The schedule and health reporting of one periodic participant.
pub struct PeriodicDriver {
    health: HealthReporter,
    schedule: Schedule,
}

enum Schedule {
    Lockstep(Box<LockstepParticipant>),
    Realtime {
        clock: Box<Sub<ClockTick>>,
        period: Duration,
    },
}

impl PeriodicDriver {
    /// Opens the clock side of `pace` and the heartbeat on `bus`.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn new(bus: &Bus, pace: Pace) -> Result<Self, BusError> {
        let schedule = match pace {
            Pace::Lockstep => Schedule::Lockstep(Box::new(LockstepParticipant::new(bus)?)),
            Pace::Realtime(period) => Schedule::Realtime {
                clock: Box::new(bus.subscriber(services::CLOCK, 1)?),
                period,
            },
        };
        Ok(Self {
            health: HealthReporter::new(bus)?,
            schedule,
        })
    }

    /// Runs `step` until the final tick or a stop request, and reports health meanwhile.
    ///
    /// `step(tick, health)` gets the lockstep tick being handled (`None` in realtime: read the
    /// newest samples) and returns the simulated time it acted on, if any. On the final tick
    /// participants acknowledge without stepping.
    ///
    /// # Errors
    /// [`BusError`] from the transport or from `step`.
    pub fn run(
        mut self,
        stop: &AtomicBool,
        mut step: impl FnMut(Option<u64>, &mut HealthReporter) -> Result<Option<u64>, BusError>,
    ) -> Result<(), BusError> {
        let health = &mut self.health;
        health.set_state(HealthState::Running);
        match &mut self.schedule {
            Schedule::Lockstep(lockstep) => {
                while !stop.load(Ordering::Relaxed) {
                    let Some(tick) = lockstep.next_tick(Duration::from_millis(100))? else {
                        health.publish_if_due();
                        continue;
                    };
                    let cycle = Instant::now();
                    let last = tick.flags & TICK_FLAG_FINAL != 0;
                    if !last {
                        step(Some(tick.tick), health)?;
                    }
                    lockstep.done(&tick)?;
                    health.cycle(tick.sim_time_ns, cycle.elapsed());
                    if last {
                        break;
                    }
                }
            }
            Schedule::Realtime { clock, period } => {
                let start = Instant::now();
                let mut k: u32 = 0;
                while !stop.load(Ordering::Relaxed) {
                    let cycle = Instant::now();
                    match step(None, health)? {
                        Some(t) => health.cycle(t, cycle.elapsed()),
                        None => health.publish_if_due(),
                    }
                    if matches!(clock.latest()?, Some((_, t)) if t.flags & TICK_FLAG_FINAL != 0) {
                        break;
                    }
                    k += 1;
                    // Absolute schedule: sleep errors never accumulate into drift.
                    if let Some(left) = (start + *period * k).checked_duration_since(Instant::now())
                    {
                        std::thread::sleep(left);
                    }
                }
            }
        }
        health.set_state(HealthState::Stopping);
        health.publish_if_due();
        Ok(())
    }
}
