//! The NMPC's adapter to the bus.
//!
//! Reads: own-ship state (newest), guidance, disturbance estimate and the baseline's command
//! (in lockstep the newest of ticks before the current one, so every run reads the same
//! samples). Writes, once per sample: the command (only with `--in-charge`), the plan and the
//! status. While the baseline is in charge it also forwards each new baseline command as it
//! arrives (at the baseline's rate, not only at its own).

use crate::controller::{Inputs, NmpcController, StepOutput};
use crate::stall::{SolveStall, Stall};
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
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
    baseline: Sub<ControlCommand>,
    command: Option<Pub<ControlCommand>>,
    plan: Pub<NmpcPlan>,
    status: Pub<NmpcStatus>,
    last_forwarded: Option<(u64, u64)>,
    stall: SolveStall<Held>,
}

/// A solve's result held back by a `stall_solve` fault: its stamp, output and baseline id.
pub type Held = (Stamp, StepOutput, Option<(u64, u64)>);

impl NmpcPorts {
    /// `in_charge`: publish commands on the service the plant applies; otherwise run in shadow
    /// (plan and status only).
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str, in_charge: bool) -> Result<Self, BusError> {
        Self::open_with_stalls(prefix, in_charge, SolveStall::none())
    }

    /// As [`NmpcPorts::open`], with the `stall_solve` faults of the scenario.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open_with_stalls(
        prefix: &str,
        in_charge: bool,
        stall: SolveStall<Held>,
    ) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Nmpc, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            guidance: bus.subscriber(services::GUIDANCE, PEER_BUFFER)?,
            disturbance: bus.subscriber(services::DISTURBANCE, PEER_BUFFER)?,
            baseline: bus.subscriber(services::CONTROL_BASELINE, PEER_BUFFER)?,
            command: if in_charge {
                Some(bus.publisher(services::CONTROL_COMMAND)?)
            } else {
                None
            },
            plan: bus.publisher(services::NMPC_PLAN)?,
            status: bus.publisher(services::NMPC_STATUS)?,
            last_forwarded: None,
            stall,
            bus,
        })
    }

    fn publish(&mut self, (stamp, out, baseline_id): Held) -> Result<(), BusError> {
        if let (Some(c), Some(pubc)) = (out.command, self.command.as_mut()) {
            pubc.send(stamp, &c)?;
            if c.source == ControllerKind::Pid as u32 {
                self.last_forwarded = baseline_id;
            }
        }
        self.plan.send(stamp, &out.plan)?;
        self.status.send(stamp, &out.status)?;
        Ok(())
    }

    /// One wake-up: a sample if due, else forwarding the baseline if it is in charge.
    /// Returns the simulated time of the state it saw.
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
        let baseline = self.baseline.latest_peer(tick)?;
        let stamp = Stamp::derived_from(&h);
        let baseline_id = baseline.map(|(bh, _)| (bh.epoch, bh.seq));
        match self.stall.cycle(h.sim_time_ns) {
            Stall::Busy => return Ok(Some(h.sim_time_ns)),
            Stall::Release(held) => self.publish(held)?,
            Stall::Go => {}
        }
        if ctl.due(h.sim_time_ns) {
            let inputs = Inputs {
                state: Some(&state),
                guidance: guidance.as_ref().map(|(_, g)| g),
                disturbance: disturbance.as_ref().map(|(_, d)| d),
                baseline: baseline.as_ref().map(|(_, b)| b),
            };
            let out = ctl.step(h.sim_time_ns, &inputs);
            if out.is_none() && guidance.is_some() {
                health.counters().samples_skipped += 1;
            }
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
                    self.stall.hold((stamp, out, baseline_id));
                } else {
                    self.publish((stamp, out, baseline_id))?;
                }
            }
        } else if let (Some((_, b)), Some(pubc)) = (baseline, self.command.as_mut()) {
            if baseline_id != self.last_forwarded {
                if let Some(c) = ctl.baseline_command(&b) {
                    pubc.send(stamp, &c)?;
                    self.last_forwarded = baseline_id;
                }
            }
        }
        Ok(Some(h.sim_time_ns))
    }
}

/// How the process is paced: every plant tick in lockstep; in realtime ten wakes per simulated
/// second, solving when due and forwarding the baseline in between while it is in charge.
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
