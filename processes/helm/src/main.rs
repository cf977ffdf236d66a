//! `fairway-helm`: see the crate docs.
//!
//! `fairway-helm --scenario S --prefix P [--no-nmpc]`

use clap::Parser;
use fairway_helm::ports::{run, HelmPorts};
use fairway_helm::Helm;
use fairway_scenario::Scenario;
use fairway_transport::cli::{exit_with, init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};

/// The common process arguments, and whether the run has an NMPC.
#[derive(Debug, Parser)]
struct Args {
    #[command(flatten)]
    common: ProcessArgs,
    /// The run has no NMPC: the baseline is the controller.
    #[arg(long)]
    no_nmpc: bool,
}

fn main() {
    init_logging();
    let args = Args::parse();
    let scenario =
        Scenario::load(&args.common.scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let helm = Helm::from_scenario(&scenario, !args.no_nmpc);
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = HelmPorts::open(&args.common.prefix, &scenario, !args.no_nmpc)
        .unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    if let Err(e) = run(&scenario, helm, ports, &stop) {
        exit_with(EXIT_FAILURE, e);
    }
}
