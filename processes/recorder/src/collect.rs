//! Turns received samples into [`RunData`] for the summary and the plots (no IPC here).

use crate::run_data::{
    EncounterSample, GuidanceSample, OwnSample, RefSample, RunData, TargetSample, TargetTrack,
    TrackFix,
};
use fairway_runfiles::summary::{HelmSummary, ProcessHealth};
use fairway_scenario::Scenario;
use fairway_types::{
    AppliedForces, ColregStatus, ControlCommand, ControllerKind, DisturbanceEstimate,
    GuidanceReference, Heartbeat, HelmDecision, HelmSource, NmpcStatus, ProcessRole, SampleHeader,
    TargetShips, TrackList, TrueDisturbance, VesselStateSample, AGE_NEVER_NS,
};
use std::collections::BTreeMap;

const NS: f64 = 1e-9;

/// Longest gap between two helm decisions still counted as time in charge \[s\].
pub const HELM_SILENCE_S: f64 = 1.0;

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
    /// The helm's decisions with their simulated time \[ns\], in order.
    pub helm: Vec<(u64, HelmDecision)>,
    /// Plant steps applied under the plant's own minimum-risk condition, and the plant step \[s\].
    pub plant_mrc_steps: (u64, f64),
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
            helm: Vec::new(),
            plant_mrc_steps: (0, scenario.plant_dt_s()),
        }
    }

    /// Heartbeat statistics so far, per process name.
    pub fn health(&self) -> &BTreeMap<String, ProcessHealth> {
        &self.health
    }

    /// A helm decision.
    pub fn helm(&mut self, h: &SampleHeader, d: &HelmDecision) {
        self.helm.push((h.sim_time_ns, *d));
    }

    /// The plant's applied forces (counts the steps under the plant's own MRC).
    pub fn applied(&mut self, _h: &SampleHeader, a: &AppliedForces) {
        if a.command_source == ControllerKind::Mrc as u32 {
            self.plant_mrc_steps.0 += 1;
        }
    }

    /// The `helm` block: each decision's source is in charge until the next decision, for at
    /// most [`HELM_SILENCE_S`] (a silent helm is no longer in charge of anything); the decisions
    /// before anything was ever forwarded count for no source, and neither does the first switch
    /// away from them. `None` without decisions.
    pub fn helm_summary(&self) -> Option<HelmSummary> {
        let (_, last) = self.helm.last()?;
        let mut s = HelmSummary {
            decisions: self.helm.len() as u64,
            plant_mrc_s: self.plant_mrc_steps.0 as f64 * self.plant_mrc_steps.1,
            rejected_proposals: last.rejected_total,
            stale_events: last.stale_total,
            ..Default::default()
        };
        for pair in self.helm.windows(2) {
            let ((t0, d0), (t1, d1)) = (pair[0], pair[1]);
            if d0.since_valid_ns == AGE_NEVER_NS {
                // Waiting for the first proposal at the start: nobody is in charge yet.
                continue;
            }
            s.switches += u32::from(d0.source != d1.source);
            let dt = (t1.saturating_sub(t0) as f64 * NS).min(HELM_SILENCE_S);
            match HelmSource::from_u32(d0.source) {
                Some(HelmSource::Nmpc) => s.nmpc_s += dt,
                Some(HelmSource::Baseline) => s.baseline_s += dt,
                Some(HelmSource::Mrc) | None => s.mrc_s += dt,
            }
        }
        Some(s)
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
        e.stale_samples = Some(u64::from(h.stale_samples));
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
