//! `fairway-baseline`: see the crate docs.

use clap::Parser;
use fairway_baseline::ports::{run, BaselinePorts};
use fairway_baseline::Baseline;
use fairway_scenario::Scenario;
use fairway_transport::cli::{exit_with, init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

/// The common process arguments, and whether to follow the guidance process.
#[derive(Debug, Parser)]
struct Args {
    #[command(flatten)]
    common: ProcessArgs,
    /// Track the guidance process's reference instead of the own LOS.
    #[arg(long)]
    follow_guidance: bool,
}

fn main() {
    init_logging();
    let args = Args::parse();
    let scenario =
        Scenario::load(&args.common.scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let ctl = Baseline::new(&scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = BaselinePorts::open(&args.common.prefix, &scenario, args.follow_guidance)
        .unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    if let Err(e) = run(&scenario, ctl, ports, &stop) {
        exit_with(EXIT_FAILURE, e);
    }
}
