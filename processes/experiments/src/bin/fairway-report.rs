//! `fairway-report`: writes `report.md` and its figures from a folder of finished runs.

use anyhow::Context;
use clap::Parser;
use fairway_experiments::{report, runs};
use std::path::PathBuf;

/// Writes the experiment report (metrics table, the paper's figures and claims) from runs.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Folder holding one sub-folder per run (each with summary.json, scenario.toml, run.mcap).
    #[arg(long)]
    runs: PathBuf,
    /// Plan of the runs that were meant to exist (`name<TAB>scenario<TAB>controller` a line):
    /// a planned run without a folder is reported as missing. Without it every run folder found
    /// is used.
    #[arg(long)]
    plan: Option<PathBuf>,
    /// Output folder: report.md and figures/.
    #[arg(long)]
    out: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let records = match &args.plan {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("{}: cannot read", p.display()))?;
            let plan = runs::parse_plan(&text, p)?;
            runs::read_planned(&args.runs, &plan)
        }
        None => runs::discover(std::slice::from_ref(&args.runs))?,
    };
    let outcome = report::write(records, &args.out)?;
    println!(
        "{}: {} runs ({} with a summary); claims: {} FAIL, {} UNCHECKED",
        outcome.report.display(),
        outcome.runs.0,
        outcome.runs.1,
        outcome.claims.0,
        outcome.claims.1
    );
    Ok(())
}
