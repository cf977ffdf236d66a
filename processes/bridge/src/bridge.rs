//! The bridge's core, no sockets and no clock: own-ship state from NMEA / gpsd inputs, and the
//! command sentences from the stack's command, with the minimum-risk fall-back.
//!
//! # State estimate
//! Every input is stamped on arrival (`arrival_ns`, the caller's monotonic clock).
//! - Position: GGA / RMC (or gpsd TPV) latitude, longitude to the local frame ([`crate::geo`]).
//!   GGA quality 0, RMC status V, gpsd mode < 2 mark the fix invalid; a fix older than
//!   `fix_timeout_s` is stale. Invalid or stale: [`OwnShipEstimator::state`] returns `None`
//!   and the bridge publishes nothing (counted), never a state that looks good.
//! - Heading: HDT / THS (THS mode V is invalid) or gpsd ATT; stale after `heading_timeout_s`.
//! - Surge and sway: the over-ground velocity from SOG / COG (RMC, VTG, gpsd TPV) rotated into
//!   the body frame by the heading, `u = SOG cos(COG - psi)`, `v = SOG sin(COG - psi)`. Their
//!   noise is the SOG noise along the bow and `SOG * sigma(COG - psi)` across it; with the
//!   emulator's defaults (0.05 m/s per NED axis, 0.2 deg heading) about 0.05 m/s each at 4 m/s.
//!   Over ground, not through water: in a current they include the drift, as the observer's
//!   disturbance estimate then sees. Below `min_sog_mps` the course is noise, so u = SOG, v = 0.
//! - Yaw rate: ROT (deg/min) when fresh and valid (emulator: 3 deg/min = 0.05 deg/s noise);
//!   else the difference of the last two headings over their arrival times (noisier: the
//!   heading noise times sqrt(2) over the heading period, 0.2 deg * 1.4 / 0.1 s = 2.8 deg/s).
//!
//! # Commands out ([`CommandShaper`])
//! At a fixed rate the newest command goes out as HTC (steering mode R, rudder angle from the
//! yaw moment, heading to steer = the command's heading reference) and TRC (thruster 1, lever
//! percent from the surge force), [`crate::actuators`]. A command older than
//! `command_timeout_s` (the plant's 2 s) is not fresh; then the minimum-risk set-points go out:
//! HTC steering mode H holding the last good heading (the measured heading while commands were
//! fresh), TRC at `mrc_slow_pct` for `mrc_slow_s`, then 0 %. Never any fresh command: 0 %.

use crate::actuators::{lever_pct_for, rudder_deg_for, MAX_RUDDER_DEG};
use crate::geo::{GeoOrigin, LocalFrame};
use crate::nmea0183::{Frame, Htc, NmeaCounters, Sentence, SteeringMode, Trc, MPS_PER_KNOT};
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_scenario::check::{InvalidValue, Range};
use fairway_types::{ControlCommand, VesselStateSample};

/// The bridge's settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeConfig {
    /// Where the local frame is.
    pub origin: GeoOrigin,
    /// A position older than this is stale \[s\].
    pub fix_timeout_s: f64,
    /// A heading older than this is stale \[s\].
    pub heading_timeout_s: f64,
    /// A command older than this is not fresh \[s\].
    pub command_timeout_s: f64,
    /// Rate of the command sentences \[Hz\].
    pub command_rate_hz: f64,
    /// Minimum-risk lever while slowing \[%\].
    pub mrc_slow_pct: f64,
    /// How long the minimum-risk phase runs slow before stopping \[s\].
    pub mrc_slow_s: f64,
    /// Below this speed over ground the course is ignored \[m/s\].
    pub min_sog_mps: f64,
}

impl BridgeConfig {
    /// Defaults with `origin`.
    pub fn with_origin(origin: GeoOrigin) -> Self {
        Self {
            origin,
            fix_timeout_s: 1.5,
            heading_timeout_s: 1.0,
            command_timeout_s: 2.0,
            command_rate_hz: 5.0,
            mrc_slow_pct: 15.0,
            mrc_slow_s: 10.0,
            min_sog_mps: 0.3,
        }
    }

    /// Checks every value.
    ///
    /// # Errors
    /// The first value out of range.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        self.origin.validate().map_err(|e| e.under("origin"))?;
        Range::above(0.0)
            .at_most(60.0)
            .check("fix_timeout_s", self.fix_timeout_s)?;
        Range::above(0.0)
            .at_most(60.0)
            .check("heading_timeout_s", self.heading_timeout_s)?;
        Range::above(0.0)
            .at_most(60.0)
            .check("command_timeout_s", self.command_timeout_s)?;
        Range::at_least(1.0)
            .at_most(50.0)
            .check("command_rate_hz", self.command_rate_hz)?;
        Range::at_least(0.0)
            .at_most(50.0)
            .check("mrc_slow_pct", self.mrc_slow_pct)?;
        Range::at_least(0.0)
            .at_most(600.0)
            .check("mrc_slow_s", self.mrc_slow_s)?;
        Range::at_least(0.0)
            .at_most(5.0)
            .check("min_sog_mps", self.min_sog_mps)
    }
}

/// One input, whatever its source (NMEA sentence or gpsd JSON).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// A position fix; `valid` false for GGA quality 0, RMC V, gpsd mode < 2.
    Fix {
        /// Latitude \[deg\] (None: no position in the sentence).
        lat_deg: Option<f64>,
        /// Longitude \[deg\].
        lon_deg: Option<f64>,
        /// Whether the receiver says the fix is good.
        valid: bool,
    },
    /// Course and speed over ground.
    CourseSpeed {
        /// COG \[deg\].
        cog_deg: f64,
        /// SOG \[m/s\].
        sog_mps: f64,
    },
    /// True heading \[deg\].
    Heading(f64),
    /// Rate of turn \[deg/min\].
    RateOfTurn(f64),
}

/// The inputs of one NMEA sentence (RMC gives a fix and course/speed).
pub fn inputs_of(frame: &Frame<'_>) -> Vec<Input> {
    let Frame::Sentence(_, s) = frame else {
        return Vec::new();
    };
    let cs = |cog: Option<f64>, sog_kn: Option<f64>| match (cog, sog_kn) {
        (Some(c), Some(s)) => Some(Input::CourseSpeed {
            cog_deg: c,
            sog_mps: s * MPS_PER_KNOT,
        }),
        (None, Some(0.0)) => Some(Input::CourseSpeed {
            cog_deg: 0.0,
            sog_mps: 0.0,
        }),
        _ => None,
    };
    match s {
        Sentence::Gga(g) => vec![Input::Fix {
            lat_deg: g.lat_deg,
            lon_deg: g.lon_deg,
            valid: g.quality != 0,
        }],
        Sentence::Rmc(r) => {
            let mut v = vec![Input::Fix {
                lat_deg: r.lat_deg,
                lon_deg: r.lon_deg,
                valid: r.valid && r.mode != Some('N'),
            }];
            if r.valid {
                v.extend(cs(r.cog_deg, r.sog_kn));
            }
            v
        }
        Sentence::Vtg(t) if t.mode != Some('N') => {
            cs(t.cog_deg, t.sog_kn.or(t.sog_kmh.map(|k| k / 1.852)))
                .into_iter()
                .collect()
        }
        Sentence::Hdt(h) => vec![Input::Heading(h.heading_deg)],
        Sentence::Ths(t) if t.mode != 'V' => {
            t.heading_deg.map(Input::Heading).into_iter().collect()
        }
        Sentence::Rot(r) if r.valid => r.rate_degpmin.map(Input::RateOfTurn).into_iter().collect(),
        _ => Vec::new(),
    }
}

/// Why there is no good state now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotGood {
    /// No valid position yet, or the last fix was flagged invalid.
    NoFix,
    /// The last valid fix is too old.
    StaleFix,
    /// No heading, or too old.
    NoHeading,
}

/// What the estimator saw, for the summary and the log.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct EstimatorCounters {
    /// Fixes flagged invalid by the receiver.
    pub invalid_fixes: u64,
    /// Valid fixes taken.
    pub fixes: u64,
    /// Headings taken.
    pub headings: u64,
    /// Calls of [`OwnShipEstimator::state`] that had no good state.
    pub not_good: u64,
}

/// Own-ship state from the inputs.
#[derive(Debug, Clone)]
pub struct OwnShipEstimator {
    cfg: BridgeConfig,
    frame: LocalFrame,
    fix: Option<([f64; 2], u64)>,
    fix_valid: bool,
    heading: Option<(f64, u64)>,
    prev_heading: Option<(f64, u64)>,
    course_speed: Option<(f64, f64, u64)>,
    rot: Option<(f64, u64)>,
    counters: EstimatorCounters,
    /// What the NMEA lines held.
    pub nmea: NmeaCounters,
}

fn age_s(now_ns: u64, at_ns: u64) -> f64 {
    now_ns.saturating_sub(at_ns) as f64 * 1e-9
}

impl OwnShipEstimator {
    /// An estimator with nothing seen.
    pub fn new(cfg: BridgeConfig) -> Self {
        Self {
            cfg,
            frame: LocalFrame::new(cfg.origin),
            fix: None,
            fix_valid: false,
            heading: None,
            prev_heading: None,
            course_speed: None,
            rot: None,
            counters: EstimatorCounters::default(),
            nmea: NmeaCounters::default(),
        }
    }

    /// The counters.
    pub fn counters(&self) -> EstimatorCounters {
        self.counters
    }

    /// Takes one input that arrived at `arrival_ns`.
    pub fn take(&mut self, input: Input, arrival_ns: u64) {
        match input {
            Input::Fix {
                lat_deg: Some(lat),
                lon_deg: Some(lon),
                valid: true,
            } => {
                self.fix = Some((self.frame.to_local(lat, lon), arrival_ns));
                self.fix_valid = true;
                self.counters.fixes += 1;
            }
            Input::Fix { .. } => {
                self.fix_valid = false;
                self.counters.invalid_fixes += 1;
            }
            Input::CourseSpeed { cog_deg, sog_mps } => {
                self.course_speed = Some((cog_deg.to_radians(), sog_mps, arrival_ns));
            }
            Input::Heading(h) => {
                self.prev_heading = self.heading;
                self.heading = Some((wrap_pi(h.to_radians()), arrival_ns));
                self.counters.headings += 1;
            }
            Input::RateOfTurn(r) => self.rot = Some(((r / 60.0).to_radians(), arrival_ns)),
        }
    }

    /// The last heading, however old \[rad\].
    pub fn last_heading_rad(&self) -> Option<f64> {
        self.heading.map(|h| h.0)
    }

    /// The state at `now_ns`, or why there is none.
    ///
    /// # Errors
    /// [`NotGood`] when the fix is invalid or stale or the heading missing.
    pub fn state(&mut self, now_ns: u64) -> Result<VesselStateSample, NotGood> {
        let r = self.state_inner(now_ns);
        if r.is_err() {
            self.counters.not_good += 1;
        }
        r
    }

    fn state_inner(&self, now_ns: u64) -> Result<VesselStateSample, NotGood> {
        let c = &self.cfg;
        let Some((ne, at)) = self.fix.filter(|_| self.fix_valid) else {
            return Err(NotGood::NoFix);
        };
        if age_s(now_ns, at) > c.fix_timeout_s {
            return Err(NotGood::StaleFix);
        }
        let (psi, h_at) = self.heading.ok_or(NotGood::NoHeading)?;
        if age_s(now_ns, h_at) > c.heading_timeout_s {
            return Err(NotGood::NoHeading);
        }
        let (cog, sog) = match self.course_speed {
            Some((cog, sog, t)) if age_s(now_ns, t) <= c.fix_timeout_s => (cog, sog),
            _ => (psi, 0.0),
        };
        let (u, v) = if sog < c.min_sog_mps {
            (sog, 0.0)
        } else {
            let beta = wrap_pi(cog - psi);
            (sog * beta.cos(), sog * beta.sin())
        };
        let r = match (self.rot, self.prev_heading) {
            (Some((r, t)), _) if age_s(now_ns, t) <= c.heading_timeout_s => r,
            (_, Some((p, tp))) if h_at > tp => wrap_pi(psi - p) / age_s(h_at, tp),
            _ => 0.0,
        };
        Ok(VesselStateSample {
            north_m: ne[0],
            east_m: ne[1],
            heading_rad: psi,
            surge_mps: u,
            sway_mps: v,
            yaw_rate_radps: r,
            course_rad: if sog < c.min_sog_mps {
                psi
            } else {
                wrap_pi(cog)
            },
            speed_over_ground_mps: sog,
        })
    }
}

/// What the command shaper decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandPhase {
    /// A fresh command.
    Fresh,
    /// Minimum risk: holding the heading, slow.
    MrcSlow,
    /// Minimum risk: holding the heading, stopped.
    MrcStop,
}

/// The stack's command to HTC + TRC set-points, with the minimum-risk fall-back.
#[derive(Debug, Clone)]
pub struct CommandShaper {
    cfg: BridgeConfig,
    params: VesselParams,
    latest: Option<(ControlCommand, u64)>,
    hold_heading_rad: Option<f64>,
    stale_since_ns: Option<u64>,
}

impl CommandShaper {
    /// A shaper with no command yet.
    pub fn new(cfg: BridgeConfig) -> Self {
        Self {
            cfg,
            params: VesselParams::telemetron(),
            latest: None,
            hold_heading_rad: None,
            stale_since_ns: None,
        }
    }

    /// Takes a command received at `arrival_ns`; refuses (false) non-finite forces.
    pub fn take(&mut self, c: &ControlCommand, arrival_ns: u64) -> bool {
        if !(c.tau_surge_n.is_finite() && c.tau_yaw_nm.is_finite()) {
            return false;
        }
        self.latest = Some((*c, arrival_ns));
        true
    }

    /// The set-points to send at `now_ns`, given the measured heading (if any).
    pub fn setpoints(&mut self, now_ns: u64, heading_rad: Option<f64>) -> (CommandPhase, Htc, Trc) {
        let fresh = self
            .latest
            .filter(|(_, at)| age_s(now_ns, *at) <= self.cfg.command_timeout_s);
        let deg = |r: f64| r.to_degrees().rem_euclid(360.0);
        let (phase, rudder, mode, hts, lever) = match fresh {
            Some((c, _)) => {
                self.stale_since_ns = None;
                self.hold_heading_rad = heading_rad.or(Some(c.heading_ref_rad));
                (
                    CommandPhase::Fresh,
                    Some(rudder_deg_for(&self.params, c.tau_yaw_nm)),
                    SteeringMode::Rudder,
                    c.heading_ref_rad
                        .is_finite()
                        .then(|| deg(c.heading_ref_rad)),
                    lever_pct_for(&self.params, c.tau_surge_n),
                )
            }
            None => {
                let had_command = self.latest.is_some();
                let since = *self.stale_since_ns.get_or_insert(now_ns);
                let hold = self.hold_heading_rad.or(heading_rad);
                self.hold_heading_rad = hold;
                let slow = had_command && age_s(now_ns, since) < self.cfg.mrc_slow_s;
                (
                    if slow {
                        CommandPhase::MrcSlow
                    } else {
                        CommandPhase::MrcStop
                    },
                    None,
                    SteeringMode::Heading,
                    hold.map(deg),
                    if slow { self.cfg.mrc_slow_pct } else { 0.0 },
                )
            }
        };
        let htc = Htc {
            override_on: false,
            rudder_deg: rudder,
            mode,
            rudder_limit_deg: Some(MAX_RUDDER_DEG),
            heading_to_steer_deg: hts,
            command: true,
        };
        let trc = Trc {
            thruster: 1,
            rpm_demand: Some(lever),
            percent: true,
            location: 'B',
            command: true,
        };
        (phase, htc, trc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulator::{BoatEmulator, EmulatorConfig};
    use crate::nmea0183::parse;
    use fairway_model::dynamics::VesselState;

    fn origin() -> GeoOrigin {
        EmulatorConfig::default().origin
    }

    #[test]
    fn estimates_the_emulators_state_within_its_noise() {
        let start = VesselState {
            north_m: 100.0,
            east_m: -40.0,
            heading_rad: 1.0,
            surge_mps: 4.0,
            sway_mps: 0.3,
            yaw_rate_radps: 0.02,
        };
        let mut boat = BoatEmulator::new(EmulatorConfig::default(), start);
        let mut est = OwnShipEstimator::new(BridgeConfig::with_origin(origin()));
        let mut worst = [0.0f64; 5];
        let (mut sq, mut n) = ([0.0f64; 5], 0.0);
        for k in 0..500u64 {
            let now_ns = (boat.time_s() * 1e9) as u64;
            for line in boat.due_lines() {
                let f = parse(line.as_bytes());
                est.nmea.record(&f);
                for i in inputs_of(&f.unwrap()) {
                    est.take(i, now_ns);
                }
            }
            if k > 20 {
                let s = est.state(now_ns).unwrap();
                let t = boat.truth();
                let psi = t.heading_deg.to_radians();
                let (u, v) = (
                    t.sog_mps * (t.cog_deg.to_radians() - psi).cos(),
                    t.sog_mps * (t.cog_deg.to_radians() - psi).sin(),
                );
                let errors = [
                    (s.north_m - t.north_m).hypot(s.east_m - t.east_m),
                    wrap_pi(s.heading_rad - psi).abs().to_degrees(),
                    (s.surge_mps - u).abs(),
                    (s.sway_mps - v).abs(),
                    (s.yaw_rate_radps.to_degrees() - t.yaw_rate_degps).abs(),
                ];
                for (i, e) in errors.into_iter().enumerate() {
                    worst[i] = worst[i].max(e);
                    sq[i] += e * e;
                }
                n += 1.0;
            }
            boat.step();
        }
        let rms = sq.map(|s| (s / n).sqrt());
        println!("position m, heading deg, surge m/s, sway m/s, yaw rate deg/s: worst {worst:.3?}, rms {rms:.3?}");
        // Position: noise 0.5 m per axis plus up to one GNSS period of motion (0.2 s * 4 m/s).
        assert!(worst[0] < 3.0, "{worst:?}");
        assert!(
            worst[1] < 1.5 && worst[2] < 0.35 && worst[3] < 0.35 && worst[4] < 0.5,
            "{worst:?}"
        );
        assert_eq!(est.nmea.rejected(), 0);
    }

    #[test]
    fn invalid_and_stale_fixes_are_never_good() {
        let mut est = OwnShipEstimator::new(BridgeConfig::with_origin(origin()));
        assert_eq!(est.state(0), Err(NotGood::NoFix));
        let fix = |valid| Input::Fix {
            lat_deg: Some(63.44),
            lon_deg: Some(10.4),
            valid,
        };
        est.take(fix(true), 0);
        assert_eq!(est.state(0), Err(NotGood::NoHeading));
        est.take(Input::Heading(90.0), 0);
        assert!(est.state(500_000_000).is_ok());
        assert_eq!(est.state(2_000_000_000), Err(NotGood::StaleFix));
        est.take(Input::Heading(90.0), 2_000_000_000);
        est.take(fix(false), 2_000_000_000); // e.g. GGA quality 0
        assert_eq!(est.state(2_000_000_000), Err(NotGood::NoFix));
        for line in ["$GPGGA,,,,,,0,00,99.99,,,,,,*48", "$GPRMC,,V,,,,,,,,,,N*53"] {
            let f = parse(line.as_bytes()).unwrap();
            assert_eq!(inputs_of(&f).len(), 1);
            assert!(matches!(inputs_of(&f)[0], Input::Fix { valid: false, .. }));
        }
        assert_eq!(est.counters().not_good, 4);
    }

    #[test]
    fn a_dead_stack_gets_heading_hold_then_slow_then_stop() {
        let cfg = BridgeConfig::with_origin(origin());
        let mut sh = CommandShaper::new(cfg);
        let s = 1_000_000_000u64;
        let (phase, _, trc) = sh.setpoints(0, Some(0.5));
        assert_eq!((phase, trc.rpm_demand), (CommandPhase::MrcStop, Some(0.0)));
        let cmd = ControlCommand {
            tau_surge_n: 6550.0,
            tau_yaw_nm: -1290.0,
            heading_ref_rad: 0.2,
            ..Default::default()
        };
        assert!(sh.take(&cmd, s));
        let (phase, htc, trc) = sh.setpoints(2 * s, Some(0.3));
        assert_eq!(phase, CommandPhase::Fresh);
        assert_eq!(
            (htc.mode, htc.rudder_deg),
            (SteeringMode::Rudder, Some(-17.5))
        );
        assert!((trc.rpm_demand.unwrap() - 50.0).abs() < 1e-9);
        // the stack dies: 2 s later the boat holds the last measured heading, slow
        let (phase, htc, trc) = sh.setpoints(4 * s, Some(1.0));
        assert_eq!(
            (phase, htc.mode, htc.rudder_deg),
            (CommandPhase::MrcSlow, SteeringMode::Heading, None)
        );
        assert!((htc.heading_to_steer_deg.unwrap() - 0.3f64.to_degrees()).abs() < 1e-9);
        assert_eq!(trc.rpm_demand, Some(cfg.mrc_slow_pct));
        let (phase, _, trc) = sh.setpoints(15 * s, Some(1.0));
        assert_eq!((phase, trc.rpm_demand), (CommandPhase::MrcStop, Some(0.0)));
        assert!(!sh.take(
            &ControlCommand {
                tau_surge_n: f64::NAN,
                ..cmd
            },
            16 * s
        ));
    }
}
