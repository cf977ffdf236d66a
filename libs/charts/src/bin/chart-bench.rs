//! Chart benchmark: hazard index build time and query time percentiles on real charts.
//!
//! ```text
//! cargo run --release -p fairway-charts --bin chart-bench -- --json
//! cargo run --release -p fairway-charts --features gdal --bin chart-bench -- --json
//! chart-bench [--json] [--chart PATH]... [--queries N] [--builds N] [--draft M] [--ukc M] [--seed S]
//! ```
//!
//! `--chart` takes what a scenario's `[chart] path` takes, and also an S-57 cell's folder (the
//! one `.000` base cell in it, with its updates beside it). Without `--chart` it runs the Ålesund seacharts layers (and, with the `gdal` feature, NOAA's
//! US5WA22M) from `../shared/data` beside the checkout. Queries go to points drawn uniformly
//! in the chart's bounds (water and land alike), each timed on its own.

use std::hint::black_box;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use fairway_charts::{Chart, ChartOptions};
use serde_json::{json, Value};

const USAGE: &str = "\
usage: chart-bench [--json] [--chart PATH]... [--queries N] [--builds N] [--draft M] [--ukc M] [--seed S]
  --chart PATH   a chart file or folder: seacharts folder, .geojson, S-57 .000 or the cell's
                 folder, .gdb (repeatable; default: the charts in ../shared/data)
  --json         JSON on stdout
  --queries N    query points per chart (default 100000)
  --builds N     index builds (default 5)
  --draft M      draft (default 0.5 m); --ukc M under-keel clearance (default 0.5 m)
  --seed S       seed of the query points (default 1)";

/// What the command line asks for: a benchmark, or the usage text.
enum Parsed {
    Run(Args),
    Help,
}

struct Args {
    json: bool,
    charts: Vec<PathBuf>,
    queries: usize,
    builds: usize,
    draft_m: f64,
    ukc_m: f64,
    seed: u64,
}

fn parse_args() -> Result<Parsed, String> {
    let mut a = Args {
        json: false,
        charts: Vec::new(),
        queries: 100_000,
        builds: 5,
        draft_m: 0.5,
        ukc_m: 0.5,
        seed: 1,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut val = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--json" => a.json = true,
            "--chart" => a
                .charts
                .push(cell_of_folder(PathBuf::from(val("--chart")?))?),
            "--queries" => {
                a.queries = val("--queries")?
                    .parse()
                    .map_err(|e| format!("--queries: {e}"))?
            }
            "--builds" => {
                a.builds = val("--builds")?
                    .parse()
                    .map_err(|e| format!("--builds: {e}"))?
            }
            "--draft" => {
                a.draft_m = val("--draft")?
                    .parse()
                    .map_err(|e| format!("--draft: {e}"))?
            }
            "--ukc" => a.ukc_m = val("--ukc")?.parse().map_err(|e| format!("--ukc: {e}"))?,
            "--seed" => a.seed = val("--seed")?.parse().map_err(|e| format!("--seed: {e}"))?,
            "-h" | "--help" => return Ok(Parsed::Help),
            other => return Err(format!("unknown argument `{other}` (try --help)")),
        }
    }
    if a.queries == 0 || a.builds == 0 {
        return Err("--queries and --builds must be at least 1".into());
    }
    Ok(Parsed::Run(a))
}

/// An S-57 cell's folder stands for its one base cell (`*.000`); anything else as given.
fn cell_of_folder(path: PathBuf) -> Result<PathBuf, String> {
    if !path.is_dir() || fairway_charts::ChartFormat::detect(&path).is_some() {
        return Ok(path);
    }
    let entries = std::fs::read_dir(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut cells: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("000")))
        .collect();
    match cells.len() {
        1 => Ok(cells.remove(0)),
        0 => Err(format!(
            "{}: a folder that is no seacharts export, file geodatabase or S-57 cell (no .000 in it)",
            path.display()
        )),
        n => Err(format!(
            "{}: {n} S-57 base cells (.000) in the folder; name one with --chart",
            path.display()
        )),
    }
}

/// SplitMix64: enough randomness for query points, no dependency.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn percentiles(mut ns: Vec<u64>) -> Value {
    ns.sort_unstable();
    let at = |q: f64| ns[((ns.len() - 1) as f64 * q).round() as usize];
    let mean = ns.iter().sum::<u64>() as f64 / ns.len() as f64;
    json!({
        "p50": at(0.5), "p90": at(0.9), "p99": at(0.99), "max": ns[ns.len() - 1],
        "mean": (mean * 10.0).round() / 10.0,
    })
}

fn bench_chart(path: &PathBuf, a: &Args) -> Result<Value, String> {
    let options = ChartOptions {
        draft_m: a.draft_m,
        under_keel_clearance_m: a.ukc_m,
        ..ChartOptions::default()
    };
    let t = Instant::now();
    let chart = Chart::load(path, &options).map_err(|e| e.to_string())?;
    let load_ms = t.elapsed().as_secs_f64() * 1e3;

    let mut build_ms = Vec::new();
    let mut hazards = None;
    for _ in 0..a.builds {
        let t = Instant::now();
        let h = chart.hazards();
        build_ms.push(t.elapsed().as_secs_f64() * 1e3);
        hazards = Some(black_box(h));
    }
    let hazards = hazards.expect("builds >= 1");
    build_ms.sort_by(f64::total_cmp);

    let b = chart.bounds();
    let mut rng = Rng(a.seed);
    let pts: Vec<[f64; 2]> = (0..a.queries)
        .map(|_| {
            [
                b.min_north_m + rng.next_f64() * b.height_m(),
                b.min_east_m + rng.next_f64() * b.width_m(),
            ]
        })
        .collect();
    let mut closest_ns = Vec::with_capacity(pts.len());
    let mut distance_sum_m = 0.0;
    for p in &pts {
        let t = Instant::now();
        let r = black_box(hazards.closest(black_box(*p)));
        closest_ns.push(t.elapsed().as_nanos() as u64);
        distance_sum_m += r.map_or(0.0, |r| r.0);
    }
    let mut contains_ns = Vec::with_capacity(pts.len());
    let mut aground = 0usize;
    for p in &pts {
        let t = Instant::now();
        let inside = black_box(hazards.contains(black_box(*p)));
        contains_ns.push(t.elapsed().as_nanos() as u64);
        aground += usize::from(inside);
    }
    let (k, radius_m) = (8, 500.0);
    let mut buf = Vec::with_capacity(k);
    let mut k_ns = Vec::with_capacity(pts.len());
    for p in &pts {
        let t = Instant::now();
        hazards.k_closest_within_into(black_box(*p), k, radius_m, &mut buf);
        black_box(&buf);
        k_ns.push(t.elapsed().as_nanos() as u64);
    }
    Ok(json!({
        "chart": path.canonicalize().unwrap_or_else(|_| path.clone()).display().to_string(),
        "format": format!("{:?}", chart.format()),
        "frame": chart.frame().to_string(),
        "safety_depth_m": options.safety_depth_m(),
        "load_ms": (load_ms * 100.0).round() / 100.0,
        "build_ms": {
            "min": (build_ms[0] * 100.0).round() / 100.0,
            "median": (build_ms[build_ms.len() / 2] * 100.0).round() / 100.0,
            "runs": build_ms.len(),
        },
        "index": hazards.stats(),
        "queries": pts.len(),
        "aground_fraction": aground as f64 / pts.len() as f64,
        "mean_closest_distance_m": (distance_sum_m / pts.len() as f64 * 10.0).round() / 10.0,
        "closest_ns": percentiles(closest_ns),
        "contains_ns": percentiles(contains_ns),
        "k_closest_within_ns": { "k": k, "radius_m": radius_m, "ns": percentiles(k_ns) },
    }))
}

fn default_charts() -> Vec<PathBuf> {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/charts");
    let mut v = vec![data.join("alesund-kartverket")];
    if cfg!(feature = "gdal") {
        v.push(data.join("noaa-US5WA22M/US5WA22M.000"));
    }
    v
}

fn main() -> ExitCode {
    let a = match parse_args() {
        Ok(Parsed::Run(a)) => a,
        Ok(Parsed::Help) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("chart-bench: {e}");
            return ExitCode::from(2);
        }
    };
    let explicit = !a.charts.is_empty();
    let charts = if explicit {
        a.charts.clone()
    } else {
        default_charts()
    };
    let mut results = Vec::new();
    for c in &charts {
        if !explicit && !c.exists() {
            eprintln!("chart-bench: skipping {}: not there", c.display());
            continue;
        }
        match bench_chart(c, &a) {
            Ok(r) => {
                if !a.json {
                    println!(
                        "{}: build {} ms (median), closest p50 {} ns p99 {} ns, contains p50 {} ns p99 {} ns",
                        r["chart"].as_str().unwrap_or_default(),
                        r["build_ms"]["median"],
                        r["closest_ns"]["p50"],
                        r["closest_ns"]["p99"],
                        r["contains_ns"]["p50"],
                        r["contains_ns"]["p99"],
                    );
                }
                results.push(r);
            }
            Err(e) => {
                eprintln!("chart-bench: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if a.json {
        let out = json!({
            "targets": { "query_ns": 10_000, "build_ms": 100 },
            "charts": results,
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    }
    ExitCode::SUCCESS
}
