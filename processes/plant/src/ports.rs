//! The plant's adapter to the bus: publishes every tick's samples and runs the clock.

use crate::{PlantOutputs, PlantSim};
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::health::HealthReporter;
use fairway_transport::lockstep::{LockstepCoordinator, LockstepError};
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::{
    services, AisReports, AppliedForces, ClockMode as WireClock, ClockTick, ControlCommand,
    HealthState, ProcessRole, RadarScan, TargetShips, TrueDisturbance, VesselStateSample,
    TICK_FLAG_FINAL,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Errors that end the plant.
#[derive(Debug, thiserror::Error)]
pub enum PlantRunError {
    /// Transport.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// Lockstep protocol.
    #[error(transparent)]
    Lockstep(#[from] LockstepError),
}

/// The plant's ports.
pub struct PlantPorts {
    bus: Bus,
    clock: Pub<ClockTick>,
    state: Pub<VesselStateSample>,
    applied: Pub<AppliedForces>,
    truth: Pub<VesselStateSample>,
    disturbance: Pub<TrueDisturbance>,
    targets: Pub<TargetShips>,
    radar: Pub<RadarScan>,
    ais: Pub<AisReports>,
    command: Sub<ControlCommand>,
    in_mrc: bool,
}

impl PlantPorts {
    /// Opens the plant's services. Fails if another plant or a bridge already publishes.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Plant, prefix)?;
        Ok(Self {
            clock: bus.publisher(services::CLOCK)?,
            state: bus.publisher(services::OWNSHIP_STATE)?,
            applied: bus.publisher(services::OWNSHIP_APPLIED)?,
            truth: bus.publisher(services::TRUTH_OWNSHIP)?,
            disturbance: bus.publisher(services::TRUTH_DISTURBANCE)?,
            targets: bus.publisher(services::TRUTH_TARGETS)?,
            radar: bus.publisher(services::RADAR)?,
            ais: bus.publisher(services::AIS)?,
            command: bus.subscriber(services::CONTROL_COMMAND, 1)?,
            in_mrc: false,
            bus,
        })
    }

    fn publish(&mut self, out: &PlantOutputs, tick: ClockTick) -> Result<(), BusError> {
        let stamp = Stamp::at(tick.sim_time_ns, tick.tick);
        self.truth.send(stamp, &out.truth)?;
        self.disturbance.send(stamp, &out.disturbance)?;
        self.targets.send(stamp, &out.targets)?;
        self.applied.send(stamp, &out.applied)?;
        self.state.send(stamp, &out.measured)?;
        // Sensor samples only on the ticks where a scan or a report happens.
        if let Some(scan) = &out.radar {
            self.radar.send(stamp, scan)?;
        }
        if let Some(reports) = &out.ais {
            self.ais.send(stamp, reports)?;
        }
        // The tick goes last: whoever wakes on it finds the tick's samples already buffered.
        self.clock.send(stamp, &tick)?;
        Ok(())
    }

    /// Takes the newest command, if any, into the simulation; counts refused ones.
    fn take_command(
        &mut self,
        sim: &mut PlantSim,
        health: &mut HealthReporter,
    ) -> Result<(), BusError> {
        let mut newest = None;
        self.command.drain(|h, c| newest = Some((*h, *c)))?;
        if let Some((h, c)) = newest {
            if !sim.set_command(&c, h.sim_time_ns) {
                health.counters().samples_skipped += 1;
                tracing::warn!(
                    "skipped a command with non-finite or absurd fields (seq {})",
                    h.seq
                );
            }
        }
        let mrc = sim.in_mrc();
        if mrc != self.in_mrc {
            self.in_mrc = mrc;
            if mrc {
                tracing::warn!(
                    "t = {:.2} s: no command for too long: minimum-risk condition",
                    sim.sim_time_ns() as f64 * 1e-9
                );
                health.set_state(HealthState::Degraded);
            } else {
                tracing::info!(
                    "t = {:.2} s: commands again",
                    sim.sim_time_ns() as f64 * 1e-9
                );
                health.set_state(HealthState::Running);
            }
        }
        Ok(())
    }
}

/// The plant's schedule: its step, the scenario's last tick and the wall-clock periods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantPacing {
    /// Plant step \[ns\].
    pub dt_ns: u64,
    /// Scenario duration \[ns\].
    pub duration_ns: u64,
    /// The final tick (the first at or after the duration).
    pub last_tick: u64,
    /// Realtime: wall time per step, `dt / time_scale`.
    pub wall_period: Duration,
    /// Lockstep: how long the plant waits for a silent participant.
    pub stall_timeout: Duration,
}

impl PlantPacing {
    /// The schedule of `scenario` (validated: the durations are finite and positive).
    pub fn of(scenario: &Scenario) -> Self {
        let dt_ns = (scenario.plant_dt_s() * 1e9).round() as u64;
        let duration_ns = (scenario.duration_s * 1e9).round() as u64;
        Self {
            dt_ns,
            duration_ns,
            last_tick: duration_ns.div_ceil(dt_ns),
            wall_period: Duration::from_secs_f64(scenario.plant_dt_s() / scenario.clock.time_scale),
            stall_timeout: Duration::from_secs_f64(scenario.clock.stall_timeout_s),
        }
    }
}

/// Runs the scenario to its end (or a stop request).
///
/// Lockstep: publish tick k, wait for `participants`, take the command, step. Realtime: step on
/// an absolute schedule of `dt / time_scale` wall seconds, never waiting for anyone.
///
/// # Errors
/// [`PlantRunError`].
pub fn run(
    scenario: &Scenario,
    mut sim: PlantSim,
    mut ports: PlantPorts,
    participants: Vec<ProcessRole>,
    stop: &AtomicBool,
) -> Result<(), PlantRunError> {
    let mut health = HealthReporter::new(&ports.bus)?;
    let PlantPacing {
        dt_ns,
        duration_ns,
        last_tick,
        wall_period,
        stall_timeout,
    } = PlantPacing::of(scenario);
    let lockstep = scenario.clock.mode == ClockMode::Lockstep;
    let mode = if lockstep {
        WireClock::Lockstep
    } else {
        WireClock::Realtime
    };
    let mut coordinator = if lockstep {
        let c = LockstepCoordinator::new(&ports.bus, participants, stall_timeout)?;
        tracing::info!("lockstep: waiting for {:?}", c.expected());
        Some(c)
    } else {
        None
    };
    if let Some(c) = coordinator.as_mut() {
        c.wait_ready(stop)?;
    }
    health.set_state(HealthState::Running);
    let start = Instant::now();
    loop {
        let cycle = Instant::now();
        let k = sim.tick();
        let tick = ClockTick {
            tick: k,
            sim_time_ns: sim.sim_time_ns(),
            dt_ns,
            duration_ns,
            mode: mode as u32,
            flags: if k >= last_tick { TICK_FLAG_FINAL } else { 0 },
        };
        ports.publish(&sim.outputs(), tick)?;
        if let Some(c) = coordinator.as_mut() {
            c.wait_done(k, stop)?;
        }
        health.cycle(tick.sim_time_ns, cycle.elapsed());
        if k >= last_tick {
            break;
        }
        if stop.load(Ordering::Relaxed) {
            tracing::info!(
                "stop requested at t = {:.2} s",
                tick.sim_time_ns as f64 * 1e-9
            );
            break;
        }
        if !lockstep {
            // Absolute schedule: sleep errors never accumulate into drift.
            let due = start + wall_period.mul_f64((k + 1) as f64);
            if let Some(left) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(left);
            }
        }
        ports.take_command(&mut sim, &mut health)?;
        sim.step();
    }
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    tracing::info!(
        "plant finished at t = {:.2} s after {:.2} s wall",
        sim.sim_time_ns() as f64 * 1e-9,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
