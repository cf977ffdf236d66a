//! `fairway-batch`: the helpers of `scripts/batch.sh`: which scenario files a shard runs, and the
//! merge of run summaries into one table.

use anyhow::Context;
use clap::{Parser, Subcommand};
use fairway_experiments::{runs, shard, table};
use std::path::PathBuf;

/// Shard selection and summary merging for batch runs.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Prints the scenario files (`*.toml`, sorted by name) of a shard, one a line.
    Select {
        /// Folder of scenario files.
        dir: PathBuf,
        /// `I/N`: 0-based shard I of N takes the files whose sorted index k has k % N == I.
        #[arg(long, default_value = "0/1")]
        shard: shard::Shard,
    },
    /// Merges the summaries of every run folder under the roots into OUT/summary.csv and
    /// OUT/summary.md (failed runs are rows with their status).
    Merge {
        /// Run folders, folders of run folders, or batch output folders (with runs/).
        #[arg(required = true)]
        roots: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Exit with status 1 (after writing the tables) when a run failed, is incomplete or has
        /// no summary.
        #[arg(long)]
        check: bool,
    },
}

fn main() -> anyhow::Result<()> {
    match Args::parse().command {
        Command::Select { dir, shard } => {
            let files = shard::scenario_files(&dir).map_err(anyhow::Error::msg)?;
            for f in shard.select(&files) {
                println!("{}", f.display());
            }
        }
        Command::Merge { roots, out, check } => {
            let records = runs::discover(&roots)?;
            let header = table::merged_header();
            let rows = table::merged_rows(&records);
            std::fs::create_dir_all(&out)
                .with_context(|| format!("{}: cannot create", out.display()))?;
            let csv = out.join("summary.csv");
            std::fs::write(&csv, table::to_csv(&header, &rows))
                .with_context(|| format!("{}: cannot write", csv.display()))?;
            let counts = table::outcome_counts(&records);
            let md = out.join("summary.md");
            let text = format!(
                "# Batch summary\n\n{counts}.\n\n{}",
                table::to_markdown(&header, &rows)
            );
            std::fs::write(&md, text).with_context(|| format!("{}: cannot write", md.display()))?;
            println!("{} and {}: {counts}", csv.display(), md.display());
            if check && records.iter().any(|r| r.status_text() != "ok") {
                std::process::exit(1);
            }
        }
    }
    Ok(())
}
