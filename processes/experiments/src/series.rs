//! Time series of a run, read from its `run.mcap`, and what the report derives from them.
//!
//! The log is read with the run files' reader ([`fairway_runfiles::log`]); only the channels
//! below are decoded, each thinned to one sample per [`SAMPLE_INTERVAL_S`] (the plant publishes
//! at 50 Hz; the figures and the checks need far less):
//!
//! | topic | used for |
//! |---|---|
//! | `/fairway/truth/ownship` | position, u, v, r, heading |
//! | `/fairway/truth/targets` | target positions |
//! | `/fairway/truth/disturbance` | the true disturbance (`total_equivalent`) |
//! | `/fairway/disturbance` | the observer's estimate `tau_hat` and its health |
//! | `/fairway/guidance` | the surge the guidance asks for (NMPC runs only) |

use fairway_runfiles::log::RunLog;
use fairway_runfiles::records::topic;
pub use fairway_runfiles::records::{ForceSample, OwnSample, TargetSample};
use fairway_runfiles::RunFileError;
use fairway_types::{
    services, DisturbanceEstimate, GuidanceReference, TargetShips, TrueDisturbance,
    VesselStateSample,
};
use std::collections::BTreeMap;
use std::path::Path;

/// Interval the series are thinned to \[s\].
pub const SAMPLE_INTERVAL_S: f64 = 0.1;

/// Interval of the distance-to-land series \[s\] (each point is a chart query).
pub const LAND_INTERVAL_S: f64 = 1.0;

/// The series of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunSeries {
    /// True own-ship state.
    pub own: Vec<OwnSample>,
    /// True target positions by id.
    pub targets: BTreeMap<u32, Vec<TargetSample>>,
    /// True disturbance (total, as an equivalent body force).
    pub disturbance_true: Vec<ForceSample>,
    /// Observer estimate.
    pub disturbance_hat: Vec<ForceSample>,
    /// Surge the guidance asks for \[m/s\], `(t_s, u_des)`.
    pub surge_des: Vec<(f64, f64)>,
}

impl RunSeries {
    /// Reads the series from the MCAP log at `path`.
    ///
    /// # Errors
    /// [`RunFileError`] naming the file.
    pub fn read(path: &Path) -> Result<Self, RunFileError> {
        Self::from_log(&RunLog::open(path)?)
    }

    /// The series of a log.
    ///
    /// # Errors
    /// [`RunFileError::Format`] naming the file (and the topic and time of a bad message).
    pub fn from_log(log: &RunLog) -> Result<Self, RunFileError> {
        let topics = [
            services::TRUTH_OWNSHIP,
            services::TRUTH_TARGETS,
            services::TRUTH_DISTURBANCE,
            services::DISTURBANCE,
            services::GUIDANCE,
        ]
        .map(|s| topic(&s));
        let mut s = RunSeries::default();
        let mut last = [f64::NEG_INFINITY; 5];
        for m in log.messages()? {
            let m = m?;
            let Some(k) = topics.iter().position(|t| t == m.topic()) else {
                continue;
            };
            let t_s = m.log_time_ns as f64 * 1e-9;
            if t_s < last[k] + SAMPLE_INTERVAL_S - 1e-6 {
                continue;
            }
            last[k] = t_s;
            match k {
                0 => {
                    let v = m.record::<VesselStateSample>()?;
                    s.own.push(OwnSample::of(v.header.sim_time_s, &v.data));
                }
                1 => {
                    let v = m.record::<TargetShips>()?;
                    for ship in v.data.valid() {
                        let sample = TargetSample::of(v.header.sim_time_s, ship);
                        s.targets.entry(ship.id).or_default().push(sample);
                    }
                }
                2 => {
                    let v = m.record::<TrueDisturbance>()?;
                    let sample = ForceSample::truth(v.header.sim_time_s, &v.data);
                    s.disturbance_true.push(sample);
                }
                3 => {
                    let v = m.record::<DisturbanceEstimate>()?;
                    let sample = ForceSample::estimate(v.header.sim_time_s, &v.data);
                    s.disturbance_hat.push(sample);
                }
                _ => {
                    let v = m.record::<GuidanceReference>()?;
                    s.surge_des
                        .push((v.header.sim_time_s, v.data.surge_des_mps));
                }
            }
        }
        Ok(s)
    }
}

/// What the report needs to know of a scenario beyond the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFacts {
    /// The planned path: start, then the waypoints, `[north_m, east_m]`.
    pub path: Vec<[f64; 2]>,
    /// Speed plan u_sp \[m/s\].
    pub speed_plan_mps: f64,
    /// Range within which guidance's fields act on a target \[m\] (`guidance.r_safety_m`).
    pub r_safety_m: f64,
    /// Range within which guidance repels from land \[m\] (`guidance.r_grounding_m`).
    pub r_grounding_m: f64,
    /// Fraction of the speed plan guidance asks for at a target (`guidance.u_safety_fraction`).
    pub u_safety_fraction: f64,
    /// Speed guidance asks for at land \[m/s\] (`guidance.u_grounding_mps`).
    pub u_grounding_mps: f64,
}

impl ScenarioFacts {
    /// The facts of a loaded scenario.
    pub fn of(s: &fairway_scenario::Scenario) -> Self {
        let o = &s.own_ship;
        let mut path = vec![[o.start.north_m, o.start.east_m]];
        path.extend(o.waypoints.iter().map(|w| [w.north_m, w.east_m]));
        Self {
            path,
            speed_plan_mps: o.speed_mps,
            r_safety_m: s.guidance.r_safety_m,
            r_grounding_m: s.guidance.r_grounding_m,
            u_safety_fraction: s.guidance.u_safety_fraction,
            u_grounding_mps: s.guidance.u_grounding_mps,
        }
    }

    /// The surge guidance's fields ask for at distance `d_m` from the nearest target (`land`
    /// false) or hazard (`land` true) \[m/s\]: the speed plan blended towards the slow speed with
    /// weight w = 1 - d / r (guidance crate docs); the plan beyond the range.
    pub fn field_speed_mps(&self, d_m: f64, land: bool) -> f64 {
        let (r, slow) = if land {
            (
                self.r_grounding_m,
                self.u_grounding_mps.min(self.speed_plan_mps),
            )
        } else {
            (
                self.r_safety_m,
                self.u_safety_fraction * self.speed_plan_mps,
            )
        };
        let w = (1.0 - d_m / r).clamp(0.0, 1.0);
        (1.0 - w) * self.speed_plan_mps + w * slow
    }
}

/// Signed distance of `p` to the polyline `path` \[m\]: to its nearest segment, positive on the
/// starboard (right) side of the direction of travel. `None` for a path of fewer than 2 points.
pub fn cross_track_m(path: &[[f64; 2]], p: [f64; 2]) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        if len2 <= 0.0 {
            continue;
        }
        let ap = [p[0] - a[0], p[1] - a[1]];
        let s = ((ap[0] * d[0] + ap[1] * d[1]) / len2).clamp(0.0, 1.0);
        let q = [a[0] + s * d[0], a[1] + s * d[1]];
        let dist = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        // North-East is a left-handed frame seen from above: d x ap > 0 means p is to starboard.
        let side = d[0] * ap[1] - d[1] * ap[0];
        let signed = if side >= 0.0 { dist } else { -dist };
        if best.is_none_or(|(bd, _)| dist < bd) {
            best = Some((dist, signed));
        }
    }
    best.map(|(_, s)| s)
}

/// A run's derived series and numbers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Derived {
    /// Signed cross-track error `(t_s, m)` until the goal (or the end).
    pub cross_track: Vec<(f64, f64)>,
    /// Mean |cross-track error| over the last third of the time to the goal (or of the run) \[m\].
    pub cross_track_steady_m: Option<f64>,
    /// Distance to the nearest target `(t_s, m)`.
    pub target_distance: Vec<(f64, f64)>,
    /// Distance to the nearest grounding hazard `(t_s, m)` (0 inside one), every
    /// [`LAND_INTERVAL_S`]; empty without a chart.
    pub land_distance: Vec<(f64, f64)>,
    /// Smallest surge while a target was within `r_safety_m`, before the goal \[m/s\]; `None` when no
    /// target came that close.
    pub min_surge_near_target_mps: Option<f64>,
    /// Smallest surge while land was within `r_grounding_m`, before the goal \[m/s\]; `None` when
    /// land never came that close (or there is no chart).
    pub min_surge_near_land_mps: Option<f64>,
    /// Time spans with a target within `r_safety_m` `(from_s, to_s)`.
    pub near_target_spans: Vec<(f64, f64)>,
    /// Time spans with land within `r_grounding_m`.
    pub near_land_spans: Vec<(f64, f64)>,
}

fn nearest_in_time(samples: &[TargetSample], t_s: f64) -> Option<&TargetSample> {
    let i = samples.partition_point(|s| s.t_s < t_s);
    [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|j| samples.get(j))
        .min_by(|a, b| (a.t_s - t_s).abs().total_cmp(&(b.t_s - t_s).abs()))
        .filter(|s| (s.t_s - t_s).abs() <= 1.0)
}

fn spans(flags: impl Iterator<Item = (f64, bool)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<(f64, f64)> = None;
    for (t, on) in flags {
        match (on, open.as_mut()) {
            (true, Some(span)) => span.1 = t,
            (true, None) => open = Some((t, t)),
            (false, Some(_)) => out.extend(open.take()),
            (false, None) => {}
        }
    }
    out.extend(open);
    out
}

fn min_of(v: impl Iterator<Item = f64>) -> Option<f64> {
    v.fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x))))
}

/// Derives the report's series and numbers from a run. `goal_s` ends the path-following part
/// (the summary's `time_to_goal_s`); `hazards` is the scenario's chart, if any.
pub fn derive(
    series: &RunSeries,
    facts: &ScenarioFacts,
    goal_s: Option<f64>,
    hazards: Option<&fairway_charts::Hazards>,
) -> Derived {
    let before_goal = |t: f64| goal_s.is_none_or(|g| t <= g);
    let mut d = Derived {
        cross_track: series
            .own
            .iter()
            .filter(|s| before_goal(s.t_s))
            .filter_map(|s| cross_track_m(&facts.path, [s.north_m, s.east_m]).map(|x| (s.t_s, x)))
            .collect(),
        ..Default::default()
    };
    if let Some(&(t_end, _)) = d.cross_track.last() {
        let from = t_end * 2.0 / 3.0;
        let tail: Vec<f64> = d
            .cross_track
            .iter()
            .filter(|(t, _)| *t >= from)
            .map(|(_, x)| x.abs())
            .collect();
        if !tail.is_empty() {
            d.cross_track_steady_m = Some(tail.iter().sum::<f64>() / tail.len() as f64);
        }
    }
    if !series.targets.is_empty() {
        d.target_distance = series
            .own
            .iter()
            .filter_map(|o| {
                let nearest = min_of(series.targets.values().filter_map(|ts| {
                    nearest_in_time(ts, o.t_s)
                        .map(|t| (t.north_m - o.north_m).hypot(t.east_m - o.east_m))
                }))?;
                Some((o.t_s, nearest))
            })
            .collect();
    }
    if let Some(h) = hazards {
        let mut next = f64::NEG_INFINITY;
        for o in &series.own {
            if o.t_s + 1e-6 < next {
                continue;
            }
            next = o.t_s + LAND_INTERVAL_S;
            let p = [o.north_m, o.east_m];
            let dist = if h.contains(p) {
                Some(0.0)
            } else {
                h.closest(p).map(|(x, _)| x)
            };
            if let Some(x) = dist {
                d.land_distance.push((o.t_s, x));
            }
        }
    }
    let surge_at = |t: f64| {
        let i = series.own.partition_point(|s| s.t_s < t);
        series.own.get(i).map(|s| s.surge_mps)
    };
    let near_target = |&(t, x): &(f64, f64)| before_goal(t) && x <= facts.r_safety_m;
    d.min_surge_near_target_mps = min_of(
        d.target_distance
            .iter()
            .filter(|p| near_target(p))
            .filter_map(|&(t, _)| surge_at(t)),
    );
    d.near_target_spans = spans(d.target_distance.iter().map(|p| (p.0, near_target(p))));
    // Land is sampled every [`LAND_INTERVAL_S`]; each own-ship sample takes the latest one.
    let near_land = |t: f64| {
        let i = d.land_distance.partition_point(|&(tl, _)| tl <= t);
        i.checked_sub(1)
            .and_then(|j| d.land_distance.get(j))
            .is_some_and(|&(_, x)| before_goal(t) && x <= facts.r_grounding_m)
    };
    d.near_land_spans = spans(series.own.iter().map(|s| (s.t_s, near_land(s.t_s))));
    d.min_surge_near_land_mps = min_of(
        series
            .own
            .iter()
            .filter(|s| near_land(s.t_s))
            .map(|s| s.surge_mps),
    );
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_track_is_signed_starboard_positive() {
        let path = [[0.0, 0.0], [100.0, 0.0]];
        assert_eq!(cross_track_m(&path, [50.0, 3.0]), Some(3.0));
        assert_eq!(cross_track_m(&path, [50.0, -4.0]), Some(-4.0));
        // Beyond the end: distance to the end point.
        assert!((cross_track_m(&path, [103.0, 4.0]).unwrap() - 5.0).abs() < 1e-12);
        assert_eq!(cross_track_m(&path[..1], [0.0, 1.0]), None);
        let dogleg = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]];
        // Heading East on the second leg, starboard is South.
        assert_eq!(cross_track_m(&dogleg, [98.0, 50.0]), Some(2.0));
    }

    fn own(t_s: f64, north_m: f64, east_m: f64, surge_mps: f64) -> OwnSample {
        OwnSample {
            t_s,
            north_m,
            east_m,
            surge_mps,
            ..Default::default()
        }
    }

    #[test]
    fn speed_near_a_target_is_the_minimum_inside_the_safety_range() {
        // Own ship sails North at 7 m/s, slowing to 3 m/s at t = 50..60 while a stationary
        // target at N 700 is within 400 m (t >= 43 s).
        let mut series = RunSeries::default();
        for i in 0..=1000 {
            let t = i as f64 * 0.1;
            let u = if (50.0..=60.0).contains(&t) { 3.0 } else { 7.0 };
            series.own.push(own(t, 7.0 * t, 0.0, u));
            series.targets.entry(1).or_default().push(TargetSample {
                t_s: t,
                north_m: 700.0,
                east_m: 0.0,
                ..Default::default()
            });
        }
        let facts = ScenarioFacts {
            path: vec![[0.0, 0.0], [2000.0, 0.0]],
            speed_plan_mps: 7.0,
            r_safety_m: 400.0,
            r_grounding_m: 300.0,
            u_safety_fraction: 0.5,
            u_grounding_mps: 3.0,
        };
        let d = derive(&series, &facts, None, None);
        assert_eq!(d.min_surge_near_target_mps, Some(3.0));
        assert_eq!(d.min_surge_near_land_mps, None);
        assert_eq!(d.near_target_spans.len(), 1);
        assert!((d.near_target_spans[0].0 - 300.0 / 7.0).abs() < 0.11);
        assert!(d.cross_track_steady_m.unwrap().abs() < 1e-9);
        // After the goal nothing counts: a goal at 40 s is before the target came close.
        let d = derive(&series, &facts, Some(40.0), None);
        assert_eq!(d.min_surge_near_target_mps, None);
    }

    #[test]
    fn field_speed_blends_from_the_plan_to_the_slow_speed() {
        let f = ScenarioFacts {
            path: vec![],
            speed_plan_mps: 7.0,
            r_safety_m: 400.0,
            r_grounding_m: 300.0,
            u_safety_fraction: 0.5,
            u_grounding_mps: 3.0,
        };
        assert_eq!(f.field_speed_mps(500.0, false), 7.0);
        assert_eq!(f.field_speed_mps(0.0, false), 3.5);
        assert_eq!(f.field_speed_mps(150.0, true), 5.0);
        assert_eq!(f.field_speed_mps(0.0, true), 3.0);
    }

    #[test]
    fn steady_state_is_the_last_third() {
        let mut series = RunSeries::default();
        for i in 0..=90 {
            let t = i as f64;
            let east = if t < 60.0 { 10.0 } else { -2.0 };
            series.own.push(own(t, t, east, 7.0));
        }
        let facts = ScenarioFacts {
            path: vec![[0.0, 0.0], [1000.0, 0.0]],
            speed_plan_mps: 7.0,
            r_safety_m: 400.0,
            r_grounding_m: 300.0,
            u_safety_fraction: 0.5,
            u_grounding_mps: 3.0,
        };
        let d = derive(&series, &facts, None, None);
        assert_eq!(d.cross_track_steady_m, Some(2.0));
        assert_eq!(d.cross_track[0].1, 10.0);
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let log = RunLog::from_bytes(b"not an mcap file".to_vec(), Path::new("x.mcap"));
        assert!(RunSeries::from_log(&log).is_err());
        let e = RunSeries::read(Path::new("/nonexistent/run.mcap")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/run.mcap"));
    }
}
