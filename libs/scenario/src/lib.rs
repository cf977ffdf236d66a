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

pub mod convert;
pub mod nmpc;
pub mod observer;
pub mod sensors;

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

/// The whole scenario.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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
}

/// A value of a sub-section is out of range: `key` is relative to the section.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidValue {
    /// Key inside the section (e.g. `horizon`).
    pub key: String,
    /// What a valid value looks like.
    pub expected: String,
    /// What the file holds.
    pub found: String,
}

/// Clock mode.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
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
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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

/// Controller names accepted by `[controller] kind` and `--controller`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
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
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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

/// `[controller.pid]`: colav-simulator's surge-heading gains (method.md section 5).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[los]`: line-of-sight path following (method.md section 2).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[guidance]`: the paper's potential fields and what Fairway adds (method.md section 3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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
    /// Targets are classified within this range \[m\] (default 1500).
    pub colreg_range_m: f64,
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
            colreg_range_m: 1500.0,
            predict_targets: true,
            prediction_horizon_s: 30.0,
            slide_along_hazards: true,
        }
    }
}

/// A start state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// A waypoint; `speed_mps` is the speed on the leg that ends here.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[own_ship]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OwnShipConfig {
    /// Start state.
    pub start: StartState,
    /// Waypoints after the start (at least one).
    pub waypoints: Vec<Waypoint>,
    /// Speed plan u_sp \[m/s\] for legs without their own speed.
    pub speed_mps: f64,
}

/// `[\[targets\]]`: a ship that follows its own waypoints with LOS + PID and never manoeuvres
/// for the own ship.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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

/// `[disturbances]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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

/// `[disturbances.wind]` / `[disturbances.current]`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `gauss_markov = { ... }`: V' = -mu V + w, w ~ N(0, sigma^2) per step (vessel.md).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[disturbances.waves]`: JONSWAP sea state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[sensors]`: own-ship measurement noise (white, Gaussian, seeded); zero by default.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// `[chart]`: an electronic chart (relative paths are relative to the scenario file).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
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

/// `[evaluation]`: pass/fail lines of the summary (scenarios.md).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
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

/// Command-line overrides applied on top of a file.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--controller`.
    pub controller: Option<ControllerName>,
    /// `--clock`.
    pub clock: Option<ClockMode>,
    /// `--time-scale`.
    pub time_scale: Option<f64>,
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
    }

    /// Serialises the scenario (the supervisor writes the resolved one into the run folder).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// Plant step \[s\].
    pub fn plant_dt_s(&self) -> f64 {
        1.0 / self.clock.plant_rate_hz
    }

    /// Checks ranges and consistency.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the first bad key.
    pub fn validate(&self, file: &Path) -> Result<(), ScenarioError> {
        let v = Validator { file };
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(v.err(
                "name",
                "letters, digits, '-', '_' or '.' (it names the output folder)",
                &self.name,
            ));
        }
        v.range("duration_s", self.duration_s, 0.0, 1e6, false)?;
        v.range("clock.time_scale", self.clock.time_scale, 0.0, 1e4, false)?;
        v.range(
            "clock.plant_rate_hz",
            self.clock.plant_rate_hz,
            1.0,
            1000.0,
            true,
        )?;
        v.range(
            "clock.stall_timeout_s",
            self.clock.stall_timeout_s,
            0.0,
            3600.0,
            false,
        )?;
        v.range(
            "controller.rate_hz",
            self.controller.rate_hz,
            0.0,
            self.clock.plant_rate_hz,
            false,
        )?;
        let g = &self.controller.pid;
        for (k, x) in [
            ("kp_surge", g.kp_surge),
            ("ki_surge", g.ki_surge),
            ("kp_heading", g.kp_heading),
            ("kd_heading", g.kd_heading),
            ("ki_heading", g.ki_heading),
        ] {
            v.range(&format!("controller.pid.{k}"), x, 0.0, 1e3, true)?;
        }
        v.los("los", &self.los)?;
        v.start("own_ship.start", &self.own_ship.start)?;
        v.range(
            "own_ship.speed_mps",
            self.own_ship.speed_mps,
            0.0,
            15.0,
            true,
        )?;
        if self.own_ship.waypoints.is_empty() {
            return Err(v.err("own_ship.waypoints", "at least one waypoint", "none"));
        }
        v.waypoints("own_ship.waypoints", &self.own_ship.waypoints)?;
        if self.targets.len() > MAX_TARGETS {
            return Err(v.err(
                "targets",
                &format!("at most {MAX_TARGETS} targets (the wire capacity)"),
                &self.targets.len().to_string(),
            ));
        }
        for (i, t) in self.targets.iter().enumerate() {
            let key = format!("targets[{i}]");
            if self.targets[..i].iter().any(|o| o.id == t.id) {
                return Err(v.err(&format!("{key}.id"), "a unique id", &t.id.to_string()));
            }
            if t.start.is_none() && t.waypoints.is_empty() {
                return Err(v.err(&key, "a start state or waypoints", "neither"));
            }
            if t.start.is_none() && t.waypoints.len() < 2 {
                return Err(v.err(
                    &format!("{key}.waypoints"),
                    "at least two waypoints when no start is given",
                    &t.waypoints.len().to_string(),
                ));
            }
            if let Some(s) = &t.start {
                v.start(&format!("{key}.start"), s)?;
            }
            v.waypoints(&format!("{key}.waypoints"), &t.waypoints)?;
            v.range(&format!("{key}.speed_mps"), t.speed_mps, 0.0, 15.0, true)?;
            v.range(&format!("{key}.length_m"), t.length_m, 0.0, 500.0, false)?;
        }
        let d = &self.disturbances;
        for (name, flow, max) in [("wind", &d.wind, 60.0), ("current", &d.current, 5.0)] {
            if let Some(f) = flow {
                let key = format!("disturbances.{name}");
                v.range(&format!("{key}.speed_mps"), f.speed_mps, 0.0, max, true)?;
                v.finite(&format!("{key}.direction_deg"), f.direction_deg)?;
                if let Some(gm) = &f.gauss_markov {
                    let key = format!("{key}.gauss_markov");
                    v.range(&format!("{key}.speed_mu"), gm.speed_mu, 0.0, 10.0, true)?;
                    v.range(
                        &format!("{key}.speed_sigma"),
                        gm.speed_sigma,
                        0.0,
                        10.0,
                        true,
                    )?;
                    v.range(
                        &format!("{key}.direction_mu"),
                        gm.direction_mu,
                        0.0,
                        10.0,
                        true,
                    )?;
                    v.range(
                        &format!("{key}.direction_sigma"),
                        gm.direction_sigma,
                        0.0,
                        10.0,
                        true,
                    )?;
                    v.range(
                        &format!("{key}.speed_min_mps"),
                        gm.speed_min_mps,
                        0.0,
                        max,
                        true,
                    )?;
                    v.range(
                        &format!("{key}.speed_max_mps"),
                        gm.speed_max_mps,
                        gm.speed_min_mps,
                        max,
                        true,
                    )?;
                }
            }
        }
        if let Some(w) = &d.waves {
            v.range(
                "disturbances.waves.significant_height_m",
                w.significant_height_m,
                0.0,
                10.0,
                true,
            )?;
            v.range(
                "disturbances.waves.peak_period_s",
                w.peak_period_s,
                0.5,
                30.0,
                true,
            )?;
            v.finite("disturbances.waves.direction_deg", w.direction_deg)?;
            v.range(
                "disturbances.waves.peak_enhancement",
                w.peak_enhancement,
                1.0,
                10.0,
                true,
            )?;
            if !(1..=200).contains(&w.components) {
                return Err(v.err(
                    "disturbances.waves.components",
                    "1 to 200",
                    &w.components.to_string(),
                ));
            }
        }
        let s = &self.sensors;
        v.range("sensors.position_std_m", s.position_std_m, 0.0, 100.0, true)?;
        v.range(
            "sensors.heading_std_deg",
            s.heading_std_deg,
            0.0,
            90.0,
            true,
        )?;
        v.range(
            "sensors.velocity_std_mps",
            s.velocity_std_mps,
            0.0,
            10.0,
            true,
        )?;
        v.range(
            "sensors.yaw_rate_std_degps",
            s.yaw_rate_std_degps,
            0.0,
            90.0,
            true,
        )?;
        if let Some(c) = &self.chart {
            v.range(
                "chart.under_keel_clearance_m",
                c.under_keel_clearance_m,
                0.0,
                100.0,
                true,
            )?;
            if !c.path.exists() {
                return Err(v.err(
                    "chart.path",
                    "an existing chart file or folder",
                    &c.path.display().to_string(),
                ));
            }
            match fairway_charts::ChartFormat::detect(&c.path) {
                None => {
                    return Err(v.err(
                        "chart.path",
                        "a chart: a seacharts folder, .geojson/.json, S-57 .000 or .gdb",
                        &c.path.display().to_string(),
                    ))
                }
                Some(f) if !f.readable() => {
                    return Err(v.err(
                        "chart.path",
                        &format!(
                            "a chart this build reads ({} needs GDAL: {})",
                            f.name(),
                            fairway_charts::GDAL_HOW_TO
                        ),
                        &c.path.display().to_string(),
                    ))
                }
                Some(_) => {}
            }
        }
        let e = &self.evaluation;
        v.range("evaluation.collision_m", e.collision_m, 0.0, 1e4, false)?;
        v.range("evaluation.near_miss_m", e.near_miss_m, 0.0, 1e4, false)?;
        v.range("evaluation.min_cpa_m", e.min_cpa_m, 0.0, 1e4, false)?;
        v.range("evaluation.goal_radius_m", e.goal_radius_m, 0.0, 1e5, false)?;
        v.range(
            "controller.model_scale",
            self.controller.model_scale,
            0.5,
            2.0,
            true,
        )?;
        for (section, result) in [
            ("nmpc", self.nmpc.validate()),
            ("observer", self.observer.validate()),
            ("radar", self.radar.validate(self.clock.plant_rate_hz)),
            ("ais", self.ais.validate()),
            ("tracking", self.tracking.validate(self.clock.plant_rate_hz)),
        ] {
            if let Err(e) = result {
                return Err(v.err(&format!("{section}.{}", e.key), &e.expected, &e.found));
            }
        }
        Ok(())
    }
}

struct Validator<'a> {
    file: &'a Path,
}

impl Validator<'_> {
    fn err(&self, key: &str, expected: &str, found: &str) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            expected: expected.to_string(),
            found: found.to_string(),
        }
    }

    fn finite(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, "a finite number", &x.to_string()))
        }
    }

    /// `lo < x <= hi`, or `lo <= x <= hi` when `inclusive`.
    fn range(
        &self,
        key: &str,
        x: f64,
        lo: f64,
        hi: f64,
        inclusive: bool,
    ) -> Result<(), ScenarioError> {
        let above = if inclusive { x >= lo } else { x > lo };
        if x.is_finite() && above && x <= hi {
            Ok(())
        } else {
            let op = if inclusive { "<=" } else { "<" };
            Err(self.err(
                key,
                &format!("a number with {lo} {op} x <= {hi}"),
                &x.to_string(),
            ))
        }
    }

    fn start(&self, key: &str, s: &StartState) -> Result<(), ScenarioError> {
        self.finite(&format!("{key}.north_m"), s.north_m)?;
        self.finite(&format!("{key}.east_m"), s.east_m)?;
        if let Some(h) = s.heading_deg {
            self.finite(&format!("{key}.heading_deg"), h)?;
        }
        if let Some(u) = s.surge_mps {
            self.range(&format!("{key}.surge_mps"), u, -7.0, 15.0, true)?;
        }
        Ok(())
    }

    fn waypoints(&self, key: &str, w: &[Waypoint]) -> Result<(), ScenarioError> {
        for (i, p) in w.iter().enumerate() {
            self.finite(&format!("{key}[{i}].north_m"), p.north_m)?;
            self.finite(&format!("{key}[{i}].east_m"), p.east_m)?;
            if let Some(u) = p.speed_mps {
                self.range(&format!("{key}[{i}].speed_mps"), u, 0.0, 15.0, true)?;
            }
        }
        Ok(())
    }

    fn los(&self, key: &str, l: &LosConfig) -> Result<(), ScenarioError> {
        self.range(
            &format!("{key}.lookahead_m"),
            l.lookahead_m,
            0.0,
            1e4,
            false,
        )?;
        self.range(
            &format!("{key}.integral_gain"),
            l.integral_gain,
            0.0,
            1.0,
            true,
        )?;
        self.range(
            &format!("{key}.acceptance_radius_m"),
            l.acceptance_radius_m,
            0.0,
            1e4,
            true,
        )?;
        self.range(
            &format!("{key}.pass_angle_deg"),
            l.pass_angle_deg,
            0.0,
            180.0,
            true,
        )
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
