//! `fairway-plant`: see the crate docs.

use clap::Parser;
use fairway_plant::ports::{run, PlantPorts};
use fairway_plant::PlantSim;
use fairway_scenario::Scenario;
use fairway_transport::cli::{init_logging, ProcessArgs, EXIT_BAD_INPUT, EXIT_FAILURE};
use fairway_types::ProcessRole;

fn main() {
    init_logging();
    let args = ProcessArgs::parse();
    let fail = |code: i32, msg: String| -> ! {
        tracing::error!("{msg}");
        std::process::exit(code);
    };
    let scenario =
        Scenario::load(&args.scenario).unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    let participants = args
        .participants
        .iter()
        .map(|name| {
            ProcessRole::ALL
                .into_iter()
                .find(|r| r.name() == name)
                .unwrap_or_else(|| {
                    fail(
                        EXIT_BAD_INPUT,
                        format!("--participants: unknown role {name:?}"),
                    )
                })
        })
        .collect();
    let sim = PlantSim::new(&scenario).unwrap_or_else(|e| fail(EXIT_BAD_INPUT, e.to_string()));
    let stop = fairway_transport::shutdown::stop_flag();
    let ports =
        PlantPorts::open(&args.prefix).unwrap_or_else(|e| fail(EXIT_FAILURE, e.to_string()));
    if let Err(e) = run(&scenario, sim, ports, participants, &stop) {
        fail(EXIT_FAILURE, e.to_string());
    }
}
