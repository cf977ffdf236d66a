//! Multi-target tracking from radar plots and AIS reports.
//!
//! - **Filter**: one [`CvFilter`] per track. AIS-initiated tracks start at the report with
//!   P0 = diag(49, 49, 0.5, 0.5) (method.md); radar-initiated tracks start at the plot with
//!   zero velocity and a large velocity variance (`init_velocity_std_mps`, default 10 m/s): the
//!   first plot says nothing about the motion, and the next two, a second apart, pin it down
//!   (a single-point initiation with a wide velocity prior gates the second plot safely at the
//!   speeds of these craft, where two-point initiation would need a gate of its own).
//! - **Radar association**: global nearest neighbour, greedy on the squared Mahalanobis
//!   distance of every plot-track pair within the chi-square gate (smallest first, each plot
//!   and each track used once, ties broken by index: deterministic). A plot inside no gate
//!   starts a tentative track; one inside the gate of a track another plot took is dropped
//!   (the model has no clutter: it is the same target seen twice).
//! - **AIS association**: by MMSI. The first report of an MMSI takes over the radar-only track
//!   it gates best with (so radar and AIS make one track per target), else starts a track.
//!   Position and velocity are updated as two independent blocks; SOG and COG become a velocity
//!   covariance through the Jacobian of `v = sog [cos cog, sin cog]` with the course variance
//!   `sog_var / max(sog, 0.5)^2`.
//! - **Management**: a radar-only track is confirmed after `confirm_hits` updates, an AIS track
//!   at once. A tentative track not updated for `tentative_drop_after_s` is dropped. An AIS
//!   track not updated for `coast_after_s` is coasting, and dropped after `drop_after_s`. A
//!   radar-only track has no second source to wait for: it is coasting once it has missed the
//!   scans a tentative one is dropped for (`tentative_drop_after_s`), and dropped after
//!   `coast_after_s`, so a track that lost its target (a ship stopping at its last waypoint
//!   leaves the constant-velocity gate) does not run on as a confirmed ghost. Two
//!   tracks whose positions gate with each other (combined covariance) are merged unless both
//!   carry (different) MMSIs: the one with an MMSI stays, else the older. At most
//!   [`MAX_TRACKS`] tracks: a track that does not fit is not started, and counted.
//!
//! Time is passed in: every call takes the measurement's or the query's simulated time.
//! A measurement older than a track is applied at the track's time (counted as late): the
//! filter never runs backwards.

use crate::kf::{Block, CvFilter, Sym2};
use fairway_scenario::sensors::TrackingConfig;
use fairway_types::{
    AisReport, AisReports, RadarScan, Track, TrackList, TrackStatus, MAX_AIS_REPORTS,
    MAX_RADAR_DETECTIONS, MAX_TRACKS, TRACK_SOURCE_AIS, TRACK_SOURCE_RADAR,
};

/// Initial covariance of an AIS-initiated track (method.md section 7).
pub const P0_AIS: [f64; 4] = [49.0, 49.0, 0.5, 0.5];

/// Tracker parameters (from `[tracking]`, see [`TrackingConfig`] for the meaning of each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    /// Process noise intensity \[m^2/s^3\].
    pub q: f64,
    /// Radar plot variance per axis \[m^2\].
    pub radar_var_m2: f64,
    /// AIS position variance per axis \[m^2\].
    pub ais_position_var_m2: f64,
    /// AIS SOG variance \[(m/s)^2\].
    pub ais_sog_var_m2ps2: f64,
    /// Velocity standard deviation of radar-initiated tracks \[m/s\].
    pub init_velocity_std_mps: f64,
    /// Chi-square gate (2 degrees of freedom).
    pub gate_chi2: f64,
    /// Radar updates to confirm.
    pub confirm_hits: u32,
    /// Tentative tracks are dropped after this long without update \[s\].
    pub tentative_drop_after_s: f64,
    /// Confirmed tracks coast after this long without update \[s\].
    pub coast_after_s: f64,
    /// Every track is dropped after this long without update \[s\].
    pub drop_after_s: f64,
}

impl From<&TrackingConfig> for TrackerParams {
    fn from(c: &TrackingConfig) -> Self {
        Self {
            q: c.process_noise_q,
            radar_var_m2: c.radar_var_m2,
            ais_position_var_m2: c.ais_position_var_m2,
            ais_sog_var_m2ps2: c.ais_sog_var_m2ps2,
            init_velocity_std_mps: c.init_velocity_std_mps,
            gate_chi2: c.gate_chi2,
            confirm_hits: c.confirm_hits,
            tentative_drop_after_s: c.tentative_drop_after_s,
            coast_after_s: c.coast_after_s,
            drop_after_s: c.drop_after_s,
        }
    }
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self::from(&TrackingConfig::default())
    }
}

/// What the tracker did since it started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct TrackerStats {
    /// Radar plots processed.
    pub radar_plots: u64,
    /// Plots that updated a track.
    pub radar_associated: u64,
    /// AIS reports processed.
    pub ais_reports: u64,
    /// Tracks started.
    pub initiated: u64,
    /// Radar tracks an AIS MMSI took over.
    pub ais_takeovers: u64,
    /// Tracks merged into another.
    pub merged: u64,
    /// Tracks dropped for age.
    pub dropped: u64,
    /// Measurements older than their track, applied at the track's time.
    pub late: u64,
    /// Malformed samples or entries skipped (non-finite values, counts beyond capacity).
    pub malformed: u64,
    /// Updates the filter refused (singular or non-finite).
    pub refused_updates: u64,
}

/// One track's full state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrackState {
    id: u32,
    mmsi: u32,
    sources: u32,
    hits: u32,
    confirmed: bool,
    filter: CvFilter,
    t_ns: u64,
    created_ns: u64,
    updated_ns: u64,
    length_m: f64,
}

impl TrackState {
    fn predict_to(&mut self, t_ns: u64, q: f64) -> bool {
        let late = t_ns < self.t_ns;
        if !late {
            self.filter.predict((t_ns - self.t_ns) as f64 * 1e-9, q);
            self.t_ns = t_ns;
        }
        late
    }

    fn since_update_s(&self, t_ns: u64) -> f64 {
        t_ns.saturating_sub(self.updated_ns) as f64 * 1e-9
    }

    /// `(coast_after_s, drop_after_s)` of this track (see the module docs).
    fn limits_s(&self, p: &TrackerParams) -> (f64, f64) {
        if !self.confirmed {
            (p.tentative_drop_after_s, p.tentative_drop_after_s)
        } else if self.mmsi == 0 {
            (p.tentative_drop_after_s, p.coast_after_s)
        } else {
            (p.coast_after_s, p.drop_after_s)
        }
    }
}

/// The tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    tracks: Vec<TrackState>,
    next_id: u32,
    overflow_total: u32,
    stats: TrackerStats,
    // Scratch buffers, allocated once.
    pairs: Vec<(f64, usize, usize)>,
    plot_used: Vec<bool>,
    plot_gated: Vec<bool>,
    track_used: Vec<bool>,
}

fn finite2(z: [f64; 2]) -> bool {
    z[0].is_finite() && z[1].is_finite()
}

impl Tracker {
    /// An empty tracker.
    pub fn new(params: TrackerParams) -> Self {
        Self {
            params,
            tracks: Vec::with_capacity(MAX_TRACKS),
            next_id: 1,
            overflow_total: 0,
            stats: TrackerStats::default(),
            pairs: Vec::with_capacity(MAX_RADAR_DETECTIONS * MAX_TRACKS),
            plot_used: Vec::with_capacity(MAX_RADAR_DETECTIONS),
            plot_gated: Vec::with_capacity(MAX_RADAR_DETECTIONS),
            track_used: Vec::with_capacity(MAX_TRACKS),
        }
    }

    /// The parameters in force.
    pub fn params(&self) -> &TrackerParams {
        &self.params
    }

    /// Counters since start.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Track starts refused because the list was full, since start (a target that keeps
    /// reporting into a full list counts once per report or plot).
    pub fn overflow_total(&self) -> u32 {
        self.overflow_total
    }

    /// Number of live tracks.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// Whether there is no track.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    fn radar_r(&self) -> Sym2 {
        [self.params.radar_var_m2, 0.0, self.params.radar_var_m2]
    }

    fn ais_position_r(&self) -> Sym2 {
        [
            self.params.ais_position_var_m2,
            0.0,
            self.params.ais_position_var_m2,
        ]
    }

    /// Velocity `[v_n, v_e]` and its covariance from SOG and COG, or `None` when either is
    /// missing (NaN) or the speed is negative.
    pub fn ais_velocity(&self, sog_mps: f64, cog_rad: f64) -> Option<([f64; 2], Sym2)> {
        if !(sog_mps.is_finite() && cog_rad.is_finite() && sog_mps >= 0.0) {
            return None;
        }
        let (s, c) = cog_rad.sin_cos();
        let var_s = self.params.ais_sog_var_m2ps2;
        let var_c = var_s / sog_mps.max(0.5).powi(2);
        // J = [[cos, -sog sin], [sin, sog cos]]; R = J diag(var_s, var_c) J^T
        let (a, b) = (sog_mps * s, sog_mps * c);
        let r = [
            c * c * var_s + a * a * var_c,
            c * s * var_s - a * b * var_c,
            s * s * var_s + b * b * var_c,
        ];
        Some(([sog_mps * c, sog_mps * s], r))
    }

    fn start_track(&mut self, t_ns: u64, filter: CvFilter) -> Option<usize> {
        if self.tracks.len() >= MAX_TRACKS {
            self.overflow_total = self.overflow_total.saturating_add(1);
            return None;
        }
        self.tracks.push(TrackState {
            id: self.next_id,
            mmsi: 0,
            sources: 0,
            hits: 0,
            confirmed: false,
            filter,
            t_ns,
            created_ns: t_ns,
            updated_ns: t_ns,
            length_m: 0.0,
        });
        self.next_id = self.next_id.wrapping_add(1).max(1);
        self.stats.initiated += 1;
        Some(self.tracks.len() - 1)
    }

    /// Processes one radar scan taken at `t_ns`; returns how many entries were malformed and
    /// skipped (the whole scan when its count exceeds the capacity).
    pub fn radar_scan(&mut self, t_ns: u64, scan: &RadarScan) -> u64 {
        if scan.count as usize > MAX_RADAR_DETECTIONS {
            self.stats.malformed += 1;
            return 1;
        }
        let q = self.params.q;
        for tr in &mut self.tracks {
            if tr.predict_to(t_ns, q) {
                self.stats.late += 1;
            }
        }
        let r = self.radar_r();
        let gate = self.params.gate_chi2;
        let plots = scan.valid();
        let mut malformed = 0;
        self.pairs.clear();
        self.plot_used.clear();
        self.plot_used.resize(plots.len(), false);
        self.track_used.clear();
        self.track_used.resize(self.tracks.len(), false);
        for (i, p) in plots.iter().enumerate() {
            let z = [p.north_m, p.east_m];
            if !finite2(z) {
                self.plot_used[i] = true; // never associated, never initiated
                malformed += 1;
                continue;
            }
            self.stats.radar_plots += 1;
            for (j, tr) in self.tracks.iter().enumerate() {
                let d2 = tr.filter.mahalanobis2(Block::Position, z, r);
                if d2 <= gate {
                    self.pairs.push((d2, i, j));
                }
            }
        }
        self.pairs
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        self.plot_gated.clear();
        self.plot_gated.resize(plots.len(), false);
        for &(_, i, _) in &self.pairs {
            self.plot_gated[i] = true;
        }
        for k in 0..self.pairs.len() {
            let (_, i, j) = self.pairs[k];
            if self.plot_used[i] || self.track_used[j] {
                continue;
            }
            self.plot_used[i] = true;
            self.track_used[j] = true;
            let z = [plots[i].north_m, plots[i].east_m];
            let tr = &mut self.tracks[j];
            if tr.filter.update(Block::Position, z, r) {
                tr.sources |= TRACK_SOURCE_RADAR;
                tr.hits += 1;
                tr.updated_ns = tr.updated_ns.max(t_ns);
                if tr.hits >= self.params.confirm_hits {
                    tr.confirmed = true;
                }
                self.stats.radar_associated += 1;
            } else {
                self.stats.refused_updates += 1;
            }
        }
        let v0 = self.params.init_velocity_std_mps.powi(2);
        for (i, p) in plots.iter().enumerate() {
            if self.plot_used[i] || self.plot_gated[i] {
                continue;
            }
            let f = CvFilter::new(
                [p.north_m, p.east_m, 0.0, 0.0],
                [P0_AIS[0], P0_AIS[1], v0, v0],
            );
            if let Some(j) = self.start_track(t_ns, f) {
                let tr = &mut self.tracks[j];
                tr.sources = TRACK_SOURCE_RADAR;
                tr.hits = 1;
                tr.confirmed = self.params.confirm_hits <= 1;
            }
        }
        self.stats.malformed += malformed;
        malformed
    }

    /// Processes every report of an [`AisReports`] sample; returns how many were malformed.
    pub fn ais_reports(&mut self, reports: &AisReports) -> u64 {
        if reports.count as usize > MAX_AIS_REPORTS {
            self.stats.malformed += 1;
            return 1;
        }
        reports
            .valid()
            .iter()
            .map(|r| u64::from(!self.ais_report(r)))
            .sum()
    }

    /// Processes one AIS report at its `position_time_ns`; false (counted, skipped) when it is
    /// malformed: a non-finite position, or MMSI 0.
    pub fn ais_report(&mut self, rep: &AisReport) -> bool {
        let z = [rep.north_m, rep.east_m];
        if !finite2(z) || rep.mmsi == 0 {
            self.stats.malformed += 1;
            return false;
        }
        self.stats.ais_reports += 1;
        let t_ns = rep.position_time_ns;
        let q = self.params.q;
        let r_pos = self.ais_position_r();
        let velocity = self.ais_velocity(rep.sog_mps, rep.cog_rad);
        let mut index = self.tracks.iter().position(|t| t.mmsi == rep.mmsi);
        if index.is_none() {
            // Take over the radar-only track this report gates best with.
            let mut best: Option<(f64, usize)> = None;
            for (j, tr) in self.tracks.iter().enumerate() {
                if tr.mmsi != 0 {
                    continue;
                }
                let dt = t_ns.saturating_sub(tr.t_ns) as f64 * 1e-9;
                let d2 = tr
                    .filter
                    .predicted(dt, q)
                    .mahalanobis2(Block::Position, z, r_pos);
                if d2 <= self.params.gate_chi2 && best.is_none_or(|(b, _)| d2 < b) {
                    best = Some((d2, j));
                }
            }
            if let Some((_, j)) = best {
                self.tracks[j].mmsi = rep.mmsi;
                self.stats.ais_takeovers += 1;
                index = Some(j);
            }
        }
        match index {
            Some(j) => {
                let tr = &mut self.tracks[j];
                if tr.predict_to(t_ns, q) {
                    self.stats.late += 1;
                }
                let mut ok = tr.filter.update(Block::Position, z, r_pos);
                if let Some((v, r_v)) = velocity {
                    ok &= tr.filter.update(Block::Velocity, v, r_v);
                }
                if !ok {
                    self.stats.refused_updates += 1;
                }
                tr.updated_ns = tr.updated_ns.max(t_ns);
            }
            None => {
                let (v, pv) = match velocity {
                    Some((v, _)) => (v, [P0_AIS[2], P0_AIS[3]]),
                    None => ([0.0; 2], [self.params.init_velocity_std_mps.powi(2); 2]),
                };
                let f = CvFilter::new(
                    [z[0], z[1], v[0], v[1]],
                    [P0_AIS[0], P0_AIS[1], pv[0], pv[1]],
                );
                let Some(j) = self.start_track(t_ns, f) else {
                    return true;
                };
                index = Some(j);
                self.tracks[j].mmsi = rep.mmsi;
            }
        }
        if let Some(j) = index {
            let tr = &mut self.tracks[j];
            tr.sources |= TRACK_SOURCE_AIS;
            tr.hits += 1;
            tr.confirmed = true;
            if rep.length_m.is_finite() && rep.length_m > 0.0 {
                tr.length_m = rep.length_m;
            }
        }
        true
    }

    /// Track management at `t_ns`: drops stale tracks and merges duplicates. Call before
    /// [`Tracker::track_list`] on every publication.
    pub fn maintain(&mut self, t_ns: u64) {
        let p = self.params;
        let before = self.tracks.len();
        self.tracks
            .retain(|tr| tr.since_update_s(t_ns) <= tr.limits_s(&p).1);
        self.stats.dropped += (before - self.tracks.len()) as u64;
        // Merge: positions predicted to t_ns, gated with the sum of both covariances.
        let mut i = 0;
        while i < self.tracks.len() {
            let mut merged = false;
            for j in (i + 1)..self.tracks.len() {
                let (a, b) = (&self.tracks[i], &self.tracks[j]);
                if a.mmsi != 0 && b.mmsi != 0 {
                    continue;
                }
                let fa = a
                    .filter
                    .predicted(t_ns.saturating_sub(a.t_ns) as f64 * 1e-9, p.q);
                let fb = b
                    .filter
                    .predicted(t_ns.saturating_sub(b.t_ns) as f64 * 1e-9, p.q);
                let r = [
                    fb.p[(0, 0)],
                    0.5 * (fb.p[(0, 1)] + fb.p[(1, 0)]),
                    fb.p[(1, 1)],
                ];
                let d2 = fa.mahalanobis2(Block::Position, [fb.x[0], fb.x[1]], r);
                if d2 > p.gate_chi2 {
                    continue;
                }
                // Keep the identified one, else the older (lower index: created first).
                let drop = if b.mmsi != 0 && a.mmsi == 0 { i } else { j };
                let keep = if drop == i { j } else { i };
                let dropped = self.tracks[drop];
                let kept = &mut self.tracks[keep];
                kept.sources |= dropped.sources;
                kept.hits = kept.hits.max(dropped.hits);
                kept.confirmed |= dropped.confirmed;
                kept.updated_ns = kept.updated_ns.max(dropped.updated_ns);
                kept.created_ns = kept.created_ns.min(dropped.created_ns);
                self.tracks.remove(drop);
                self.stats.merged += 1;
                merged = true;
                break;
            }
            if !merged {
                i += 1;
            }
        }
    }

    /// The tracks predicted to `t_ns` (the tracker's own state is not changed), in creation
    /// order.
    pub fn track_list(&self, t_ns: u64) -> TrackList {
        let mut out = TrackList {
            count: 0,
            overflow_total: self.overflow_total,
            ..Default::default()
        };
        for (slot, tr) in out.tracks.iter_mut().zip(&self.tracks) {
            let f = tr
                .filter
                .predicted(t_ns.saturating_sub(tr.t_ns) as f64 * 1e-9, self.params.q);
            let since = tr.since_update_s(t_ns);
            let status = if !tr.confirmed {
                TrackStatus::Tentative
            } else if since > tr.limits_s(&self.params).0 {
                TrackStatus::Coasting
            } else {
                TrackStatus::Confirmed
            };
            let p = &f.p;
            *slot = Track {
                id: tr.id,
                mmsi: tr.mmsi,
                sources: tr.sources,
                status: status as u32,
                north_m: f.x[0],
                east_m: f.x[1],
                vel_north_mps: f.x[2],
                vel_east_mps: f.x[3],
                cov_position_m2: [p[(0, 0)], p[(0, 1)], p[(1, 1)]],
                cov_velocity_m2ps2: [p[(2, 2)], p[(2, 3)], p[(3, 3)]],
                cov_cross_m2ps: [p[(0, 2)], p[(0, 3)], p[(1, 2)], p[(1, 3)]],
                age_s: t_ns.saturating_sub(tr.created_ns) as f64 * 1e-9,
                since_update_s: since,
                length_m: tr.length_m,
            };
            out.count += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests;
