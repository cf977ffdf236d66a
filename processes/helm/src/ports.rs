//! The helm's adapter to the bus.
//!
//! Reads the own-ship state (newest: the cycle's time and the minimum-risk command's state),
//! every NMPC and baseline proposal in order; writes the command and the decision. In lockstep it
//! handles tick k once the proposers present have acknowledged k (their proposals of tick k are
//! then in its buffers). A proposer that does not acknowledge within [`PROPOSER_WAIT`] of wall
//! time (killed, stopped) is not waited for again until it acknowledges a tick again: the helm
//! keeps the boat safe rather than wait with it.

use crate::Helm;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::Validate;
use fairway_types::{
    services, ControlCommand, HealthState, HelmDecision, HelmSource, ProcessRole, TickDone,
    VesselStateSample, DONE_FLAG_READY,
};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// How long, in wall time, the helm waits for a proposer's acknowledgement of a lockstep tick.
pub const PROPOSER_WAIT: Duration = Duration::from_secs(1);

/// Proposal buffers: a proposer sends at most one per tick; the helm drains every cycle.
const PROPOSAL_BUFFER: usize = 16;

/// One proposer the helm waits for in lockstep.
struct Proposer {
    role: ProcessRole,
    last_acked: Option<u64>,
    waited_for: bool,
}

/// The helm's ports.
pub struct HelmPorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    nmpc: Option<Sub<ControlCommand>>,
    baseline: Sub<ControlCommand>,
    done: Option<Sub<TickDone>>,
    proposers: Vec<Proposer>,
    command: Pub<ControlCommand>,
    decision: Pub<HelmDecision>,
}

impl HelmPorts {
    /// Opens the helm's services; `nmpc`: the run has an NMPC.
    ///
    /// # Errors
    /// [`BusError`], e.g. when another process already publishes the command.
    pub fn open(prefix: &str, scenario: &Scenario, nmpc: bool) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Helm, prefix)?;
        let lockstep = scenario.clock.mode == ClockMode::Lockstep;
        let mut roles = vec![ProcessRole::Baseline];
        if nmpc {
            roles.push(ProcessRole::Nmpc);
        }
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            nmpc: if nmpc {
                Some(bus.subscriber(services::CONTROL_NMPC, PROPOSAL_BUFFER)?)
            } else {
                None
            },
            baseline: bus.subscriber(services::CONTROL_BASELINE, PROPOSAL_BUFFER)?,
            done: if lockstep {
                Some(bus.subscriber(services::CLOCK_DONE, services::CLOCK_DONE.max_buffer)?)
            } else {
                None
            },
            proposers: roles
                .into_iter()
                .map(|role| Proposer {
                    role,
                    last_acked: None,
                    waited_for: true,
                })
                .collect(),
            command: bus.publisher(services::CONTROL_COMMAND)?,
            decision: bus.publisher(services::HELM_DECISION)?,
            bus,
        })
    }

    fn note_acks(&mut self) -> Result<(), BusError> {
        let Some(done) = self.done.as_mut() else {
            return Ok(());
        };
        let proposers = &mut self.proposers;
        done.drain(|_, d| {
            if d.flags & DONE_FLAG_READY != 0 {
                return;
            }
            if let Some(p) = proposers.iter_mut().find(|p| p.role as u32 == d.role) {
                p.last_acked = Some(p.last_acked.map_or(d.tick, |t| t.max(d.tick)));
                if !p.waited_for {
                    tracing::info!("{} acknowledges ticks again", p.role.name());
                    p.waited_for = true;
                }
            }
        })?;
        Ok(())
    }

    /// Lockstep: waits until every proposer waited for has acknowledged `tick`.
    fn wait_for_proposers(&mut self, tick: u64) -> Result<(), BusError> {
        let start = Instant::now();
        loop {
            self.note_acks()?;
            let pending = |p: &Proposer| p.waited_for && p.last_acked.is_none_or(|t| t < tick);
            if !self.proposers.iter().any(pending) {
                return Ok(());
            }
            if start.elapsed() >= PROPOSER_WAIT {
                for p in self.proposers.iter_mut().filter(|p| pending(p)) {
                    tracing::warn!(
                        "{} did not acknowledge tick {tick}: not waited for until it does",
                        p.role.name()
                    );
                    p.waited_for = false;
                }
                return Ok(());
            }
            if let Some(done) = self.done.as_ref() {
                done.wait(Duration::from_millis(20));
            }
        }
    }

    fn cycle(
        &mut self,
        helm: &mut Helm,
        health: &mut HealthReporter,
        tick: Option<u64>,
    ) -> Result<Option<u64>, BusError> {
        if let Some(k) = tick {
            self.wait_for_proposers(k)?;
        }
        let Some((h, state)) = self.state.latest()? else {
            return Ok(None);
        };
        let mut refused = 0;
        if let Some(sub) = self.nmpc.as_mut() {
            sub.drain(|ph, c| {
                if let Err(crate::Refused::Invalid(field)) = helm.offer_nmpc(ph, c) {
                    tracing::warn!("refused an NMPC proposal (seq {}): {field}", ph.seq);
                    refused += 1;
                }
            })?;
        }
        self.baseline.drain(|ph, c| {
            if let Err(crate::Refused::Invalid(field)) = helm.offer_baseline(ph, c) {
                tracing::warn!("refused a baseline proposal (seq {}): {field}", ph.seq);
                refused += 1;
            }
        })?;
        health.counters().samples_skipped += refused;
        let state_ok = state.is_valid();
        if !state_ok {
            health.counters().samples_skipped += 1;
        }
        let before = helm.source();
        let out = helm.step(h.sim_time_ns, state_ok.then_some(&state));
        if helm.source() != before {
            tracing::info!(
                "t = {:.2} s: {} in charge ({:?})",
                h.sim_time_ns as f64 * 1e-9,
                helm.source().name(),
                helm.reason()
            );
        }
        // Degraded whenever the configured controller is not the one in charge.
        let nominal = if self.nmpc.is_some() {
            HelmSource::Nmpc
        } else {
            HelmSource::Baseline
        };
        health.set_state(if helm.source() == nominal {
            HealthState::Running
        } else {
            HealthState::Degraded
        });
        let state_stamp = Stamp::derived_from(&h);
        if let Some((c, from)) = out.command {
            let stamp = from.map_or(state_stamp, |ph| Stamp::derived_from(&ph));
            self.command.send(stamp, &c)?;
        }
        if let Some(d) = out.decision {
            self.decision.send(state_stamp, &d)?;
        }
        Ok(Some(h.sim_time_ns))
    }
}

/// How the helm is paced: every plant tick in lockstep; in realtime 20 wakes per simulated
/// second (a proposal waits at most 50 ms of simulated time to be forwarded).
pub fn pace(scenario: &Scenario) -> Pace {
    Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        20.0_f64.min(scenario.clock.plant_rate_hz),
        scenario.clock.time_scale,
    )
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut helm: Helm,
    mut ports: HelmPorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let pace = pace(scenario);
    PeriodicDriver::new(&ports.bus, pace)?
        .run(stop, |tick, health| ports.cycle(&mut helm, health, tick))
}
