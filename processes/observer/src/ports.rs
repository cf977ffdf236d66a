//! The observer's adapter to the bus.
//!
//! Inputs: `fairway/ownship/state` and `fairway/ownship/applied`, joined per plant tick by
//! [`TickJoiner`]. Output: `fairway/disturbance`, one sample per update, stamped from the state of
//! the tick it was computed from ([`Stamp::derived_from`]).
//!
//! - Lockstep: the observer acts on every tick: the plant sends the state and applied forces of
//!   tick k before the tick itself, so both are buffered when tick k arrives; it publishes the
//!   estimate of tick k and then acknowledges k.
//! - Realtime: it sleeps on the state service's events and handles whatever ticks arrived.
//!
//! The state is drained before the applied forces: the plant sends a tick's forces first, so
//! every drained state finds its forces already buffered.

use crate::DisturbanceObserver;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::health::HealthReporter;
use fairway_transport::lockstep::LockstepParticipant;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::Validate;
use fairway_types::{
    services, AppliedForces, ClockTick, DisturbanceEstimate, HealthState, ProcessRole,
    SampleHeader, VesselStateSample, TICK_FLAG_FINAL,
};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Subscriber depth: in realtime the observer may sleep through a few ticks.
const INPUT_BUFFER: usize = 64;
/// Forces kept waiting for their state; older ones are dropped.
const MAX_PENDING: usize = 256;
/// Longest sleep before the stop flag is checked again.
const WAKE_SLICE: Duration = Duration::from_millis(100);

/// The inputs of one plant tick; either part may be missing (lost in realtime).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickInputs {
    /// Header of the state (or of the forces when the state is missing).
    pub header: SampleHeader,
    /// The measured state.
    pub state: Option<VesselStateSample>,
    /// The forces held over the step that ended at this tick.
    pub applied: Option<AppliedForces>,
}

impl TickInputs {
    /// `[u, v, r]`, NaN when missing.
    pub fn nu(&self) -> [f64; 3] {
        self.state.map_or([f64::NAN; 3], |s| {
            [s.surge_mps, s.sway_mps, s.yaw_rate_radps]
        })
    }

    /// The applied force, NaN when missing.
    pub fn tau_applied(&self) -> [f64; 3] {
        self.applied.map_or([f64::NAN; 3], |a| a.applied.to_array())
    }
}

/// Joins states and applied forces on their tick, oldest first.
#[derive(Debug, Default)]
pub struct TickJoiner {
    states: VecDeque<(SampleHeader, VesselStateSample)>,
    applied: VecDeque<(SampleHeader, AppliedForces)>,
}

impl TickJoiner {
    /// Queues a state.
    pub fn push_state(&mut self, header: SampleHeader, state: VesselStateSample) {
        self.states.push_back((header, state));
        if self.states.len() > MAX_PENDING {
            self.states.pop_front();
        }
    }

    /// Queues applied forces.
    pub fn push_applied(&mut self, header: SampleHeader, applied: AppliedForces) {
        self.applied.push_back((header, applied));
        if self.applied.len() > MAX_PENDING {
            self.applied.pop_front();
        }
    }

    /// The next tick that is complete, or older than the newest state (its state or forces were
    /// lost); `None` while forces wait for their state.
    pub fn pop(&mut self) -> Option<TickInputs> {
        let newest = self.states.back()?.0.tick;
        let ts = self.states.front().map(|(h, _)| h.tick);
        let ta = self
            .applied
            .front()
            .map(|(h, _)| h.tick)
            .filter(|&t| t <= newest);
        let tick = match (ts, ta) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) => a,
            (None, Some(b)) => b,
            (None, None) => return None,
        };
        let state = self
            .states
            .front()
            .is_some_and(|(h, _)| h.tick == tick)
            .then(|| self.states.pop_front())
            .flatten();
        let applied = self
            .applied
            .front()
            .is_some_and(|(h, _)| h.tick == tick)
            .then(|| self.applied.pop_front())
            .flatten();
        let header = state.map(|(h, _)| h).or(applied.map(|(h, _)| h))?;
        Some(TickInputs {
            header,
            state: state.map(|(_, s)| s),
            applied: applied.map(|(_, a)| a),
        })
    }
}

/// The observer's ports.
pub struct ObserverPorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    applied: Sub<AppliedForces>,
    disturbance: Pub<DisturbanceEstimate>,
    joiner: TickJoiner,
    rejected: u64,
}

impl ObserverPorts {
    /// Opens the observer's services in the run `prefix`.
    ///
    /// # Errors
    /// [`BusError`], e.g. when another observer already publishes the estimate.
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Observer, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, INPUT_BUFFER)?,
            applied: bus.subscriber(services::OWNSHIP_APPLIED, INPUT_BUFFER)?,
            disturbance: bus.publisher(services::DISTURBANCE)?,
            joiner: TickJoiner::default(),
            rejected: 0,
            bus,
        })
    }

    /// Feeds every tick that has arrived to `observer` and publishes its estimates; returns the
    /// simulated time of the last tick handled.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn cycle(
        &mut self,
        observer: &mut DisturbanceObserver,
        health: &mut HealthReporter,
    ) -> Result<Option<u64>, BusError> {
        let joiner = &mut self.joiner;
        // Out-of-range samples are refused here (non-finite ones the observer skips itself):
        // the tick then lacks that input and the observer does not update on it.
        let rejected = &mut self.rejected;
        self.state.drain(|h, s| {
            if s.is_valid() {
                joiner.push_state(*h, *s);
            } else {
                *rejected += 1;
            }
        })?;
        self.applied.drain(|h, a| {
            if a.is_valid() {
                joiner.push_applied(*h, *a);
            } else {
                *rejected += 1;
            }
        })?;
        let mut last = None;
        let resets_before = observer.stats().resets;
        while let Some(inputs) = self.joiner.pop() {
            let t_ns = inputs.header.sim_time_ns;
            let out = observer.update(t_ns, inputs.nu(), inputs.tau_applied());
            if let crate::StepKind::Reset(cause) = out.kind {
                tracing::warn!(
                    "estimate reset at t = {:.2} s ({cause:?}); unhealthy for {:.1} s",
                    t_ns as f64 * 1e-9,
                    observer.settle_ns() as f64 * 1e-9
                );
            }
            if out.kind.publishes() {
                self.disturbance
                    .send(Stamp::derived_from(&inputs.header), &out.estimate.to_wire())?;
            }
            last = Some(t_ns);
        }
        let stats = observer.stats();
        let c = health.counters();
        c.samples_skipped = stats.inputs_skipped + self.rejected;
        c.errors += u64::from(stats.resets - resets_before);
        health.set_state(if observer.is_recovering() {
            HealthState::Degraded
        } else {
            HealthState::Running
        });
        Ok(last)
    }
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut observer: DisturbanceObserver,
    mut ports: ObserverPorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let mut health = HealthReporter::new(&ports.bus)?;
    health.set_state(HealthState::Running);
    if scenario.clock.mode == ClockMode::Lockstep {
        let mut lockstep = LockstepParticipant::new(&ports.bus)?;
        while !stop.load(Ordering::Relaxed) {
            let Some(tick) = lockstep.next_tick(WAKE_SLICE)? else {
                health.publish_if_due();
                continue;
            };
            let cycle = Instant::now();
            // On the final tick participants acknowledge without publishing: nobody consumes
            // it, and the recorder closes its log as soon as it has handled the tick.
            if tick.flags & TICK_FLAG_FINAL == 0 {
                ports.cycle(&mut observer, &mut health)?;
            }
            lockstep.done(&tick)?;
            health.cycle(tick.sim_time_ns, cycle.elapsed());
            if tick.flags & TICK_FLAG_FINAL != 0 {
                break;
            }
        }
    } else {
        let mut clock: Sub<ClockTick> = ports.bus.subscriber(services::CLOCK, 1)?;
        while !stop.load(Ordering::Relaxed) {
            ports.state.wait(WAKE_SLICE);
            // Read the clock before the state: the plant sends the final tick after its state.
            let last = matches!(clock.latest()?, Some((_, t)) if t.flags & TICK_FLAG_FINAL != 0);
            let cycle = Instant::now();
            match ports.cycle(&mut observer, &mut health)? {
                Some(t) => health.cycle(t, cycle.elapsed()),
                None => health.publish_if_due(),
            }
            if last {
                break;
            }
        }
    }
    let s = observer.stats();
    tracing::info!(
        "observer finished: {} updates, {} inputs skipped, {} gaps, {} resets",
        s.updates,
        s.inputs_skipped,
        s.gaps,
        s.resets
    );
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(tick: u64) -> SampleHeader {
        SampleHeader {
            tick,
            sim_time_ns: tick * 20_000_000,
            ..Default::default()
        }
    }

    fn applied(x: f64) -> AppliedForces {
        AppliedForces {
            applied: fairway_types::BodyForce::from_array([x, 0.0, 0.0]),
            ..Default::default()
        }
    }

    #[test]
    fn joins_on_tick_and_reports_what_was_lost() {
        let mut j = TickJoiner::default();
        // Forces without a state wait.
        j.push_applied(h(0), applied(0.0));
        assert!(j.pop().is_none());
        j.push_state(h(0), VesselStateSample::default());
        let t = j.pop().unwrap();
        assert_eq!(t.header.tick, 0);
        assert!(t.state.is_some() && t.applied.is_some());
        assert!(j.pop().is_none());
        // Tick 1 lost its state, tick 2 its forces; tick 3's forces arrive before its state.
        j.push_applied(h(1), applied(1.0));
        j.push_state(h(2), VesselStateSample::default());
        j.push_applied(h(3), applied(3.0));
        let t = j.pop().unwrap();
        assert_eq!((t.header.tick, t.state.is_none()), (1, true));
        assert!(t.nu()[0].is_nan());
        assert_eq!(t.tau_applied()[0], 1.0);
        let t = j.pop().unwrap();
        assert_eq!((t.header.tick, t.applied.is_none()), (2, true));
        assert!(t.tau_applied()[0].is_nan());
        assert!(j.pop().is_none(), "tick 3 waits for its state");
        j.push_state(h(3), VesselStateSample::default());
        assert_eq!(j.pop().unwrap().tau_applied()[0], 3.0);
    }

    #[test]
    fn pending_queues_are_bounded() {
        let mut j = TickJoiner::default();
        for k in 0..1000 {
            j.push_applied(h(k), applied(k as f64));
        }
        j.push_state(h(999), VesselStateSample::default());
        let mut n = 0;
        while j.pop().is_some() {
            n += 1;
        }
        assert_eq!(n, MAX_PENDING);
    }
}
