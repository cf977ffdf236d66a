//! The boat emulator's core: the Telemetron (the plant's model, [`fairway_model::dynamics`],
//! RK4, calm water) answering HTC / TRC command sentences and emitting the own-ship sentences a
//! real boat's GNSS compass would. No sockets and no clock: the binary feeds it time and lines.
//!
//! Out, all with talker `GP` as a GNSS compass sends them (gpsd 3.22 drops `HEHDT`, checked):
//! GGA + RMC + VTG at `gnss_rate_hz`, HDT + ROT at `heading_rate_hz`. Noise (seeded, white, Gaussian): position
//! per axis, heading, NED velocity per axis (so COG / SOG carry it), rate of turn.
//!
//! In: HTC with steering mode R (rudder angle applied as a yaw moment, [`crate::actuators`]) or
//! H / S (the emulator's own heading autopilot steers to the heading-to-steer: the surge-heading
//! PID of the plant's targets), TRC thruster 1 in percent (surge force). A set-point older than
//! `command_timeout_s` is dropped for zero rudder and zero thrust, as the plant does.

use crate::actuators::{surge_force_for, yaw_moment_for};
use crate::geo::{GeoOrigin, LocalFrame};
use crate::nmea0183::{
    encode, parse, Frame, Gga, Hdt, NmeaCounters, Rmc, Rot, Sentence, SteeringMode, Vtg,
    MPS_PER_KNOT,
};
use fairway_model::dynamics::{saturate, Tau, VesselState};
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_model::pid::FlshController;
use fairway_scenario::check::{InvalidValue, Range};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The emulator's settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmulatorConfig {
    /// Where the local frame is.
    pub origin: GeoOrigin,
    /// GGA + RMC + VTG rate \[Hz\], 1 to 10.
    pub gnss_rate_hz: f64,
    /// HDT + ROT rate \[Hz\].
    pub heading_rate_hz: f64,
    /// Model step \[Hz\].
    pub step_rate_hz: f64,
    /// Position noise per axis \[m\].
    pub position_std_m: f64,
    /// Heading noise \[deg\].
    pub heading_std_deg: f64,
    /// Velocity noise per NED axis \[m/s\].
    pub velocity_std_mps: f64,
    /// Rate-of-turn noise \[deg/min\].
    pub rot_std_degpmin: f64,
    /// Noise seed.
    pub seed: u64,
    /// UTC of t = 0, seconds since 1970 (whole seconds).
    pub start_unix_s: u64,
    /// A set-point older than this is dropped \[s\].
    pub command_timeout_s: f64,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        Self {
            origin: GeoOrigin {
                lat_deg: 63.4389,
                lon_deg: 10.3986,
                north_m: 0.0,
                east_m: 0.0,
            },
            gnss_rate_hz: 5.0,
            heading_rate_hz: 10.0,
            step_rate_hz: 50.0,
            position_std_m: 0.5,
            heading_std_deg: 0.2,
            velocity_std_mps: 0.05,
            rot_std_degpmin: 3.0,
            seed: 1,
            start_unix_s: 1_798_761_600, // 2027-01-01T00:00:00Z
            command_timeout_s: 2.0,
        }
    }
}

impl EmulatorConfig {
    /// Checks every value.
    ///
    /// # Errors
    /// The first value out of range, its key relative to this section.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        self.origin.validate().map_err(|e| e.under("origin"))?;
        Range::at_least(1.0)
            .at_most(10.0)
            .check("gnss_rate_hz", self.gnss_rate_hz)?;
        Range::above(0.0)
            .at_most(50.0)
            .check("heading_rate_hz", self.heading_rate_hz)?;
        Range::at_least(10.0)
            .at_most(1000.0)
            .check("step_rate_hz", self.step_rate_hz)?;
        Range::at_least(0.0)
            .at_most(100.0)
            .check("position_std_m", self.position_std_m)?;
        Range::at_least(0.0)
            .at_most(30.0)
            .check("heading_std_deg", self.heading_std_deg)?;
        Range::at_least(0.0)
            .at_most(5.0)
            .check("velocity_std_mps", self.velocity_std_mps)?;
        Range::at_least(0.0)
            .at_most(600.0)
            .check("rot_std_degpmin", self.rot_std_degpmin)?;
        Range::above(0.0)
            .at_most(60.0)
            .check("command_timeout_s", self.command_timeout_s)
    }
}

/// The true state at one instant, for tests and the truth log.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Truth {
    /// Emulator time \[s\].
    pub t_s: f64,
    /// UTC \[s since 1970\].
    pub unix_s: f64,
    /// Latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Local state (NED position, body velocities).
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Heading \[deg\], 0 to 360.
    pub heading_deg: f64,
    /// Course over ground \[deg\], 0 to 360.
    pub cog_deg: f64,
    /// Speed over ground \[m/s\].
    pub sog_mps: f64,
    /// Yaw rate \[deg/s\].
    pub yaw_rate_degps: f64,
    /// The forces applied \[N, N m\].
    pub tau_surge_n: f64,
    /// Yaw moment \[N m\].
    pub tau_yaw_nm: f64,
}

#[derive(Debug, Clone, Copy)]
struct Steering {
    mode: SteeringMode,
    rudder_deg: f64,
    heading_deg: Option<f64>,
    at_s: f64,
}

/// The emulated boat.
#[derive(Debug, Clone)]
pub struct BoatEmulator {
    cfg: EmulatorConfig,
    params: VesselParams,
    frame: LocalFrame,
    state: VesselState,
    t_s: f64,
    steps: u64,
    next_gnss: u64,
    next_heading: u64,
    steering: Option<Steering>,
    lever: Option<(f64, f64)>,
    autopilot: FlshController,
    applied: Tau,
    rng: StdRng,
    counters: NmeaCounters,
    commands_taken: u64,
}

fn deg360(rad: f64) -> f64 {
    rad.to_degrees().rem_euclid(360.0)
}

impl BoatEmulator {
    /// A boat at `start` (local NED), at rest unless `start` has velocities.
    pub fn new(cfg: EmulatorConfig, start: VesselState) -> Self {
        Self {
            cfg,
            params: VesselParams::telemetron(),
            frame: LocalFrame::new(cfg.origin),
            state: start,
            t_s: 0.0,
            steps: 0,
            next_gnss: 0,
            next_heading: 0,
            steering: None,
            lever: None,
            autopilot: FlshController::new(fairway_scenario::convert::flsh_gains(
                &fairway_scenario::PidGains::default(),
            )),
            applied: Tau::default(),
            rng: StdRng::seed_from_u64(cfg.seed),
            counters: NmeaCounters::default(),
            commands_taken: 0,
        }
    }

    /// Emulator time \[s\].
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// The model step \[s\].
    pub fn dt_s(&self) -> f64 {
        1.0 / self.cfg.step_rate_hz
    }

    /// What the command input held.
    pub fn counters(&self) -> NmeaCounters {
        self.counters
    }

    /// Command sentences applied.
    pub fn commands_taken(&self) -> u64 {
        self.commands_taken
    }

    /// Takes one line from the command port: HTC and TRC are applied, everything else counted.
    pub fn take_line(&mut self, line: &[u8]) {
        let r = parse(line);
        self.counters.record(&r);
        match r {
            Ok(Frame::Sentence(_, Sentence::Htc(h))) => {
                self.steering = Some(Steering {
                    mode: h.mode,
                    rudder_deg: h.rudder_deg.unwrap_or(0.0),
                    heading_deg: h.heading_to_steer_deg,
                    at_s: self.t_s,
                });
                self.commands_taken += 1;
            }
            Ok(Frame::Sentence(_, Sentence::Trc(t))) if t.thruster == 1 && t.percent => {
                self.lever = Some((t.rpm_demand.unwrap_or(0.0), self.t_s));
                self.commands_taken += 1;
            }
            _ => {}
        }
    }

    fn fresh(&self, at_s: f64) -> bool {
        self.t_s - at_s <= self.cfg.command_timeout_s
    }

    /// Advances one model step.
    pub fn step(&mut self) {
        let dt = self.dt_s();
        let surge = match self.lever {
            Some((pct, at)) if self.fresh(at) => surge_force_for(&self.params, pct),
            _ => 0.0,
        };
        let yaw = match self.steering {
            Some(s) if self.fresh(s.at_s) => match (s.mode, s.heading_deg) {
                (SteeringMode::Heading | SteeringMode::StandAlone, Some(h)) => {
                    let psi = wrap_pi(h.to_radians());
                    self.autopilot
                        .compute(
                            &self.params,
                            &self.state,
                            psi,
                            self.state.surge_mps,
                            0.0,
                            dt,
                        )
                        .yaw_nm
                }
                _ => yaw_moment_for(&self.params, s.rudder_deg),
            },
            _ => 0.0,
        };
        self.applied = saturate(&self.params, Tau::control(surge, yaw));
        self.state = self
            .state
            .rk4_step(&self.params, self.applied, Tau::default(), [0.0; 2], dt);
        self.steps += 1;
        self.t_s = self.steps as f64 * dt;
    }

    /// The truth now.
    pub fn truth(&self) -> Truth {
        let x = &self.state;
        let (s, c) = x.heading_rad.sin_cos();
        let vn = c * x.surge_mps - s * x.sway_mps;
        let ve = s * x.surge_mps + c * x.sway_mps;
        let (lat, lon) = self.frame.to_geo(x.position());
        Truth {
            t_s: self.t_s,
            unix_s: self.cfg.start_unix_s as f64 + self.t_s,
            lat_deg: lat,
            lon_deg: lon,
            north_m: x.north_m,
            east_m: x.east_m,
            heading_deg: deg360(x.heading_rad),
            cog_deg: deg360(ve.atan2(vn)),
            sog_mps: vn.hypot(ve),
            yaw_rate_degps: x.yaw_rate_radps.to_degrees(),
            tau_surge_n: self.applied.surge_n,
            tau_yaw_nm: self.applied.yaw_nm,
        }
    }

    fn noise(&mut self, sd: f64) -> f64 {
        Normal::new(0.0, sd)
            .map(|n| n.sample(&mut self.rng))
            .unwrap_or(0.0)
    }

    /// The sentences due at the current time (call after every [`Self::step`]).
    pub fn due_lines(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        let t = self.t_s;
        let gnss_period = 1.0 / self.cfg.gnss_rate_hz;
        if t + 1e-9 >= self.next_gnss as f64 * gnss_period {
            self.next_gnss += 1;
            out.extend(self.gnss_lines());
        }
        let hdg_period = 1.0 / self.cfg.heading_rate_hz;
        if t + 1e-9 >= self.next_heading as f64 * hdg_period {
            self.next_heading += 1;
            let hdg =
                deg360(self.state.heading_rad + self.noise(self.cfg.heading_std_deg.to_radians()));
            let rot = self.state.yaw_rate_radps.to_degrees() * 60.0
                + self.noise(self.cfg.rot_std_degpmin);
            out.push(encode(*b"GP", &Sentence::Hdt(Hdt { heading_deg: hdg })));
            out.push(encode(
                *b"GP",
                &Sentence::Rot(Rot {
                    rate_degpmin: Some(rot),
                    valid: true,
                }),
            ));
        }
        out
    }

    fn gnss_lines(&mut self) -> Vec<String> {
        let truth = self.truth();
        let sd_p = self.cfg.position_std_m;
        let ne = [
            truth.north_m + self.noise(sd_p),
            truth.east_m + self.noise(sd_p),
        ];
        let (lat, lon) = self.frame.to_geo(ne);
        let sd_v = self.cfg.velocity_std_mps;
        let cog = truth.cog_deg.to_radians();
        let vn = truth.sog_mps * cog.cos() + self.noise(sd_v);
        let ve = truth.sog_mps * cog.sin() + self.noise(sd_v);
        let sog_kn = vn.hypot(ve) / MPS_PER_KNOT;
        let cog_deg = deg360(ve.atan2(vn));
        let unix = self.cfg.start_unix_s as f64 + self.t_s;
        let utc_s = unix.rem_euclid(86_400.0);
        let date = civil_date((unix / 86_400.0).floor() as i64);
        let gga = Gga {
            utc_s: Some(utc_s),
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            quality: 1,
            satellites: Some(12),
            hdop: Some(0.8),
            altitude_m: Some(2.0),
            geoid_separation_m: Some(40.0),
        };
        let rmc = Rmc {
            utc_s: Some(utc_s),
            valid: true,
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            sog_kn: Some(sog_kn),
            cog_deg: Some(cog_deg),
            date: Some(date),
            mode: Some('A'),
        };
        let vtg = Vtg {
            cog_deg: Some(cog_deg),
            sog_kn: Some(sog_kn),
            sog_kmh: Some(sog_kn * 1.852),
            mode: Some('A'),
        };
        vec![
            encode(*b"GP", &Sentence::Gga(gga)),
            encode(*b"GP", &Sentence::Rmc(rmc)),
            encode(*b"GP", &Sentence::Vtg(vtg)),
        ]
    }
}

/// Day, month, year of a day number since 1970-01-01 (Howard Hinnant's civil-from-days).
pub fn civil_date(days: i64) -> (u8, u8, u16) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    (d as u8, m as u8, y.clamp(0, 9999) as u16)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuators::{lever_pct_for, rudder_deg_for};
    use crate::nmea0183::{Htc, Trc};
    use fairway_model::dynamics::steady_surge_speed;

    fn command(rudder_deg: f64, mode: SteeringMode, hts: Option<f64>, pct: f64) -> [String; 2] {
        [
            encode(
                *b"II",
                &Sentence::Htc(Htc {
                    override_on: false,
                    rudder_deg: Some(rudder_deg),
                    mode,
                    rudder_limit_deg: Some(35.0),
                    heading_to_steer_deg: hts,
                    command: true,
                }),
            ),
            encode(
                *b"II",
                &Sentence::Trc(Trc {
                    thruster: 1,
                    rpm_demand: Some(pct),
                    percent: true,
                    location: 'B',
                    command: true,
                }),
            ),
        ]
    }

    #[test]
    fn civil_dates() {
        assert_eq!(civil_date(0), (1, 1, 1970));
        assert_eq!(civil_date(1_798_761_600 / 86_400), (1, 1, 2027));
        assert_eq!(civil_date(19_782), (29, 2, 2024));
    }

    #[test]
    fn thrust_and_rudder_commands_move_the_boat_and_time_out() {
        let p = VesselParams::telemetron();
        let mut boat = BoatEmulator::new(EmulatorConfig::default(), VesselState::default());
        let pct = lever_pct_for(&p, 5000.0);
        let mut lines = 0;
        for k in 0..(60 * 50_u32) {
            if k.is_multiple_of(10) {
                for l in command(0.0, SteeringMode::Rudder, None, pct) {
                    boat.take_line(l.as_bytes());
                }
            }
            boat.step();
            lines += boat.due_lines().len();
        }
        let t = boat.truth();
        let u = steady_surge_speed(&p, 5000.0);
        assert!((t.sog_mps - u).abs() < 0.05 * u, "{} vs {u}", t.sog_mps);
        assert!(t.heading_deg.abs() < 1e-6 && (t.north_m - 60.0 * u).abs() < 0.25 * 60.0 * u);
        // 60 s: 5 Hz x 3 GNSS sentences, 10 Hz x 2 heading sentences, plus the t = 0 epoch.
        assert!((lines as i64 - (900 + 1200)).abs() <= 5, "{lines}");
        assert_eq!(boat.commands_taken(), 600);
        // hard over to starboard: heading increases
        let rudder = rudder_deg_for(&p, 2580.0);
        for k in 0..(10 * 50_u32) {
            if k.is_multiple_of(10) {
                for l in command(rudder, SteeringMode::Rudder, None, pct) {
                    boat.take_line(l.as_bytes());
                }
            }
            boat.step();
        }
        assert!(boat.truth().yaw_rate_degps > 1.0);
        // silence: after the timeout no force at all
        for _ in 0..(3 * 50) {
            boat.step();
        }
        let t = boat.truth();
        assert_eq!((t.tau_surge_n, t.tau_yaw_nm), (0.0, 0.0));
        boat.take_line(b"$GPHDT,junk*00");
        assert_eq!(boat.counters().bad_checksum, 1);
    }

    #[test]
    fn heading_mode_steers_to_the_heading() {
        let p = VesselParams::telemetron();
        let start = VesselState {
            surge_mps: 3.0,
            ..Default::default()
        };
        let mut boat = BoatEmulator::new(EmulatorConfig::default(), start);
        let pct = lever_pct_for(&p, 2000.0);
        for k in 0..(60 * 50_u32) {
            if k.is_multiple_of(10) {
                for l in command(0.0, SteeringMode::Heading, Some(45.0), pct) {
                    boat.take_line(l.as_bytes());
                }
            }
            boat.step();
        }
        assert!(
            (boat.truth().heading_deg - 45.0).abs() < 2.0,
            "{:?}",
            boat.truth()
        );
    }
}
