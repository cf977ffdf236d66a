//! The tracking process's adapter to the bus.
//!
//! Subscribes to the measured own-ship state, the radar scans and the AIS reports (all plant
//! services: in lockstep every sample of tick k is buffered before tick k arrives, so draining
//! them at tick k is deterministic); filters every scan and report as it arrives; publishes
//! `fairway/tracks`, and `fairway/hazards` when the scenario has a chart, at `[tracking]
//! rate_hz` of simulated time, stamped with the own-ship state they were computed for. As every
//! lockstep participant it publishes nothing on the final tick. Malformed samples and entries
//! are counted in the heartbeat's `samples_skipped` and skipped.

use crate::TrackingNode;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::Validate;
use fairway_types::{
    services, AisReports, GroundingPoints, ProcessRole, RadarScan, SampleHeader, TrackList,
    VesselStateSample,
};
use std::sync::atomic::AtomicBool;

/// Buffered sensor samples per subscriber: far more than arrive between two steps.
const SENSOR_BUFFER: usize = 16;

/// The tracking process's ports.
pub struct TrackingPorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    radar: Sub<RadarScan>,
    ais: Sub<AisReports>,
    tracks: Pub<TrackList>,
    hazards: Pub<GroundingPoints>,
}

impl TrackingPorts {
    /// Opens the ports.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Tracking, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            radar: bus.subscriber(services::RADAR, SENSOR_BUFFER)?,
            ais: bus.subscriber(services::AIS, SENSOR_BUFFER)?,
            tracks: bus.publisher(services::TRACKS)?,
            hazards: bus.publisher(services::HAZARDS)?,
            bus,
        })
    }

    fn cycle(
        &mut self,
        node: &mut TrackingNode,
        health: &mut HealthReporter,
    ) -> Result<Option<SampleHeader>, BusError> {
        // A sample that fails its plausibility check (a position of 1e300, a count beyond the
        // capacity) is refused whole; single non-finite entries are skipped by the node.
        let mut skipped = 0;
        self.radar.drain(|h, scan| {
            skipped += match scan.check() {
                Ok(()) => node.radar(h.sim_time_ns, scan),
                Err(_) => 1,
            }
        })?;
        self.ais.drain(|_, reports| {
            skipped += match reports.check() {
                Ok(()) => node.ais(reports),
                Err(_) => 1,
            }
        })?;
        health.counters().samples_skipped += skipped;
        let Some((h, s)) = self.state.latest()? else {
            return Ok(None);
        };
        if !node.due(h.sim_time_ns) {
            return Ok(Some(h));
        }
        if !s.is_valid() {
            health.counters().samples_skipped += 1;
            return Ok(Some(h));
        }
        let (tracks, hazards) = node.publish(h.sim_time_ns, [s.north_m, s.east_m]);
        let stamp = Stamp::derived_from(&h);
        self.tracks.send(stamp, &tracks)?;
        if let Some(g) = hazards {
            self.hazards.send(stamp, &g)?;
        }
        Ok(Some(h))
    }
}

/// How the process is paced: every plant tick in lockstep; in realtime `tracking.rate_hz`.
pub fn pace(scenario: &Scenario) -> Pace {
    Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        scenario.tracking.rate_hz,
        scenario.clock.time_scale,
    )
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut node: TrackingNode,
    mut ports: TrackingPorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let pace = pace(scenario);
    PeriodicDriver::new(&ports.bus, pace)?.run(stop, |_, health| {
        Ok(ports.cycle(&mut node, health)?.map(|h| h.sim_time_ns))
    })
}
