//! `fairway-plant`: see the crate docs.

use clap::Parser;
use fairway_plant::ports::{run, PlantPorts};
use fairway_plant::PlantSim;
use fairway_scenario::Scenario;
use fairway_transport::cli::{exit_with, init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};
use fairway_types::ProcessRole;

fn main() {
    init_logging();
    let args = ProcessArgs::parse();
    let scenario = Scenario::load(&args.scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let participants = args
        .participants
        .iter()
        .map(|name| {
            ProcessRole::ALL
                .into_iter()
                .find(|r| r.name() == name)
                .unwrap_or_else(|| {
                    exit_with(
                        EXIT_BAD_INPUT,
                        format!("--participants: unknown role {name:?}"),
                    )
                })
        })
        .collect();
    let sim = PlantSim::new(&scenario).unwrap_or_else(|e| exit_with(EXIT_BAD_INPUT, e));
    let stop = fairway_transport::shutdown::stop_flag();
    let ports = PlantPorts::open(&args.prefix).unwrap_or_else(|e| exit_with(EXIT_FAILURE, e));
    if let Err(e) = run(&scenario, sim, ports, participants, &stop) {
        exit_with(EXIT_FAILURE, e);
    }
}
