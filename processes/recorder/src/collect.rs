//! Turns received samples into [`RunData`] for the summary and the plots (no IPC here).

use crate::metrics::Thresholds;
use crate::run_data::{
    EncounterSample, OwnSample, RefSample, RunData, TargetSample, TargetTrack, TrackFix,
};
use fairway_scenario::Scenario;
use fairway_types::{
    ColregStatus, ControlCommand, DisturbanceEstimate, Heartbeat, NmpcStatus, ProcessRole,
    TargetShips, TrackList, TrueDisturbance, VesselStateSample,
};
use serde::Serialize;
use std::collections::BTreeMap;

const NS: f64 = 1e-9;

/// The summary's pass/fail lines: the scenario's `[evaluation]`.
pub fn thresholds(scenario: &Scenario) -> Thresholds {
    let e = &scenario.evaluation;
    Thresholds {
        collision_m: e.collision_m,
        near_miss_m: e.near_miss_m,
        min_cpa_m: e.min_cpa_m,
        goal_radius_m: e.goal_radius_m,
    }
}

/// Health statistics of one process, as reported in `summary.json` under `processes`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ProcessHealth {
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Samples the process counted as malformed and skipped (last report).
    pub samples_skipped: u64,
    /// Errors the process survived (last report).
    pub errors: u64,
    /// Main-loop cycles (last report).
    pub cycles: u64,
}

/// Accumulates a run.
#[derive(Debug, Default)]
pub struct Collector {
    run: RunData,
    health: BTreeMap<&'static str, ProcessHealth>,
    /// NMPC statuses in order.
    pub nmpc: Vec<NmpcStatus>,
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

    /// A true own-ship state at `sim_time_ns`.
    pub fn own_truth(&mut self, sim_time_ns: u64, s: &VesselStateSample) {
        self.run.own.push(OwnSample {
            t_s: sim_time_ns as f64 * NS,
            north_m: s.north_m,
            east_m: s.east_m,
            heading_rad: s.heading_rad,
            surge_mps: s.surge_mps,
            sway_mps: s.sway_mps,
            yaw_rate_radps: s.yaw_rate_radps,
        });
    }

    /// The command in charge (its references are what the state should follow).
    pub fn command(&mut self, sim_time_ns: u64, c: &ControlCommand) {
        self.run.refs.push(RefSample {
            t_s: sim_time_ns as f64 * NS,
            heading_des_rad: c.heading_ref_rad,
            surge_des_mps: c.surge_ref_mps,
            yaw_rate_des_radps: c.yaw_rate_ref_radps,
        });
    }

    /// True target states; a target not in the scenario is added as it appears.
    pub fn targets(&mut self, sim_time_ns: u64, t: &TargetShips) {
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
            self.run.targets[idx].samples.push(TargetSample {
                t_s: sim_time_ns as f64 * NS,
                north_m: ship.north_m,
                east_m: ship.east_m,
                heading_rad: ship.heading_rad,
                speed_mps: ship.speed_mps,
            });
        }
    }

    /// A heartbeat.
    pub fn heartbeat(&mut self, h: &Heartbeat) {
        let name = ProcessRole::from_u32(h.role).map_or("unknown", ProcessRole::name);
        let e = self.health.entry(name).or_default();
        e.heartbeats += 1;
        e.samples_skipped = h.samples_skipped;
        e.errors = h.errors;
        e.cycles = h.cycles;
    }

    /// A true disturbance of `tick`.
    pub fn true_disturbance(&mut self, tick: u64, d: &TrueDisturbance) {
        self.true_disturbance.insert(tick, *d);
    }

    /// An observer estimate of `tick`.
    pub fn estimate(&mut self, tick: u64, e: &DisturbanceEstimate) {
        self.estimates.insert(tick, *e);
    }

    /// A track list at `sim_time_ns`.
    pub fn tracks(&mut self, sim_time_ns: u64, t: &TrackList) {
        self.track_lists.push((sim_time_ns, *t));
    }

    /// A COLREG classification at `sim_time_ns`.
    pub fn colregs(&mut self, sim_time_ns: u64, c: &ColregStatus) {
        self.colreg_status.push((sim_time_ns, *c));
    }

    /// Ends the run.
    pub fn finish(
        mut self,
        wall_time_s: f64,
        completed: bool,
    ) -> (RunData, BTreeMap<&'static str, ProcessHealth>) {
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
