//! `nmpc-stress`: the NMPC at the edges of its envelope ([`fairway_nmpc::stress`]), as one JSON
//! object of failures, iterations and SQP convergence per family and mode.
//!
//! ```text
//! cargo run --release -p fairway-nmpc --bin nmpc-stress -- [--short] [--horizon 60] [--seed 15]
//! ```

use clap::Parser;
use fairway_nmpc::stress::{run, StressConfig};
use fairway_scenario::nmpc::NmpcMode;

/// Stress harness of the NMPC.
#[derive(Debug, Parser)]
struct Args {
    /// The short run (N = 20, 12 instances, 30 samples) unless overridden below.
    #[arg(long)]
    short: bool,
    /// Horizon N.
    #[arg(long)]
    horizon: Option<usize>,
    /// Seed of the instance generator.
    #[arg(long)]
    seed: Option<u64>,
    /// Instances per cold-solve family.
    #[arg(long)]
    instances: Option<usize>,
    /// Samples per closed loop.
    #[arg(long)]
    steps: Option<usize>,
    /// Only this mode (rti or sqp).
    #[arg(long)]
    mode: Option<String>,
    /// Only the families whose name contains this.
    #[arg(long)]
    family: Option<String>,
}

fn main() {
    let a = Args::parse();
    let mut cfg = if a.short {
        StressConfig::short()
    } else {
        StressConfig::full()
    };
    if let Some(n) = a.horizon {
        if n == 0 || n > fairway_types::MAX_HORIZON {
            eprintln!(
                "--horizon: expected 1..={}, found {n}",
                fairway_types::MAX_HORIZON
            );
            std::process::exit(2);
        }
        cfg.horizon = n;
    }
    cfg.seed = a.seed.unwrap_or(cfg.seed);
    cfg.instances = a.instances.unwrap_or(cfg.instances);
    cfg.steps = a.steps.unwrap_or(cfg.steps);
    cfg.only = a.family;
    if let Some(m) = a.mode.as_deref() {
        cfg.modes = match m {
            "rti" => vec![NmpcMode::Rti],
            "sqp" => vec![NmpcMode::Sqp],
            other => {
                eprintln!("--mode: expected rti or sqp, found {other}");
                std::process::exit(2);
            }
        };
    }
    println!("{}", serde_json::to_string(&run(&cfg)).expect("json"));
}
