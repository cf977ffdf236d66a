//! `fairway-bridge`: stands in for the plant on a real boat (or the emulator). See the crate
//! docs and the README section "Driving a real boat".

use clap::Parser;
use fairway_bridge::bridge::BridgeConfig;
use fairway_bridge::geo::GeoOrigin;
use fairway_bridge::input::{spawn, Source};
use fairway_bridge::ports::{run, BridgePorts, BridgeRun};
use fairway_scenario::check::InvalidValue;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::cli::{exit_with, init_logging, EXIT_BAD_INPUT, EXIT_FAILURE};
use std::net::SocketAddr;
use std::path::PathBuf;

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Hardware bridge: NMEA 0183 / gpsd in, own-ship state on the bus, HTC / TRC out")]
struct Args {
    /// The resolved scenario of the run (duration, clock rate); realtime clock only.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// iceoryx2 file prefix isolating this run's services.
    #[arg(long)]
    prefix: String,
    /// Output folder of the run (unused; accepted as the supervisor passes it).
    #[arg(long, default_value = ".")]
    out: PathBuf,
    /// Own-ship input: udp://ADDR:PORT (bind), tcp://HOST:PORT or gpsd://HOST:PORT (connect).
    #[arg(long, default_value = "udp://127.0.0.1:10110")]
    input: Source,
    /// Where the HTC / TRC command sentences go (UDP).
    #[arg(long, default_value = "127.0.0.1:10111")]
    command_to: SocketAddr,
    /// Latitude of the frame origin (deg).
    #[arg(long, default_value_t = 63.4389, allow_hyphen_values = true)]
    origin_lat_deg: f64,
    /// Longitude of the frame origin (deg).
    #[arg(long, default_value_t = 10.3986, allow_hyphen_values = true)]
    origin_lon_deg: f64,
    /// North coordinate of the origin in the run's frame (m).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    origin_north_m: f64,
    /// East coordinate of the origin in the run's frame (m).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    origin_east_m: f64,
    /// Command sentence rate (Hz).
    #[arg(long, default_value_t = 5.0)]
    command_rate_hz: f64,
    /// State and clock rate without a scenario (Hz).
    #[arg(long, default_value_t = 10.0)]
    rate_hz: f64,
    /// End after this long without a scenario (s) (default: until Ctrl-C).
    #[arg(long)]
    duration_s: Option<f64>,
}

fn bad(e: InvalidValue) -> ! {
    exit_with(
        EXIT_BAD_INPUT,
        format!(
            "--{}: expected {}, found {}",
            e.key.replace(['.', '_'], "-"),
            e.expected,
            e.found
        ),
    )
}

fn main() {
    init_logging();
    let a = Args::parse();
    let cfg = BridgeConfig {
        command_rate_hz: a.command_rate_hz,
        ..BridgeConfig::with_origin(GeoOrigin {
            lat_deg: a.origin_lat_deg,
            lon_deg: a.origin_lon_deg,
            north_m: a.origin_north_m,
            east_m: a.origin_east_m,
        })
    };
    cfg.validate().unwrap_or_else(|e| bad(e));
    let (rate_hz, duration_s) = match &a.scenario {
        Some(path) => {
            let s = Scenario::load(path).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
            if s.clock.mode != ClockMode::Realtime {
                exit_with(
                    EXIT_BAD_INPUT,
                    format!(
                        "{}: clock.mode: the bridge runs in real time, expected \"realtime\"",
                        path.display()
                    ),
                );
            }
            (s.clock.plant_rate_hz, Some(s.duration_s))
        }
        None => (a.rate_hz, a.duration_s),
    };
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = BridgePorts::open(&a.prefix).unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    let (tx, rx) = std::sync::mpsc::channel();
    spawn(a.input, tx, stop.clone())
        .unwrap_or_else(|e| exit_with(EXIT_FAILURE, format!("input {:?}: {e}", a.input)));
    tracing::info!(
        "bridge: input {:?}, commands to {}, {rate_hz} Hz",
        a.input,
        a.command_to
    );
    let run_cfg = BridgeRun {
        cfg,
        rate_hz,
        duration_s,
        command_to: a.command_to,
    };
    // The AIS hook: counted here; forwarding to tracking comes with the shared AIS library.
    let ais = |_line: &str, _arrival_ns: u64| {};
    match run(run_cfg, ports, rx, ais, &stop) {
        Ok(t) => tracing::info!(
            "bridge finished: {}",
            serde_json::to_string(&t).unwrap_or_default()
        ),
        Err(e) => exit_with(EXIT_FAILURE, e),
    }
}
