//! `fairway-chart-clip`: clips a chart in seacharts' layout to the box its scenarios need (or a
//! box given), writing the same layout and a `clip.json` of what was done. The shipped
//! `config/charts/alesund-kartverket/` was made with (from the repository root):
//!
//! ```sh
//! cargo run --release -p fairway-experiments --bin fairway-chart-clip -- \
//!     --chart ../shared/data/charts/alesund-kartverket --out config/charts/alesund-kartverket \
//!     $(grep -l 'charts/alesund-kartverket' config/scenarios/*.toml | sed 's/^/--scenario /')
//! ```

use anyhow::Context;
use clap::Parser;
use fairway_charts::Bounds;
use fairway_experiments::chart_clip::{self, ClipError, DEFAULT_MARGIN_M};
use std::path::PathBuf;

/// Clips a seacharts chart (land, shore, seabedNm shapefiles) to a box.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// The source chart folder.
    #[arg(long)]
    chart: PathBuf,
    /// Output folder (created; existing layers are overwritten).
    #[arg(long)]
    out: PathBuf,
    /// Scenario files whose starts and waypoints the box must hold (repeatable).
    #[arg(long = "scenario", required_unless_present = "bbox")]
    scenarios: Vec<PathBuf>,
    /// Margin around the scenarios' points, metres; must exceed their grounding lookup radius.
    #[arg(long, default_value_t = DEFAULT_MARGIN_M)]
    margin_m: f64,
    /// An explicit box instead: MIN_NORTH,MIN_EAST,MAX_NORTH,MAX_EAST in metres of the chart's frame.
    #[arg(long = "box", value_name = "N0,E0,N1,E1", conflicts_with = "scenarios")]
    bbox: Option<String>,
}

fn parse_box(text: &str) -> anyhow::Result<Bounds> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--box {text}: expected four numbers"))?;
    let [n0, e0, n1, e1] = v[..] else {
        anyhow::bail!("--box {text}: expected MIN_NORTH,MIN_EAST,MAX_NORTH,MAX_EAST");
    };
    anyhow::ensure!(n0 < n1 && e0 < e1, "--box {text}: expected MIN < MAX");
    Ok(Bounds {
        min_north_m: n0,
        min_east_m: e0,
        max_north_m: n1,
        max_east_m: e1,
    })
}

fn main() {
    let args = Args::parse();
    let result = (|| -> anyhow::Result<()> {
        let bounds = match &args.bbox {
            Some(b) => parse_box(b)?,
            None => chart_clip::scenario_box(&args.scenarios, args.margin_m)?,
        };
        let mut report = chart_clip::clip_seacharts(&args.chart, &args.out, bounds)?;
        if args.bbox.is_none() {
            report.margin_m = Some(args.margin_m);
            report.scenarios = chart_clip::file_names(&args.scenarios);
        }
        chart_clip::write_report(&args.out, &report)?;
        eprintln!(
            "fairway-chart-clip: {} layers, box N {}..{} E {}..{} -> {}",
            report.layers.len(),
            report.clipped.min_north_m,
            report.clipped.max_north_m,
            report.clipped.min_east_m,
            report.clipped.max_east_m,
            args.out.display()
        );
        Ok(())
    })();
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        // a file that cannot be read or written is a failure; anything else is bad input
        let io = matches!(e.downcast_ref::<ClipError>(), Some(ClipError::Io { .. }));
        std::process::exit(if io { 1 } else { 2 });
    }
}
