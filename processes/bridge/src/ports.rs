//! The bridge on the bus: it publishes what the plant publishes for the controllers (the
//! clock, the measured own-ship state, the applied forces; no truth), subscribes to the
//! command, and sends HTC + TRC at a fixed rate. Realtime only: a real boat does not wait.

use crate::actuators::{surge_force_for, yaw_moment_for};
use crate::bridge::{BridgeConfig, CommandPhase, CommandShaper, OwnShipEstimator};
use crate::input::Event;
use crate::nmea0183::{encode, NmeaCounters, Sentence};
use fairway_model::dynamics::{saturate, Tau};
use fairway_model::params::VesselParams;
use fairway_transport::health::HealthReporter;
use fairway_transport::{mono_now_ns, Bus, BusError, Pub, Stamp, Sub};
use fairway_types::{
    services, AppliedForces, BodyForce, ClockMode, ClockTick, ControlCommand, HealthState,
    ProcessRole, VesselStateSample, TICK_FLAG_FINAL,
};
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

/// Errors that end the bridge.
#[derive(Debug, thiserror::Error)]
pub enum BridgeRunError {
    /// Transport.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// The command socket.
    #[error("command output: {0}")]
    Io(#[from] std::io::Error),
}

/// The bridge's ports.
pub struct BridgePorts {
    bus: Bus,
    clock: Pub<ClockTick>,
    state: Pub<VesselStateSample>,
    applied: Pub<AppliedForces>,
    command: Sub<ControlCommand>,
}

impl BridgePorts {
    /// Opens the plant-side services as [`ProcessRole::Bridge`]. Fails if a plant publishes.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Bridge, prefix)?;
        Ok(Self {
            clock: bus.publisher(services::CLOCK)?,
            state: bus.publisher(services::OWNSHIP_STATE)?,
            applied: bus.publisher(services::OWNSHIP_APPLIED)?,
            command: bus.subscriber(services::CONTROL_COMMAND, 1)?,
            bus,
        })
    }
}

/// How the bridge runs.
#[derive(Debug, Clone, Copy)]
pub struct BridgeRun {
    /// The settings.
    pub cfg: BridgeConfig,
    /// Own-ship state and clock rate \[Hz\].
    pub rate_hz: f64,
    /// End after this mission time (None: until Ctrl-C) \[s\].
    pub duration_s: Option<f64>,
    /// Where HTC + TRC go.
    pub command_to: SocketAddr,
}

/// What a run saw, logged at the end.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct BridgeTotals {
    /// States published.
    pub published: u64,
    /// Ticks without a good state (nothing published).
    pub not_good: u64,
    /// AIS lines seen (counted; forwarding waits for the AIS library).
    pub ais: u64,
    /// Command sentence pairs sent, fresh.
    pub fresh: u64,
    /// ... and in the minimum-risk phases.
    pub mrc: u64,
    /// The input lines.
    pub nmea: NmeaCounters,
}

fn add(a: &mut NmeaCounters, b: NmeaCounters) {
    a.sentences += b.sentences;
    a.ais += b.ais;
    a.junk += b.junk;
    a.truncated += b.truncated;
    a.bad_checksum += b.bad_checksum;
    a.bad_talker += b.bad_talker;
    a.unsupported += b.unsupported;
    a.bad_field += b.bad_field;
}

/// Runs until `stop`, the duration, or the input channel closes.
///
/// # Errors
/// [`BridgeRunError`].
pub fn run(
    run: BridgeRun,
    mut ports: BridgePorts,
    events: Receiver<Event>,
    mut ais_hook: impl FnMut(&str, u64),
    stop: &AtomicBool,
) -> Result<BridgeTotals, BridgeRunError> {
    let mut health = HealthReporter::new(&ports.bus)?;
    let mut est = OwnShipEstimator::new(run.cfg);
    let mut shaper = CommandShaper::new(run.cfg);
    let params = VesselParams::telemetron();
    let out = UdpSocket::bind("0.0.0.0:0")?;
    let period = Duration::from_secs_f64(1.0 / run.rate_hz);
    let dt_ns = period.as_nanos() as u64;
    let duration_ns = run.duration_s.map_or(u64::MAX, |d| (d * 1e9) as u64);
    let command_every = (run.rate_hz / run.cfg.command_rate_hz).round().max(1.0) as u64;
    let mut totals = BridgeTotals::default();
    let mut last_phase = None;
    health.set_state(HealthState::Running);
    let start = Instant::now();
    let mut k = 0u64;
    loop {
        let cycle = Instant::now();
        let now = mono_now_ns();
        let sim_ns = k * dt_ns;
        let last = sim_ns >= duration_ns || stop.load(Ordering::Relaxed);
        loop {
            match events.try_recv() {
                Ok(Event::Input(i, at)) => est.take(i, at),
                Ok(Event::Ais(line, at)) => {
                    totals.ais += 1;
                    ais_hook(&line, at);
                }
                Ok(Event::Counts(c)) => add(&mut totals.nmea, c),
                Err(std::sync::mpsc::TryRecvError::Empty) => break,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    tracing::warn!("input ended");
                    return Ok(totals);
                }
            }
        }
        let mut newest = None;
        ports.command.drain(|_, c| newest = Some(*c))?;
        if let Some(c) = newest {
            if !shaper.take(&c, now) {
                health.counters().samples_skipped += 1;
                tracing::warn!("skipped a command with non-finite forces");
            }
        }
        let stamp = Stamp::at(sim_ns, k);
        match est.state(now) {
            Ok(s) => {
                ports.state.send(stamp, &s)?;
                totals.published += 1;
            }
            Err(why) => {
                totals.not_good += 1;
                health.counters().samples_skipped += 1;
                if totals.not_good.is_power_of_two() {
                    tracing::warn!(
                        "no good own-ship state ({why:?}), {} ticks so far",
                        totals.not_good
                    );
                }
            }
        }
        if k.is_multiple_of(command_every) {
            let (phase, htc, trc) = shaper.setpoints(now, est.last_heading_rad());
            if last_phase != Some(phase) {
                tracing::info!("command phase: {phase:?}");
                last_phase = Some(phase);
            }
            if phase == CommandPhase::Fresh {
                totals.fresh += 1;
            } else {
                totals.mrc += 1;
            }
            for s in [Sentence::Htc(htc), Sentence::Trc(trc)] {
                // A missing listener is not fatal: the boat side may start later.
                let _ = out.send_to(encode(*b"II", &s).as_bytes(), run.command_to);
            }
            // The force these set-points stand for (heading hold: the rudder is the boat's).
            let commanded = Tau::control(
                surge_force_for(&params, trc.rpm_demand.unwrap_or(0.0)),
                htc.rudder_deg.map_or(0.0, |r| yaw_moment_for(&params, r)),
            );
            let applied = saturate(&params, commanded);
            ports.applied.send(
                stamp,
                &AppliedForces {
                    applied: BodyForce::from_array(applied.to_array()),
                    commanded: BodyForce::from_array(commanded.to_array()),
                    saturated_mask: 0,
                    command_source: 0,
                    command_age_ns: 0,
                },
            )?;
        }
        let tick = ClockTick {
            tick: k,
            sim_time_ns: sim_ns,
            dt_ns,
            duration_ns: if duration_ns == u64::MAX {
                0
            } else {
                duration_ns
            },
            mode: ClockMode::Realtime as u32,
            flags: if last { TICK_FLAG_FINAL } else { 0 },
        };
        ports.clock.send(stamp, &tick)?;
        health.cycle(sim_ns, cycle.elapsed());
        if last {
            break;
        }
        k += 1;
        if let Some(left) =
            (start + period.mul_f64(k as f64)).checked_duration_since(Instant::now())
        {
            std::thread::sleep(left);
        }
    }
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    Ok(totals)
}
