//! `fairway-nmpc`: the NMPC process (see the crate docs).
//!
//! `fairway-nmpc --scenario S --prefix P [--no-observer]`

use clap::Parser;
use fairway_nmpc::controller::NmpcController;
use fairway_nmpc::ports::{run, NmpcPorts};
use fairway_scenario::Scenario;
use fairway_transport::cli::{init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

/// The common process arguments plus the NMPC's own.
#[derive(Debug, Parser)]
struct Args {
    #[command(flatten)]
    process: ProcessArgs,
    /// Ignore the observer: d = 0 always (the paper's "NMPC without the observer").
    #[arg(long)]
    no_observer: bool,
}

fn main() {
    init_logging();
    let args = Args::parse();
    let fail = |code: i32, msg: String| -> ! {
        tracing::error!("{msg}");
        std::process::exit(code);
    };
    let scenario = Scenario::load(&args.process.scenario)
        .unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    let ctl = NmpcController::from_scenario(&scenario, !args.no_observer)
        .unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    tracing::info!(
        "nmpc: N = {}, dt = {} s, {:?} / {:?}, observer {}",
        scenario.nmpc.horizon,
        scenario.nmpc.dt_s,
        scenario.nmpc.mode,
        scenario.nmpc.formulation,
        if args.no_observer { "off" } else { "on" }
    );
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = NmpcPorts::open(&args.process.prefix, &scenario)
        .unwrap_or_else(|e| fail(EXIT_FAILURE, e.to_string()));
    if let Err(e) = run(&scenario, ctl, ports, &stop) {
        fail(EXIT_FAILURE, e.to_string());
    }
}
