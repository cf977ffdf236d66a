//! `summary.json`: the metrics of one run, written by the recorder, read by the offline tools
//! and the tests through these types.
//!
//! The contract: keys are only ever added, never renamed or given a new meaning. A reader
//! ignores keys it does not know (so an older reader reads a newer file), and every key these
//! types name must be present, except the optional blocks, which are `Option`s and absent from
//! the file when the run had nothing to put in them (`nmpc` and `observer` without the NMPC,
//! `tracking` without a tracker). A quantity that can be undefined in a run that has its block
//! (no chart, no target, never reached) is `null`. No NaN or infinity is ever written.
//! Percentiles are nearest rank ([`crate::stats`]).
//!
//! A key added later (`timing_log`, and the faults, latency, ... blocks to come) goes in as an
//! `Option` field with `#[serde(default, skip_serializing_if = "Option::is_none")]`, so that
//! files written before it still read.

use crate::stats::{CountStats, Percentiles};
use crate::RunFileError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The content of `summary.json`, in the order the file lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller of the run (`nmpc`, `nmpc-no-observer`, `pid`).
    pub controller: String,
    /// Clock mode (`lockstep`, `realtime`).
    pub clock: String,
    /// Time of the last own-ship sample \[s\]; 0 for a run without one.
    pub sim_time_s: f64,
    /// Wall-clock time from the first to the last tick \[s\]; 0 if not measured.
    pub wall_time_s: f64,
    /// The run reached its planned end (false after an interrupt or a failure).
    pub completed: bool,
    /// A target centre came within `thresholds.collision_m` at some own-ship sample.
    pub collision: bool,
    /// The hull came within half a boat length of a grounding hazard; `null` without a chart.
    pub grounded: Option<bool>,
    /// Smallest distance of the own ship's centre to a hazard, 0 inside one \[m\]; `null`
    /// without a chart.
    pub min_grounding_distance_m: Option<f64>,
    /// The own ship came within `thresholds.goal_radius_m` of the last waypoint.
    pub goal_reached: bool,
    /// First time inside the goal radius \[s\]; `null` if never.
    pub time_to_goal_s: Option<f64>,
    /// Smallest of the targets' `cpa_m` \[m\]; `null` without targets.
    pub min_target_distance_m: Option<f64>,
    /// Distance to the planned path until the goal is reached.
    pub cross_track_error_m: CrossTrackError,
    /// Realised closest approach per target, in scenario order.
    pub targets: Vec<TargetSummary>,
    /// The lines the flags were judged against.
    pub thresholds: Thresholds,
    /// The deterministic log, `run.mcap`.
    pub log: LogFile,
    /// The wall-clock measurements kept out of the log, `timing.mcap` (always written since it
    /// was added; `None` only in files from before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing_log: Option<LogFile>,
    /// Heartbeat statistics per process role name.
    pub processes: BTreeMap<String, ProcessHealth>,
    /// NMPC solve statistics; absent when the NMPC did not run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nmpc: Option<NmpcSummary>,
    /// Observer estimate against the true disturbance; absent without estimates paired with
    /// the truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSummary>,
    /// One entry per COLREG encounter guidance classified, in order of detection.
    pub colregs: Vec<ColregSummary>,
    /// The tracker's tracks against the true targets; absent without track lists.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingSummary>,
    /// Who commanded the boat: time in charge per helm source; absent without helm decisions
    /// (files from before the helm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub helm: Option<HelmSummary>,
    /// Faults (injected or not) and what the supervisor did about them, in order; absent from a
    /// run without any. Written by the supervisor after the recorder has finished.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faults: Option<Vec<FaultRecord>>,
    /// The run spent time degraded: the configured controller was not in charge (the baseline
    /// stood in for the NMPC, or a minimum-risk condition, in the helm or the plant), the helm
    /// refused or found stale proposals, or the supervisor gave up on a process and the run went
    /// on without it. Stale inputs that changed no one in charge are counted per process
    /// (`stale_samples`), not here. `None` in files from before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degraded: Option<bool>,
    /// How the manoeuvres looked: the reference's continuity, the yaw, the turns in COLREG
    /// encounters and per target when and how it was passed; absent without guidance
    /// references in the run (files from before it was added, runs without guidance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seamanship: Option<SeamanshipSummary>,
}

/// One fault of `summary.json`'s `faults`. Times are simulated milliseconds after `t_s`;
/// `null` when the step did not happen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    /// Simulated time of the fault \[s\].
    pub t_s: f64,
    /// Process name.
    pub process: String,
    /// `kill`, `stop`, `crash_loop`, `stall_solve`, or `crash` / `exit` for one not injected.
    pub kind: String,
    /// The supervisor saw the process dead or hung.
    pub detected_after_ms: Option<f64>,
    /// Another source took over the command (from the helm's decisions; `null` without them).
    pub fallback_after_ms: Option<f64>,
    /// The (last) new instance was started.
    pub restarted_after_ms: Option<f64>,
    /// The process was back at work: its first tick after rejoining (lockstep), its first
    /// heartbeat with a cycle (realtime), or the end of a stop.
    pub recovered_after_ms: Option<f64>,
    /// Restarts this fault caused.
    pub restarts: u32,
    /// The supervisor gave up on the process (3 crashes within the window, or no restart
    /// policy): the run went on without it.
    pub gave_up: bool,
}

impl Summary {
    /// Reads and parses `path`.
    ///
    /// # Errors
    /// [`RunFileError::Read`] or [`RunFileError::Format`] naming the file (and the missing or
    /// mistyped key).
    pub fn read(path: &Path) -> Result<Self, RunFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| RunFileError::read(path, &e))?;
        Self::parse(&text, path)
    }

    /// Parses the text of `file`.
    ///
    /// # Errors
    /// [`RunFileError::Format`] naming `file`, with line and column.
    pub fn parse(text: &str, file: &Path) -> Result<Self, RunFileError> {
        serde_json::from_str(text).map_err(|e| RunFileError::format(file, &e))
    }

    /// Pretty-printed JSON with a final newline, as `summary.json` holds it.
    ///
    /// # Errors
    /// Only if serde_json fails on this plain data, which it does not.
    pub fn to_json_pretty(&self) -> Result<String, serde_json::Error> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }

    /// Writes `path`.
    ///
    /// # Errors
    /// [`RunFileError::Write`] naming the file.
    pub fn write(&self, path: &Path) -> Result<(), RunFileError> {
        let text = self
            .to_json_pretty()
            .map_err(|e| RunFileError::write(path, &e))?;
        std::fs::write(path, text).map_err(|e| RunFileError::write(path, &e))
    }

    /// A complete summary of a made-up NMPC run (one target, no chart, no tracker), for
    /// documentation and for the tests of readers.
    pub fn example() -> Self {
        Self {
            scenario: "head-on".into(),
            controller: "nmpc".into(),
            clock: "lockstep".into(),
            sim_time_s: 100.0,
            wall_time_s: 1.5,
            completed: true,
            collision: false,
            grounded: None,
            min_grounding_distance_m: None,
            goal_reached: true,
            time_to_goal_s: Some(90.5),
            min_target_distance_m: Some(120.0),
            cross_track_error_m: CrossTrackError {
                mean_abs: 3.0,
                max_abs: 9.0,
                rms: 4.0,
                samples: 10,
            },
            targets: vec![TargetSummary {
                id: 1,
                cpa_m: Some(120.0),
                t_cpa_s: Some(50.0),
                near_miss: false,
                cpa_below_min: false,
                collision: false,
            }],
            thresholds: Thresholds {
                collision_m: 30.0,
                near_miss_m: 50.0,
                min_cpa_m: 100.0,
                goal_radius_m: 59.15,
            },
            log: LogFile::mcap("run.mcap", 1000),
            timing_log: Some(LogFile::mcap("timing.mcap", 200)),
            processes: BTreeMap::from([("plant".to_string(), ProcessHealth::default())]),
            nmpc: Some(NmpcSummary {
                solve_ms: Percentiles::of(&[0.7, 1.3]),
                iterations: CountStats::of(&[6, 7]),
                solves: 200,
                failures: 1,
                fallback_steps: 0,
            }),
            observer: None,
            colregs: Vec::new(),
            tracking: None,
            helm: Some(HelmSummary {
                nmpc_s: 39.5,
                mrc_s: 0.5,
                decisions: 401,
                switches: 1,
                ..Default::default()
            }),
            faults: None,
            degraded: Some(false),
            seamanship: None,
        }
    }

    /// The smallest realised CPA over the targets \[m\]; `None` without targets with one.
    pub fn min_cpa_m(&self) -> Option<f64> {
        self.targets.iter().filter_map(|t| t.cpa_m).reduce(f64::min)
    }
}

/// Unsigned cross-track error \[m\]: per own sample the distance to the planned path (nearest
/// segment), from the first sample up to the first one inside the goal radius. All 0 without
/// a usable sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CrossTrackError {
    /// Mean of |e| \[m\].
    pub mean_abs: f64,
    /// Maximum of |e| \[m\].
    pub max_abs: f64,
    /// Root mean square of e \[m\].
    pub rms: f64,
    /// Own samples that entered the statistics.
    pub samples: usize,
}

/// Realised closest approach to one target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetSummary {
    /// Scenario target id.
    pub id: u32,
    /// Smallest centre distance over the run \[m\]; `null` without samples overlapping the own
    /// ship's.
    pub cpa_m: Option<f64>,
    /// Own-sample time of that minimum (the first, on ties) \[s\]; `null` with `cpa_m`.
    pub t_cpa_s: Option<f64>,
    /// `cpa_m <= near_miss_m` (a collision is a near miss too).
    pub near_miss: bool,
    /// `cpa_m < min_cpa_m`.
    pub cpa_below_min: bool,
    /// `cpa_m <= collision_m`.
    pub collision: bool,
}

/// Pass/fail distances of a run, centre to centre \[m\] (the scenario's `[evaluation]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// A target centre within this distance is a collision \[m\].
    pub collision_m: f64,
    /// A CPA at or below this distance is a near miss \[m\].
    pub near_miss_m: f64,
    /// A CPA below this distance fails the minimum-CPA line \[m\].
    pub min_cpa_m: f64,
    /// Within this distance of the last waypoint the goal is reached \[m\].
    pub goal_radius_m: f64,
}

/// One log file of the run folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogFile {
    /// File name inside the run folder.
    pub file: String,
    /// `mcap`.
    pub format: String,
    /// Messages written.
    pub messages: u64,
}

impl LogFile {
    /// An MCAP file `file` of the run folder with `messages` messages.
    pub fn mcap(file: &str, messages: u64) -> Self {
        Self {
            file: file.to_string(),
            format: "mcap".into(),
            messages,
        }
    }
}

/// Heartbeat statistics of one process.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProcessHealth {
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Samples the process counted as malformed and skipped (last report).
    pub samples_skipped: u64,
    /// Errors the process survived (last report).
    pub errors: u64,
    /// Main-loop cycles (last report).
    pub cycles: u64,
    /// Input samples found older than their deadline and not used (last report); `None` in
    /// files from before deadlines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stale_samples: Option<u64>,
}

/// The `nmpc` block: statistics of the NMPC's statuses.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct NmpcSummary {
    /// Wall time per solve \[ms\] over the solves that ran, measured by the NMPC (the values
    /// `timing.mcap` holds).
    pub solve_ms: Percentiles,
    /// Interior-point iterations per solve (summed over SQP iterations).
    pub iterations: CountStats,
    /// Solves that ran.
    pub solves: u32,
    /// Solves whose outcome was not applied (infeasible, limit, failed).
    pub failures: u32,
    /// Statuses with the baseline in charge.
    pub fallback_steps: u32,
}

/// The `helm` block: who commanded the boat, from the helm's decisions (`fairway/helm/decision`)
/// and the plant's applied forces.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HelmSummary {
    /// Simulated time the NMPC's proposals were forwarded \[s\].
    pub nmpc_s: f64,
    /// Simulated time the baseline's proposals were forwarded \[s\].
    pub baseline_s: f64,
    /// Simulated time the helm was in its minimum-risk condition (or had nothing valid yet) \[s\].
    pub mrc_s: f64,
    /// Simulated time the plant applied the minimum-risk condition itself (the helm silent) \[s\].
    pub plant_mrc_s: f64,
    /// Changes of the source in charge.
    pub switches: u32,
    /// Proposals the helm rejected (non-finite or out-of-range fields).
    pub rejected_proposals: u32,
    /// Times a source in charge went stale.
    pub stale_events: u32,
    /// Decisions received.
    pub decisions: u64,
}

/// The `observer` block, axes `[surge N, sway N, yaw N m]`, over the healthy, finite
/// estimates paired by tick with the true equivalent disturbance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObserverSummary {
    /// Root mean square of `estimate - truth` per axis.
    pub rmse_n: [f64; 3],
    /// Largest `|estimate - truth|` per axis.
    pub max_abs_n: [f64; 3],
    /// Samples that entered the statistics.
    pub samples: usize,
    /// Samples left out because the estimate was unhealthy (settling after the start or a
    /// reset, when the NMPC does not use it either).
    pub unhealthy_skipped: usize,
    /// Samples left out because a value was not finite.
    pub non_finite_skipped: usize,
}

/// What the own ship did in one COLREG encounter (the recorder's `metrics::colregs` documents
/// how each field is measured).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColregSummary {
    /// Scenario target id; `null` when no target could be associated.
    pub id: Option<u32>,
    /// The tracker's track id.
    pub track_id: u32,
    /// `head-on`, `overtaking`, `being-overtaken`, `crossing-give-way` or `crossing-stand-on`.
    pub situation: String,
    /// `give-way` or `stand-on`.
    pub role: String,
    /// When guidance first classified the encounter \[s\].
    pub detected_s: f64,
    /// First time the encounter's field acted on the reference \[s\]; `null` if never.
    pub first_action_s: Option<f64>,
    /// Largest deviation of the course over ground from the course held at the first action
    /// \[deg\].
    pub max_course_change_deg: f64,
    /// Side of the first deviation of at least 5 deg: `starboard`, `port` or `none`.
    pub turn: String,
    /// Realised closest approach to the target \[m\].
    pub cpa_m: Option<f64>,
}

/// The `seamanship` block (the recorder's `seamanship` module documents how each figure is
/// measured).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeamanshipSummary {
    /// Guidance references logged (one per guidance cycle).
    pub guidance_cycles: usize,
    /// Steps of the desired heading over 10 deg between two guidance cycles.
    pub heading_ref_jumps: usize,
    /// Largest rate of the desired heading between two guidance cycles \[deg/s\].
    pub max_heading_ref_rate_dps: f64,
    /// Root mean square of the own ship's true yaw rate up to the goal \[deg/s\].
    pub yaw_rate_rms_dps: f64,
    /// Give-way encounters (head-on, overtaking, crossing from starboard) whose first turn
    /// was to port.
    pub port_turns_in_give_way: usize,
    /// Stand-on encounters (crossing from port, being overtaken) whose first turn was to
    /// port.
    pub port_turns_in_stand_on: usize,
    /// Per scenario target, in scenario order.
    pub targets: Vec<TargetSeamanship>,
}

/// How one target was met and passed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetSeamanship {
    /// Scenario target id.
    pub id: u32,
    /// COLREG encounters guidance logged for it (a new one after the pair passed and opened
    /// counts again).
    pub encounters: usize,
    /// Encounters beyond the first that began before the realised closest approach: the role
    /// changed while the pair had not yet passed.
    pub reclassifications: usize,
    /// True range when the boat first acted for it \[m\]; `null` if it never acted.
    pub action_range_m: Option<f64>,
    /// True time to the closest approach under constant velocities at that moment \[s\];
    /// `null` with `action_range_m` (or when the pair was at relative rest).
    pub action_tcpa_s: Option<f64>,
    /// How the pair passed at the realised closest approach: `ahead` or `astern` (the own
    /// ship crossed ahead of or astern of the target's bow), else `<own side>-to-<target
    /// side>` (`port-to-port`, `starboard-to-starboard`, `port-to-starboard`,
    /// `starboard-to-port`); `null` without a closest approach.
    pub passing_side: Option<String>,
}

/// The `tracking` block: the tracker's confirmed and coasting tracks against the true targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingSummary {
    /// Track lists received.
    pub lists: usize,
    /// Most confirmed or coasting tracks in one list.
    pub max_tracks: usize,
    /// Position error RMS over every paired track sample \[m\].
    pub position_rmse_m: Option<f64>,
    /// 95th percentile (nearest rank) of the position error \[m\].
    pub position_p95_m: Option<f64>,
    /// Velocity error RMS \[m/s\].
    pub velocity_rmse_mps: Option<f64>,
    /// Track samples farther than 100 m from every true target.
    pub false_track_samples: usize,
    /// Tracks refused because the list was full (the tracker's count in its last list).
    pub overflow_total: u32,
    /// Per true target, in scenario order.
    pub targets: Vec<TargetTracking>,
}

/// Tracking quality of one true target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetTracking {
    /// Scenario target id.
    pub id: u32,
    /// First time a track of this target was confirmed \[s\]; `null` if never.
    pub first_confirmed_s: Option<f64>,
    /// Position error RMS over its paired track samples \[m\]; `null` without one.
    pub position_rmse_m: Option<f64>,
    /// Paired track samples.
    pub samples: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_leaves_absent_blocks_out() {
        let s = Summary::example();
        let text = s.to_json_pretty().unwrap();
        assert!(!text.contains("\"observer\"") && !text.contains("\"tracking\""));
        assert!(text.contains("\"grounded\": null"));
        assert_eq!(Summary::parse(&text, Path::new("s.json")).unwrap(), s);
        // The file lists the keys in the documented order.
        let v: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("  \"")?.split('"').next())
            .collect();
        assert_eq!(&v[..4], ["scenario", "controller", "clock", "sim_time_s"]);
    }

    #[test]
    fn unknown_keys_are_ignored_and_missing_ones_named() {
        let mut v = serde_json::to_value(Summary::example()).unwrap();
        v["a_key_from_the_future"] = serde_json::json!([1, 2, 3]);
        let s = Summary::parse(&v.to_string(), Path::new("s.json")).unwrap();
        assert_eq!(s, Summary::example());
        v.as_object_mut().unwrap().remove("collision");
        let e = Summary::parse(&v.to_string(), Path::new("runs/x/summary.json")).unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("runs/x/summary.json: ") && text.contains("`collision`"),
            "{text}"
        );
        assert!(Summary::read(Path::new("/nonexistent/summary.json"))
            .unwrap_err()
            .to_string()
            .starts_with("/nonexistent/summary.json: cannot read"));
    }

    #[test]
    fn min_cpa_skips_targets_without_one() {
        let mut s = Summary::example();
        s.targets.push(TargetSummary {
            id: 2,
            cpa_m: None,
            t_cpa_s: None,
            ..s.targets[0]
        });
        s.targets.push(TargetSummary {
            id: 3,
            cpa_m: Some(80.0),
            ..s.targets[0]
        });
        assert_eq!(s.min_cpa_m(), Some(80.0));
        s.targets.clear();
        assert_eq!(s.min_cpa_m(), None);
    }
}
