//! `fairway-guidance`: see the crate docs.

use clap::Parser;
use fairway_guidance::ports::{run, GuidanceNode, GuidancePorts};
use fairway_scenario::Scenario;
use fairway_transport::cli::{exit_with, init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

fn main() {
    init_logging();
    let args = ProcessArgs::parse();
    let scenario = Scenario::load(&args.scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let node = GuidanceNode::new(&scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let stop = fairway_transport::shutdown::stop_flag();
    let ports =
        GuidancePorts::open(&args.prefix, &scenario).unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    if let Err(e) = run(&scenario, node, ports, &stop) {
        exit_with(EXIT_FAILURE, e);
    }
}
