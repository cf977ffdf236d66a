//! The baseline's adapter to the bus.

use crate::Baseline;
use fairway_scenario::deadlines::DeadlinesConfig;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::freshness::Deadline;
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::Validate;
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
    guidance_deadline: Deadline,
    safe_speed_mps: f64,
}

impl BaselinePorts {
    /// Opens the baseline's services. It always proposes on `fairway/control/baseline` (the
    /// helm forwards it when it is in charge). `follow_guidance`: track the guidance process's
    /// reference (when it is older than `[deadlines] guidance_s`, the own LOS at
    /// `[helm] safe_speed_mps` instead); otherwise follow the own LOS and publish it as the
    /// guidance.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(
        prefix: &str,
        scenario: &Scenario,
        follow_guidance: bool,
    ) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Baseline, prefix)?;
        let command = bus.publisher(services::CONTROL_BASELINE)?;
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
            guidance_deadline: Deadline::new(
                "guidance",
                DeadlinesConfig::ns(scenario.deadlines.guidance_s),
            ),
            safe_speed_mps: scenario.helm.safe_speed_mps,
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
        if !state.is_valid() {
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
            let corrupt = reference.is_some_and(|(_, r)| !r.is_valid());
            if corrupt {
                health.counters().samples_skipped += 1;
            }
            let reference = reference.filter(|_| !corrupt);
            let fresh = self
                .guidance_deadline
                .fresh(reference.as_ref().map(|(rh, _)| rh), h.sim_time_ns);
            health.counters().stale_samples = self.guidance_deadline.stale_total() as u32;
            match reference {
                Some((_, r)) if fresh => {
                    let command = ctl.step_reference(h.sim_time_ns, &state, &r);
                    self.command.send(stamp, &command)?;
                }
                // Guidance gone stale (or corrupt) after it had spoken: the own LOS at the safe
                // speed, without collision avoidance (the helm's NMPC has no guidance either).
                Some(_) => {
                    let out = ctl.step_capped(h.sim_time_ns, &state, self.safe_speed_mps);
                    self.command.send(stamp, &out.command)?;
                }
                // No reference yet: nothing to follow.
                None => {}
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
