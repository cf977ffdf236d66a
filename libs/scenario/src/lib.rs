//! Scenario files: typed, validated TOML that every process of a run reads.
//!
//! The format is documented for users in `config/scenarios/README.md`. Unknown keys and bad
//! values are errors that name the file, the key and what was expected:
//!
//! ```text
//! config/scenarios/x.toml: key `own_ship.start.surge_mps`: invalid type: string "fast", expected f64 (line 9, column 45)
//! ```
//!
//! Angles are degrees in files (clockwise from North; disturbance directions are where the wind
//! blows / the water flows / the waves travel **towards**), radians in code.

pub mod check;
pub mod convert;
pub mod deadlines;
pub mod faults;
pub mod helm;
pub mod nmpc;
pub mod observer;
pub mod sensors;

pub use check::InvalidValue;

use check::{first_error, Range};
use fairway_types::MAX_TARGETS;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

/// A scenario failed to load.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML or does not match the schema.
    #[error("{file}: {}{message}{}", key_part(key), location.as_deref().map(|l| format!(" ({l})")).unwrap_or_default())]
    Parse {
        /// The file.
        file: PathBuf,
        /// Dotted key path where it failed (may be empty for syntax errors).
        key: String,
        /// What went wrong and what was expected.
        message: String,
        /// "line L, column C" when known.
        location: Option<String>,
    },
    /// A value is out of range or inconsistent.
    #[error("{file}: key `{key}`: expected {expected}, found {found}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted key path.
        key: String,
        /// What a valid value looks like.
        expected: String,
        /// What the file holds.
        found: String,
    },
}

fn key_part(key: &str) -> String {
    if key.is_empty() || key == "." {
        String::new()
    } else {
        format!("key `{key}`: ")
    }
}

/// Positions are within this distance of the origin on each axis \[m\] (UTM northings reach
/// 1e7 m). `is_finite` lets 1e300 through, whose squares in every distance and CPA are infinite.
pub const POSITION_LIMIT_M: f64 = 2e7;

/// The slowest rate any process may be given \[Hz\] (one step per 100 s of simulated time): a
/// realtime process sleeps `1 / (rate * time_scale)` wall seconds, which must stay a duration.
pub const MIN_RATE_HZ: f64 = 0.01;

/// Fastest speed of a ship in a scenario \[m/s\] (the Telemetron's top speed is about 10).
pub const MAX_SPEED_MPS: f64 = 15.0;

/// Slowest and fastest realtime clock, simulated seconds per wall second.
pub const TIME_SCALE_RANGE: Range<f64> = Range::at_least(1e-3).at_most(1e4);

fn position() -> Range<f64> {
    Range::at_least(-POSITION_LIMIT_M).at_most(POSITION_LIMIT_M)
}

/// Headings and directions \[deg\]: one turn either way.
fn angle_deg() -> Range<f64> {
    Range::at_least(-360.0).at_most(360.0)
}

fn speed() -> Range<f64> {
    Range::at_least(0.0).at_most(MAX_SPEED_MPS)
}

/// The rate of a process that runs on plant ticks: at least [`MIN_RATE_HZ`], at most the plant's.
pub(crate) fn process_rate(
    key: &str,
    rate_hz: f64,
    plant_rate_hz: f64,
) -> Result<(), InvalidValue> {
    Range::at_least(MIN_RATE_HZ)
        .at_most(plant_rate_hz)
        .check(key, rate_hz)
        .map_err(|e| e.because("at most clock.plant_rate_hz"))
}

/// The whole scenario.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name; also the default output folder `out/<name>/`. Letters, digits, `-`, `_`, `.`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Simulated duration \[s\].
    pub duration_s: f64,
    /// Clock mode and rates.
    #[serde(default)]
    pub clock: ClockConfig,
    /// Which controller drives the own ship.
    #[serde(default)]
    pub controller: ControllerConfig,
    /// LOS guidance of the own ship.
    #[serde(default)]
    pub los: LosConfig,
    /// The own ship.
    pub own_ship: OwnShipConfig,
    /// Target ships (at most [`MAX_TARGETS`]).
    #[serde(default)]
    pub targets: Vec<TargetConfig>,
    /// Wind, current, waves.
    #[serde(default)]
    pub disturbances: DisturbanceConfig,
    /// Own-ship sensor noise.
    #[serde(default)]
    pub sensors: SensorConfig,
    /// Optional electronic chart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chart: Option<ChartConfig>,
    /// Pass/fail lines for the summary.
    #[serde(default)]
    pub evaluation: EvaluationConfig,
    /// Potential-field guidance (`[guidance]`).
    #[serde(default)]
    pub guidance: GuidanceConfig,
    /// NMPC settings (`[nmpc]`).
    #[serde(default)]
    pub nmpc: nmpc::NmpcConfig,
    /// The helm's deadlines and the minimum-risk condition (`[helm]`).
    #[serde(default)]
    pub helm: helm::HelmConfig,
    /// How old each consumer's inputs may be (`[deadlines]`).
    #[serde(default)]
    pub deadlines: deadlines::DeadlinesConfig,
    /// Disturbance observer settings (`[observer]`).
    #[serde(default)]
    pub observer: observer::ObserverConfig,
    /// Radar model of the plant (`[radar]`).
    #[serde(default)]
    pub radar: sensors::RadarConfig,
    /// AIS model of the plant (`[ais]`).
    #[serde(default)]
    pub ais: sensors::AisConfig,
    /// Tracking process (`[tracking]`).
    #[serde(default)]
    pub tracking: sensors::TrackingConfig,
    /// Faults the supervisor injects (`[[faults]]`), in any order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<faults::FaultConfig>,
    /// Restart policy (`[supervision]`).
    #[serde(default)]
    pub supervision: faults::SupervisionConfig,
}

/// Clock mode.
#[derive(
    Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq, Default,
)]
#[serde(rename_all = "lowercase")]
pub enum ClockMode {
    /// Deterministic: the plant waits for every participant each tick.
    #[default]
    Lockstep,
    /// Every process on its own period against the (scaled) wall clock.
    Realtime,
}

impl fmt::Display for ClockMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Lockstep => "lockstep",
            Self::Realtime => "realtime",
        })
    }
}

/// `[clock]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ClockConfig {
    /// `lockstep` (default) or `realtime`.
    pub mode: ClockMode,
    /// Realtime only: simulated seconds per wall second (1 = wall clock).
    pub time_scale: f64,
    /// Plant integration and publication rate \[Hz\] (default 50).
    pub plant_rate_hz: f64,
    /// Lockstep: wall seconds the plant waits for a silent participant before failing the run.
    pub stall_timeout_s: f64,
}

impl Default for ClockConfig {
    fn default() -> Self {
        Self {
            mode: ClockMode::Lockstep,
            time_scale: 1.0,
            plant_rate_hz: 50.0,
            stall_timeout_s: 30.0,
        }
    }
}

impl ClockConfig {
    /// Checks ranges; keys relative to `[clock]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: `time_scale` in [`TIME_SCALE_RANGE`], `plant_rate_hz` in \[1, 1000\],
    /// `stall_timeout_s` in \[1, 3600\] (below a second a process starting up counts as stalled).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        TIME_SCALE_RANGE.check("time_scale", self.time_scale)?;
        Range::at_least(1.0)
            .at_most(1000.0)
            .check("plant_rate_hz", self.plant_rate_hz)?;
        Range::at_least(1.0)
            .at_most(3600.0)
            .check("stall_timeout_s", self.stall_timeout_s)
    }
}

/// Controller names accepted by `[controller] kind` and `--controller`.
#[derive(
    Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq, Default,
)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerName {
    /// The paper's NMPC with the disturbance observer's estimate, on the potential-field
    /// guidance; the LOS + PID baseline stands by as its fallback.
    #[default]
    Nmpc,
    /// The same NMPC with d = 0 (the paper's comparison).
    NmpcNoObserver,
    /// LOS + feedback-linearising surge-heading PID (the paper's baseline: no collision
    /// avoidance).
    Pid,
}

impl ControllerName {
    /// The name as written in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Nmpc => "nmpc",
            Self::NmpcNoObserver => "nmpc-no-observer",
            Self::Pid => "pid",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::Nmpc, Self::NmpcNoObserver, Self::Pid]
            .into_iter()
            .find(|c| c.as_str() == s)
    }

    /// Every accepted name.
    pub const NAMES: [&'static str; 3] = ["nmpc", "nmpc-no-observer", "pid"];
}

/// `[controller]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Controller in charge.
    pub kind: ControllerName,
    /// Baseline controller rate \[Hz\] (default 10).
    pub rate_hz: f64,
    /// Gains of the feedback-linearising PID.
    pub pid: PidGains,
    /// Scale of the mass, inertia and damping in the controllers' and observer's model of the
    /// boat relative to the plant's (1 = exact; 1.05 = the paper's 5 % model error). The plant
    /// always simulates the true Telemetron.
    pub model_scale: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            kind: ControllerName::Nmpc,
            rate_hz: 10.0,
            pid: PidGains::default(),
            model_scale: 1.0,
        }
    }
}

impl ControllerConfig {
    /// Checks ranges; keys relative to `[controller]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: `rate_hz` in \[[`MIN_RATE_HZ`], `plant_rate_hz`\], gains in \[0, 1000\],
    /// `model_scale` in \[0.5, 2\].
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        first_error([
            ("", process_rate("rate_hz", self.rate_hz, plant_rate_hz)),
            ("pid", self.pid.validate()),
            (
                "",
                Range::at_least(0.5)
                    .at_most(2.0)
                    .check("model_scale", self.model_scale),
            ),
        ])
    }
}

/// `[controller.pid]`: colav-simulator's surge-heading gains (method.md section 5).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PidGains {
    /// Surge proportional gain \[1/s\].
    pub kp_surge: f64,
    /// Surge integral gain \[1/s^2\].
    pub ki_surge: f64,
    /// Heading proportional gain \[1/s^2\].
    pub kp_heading: f64,
    /// Heading derivative gain \[1/s\].
    pub kd_heading: f64,
    /// Heading integral gain \[1/s^3\].
    pub ki_heading: f64,
}

impl Default for PidGains {
    fn default() -> Self {
        Self {
            kp_surge: 3.0,
            ki_surge: 0.1,
            kp_heading: 3.0,
            kd_heading: 1.75,
            ki_heading: 0.003,
        }
    }
}

impl PidGains {
    /// Every gain in \[0, 1000\]; keys relative to `[controller.pid]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first gain out of range.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        let gain = Range::at_least(0.0).at_most(1e3);
        gain.check("kp_surge", self.kp_surge)?;
        gain.check("ki_surge", self.ki_surge)?;
        gain.check("kp_heading", self.kp_heading)?;
        gain.check("kd_heading", self.kd_heading)?;
        gain.check("ki_heading", self.ki_heading)
    }
}

/// `[los]`: line-of-sight path following (method.md section 2).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LosConfig {
    /// Lookahead distance Delta \[m\] (K_p = 1/Delta). Default 66.7; the head-on file uses 41.7.
    pub lookahead_m: f64,
    /// Integral gain K_i \[1/(m s)\] (default 0).
    pub integral_gain: f64,
    /// Waypoint acceptance radius R_a \[m\] (default 15).
    pub acceptance_radius_m: f64,
    /// Pass-angle test \[deg\] (default 80): a waypoint counts as passed beyond it.
    pub pass_angle_deg: f64,
}

impl Default for LosConfig {
    fn default() -> Self {
        Self {
            lookahead_m: 66.7,
            integral_gain: 0.0,
            acceptance_radius_m: 15.0,
            pass_angle_deg: 80.0,
        }
    }
}

impl LosConfig {
    /// Checks ranges; keys relative to `[los]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: `lookahead_m` in \[1, 1e4\] (K_p = 1 / Delta), `integral_gain` in
    /// \[0, 1\], `acceptance_radius_m` in \[0, 1e4\], `pass_angle_deg` in \[1, 180\] (a subnormal
    /// angle is 0 in radians, which LOS refuses).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(1.0)
            .at_most(1e4)
            .check("lookahead_m", self.lookahead_m)?;
        Range::at_least(0.0)
            .at_most(1.0)
            .check("integral_gain", self.integral_gain)?;
        Range::at_least(0.0)
            .at_most(1e4)
            .check("acceptance_radius_m", self.acceptance_radius_m)?;
        Range::at_least(1.0)
            .at_most(180.0)
            .check("pass_angle_deg", self.pass_angle_deg)
    }
}

/// `[guidance]`: the paper's potential fields and what Fairway adds (method.md section 3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GuidanceConfig {
    /// Guidance rate \[Hz\] (default 10).
    pub rate_hz: f64,
    /// Repulsive coefficient eta (paper: 1).
    pub eta: f64,
    /// Range of the fields d_safe \[m\] (paper: the radar range, 2000).
    pub d_safe_m: f64,
    /// Collision-avoidance radius r_safety \[m\] (not given by the paper; default 400).
    pub r_safety_m: f64,
    /// Starboard tilt gamma \[deg\] (paper: 45).
    pub gamma_deg: f64,
    /// Speed near a target as a fraction of the speed plan (paper: 0.5).
    pub u_safety_fraction: f64,
    /// Anti-grounding radius r_grounding \[m\] (not given by the paper; default 300).
    pub r_grounding_m: f64,
    /// Speed near hazards u_grounding \[m/s\] (not given by the paper; default 3).
    pub u_grounding_mps: f64,
    /// COLREG roles (beyond the paper; `false` = the paper's literal behaviour): stand-on
    /// targets act late, give-way turns go to starboard, no slowdown while overtaking.
    pub colregs: bool,
    /// Give-way targets act from this range \[m\] (default 600).
    pub give_way_range_m: f64,
    /// Stand-on targets act only within this range \[m\] (default 350) ...
    pub stand_on_act_range_m: f64,
    /// ... and on a predicted CPA below this \[m\] (default 100).
    pub min_cpa_m: f64,
    /// Targets are classified within this range \[m\] (default 2000, the radar's range: a
    /// head-on pair closing at 14 m/s is then 140 s from its closest approach).
    pub colreg_range_m: f64,
    /// An encounter's role stays latched until the pair has passed and opened beyond this
    /// \[m\] (default 600); a new encounter with the same ship is a new one.
    pub role_release_m: f64,
    /// COLREG manoeuvres (beyond the paper; `false` = a give-way target's field acts from
    /// `give_way_range_m` as before): the boat gives way with a planned, readily apparent
    /// starboard action early, from the predicted CPA and TCPA, and overtakes at a lateral
    /// offset; the fields stay in charge in close quarters and near hazards.
    pub colreg_manoeuvres: bool,
    /// A give-way action aims to pass at this CPA, and a ship whose predicted CPA on the path
    /// is this or more gets none \[m\] (default 200); also the overtaking offset.
    pub pass_cpa_m: f64,
    /// A give-way action begins once the predicted TCPA on the path is at most this \[s\]
    /// (default 150).
    pub give_way_tcpa_s: f64,
    /// Smallest course change of a give-way action, readily apparent (rule 8) \[deg\]
    /// (default 30).
    pub min_turn_deg: f64,
    /// Overtaking, the boat returns to its path once this far ahead of the target \[m\]
    /// (default 200).
    pub overtake_clear_ahead_m: f64,
    /// Largest rate of the heading reference \[deg/s\] (default 10, two thirds of the
    /// boat's 15 deg/s yaw-rate bound).
    pub heading_rate_max_dps: f64,
    /// Largest rate of the surge reference \[m/s^2\] (default 0.5, a third of what the
    /// thruster gives at 7 m/s).
    pub surge_rate_max_mps2: f64,
    /// At the goal the boat moves off from a target at up to this speed \[m/s\] (default 3).
    pub loiter_speed_mps: f64,
    /// Constant-velocity target prediction (beyond the paper; `false` = present positions).
    pub predict_targets: bool,
    /// Horizon of the predictions \[s\] (default 30, the NMPC's).
    pub prediction_horizon_s: f64,
    /// Near a hazard the path leads into, slide along it on one side, kept until the path
    /// leads away (beyond the paper; `false` = head straight away from it as the paper does).
    pub slide_along_hazards: bool,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            rate_hz: 10.0,
            eta: 1.0,
            d_safe_m: 2000.0,
            r_safety_m: 400.0,
            gamma_deg: 45.0,
            u_safety_fraction: 0.5,
            r_grounding_m: 300.0,
            u_grounding_mps: 3.0,
            colregs: true,
            give_way_range_m: 600.0,
            stand_on_act_range_m: 350.0,
            min_cpa_m: 100.0,
            colreg_range_m: 2000.0,
            role_release_m: 600.0,
            colreg_manoeuvres: true,
            pass_cpa_m: 200.0,
            give_way_tcpa_s: 150.0,
            min_turn_deg: 30.0,
            overtake_clear_ahead_m: 200.0,
            heading_rate_max_dps: 10.0,
            surge_rate_max_mps2: 0.5,
            loiter_speed_mps: 3.0,
            predict_targets: true,
            prediction_horizon_s: 30.0,
            slide_along_hazards: true,
        }
    }
}

impl GuidanceConfig {
    /// Checks ranges and the radii against each other; keys relative to `[guidance]`.
    ///
    /// # Errors
    /// [`InvalidValue`] for the first key out of range: `rate_hz` in \[[`MIN_RATE_HZ`],
    /// `plant_rate_hz`\]; `0 < r_safety_m < d_safe_m` and `0 < r_grounding_m < d_safe_m` (the
    /// blends divide by the radii, and a field is zero beyond `d_safe_m`); `give_way_range_m`
    /// from `r_safety_m` to `colreg_range_m` (a target acts only once classified); `eta` in
    /// \[0, 1000\], `gamma_deg` in \[0, 90\], `u_safety_fraction` in \[0, 1\], speeds in
    /// \[0, 15\], `min_cpa_m` in (0, 1e4\], `prediction_horizon_s` in \[0, 3600\].
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        let distance = Range::above(0.0).at_most(1e5);
        process_rate("rate_hz", self.rate_hz, plant_rate_hz)?;
        Range::at_least(0.0).at_most(1e3).check("eta", self.eta)?;
        distance.check("d_safe_m", self.d_safe_m)?;
        Range::above(0.0)
            .below(self.d_safe_m)
            .check("r_safety_m", self.r_safety_m)
            .map_err(|e| e.because("below d_safe_m"))?;
        Range::at_least(0.0)
            .at_most(90.0)
            .check("gamma_deg", self.gamma_deg)?;
        Range::at_least(0.0)
            .at_most(1.0)
            .check("u_safety_fraction", self.u_safety_fraction)?;
        Range::above(0.0)
            .below(self.d_safe_m)
            .check("r_grounding_m", self.r_grounding_m)
            .map_err(|e| e.because("below d_safe_m"))?;
        speed().check("u_grounding_mps", self.u_grounding_mps)?;
        distance.check("colreg_range_m", self.colreg_range_m)?;
        Range::at_least(self.r_safety_m)
            .at_most(self.colreg_range_m)
            .check("give_way_range_m", self.give_way_range_m)
            .map_err(|e| e.because("from r_safety_m to colreg_range_m"))?;
        Range::at_least(0.0)
            .at_most(self.colreg_range_m)
            .check("stand_on_act_range_m", self.stand_on_act_range_m)
            .map_err(|e| e.because("at most colreg_range_m"))?;
        Range::above(0.0)
            .at_most(1e4)
            .check("min_cpa_m", self.min_cpa_m)?;
        Range::at_least(0.0)
            .at_most(3600.0)
            .check("prediction_horizon_s", self.prediction_horizon_s)?;
        Range::at_least(self.min_cpa_m)
            .at_most(1e4)
            .check("pass_cpa_m", self.pass_cpa_m)
            .map_err(|e| e.because("at least min_cpa_m"))?;
        Range::at_least(0.0)
            .at_most(3600.0)
            .check("give_way_tcpa_s", self.give_way_tcpa_s)?;
        Range::at_least(0.0)
            .at_most(90.0)
            .check("min_turn_deg", self.min_turn_deg)?;
        let length = Range::at_least(0.0).at_most(1e5);
        length.check("role_release_m", self.role_release_m)?;
        length.check("overtake_clear_ahead_m", self.overtake_clear_ahead_m)?;
        Range::above(0.0)
            .at_most(180.0)
            .check("heading_rate_max_dps", self.heading_rate_max_dps)?;
        Range::above(0.0)
            .at_most(10.0)
            .check("surge_rate_max_mps2", self.surge_rate_max_mps2)?;
        speed().check("loiter_speed_mps", self.loiter_speed_mps)
    }
}

/// A start state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartState {
    /// North \[m\].
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Heading \[deg\]; default: towards the first waypoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// Initial surge speed \[m/s\]; default: the first leg's speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surge_mps: Option<f64>,
}

impl StartState {
    /// Position within [`POSITION_LIMIT_M`], heading in \[-360, 360\] deg, surge in \[-7, 15\] m/s.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first key out of range.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        position().check("north_m", self.north_m)?;
        position().check("east_m", self.east_m)?;
        if let Some(h) = self.heading_deg {
            angle_deg().check("heading_deg", h)?;
        }
        if let Some(u) = self.surge_mps {
            Range::at_least(-7.0)
                .at_most(MAX_SPEED_MPS)
                .check("surge_mps", u)?;
        }
        Ok(())
    }

    /// `[north_m, east_m]`.
    pub fn position(&self) -> [f64; 2] {
        [self.north_m, self.east_m]
    }
}

/// A waypoint; `speed_mps` is the speed on the leg that ends here.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// North \[m\].
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Leg speed \[m/s\]; default: the ship's `speed_mps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
}

impl Waypoint {
    /// Position within [`POSITION_LIMIT_M`], speed in \[0, 15\] m/s.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first key out of range.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        position().check("north_m", self.north_m)?;
        position().check("east_m", self.east_m)?;
        if let Some(u) = self.speed_mps {
            speed().check("speed_mps", u)?;
        }
        Ok(())
    }

    /// Every waypoint of a list; keys `[i].north_m`, ...
    fn validate_list(waypoints: &[Waypoint]) -> Result<(), InvalidValue> {
        for (i, w) in waypoints.iter().enumerate() {
            w.validate().map_err(|e| e.under(&format!("[{i}]")))?;
        }
        Ok(())
    }
}

/// `[own_ship]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OwnShipConfig {
    /// Start state.
    pub start: StartState,
    /// Waypoints after the start (at least one).
    pub waypoints: Vec<Waypoint>,
    /// Speed plan u_sp \[m/s\] for legs without their own speed.
    pub speed_mps: f64,
}

impl OwnShipConfig {
    /// Checks the start, at least one waypoint and the speeds; keys relative to `[own_ship]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        self.start.validate().map_err(|e| e.under("start"))?;
        speed().check("speed_mps", self.speed_mps)?;
        if self.waypoints.is_empty() {
            return Err(InvalidValue::new(
                "waypoints",
                "at least one waypoint",
                "none",
            ));
        }
        Waypoint::validate_list(&self.waypoints).map_err(|e| e.under("waypoints"))
    }
}

/// `[\[targets\]]`: a ship that follows its own waypoints with LOS + PID and never manoeuvres
/// for the own ship.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetConfig {
    /// Unique id (shown as "TS id" in the plots).
    pub id: u32,
    /// Start state; default: at the first waypoint, heading to the second.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartState>,
    /// Waypoints; with none, the target holds its start heading.
    #[serde(default)]
    pub waypoints: Vec<Waypoint>,
    /// Speed for legs without their own \[m/s\].
    pub speed_mps: f64,
    /// Length overall \[m\] (default 8.45: the targets are Telemetrons too).
    #[serde(default = "default_length")]
    pub length_m: f64,
}

fn default_length() -> f64 {
    8.45
}

impl TargetConfig {
    /// Checks one target; keys relative to it (`start.north_m`, ...). A target must start
    /// farther than `evaluation.collision_m` from the own ship's start: a run that begins in a
    /// collision measures nothing.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(
        &self,
        own_ship: &OwnShipConfig,
        evaluation: &EvaluationConfig,
    ) -> Result<(), InvalidValue> {
        if self.id == 0 {
            return Err(InvalidValue::new(
                "id",
                "an id from 1 (it is the target's AIS MMSI, where 0 means none)",
                0,
            ));
        }
        let start_key = match &self.start {
            Some(s) => {
                s.validate().map_err(|e| e.under("start"))?;
                "start"
            }
            None if self.waypoints.is_empty() => {
                return Err(InvalidValue::new(
                    "",
                    "a start state or waypoints",
                    "neither",
                ));
            }
            None if self.waypoints.len() < 2 => {
                return Err(InvalidValue::new(
                    "waypoints",
                    "at least two waypoints when no start is given",
                    self.waypoints.len(),
                ));
            }
            None => "waypoints[0]",
        };
        Waypoint::validate_list(&self.waypoints).map_err(|e| e.under("waypoints"))?;
        speed().check("speed_mps", self.speed_mps)?;
        Range::at_least(1.0)
            .at_most(500.0)
            .check("length_m", self.length_m)?;
        let start = self.start.map_or_else(
            || [self.waypoints[0].north_m, self.waypoints[0].east_m],
            |s| s.position(),
        );
        let own = own_ship.start.position();
        let distance_m = (start[0] - own[0]).hypot(start[1] - own[1]);
        if distance_m <= evaluation.collision_m {
            return Err(InvalidValue::new(
                start_key,
                format!(
                    "a start more than evaluation.collision_m = {} m from the own ship's start",
                    evaluation.collision_m
                ),
                format!("{distance_m:.1} m from it"),
            ));
        }
        Ok(())
    }

    /// At most [`MAX_TARGETS`] targets with unique ids, each valid; keys `[i].id`, ...
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate_list(
        targets: &[TargetConfig],
        own_ship: &OwnShipConfig,
        evaluation: &EvaluationConfig,
    ) -> Result<(), InvalidValue> {
        if targets.len() > MAX_TARGETS {
            return Err(InvalidValue::new(
                "",
                format!("at most {MAX_TARGETS} targets (the wire capacity)"),
                targets.len(),
            ));
        }
        for (i, t) in targets.iter().enumerate() {
            let index = format!("[{i}]");
            if targets[..i].iter().any(|o| o.id == t.id) {
                return Err(InvalidValue::new("id", "a unique id", t.id).under(&index));
            }
            t.validate(own_ship, evaluation)
                .map_err(|e| e.under(&index))?;
        }
        Ok(())
    }
}

/// `[disturbances]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// Seed of every stochastic disturbance (Gauss-Markov, wave phases).
    pub seed: u64,
    /// Wind; none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<FlowConfig>,
    /// Current; none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current: Option<FlowConfig>,
    /// Waves; none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waves: Option<WavesConfig>,
}

impl Default for DisturbanceConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            wind: None,
            current: None,
            waves: None,
        }
    }
}

impl DisturbanceConfig {
    /// Checks wind (up to 60 m/s), current (up to 5 m/s) and waves; keys relative to
    /// `[disturbances]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        first_error([
            (
                "wind",
                self.wind.as_ref().map_or(Ok(()), |f| f.validate(60.0)),
            ),
            (
                "current",
                self.current.as_ref().map_or(Ok(()), |f| f.validate(5.0)),
            ),
            (
                "waves",
                self.waves.as_ref().map_or(Ok(()), WavesConfig::validate),
            ),
        ])
    }
}

/// `[disturbances.wind]` / `[disturbances.current]`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FlowConfig {
    /// Mean speed \[m/s\].
    pub speed_mps: f64,
    /// Direction it blows / flows towards \[deg\].
    pub direction_deg: f64,
    /// Optional Gauss-Markov variation around the mean (colav-simulator's model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_markov: Option<GaussMarkovConfig>,
}

impl FlowConfig {
    /// Speed in \[0, `max_speed_mps`\], direction in \[-360, 360\] deg, the Gauss-Markov
    /// parameters within the same speed range.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self, max_speed_mps: f64) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .at_most(max_speed_mps)
            .check("speed_mps", self.speed_mps)?;
        angle_deg().check("direction_deg", self.direction_deg)?;
        match &self.gauss_markov {
            Some(g) => g
                .validate(max_speed_mps)
                .map_err(|e| e.under("gauss_markov")),
            None => Ok(()),
        }
    }
}

/// `gauss_markov = { ... }`: V' = -mu V + w, w ~ N(0, sigma^2) per step (vessel.md).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GaussMarkovConfig {
    /// Mean-reversion rate of the speed \[1/s\].
    pub speed_mu: f64,
    /// Speed noise \[m/s per step\].
    pub speed_sigma: f64,
    /// Mean-reversion rate of the direction \[1/s\].
    pub direction_mu: f64,
    /// Direction noise \[rad per step\].
    pub direction_sigma: f64,
    /// Lower speed clamp \[m/s\].
    pub speed_min_mps: f64,
    /// Upper speed clamp \[m/s\].
    pub speed_max_mps: f64,
}

impl Default for GaussMarkovConfig {
    fn default() -> Self {
        Self {
            speed_mu: 1e-5,
            speed_sigma: 0.005,
            direction_mu: 1e-5,
            direction_sigma: 0.005,
            speed_min_mps: 0.0,
            speed_max_mps: 3.0,
        }
    }
}

impl GaussMarkovConfig {
    /// Rates and noises in \[0, 10\], `speed_min_mps <= speed_max_mps <= max_speed_mps`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self, max_speed_mps: f64) -> Result<(), InvalidValue> {
        let rate = Range::at_least(0.0).at_most(10.0);
        rate.check("speed_mu", self.speed_mu)?;
        rate.check("speed_sigma", self.speed_sigma)?;
        rate.check("direction_mu", self.direction_mu)?;
        rate.check("direction_sigma", self.direction_sigma)?;
        Range::at_least(0.0)
            .at_most(max_speed_mps)
            .check("speed_min_mps", self.speed_min_mps)?;
        Range::at_least(self.speed_min_mps)
            .at_most(max_speed_mps)
            .check("speed_max_mps", self.speed_max_mps)
            .map_err(|e| e.because("at least speed_min_mps"))
    }
}

/// `[disturbances.waves]`: JONSWAP sea state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WavesConfig {
    /// Significant wave height Hs \[m\].
    pub significant_height_m: f64,
    /// Peak period Tp \[s\].
    pub peak_period_s: f64,
    /// Direction the waves travel towards \[deg\].
    pub direction_deg: f64,
    /// Number of spectral components (default 20).
    #[serde(default = "default_components")]
    pub components: usize,
    /// JONSWAP peak enhancement gamma (default 3.3).
    #[serde(default = "default_gamma")]
    pub peak_enhancement: f64,
}

fn default_components() -> usize {
    20
}

fn default_gamma() -> f64 {
    3.3
}

impl WavesConfig {
    /// Hs in \[0, 10\] m, Tp in \[0.5, 30\] s, direction in \[-360, 360\] deg, gamma in
    /// \[1, 10\], 1 to 200 components; keys relative to `[disturbances.waves]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .at_most(10.0)
            .check("significant_height_m", self.significant_height_m)?;
        Range::at_least(0.5)
            .at_most(30.0)
            .check("peak_period_s", self.peak_period_s)?;
        angle_deg().check("direction_deg", self.direction_deg)?;
        Range::at_least(1.0)
            .at_most(10.0)
            .check("peak_enhancement", self.peak_enhancement)?;
        Range::at_least(1_usize)
            .at_most(200)
            .check("components", self.components)
    }
}

/// `[sensors]`: own-ship measurement noise (white, Gaussian, seeded); zero by default.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Noise seed.
    pub seed: u64,
    /// Position noise per axis \[m, 1 sigma\].
    pub position_std_m: f64,
    /// Heading noise \[deg\].
    pub heading_std_deg: f64,
    /// Surge and sway noise \[m/s\].
    pub velocity_std_mps: f64,
    /// Yaw-rate noise \[deg/s\].
    pub yaw_rate_std_degps: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            seed: 2,
            position_std_m: 0.0,
            heading_std_deg: 0.0,
            velocity_std_mps: 0.0,
            yaw_rate_std_degps: 0.0,
        }
    }
}

impl SensorConfig {
    /// Every deviation non-negative and bounded; keys relative to `[sensors]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .at_most(100.0)
            .check("position_std_m", self.position_std_m)?;
        Range::at_least(0.0)
            .at_most(90.0)
            .check("heading_std_deg", self.heading_std_deg)?;
        Range::at_least(0.0)
            .at_most(10.0)
            .check("velocity_std_mps", self.velocity_std_mps)?;
        Range::at_least(0.0)
            .at_most(90.0)
            .check("yaw_rate_std_degps", self.yaw_rate_std_degps)
    }
}

/// `[chart]`: an electronic chart (relative paths are relative to the scenario file).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChartConfig {
    /// Chart file or folder (formats: `libs/charts/README.md`).
    pub path: PathBuf,
    /// Water wanted under the keel \[m\] (default 0.5): safety depth = draft 0.5 m + this.
    #[serde(default = "default_ukc")]
    pub under_keel_clearance_m: f64,
}

fn default_ukc() -> f64 {
    0.5
}

impl ChartConfig {
    /// `under_keel_clearance_m` in \[0, 100\], and a `path` that exists and holds a chart format
    /// this build reads (S-57 and file geodatabases need GDAL); keys relative to `[chart]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .at_most(100.0)
            .check("under_keel_clearance_m", self.under_keel_clearance_m)?;
        // An empty path resolves to the scenario's own folder, which exists.
        if self.path.as_os_str().is_empty() || !self.path.exists() {
            return Err(InvalidValue::new(
                "path",
                "an existing chart file or folder",
                format!("{:?}", self.path.display().to_string()),
            ));
        }
        match fairway_charts::ChartFormat::detect(&self.path) {
            None => Err(InvalidValue::new(
                "path",
                "a chart: a seacharts folder, .geojson/.json, S-57 .000 or .gdb",
                self.path.display().to_string(),
            )),
            Some(f) if !f.readable() => Err(InvalidValue::new(
                "path",
                format!(
                    "a chart this build reads ({} needs GDAL: {})",
                    f.name(),
                    fairway_charts::GDAL_HOW_TO
                ),
                self.path.display().to_string(),
            )),
            Some(_) => Ok(()),
        }
    }
}

/// `[evaluation]`: pass/fail lines of the summary (scenarios.md).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Centre distance that counts as a collision \[m\] (default 30, the line for craft this size).
    pub collision_m: f64,
    /// Near miss \[m\] (default 50).
    pub near_miss_m: f64,
    /// Minimum acceptable CPA \[m\] (default 100).
    pub min_cpa_m: f64,
    /// Goal radius around the last waypoint \[m\] (default 7 L = 59.15).
    pub goal_radius_m: f64,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self {
            collision_m: 30.0,
            near_miss_m: 50.0,
            min_cpa_m: 100.0,
            goal_radius_m: 7.0 * 8.45,
        }
    }
}

impl EvaluationConfig {
    /// Distances in (0, 1e4\] m (goal radius 1e5), ordered `collision_m <= near_miss_m <=
    /// min_cpa_m`; keys relative to `[evaluation]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first bad key.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::above(0.0)
            .at_most(1e4)
            .check("collision_m", self.collision_m)?;
        Range::at_least(self.collision_m)
            .at_most(1e4)
            .check("near_miss_m", self.near_miss_m)
            .map_err(|e| e.because("at least collision_m"))?;
        Range::at_least(self.near_miss_m)
            .at_most(1e4)
            .check("min_cpa_m", self.min_cpa_m)
            .map_err(|e| e.because("at least near_miss_m"))?;
        Range::above(0.0)
            .at_most(1e5)
            .check("goal_radius_m", self.goal_radius_m)
    }
}

/// Command-line overrides applied on top of a file.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--controller`.
    pub controller: Option<ControllerName>,
    /// `--clock`.
    pub clock: Option<ClockMode>,
    /// `--time-scale`.
    pub time_scale: Option<f64>,
    /// `--fault`, added to the file's `[[faults]]`.
    pub faults: Vec<faults::FaultConfig>,
}

/// Where the scenario format's JSON Schema is committed, relative to the repository root; every
/// shipped scenario names it in its first line (`#:schema ../scenario.schema.json`) for
/// taplo and the editors built on it.
pub const SCHEMA_FILE: &str = "config/scenario.schema.json";

/// The JSON Schema (draft-07, which taplo reads) of scenario files, derived from the config
/// types and their serde attributes: keys, types, defaults, required keys, no unknown keys,
/// the doc comments as descriptions. Ranges and cross-key rules are [`Scenario::validate`]'s
/// (a schema-valid file can still be refused, with the key named). The committed
/// [`SCHEMA_FILE`] is this; a test keeps the two equal.
pub fn json_schema() -> serde_json::Value {
    let schema = schemars::generate::SchemaSettings::draft07()
        .into_generator()
        .into_root_schema_for::<Scenario>();
    serde_json::to_value(&schema).unwrap_or_default()
}

/// [`json_schema`] as the committed file holds it: pretty-printed, one trailing newline.
pub fn json_schema_text() -> String {
    let mut text = serde_json::to_string_pretty(&json_schema()).unwrap_or_default();
    text.push('\n');
    text
}

impl Scenario {
    /// Reads, parses and validates `path`; a relative chart path is made absolute.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file and key.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        let mut scenario = Self::parse(&text, path)?;
        if let Some(chart) = &mut scenario.chart {
            if chart.path.is_relative() {
                // Absolute, so the resolved copy in the run folder points at the same chart.
                let base = path.parent().unwrap_or(Path::new("."));
                let joined = base.join(&chart.path);
                chart.path = std::path::absolute(&joined).unwrap_or(joined);
            }
        }
        scenario.validate(path)?;
        Ok(scenario)
    }

    /// Parses TOML text (`file` is only used in errors); does not validate.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`].
    pub fn parse(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let deserializer = toml::Deserializer::new(text);
        serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.inner();
            let location = inner.span().map(|span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("line {line}, column {column}")
            });
            ScenarioError::Parse {
                file: file.to_path_buf(),
                key,
                message: inner.message().to_string(),
                location,
            }
        })
    }

    /// Applies command-line overrides.
    pub fn apply(&mut self, o: &Overrides) {
        if let Some(c) = o.controller {
            self.controller.kind = c;
        }
        if let Some(m) = o.clock {
            self.clock.mode = m;
        }
        if let Some(s) = o.time_scale {
            self.clock.time_scale = s;
        }
        self.faults.extend(o.faults.iter().cloned());
    }

    /// Serialises the scenario (the supervisor writes the resolved one into the run folder).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// Plant step \[s\].
    pub fn plant_dt_s(&self) -> f64 {
        1.0 / self.clock.plant_rate_hz
    }

    /// Checks every section, in file order, each with the `validate()` beside its struct; a
    /// section that depends on another gets what it needs (rates are checked against
    /// `clock.plant_rate_hz`, targets against the own ship's start).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the file and the first bad key.
    pub fn validate(&self, file: &Path) -> Result<(), ScenarioError> {
        let plant_rate_hz = self.clock.plant_rate_hz;
        first_error([
            ("", self.validate_top_level()),
            ("clock", self.clock.validate()),
            ("controller", self.controller.validate(plant_rate_hz)),
            ("los", self.los.validate()),
            ("own_ship", self.own_ship.validate()),
            (
                "targets",
                TargetConfig::validate_list(&self.targets, &self.own_ship, &self.evaluation),
            ),
            ("disturbances", self.disturbances.validate()),
            ("sensors", self.sensors.validate()),
            (
                "chart",
                self.chart.as_ref().map_or(Ok(()), ChartConfig::validate),
            ),
            ("evaluation", self.evaluation.validate()),
            ("guidance", self.guidance.validate(plant_rate_hz)),
            ("nmpc", self.nmpc.validate(plant_rate_hz)),
            ("helm", self.helm.validate(plant_rate_hz)),
            ("deadlines", self.deadlines.validate()),
            ("observer", self.observer.validate(plant_rate_hz)),
            ("radar", self.radar.validate(plant_rate_hz)),
            ("ais", self.ais.validate()),
            ("tracking", self.tracking.validate(plant_rate_hz)),
            (
                "faults",
                faults::FaultConfig::validate_list(&self.faults, self.duration_s),
            ),
            ("supervision", self.supervision.validate()),
        ])
        .map_err(|e| ScenarioError::Invalid {
            file: file.to_path_buf(),
            key: e.key,
            expected: e.expected,
            found: e.found,
        })
    }

    /// `name` and `duration_s`.
    fn validate_top_level(&self) -> Result<(), InvalidValue> {
        let name_ok = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !name_ok {
            return Err(InvalidValue::new(
                "name",
                "letters, digits, '-', '_' or '.' (it names the output folder)",
                format!("{:?}", self.name),
            ));
        }
        Range::above(0.0)
            .at_most(1e6)
            .check("duration_s", self.duration_s)
    }
}

impl OwnShipConfig {
    /// The path the own ship follows: the start position, then the waypoints, as (N, E).
    pub fn path(&self) -> Vec<[f64; 2]> {
        std::iter::once([self.start.north_m, self.start.east_m])
            .chain(self.waypoints.iter().map(|w| [w.north_m, w.east_m]))
            .collect()
    }

    /// Speed of each leg of [`OwnShipConfig::path`] (one per waypoint).
    pub fn leg_speeds(&self) -> Vec<f64> {
        self.waypoints
            .iter()
            .map(|w| w.speed_mps.unwrap_or(self.speed_mps))
            .collect()
    }
}

#[cfg(test)]
mod tests;
