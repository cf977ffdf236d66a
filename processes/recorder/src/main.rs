//! `fairway-recorder`: see the crate docs.

use clap::Parser;
use fairway_recorder::ports::{run, RecorderPorts};
use fairway_scenario::Scenario;
use fairway_transport::cli::{init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

fn main() {
    init_logging();
    let args = ProcessArgs::parse();
    let scenario = Scenario::load(&args.scenario).unwrap_or_else(|e| {
        tracing::error!("{e}");
        std::process::exit(EXIT_BAD_INPUT);
    });
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = RecorderPorts::open(&args.prefix).unwrap_or_else(|e| {
        tracing::error!("{e}");
        std::process::exit(EXIT_FAILURE);
    });
    if let Err(e) = run(&scenario, ports, &args.out, &stop) {
        tracing::error!("{e}");
        std::process::exit(EXIT_FAILURE);
    }
}
