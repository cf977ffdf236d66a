//! `fairway-baseline`: see the crate docs.

use clap::Parser;
use fairway_baseline::ports::{run, BaselinePorts};
use fairway_baseline::Baseline;
use fairway_scenario::Scenario;
use fairway_transport::cli::{init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

fn main() {
    init_logging();
    let args = ProcessArgs::parse();
    let fail = |code: i32, msg: String| -> ! {
        tracing::error!("{msg}");
        std::process::exit(code);
    };
    let scenario =
        Scenario::load(&args.scenario).unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    let ctl = Baseline::new(&scenario).unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = BaselinePorts::open(&args.prefix, args.in_charge)
        .unwrap_or_else(|e| fail(EXIT_FAILURE, e.to_string()));
    if let Err(e) = run(&scenario, ctl, ports, &stop) {
        fail(EXIT_FAILURE, e.to_string());
    }
}
