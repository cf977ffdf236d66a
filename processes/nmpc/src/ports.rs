//! The NMPC's adapter to the bus.
//!
//! Reads: own-ship state (newest), guidance and the disturbance estimate (in lockstep the newest
//! of ticks before the current one, so every run reads the same samples). Writes, once per
//! sample: the proposal (`fairway/control/nmpc`, for the helm), the plan and the status.
//!
//! Deadlines (`[deadlines]`): a state older than `state_s` (realtime: judged by the wall time
//! since it was published, scaled) or guidance older than `guidance_s` makes the NMPC propose
//! nothing, so the helm hands over; an estimate older than `estimate_s` is replaced by d = 0.
//! Stale inputs are counted in the heartbeat's `stale_samples`, corrupt ones (non-finite or out
//! of range) in `samples_skipped`.

use crate::controller::{Inputs, NmpcController, StepOutput};
use crate::stall::{SolveStall, Stall};
use fairway_scenario::deadlines::DeadlinesConfig;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::freshness::Deadline;
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::Validate;
use fairway_types::{
    services, ControlCommand, ControllerKind, DisturbanceEstimate, GuidanceReference, HealthState,
    NmpcPlan, NmpcStatus, ProcessRole, VesselStateSample,
};
use std::sync::atomic::AtomicBool;

/// Peer subscribers keep two samples: `latest_before` needs the two newest.
const PEER_BUFFER: usize = 2;

/// The NMPC's ports.
pub struct NmpcPorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    guidance: Sub<GuidanceReference>,
    disturbance: Sub<DisturbanceEstimate>,
    proposal: Pub<ControlCommand>,
    plan: Pub<NmpcPlan>,
    status: Pub<NmpcStatus>,
    deadlines: InputDeadlines,
    stall: SolveStall<Held>,
}

/// A solve's result held back by a `stall_solve` fault: its stamp and output.
pub type Held = (Stamp, StepOutput);

/// The deadlines of the NMPC's inputs (`[deadlines]`).
struct InputDeadlines {
    state: Deadline,
    guidance: Deadline,
    estimate: Deadline,
    time_scale: f64,
}

impl InputDeadlines {
    fn of(scenario: &Scenario) -> Self {
        let d = &scenario.deadlines;
        let ns = DeadlinesConfig::ns;
        Self {
            state: Deadline::new("own-ship state", ns(d.state_s)),
            guidance: Deadline::new("guidance", ns(d.guidance_s)),
            estimate: Deadline::new("disturbance estimate", ns(d.estimate_s)),
            time_scale: scenario.clock.time_scale,
        }
    }
}

impl NmpcPorts {
    /// Opens the NMPC's services, with the input deadlines and the `stall_solve` faults of
    /// `scenario`.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str, scenario: &Scenario) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Nmpc, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            guidance: bus.subscriber(services::GUIDANCE, PEER_BUFFER)?,
            disturbance: bus.subscriber(services::DISTURBANCE, PEER_BUFFER)?,
            proposal: bus.publisher(services::CONTROL_NMPC)?,
            plan: bus.publisher(services::NMPC_PLAN)?,
            status: bus.publisher(services::NMPC_STATUS)?,
            deadlines: InputDeadlines::of(scenario),
            stall: SolveStall::from_scenario(scenario),
            bus,
        })
    }

    fn publish(&mut self, (stamp, out): Held) -> Result<(), BusError> {
        if let Some(c) = out.command {
            self.proposal.send(stamp, &c)?;
        }
        self.plan.send(stamp, &out.plan)?;
        self.status.send(stamp, &out.status)?;
        Ok(())
    }

    /// One wake-up: a sample if due. Returns the simulated time of the state it saw.
    fn cycle(
        &mut self,
        ctl: &mut NmpcController,
        health: &mut HealthReporter,
        tick: Option<u64>,
    ) -> Result<Option<u64>, BusError> {
        let Some((h, state)) = self.state.latest()? else {
            return Ok(None);
        };
        let guidance = self.guidance.latest_peer(tick)?;
        let disturbance = self.disturbance.latest_peer(tick)?;
        let stamp = Stamp::derived_from(&h);
        match self.stall.cycle(h.sim_time_ns) {
            Stall::Busy => return Ok(Some(h.sim_time_ns)),
            Stall::Release(held) => self.publish(held)?,
            Stall::Go => {}
        }
        if ctl.due(h.sim_time_ns) {
            let now = h.sim_time_ns;
            let d = &mut self.deadlines;
            // A stale state or guidance: no proposal (the helm hands over); a stale estimate:
            // d = 0. Corrupt samples are refused the same way, and counted.
            let state_age = (tick.is_none()).then(|| Deadline::wall_age_ns(&h, d.time_scale));
            let state_ok = d.state.fresh_age(state_age.or(Some(0)), now);
            let valid = |ok: bool, skipped: &mut u64| {
                if !ok {
                    *skipped += 1;
                }
                ok
            };
            let skipped = &mut health.counters().samples_skipped;
            let state = (state_ok && valid(state.is_valid(), skipped)).then_some(state);
            let guidance = d
                .guidance
                .filter(guidance, now)
                .filter(|(_, g)| valid(g.is_valid(), skipped));
            let disturbance = d
                .estimate
                .filter(disturbance, now)
                .filter(|(_, e)| valid(e.is_valid(), skipped));
            health.counters().stale_samples = (d.state.stale_total()
                + d.guidance.stale_total()
                + d.estimate.stale_total()) as u32;
            let inputs = Inputs {
                state: state.as_ref(),
                guidance: guidance.as_ref().map(|(_, g)| g),
                disturbance: disturbance.as_ref().map(|(_, d)| d),
            };
            let out = ctl.step(h.sim_time_ns, &inputs);
            if let Some(out) = out {
                if !out.report.applied() {
                    health.counters().errors += 1;
                    tracing::warn!(
                        "solve failed at {:.2} s: {:?}",
                        h.sim_time_ns as f64 * 1e-9,
                        out.report.outcome
                    );
                }
                health.set_state(if out.status.in_charge == ControllerKind::Pid as u32 {
                    HealthState::Degraded
                } else {
                    HealthState::Running
                });
                if self.stall.stalls(h.sim_time_ns) {
                    self.stall.hold((stamp, out));
                } else {
                    self.publish((stamp, out))?;
                }
            }
        }
        Ok(Some(h.sim_time_ns))
    }
}

/// How the process is paced: every plant tick in lockstep; in realtime ten wakes per simulated
/// second, solving when due.
pub fn pace(scenario: &Scenario) -> Pace {
    Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        10.0,
        scenario.clock.time_scale,
    )
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut ctl: NmpcController,
    mut ports: NmpcPorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let pace = pace(scenario);
    PeriodicDriver::new(&ports.bus, pace)?
        .run(stop, |tick, health| ports.cycle(&mut ctl, health, tick))
}
