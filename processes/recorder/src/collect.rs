//! Turns received samples into [`RunData`] for the summary and the plots (no IPC here).

use crate::run_data::{
    EncounterSample, GuidanceSample, OwnSample, RefSample, RunData, TargetSample, TargetTrack,
    TrackFix,
};
use fairway_runfiles::summary::ProcessHealth;
use fairway_scenario::Scenario;
use fairway_types::{
    ColregStatus, ControlCommand, DisturbanceEstimate, GuidanceReference, Heartbeat, NmpcStatus,
    ProcessRole, SampleHeader, TargetShips, TrackList, TrueDisturbance, VesselStateSample,
};
use std::collections::BTreeMap;

const NS: f64 = 1e-9;

/// Accumulates a run.
#[derive(Debug, Default)]
pub struct Collector {
    run: RunData,
    health: BTreeMap<String, ProcessHealth>,
    /// NMPC statuses with their headers, in order of arrival.
    pub nmpc: Vec<(SampleHeader, NmpcStatus)>,
    /// Observer estimates by tick.
    pub estimates: BTreeMap<u64, DisturbanceEstimate>,
    /// True disturbance by tick.
    pub true_disturbance: BTreeMap<u64, TrueDisturbance>,
    /// Tracker outputs with their simulated time \[ns\], in order.
    pub track_lists: Vec<(u64, TrackList)>,
    /// Guidance's COLREG classifications with their simulated time \[ns\], in order.
    pub colreg_status: Vec<(u64, ColregStatus)>,
}

impl Collector {
    /// Starts a run of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        let targets = scenario
            .targets
            .iter()
            .map(|t| TargetTrack {
                id: t.id,
                length_m: t.length_m,
                samples: Vec::new(),
                waypoints: t
                    .start
                    .iter()
                    .map(|s| [s.north_m, s.east_m])
                    .chain(t.waypoints.iter().map(|w| [w.north_m, w.east_m]))
                    .collect(),
            })
            .collect();
        Self {
            run: RunData {
                scenario: scenario.name.clone(),
                controller: scenario.controller.kind.as_str().to_string(),
                clock: scenario.clock.mode.to_string(),
                own_waypoints: scenario.own_ship.path(),
                own_length_m: 8.45,
                targets,
                ..Default::default()
            },
            health: BTreeMap::new(),
            nmpc: Vec::new(),
            estimates: BTreeMap::new(),
            true_disturbance: BTreeMap::new(),
            track_lists: Vec::new(),
            colreg_status: Vec::new(),
        }
    }

    /// A true own-ship state.
    pub fn own_truth(&mut self, h: &SampleHeader, s: &VesselStateSample) {
        self.run
            .own
            .push(OwnSample::of(h.sim_time_ns as f64 * NS, s));
    }

    /// The command in charge (its references are what the state should follow).
    pub fn command(&mut self, h: &SampleHeader, c: &ControlCommand) {
        self.run.refs.push(RefSample {
            t_s: h.sim_time_ns as f64 * NS,
            heading_des_rad: c.heading_ref_rad,
            surge_des_mps: c.surge_ref_mps,
            yaw_rate_des_radps: c.yaw_rate_ref_radps,
        });
    }

    /// A guidance reference.
    pub fn guidance(&mut self, h: &SampleHeader, g: &GuidanceReference) {
        self.run.guidance.push(GuidanceSample {
            t_s: h.sim_time_ns as f64 * NS,
            heading_des_rad: g.heading_des_rad,
            surge_des_mps: g.surge_des_mps,
            mode: g.mode,
        });
    }

    /// True target states; a target not in the scenario is added as it appears.
    pub fn targets(&mut self, h: &SampleHeader, t: &TargetShips) {
        for ship in t.valid() {
            let idx = match self.run.targets.iter().position(|x| x.id == ship.id) {
                Some(i) => i,
                None => {
                    self.run.targets.push(TargetTrack {
                        id: ship.id,
                        length_m: ship.length_m,
                        ..Default::default()
                    });
                    self.run.targets.len() - 1
                }
            };
            self.run.targets[idx]
                .samples
                .push(TargetSample::of(h.sim_time_ns as f64 * NS, ship));
        }
    }

    /// A heartbeat.
    pub fn heartbeat(&mut self, h: &Heartbeat) {
        let name = ProcessRole::from_u32(h.role).map_or("unknown", ProcessRole::name);
        let e = self.health.entry(name.to_string()).or_default();
        e.heartbeats += 1;
        e.samples_skipped = h.samples_skipped;
        e.errors = h.errors;
        e.cycles = h.cycles;
    }

    /// A true disturbance (by its tick).
    pub fn true_disturbance(&mut self, h: &SampleHeader, d: &TrueDisturbance) {
        self.true_disturbance.insert(h.tick, *d);
    }

    /// An observer estimate (by its tick).
    pub fn estimate(&mut self, h: &SampleHeader, e: &DisturbanceEstimate) {
        self.estimates.insert(h.tick, *e);
    }

    /// An NMPC status.
    pub fn nmpc_status(&mut self, h: &SampleHeader, s: &NmpcStatus) {
        self.nmpc.push((*h, *s));
    }

    /// A track list.
    pub fn tracks(&mut self, h: &SampleHeader, t: &TrackList) {
        self.track_lists.push((h.sim_time_ns, *t));
    }

    /// A COLREG classification.
    pub fn colregs(&mut self, h: &SampleHeader, c: &ColregStatus) {
        self.colreg_status.push((h.sim_time_ns, *c));
    }

    /// Ends the run.
    pub fn finish(
        mut self,
        wall_time_s: f64,
        completed: bool,
    ) -> (RunData, BTreeMap<String, ProcessHealth>) {
        self.run.wall_time_s = wall_time_s;
        self.run.completed = completed;
        self.run.encounters = self
            .colreg_status
            .iter()
            .flat_map(|(t_ns, c)| {
                c.valid().iter().map(move |e| EncounterSample {
                    t_s: *t_ns as f64 * NS,
                    track_id: e.track_id,
                    mmsi: e.mmsi,
                    situation: e.situation,
                    role: e.role,
                    acting: e.acting != 0,
                    range_m: e.range_m,
                    tcpa_s: e.tcpa_s,
                })
            })
            .collect();
        self.run.track_fixes = self
            .track_lists
            .iter()
            .flat_map(|(t_ns, l)| {
                l.valid().iter().map(move |t| TrackFix {
                    t_s: *t_ns as f64 * NS,
                    track_id: t.id,
                    north_m: t.north_m,
                    east_m: t.east_m,
                })
            })
            .collect();
        (self.run, self.health)
    }
}
