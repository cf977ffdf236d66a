//! `tracking-eval`: the tracker against the truth, offline (no IPC, no processes).
//!
//! For each scenario and each sensor set (radar + AIS, radar only, AIS only) it runs the plant
//! (`fairway_plant::PlantSim`, with its radar and AIS models) with the own ship on its path under
//! LOS + PID (no collision avoidance: the point is the tracker, not the manoeuvre), feeds every
//! scan and report to the tracker as the process would, and at every publication (`[tracking]
//! rate_hz`) compares the track of each target (by MMSI, else the nearest confirmed one within
//! 100 m) with its true state. It reports position and velocity errors (RMSE, p50, p95; nearest rank) per
//! target and pooled, the time from first being in a sensor's range to a confirmed track, and
//! the wall time of the tracker's updates; then the AIS decoder's throughput on the real logs
//! in `../shared/data/ais`.
//!
//! ```sh
//! cargo run --release -p fairway-experiments --bin tracking-eval -- --json
//! cargo run --release -p fairway-experiments --bin tracking-eval -- --scenario my.toml
//! ```

use clap::Parser;
use fairway_charts::UtmZone;
use fairway_model::params::VesselParams;
use fairway_model::pid::FlshController;
use fairway_plant::PlantSim;
use fairway_runfiles::stats::{nearest_rank, sorted_finite};
use fairway_scenario::{convert, Scenario};
use fairway_tracking::nmea::AisDecoder;
use fairway_tracking::tracker::{Tracker, TrackerParams};
use fairway_tracking::TrackingNode;
use fairway_types::{ControlCommand, ControllerKind, Track, TrackStatus};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Parser)]
struct Args {
    /// Scenario files (default: the crossing give-way and head-on scenarios).
    #[arg(long)]
    scenario: Vec<PathBuf>,
    /// Folder of the NMEA logs (default: ../shared/data/ais beside the checkout).
    #[arg(long)]
    ais_dir: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Override `[tracking] process_noise_q` of every scenario (tuning sweeps).
    #[arg(long)]
    process_noise_q: Option<f64>,
}

#[derive(Debug, Default, Serialize)]
struct Percentiles {
    n: usize,
    rmse: f64,
    p50: f64,
    p95: f64,
    max: f64,
}

/// RMS and nearest-rank percentiles (the summary's definition, `fairway_runfiles::stats`).
fn percentiles(v: Vec<f64>) -> Percentiles {
    let v = sorted_finite(v);
    if v.is_empty() {
        return Percentiles::default();
    }
    let at = |q: f64| nearest_rank(&v, q).unwrap_or(0.0);
    Percentiles {
        n: v.len(),
        rmse: (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt(),
        p50: at(0.5),
        p95: at(0.95),
        max: at(1.0),
    }
}

#[derive(Debug, Serialize)]
struct TargetResult {
    id: u32,
    first_in_range_s: Option<f64>,
    confirmed_at_s: Option<f64>,
    time_to_confirm_s: Option<f64>,
    position_error_m: Percentiles,
    velocity_error_mps: Percentiles,
    /// When the largest position error happened \[s\].
    worst_at_s: Option<f64>,
    /// Publications after confirmation, with the target in a sensor's range, without a track
    /// of it.
    missing: usize,
}

#[derive(Debug, Serialize)]
struct RunResult {
    scenario: String,
    sensors: &'static str,
    sim_time_s: f64,
    targets: Vec<TargetResult>,
    position_error_m: Percentiles,
    velocity_error_mps: Percentiles,
    /// Most tracks alive at once, and tracks started in the run.
    max_tracks: usize,
    tracks_started: u64,
    tracker: fairway_tracking::tracker::TrackerStats,
    /// Wall time per radar scan, per AIS sample and per publication \[us\].
    radar_update_us: Percentiles,
    ais_update_us: Percentiles,
    /// Per publication: track management and the track list, plus the grounding query when
    /// the scenario has a chart.
    publish_us: Percentiles,
    /// With a chart: loading it and indexing its hazards \[s\], and the grounding queries alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    chart: Option<ChartResult>,
}

#[derive(Debug, Serialize)]
struct ChartResult {
    load_and_index_s: f64,
    query_us: Percentiles,
    /// Of which the point-in-polygon test alone.
    contains_us: Percentiles,
    /// Points per query (p50 / max).
    points_p50: f64,
    points_max: f64,
}

#[derive(Debug, Serialize)]
struct DecodeResult {
    log: String,
    lines: u64,
    sentences: u64,
    positions: u64,
    malformed: u64,
    repeats: u32,
    lines_per_s: f64,
    megabytes_per_s: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    runs: Vec<RunResult>,
    ais_decode: Vec<DecodeResult>,
}

fn us(samples: &[u64]) -> Percentiles {
    let mut p = percentiles(samples.iter().map(|ns| *ns as f64 * 1e-3).collect());
    p.rmse = 0.0; // an RMS of durations means nothing
    p
}

/// The track of target `id` at `truth`, as guidance would see it (confirmed or coasting): by
/// MMSI, else the most recently updated radar-only track within 100 m (nearest on a tie).
fn track_of(tracks: &[Track], id: u32, truth: [f64; 2]) -> Option<Track> {
    let usable = |t: &&Track| t.status != TrackStatus::Tentative as u32;
    tracks
        .iter()
        .filter(usable)
        .find(|t| t.mmsi == id)
        .or_else(|| {
            tracks
                .iter()
                .filter(usable)
                .filter(|t| t.mmsi == 0)
                .map(|t| ((t.north_m - truth[0]).hypot(t.east_m - truth[1]), t))
                .filter(|(d, _)| *d < 100.0)
                .min_by(|a, b| {
                    a.1.since_update_s
                        .total_cmp(&b.1.since_update_s)
                        .then(a.0.total_cmp(&b.0))
                })
                .map(|(_, t)| t)
        })
        .copied()
}

fn run(path: &Path, base: &Scenario, sensors: &'static str) -> Result<RunResult, String> {
    let mut s = base.clone();
    s.radar.enabled = sensors.contains("radar");
    s.ais.enabled = sensors.contains("ais");
    let mut sim = PlantSim::new(&s).map_err(|e| e.to_string())?;
    let (_, mut los) = convert::own_ship(&s).map_err(|e| e.to_string())?;
    let mut pid = FlshController::new(convert::flsh_gains(&s.controller.pid));
    let params = VesselParams::telemetron();
    let load = Instant::now();
    let grounding = convert::chart_hazards(&s)
        .map_err(|e| e.to_string())?
        .map(|h| {
            fairway_tracking::grounding::GroundingLookup::new(
                h,
                s.tracking.grounding_radius_m,
                s.tracking.grounding_points,
            )
        });
    let load_s = load.elapsed().as_secs_f64();
    let has_chart = grounding.is_some();
    let mut query_ns = Vec::new();
    let mut contains_ns = Vec::new();
    let mut points = Vec::new();
    let mut node = TrackingNode::with_parts(
        Tracker::new(TrackerParams::from(&s.tracking)),
        grounding,
        s.tracking.rate_hz,
    );
    let dt = s.plant_dt_s();
    let last_tick = (s.duration_s / dt).round() as u64;
    let n = sim.targets().len();
    let mut pos_err: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut vel_err: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut first_in_range: Vec<Option<f64>> = vec![None; n];
    let mut confirmed_at: Vec<Option<f64>> = vec![None; n];
    let mut missing = vec![0usize; n];
    let mut worst: Vec<(f64, Option<f64>)> = vec![(0.0, None); n];
    let (mut radar_ns, mut ais_ns, mut publish_ns) = (Vec::new(), Vec::new(), Vec::new());
    let mut max_tracks = 0;
    let range = |enabled: bool, r: f64| if enabled { r } else { 0.0 };
    let sensor_range =
        range(s.radar.enabled, s.radar.range_m).max(range(s.ais.enabled, s.ais.range_m));
    for _ in 0..last_tick {
        let out = sim.outputs();
        let t_ns = sim.sim_time_ns();
        let t_s = t_ns as f64 * 1e-9;
        if let Some(scan) = &out.radar {
            let c = Instant::now();
            node.radar(t_ns, scan);
            radar_ns.push(c.elapsed().as_nanos() as u64);
        }
        if let Some(r) = &out.ais {
            let c = Instant::now();
            node.ais(r);
            ais_ns.push(c.elapsed().as_nanos() as u64);
        }
        let own = [out.measured.north_m, out.measured.east_m];
        if node.due(t_ns) {
            let c = Instant::now();
            let (list, hazards) = node.publish(t_ns, own);
            publish_ns.push(c.elapsed().as_nanos() as u64);
            if let Some(g) = hazards {
                points.push(f64::from(g.count));
            }
            max_tracks = max_tracks.max(list.count as usize);
            for (i, target) in out.targets.valid().iter().enumerate() {
                let truth = [target.north_m, target.east_m];
                let in_range = (truth[0] - out.truth.north_m).hypot(truth[1] - out.truth.east_m)
                    <= sensor_range;
                if in_range && first_in_range[i].is_none() {
                    first_in_range[i] = Some(t_s);
                }
                match track_of(list.valid(), target.id, truth) {
                    Some(tr) => {
                        confirmed_at[i].get_or_insert(t_s);
                        let v = [
                            target.speed_mps * target.course_rad.cos(),
                            target.speed_mps * target.course_rad.sin(),
                        ];
                        let e = (tr.north_m - truth[0]).hypot(tr.east_m - truth[1]);
                        if e > worst[i].0 {
                            worst[i] = (e, Some(t_s));
                        }
                        pos_err[i].push(e);
                        vel_err[i].push((tr.vel_north_mps - v[0]).hypot(tr.vel_east_mps - v[1]));
                    }
                    None if confirmed_at[i].is_some() && in_range => missing[i] += 1,
                    None => {}
                }
            }
        }
        // The own ship on its path (truth-driven: the controller is not what is measured).
        let own_true = *sim.own();
        let l = los.update(own_true.position(), dt);
        let u = if l.finished { 0.0 } else { l.speed_des_mps };
        let tau = pid.compute(&params, &own_true, l.course_des_rad, u, 0.0, dt);
        sim.set_command(
            &ControlCommand {
                tau_surge_n: tau.surge_n,
                tau_yaw_nm: tau.yaw_nm,
                source: ControllerKind::Pid as u32,
                ..Default::default()
            },
            t_ns,
        );
        sim.step();
    }
    if has_chart {
        // The queries alone, along the path the own ship sailed.
        let mut lookup = convert::chart_hazards(&s)
            .map_err(|e| e.to_string())?
            .map(|h| {
                fairway_tracking::grounding::GroundingLookup::new(
                    h,
                    s.tracking.grounding_radius_m,
                    s.tracking.grounding_points,
                )
            });
        let path = s.own_ship.path();
        if let Some(l) = lookup.as_mut() {
            for w in path.windows(2) {
                for k in 0..500 {
                    let f = f64::from(k) / 500.0;
                    let p = [
                        w[0][0] + f * (w[1][0] - w[0][0]),
                        w[0][1] + f * (w[1][1] - w[0][1]),
                    ];
                    let c = Instant::now();
                    std::hint::black_box(l.query(p));
                    query_ns.push(c.elapsed().as_nanos() as u64);
                    let c = Instant::now();
                    std::hint::black_box(l.hazards().contains(p));
                    contains_ns.push(c.elapsed().as_nanos() as u64);
                }
            }
        }
    }
    let chart = has_chart.then(|| {
        let p = percentiles(points.clone());
        ChartResult {
            load_and_index_s: load_s,
            query_us: us(&query_ns),
            contains_us: us(&contains_ns),
            points_p50: p.p50,
            points_max: p.max,
        }
    });
    let targets = sim
        .targets()
        .iter()
        .enumerate()
        .map(|(i, t)| TargetResult {
            id: t.id,
            first_in_range_s: first_in_range[i],
            confirmed_at_s: confirmed_at[i],
            time_to_confirm_s: confirmed_at[i]
                .zip(first_in_range[i])
                .map(|(c, f)| (c - f).max(0.0)),
            position_error_m: percentiles(pos_err[i].clone()),
            velocity_error_mps: percentiles(vel_err[i].clone()),
            worst_at_s: worst[i].1,
            missing: missing[i],
        })
        .collect();
    Ok(RunResult {
        scenario: path.display().to_string(),
        sensors,
        sim_time_s: s.duration_s,
        targets,
        position_error_m: percentiles(pos_err.concat()),
        velocity_error_mps: percentiles(vel_err.concat()),
        max_tracks,
        tracks_started: node.tracker().stats().initiated,
        tracker: node.tracker().stats(),
        radar_update_us: us(&radar_ns),
        ais_update_us: us(&ais_ns),
        publish_us: us(&publish_ns),
        chart,
    })
}

fn decode_throughput(dir: &Path) -> Vec<DecodeResult> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        eprintln!("{}: not found, no decode throughput", dir.display());
        return out;
    };
    let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    files.sort();
    for f in files {
        let Ok(bytes) = std::fs::read(&f) else {
            continue;
        };
        let zone = UtmZone {
            zone: 33,
            north: true,
        };
        let once = || {
            let mut d = AisDecoder::new(zone);
            for line in bytes.split(|b| *b == b'\n') {
                std::hint::black_box(d.decode_line(line, 0));
            }
            d.stats()
        };
        let stats = once();
        let start = Instant::now();
        let mut repeats = 0u32;
        while repeats < 3 || start.elapsed().as_secs_f64() < 0.3 {
            std::hint::black_box(once());
            repeats += 1;
        }
        let secs = start.elapsed().as_secs_f64();
        out.push(DecodeResult {
            log: f
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            lines: stats.lines,
            sentences: stats.ais_sentences,
            positions: stats.positions,
            malformed: stats.malformed.total(),
            repeats,
            lines_per_s: stats.lines as f64 * f64::from(repeats) / secs,
            megabytes_per_s: bytes.len() as f64 * f64::from(repeats) / secs / 1e6,
        });
    }
    out
}

fn main() {
    let args = Args::parse();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenarios = if args.scenario.is_empty() {
        ["crossing-give-way.toml", "head-on.toml"]
            .iter()
            .map(|n| root.join("config/scenarios").join(n))
            .collect()
    } else {
        args.scenario.clone()
    };
    let mut runs = Vec::new();
    for path in &scenarios {
        let s = match Scenario::load(path) {
            Ok(mut s) => {
                if let Some(q) = args.process_noise_q {
                    s.tracking.process_noise_q = q;
                }
                s
            }
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        for sensors in ["radar+ais", "radar", "ais"] {
            match run(path, &s, sensors) {
                Ok(r) => runs.push(r),
                Err(e) => {
                    eprintln!("{}: {e}", path.display());
                    std::process::exit(2);
                }
            }
        }
    }
    let ais_dir = args
        .ais_dir
        .unwrap_or_else(|| root.join("../shared/data/ais"));
    let report = Report {
        runs,
        ais_decode: decode_throughput(&ais_dir),
    };
    if args.json {
        match serde_json::to_string_pretty(&report) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("cannot serialise the report: {e}");
                std::process::exit(1);
            }
        }
        return;
    }
    for r in &report.runs {
        let name = Path::new(&r.scenario)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        println!(
            "{name} [{}]: position RMSE {:.2} m (p50 {:.2}, p95 {:.2}), velocity RMSE {:.3} m/s (p50 {:.3}, p95 {:.3}); tracks max {} started {}; update us p50/p95: radar {:.1}/{:.1}, ais {:.1}/{:.1}, publish {:.1}/{:.1}",
            r.sensors,
            r.position_error_m.rmse,
            r.position_error_m.p50,
            r.position_error_m.p95,
            r.velocity_error_mps.rmse,
            r.velocity_error_mps.p50,
            r.velocity_error_mps.p95,
            r.max_tracks,
            r.tracks_started,
            r.radar_update_us.p50,
            r.radar_update_us.p95,
            r.ais_update_us.p50,
            r.ais_update_us.p95,
            r.publish_us.p50,
            r.publish_us.p95,
        );
        for t in &r.targets {
            let s = |x: Option<f64>| x.map_or("never".to_string(), |v| format!("{v:.1} s"));
            println!(
                "  target {}: in range at {}, confirmed {} later, position RMSE {:.2} m, velocity RMSE {:.3} m/s, missing {}",
                t.id,
                s(t.first_in_range_s),
                s(t.time_to_confirm_s),
                t.position_error_m.rmse,
                t.velocity_error_mps.rmse,
                t.missing
            );
        }
        if let Some(c) = &r.chart {
            println!(
                "  chart: loaded and indexed in {:.2} s; grounding query us p50/p95/max {:.1}/{:.1}/{:.1} (contains alone p50/p95 {:.1}/{:.1}); points p50 {} max {}",
                c.load_and_index_s, c.query_us.p50, c.query_us.p95, c.query_us.max, c.contains_us.p50, c.contains_us.p95, c.points_p50, c.points_max
            );
        }
    }
    for d in &report.ais_decode {
        println!(
            "decode {}: {} lines, {} sentences, {} positions, {} malformed: {:.0} lines/s, {:.1} MB/s",
            d.log, d.lines, d.sentences, d.positions, d.malformed, d.lines_per_s, d.megabytes_per_s
        );
    }
}
