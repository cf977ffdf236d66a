//! Random encounters for Monte Carlo runs, as the literature generates them.
//!
//! Geometry after colav-simulator's scenario generator (`reference/scenarios.md`): the target's
//! bearing from the own ship and its course relative to the own ship's are drawn per encounter
//! type, the start distance from 150-800 m, and a case is kept only if it is a real encounter:
//! closing (TCPA > 0), TCPA <= 500 s and DCPA <= 150 m. Speed ratios (target / own) follow DNV's
//! ship-traffic-generator. Wind, current and waves are drawn from plausible ranges for a boat of
//! this size. Everything comes from one seeded generator: the same seed and configuration write
//! the same files.
//!
//! | type | bearing \[deg\] | relative course \[deg\] | speed ratio |
//! |---|---|---|---|
//! | head-on | -3 to 3 | 175 to 185 (reciprocal +-5) | 0.5-1.5 |
//! | overtaking (own ship overtakes) | -20 to 20 | -15 to 15 | 0.25-0.75 |
//! | crossing give-way (target on starboard) | 10.1 to 90.5 | -100 to -80 | 0.5-1.5 |
//! | crossing stand-on (target on port) | -90.5 to -10.1 | 80 to 100 | 0.5-1.5 |
//! | being overtaken (target astern) | 160 to 200 | -15 to 15 | 1.5-2.0 |
//!
//! The own ship starts at the origin (open water, no chart) on a random course at the speed plan,
//! towards a waypoint it does not reach within the run; the target starts on its course and holds
//! it (a target with a start and no waypoints). The run lasts until [`GeneratorConfig::after_cpa_s`]
//! past the predicted CPA unless [`GeneratorConfig::duration_s`] fixes it.

use fairway_scenario::{
    DisturbanceConfig, FlowConfig, OwnShipConfig, StartState, TargetConfig, WavesConfig, Waypoint,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Encounter types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Encounter {
    /// Reciprocal courses.
    HeadOn,
    /// The own ship overtakes a slower target.
    Overtaking,
    /// Target on the starboard side crossing: the own ship gives way.
    CrossingGiveWay,
    /// Target on the port side crossing: the own ship stands on.
    CrossingStandOn,
    /// A faster target overtakes the own ship.
    BeingOvertaken,
}

impl Encounter {
    /// Every type.
    pub const ALL: [Encounter; 5] = [
        Encounter::HeadOn,
        Encounter::Overtaking,
        Encounter::CrossingGiveWay,
        Encounter::CrossingStandOn,
        Encounter::BeingOvertaken,
    ];

    /// Name, as in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Encounter::HeadOn => "head-on",
            Encounter::Overtaking => "overtaking",
            Encounter::CrossingGiveWay => "crossing-give-way",
            Encounter::CrossingStandOn => "crossing-stand-on",
            Encounter::BeingOvertaken => "being-overtaken",
        }
    }
}

/// Ranges of one encounter type; each `[low, high]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Bearing of the target from the own ship's course \[deg\] (clockwise, negative to port).
    pub bearing_deg: [f64; 2],
    /// Target course relative to the own ship's \[deg\].
    pub course_deg: [f64; 2],
    /// Target speed / own speed.
    pub speed_ratio: [f64; 2],
}

/// The generator's ranges; every `[low, high]` is drawn uniformly. Defaults in the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorConfig {
    /// Encounter types drawn from, uniformly.
    pub encounters: Vec<Encounter>,
    /// Fixed run length \[s\]; unset: predicted TCPA + `after_cpa_s`, rounded up to 10 s.
    pub duration_s: Option<f64>,
    /// Time simulated past the predicted CPA \[s\] (default 120).
    pub after_cpa_s: f64,
    /// Own-ship speed plan \[m/s\] (default 7, the paper's).
    pub own_speed_mps: [f64; 2],
    /// Start distance \[m\] (default 150-800).
    pub start_distance_m: [f64; 2],
    /// Keep only cases with TCPA at most this \[s\] (default 500).
    pub max_tcpa_s: f64,
    /// Keep only cases with DCPA at most this \[m\] (default 150).
    pub max_dcpa_m: f64,
    /// Head-on ranges.
    pub head_on: Geometry,
    /// Overtaking ranges.
    pub overtaking: Geometry,
    /// Crossing give-way ranges.
    pub crossing_give_way: Geometry,
    /// Crossing stand-on ranges.
    pub crossing_stand_on: Geometry,
    /// Being-overtaken ranges.
    pub being_overtaken: Geometry,
    /// Mean wind speed \[m/s\] (default 0-15); direction uniform.
    pub wind_speed_mps: [f64; 2],
    /// Current speed \[m/s\] (default 0-3); direction uniform.
    pub current_speed_mps: [f64; 2],
    /// Significant wave height \[m\] (default 0-1; 0 draws no waves); direction uniform.
    pub wave_height_m: [f64; 2],
    /// Wave peak period \[s\] (default 3-6).
    pub wave_period_s: [f64; 2],
    /// Draws per case before giving up on the CPA filter (default 10000).
    pub max_attempts: usize,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        Self {
            encounters: Encounter::ALL.to_vec(),
            duration_s: None,
            after_cpa_s: 120.0,
            own_speed_mps: [7.0, 7.0],
            start_distance_m: [150.0, 800.0],
            max_tcpa_s: 500.0,
            max_dcpa_m: 150.0,
            head_on: Geometry {
                bearing_deg: [-3.0, 3.0],
                course_deg: [175.0, 185.0],
                speed_ratio: [0.5, 1.5],
            },
            overtaking: Geometry {
                bearing_deg: [-20.0, 20.0],
                course_deg: [-15.0, 15.0],
                speed_ratio: [0.25, 0.75],
            },
            crossing_give_way: Geometry {
                bearing_deg: [10.1, 90.5],
                course_deg: [-100.0, -80.0],
                speed_ratio: [0.5, 1.5],
            },
            crossing_stand_on: Geometry {
                bearing_deg: [-90.5, -10.1],
                course_deg: [80.0, 100.0],
                speed_ratio: [0.5, 1.5],
            },
            being_overtaken: Geometry {
                bearing_deg: [160.0, 200.0],
                course_deg: [-15.0, 15.0],
                speed_ratio: [1.5, 2.0],
            },
            wind_speed_mps: [0.0, 15.0],
            current_speed_mps: [0.0, 3.0],
            wave_height_m: [0.0, 1.0],
            wave_period_s: [3.0, 6.0],
            max_attempts: 10_000,
        }
    }
}

/// The configuration is unusable, or a case could not be generated or written.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// A configuration file could not be read or parsed.
    #[error("{file}: {detail}")]
    Config {
        /// The file.
        file: PathBuf,
        /// What was wrong.
        detail: String,
    },
    /// A range or limit is invalid.
    #[error("generator config: `{key}`: expected {expected}")]
    Invalid {
        /// The key.
        key: &'static str,
        /// What a valid value looks like.
        expected: &'static str,
    },
    /// No draw passed the CPA filter.
    #[error("case {case} ({encounter}): no draw of {attempts} passed TCPA <= {max_tcpa_s} s and DCPA <= {max_dcpa_m} m; widen the ranges")]
    NoEncounter {
        /// Case index.
        case: usize,
        /// Encounter type.
        encounter: &'static str,
        /// Draws made.
        attempts: usize,
        /// TCPA limit \[s\].
        max_tcpa_s: f64,
        /// DCPA limit \[m\].
        max_dcpa_m: f64,
    },
    /// A file could not be written or does not load as a scenario.
    #[error("{file}: {detail}")]
    Write {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        detail: String,
    },
}

impl GeneratorConfig {
    /// Reads a TOML configuration (keys as the fields; missing keys take the defaults).
    ///
    /// # Errors
    /// [`GenerateError::Config`] naming the file, or [`GenerateError::Invalid`].
    pub fn load(path: &Path) -> Result<Self, GenerateError> {
        let text = std::fs::read_to_string(path).map_err(|e| GenerateError::Config {
            file: path.into(),
            detail: format!("cannot read: {e}"),
        })?;
        let c: Self = toml::from_str(&text).map_err(|e| GenerateError::Config {
            file: path.into(),
            detail: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every range.
    ///
    /// # Errors
    /// [`GenerateError::Invalid`] naming the key.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let range = |key, r: [f64; 2], min: f64| {
            if r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] && r[0] >= min {
                Ok(())
            } else {
                Err(GenerateError::Invalid {
                    key,
                    expected: "[low, high] with low <= high, finite and in range",
                })
            }
        };
        range("own_speed_mps", self.own_speed_mps, 0.1)?;
        range("start_distance_m", self.start_distance_m, 1.0)?;
        range("wind_speed_mps", self.wind_speed_mps, 0.0)?;
        range("current_speed_mps", self.current_speed_mps, 0.0)?;
        range("wave_height_m", self.wave_height_m, 0.0)?;
        range("wave_period_s", self.wave_period_s, 0.5)?;
        for (key, g) in [
            ("head_on", &self.head_on),
            ("overtaking", &self.overtaking),
            ("crossing_give_way", &self.crossing_give_way),
            ("crossing_stand_on", &self.crossing_stand_on),
            ("being_overtaken", &self.being_overtaken),
        ] {
            range(key, g.bearing_deg, -360.0)?;
            range(key, g.course_deg, -360.0)?;
            range(key, g.speed_ratio, 0.01)?;
        }
        if self.own_speed_mps[1] > 15.0 {
            return Err(GenerateError::Invalid {
                key: "own_speed_mps",
                expected: "speeds up to 15 m/s (the scenario limit)",
            });
        }
        if self.encounters.is_empty() {
            return Err(GenerateError::Invalid {
                key: "encounters",
                expected: "at least one encounter type",
            });
        }
        if !(self.max_tcpa_s > 0.0 && self.max_dcpa_m >= 0.0 && self.after_cpa_s >= 0.0) {
            return Err(GenerateError::Invalid {
                key: "max_tcpa_s",
                expected: "max_tcpa_s > 0, max_dcpa_m >= 0, after_cpa_s >= 0",
            });
        }
        if self.duration_s.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
            return Err(GenerateError::Invalid {
                key: "duration_s",
                expected: "a duration > 0",
            });
        }
        if self.max_attempts == 0 {
            return Err(GenerateError::Invalid {
                key: "max_attempts",
                expected: "at least 1",
            });
        }
        Ok(())
    }

    fn geometry(&self, e: Encounter) -> &Geometry {
        match e {
            Encounter::HeadOn => &self.head_on,
            Encounter::Overtaking => &self.overtaking,
            Encounter::CrossingGiveWay => &self.crossing_give_way,
            Encounter::CrossingStandOn => &self.crossing_stand_on,
            Encounter::BeingOvertaken => &self.being_overtaken,
        }
    }
}

/// TCPA \[s\] and DCPA \[m\] of a target at relative position `p` with relative velocity `v`
/// (method.md section 9): TCPA = -(p.v)/|v|^2, DCPA = |p + v TCPA|. Equal velocities: TCPA 0.
pub fn cpa(p: [f64; 2], v: [f64; 2]) -> (f64, f64) {
    let v2 = v[0] * v[0] + v[1] * v[1];
    let t = if v2 > 1e-12 {
        -(p[0] * v[0] + p[1] * v[1]) / v2
    } else {
        0.0
    };
    (t, (p[0] + v[0] * t).hypot(p[1] + v[1] * t))
}

/// One generated case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Scenario name (also the file stem).
    pub name: String,
    /// Encounter type.
    pub encounter: Encounter,
    /// Own course \[deg\].
    pub own_course_deg: f64,
    /// Own speed \[m/s\].
    pub own_speed_mps: f64,
    /// Bearing of the target relative to the own course \[deg\].
    pub bearing_deg: f64,
    /// Target course relative to the own course \[deg\].
    pub course_deg: f64,
    /// Start distance \[m\].
    pub distance_m: f64,
    /// Target / own speed.
    pub speed_ratio: f64,
    /// Predicted TCPA \[s\] (straight courses).
    pub tcpa_s: f64,
    /// Predicted DCPA \[m\].
    pub dcpa_m: f64,
    /// Wind speed \[m/s\], direction \[deg\].
    pub wind: (f64, f64),
    /// Current speed \[m/s\], direction \[deg\].
    pub current: (f64, f64),
    /// Significant wave height \[m\], peak period \[s\], direction \[deg\].
    pub waves: (f64, f64, f64),
    /// The scenario file's text.
    pub toml: String,
}

#[derive(Serialize)]
struct ScenarioFile {
    name: String,
    description: String,
    duration_s: f64,
    own_ship: OwnShipConfig,
    targets: Vec<TargetConfig>,
    disturbances: DisturbanceConfig,
}

fn draw(rng: &mut StdRng, r: [f64; 2]) -> f64 {
    if r[1] > r[0] {
        rng.gen_range(r[0]..=r[1])
    } else {
        r[0]
    }
}

/// `x` rounded to a multiple of `step` (a power of ten), as the decimal a file shows: via text,
/// so that 583.8 is written `583.8` and not `583.8000000000001`.
fn round(x: f64, step: f64) -> f64 {
    let decimals = (-step.log10()).ceil().max(0.0) as usize;
    let r = (x / step).round() * step;
    format!("{r:.decimals$}").parse().unwrap_or(r)
}

fn unit(deg: f64) -> [f64; 2] {
    let r = deg.to_radians();
    [r.cos(), r.sin()]
}

/// Generates `count` cases from `seed`; case names are `<prefix>-<index>-<type>`.
///
/// # Errors
/// [`GenerateError::Invalid`] for a bad configuration, [`GenerateError::NoEncounter`] when a case
/// finds no geometry that passes the CPA filter.
pub fn generate(
    config: &GeneratorConfig,
    seed: u64,
    count: usize,
    prefix: &str,
) -> Result<Vec<Case>, GenerateError> {
    config.validate()?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    for case in 0..count {
        let encounter = config.encounters[rng.gen_range(0..config.encounters.len())];
        let g = config.geometry(encounter);
        let mut found = None;
        for _ in 0..config.max_attempts {
            // Positions and angles rounded as a file would hold them, so the filter judges the
            // geometry that is actually written.
            let own_course = round(rng.gen_range(0.0..360.0), 0.1);
            let own_speed = round(draw(&mut rng, config.own_speed_mps), 0.01);
            let bearing = round(draw(&mut rng, g.bearing_deg), 0.1);
            let course = round(draw(&mut rng, g.course_deg), 0.1);
            let distance = round(draw(&mut rng, config.start_distance_m), 0.1);
            let ratio = round(draw(&mut rng, g.speed_ratio), 0.001);
            let dir = unit(own_course + bearing);
            let p = [round(distance * dir[0], 0.1), round(distance * dir[1], 0.1)];
            let vo = unit(own_course).map(|c| c * own_speed);
            let vt = unit(own_course + course).map(|c| c * own_speed * ratio);
            let (tcpa, dcpa) = cpa(p, [vt[0] - vo[0], vt[1] - vo[1]]);
            if tcpa > 0.0 && tcpa <= config.max_tcpa_s && dcpa <= config.max_dcpa_m {
                found = Some((
                    own_course, own_speed, bearing, course, distance, ratio, p, tcpa, dcpa,
                ));
                break;
            }
        }
        let Some((own_course, own_speed, bearing, course, distance, ratio, p, tcpa, dcpa)) = found
        else {
            return Err(GenerateError::NoEncounter {
                case,
                encounter: encounter.as_str(),
                attempts: config.max_attempts,
                max_tcpa_s: config.max_tcpa_s,
                max_dcpa_m: config.max_dcpa_m,
            });
        };
        let wind = (
            round(draw(&mut rng, config.wind_speed_mps), 0.1),
            round(rng.gen_range(0.0..360.0), 1.0),
        );
        let current = (
            round(draw(&mut rng, config.current_speed_mps), 0.01),
            round(rng.gen_range(0.0..360.0), 1.0),
        );
        let waves = (
            round(draw(&mut rng, config.wave_height_m), 0.01),
            round(draw(&mut rng, config.wave_period_s), 0.1),
            round(rng.gen_range(0.0..360.0), 1.0),
        );
        let disturbance_seed: u64 = rng.gen_range(1..1_000_000);
        let duration = config
            .duration_s
            .unwrap_or_else(|| ((tcpa + config.after_cpa_s) / 10.0).ceil() * 10.0);
        let name = format!("{prefix}-{case:05}-{}", encounter.as_str());
        // Far enough that the own ship never reaches it (and stops) within the run.
        let reach = own_speed * duration * 1.5 + 100.0;
        let ahead = unit(own_course);
        let file = ScenarioFile {
            name: name.clone(),
            description: format!(
                "Monte Carlo case {case} of seed {seed}: {}, bearing {bearing} deg, relative course {course} deg, {distance} m, speed ratio {ratio}; predicted TCPA {tcpa:.1} s, DCPA {dcpa:.1} m",
                encounter.as_str()
            ),
            duration_s: duration,
            own_ship: OwnShipConfig {
                start: StartState {
                    north_m: 0.0,
                    east_m: 0.0,
                    heading_deg: Some(own_course),
                    surge_mps: Some(own_speed),
                },
                waypoints: vec![Waypoint {
                    north_m: round(reach * ahead[0], 0.1),
                    east_m: round(reach * ahead[1], 0.1),
                    speed_mps: None,
                }],
                speed_mps: own_speed,
            },
            targets: vec![TargetConfig {
                id: 1,
                start: Some(StartState {
                    north_m: p[0],
                    east_m: p[1],
                    heading_deg: Some(round((own_course + course).rem_euclid(360.0), 0.1)),
                    surge_mps: Some(round(own_speed * ratio, 0.001)),
                }),
                waypoints: vec![],
                speed_mps: round(own_speed * ratio, 0.001),
                length_m: 8.45,
            }],
            disturbances: DisturbanceConfig {
                seed: disturbance_seed,
                wind: (wind.0 > 0.0).then_some(FlowConfig {
                    speed_mps: wind.0,
                    direction_deg: wind.1,
                    gauss_markov: None,
                }),
                current: (current.0 > 0.0).then_some(FlowConfig {
                    speed_mps: current.0,
                    direction_deg: current.1,
                    gauss_markov: None,
                }),
                waves: (waves.0 > 0.0).then_some(WavesConfig {
                    significant_height_m: waves.0,
                    peak_period_s: waves.1,
                    direction_deg: waves.2,
                    components: 20,
                    peak_enhancement: 3.3,
                }),
            },
        };
        let body = toml::to_string(&file).map_err(|e| GenerateError::Write {
            file: PathBuf::from(format!("{name}.toml")),
            detail: e.to_string(),
        })?;
        let toml = format!(
            "# Generated by fairway-scenario-gen (seed {seed}, case {case}): {}; open water.\n{body}",
            encounter.as_str()
        );
        out.push(Case {
            name,
            encounter,
            own_course_deg: own_course,
            own_speed_mps: own_speed,
            bearing_deg: bearing,
            course_deg: course,
            distance_m: distance,
            speed_ratio: ratio,
            tcpa_s: tcpa,
            dcpa_m: dcpa,
            wind,
            current,
            waves,
            toml,
        });
    }
    Ok(out)
}

/// The cases as CSV (one row per case: geometry, predicted CPA, disturbances).
pub fn index_csv(cases: &[Case]) -> String {
    let mut s = String::from("name,encounter,own_course_deg,own_speed_mps,bearing_deg,course_deg,distance_m,speed_ratio,tcpa_s,dcpa_m,wind_mps,wind_dir_deg,current_mps,current_dir_deg,wave_hs_m,wave_tp_s,wave_dir_deg\n");
    for c in cases {
        s += &format!(
            "{},{},{},{},{},{},{},{},{:.1},{:.1},{},{},{},{},{},{},{}\n",
            c.name,
            c.encounter.as_str(),
            c.own_course_deg,
            c.own_speed_mps,
            c.bearing_deg,
            c.course_deg,
            c.distance_m,
            c.speed_ratio,
            c.tcpa_s,
            c.dcpa_m,
            c.wind.0,
            c.wind.1,
            c.current.0,
            c.current.1,
            c.waves.0,
            c.waves.1,
            c.waves.2
        );
    }
    s
}

/// Writes each case to `dir/<name>.toml` and `dir/index.csv`, and loads every file back as a
/// scenario, so a file the pipeline would refuse is an error here.
///
/// # Errors
/// [`GenerateError::Write`] naming the file.
pub fn write_cases(cases: &[Case], dir: &Path) -> Result<Vec<PathBuf>, GenerateError> {
    let io = |file: &Path, e: &dyn std::fmt::Display| GenerateError::Write {
        file: file.into(),
        detail: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
    let mut files = Vec::with_capacity(cases.len());
    for c in cases {
        let f = dir.join(format!("{}.toml", c.name));
        std::fs::write(&f, &c.toml).map_err(|e| io(&f, &e))?;
        fairway_scenario::Scenario::load(&f).map_err(|e| io(&f, &e))?;
        files.push(f);
    }
    let index = dir.join("index.csv");
    std::fs::write(&index, index_csv(cases)).map_err(|e| io(&index, &e))?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn within(x: f64, r: [f64; 2]) -> bool {
        x >= r[0] - 1e-9 && x <= r[1] + 1e-9
    }

    #[test]
    fn rounding_writes_short_decimals() {
        assert_eq!(round(583.8000000000001, 0.1).to_string(), "583.8");
        assert_eq!(round(-1.94, 0.1).to_string(), "-1.9");
        assert_eq!(round(0.1234, 0.001).to_string(), "0.123");
        assert_eq!(round(231.4, 1.0).to_string(), "231");
    }

    #[test]
    fn cpa_of_a_known_geometry() {
        // Target 1000 m North coming South at 5 m/s, offset 100 m East: TCPA 200 s, DCPA 100 m.
        let (t, d) = cpa([1000.0, 100.0], [-5.0, 0.0]);
        assert!((t - 200.0).abs() < 1e-9 && (d - 100.0).abs() < 1e-9);
        // Opening: negative TCPA. Same velocity: TCPA 0, DCPA the distance.
        assert!(cpa([100.0, 0.0], [1.0, 0.0]).0 < 0.0);
        assert_eq!(cpa([3.0, 4.0], [0.0, 0.0]), (0.0, 5.0));
    }

    #[test]
    fn cases_honour_the_ranges_and_the_cpa_filter() {
        let c = GeneratorConfig::default();
        let cases = generate(&c, 42, 60, "mc").unwrap();
        for e in Encounter::ALL {
            assert!(cases.iter().any(|k| k.encounter == e), "{e:?} never drawn");
        }
        for k in &cases {
            let g = c.geometry(k.encounter);
            assert!(within(k.bearing_deg, g.bearing_deg), "{k:?}");
            assert!(within(k.course_deg, g.course_deg), "{k:?}");
            assert!(within(k.speed_ratio, g.speed_ratio), "{k:?}");
            assert!(within(k.distance_m, c.start_distance_m), "{k:?}");
            assert!(k.tcpa_s > 0.0 && k.tcpa_s <= c.max_tcpa_s, "{k:?}");
            assert!(k.dcpa_m <= c.max_dcpa_m, "{k:?}");
            assert!(within(k.wind.0, c.wind_speed_mps) && within(k.current.0, c.current_speed_mps));
            assert!(k.name.ends_with(k.encounter.as_str()));
        }
    }

    #[test]
    fn the_written_file_holds_the_drawn_geometry() {
        let cases = generate(&GeneratorConfig::default(), 7, 5, "mc").unwrap();
        let dir = std::env::temp_dir().join(format!("fw-exp-gen-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let files = write_cases(&cases, &dir).unwrap();
        for (k, f) in cases.iter().zip(&files) {
            let s = fairway_scenario::Scenario::load(f).unwrap();
            assert_eq!(s.name, k.name);
            assert!(s.chart.is_none());
            let t = &s.targets[0];
            let start = t.start.as_ref().unwrap();
            // The CPA recomputed from the file is the one the filter judged.
            let o = &s.own_ship.start;
            let vo = unit(o.heading_deg.unwrap()).map(|x| x * s.own_ship.speed_mps);
            let vt = unit(start.heading_deg.unwrap()).map(|x| x * t.speed_mps);
            let (tcpa, dcpa) = cpa(
                [start.north_m - o.north_m, start.east_m - o.east_m],
                [vt[0] - vo[0], vt[1] - vo[1]],
            );
            assert!((tcpa - k.tcpa_s).abs() < 0.5, "{tcpa} vs {}", k.tcpa_s);
            assert!((dcpa - k.dcpa_m).abs() < 0.5, "{dcpa} vs {}", k.dcpa_m);
            assert!(s.duration_s >= k.tcpa_s);
        }
        let index = std::fs::read_to_string(dir.join("index.csv")).unwrap();
        assert_eq!(index.lines().count(), 6);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn same_seed_same_cases_other_seed_other_cases() {
        let c = GeneratorConfig::default();
        let a = generate(&c, 3, 8, "mc").unwrap();
        let b = generate(&c, 3, 8, "mc").unwrap();
        let other = generate(&c, 4, 8, "mc").unwrap();
        assert_eq!(a, b);
        assert_ne!(
            a.iter().map(|k| &k.toml).collect::<Vec<_>>(),
            other.iter().map(|k| &k.toml).collect::<Vec<_>>()
        );
    }

    #[test]
    fn the_shipped_config_loads() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/monte-carlo.toml");
        let c = GeneratorConfig::load(&path).unwrap();
        assert_eq!(c.encounters.len(), 5);
        assert!(generate(&c, 1, 5, "mc").is_ok());
        let e = GeneratorConfig::load(Path::new("/nonexistent.toml")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent.toml: cannot read"));
    }

    #[test]
    fn impossible_filters_and_bad_ranges_are_errors() {
        let c = GeneratorConfig {
            max_dcpa_m: 0.0,
            max_attempts: 50,
            ..Default::default()
        };
        assert!(matches!(
            generate(&c, 1, 1, "mc"),
            Err(GenerateError::NoEncounter { .. })
        ));
        let c = GeneratorConfig {
            start_distance_m: [800.0, 150.0],
            ..Default::default()
        };
        let e = generate(&c, 1, 1, "mc").unwrap_err().to_string();
        assert!(e.contains("start_distance_m"), "{e}");
        let e = toml::from_str::<GeneratorConfig>("max_tcpa = 3").unwrap_err();
        assert!(e.to_string().contains("max_tcpa"));
        let c: GeneratorConfig =
            toml::from_str("duration_s = 40.0\nencounters = [\"head-on\"]").unwrap();
        assert_eq!(c.duration_s, Some(40.0));
        let cases = generate(&c, 1, 3, "mc").unwrap();
        assert!(cases.iter().all(|k| k.encounter == Encounter::HeadOn));
    }
}
