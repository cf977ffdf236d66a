//! Fairway's wire types: the fixed-size samples every process exchanges over iceoryx2.
//!
//! Every payload is `#\[repr(C)\]` plain data (`Copy`, no pointers, no heap), derives
//! [`ZeroCopySend`] and carries a versioned type name (`fairway::Name/vN`). The version is bumped
//! on every layout change, so an old binary fails when it opens a service instead of silently
//! misreading it; the compile-time size asserts at the bottom of this file catch accidental
//! layout changes.
//!
//! The samples serialise to JSON with serde, field by field, as the run log holds them, and
//! deserialise back from it (`fairway-runfiles` reads the log into these types).
//!
//! Every sample travels with a [`SampleHeader`] (the iceoryx2 user header): sequence number,
//! publisher epoch, CLOCK_MONOTONIC origin and publish timestamps, simulated time and tick.
//!
//! Frames: positions and courses are NED (x = North, y = East, angles clockwise from North);
//! velocities and forces marked "body" are in the body frame (surge forward, sway starboard,
//! yaw clockwise). Units are in every field name.

use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};

pub mod services;
pub mod validate;

/// Maximum number of target ships a [`TargetShips`] sample holds (and a scenario may define).
pub const MAX_TARGETS: usize = 16;

/// Header of every sample (the iceoryx2 user header).
///
/// `seq` restarts at 0 when a publisher restarts, and `epoch` then changes: a consumer that keys
/// on `(epoch, seq)` detects restarts, gaps and reordering.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::SampleHeader/v1")]
pub struct SampleHeader {
    /// Per-publisher sequence number, starting at 0.
    pub seq: u64,
    /// Identifies one start of a publisher (CLOCK_MONOTONIC ns at its creation, made unique).
    pub epoch: u64,
    /// CLOCK_MONOTONIC ns when the data this sample derives from was taken (end-to-end latency).
    pub origin_mono_ns: u64,
    /// CLOCK_MONOTONIC ns just before the sample was sent.
    pub publish_mono_ns: u64,
    /// Simulated (or, on hardware, mission) time the sample refers to.
    pub sim_time_ns: u64,
    /// The clock tick the sample belongs to (lockstep ordering; plant tick in realtime).
    pub tick: u64,
    /// Correlates samples along one processing chain (the plant tick that started it).
    pub trace_id: u64,
    /// [`ProcessRole`] of the publisher, as `u32`.
    pub publisher_role: u32,
    /// Reserved, zero.
    pub reserved: u32,
}

/// The processes of a run. Used in headers, lockstep acknowledgements and heartbeats.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ProcessRole {
    /// Starts, watches and stops the others.
    Supervisor = 0,
    /// Simulated vessel, environment and targets.
    Plant = 1,
    /// Hardware bridge standing in for the plant.
    Bridge = 2,
    /// Target tracking and chart lookup.
    Tracking = 3,
    /// Disturbance observer.
    Observer = 4,
    /// Guidance (LOS, potential fields).
    Guidance = 5,
    /// Nonlinear MPC.
    Nmpc = 6,
    /// LOS + PID baseline controller.
    Baseline = 7,
    /// Log, summary and plots.
    Recorder = 8,
    /// The only publisher of the actuator command: picks a proposal or the minimum-risk one.
    Helm = 9,
}

impl ProcessRole {
    /// All roles, in numeric order.
    pub const ALL: [ProcessRole; 10] = [
        Self::Supervisor,
        Self::Plant,
        Self::Bridge,
        Self::Tracking,
        Self::Observer,
        Self::Guidance,
        Self::Nmpc,
        Self::Baseline,
        Self::Recorder,
        Self::Helm,
    ];

    /// Decodes a role sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        Self::ALL.get(v as usize).copied()
    }

    /// Process (and binary suffix) name: `plant`, `baseline`, ...
    pub fn name(self) -> &'static str {
        match self {
            Self::Supervisor => "supervisor",
            Self::Plant => "plant",
            Self::Bridge => "bridge",
            Self::Tracking => "tracking",
            Self::Observer => "observer",
            Self::Guidance => "guidance",
            Self::Nmpc => "nmpc",
            Self::Baseline => "baseline",
            Self::Recorder => "recorder",
            Self::Helm => "helm",
        }
    }
}

/// Own-ship state: truth (`fairway/truth/ownship`) or measured (`fairway/ownship/state`).
/// Position NED, velocities body frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::VesselStateSample/v1")]
pub struct VesselStateSample {
    /// North position \[m\] (UTM northing in the shipped scenarios).
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// Heading, clockwise from North, in [-pi, pi) \[rad\].
    pub heading_rad: f64,
    /// Surge speed, body \[m/s\].
    pub surge_mps: f64,
    /// Sway speed, body \[m/s\].
    pub sway_mps: f64,
    /// Yaw rate, body \[rad/s\].
    pub yaw_rate_radps: f64,
    /// Course over ground, NED \[rad\].
    pub course_rad: f64,
    /// Speed over ground \[m/s\].
    pub speed_over_ground_mps: f64,
}

impl VesselStateSample {
    /// Whether every field is a finite number (a sample that is not is malformed: consumers
    /// count and skip it).
    pub fn is_finite(&self) -> bool {
        [
            self.north_m,
            self.east_m,
            self.heading_rad,
            self.surge_mps,
            self.sway_mps,
            self.yaw_rate_radps,
            self.course_rad,
            self.speed_over_ground_mps,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// A force/moment triple in the body frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::BodyForce/v1")]
pub struct BodyForce {
    /// Surge force \[N\].
    pub surge_n: f64,
    /// Sway force \[N\].
    pub sway_n: f64,
    /// Yaw moment \[N m\].
    pub yaw_nm: f64,
}

impl BodyForce {
    /// From `[surge, sway, yaw]`.
    pub fn from_array(a: [f64; 3]) -> Self {
        Self {
            surge_n: a[0],
            sway_n: a[1],
            yaw_nm: a[2],
        }
    }

    /// As `[surge, sway, yaw]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.surge_n, self.sway_n, self.yaw_nm]
    }
}

/// Actuator forces the plant (or bridge) actually applied in the last step, after saturation
/// (`fairway/ownship/applied`). The observer needs exactly these.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::AppliedForces/v1")]
pub struct AppliedForces {
    /// Applied forces, body frame (sway is always 0: the boat is under-actuated).
    pub applied: BodyForce,
    /// The command as received, before saturation.
    pub commanded: BodyForce,
    /// Bit 0: surge saturated, bit 1: yaw saturated.
    pub saturated_mask: u32,
    /// [`ControllerKind`] of the command source, as `u32`.
    pub command_source: u32,
    /// Simulated age of the command when applied \[ns\] (0 = fresh this step).
    pub command_age_ns: u64,
}

/// True environmental disturbance acting on the own ship (`fairway/truth/disturbance`);
/// for evaluation only, never for a controller.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::TrueDisturbance/v1")]
pub struct TrueDisturbance {
    /// Wind force, body.
    pub wind: BodyForce,
    /// Wave force (first order plus mean drift), body.
    pub waves: BodyForce,
    /// Force-equivalent of the current (what the current-free model misses), body.
    pub current_equivalent: BodyForce,
    /// Sum of the three: the generalised disturbance tau_d the observer estimates.
    pub total_equivalent: BodyForce,
    /// Wind speed \[m/s\].
    pub wind_speed_mps: f64,
    /// Direction the wind blows towards, NED \[rad\].
    pub wind_direction_rad: f64,
    /// Current speed \[m/s\].
    pub current_speed_mps: f64,
    /// Direction the current flows towards, NED \[rad\].
    pub current_direction_rad: f64,
}

/// One target ship's state, NED.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::TargetShip/v1")]
pub struct TargetShip {
    /// Identifier (scenario id, or MMSI for AIS).
    pub id: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// Heading \[rad\].
    pub heading_rad: f64,
    /// Course over ground \[rad\].
    pub course_rad: f64,
    /// Speed over ground \[m/s\].
    pub speed_mps: f64,
    /// Length overall \[m\].
    pub length_m: f64,
}

/// Target ships (`fairway/truth/targets`): a fixed-capacity list, the first `count` valid.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::TargetShips/v1")]
pub struct TargetShips {
    /// Number of valid entries in `ships`.
    pub count: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// The ships; entries at `count..` are zero.
    pub ships: [TargetShip; MAX_TARGETS],
}

impl TargetShips {
    /// The valid entries.
    pub fn valid(&self) -> &[TargetShip] {
        &self.ships[..(self.count as usize).min(MAX_TARGETS)]
    }
}

/// Which part of guidance is in charge of the reference. Zero is `None`, so a zeroed reference
/// does not read as path following.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuidanceMode {
    /// No mode: not a reference guidance or the baseline produced.
    None = 0,
    /// Plain path following (LOS).
    PathFollowing = 1,
    /// Collision avoidance field in charge.
    CollisionAvoidance = 2,
    /// Anti-grounding field in charge.
    AntiGrounding = 3,
    /// Path finished: hold position / stop.
    Finished = 4,
}

impl GuidanceMode {
    /// Every mode, in numeric order.
    pub const ALL: [GuidanceMode; 5] = [
        Self::None,
        Self::PathFollowing,
        Self::CollisionAvoidance,
        Self::AntiGrounding,
        Self::Finished,
    ];

    /// Decodes a mode sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        Self::ALL.get(v as usize).copied()
    }
}

/// Guidance reference for the controllers (`fairway/guidance`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::GuidanceReference/v2")]
pub struct GuidanceReference {
    /// Desired heading \[rad\].
    pub heading_des_rad: f64,
    /// Desired surge speed \[m/s\].
    pub surge_des_mps: f64,
    /// Desired yaw rate \[rad/s\] (feed-forward, often 0).
    pub yaw_rate_des_radps: f64,
    /// Potential-field weight mu (dimensionless, normalised).
    pub weight_mu: f64,
    /// Distance to the closest obstacle or hazard \[m\] (infinity encoded as f64::MAX).
    pub d_min_m: f64,
    /// Signed cross-track error of the active leg \[m\] (positive: starboard of the path).
    pub cross_track_m: f64,
    /// LOS course \[rad\].
    pub course_los_rad: f64,
    /// Index of the active path leg.
    pub active_leg: u32,
    /// [`GuidanceMode`] as `u32`.
    pub mode: u32,
}

/// Which controller produced a command.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// No command received yet: the plant applies zero force.
    None = 0,
    /// LOS + feedback-linearising PID baseline.
    Pid = 1,
    /// NMPC with the disturbance estimate.
    Nmpc = 2,
    /// NMPC with d = 0.
    NmpcNoObserver = 3,
    /// The minimum-risk command (helm or plant): hold the last good heading, slow, stop.
    Mrc = 4,
}

impl ControllerKind {
    /// Decodes a kind sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::None),
            1 => Some(Self::Pid),
            2 => Some(Self::Nmpc),
            3 => Some(Self::NmpcNoObserver),
            4 => Some(Self::Mrc),
            _ => None,
        }
    }
}

/// Actuator command (`fairway/control/command`, or a controller's own service).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::ControlCommand/v1")]
pub struct ControlCommand {
    /// Surge force \[N\].
    pub tau_surge_n: f64,
    /// Yaw moment \[N m\].
    pub tau_yaw_nm: f64,
    /// The heading reference the command tracks \[rad\] (for logs and plots).
    pub heading_ref_rad: f64,
    /// The surge reference the command tracks \[m/s\].
    pub surge_ref_mps: f64,
    /// The yaw-rate reference \[rad/s\].
    pub yaw_rate_ref_radps: f64,
    /// [`ControllerKind`] as `u32`.
    pub source: u32,
    /// Controller-specific status code (0 = nominal).
    pub status: u32,
}

/// Who the helm put in charge of the actuator command. Zero is `Mrc`, the safe value: a zeroed
/// decision never reads as a controller in charge.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum HelmSource {
    /// The minimum-risk command (no valid proposal).
    Mrc = 0,
    /// The NMPC's proposal.
    Nmpc = 1,
    /// The baseline's proposal.
    Baseline = 2,
}

impl HelmSource {
    /// Every source, in numeric order.
    pub const ALL: [HelmSource; 3] = [Self::Mrc, Self::Nmpc, Self::Baseline];

    /// Decodes a source sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        Self::ALL.get(v as usize).copied()
    }

    /// Name in logs and the summary: `mrc`, `nmpc`, `baseline`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mrc => "mrc",
            Self::Nmpc => "nmpc",
            Self::Baseline => "baseline",
        }
    }
}

/// Why the helm chose its source. Zero is `NoValidCommand`.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HelmReason {
    /// No fresh, valid proposal: minimum-risk condition (or waiting for the first proposal).
    NoValidCommand = 0,
    /// The NMPC is fresh and its solves succeed.
    NmpcHealthy = 1,
    /// The NMPC's last proposal is older than its deadline (killed, hung, or not started).
    NmpcStale = 2,
    /// The NMPC failed `failures_to_fallback` solves in a row.
    NmpcFailing = 3,
    /// The NMPC runs again but has not yet made `successes_to_recover` valid solves in a row.
    NmpcRecovering = 4,
    /// The run has no NMPC: the baseline is the controller.
    BaselineConfigured = 5,
}

impl HelmReason {
    /// Every reason, in numeric order.
    pub const ALL: [HelmReason; 6] = [
        Self::NoValidCommand,
        Self::NmpcHealthy,
        Self::NmpcStale,
        Self::NmpcFailing,
        Self::NmpcRecovering,
        Self::BaselineConfigured,
    ];

    /// Decodes a reason sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        Self::ALL.get(v as usize).copied()
    }
}

/// Age written for a proposal never received \[ns\].
pub const AGE_NEVER_NS: u64 = u64::MAX;

/// The helm's decision (`fairway/helm/decision`), published every helm cycle.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::HelmDecision/v1")]
pub struct HelmDecision {
    /// [`HelmSource`] in charge, as `u32`.
    pub source: u32,
    /// [`HelmReason`], as `u32`.
    pub reason: u32,
    /// Simulated age of the newest NMPC proposal \[ns\] ([`AGE_NEVER_NS`]: none yet).
    pub nmpc_age_ns: u64,
    /// Simulated age of the newest baseline proposal \[ns\] ([`AGE_NEVER_NS`]: none yet).
    pub baseline_age_ns: u64,
    /// Simulated time since the last valid command the helm forwarded \[ns\].
    pub since_valid_ns: u64,
    /// NMPC failed solves in a row, as the helm counts them from the proposals.
    pub nmpc_failures: u32,
    /// NMPC valid solves in a row.
    pub nmpc_successes: u32,
    /// Proposals rejected so far (non-finite or out-of-range fields).
    pub rejected_total: u32,
    /// Times so far a source in charge went stale.
    pub stale_total: u32,
}

/// Flag of [`ClockTick::flags`]: the last tick of the run; participants acknowledge it without
/// publishing anything (the recorder closes the log on it) and stop.
pub const TICK_FLAG_FINAL: u32 = 1;

/// Clock mode of [`ClockTick::mode`].
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockMode {
    /// The plant waits for every participant after each tick.
    Lockstep = 0,
    /// Everybody runs on their own period against the wall clock (scaled).
    Realtime = 1,
}

/// Simulation clock tick (`fairway/clock`), published by the plant after the samples of the tick.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::ClockTick/v1")]
pub struct ClockTick {
    /// Tick number, from 0.
    pub tick: u64,
    /// Simulated time of the tick \[ns\].
    pub sim_time_ns: u64,
    /// Plant step \[ns\].
    pub dt_ns: u64,
    /// Scenario duration \[ns\] (for progress displays).
    pub duration_ns: u64,
    /// [`ClockMode`] as `u32`.
    pub mode: u32,
    /// Bit set of `TICK_FLAG_*`.
    pub flags: u32,
}

/// Flag of [`TickDone::flags`]: "my subscriptions exist, start when you like" (sent before tick 0,
/// and again by a participant that (re)joins a running barrier).
pub const DONE_FLAG_READY: u32 = 1;
/// Flag of [`TickDone::flags`], sent by the supervisor: `role` has left the barrier (killed or
/// stopped); the plant no longer waits for it.
pub const DONE_FLAG_LEAVE: u32 = 2;
/// Flag of [`TickDone::flags`], sent by the supervisor during a hold: `role` is (re)joining; the
/// plant ends the hold only once `role` has announced itself ready or acknowledged the held tick.
pub const DONE_FLAG_JOIN: u32 = 4;
/// Flag of [`TickDone::flags`], sent by the supervisor at any time: hold at `hold_tick` (or at the
/// end of the current tick if that has passed), unless an earlier hold is already due.
pub const DONE_FLAG_HOLD: u32 = 8;

/// Lockstep acknowledgement (`fairway/clock/done`): a participant has finished with `tick`.
///
/// The supervisor also sends these: its own acknowledgement of a held tick (see
/// `fairway/clock/hold`) with the next tick to hold at, and LEAVE / JOIN notices about others.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::TickDone/v2")]
pub struct TickDone {
    /// The acknowledged tick.
    pub tick: u64,
    /// [`ProcessRole`] of the participant (the one a LEAVE / JOIN notice is about), as `u32`.
    pub role: u32,
    /// Bit set of `DONE_FLAG_*`.
    pub flags: u32,
    /// Supervisor only: the next tick the plant holds at for it (0 = no further hold).
    pub hold_tick: u64,
}

/// Process state reported in a [`Heartbeat`].
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HealthState {
    /// Setting up ports.
    Starting = 0,
    /// Nominal.
    Running = 1,
    /// Running with a fallback in force.
    Degraded = 2,
    /// Shutting down.
    Stopping = 3,
}

/// Liveness and counters of one process (`fairway/health`), about 10 Hz of wall time.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::Heartbeat/v2")]
pub struct Heartbeat {
    /// [`ProcessRole`] as `u32`.
    pub role: u32,
    /// [`HealthState`] as `u32`.
    pub state: u32,
    /// OS process id.
    pub pid: u32,
    /// Input samples found stale (older than their deadline) and not used, so far.
    pub stale_samples: u32,
    /// Main-loop cycles so far.
    pub cycles: u64,
    /// Malformed or out-of-range samples counted and skipped.
    pub samples_skipped: u64,
    /// Errors survived (send failures, solver failures, ...).
    pub errors: u64,
    /// Duration of the last cycle's work \[ns\] (wall).
    pub last_cycle_ns: u64,
    /// Simulated time the process has reached \[ns\].
    pub sim_time_ns: u64,
}

/// Disturbance estimate of the observer (`fairway/disturbance`), body frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::DisturbanceEstimate/v1")]
pub struct DisturbanceEstimate {
    /// Estimated generalised disturbance tau_hat.
    pub tau_hat: BodyForce,
    /// 1 while the estimate is trustworthy; 0 after a reset until it has settled again.
    pub healthy: u32,
    /// Resets so far (NaN or exploding estimates).
    pub resets: u32,
}

/// Longest NMPC horizon a [`NmpcPlan`] can carry.
pub const MAX_HORIZON: usize = 128;

/// One point of a predicted trajectory: state at step k and the input applied from k to k+1
/// (the input of the last point is zero).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::PlanPoint/v1")]
pub struct PlanPoint {
    /// North \[m\].
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Heading \[rad\] (continuous along the plan, not wrapped).
    pub heading_rad: f64,
    /// Surge \[m/s\].
    pub surge_mps: f64,
    /// Sway \[m/s\].
    pub sway_mps: f64,
    /// Yaw rate \[rad/s\].
    pub yaw_rate_radps: f64,
    /// Surge force \[N\].
    pub tau_surge_n: f64,
    /// Yaw moment \[N m\].
    pub tau_yaw_nm: f64,
}

/// The NMPC's predicted trajectory (`fairway/nmpc/plan`), for logs and plots.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Serialize)]
#[type_name("fairway::NmpcPlan/v1")]
pub struct NmpcPlan {
    /// Valid points (N + 1).
    pub count: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// Step of the plan \[s\].
    pub dt_s: f64,
    /// The points; `count..` are zero.
    #[serde(serialize_with = "serialize_plan_points")]
    pub points: [PlanPoint; MAX_HORIZON + 1],
}

impl Default for NmpcPlan {
    fn default() -> Self {
        Self {
            count: 0,
            reserved: 0,
            dt_s: 0.0,
            points: [PlanPoint::default(); MAX_HORIZON + 1],
        }
    }
}

fn serialize_plan_points<S: serde::Serializer>(
    points: &[PlanPoint; MAX_HORIZON + 1],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    // serde derives arrays only up to 32 elements; a slice serialises as a sequence.
    serializer.collect_seq(points.iter())
}

/// NMPC solver outcome of [`NmpcStatus::solver_status`]. Zero is `NotRun`, so a zeroed status
/// never reads as a solution.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverOutcome {
    /// No solve this step (fallback active or no data yet).
    NotRun = 0,
    /// Solved to tolerance.
    Solved = 1,
    /// Solved to reduced tolerance (applied).
    AlmostSolved = 2,
    /// Primal or dual infeasible (not applied).
    Infeasible = 3,
    /// Iteration or time limit (not applied).
    Limit = 4,
    /// Numerical error or anything else (not applied).
    Failed = 5,
}

impl SolverOutcome {
    /// Every outcome, in numeric order.
    pub const ALL: [SolverOutcome; 6] = [
        Self::NotRun,
        Self::Solved,
        Self::AlmostSolved,
        Self::Infeasible,
        Self::Limit,
        Self::Failed,
    ];

    /// Decodes an outcome sent as `u32`.
    pub fn from_u32(v: u32) -> Option<Self> {
        Self::ALL.get(v as usize).copied()
    }

    /// Whether the solution is applied: solved, to full or to reduced tolerance.
    pub fn is_solution(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }
}

/// NMPC status (`fairway/nmpc/status`), one per solve.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize)]
#[type_name("fairway::NmpcStatus/v2")]
pub struct NmpcStatus {
    /// Wall time of the solve \[ns\].
    pub solve_time_ns: u64,
    /// Optimal cost of the last QP / NLP.
    pub cost: f64,
    /// KKT residual of the NLP at the solution (SQP), or of the QP (RTI).
    pub kkt_residual: f64,
    /// [`SolverOutcome`] as `u32`.
    pub solver_status: u32,
    /// Interior-point iterations (summed over SQP iterations).
    pub iterations: u32,
    /// SQP iterations (1 for RTI).
    pub sqp_iterations: u32,
    /// Failed solves in a row.
    pub consecutive_failures: u32,
    /// [`ControllerKind`] in charge of the published command, as `u32`.
    pub in_charge: u32,
    /// 1 when the disturbance estimate was used (d = tau_hat), 0 for d = 0.
    pub disturbance_used: u32,
    /// Horizon N.
    pub horizon: u32,
    /// Reserved, zero.
    pub reserved: u32,
}

/// Maximum detections in one [`RadarScan`].
pub const MAX_RADAR_DETECTIONS: usize = 32;
/// Maximum reports in one [`AisReports`] sample.
pub const MAX_AIS_REPORTS: usize = 16;
/// Maximum tracks in a [`TrackList`] (and encounters in a [`ColregStatus`]).
pub const MAX_TRACKS: usize = 32;
/// Maximum points in a [`GroundingPoints`] sample.
pub const MAX_GROUNDING_POINTS: usize = 8;

/// One radar plot, already in the NED frame (position noise included, identity unknown).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::RadarDetection/v1")]
pub struct RadarDetection {
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
}

/// One radar scan (`fairway/sensors/radar`): every plot of one antenna revolution.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::RadarScan/v1")]
pub struct RadarScan {
    /// Own-ship North position when the scan was taken \[m\].
    pub own_north_m: f64,
    /// Own-ship East position when the scan was taken \[m\].
    pub own_east_m: f64,
    /// Instrumented range \[m\].
    pub range_max_m: f64,
    /// Nominal position variance per axis \[m^2\].
    pub position_var_m2: f64,
    /// Number of valid entries in `detections`.
    pub count: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// The plots; entries at `count..` are zero.
    pub detections: [RadarDetection; MAX_RADAR_DETECTIONS],
}

impl RadarScan {
    /// The valid entries.
    pub fn valid(&self) -> &[RadarDetection] {
        &self.detections[..(self.count as usize).min(MAX_RADAR_DETECTIONS)]
    }
}

/// AIS equipment class.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AisClass {
    /// Class A (SOLAS ships; messages 1, 2, 3).
    A = 1,
    /// Class B (messages 18, 19).
    B = 2,
}

/// One decoded AIS position report, projected to the scenario's NED frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::AisReport/v1")]
pub struct AisReport {
    /// MMSI (the scenario id for simulated targets).
    pub mmsi: u32,
    /// [`AisClass`] as `u32`.
    pub class: u32,
    /// Simulated (mission) time the position refers to \[ns\].
    pub position_time_ns: u64,
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// Speed over ground \[m/s\].
    pub sog_mps: f64,
    /// Course over ground, clockwise from North \[rad\].
    pub cog_rad: f64,
    /// True heading \[rad\]; NaN when not available.
    pub heading_rad: f64,
    /// Length overall \[m\]; 0 when unknown.
    pub length_m: f64,
}

/// AIS reports received since the previous sample (`fairway/sensors/ais`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::AisReports/v1")]
pub struct AisReports {
    /// Number of valid entries in `reports`.
    pub count: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// The reports; entries at `count..` are zero.
    pub reports: [AisReport; MAX_AIS_REPORTS],
}

impl AisReports {
    /// The valid entries.
    pub fn valid(&self) -> &[AisReport] {
        &self.reports[..(self.count as usize).min(MAX_AIS_REPORTS)]
    }
}

/// Bit flags of [`Track::sources`].
pub const TRACK_SOURCE_RADAR: u32 = 1;
/// See [`TRACK_SOURCE_RADAR`].
pub const TRACK_SOURCE_AIS: u32 = 2;

/// Track status.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackStatus {
    /// Not yet confirmed by enough updates; consumers should not act on it.
    Tentative = 0,
    /// Confirmed.
    Confirmed = 1,
    /// Not updated for a while: predicted only, about to be dropped.
    Coasting = 2,
}

/// One target track: constant-velocity Kalman filter state on (N, E, V_N, V_E).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::Track/v1")]
pub struct Track {
    /// Track id, unique within a tracker start.
    pub id: u32,
    /// MMSI once AIS has identified the track, else 0.
    pub mmsi: u32,
    /// [`TRACK_SOURCE_RADAR`] | [`TRACK_SOURCE_AIS`]: sources that have updated it.
    pub sources: u32,
    /// [`TrackStatus`] as `u32`.
    pub status: u32,
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// North velocity \[m/s\].
    pub vel_north_mps: f64,
    /// East velocity \[m/s\].
    pub vel_east_mps: f64,
    /// Position covariance (NN, NE, EE) \[m^2\].
    pub cov_position_m2: [f64; 3],
    /// Velocity covariance (NN, NE, EE) \[m^2/s^2\].
    pub cov_velocity_m2ps2: [f64; 3],
    /// Position-velocity cross covariance (N-VN, N-VE, E-VN, E-VE) \[m^2/s\].
    pub cov_cross_m2ps: [f64; 4],
    /// Time since the track was created \[s\].
    pub age_s: f64,
    /// Time since the last measurement update \[s\].
    pub since_update_s: f64,
    /// Length overall from AIS \[m\]; 0 when unknown.
    pub length_m: f64,
}

/// The tracker's output (`fairway/tracks`): a fixed-capacity list, the first `count` valid.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::TrackList/v1")]
pub struct TrackList {
    /// Number of valid entries in `tracks`.
    pub count: u32,
    /// Tracks dropped since start because the list was full.
    pub overflow_total: u32,
    /// The tracks; entries at `count..` are zero.
    pub tracks: [Track; MAX_TRACKS],
}

impl TrackList {
    /// The valid entries.
    pub fn valid(&self) -> &[Track] {
        &self.tracks[..(self.count as usize).min(MAX_TRACKS)]
    }
}

/// A point on a hazard boundary.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::GroundingPoint/v1")]
pub struct GroundingPoint {
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
    /// Distance from the queried position \[m\].
    pub distance_m: f64,
}

/// The closest grounding points to the own ship (`fairway/hazards`), nearest first, from
/// distinct hazards, within the configured radius.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::GroundingPoints/v1")]
pub struct GroundingPoints {
    /// Own-ship North position the query was made from \[m\].
    pub own_north_m: f64,
    /// Own-ship East position the query was made from \[m\].
    pub own_east_m: f64,
    /// Safety depth the hazards were built for \[m\].
    pub safety_depth_m: f64,
    /// Search radius \[m\].
    pub radius_m: f64,
    /// Number of valid entries in `points`.
    pub count: u32,
    /// 1 when the queried position is inside a hazard (aground).
    pub inside_hazard: u32,
    /// The points; entries at `count..` are zero.
    pub points: [GroundingPoint; MAX_GROUNDING_POINTS],
}

impl GroundingPoints {
    /// The valid entries.
    pub fn valid(&self) -> &[GroundingPoint] {
        &self.points[..(self.count as usize).min(MAX_GROUNDING_POINTS)]
    }
}

/// COLREG situation of an encounter, from the own ship's point of view (method.md section 9).
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColregSituation {
    /// Not classified (out of range, or the pair has passed).
    None = 0,
    /// Rule 14.
    HeadOn = 1,
    /// Rule 13, the own ship overtakes.
    Overtaking = 2,
    /// Rule 13, the own ship is overtaken.
    BeingOvertaken = 3,
    /// Rule 15, target on the starboard side: give way.
    CrossingGiveWay = 4,
    /// Rule 15/17, target on the port side: stand on.
    CrossingStandOn = 5,
}

/// The own ship's role in an encounter.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColregRole {
    /// No role (no situation).
    None = 0,
    /// Keep out of the way.
    GiveWay = 1,
    /// Keep course and speed until the other ship is not acting.
    StandOn = 2,
}

/// One encounter as guidance sees it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::ColregEncounter/v1")]
pub struct ColregEncounter {
    /// Track id.
    pub track_id: u32,
    /// MMSI of the track, 0 when unknown.
    pub mmsi: u32,
    /// [`ColregSituation`] as `u32`.
    pub situation: u32,
    /// [`ColregRole`] as `u32`.
    pub role: u32,
    /// 1 when this target's field acts on the reference now.
    pub acting: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// Present range \[m\].
    pub range_m: f64,
    /// Predicted closest approach under constant velocities \[m\].
    pub dcpa_m: f64,
    /// Time to that closest approach (negative once past) \[s\].
    pub tcpa_s: f64,
}

/// COLREG classification of every track (`fairway/guidance/colregs`), published with each
/// guidance reference.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[type_name("fairway::ColregStatus/v1")]
pub struct ColregStatus {
    /// Number of valid entries in `encounters`.
    pub count: u32,
    /// Reserved, zero.
    pub reserved: u32,
    /// The encounters; entries at `count..` are zero.
    pub encounters: [ColregEncounter; MAX_TRACKS],
}

impl ColregStatus {
    /// The valid entries.
    pub fn valid(&self) -> &[ColregEncounter] {
        &self.encounters[..(self.count as usize).min(MAX_TRACKS)]
    }
}

// Layout guards: a change here must come with a bump of the type's `/vN`.
const _: () = assert!(core::mem::size_of::<SampleHeader>() == 64);
const _: () = assert!(core::mem::size_of::<VesselStateSample>() == 64);
const _: () = assert!(core::mem::size_of::<BodyForce>() == 24);
const _: () = assert!(core::mem::size_of::<AppliedForces>() == 64);
const _: () = assert!(core::mem::size_of::<TrueDisturbance>() == 128);
const _: () = assert!(core::mem::size_of::<TargetShip>() == 56);
const _: () = assert!(core::mem::size_of::<TargetShips>() == 8 + 56 * MAX_TARGETS);
const _: () = assert!(core::mem::size_of::<GuidanceReference>() == 64);
const _: () = assert!(core::mem::size_of::<ControlCommand>() == 48);
const _: () = assert!(core::mem::size_of::<HelmDecision>() == 48);
const _: () = assert!(core::mem::size_of::<ClockTick>() == 40);
const _: () = assert!(core::mem::size_of::<TickDone>() == 24);
const _: () = assert!(core::mem::size_of::<Heartbeat>() == 56);
const _: () = assert!(core::mem::size_of::<DisturbanceEstimate>() == 32);
const _: () = assert!(core::mem::size_of::<PlanPoint>() == 64);
const _: () = assert!(core::mem::size_of::<NmpcPlan>() == 16 + 64 * (MAX_HORIZON + 1));
const _: () = assert!(core::mem::size_of::<NmpcStatus>() == 56);
const _: () = assert!(core::mem::size_of::<RadarScan>() == 40 + 16 * MAX_RADAR_DETECTIONS);
const _: () = assert!(core::mem::size_of::<AisReport>() == 64);
const _: () = assert!(core::mem::size_of::<AisReports>() == 8 + 64 * MAX_AIS_REPORTS);
const _: () = assert!(core::mem::size_of::<Track>() == 152);
const _: () = assert!(core::mem::size_of::<TrackList>() == 8 + 152 * MAX_TRACKS);
const _: () = assert!(core::mem::size_of::<GroundingPoints>() == 40 + 24 * MAX_GROUNDING_POINTS);
const _: () = assert!(core::mem::size_of::<ColregEncounter>() == 48);
const _: () = assert!(core::mem::size_of::<ColregStatus>() == 8 + 48 * MAX_TRACKS);
const _: () = assert!(core::mem::align_of::<SampleHeader>() == 8);
const _: () = assert!(core::mem::align_of::<TargetShips>() == 8);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_round_trip_through_u32() {
        for role in ProcessRole::ALL {
            assert_eq!(ProcessRole::from_u32(role as u32), Some(role));
        }
        assert_eq!(ProcessRole::from_u32(99), None);
    }

    #[test]
    fn zeroed_samples_read_as_nothing_happened() {
        assert_eq!(
            SolverOutcome::from_u32(NmpcStatus::default().solver_status),
            Some(SolverOutcome::NotRun)
        );
        assert!(!SolverOutcome::NotRun.is_solution());
        assert_eq!(
            GuidanceMode::from_u32(GuidanceReference::default().mode),
            Some(GuidanceMode::None)
        );
        assert_eq!(
            ControllerKind::from_u32(ControlCommand::default().source),
            Some(ControllerKind::None)
        );
        for o in SolverOutcome::ALL {
            assert_eq!(SolverOutcome::from_u32(o as u32), Some(o));
        }
        for m in GuidanceMode::ALL {
            assert_eq!(GuidanceMode::from_u32(m as u32), Some(m));
        }
        assert_eq!(SolverOutcome::from_u32(6), None);
        assert_eq!(GuidanceMode::from_u32(5), None);
    }

    #[test]
    fn valid_targets_never_exceed_capacity() {
        let mut t = TargetShips {
            count: 3,
            ..Default::default()
        };
        assert_eq!(t.valid().len(), 3);
        t.count = 1000;
        assert_eq!(t.valid().len(), MAX_TARGETS);
    }

    #[test]
    fn type_names_are_versioned() {
        use iceoryx2::prelude::ZeroCopySend;
        // SAFETY: type_name only reads the derive-generated constant.
        let names = unsafe {
            [
                SampleHeader::type_name(),
                VesselStateSample::type_name(),
                TargetShips::type_name(),
                ClockTick::type_name(),
            ]
        };
        for n in names {
            assert!(n.starts_with("fairway::") && n.contains("/v"), "{n}");
        }
    }
}
