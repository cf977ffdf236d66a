//! `fairway-scenario-gen`: random encounter scenarios for Monte Carlo runs (see the library's
//! `generate` module for the ranges).

use clap::Parser;
use fairway_experiments::generate::{self, GeneratorConfig};
use std::path::PathBuf;

/// Writes N random encounter scenarios (open water) and an index.csv of their geometry.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Number of scenarios.
    #[arg(long)]
    count: usize,
    /// Seed: the same seed and configuration write the same files.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Generator configuration (TOML; missing keys take the defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Fixed duration of every scenario in seconds (default: until 120 s past the predicted CPA).
    #[arg(long)]
    duration: Option<f64>,
    /// Name prefix of the scenarios.
    #[arg(long, default_value = "mc")]
    prefix: String,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let mut config = match &args.config {
        Some(p) => GeneratorConfig::load(p)?,
        None => GeneratorConfig::default(),
    };
    if args.duration.is_some() {
        config.duration_s = args.duration;
    }
    let cases = generate::generate(&config, args.seed, args.count, &args.prefix)?;
    let files = generate::write_cases(&cases, &args.out)?;
    println!(
        "{}: {} scenarios (seed {}) and index.csv",
        args.out.display(),
        files.len(),
        args.seed
    );
    Ok(())
}
