//! End-of-run metrics: collision, CPA per target, goal, cross-track error, COLREG encounters,
//! grounding — the metrics of `summary.json` ([`fairway_runfiles::summary::Summary`]).
//!
//! Everything here is a pure function of a [`RunData`]; no IPC, no clock. Distances are between ship
//! centres (hull extent is not subtracted), in the NED metres the run was recorded in.
//!
//! No NaN or infinity is ever written: a quantity that cannot be computed (no samples, no targets,
//! no waypoints) is `null` where the contract allows it and `0` otherwise, as each field documents.
//! Non-finite samples (a diverged simulation) are skipped, not propagated.
//!
//! ```
//! use fairway_recorder::metrics::{summarize, thresholds, Blocks};
//! use fairway_recorder::run_data::RunData;
//!
//! let th = thresholds(&fairway_scenario::EvaluationConfig::default());
//! let summary = summarize(&RunData::default(), &th, Blocks::empty());
//! assert!(!summary.goal_reached);
//! let json = serde_json::to_string(&summary).unwrap();
//! assert!(json.contains("\"time_to_goal_s\":null"));
//! ```

use std::collections::BTreeMap;

use fairway_runfiles::summary::{
    ColregSummary, CrossTrackError, HelmSummary, LogFile, NmpcSummary, ObserverSummary,
    ProcessHealth, Summary, TargetSummary, Thresholds, TrackingSummary,
};
use fairway_scenario::EvaluationConfig;

use crate::run_data::{EncounterSample, OwnSample, RunData, TargetSample};

/// The summary's lines, from the scenario's `[evaluation]`.
pub fn thresholds(e: &EvaluationConfig) -> Thresholds {
    Thresholds {
        collision_m: e.collision_m,
        near_miss_m: e.near_miss_m,
        min_cpa_m: e.min_cpa_m,
        goal_radius_m: e.goal_radius_m,
    }
}

/// The blocks of the summary that are not computed from the [`RunData`]: the log files, the
/// heartbeats and the controller and tracker statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocks {
    /// `run.mcap` as written.
    pub log: LogFile,
    /// `timing.mcap` as written.
    pub timing_log: LogFile,
    /// Heartbeats per process.
    pub processes: BTreeMap<String, ProcessHealth>,
    /// [`crate::controller_stats::nmpc_summary`].
    pub nmpc: Option<NmpcSummary>,
    /// [`crate::controller_stats::observer_summary`].
    pub observer: Option<ObserverSummary>,
    /// [`crate::tracking_stats::tracking_summary`].
    pub tracking: Option<TrackingSummary>,
    /// [`crate::collect::Collector::helm_summary`].
    pub helm: Option<HelmSummary>,
    /// Whether the run was degraded (see [`Summary::degraded`]).
    pub degraded: Option<bool>,
}

impl Blocks {
    /// Empty logs, no heartbeats, no controller or tracker blocks.
    pub fn empty() -> Self {
        Self {
            log: LogFile::mcap(fairway_runfiles::RUN_LOG, 0),
            timing_log: LogFile::mcap(fairway_runfiles::TIMING_LOG, 0),
            processes: BTreeMap::new(),
            nmpc: None,
            observer: None,
            tracking: None,
            helm: None,
            degraded: None,
        }
    }
}

/// Computes the run's [`Summary`] against `th`, with the `blocks` computed elsewhere. Never
/// panics; see the module doc for empty input.
///
/// The cross-track error: per own sample, the distance to the path polyline `own_waypoints`
/// (minimum over its segments, unsigned), from the first sample up to and including the first
/// sample inside the goal radius; after that the boat loiters and the distance would mean
/// nothing. A target's CPA is its smallest centre distance at the own sample times (the target
/// interpolated, never extrapolated); `t_cpa_s` is the first time of it.
pub fn summarize(run: &RunData, th: &Thresholds, blocks: Blocks) -> Summary {
    let sim_time_s = run
        .last_own_time_s()
        .filter(|t| t.is_finite())
        .unwrap_or(0.0);

    // Index of the first own sample inside the goal radius.
    let goal_idx = run.goal().and_then(|goal| {
        run.own
            .iter()
            .position(|s| dist([s.north_m, s.east_m], goal) <= th.goal_radius_m)
    });
    let time_to_goal_s = goal_idx.map(|i| run.own[i].t_s).filter(|t| t.is_finite());

    let transit = match goal_idx {
        Some(i) => &run.own[..=i],
        None => &run.own[..],
    };
    let cross_track_error_m = cross_track_stats(
        transit
            .iter()
            .filter_map(|s| distance_to_polyline([s.north_m, s.east_m], &run.own_waypoints)),
    );

    let targets: Vec<TargetSummary> = run
        .targets
        .iter()
        .map(|track| {
            let cpa = closest_approach(run, &track.samples);
            let cpa_m = cpa.map(|(d, _)| d);
            TargetSummary {
                id: track.id,
                cpa_m,
                t_cpa_s: cpa.map(|(_, t)| t),
                near_miss: cpa_m.is_some_and(|d| d <= th.near_miss_m),
                cpa_below_min: cpa_m.is_some_and(|d| d < th.min_cpa_m),
                collision: cpa_m.is_some_and(|d| d <= th.collision_m),
            }
        })
        .collect();

    let min_target_distance_m = targets.iter().filter_map(|t| t.cpa_m).reduce(f64::min);
    let colregs = colregs(run).0;
    let seamanship = crate::seamanship::seamanship(run, time_to_goal_s, &colregs, &targets);

    Summary {
        scenario: run.scenario.clone(),
        controller: run.controller.clone(),
        clock: run.clock.clone(),
        sim_time_s,
        wall_time_s: if run.wall_time_s.is_finite() {
            run.wall_time_s
        } else {
            0.0
        },
        completed: run.completed,
        collision: targets.iter().any(|t| t.collision),
        grounded: run.grounded,
        goal_reached: time_to_goal_s.is_some(),
        time_to_goal_s,
        min_target_distance_m,
        min_grounding_distance_m: run.min_grounding_distance_m.filter(|d| d.is_finite()),
        cross_track_error_m,
        targets,
        thresholds: *th,
        log: blocks.log,
        timing_log: Some(blocks.timing_log),
        processes: blocks.processes,
        nmpc: blocks.nmpc,
        observer: blocks.observer,
        colregs,
        tracking: blocks.tracking,
        helm: blocks.helm,
        // The supervisor adds these once the run is over (it knows what it did).
        faults: None,
        degraded: blocks.degraded,
        seamanship,
    }
}

/// A course change at least this large counts as a turn \[deg\]: above the 2 deg a detectable
/// change needs (method.md section 9) and clear of the yaw waves cause.
pub const TURN_MIN_DEG: f64 = 5.0;

fn situation_name(code: u32) -> Option<&'static str> {
    Some(match code {
        1 => "head-on",
        2 => "overtaking",
        3 => "being-overtaken",
        4 => "crossing-give-way",
        5 => "crossing-stand-on",
        _ => return None,
    })
}

fn role_name(code: u32) -> Option<&'static str> {
    Some(match code {
        1 => "give-way",
        2 => "stand-on",
        _ => return None,
    })
}

/// The `colregs` entries of a run ([`ColregSummary`]: what the own ship did in each COLREG
/// encounter), and the number of classification samples skipped for an unknown situation or
/// role code or a non-finite time. Never panics.
///
/// An encounter is one stretch of time in which guidance classified one track with one
/// situation (from its detection within `colreg_range_m` until the pair has passed and opened;
/// guidance latches the situation meanwhile).
///
/// - `id`: the scenario target the track is: its MMSI when AIS identified it (and a target has
///   that id), else the true target nearest to the track's reported position at the
///   encounter's closest range, else (no track positions logged) the target whose true range
///   best matches the range guidance saw then.
/// - `first_action_s`: the first time the encounter's field acted on the reference (guidance's
///   `acting` flag); `null` if it never did.
/// - `max_course_change_deg` and `turn`: the own ship's true course over ground
///   (heading + atan(v / u)) is compared with the course it held at the first action (at the
///   detection, when it never acted), from then until the pair has passed: the first
///   classification at or after that time whose predicted closest approach is behind the pair
///   (TCPA <= 0), else the end of the encounter. `max_course_change_deg` is the largest
///   deviation in magnitude (>= 0); `turn` is the side of the first deviation of at least
///   [`TURN_MIN_DEG`], `starboard` (clockwise) or `port` (the way the boat turned to act; its
///   return to the path comes after), or `none` if the course stayed within it.
/// - `cpa_m`: the realised closest approach to that target over the run (as in `targets`).
pub fn colregs(run: &RunData) -> (Vec<ColregSummary>, usize) {
    let mut skipped = 0;
    // Encounters per track: consecutive samples of one situation.
    let mut open: std::collections::BTreeMap<u32, Vec<EncounterSample>> = Default::default();
    let mut done: Vec<Vec<EncounterSample>> = Vec::new();
    for e in &run.encounters {
        if !e.t_s.is_finite() || (e.situation != 0 && role_name(e.role).is_none()) {
            skipped += 1;
            continue;
        }
        if e.situation != 0 && situation_name(e.situation).is_none() {
            skipped += 1;
            continue;
        }
        let same = open
            .get(&e.track_id)
            .is_some_and(|v| v.last().is_some_and(|l| l.situation == e.situation));
        if !same {
            if let Some(v) = open.remove(&e.track_id) {
                done.push(v);
            }
            if e.situation != 0 {
                open.insert(e.track_id, vec![*e]);
            }
        } else if let Some(v) = open.get_mut(&e.track_id) {
            v.push(*e);
        }
    }
    done.extend(open.into_values());
    done.sort_by(|a, b| {
        a[0].t_s
            .total_cmp(&b[0].t_s)
            .then(a[0].track_id.cmp(&b[0].track_id))
    });
    let out = done
        .iter()
        .map(|samples| summarize_encounter(run, samples))
        .collect();
    (out, skipped)
}

/// One encounter's entry; `samples` is non-empty, of one track and one situation, in time
/// order.
fn summarize_encounter(run: &RunData, samples: &[EncounterSample]) -> ColregSummary {
    let first = samples[0];
    let end_s = samples[samples.len() - 1].t_s;
    let target = associate(run, samples);
    let cpa = target.and_then(|t| closest_approach(run, &t.samples));
    let first_action_s = samples.iter().find(|e| e.acting).map(|e| e.t_s);
    let t0 = first_action_s.unwrap_or(first.t_s);
    let t_pass = samples
        .iter()
        .find(|e| e.t_s >= t0 && e.tcpa_s <= 0.0)
        .map_or(end_s, |e| e.t_s);
    let held = own_at_time(&run.own, t0).and_then(course_over_ground);
    let (mut extreme, mut first_turn) = (0.0_f64, None);
    if let Some(held) = held {
        for s in run.own.iter().filter(|s| s.t_s >= t0 && s.t_s <= t_pass) {
            if let Some(c) = course_over_ground(s) {
                let d = wrap_deg(c - held);
                extreme = extreme.max(d.abs());
                if first_turn.is_none() && d.abs() >= TURN_MIN_DEG {
                    first_turn = Some(if d > 0.0 { "starboard" } else { "port" });
                }
            }
        }
    }
    ColregSummary {
        id: target.map(|t| t.id),
        track_id: first.track_id,
        situation: situation_name(first.situation)
            .unwrap_or("unknown")
            .to_string(),
        role: role_name(first.role).unwrap_or("unknown").to_string(),
        detected_s: first.t_s,
        first_action_s,
        max_course_change_deg: extreme,
        turn: first_turn.unwrap_or("none").to_string(),
        cpa_m: cpa.map(|(d, _)| d),
    }
}

/// The scenario target an encounter's track is (see [`ColregSummary`]).
fn associate<'a>(
    run: &'a RunData,
    samples: &[EncounterSample],
) -> Option<&'a crate::run_data::TargetTrack> {
    if let Some(t) = samples
        .iter()
        .find(|e| e.mmsi != 0)
        .and_then(|e| run.targets.iter().find(|t| t.id == e.mmsi))
    {
        return Some(t);
    }
    let closest = samples
        .iter()
        .filter(|e| e.range_m.is_finite())
        .min_by(|a, b| a.range_m.total_cmp(&b.range_m))?;
    let t_s = closest.t_s;
    let fix = run
        .track_fixes
        .iter()
        .filter(|f| f.track_id == closest.track_id && (f.t_s - t_s).abs() <= 1.0)
        .min_by(|a, b| (a.t_s - t_s).abs().total_cmp(&(b.t_s - t_s).abs()));
    let score = |t: &crate::run_data::TargetTrack| -> Option<f64> {
        let p = target_position_at(&t.samples, t_s)?;
        match fix {
            Some(f) => Some(dist(p, [f.north_m, f.east_m])),
            None => {
                let own = own_at_time(&run.own, t_s)?;
                Some((dist(p, [own.north_m, own.east_m]) - closest.range_m).abs())
            }
        }
    };
    run.targets
        .iter()
        .filter_map(|t| score(t).filter(|d| d.is_finite()).map(|d| (t, d)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(t, _)| t)
}

/// The own sample nearest in time to `t_s`.
fn own_at_time(own: &[OwnSample], t_s: f64) -> Option<&OwnSample> {
    let i = own.partition_point(|s| s.t_s < t_s);
    let after = own.get(i);
    let before = i.checked_sub(1).and_then(|j| own.get(j));
    match (before, after) {
        (Some(b), Some(a)) => Some(if t_s - b.t_s <= a.t_s - t_s { b } else { a }),
        (b, a) => b.or(a),
    }
}

/// Course over ground \[deg\] of an own sample, `None` when not finite or at rest.
fn course_over_ground(s: &OwnSample) -> Option<f64> {
    let c = s.heading_rad.to_degrees() + s.sway_mps.atan2(s.surge_mps).to_degrees();
    (c.is_finite() && s.surge_mps.hypot(s.sway_mps) > 0.1).then_some(c)
}

/// An angle difference wrapped to \[-180, 180) \[deg\].
fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Minimum centre distance to a target and its own-sample time, `(distance_m, t_s)`.
///
/// The target is interpolated to each own sample time; own times outside the target's sampled span
/// are skipped rather than extrapolated.
fn closest_approach(run: &RunData, target: &[TargetSample]) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for s in &run.own {
        let Some(p) = target_position_at(target, s.t_s) else {
            continue;
        };
        let d = dist([s.north_m, s.east_m], p);
        // Strict `<` keeps the first time of a tied minimum.
        if d.is_finite() && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, s.t_s));
        }
    }
    best
}

/// Target position `[north_m, east_m]` at `t_s`, linear between the bracketing samples.
///
/// `None` outside the sampled span, for an empty track, or a non-finite time.
pub(crate) fn target_position_at(samples: &[TargetSample], t_s: f64) -> Option<[f64; 2]> {
    let i = samples.partition_point(|s| s.t_s < t_s);
    if let Some(s) = samples.get(i).filter(|s| s.t_s == t_s) {
        return Some([s.north_m, s.east_m]);
    }
    if i == 0 || i == samples.len() {
        return None;
    }
    // Here samples[i-1].t_s < t_s < samples[i].t_s, so the span is positive.
    let (a, b) = (&samples[i - 1], &samples[i]);
    let w = (t_s - a.t_s) / (b.t_s - a.t_s);
    Some([
        a.north_m + w * (b.north_m - a.north_m),
        a.east_m + w * (b.east_m - a.east_m),
    ])
}

/// Unsigned distance from `p` to the polyline through `path` (min over segments) \[m\].
///
/// A single waypoint is a point; `None` for an empty path or a non-finite result.
pub(crate) fn distance_to_polyline(p: [f64; 2], path: &[[f64; 2]]) -> Option<f64> {
    let d = match path {
        [] => return None,
        [only] => dist(p, *only),
        _ => path
            .windows(2)
            .map(|w| distance_to_segment(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min),
    };
    d.is_finite().then_some(d)
}

fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    if len2 == 0.0 {
        return dist(p, a);
    }
    let s = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
    dist(p, [a[0] + s * ab[0], a[1] + s * ab[1]])
}

fn cross_track_stats(errors_m: impl Iterator<Item = f64>) -> CrossTrackError {
    let (mut n, mut sum, mut sum2, mut max) = (0usize, 0.0, 0.0, 0.0_f64);
    for e in errors_m {
        let e = e.abs();
        n += 1;
        sum += e;
        sum2 += e * e;
        max = max.max(e);
    }
    if n == 0 {
        return CrossTrackError::default();
    }
    let nf = n as f64;
    CrossTrackError {
        mean_abs: sum / nf,
        max_abs: max,
        rms: (sum2 / nf).sqrt(),
        samples: n,
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_data::{OwnSample, TargetTrack};

    const TOL: f64 = 1e-9;

    /// The scenario's default lines.
    pub(super) fn th() -> Thresholds {
        thresholds(&EvaluationConfig::default())
    }

    fn own_at(t_s: f64, north_m: f64, east_m: f64) -> OwnSample {
        OwnSample {
            t_s,
            north_m,
            east_m,
            ..Default::default()
        }
    }

    fn tgt(t_s: f64, north_m: f64, east_m: f64) -> TargetSample {
        TargetSample {
            t_s,
            north_m,
            east_m,
            ..Default::default()
        }
    }

    /// Own ship northbound at 5 m/s along East = `east_m`, 1 s samples, 0..=`t_end_s`.
    fn northbound(east_m: f64, t_end_s: usize) -> Vec<OwnSample> {
        (0..=t_end_s)
            .map(|k| own_at(k as f64, 5.0 * k as f64, east_m))
            .collect()
    }

    fn static_pair(target_east_m: f64) -> RunData {
        RunData {
            own: vec![own_at(0.0, 0.0, 0.0), own_at(1.0, 0.0, 0.0)],
            targets: vec![TargetTrack {
                id: 7,
                samples: vec![tgt(0.0, 0.0, target_east_m), tgt(1.0, 0.0, target_east_m)],
                ..Default::default()
            }],
            ..Default::default()
        }
    }

    #[test]
    fn constant_offset_gives_constant_cross_track_error() {
        let run = RunData {
            own: northbound(5.0, 100),
            own_waypoints: vec![[0.0, 0.0], [10_000.0, 0.0]],
            ..Default::default()
        };
        let x = summarize(&run, &th(), Blocks::empty()).cross_track_error_m;
        assert_eq!(x.samples, 101);
        assert!((x.mean_abs - 5.0).abs() < TOL);
        assert!((x.max_abs - 5.0).abs() < TOL);
        assert!((x.rms - 5.0).abs() < TOL);
    }

    #[test]
    fn alternating_offset_gives_known_mean_max_rms() {
        // +3 m and -4 m (port/starboard) alternately: mean |e| 3.5, max 4, rms sqrt(12.5).
        let own: Vec<_> = (0..100)
            .map(|k| own_at(k as f64, k as f64, if k % 2 == 0 { 3.0 } else { -4.0 }))
            .collect();
        let run = RunData {
            own,
            own_waypoints: vec![[-10.0, 0.0], [1000.0, 0.0]],
            ..Default::default()
        };
        let x = summarize(&run, &th(), Blocks::empty()).cross_track_error_m;
        assert!((x.mean_abs - 3.5).abs() < TOL);
        assert!((x.max_abs - 4.0).abs() < TOL);
        assert!((x.rms - 12.5_f64.sqrt()).abs() < TOL);
    }

    #[test]
    fn polyline_distance_takes_nearest_segment_and_clamps_ends() {
        let path = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]];
        // Near the second leg.
        assert!((distance_to_polyline([90.0, 50.0], &path).unwrap() - 10.0).abs() < TOL);
        // Beyond the start: distance to the start point, not to the infinite line.
        assert!((distance_to_polyline([-3.0, 4.0], &path).unwrap() - 5.0).abs() < TOL);
        assert_eq!(distance_to_polyline([1.0, 1.0], &[]), None);
        assert!((distance_to_polyline([3.0, 4.0], &[[0.0, 0.0]]).unwrap() - 5.0).abs() < TOL);
    }

    #[test]
    fn head_on_pass_gives_known_cpa_and_time() {
        // Own northbound at E = 0, target southbound at E = 200, both 5 m/s, abeam at t = 100 s.
        let samples = (0..=200)
            .map(|k| tgt(k as f64, 1000.0 - 5.0 * k as f64, 200.0))
            .collect();
        let run = RunData {
            own: northbound(0.0, 200),
            targets: vec![TargetTrack {
                id: 1,
                length_m: 8.45,
                samples,
                waypoints: vec![],
            }],
            ..Default::default()
        };
        let s = summarize(&run, &th(), Blocks::empty());
        let t = s.targets[0];
        assert_eq!(t.id, 1);
        assert!((t.cpa_m.unwrap() - 200.0).abs() < TOL);
        assert!((t.t_cpa_s.unwrap() - 100.0).abs() < TOL);
        assert!(!t.near_miss && !t.cpa_below_min && !t.collision && !s.collision);
        assert_eq!(s.min_target_distance_m, t.cpa_m);
    }

    #[test]
    fn target_sampled_at_other_times_is_interpolated() {
        // Same encounter, target sampled every 2 s at odd half seconds; its motion is linear, so
        // interpolation to the own times is exact.
        let samples = (0..=100)
            .map(|k| {
                let t = -0.5 + 2.0 * k as f64;
                tgt(t, 1000.0 - 5.0 * t, 200.0)
            })
            .collect();
        let run = RunData {
            own: northbound(0.0, 200),
            targets: vec![TargetTrack {
                id: 2,
                samples,
                ..Default::default()
            }],
            ..Default::default()
        };
        let t = summarize(&run, &th(), Blocks::empty()).targets[0];
        assert!((t.cpa_m.unwrap() - 200.0).abs() < 1e-6);
        assert!((t.t_cpa_s.unwrap() - 100.0).abs() < TOL);
    }

    #[test]
    fn interpolation_does_not_extrapolate() {
        let samples = [tgt(10.0, 0.0, 0.0), tgt(20.0, 10.0, 0.0)];
        assert_eq!(target_position_at(&samples, 9.9), None);
        assert_eq!(target_position_at(&samples, 20.1), None);
        assert_eq!(target_position_at(&samples, f64::NAN), None);
        assert_eq!(target_position_at(&samples, 20.0), Some([10.0, 0.0]));
        let mid = target_position_at(&samples, 12.5).unwrap();
        assert!((mid[0] - 2.5).abs() < TOL);
        assert_eq!(target_position_at(&[], 0.0), None);
    }

    #[test]
    fn collision_flag_flips_at_threshold() {
        let th = th();
        let at = summarize(&static_pair(30.0), &th, Blocks::empty());
        assert!(at.collision && at.targets[0].collision);
        let beyond = summarize(&static_pair(30.0 + 1e-9), &th, Blocks::empty());
        assert!(!beyond.collision && !beyond.targets[0].collision);
        assert!(beyond.targets[0].near_miss);
    }

    #[test]
    fn near_miss_and_min_cpa_flags_at_their_lines() {
        let th = th();
        assert!(summarize(&static_pair(50.0), &th, Blocks::empty()).targets[0].near_miss);
        assert!(!summarize(&static_pair(50.001), &th, Blocks::empty()).targets[0].near_miss);
        let at_min = summarize(&static_pair(100.0), &th, Blocks::empty()).targets[0];
        assert!(!at_min.cpa_below_min && !at_min.near_miss);
        assert!(summarize(&static_pair(99.999), &th, Blocks::empty()).targets[0].cpa_below_min);
    }

    #[test]
    fn goal_detected_at_first_sample_inside_radius_and_xte_stops_there() {
        // Northbound 1 m/s on the path; goal at N 1000, radius 59.15: first inside at N 941, t = 941 s.
        let mut own: Vec<_> = (0..=960).map(|k| own_at(k as f64, k as f64, 0.0)).collect();
        // Loitering far off the path after the goal must not count.
        own.extend((961..1000).map(|k| own_at(k as f64, 1000.0, 500.0)));
        let run = RunData {
            own,
            own_waypoints: vec![[0.0, 0.0], [1000.0, 0.0]],
            ..Default::default()
        };
        let s = summarize(&run, &th(), Blocks::empty());
        assert!(s.goal_reached);
        assert_eq!(s.time_to_goal_s, Some(941.0));
        assert_eq!(s.cross_track_error_m.samples, 942);
        assert_eq!(s.cross_track_error_m.max_abs, 0.0);
        assert_eq!(s.sim_time_s, 999.0);
    }

    #[test]
    fn goal_not_reached_outside_radius() {
        let run = RunData {
            own: (0..=940).map(|k| own_at(k as f64, k as f64, 0.0)).collect(),
            own_waypoints: vec![[0.0, 0.0], [1000.0, 0.0]],
            ..Default::default()
        };
        let s = summarize(&run, &th(), Blocks::empty());
        assert!(!s.goal_reached);
        assert_eq!(s.time_to_goal_s, None);
        assert_eq!(s.cross_track_error_m.samples, 941);
    }

    #[test]
    fn empty_run_gives_nulls_and_zeros_without_nan() {
        let mut run = RunData {
            wall_time_s: f64::NAN,
            ..Default::default()
        };
        run.targets.push(TargetTrack::default());
        let s = summarize(&run, &th(), Blocks::empty());
        assert_eq!(s.sim_time_s, 0.0);
        assert_eq!(s.wall_time_s, 0.0);
        assert!(!s.collision && !s.goal_reached);
        assert_eq!(s.min_target_distance_m, None);
        assert_eq!(s.targets[0].cpa_m, None);
        assert_eq!(s.cross_track_error_m, CrossTrackError::default());
        let json = s.to_json_pretty().unwrap();
        assert!(!json.contains("NaN") && !json.contains("inf"));
    }

    #[test]
    fn json_has_the_contract_keys() {
        let mut run = static_pair(123.4);
        run.scenario = "head-on".into();
        run.controller = "pid".into();
        run.clock = "lockstep".into();
        let v = serde_json::to_value(summarize(&run, &th(), Blocks::empty())).unwrap();
        for key in [
            "scenario",
            "controller",
            "clock",
            "sim_time_s",
            "wall_time_s",
            "completed",
            "collision",
            "grounded",
            "goal_reached",
            "time_to_goal_s",
            "min_target_distance_m",
            "min_grounding_distance_m",
            "cross_track_error_m",
            "targets",
            "thresholds",
        ] {
            assert!(v.get(key).is_some(), "missing key {key}");
        }
        for key in ["mean_abs", "max_abs", "rms"] {
            assert!(v["cross_track_error_m"].get(key).is_some(), "missing {key}");
        }
        for key in ["id", "cpa_m", "t_cpa_s", "near_miss", "cpa_below_min"] {
            assert!(v["targets"][0].get(key).is_some(), "missing {key}");
        }
        assert!(v["grounded"].is_null() && v["min_grounding_distance_m"].is_null());
        assert_eq!(
            v["thresholds"]["goal_radius_m"],
            serde_json::json!(7.0 * 8.45)
        );
        assert_eq!(v["thresholds"]["collision_m"], serde_json::json!(30.0));
        assert_eq!(v["targets"][0]["id"], serde_json::json!(7));
    }

    #[test]
    fn grounding_inputs_pass_through() {
        let run = RunData {
            grounded: Some(false),
            min_grounding_distance_m: Some(42.0),
            ..Default::default()
        };
        let s = summarize(&run, &th(), Blocks::empty());
        assert_eq!(s.grounded, Some(false));
        assert_eq!(s.min_grounding_distance_m, Some(42.0));
    }
}

/// Grounding against a chart's hazards: the smallest distance of the own ship's centre to a
/// hazard over the run (0 inside one), and whether the hull came within half a boat length of
/// one (scenarios.md: grounding when the hull is within L/2 of a hazard).
pub fn grounding(run: &RunData, hazards: &fairway_charts::Hazards) -> (bool, Option<f64>) {
    let min = run
        .own
        .iter()
        .filter(|s| s.north_m.is_finite() && s.east_m.is_finite())
        .filter_map(|s| {
            let p = [s.north_m, s.east_m];
            if hazards.contains(p) {
                Some(0.0)
            } else {
                hazards.closest(p).map(|(d, _)| d)
            }
        })
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))));
    (min.is_some_and(|d| d <= run.own_length_m / 2.0), min)
}

#[cfg(test)]
mod grounding_tests {
    use super::*;
    use crate::run_data::OwnSample;

    fn run_through(points: &[[f64; 2]]) -> RunData {
        RunData {
            own: points
                .iter()
                .enumerate()
                .map(|(i, p)| OwnSample {
                    t_s: i as f64,
                    north_m: p[0],
                    east_m: p[1],
                    ..Default::default()
                })
                .collect(),
            own_length_m: 8.45,
            ..Default::default()
        }
    }

    #[test]
    fn grounding_is_judged_on_the_shipped_chart() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../config/charts/archipelago.geojson");
        let hazards = fairway_charts::Chart::load(&path, &fairway_charts::ChartOptions::default())
            .unwrap()
            .hazards();
        // Straight over Storholmen (centre N 1800, E 700): aground.
        let (grounded, min) =
            grounding(&run_through(&[[1000.0, 700.0], [1800.0, 700.0]]), &hazards);
        assert!(grounded);
        assert_eq!(min, Some(0.0));
        // Open water far from everything: not aground, a positive distance.
        let (grounded, min) = grounding(
            &run_through(&[[-400.0, -1400.0], [-300.0, -1400.0]]),
            &hazards,
        );
        assert!(!grounded);
        assert!(min.unwrap() > 50.0, "{min:?}");
        assert_eq!(grounding(&run_through(&[]), &hazards), (false, None));
    }
}

#[cfg(test)]
mod colreg_tests {
    use super::tests::th;
    use super::*;
    use crate::run_data::{OwnSample, TargetTrack, TrackFix};

    /// Own ship at 5 m/s from the origin, heading North but `turn_deg` to starboard between
    /// 40 s and 120 s (course changes at once), 1 s samples to 300 s.
    fn own_with_turn(turn_deg: f64) -> Vec<OwnSample> {
        let (mut n, mut e) = (0.0, 0.0);
        (0..=300)
            .map(|k| {
                let t_s = k as f64;
                let psi = if (40.0..120.0).contains(&t_s) {
                    turn_deg.to_radians()
                } else {
                    0.0
                };
                let s = OwnSample {
                    t_s,
                    north_m: n,
                    east_m: e,
                    heading_rad: psi,
                    surge_mps: 5.0,
                    ..Default::default()
                };
                n += 5.0 * psi.cos();
                e += 5.0 * psi.sin();
                s
            })
            .collect()
    }

    /// A target on a straight line: at `start` (N, E) at t = 0, velocity `v` (N, E).
    fn straight_target(id: u32, start: [f64; 2], v: [f64; 2]) -> TargetTrack {
        TargetTrack {
            id,
            samples: (0..=300)
                .map(|k| {
                    let t = k as f64;
                    TargetSample {
                        t_s: t,
                        north_m: start[0] + v[0] * t,
                        east_m: start[1] + v[1] * t,
                        ..Default::default()
                    }
                })
                .collect(),
            ..Default::default()
        }
    }

    /// Guidance's classification of track `track_id` (as `target`), every second of `span`,
    /// acting within `acting`; ranges from the true states.
    fn classified(
        run: &RunData,
        target: usize,
        track_id: u32,
        mmsi: u32,
        (situation, role): (u32, u32),
        span: std::ops::Range<usize>,
        acting: std::ops::Range<usize>,
    ) -> Vec<EncounterSample> {
        span.map(|k| {
            let o = &run.own[k];
            let p = target_position_at(&run.targets[target].samples, o.t_s).unwrap();
            // The pair passes about when the target comes abeam (it runs South, the own ship
            // North).
            EncounterSample {
                t_s: o.t_s,
                track_id,
                mmsi,
                situation,
                role,
                acting: acting.contains(&k),
                range_m: dist(p, [o.north_m, o.east_m]),
                tcpa_s: (p[0] - o.north_m) / 10.0,
            }
        })
        .collect()
    }

    /// Target 1 head-on on the own ship's track, and target 2 crossing far off.
    fn head_on_run(turn_deg: f64) -> RunData {
        RunData {
            own: own_with_turn(turn_deg),
            targets: vec![
                straight_target(2, [3000.0, -2500.0], [0.0, 5.0]),
                straight_target(1, [1500.0, 0.0], [-5.0, 0.0]),
            ],
            ..Default::default()
        }
    }

    #[test]
    fn a_starboard_turn_is_measured_from_the_course_at_first_action() {
        let mut run = head_on_run(30.0);
        // Track 17, no MMSI: associated by range. Acting from 39 s (the last second on the old course) to 110 s.
        run.encounters = classified(&run, 1, 17, 0, (1, 1), 20..200, 39..110);
        let (c, skipped) = colregs(&run);
        assert_eq!(skipped, 0);
        assert_eq!(c.len(), 1, "{c:?}");
        let e = &c[0];
        assert_eq!(e.id, Some(1));
        assert_eq!(
            (e.situation.as_str(), e.role.as_str()),
            ("head-on", "give-way")
        );
        assert_eq!((e.detected_s, e.first_action_s), (20.0, Some(39.0)));
        assert_eq!(e.turn, "starboard");
        assert!((e.max_course_change_deg - 30.0).abs() < 1e-9, "{e:?}");
        let s = summarize(&run, &th(), Blocks::empty());
        let target = s.targets.iter().find(|t| t.id == 1).unwrap();
        assert_eq!(e.cpa_m, target.cpa_m);
        assert_eq!(s.colregs, c);
        let json = serde_json::to_value(&s).unwrap();
        for key in [
            "id",
            "situation",
            "role",
            "first_action_s",
            "max_course_change_deg",
            "turn",
            "cpa_m",
        ] {
            assert!(json["colregs"][0].get(key).is_some(), "missing {key}");
        }
    }

    #[test]
    fn a_port_turn_and_no_turn_are_told_apart() {
        let mut run = head_on_run(-20.0);
        run.encounters = classified(&run, 1, 17, 0, (1, 1), 20..200, 39..110);
        assert_eq!(colregs(&run).0[0].turn, "port");
        // Stand-on that never acts and holds its course: no action, no turn.
        let mut run = head_on_run(0.0);
        run.encounters = classified(&run, 1, 17, 0, (5, 2), 20..200, 0..0);
        let e = &colregs(&run).0[0];
        assert_eq!(
            (e.situation.as_str(), e.role.as_str(), e.turn.as_str()),
            ("crossing-stand-on", "stand-on", "none")
        );
        assert_eq!(e.first_action_s, None);
        assert_eq!(e.max_course_change_deg, 0.0);
    }

    #[test]
    fn the_target_is_found_by_mmsi_then_by_track_position() {
        let mut run = head_on_run(30.0);
        // The MMSI names target 2, whatever the ranges say.
        run.encounters = classified(&run, 1, 17, 2, (1, 1), 20..200, 39..110);
        assert_eq!(colregs(&run).0[0].id, Some(2));
        // Without an MMSI, a logged track position next to target 2 decides.
        run.encounters = classified(&run, 1, 17, 0, (1, 1), 20..200, 39..110);
        run.track_fixes = (0..=300)
            .map(|k| {
                let p = target_position_at(&run.targets[0].samples, k as f64).unwrap();
                TrackFix {
                    t_s: k as f64,
                    track_id: 17,
                    north_m: p[0] + 3.0,
                    east_m: p[1] - 4.0,
                }
            })
            .collect();
        assert_eq!(colregs(&run).0[0].id, Some(2));
    }

    #[test]
    fn encounters_split_on_a_new_situation_and_bad_codes_are_skipped() {
        let mut run = head_on_run(30.0);
        let mut samples = classified(&run, 1, 17, 0, (1, 1), 20..100, 40..60);
        // A gap (situation none), then the same track classified again as crossing.
        samples.extend(classified(&run, 1, 17, 0, (0, 0), 100..110, 0..0));
        samples.extend(classified(&run, 1, 17, 0, (4, 1), 110..150, 0..0));
        let mut bad = samples[5];
        bad.situation = 99;
        samples.insert(6, bad);
        let mut nan = samples[7];
        nan.t_s = f64::NAN;
        samples.insert(8, nan);
        run.encounters = samples;
        let (c, skipped) = colregs(&run);
        assert_eq!(skipped, 2);
        assert_eq!(
            c.iter().map(|e| e.situation.as_str()).collect::<Vec<_>>(),
            ["head-on", "crossing-give-way"]
        );
        assert_eq!(c[1].detected_s, 110.0);
        assert_eq!(c[1].first_action_s, None);
        // Nothing logged: no entries.
        assert!(colregs(&RunData::default()).0.is_empty());
    }
}
