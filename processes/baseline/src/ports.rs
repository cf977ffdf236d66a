//! The baseline's adapter to the bus.

use crate::Baseline;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::{services, ControlCommand, GuidanceReference, ProcessRole, VesselStateSample};
use std::sync::atomic::AtomicBool;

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
    fn cycle(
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
        if !state.is_finite() {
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

/// How the process is paced: every plant tick in lockstep; in realtime the controller's own
/// `controller.rate_hz`, each wake using the newest state.
pub fn pace(scenario: &Scenario) -> Pace {
    Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        scenario.controller.rate_hz,
        scenario.clock.time_scale,
    )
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
    let pace = pace(scenario);
    PeriodicDriver::new(&ports.bus, pace)?
        .run(stop, |tick, health| ports.cycle(&mut ctl, health, tick))
}
