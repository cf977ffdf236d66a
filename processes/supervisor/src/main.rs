//! `fairway-supervisor`: runs one scenario as a set of processes (see the crate docs).

use clap::{Parser, ValueEnum};
use fairway_scenario::faults::FaultConfig;
use fairway_scenario::{ClockMode, ControllerName, Overrides};
use fairway_supervisor::{
    check_scenario, out_dir_for, plan, prepare_out_dir, resolve_scenario, supervise,
};
use fairway_transport::cli::{init_logging, EXIT_BAD_INPUT, EXIT_FAILURE};
use std::path::PathBuf;

/// Runs one Fairway scenario through the multi-process pipeline: plant, tracking, guidance,
/// observer, NMPC, baseline and recorder, each its own process, in one run folder.
#[derive(Debug, Parser)]
#[command(
    version,
    after_help = "Exit status: 0 when the run completed (whatever its metrics), 2 for bad input \
                  (the message names the file, the key and what was expected), 1 when the system \
                  failed (see DIR/logs/), 130 after Ctrl-C (what was recorded is kept). A folder another live \
                  run holds is refused with status 2."
)]
struct Args {
    /// Scenario file (TOML, every key in config/scenarios/README.md).
    #[arg(long)]
    scenario: PathBuf,
    /// Output folder [default: out/<scenario name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Controller in charge, instead of the scenario's `controller.kind`.
    #[arg(long, value_enum)]
    controller: Option<Controller>,
    /// Clock, instead of the scenario's `clock.mode`.
    #[arg(long, value_enum)]
    clock: Option<Clock>,
    /// Realtime only: simulated seconds per wall second, instead of `clock.time_scale`.
    #[arg(long, value_parser = positive_number)]
    time_scale: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Check the scenario (and read its chart) without running it: exit 0 when a run would
    /// start, 2 with the run's message when it would not.
    #[arg(long)]
    check: bool,
    /// Adds a fault to the scenario's `[[faults]]`: `process:kind:at_s[:duration_s]`, e.g.
    /// `guidance:kill:20` or `nmpc:stop:30:3` (repeatable).
    #[arg(long, value_parser = fault_spec)]
    fault: Vec<FaultConfig>,
}

fn fault_spec(s: &str) -> Result<FaultConfig, String> {
    FaultConfig::parse_spec(s)
}

/// `--controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Controller {
    /// The paper's NMPC with the disturbance observer's estimate (the LOS + PID baseline stands
    /// by as its fallback).
    Nmpc,
    /// The same NMPC with d = 0.
    NmpcNoObserver,
    /// LOS + feedback-linearising PID, the paper's baseline (no collision avoidance).
    Pid,
}

impl From<Controller> for ControllerName {
    fn from(c: Controller) -> Self {
        match c {
            Controller::Nmpc => Self::Nmpc,
            Controller::NmpcNoObserver => Self::NmpcNoObserver,
            Controller::Pid => Self::Pid,
        }
    }
}

/// `--clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Clock {
    /// Deterministic: the plant waits for every process each tick (as fast as they go).
    Lockstep,
    /// Every process on its own period against the wall clock, scaled by --time-scale.
    Realtime,
}

impl From<Clock> for ClockMode {
    fn from(c: Clock) -> Self {
        match c {
            Clock::Lockstep => Self::Lockstep,
            Clock::Realtime => Self::Realtime,
        }
    }
}

fn positive_number(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a number > 0, found {s:?}")),
    }
}

fn main() {
    init_logging();
    // Stop handling first: a Ctrl-C during start-up is a stop like any other.
    let stop = fairway_transport::shutdown::stop_flag();
    let args = Args::parse();
    let overrides = Overrides {
        controller: args.controller.map(Into::into),
        clock: args.clock.map(Into::into),
        time_scale: args.time_scale,
        faults: args.fault,
    };
    let scenario = resolve_scenario(&args.scenario, &overrides).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(EXIT_BAD_INPUT);
    });
    if args.check {
        match check_scenario(&scenario) {
            Ok(r) => {
                let chart = r
                    .chart_hazards
                    .map_or_else(String::new, |n| format!(", chart with {n} hazards"));
                println!(
                    "{}: ok (scenario {}, {} s, {} targets{chart})",
                    args.scenario.display(),
                    scenario.name,
                    scenario.duration_s,
                    r.targets
                );
                std::process::exit(0);
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(EXIT_BAD_INPUT);
            }
        }
    }
    let out_dir = out_dir_for(&scenario, args.out.as_deref());
    let plan = plan(&scenario, &out_dir, &fairway_supervisor::fresh_prefix());
    let _lock = prepare_out_dir(&plan, &scenario).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        // A folder another run holds is the caller's choice to change, like bad input.
        let busy = matches!(e, fairway_supervisor::SupervisorError::Busy { .. });
        std::process::exit(if busy { EXIT_BAD_INPUT } else { EXIT_FAILURE });
    });
    eprintln!(
        "fairway: scenario {} ({} s, {}, controller {}) -> {}",
        scenario.name,
        scenario.duration_s,
        scenario.clock.mode,
        scenario.controller.kind.as_str(),
        out_dir.display()
    );
    let bin_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(|d| d.to_path_buf()))
        .unwrap_or_else(|| PathBuf::from("."));
    let record = supervise(&plan, &scenario, &bin_dir, !args.quiet, &stop);
    eprintln!("{}", record.message(&out_dir));
    std::process::exit(record.exit_code());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_names_are_the_scenario_names() {
        for c in Controller::value_variants() {
            let name = c.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(ControllerName::parse(&name), Some(ControllerName::from(*c)));
        }
        assert_eq!(
            Controller::value_variants().len(),
            ControllerName::NAMES.len()
        );
        for c in Clock::value_variants() {
            let name = c.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(name, ClockMode::from(*c).to_string());
        }
    }

    #[test]
    fn flags_parse_and_bad_values_are_refused() {
        let a = Args::try_parse_from([
            "fairway-supervisor",
            "--scenario",
            "s.toml",
            "--controller",
            "nmpc-no-observer",
            "--clock",
            "realtime",
            "--time-scale",
            "4",
        ])
        .unwrap();
        assert_eq!(a.controller, Some(Controller::NmpcNoObserver));
        assert_eq!(a.clock, Some(Clock::Realtime));
        assert_eq!(a.time_scale, Some(4.0));
        for bad in [
            ["--controller", "autopilot"],
            ["--clock", "sometimes"],
            ["--time-scale", "0"],
        ] {
            let e = Args::try_parse_from(
                ["fairway-supervisor", "--scenario", "s.toml"]
                    .into_iter()
                    .chain(bad),
            )
            .unwrap_err();
            // clap exits 2 for usage errors: the bad-input code.
            assert_eq!(e.exit_code(), EXIT_BAD_INPUT, "{bad:?}");
            assert!(e.to_string().contains(bad[0]), "{e}");
        }
    }
}
