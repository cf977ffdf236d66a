//! The baseline's adapter to the bus.

use crate::Baseline;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::health::HealthReporter;
use fairway_transport::lockstep::LockstepParticipant;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::{
    services, ClockTick, ControlCommand, GuidanceReference, HealthState, ProcessRole,
    VesselStateSample, TICK_FLAG_FINAL,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The baseline's ports.
pub struct BaselinePorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    command: Pub<ControlCommand>,
    /// Own LOS reference out (standalone) ...
    guidance_out: Option<Pub<GuidanceReference>>,
    /// ... or the guidance process's reference in (following).
    guidance_in: Option<Sub<GuidanceReference>>,
}

impl BaselinePorts {
    /// `in_charge`: publish on the command service the plant applies; otherwise on the baseline's
    /// own (the NMPC's fallback). `follow_guidance`: track the guidance process's reference;
    /// otherwise follow the own LOS and publish it as the guidance.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str, in_charge: bool, follow_guidance: bool) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Baseline, prefix)?;
        let command = if in_charge {
            bus.publisher(services::CONTROL_COMMAND)?
        } else {
            bus.publisher(services::CONTROL_BASELINE)?
        };
        let (guidance_out, guidance_in) = if follow_guidance {
            (None, Some(bus.subscriber(services::GUIDANCE, 2)?))
        } else {
            (Some(bus.publisher(services::GUIDANCE)?), None)
        };
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            command,
            guidance_out,
            guidance_in,
            bus,
        })
    }

    /// Steps the controller on the newest state if a step is due. `tick` is the lockstep tick
    /// being handled (peer samples are then read from earlier ticks only, for determinism).
    fn control(
        &mut self,
        ctl: &mut Baseline,
        health: &mut HealthReporter,
        tick: Option<u64>,
    ) -> Result<Option<u64>, BusError> {
        let Some((h, state)) = self.state.latest()? else {
            return Ok(None);
        };
        if !ctl.due(h.sim_time_ns) {
            return Ok(Some(h.sim_time_ns));
        }
        let finite = [
            state.north_m,
            state.east_m,
            state.heading_rad,
            state.surge_mps,
            state.sway_mps,
            state.yaw_rate_radps,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite {
            health.counters().samples_skipped += 1;
            tracing::warn!("skipped a non-finite state (seq {})", h.seq);
            return Ok(Some(h.sim_time_ns));
        }
        let stamp = Stamp::derived_from(&h);
        if let Some(sub) = self.guidance_in.as_mut() {
            let reference = match tick {
                Some(k) => sub.latest_before(k)?,
                None => sub.latest()?,
            };
            // No reference yet: nothing to follow (the plant holds zero force until one comes).
            if let Some((_, r)) = reference {
                let command = ctl.step_reference(h.sim_time_ns, &state, &r);
                self.command.send(stamp, &command)?;
            }
        } else {
            let out = ctl.step(h.sim_time_ns, &state);
            if let Some(g) = self.guidance_out.as_mut() {
                g.send(stamp, &out.reference)?;
            }
            self.command.send(stamp, &out.command)?;
        }
        Ok(Some(h.sim_time_ns))
    }
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut ctl: Baseline,
    mut ports: BaselinePorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let mut health = HealthReporter::new(&ports.bus)?;
    health.set_state(HealthState::Running);
    if scenario.clock.mode == ClockMode::Lockstep {
        let mut lockstep = LockstepParticipant::new(&ports.bus)?;
        while !stop.load(Ordering::Relaxed) {
            let Some(tick) = lockstep.next_tick(Duration::from_millis(100))? else {
                health.publish_if_due();
                continue;
            };
            let cycle = Instant::now();
            let last = tick.flags & TICK_FLAG_FINAL != 0;
            if !last {
                ports.control(&mut ctl, &mut health, Some(tick.tick))?;
            }
            lockstep.done(&tick)?;
            health.cycle(tick.sim_time_ns, cycle.elapsed());
            if last {
                break;
            }
        }
    } else {
        // Realtime: wake at the controller's own (scaled) period and use the newest state.
        let mut clock: Sub<ClockTick> = ports.bus.subscriber(services::CLOCK, 1)?;
        let period =
            Duration::from_secs_f64(1.0 / scenario.controller.rate_hz / scenario.clock.time_scale);
        let start = Instant::now();
        let mut k: u32 = 0;
        while !stop.load(Ordering::Relaxed) {
            let cycle = Instant::now();
            if let Some(t) = ports.control(&mut ctl, &mut health, None)? {
                health.cycle(t, cycle.elapsed());
            } else {
                health.publish_if_due();
            }
            if matches!(clock.latest()?, Some((_, t)) if t.flags & TICK_FLAG_FINAL != 0) {
                break;
            }
            k += 1;
            let due = start + period * k;
            if let Some(left) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(left);
            }
        }
    }
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    Ok(())
}
