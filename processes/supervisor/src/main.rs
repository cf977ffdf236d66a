//! `fairway-supervisor`: runs one scenario as a set of processes (see the crate docs).

use clap::Parser;
use fairway_scenario::{ClockMode, ControllerName, Overrides, Scenario};
use fairway_supervisor::{
    clean_shared_memory, execute, plan, prepare_out_dir, progress::ProgressBar, HeartbeatWatch,
    RunOutcome,
};
use fairway_transport::cli::{init_logging, EXIT_BAD_INPUT, EXIT_FAILURE};
use fairway_transport::{Bus, Sub};
use fairway_types::{services, ClockTick, Heartbeat, ProcessRole};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Runs one Fairway scenario through the multi-process pipeline.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Scenario file (TOML, see config/scenarios/README.md).
    #[arg(long)]
    scenario: PathBuf,
    /// Output folder (default: out/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Controller in charge: overrides the scenario's `controller.kind`.
    #[arg(long)]
    controller: Option<String>,
    /// Clock mode: lockstep or realtime.
    #[arg(long)]
    clock: Option<String>,
    /// Realtime only: simulated seconds per wall second.
    #[arg(long)]
    time_scale: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// A process silent this long is reported (it may be hung: alive, but not working).
const HEARTBEAT_TIMEOUT: Duration = Duration::from_secs(5);

fn bad_input(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(EXIT_BAD_INPUT);
}

fn main() {
    init_logging();
    let args = Args::parse();
    let controller = args.controller.as_deref().map(|c| {
        ControllerName::parse(c).unwrap_or_else(|| {
            bad_input(&format!(
                "--controller: expected one of {:?}, found {c:?}",
                ControllerName::NAMES
            ))
        })
    });
    let clock = args.clock.as_deref().map(|c| match c {
        "lockstep" => ClockMode::Lockstep,
        "realtime" => ClockMode::Realtime,
        _ => bad_input(&format!(
            "--clock: expected lockstep or realtime, found {c:?}"
        )),
    });
    if let Some(s) = args.time_scale {
        if !(s.is_finite() && s > 0.0) {
            bad_input(&format!("--time-scale: expected a number > 0, found {s}"));
        }
    }
    let mut scenario = Scenario::load(&args.scenario).unwrap_or_else(|e| bad_input(&e.to_string()));
    scenario.apply(&Overrides {
        controller,
        clock,
        time_scale: args.time_scale,
    });
    if let Err(e) = scenario.validate(&args.scenario) {
        bad_input(&e.to_string());
    }
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    let out_dir = std::path::absolute(&out_dir).unwrap_or(out_dir);
    let bin_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(|d| d.to_path_buf()))
        .unwrap_or_else(|| PathBuf::from("."));

    let prefix = fairway_supervisor::fresh_prefix();
    let plan = plan(&scenario, &out_dir, &prefix);
    if let Err(e) = prepare_out_dir(&plan, &scenario) {
        eprintln!("error: {e}");
        std::process::exit(EXIT_FAILURE);
    }
    let stop = fairway_transport::shutdown::stop_flag();
    eprintln!(
        "fairway: scenario {} ({} s, {}, controller {}) -> {}",
        scenario.name,
        scenario.duration_s,
        scenario.clock.mode,
        scenario.controller.kind.as_str(),
        out_dir.display()
    );

    let started = Instant::now();
    let outcome = {
        // The supervisor's own node lives only while the run does, so clean-up can check that
        // nothing of the prefix is left.
        let bus = Bus::new(ProcessRole::Supervisor, &prefix);
        let mut clock: Option<Sub<ClockTick>> = match &bus {
            Ok(b) => b.subscriber(services::CLOCK, 1).ok(),
            Err(e) => {
                tracing::warn!("no progress display: {e}");
                None
            }
        };
        let mut health: Option<Sub<Heartbeat>> = bus.as_ref().ok().and_then(|b| {
            b.subscriber(services::HEALTH, services::RECORDER_BUFFER)
                .ok()
        });
        let mut watch = HeartbeatWatch::default();
        let mut bar = ProgressBar::new(scenario.duration_s, !args.quiet);
        let result = execute(&plan, &bin_dir, &stop, || {
            match clock.as_mut() {
                Some(c) => {
                    c.wait(Duration::from_millis(100));
                    if let Ok(Some((_, t))) = c.latest() {
                        bar.update(t.sim_time_ns as f64 * 1e-9);
                    }
                }
                None => std::thread::sleep(Duration::from_millis(100)),
            };
            if let Some(h) = health.as_mut() {
                let now = Instant::now();
                let _ = h.drain(|_, beat| watch.beat(beat.role, now));
                for role in watch.newly_silent(now, HEARTBEAT_TIMEOUT) {
                    tracing::warn!(
                        "{} has sent no heartbeat for {HEARTBEAT_TIMEOUT:?}",
                        role.name()
                    );
                }
            }
        });
        bar.finish();
        result
    };
    let left = clean_shared_memory(&prefix);
    if !left.is_empty() {
        tracing::error!("could not remove {left:?}");
    }
    let outcome_text = match &outcome {
        Ok(RunOutcome::Completed) => "completed".to_string(),
        Ok(RunOutcome::Interrupted) => "interrupted".to_string(),
        Ok(RunOutcome::Failed(why)) => format!("failed: {why}"),
        Err(e) => format!("failed: {e}"),
    };
    let record = serde_json::json!({
        "prefix": prefix,
        "outcome": outcome_text,
        "wall_time_s": started.elapsed().as_secs_f64(),
        "shared_memory_left": left.len(),
    });
    let record = serde_json::to_string_pretty(&record).unwrap_or_default() + "\n";
    if let Err(e) = std::fs::write(out_dir.join("run.json"), record) {
        tracing::warn!("cannot write run.json: {e}");
    }
    match outcome {
        Ok(RunOutcome::Completed) => {
            eprintln!(
                "fairway: done in {:.1} s wall; summary: {}",
                started.elapsed().as_secs_f64(),
                out_dir.join("summary.json").display()
            );
        }
        Ok(RunOutcome::Interrupted) => {
            eprintln!(
                "fairway: interrupted; partial outputs in {}",
                out_dir.display()
            );
            std::process::exit(130);
        }
        Ok(RunOutcome::Failed(why)) => {
            eprintln!(
                "fairway: run failed: {why}; logs in {}",
                out_dir.join("logs").display()
            );
            std::process::exit(EXIT_FAILURE);
        }
        Err(e) => {
            eprintln!("fairway: {e}");
            std::process::exit(EXIT_FAILURE);
        }
    }
}
