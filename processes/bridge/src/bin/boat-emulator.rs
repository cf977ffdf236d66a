//! `fairway-boat-emulator`: the Telemetron on loopback, speaking NMEA 0183 over UDP.
//!
//! Sends GGA + RMC + VTG (GNSS rate), HDT + ROT (heading rate) to `--nmea-to`, one datagram
//! per sentence; takes HTC / TRC command sentences on `--command-port`. Runs in real time
//! scaled by `--time-scale` until `--duration-s` or Ctrl-C. See the crate docs and the README
//! section "Driving a real boat".

use clap::Parser;
use fairway_bridge::emulator::{BoatEmulator, EmulatorConfig};
use fairway_bridge::geo::GeoOrigin;
use fairway_model::dynamics::VesselState;
use fairway_scenario::check::Range;
use fairway_transport::cli::{exit_with, init_logging, EXIT_BAD_INPUT, EXIT_FAILURE};
use std::io::Write;
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "The Telemetron on loopback: NMEA 0183 out over UDP, HTC / TRC in")]
struct Args {
    /// Where the own-ship sentences go.
    #[arg(long, default_value = "127.0.0.1:10110")]
    nmea_to: SocketAddr,
    /// UDP port on 127.0.0.1 the command sentences come in on.
    #[arg(long, default_value_t = 10111)]
    command_port: u16,
    /// Start state from this scenario's own ship (else: at the origin, `--heading-deg`, `--surge-mps`).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Latitude of the frame origin (deg).
    #[arg(long, default_value_t = EmulatorConfig::default().origin.lat_deg, allow_hyphen_values = true)]
    origin_lat_deg: f64,
    /// Longitude of the frame origin (deg).
    #[arg(long, default_value_t = EmulatorConfig::default().origin.lon_deg, allow_hyphen_values = true)]
    origin_lon_deg: f64,
    /// North coordinate of the origin in the run's frame (m).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    origin_north_m: f64,
    /// East coordinate of the origin in the run's frame (m).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    origin_east_m: f64,
    /// Initial heading without a scenario (deg).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    heading_deg: f64,
    /// Initial surge speed without a scenario (m/s).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    surge_mps: f64,
    /// GGA + RMC + VTG rate (Hz), 1 to 10.
    #[arg(long, default_value_t = EmulatorConfig::default().gnss_rate_hz)]
    gnss_rate_hz: f64,
    /// HDT + ROT rate (Hz).
    #[arg(long, default_value_t = EmulatorConfig::default().heading_rate_hz)]
    heading_rate_hz: f64,
    /// Position noise per axis (m).
    #[arg(long, default_value_t = EmulatorConfig::default().position_std_m)]
    position_std_m: f64,
    /// Heading noise (deg).
    #[arg(long, default_value_t = EmulatorConfig::default().heading_std_deg)]
    heading_std_deg: f64,
    /// Velocity noise per NED axis (m/s).
    #[arg(long, default_value_t = EmulatorConfig::default().velocity_std_mps)]
    velocity_std_mps: f64,
    /// Rate-of-turn noise (deg/min).
    #[arg(long, default_value_t = EmulatorConfig::default().rot_std_degpmin)]
    rot_std_degpmin: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Emulated seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    time_scale: f64,
    /// Stop after this much emulated time (s) (default: until Ctrl-C).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Write the true state as JSON lines here, one per GNSS epoch.
    #[arg(long)]
    truth_out: Option<PathBuf>,
}

fn main() {
    init_logging();
    let a = Args::parse();
    let cfg = EmulatorConfig {
        origin: GeoOrigin {
            lat_deg: a.origin_lat_deg,
            lon_deg: a.origin_lon_deg,
            north_m: a.origin_north_m,
            east_m: a.origin_east_m,
        },
        gnss_rate_hz: a.gnss_rate_hz,
        heading_rate_hz: a.heading_rate_hz,
        position_std_m: a.position_std_m,
        heading_std_deg: a.heading_std_deg,
        velocity_std_mps: a.velocity_std_mps,
        rot_std_degpmin: a.rot_std_degpmin,
        seed: a.seed,
        ..EmulatorConfig::default()
    };
    let bad = |e: fairway_scenario::check::InvalidValue| {
        exit_with(
            EXIT_BAD_INPUT,
            format!(
                "--{}: expected {}, found {}",
                e.key.replace(['.', '_'], "-"),
                e.expected,
                e.found
            ),
        )
    };
    cfg.validate().unwrap_or_else(&bad);
    Range::above(0.0)
        .at_most(1000.0)
        .check("time_scale", a.time_scale)
        .unwrap_or_else(&bad);
    if let Some(d) = a.duration_s {
        Range::above(0.0).check("duration_s", d).unwrap_or_else(bad);
    }
    let start = match &a.scenario {
        Some(path) => {
            let s = fairway_scenario::Scenario::load(path)
                .unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
            fairway_scenario::convert::own_ship(&s)
                .unwrap_or_else(|e| {
                    exit_with(EXIT_BAD_INPUT, format!("{}: own_ship: {e}", path.display()))
                })
                .0
        }
        None => VesselState {
            north_m: a.origin_north_m,
            east_m: a.origin_east_m,
            heading_rad: a.heading_deg.to_radians(),
            surge_mps: a.surge_mps,
            ..Default::default()
        },
    };
    let out = UdpSocket::bind("127.0.0.1:0").unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    let cmd = UdpSocket::bind(("127.0.0.1", a.command_port)).unwrap_or_else(|e| {
        exit_with(
            EXIT_FAILURE,
            format!("command port 127.0.0.1:{}: {e}", a.command_port),
        )
    });
    cmd.set_nonblocking(true)
        .unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    let mut truth_out = a.truth_out.as_ref().map(|p| {
        std::io::BufWriter::new(
            std::fs::File::create(p)
                .unwrap_or_else(|e| exit_with(EXIT_FAILURE, format!("{}: {e}", p.display()))),
        )
    });
    let mut boat = BoatEmulator::new(cfg, start);
    let stop = fairway_transport::shutdown::stop_flag();
    let wall_step = Duration::from_secs_f64(boat.dt_s() / a.time_scale);
    let gnss_every = (cfg.step_rate_hz / cfg.gnss_rate_hz).round().max(1.0) as u64;
    tracing::info!(
        "emulator: NMEA to {}, commands on 127.0.0.1:{}, GNSS {} Hz, heading {} Hz, x{}",
        a.nmea_to,
        a.command_port,
        cfg.gnss_rate_hz,
        cfg.heading_rate_hz,
        a.time_scale
    );
    let t0 = Instant::now();
    let mut buf = [0u8; 2048];
    let mut sent = 0u64;
    let mut k = 0u64;
    while !stop.load(Ordering::Relaxed) && a.duration_s.is_none_or(|d| boat.time_s() < d) {
        // Every datagram that arrived since the last step (one sentence or several lines each).
        while let Ok(n) = cmd.recv(&mut buf) {
            for line in buf[..n].split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
                boat.take_line(line);
            }
        }
        for line in boat.due_lines() {
            // A missing listener (ECONNREFUSED on loopback) is normal before the bridge starts.
            if out.send_to(line.as_bytes(), a.nmea_to).is_ok() {
                sent += 1;
            }
        }
        if let Some(w) = truth_out.as_mut() {
            if k.is_multiple_of(gnss_every) {
                let _ = serde_json::to_writer(&mut *w, &boat.truth());
                let _ = w.write_all(b"\n");
                let _ = w.flush();
            }
        }
        boat.step();
        k += 1;
        let due = t0 + wall_step.mul_f64(k as f64);
        if let Some(left) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(left);
        }
    }
    let c = boat.counters();
    tracing::info!(
        "emulator stopped at t = {:.1} s: {sent} sentences sent, {} commands taken, {} command lines rejected",
        boat.time_s(),
        boat.commands_taken(),
        c.rejected() + c.unsupported
    );
}
