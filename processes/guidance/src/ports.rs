//! The guidance process's adapter to the bus, and the conversions between wire samples and the
//! algorithm's inputs and outputs.
//!
//! Inputs: the measured own-ship state, the tracker's `fairway/tracks` ([`tracks_of_list`]:
//! confirmed and coasting tracks) and `fairway/hazards` ([`points_of`]: the closest points of
//! the nearby hazards; none without a chart). Both come from a peer, so in lockstep guidance
//! reads the newest sample of a tick before its own (as the NMPC reads guidance): at tick k
//! every sample of earlier ticks has arrived, one of tick k may not have. Output: the reference
//! on `fairway/guidance` and, with it, the COLREG classification of every track on
//! `fairway/guidance/colregs`. Malformed entries are counted in the heartbeat's
//! `samples_skipped` and skipped.
//!
//! Deadlines (`[deadlines]`): tracks older than `tracks_s`, or (with a chart) grounding points
//! older than `hazards_s`, or none at all that long after the start, make guidance slow the
//! reference to `[helm] safe_speed_mps`; it keeps acting on the last picture it has. Each stale
//! use is counted in the heartbeat's `stale_samples`.

use crate::colreg::{Role, Situation};
use crate::{EncounterStatus, Guidance, GuidanceParams, Mode, OwnShip, Track};
use fairway_model::geometry::rotate_body_to_ned;
use fairway_model::los::LosGuidance;
use fairway_model::schedule::RateGrid;
use fairway_scenario::deadlines::DeadlinesConfig;
use fairway_scenario::{convert, ClockMode, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::freshness::Deadline;
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::validate::{Validate, MAX_POSITION_M, MAX_SPEED_MPS};
use fairway_types::{
    services, ColregEncounter, ColregRole, ColregSituation, ColregStatus, GroundingPoints,
    GuidanceMode, GuidanceReference, ProcessRole, SampleHeader, TrackList, TrackStatus,
    VesselStateSample, MAX_TRACKS,
};
use std::sync::atomic::AtomicBool;

/// The tracks guidance acts on from a tracker's list: confirmed and coasting ones (a tentative
/// track is not yet a ship). Returns them and the number of entries skipped as malformed
/// (unknown status, non-finite or absurd state: beyond the limits of `fairway_types::validate`).
pub fn tracks_of_list(list: &TrackList) -> (Vec<Track>, u64) {
    let (mut tracks, mut bad) = (Vec::with_capacity(list.valid().len()), 0);
    for t in list.valid() {
        let state = [t.north_m, t.east_m, t.vel_north_mps, t.vel_east_mps];
        let status_ok =
            t.status == TrackStatus::Confirmed as u32 || t.status == TrackStatus::Coasting as u32;
        let plausible =
            state
                .iter()
                .zip([MAX_POSITION_M, MAX_POSITION_M, MAX_SPEED_MPS, MAX_SPEED_MPS]);
        if t.status > TrackStatus::Coasting as u32
            || !plausible
                .into_iter()
                .all(|(v, max)| v.is_finite() && v.abs() <= max)
        {
            bad += 1;
            continue;
        }
        if status_ok {
            tracks.push(Track {
                id: t.id,
                mmsi: t.mmsi,
                position: [t.north_m, t.east_m],
                velocity: [t.vel_north_mps, t.vel_east_mps],
            });
        }
    }
    (tracks, bad)
}

/// The grounding points of a `fairway/hazards` sample, and the number skipped as non-finite.
pub fn points_of(g: &GroundingPoints) -> (Vec<[f64; 2]>, u64) {
    let (mut points, mut bad) = (Vec::with_capacity(g.valid().len()), 0);
    for p in g.valid() {
        if p.north_m.is_finite() && p.east_m.is_finite() {
            points.push([p.north_m, p.east_m]);
        } else {
            bad += 1;
        }
    }
    (points, bad)
}

fn situation_wire(s: Option<Situation>) -> ColregSituation {
    match s {
        None => ColregSituation::None,
        Some(Situation::HeadOn) => ColregSituation::HeadOn,
        Some(Situation::Overtaking) => ColregSituation::Overtaking,
        Some(Situation::BeingOvertaken) => ColregSituation::BeingOvertaken,
        Some(Situation::CrossingGiveWay) => ColregSituation::CrossingGiveWay,
        Some(Situation::CrossingStandOn) => ColregSituation::CrossingStandOn,
    }
}

fn role_wire(r: Option<Role>) -> ColregRole {
    match r {
        None => ColregRole::None,
        Some(Role::GiveWay) => ColregRole::GiveWay,
        Some(Role::StandOn) => ColregRole::StandOn,
    }
}

/// The wire form of one step's encounters (the first [`MAX_TRACKS`]).
pub fn colreg_status(encounters: &[EncounterStatus]) -> ColregStatus {
    let mut out = ColregStatus::default();
    for (slot, e) in out.encounters.iter_mut().zip(encounters) {
        *slot = ColregEncounter {
            track_id: e.track_id,
            mmsi: e.mmsi,
            situation: situation_wire(e.situation) as u32,
            role: role_wire(e.role()) as u32,
            acting: u32::from(e.acting),
            reserved: 0,
            range_m: e.range_m,
            dcpa_m: e.dcpa_m,
            tcpa_s: e.tcpa_s,
        };
    }
    out.count = encounters.len().min(MAX_TRACKS) as u32;
    out
}

/// Building the guidance of a scenario failed.
#[derive(Debug, thiserror::Error)]
pub enum GuidanceBuildError {
    /// The own ship's path is degenerate.
    #[error("own_ship: {0}")]
    Path(#[from] fairway_model::los::LosNewError),
}

/// Guidance with its LOS path and rate.
pub struct GuidanceNode {
    guidance: Guidance,
    los: LosGuidance,
    schedule: RateGrid,
}

impl GuidanceNode {
    /// The guidance of `scenario`'s own ship.
    ///
    /// # Errors
    /// A degenerate path.
    pub fn new(scenario: &Scenario) -> Result<Self, GuidanceBuildError> {
        let (_, los) = convert::own_ship(scenario)?;
        Ok(Self {
            guidance: Guidance::new(GuidanceParams::from_config(&scenario.guidance)),
            los,
            schedule: RateGrid::from_rate_hz(scenario.guidance.rate_hz),
        })
    }

    /// One step on the measured state at `sim_time_ns` with the current tracks and grounding
    /// points: the reference and the COLREG classification.
    pub fn step(
        &mut self,
        sim_time_ns: u64,
        s: &VesselStateSample,
        tracks: &[Track],
        grounding_points: &[[f64; 2]],
    ) -> (GuidanceReference, ColregStatus) {
        let dt_s = self.schedule.step(sim_time_ns);
        let los = self.los.update([s.north_m, s.east_m], dt_s);
        let u_sp = if los.finished { 0.0 } else { los.speed_des_mps };
        let own = OwnShip {
            position: [s.north_m, s.east_m],
            velocity: rotate_body_to_ned(s.heading_rad, [s.surge_mps, s.sway_mps]),
        };
        let out = self.guidance.step(
            sim_time_ns as f64 * 1e-9,
            &own,
            los.course_des_rad,
            u_sp,
            tracks,
            grounding_points,
        );
        let mode = match out.mode {
            _ if los.finished => GuidanceMode::Finished,
            Mode::PathFollowing => GuidanceMode::PathFollowing,
            Mode::CollisionAvoidance => GuidanceMode::CollisionAvoidance,
            Mode::AntiGrounding => GuidanceMode::AntiGrounding,
        };
        let reference = GuidanceReference {
            heading_des_rad: out.heading_des_rad,
            surge_des_mps: out.surge_des_mps,
            yaw_rate_des_radps: 0.0,
            weight_mu: out.weight_mu,
            d_min_m: if out.d_min_m.is_finite() {
                out.d_min_m
            } else {
                f64::MAX
            },
            cross_track_m: los.cross_track_m,
            course_los_rad: los.course_des_rad,
            active_leg: los.active_leg as u32,
            mode: mode as u32,
        };
        (reference, colreg_status(&out.encounters))
    }

    /// Whether a step is due at `sim_time_ns` (guidance runs at `guidance.rate_hz`).
    pub fn due(&self, sim_time_ns: u64) -> bool {
        self.schedule.due(sim_time_ns)
    }
}

/// Peer subscribers keep two samples: `latest_before` needs the two newest.
const PEER_BUFFER: usize = 2;

/// The guidance process's ports.
pub struct GuidancePorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    tracks: Sub<TrackList>,
    hazards: Sub<GroundingPoints>,
    reference: Pub<GuidanceReference>,
    colregs: Pub<ColregStatus>,
    tracks_deadline: Deadline,
    /// Only with a chart: without one, tracking publishes no hazards.
    hazards_deadline: Option<Deadline>,
    safe_speed_mps: f64,
}

impl GuidancePorts {
    /// Opens the ports, with the input deadlines of `scenario`.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str, scenario: &Scenario) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Guidance, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            tracks: bus.subscriber(services::TRACKS, PEER_BUFFER)?,
            hazards: bus.subscriber(services::HAZARDS, PEER_BUFFER)?,
            reference: bus.publisher(services::GUIDANCE)?,
            colregs: bus.publisher(services::COLREGS)?,
            tracks_deadline: Deadline::new(
                "tracks",
                DeadlinesConfig::ns(scenario.deadlines.tracks_s),
            ),
            hazards_deadline: scenario.chart.as_ref().map(|_| {
                Deadline::new(
                    "grounding points",
                    DeadlinesConfig::ns(scenario.deadlines.hazards_s),
                )
            }),
            safe_speed_mps: scenario.helm.safe_speed_mps,
            bus,
        })
    }

    fn cycle(
        &mut self,
        node: &mut GuidanceNode,
        health: &mut HealthReporter,
        tick: Option<u64>,
    ) -> Result<Option<SampleHeader>, BusError> {
        let Some((h, s)) = self.state.latest()? else {
            return Ok(None);
        };
        let tracks = self.tracks.latest_peer(tick)?;
        let hazards = self.hazards.latest_peer(tick)?;
        if !node.due(h.sim_time_ns) {
            return Ok(Some(h));
        }
        if !s.is_valid() {
            health.counters().samples_skipped += 1;
            return Ok(Some(h));
        }
        // A list that fails its check as a whole (count beyond capacity, absurd values) is
        // refused; single bad entries are skipped below.
        let mut refused = 0;
        let tracks = tracks.filter(|(_, l)| {
            let ok = l.count as usize <= fairway_types::MAX_TRACKS;
            refused += u64::from(!ok);
            ok
        });
        let hazards = hazards.filter(|(_, g)| {
            let ok = g.is_valid();
            refused += u64::from(!ok);
            ok
        });
        let now = h.sim_time_ns;
        let mut stale = !self
            .tracks_deadline
            .fresh(tracks.as_ref().map(|(th, _)| th), now);
        if let Some(d) = self.hazards_deadline.as_mut() {
            stale |= !d.fresh(hazards.as_ref().map(|(gh, _)| gh), now);
        }
        health.counters().stale_samples = (self.tracks_deadline.stale_total()
            + self
                .hazards_deadline
                .as_ref()
                .map_or(0, Deadline::stale_total)) as u32;
        let (tracks, bad_tracks) = tracks.map_or((Vec::new(), 0), |(_, l)| tracks_of_list(&l));
        let (points, bad_points) = hazards.map_or((Vec::new(), 0), |(_, g)| points_of(&g));
        health.counters().samples_skipped += bad_tracks + bad_points + refused;
        let (mut reference, colregs) = node.step(h.sim_time_ns, &s, &tracks, &points);
        if stale {
            // The picture of the surroundings is out of date: keep to the last one known (it
            // is all there is) but slow to the safe speed.
            reference.surge_des_mps = reference.surge_des_mps.min(self.safe_speed_mps);
        }
        self.reference.send(Stamp::derived_from(&h), &reference)?;
        self.colregs.send(Stamp::derived_from(&h), &colregs)?;
        Ok(Some(h))
    }
}

/// How the process is paced: every plant tick in lockstep; in realtime `guidance.rate_hz`.
pub fn pace(scenario: &Scenario) -> Pace {
    Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        scenario.guidance.rate_hz,
        scenario.clock.time_scale,
    )
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut node: GuidanceNode,
    mut ports: GuidancePorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let pace = pace(scenario);
    PeriodicDriver::new(&ports.bus, pace)?.run(stop, |tick, health| {
        Ok(ports.cycle(&mut node, health, tick)?.map(|h| h.sim_time_ns))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::{GroundingPoint, TRACK_SOURCE_RADAR};

    fn wire_track(id: u32, status: TrackStatus, north_m: f64) -> fairway_types::Track {
        fairway_types::Track {
            id,
            mmsi: 0,
            sources: TRACK_SOURCE_RADAR,
            status: status as u32,
            north_m,
            east_m: 5.0,
            vel_north_mps: -7.0,
            ..Default::default()
        }
    }

    #[test]
    fn only_confirmed_and_coasting_tracks_reach_guidance() {
        let mut list = TrackList::default();
        list.tracks[0] = wire_track(1, TrackStatus::Tentative, 100.0);
        list.tracks[1] = wire_track(2, TrackStatus::Confirmed, 200.0);
        list.tracks[2] = wire_track(3, TrackStatus::Coasting, 300.0);
        list.tracks[3] = wire_track(4, TrackStatus::Confirmed, f64::NAN);
        list.tracks[5] = wire_track(6, TrackStatus::Confirmed, 1e300);
        list.tracks[4] = fairway_types::Track {
            status: 7,
            ..wire_track(5, TrackStatus::Confirmed, 1.0)
        };
        list.count = 6;
        let (tracks, bad) = tracks_of_list(&list);
        assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), [2, 3]);
        assert_eq!(
            bad, 3,
            "NaN and 1e300 states and unknown status are counted"
        );
        assert_eq!(tracks[0].position, [200.0, 5.0]);
        assert_eq!(tracks[0].velocity, [-7.0, 0.0]);
        // A count beyond the capacity reads the capacity, no more.
        list.count = u32::MAX;
        assert!(tracks_of_list(&list).0.len() <= MAX_TRACKS);
    }

    #[test]
    fn grounding_points_convert_and_bad_ones_are_counted() {
        let mut g = GroundingPoints::default();
        g.points[0] = GroundingPoint {
            north_m: 10.0,
            east_m: 20.0,
            distance_m: 5.0,
        };
        g.points[1] = GroundingPoint {
            north_m: f64::INFINITY,
            ..g.points[0]
        };
        g.count = 2;
        assert_eq!(points_of(&g), (vec![[10.0, 20.0]], 1));
    }

    #[test]
    fn the_colreg_status_carries_every_encounter() {
        let e = EncounterStatus {
            track_id: 4,
            mmsi: 257_000_001,
            situation: Some(Situation::CrossingStandOn),
            acting: true,
            range_m: 320.0,
            dcpa_m: 40.0,
            tcpa_s: 25.0,
        };
        let none = EncounterStatus {
            track_id: 5,
            situation: None,
            acting: false,
            ..e
        };
        let s = colreg_status(&[e, none]);
        assert_eq!(s.count, 2);
        let w = s.valid()[0];
        assert_eq!(
            (w.track_id, w.mmsi, w.situation, w.role, w.acting),
            (
                4,
                257_000_001,
                ColregSituation::CrossingStandOn as u32,
                ColregRole::StandOn as u32,
                1
            )
        );
        assert_eq!((w.range_m, w.dcpa_m, w.tcpa_s), (320.0, 40.0, 25.0));
        let w = s.valid()[1];
        assert_eq!((w.situation, w.role, w.acting), (0, 0, 0));
        // More encounters than the wire holds: the first MAX_TRACKS.
        assert_eq!(
            colreg_status(&vec![e; MAX_TRACKS + 3]).count as usize,
            MAX_TRACKS
        );
    }
}
