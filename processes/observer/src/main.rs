//! `fairway-observer`: see the crate docs.

use clap::Parser;
use fairway_observer::ports::{run, ObserverPorts};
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
    let observer = fairway_observer::from_scenario(&scenario)
        .unwrap_or_else(|e| fail(EXIT_BAD_INPUT, format!("{}: {e}", args.scenario.display())));
    let rates = observer.error_rates_per_s();
    tracing::info!(
        "observer: gamma sigma = {rates:?} /s, update every {:.3} s, settle {:.1} s, model scale {}",
        observer.period_ns() as f64 * 1e-9,
        observer.settle_ns() as f64 * 1e-9,
        scenario.controller.model_scale
    );
    let stop = fairway_transport::shutdown::stop_flag();
    let ports =
        ObserverPorts::open(&args.prefix).unwrap_or_else(|e| fail(EXIT_FAILURE, e.to_string()));
    if let Err(e) = run(&scenario, observer, ports, &stop) {
        fail(EXIT_FAILURE, e.to_string());
    }
}
