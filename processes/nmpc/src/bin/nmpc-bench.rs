//! `nmpc-bench`: closed-loop RTI on the fairway-model plant, timed, as one JSON object.
//!
//! ```text
//! cargo run --release -p fairway-nmpc --bin nmpc-bench -- --horizon 60 --json [--sqp] [--dump DIR]
//!     [--compare STORED.json]
//! ```
//!
//! The plant is the Telemetron at 50 Hz with 500 N of sway force and a 0.5 m/s current; the
//! reference turns (across +-180 deg) and changes speed; the NMPC gets the plant's true
//! equivalent disturbance (an ideal observer; `--no-observer` for d = 0). In the same run, on the
//! same instances and linearisation points, the literal formulation is solved as the baseline,
//! and a second closed loop with tight reference tolerances shows what the fast settings change.

use clap::Parser;
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_nmpc::dump::{OcpDump, SolutionDump};
use fairway_nmpc::ocp::{OcpInstance, OcpSettings, Trajectory};
use fairway_nmpc::sim::{Plant, Schedule};
use fairway_nmpc::solver::{Nmpc, SolveReport};
use fairway_runfiles::stats::{CountStats, Percentiles};
use fairway_scenario::nmpc::{NmpcConfig, NmpcFormulation, NmpcMode};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Closed-loop benchmark of the NMPC.
#[derive(Debug, Parser)]
struct Args {
    /// Horizon N.
    #[arg(long, default_value_t = 60)]
    horizon: usize,
    /// Closed-loop samples (of dt = 0.5 s).
    #[arg(long, default_value_t = 240)]
    steps: usize,
    /// Print one JSON object (otherwise a short text summary too).
    #[arg(long)]
    json: bool,
    /// Also run full SQP to convergence in closed loop.
    #[arg(long)]
    sqp: bool,
    /// Write each OCP instance and its solution (and SQP's optimum) as JSON into DIR.
    #[arg(long)]
    dump: Option<PathBuf>,
    /// Formulation of the main run.
    #[arg(long, default_value = "fast")]
    formulation: String,
    /// d = 0 (the NMPC without the observer).
    #[arg(long)]
    no_observer: bool,
    /// Skip the same-run baselines (literal formulation, tight tolerances).
    #[arg(long)]
    no_baseline: bool,
    /// Controller model scale (mass, inertia, damping) against the plant's true model.
    #[arg(long, default_value_t = 1.0)]
    model_scale: f64,
    /// A stored run of this bench (its JSON): add the ratios this run / that run of the solve
    /// times, QP times and iterations (and of the machine's calibration) under `compare`.
    #[arg(long)]
    compare: Option<PathBuf>,
}

/// Ratios `this / stored` of every number both runs have at the same place under the timing
/// keys (`solve_ms`, `qp_solve_ms`, `iterations`, `qp_solves`, `calibration_us`), for the
/// main run and its `sqp` block; a key only one of them has is left out.
fn ratios(this: &Value, stored: &Value) -> Value {
    fn walk(a: &Value, b: &Value) -> Option<Value> {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let m: serde_json::Map<String, Value> = x
                    .iter()
                    .filter_map(|(k, v)| Some((k.clone(), walk(v, y.get(k)?)?)))
                    .collect();
                (!m.is_empty()).then_some(Value::Object(m))
            }
            (Value::Number(p), Value::Number(q)) => {
                let (p, q) = (p.as_f64()?, q.as_f64()?);
                (q != 0.0).then(|| json!(p / q))
            }
            _ => None,
        }
    }
    const KEYS: [&str; 5] = [
        "solve_ms",
        "qp_solve_ms",
        "iterations",
        "qp_solves",
        "calibration_us",
    ];
    let pick = |v: &Value| -> Value {
        let mut m = serde_json::Map::new();
        for k in KEYS {
            if let Some(x) = v.get(k) {
                m.insert(k.into(), x.clone());
            }
        }
        if let Some(sqp) = v.get("sqp") {
            let mut n = serde_json::Map::new();
            for k in KEYS {
                if let Some(x) = sqp.get(k) {
                    n.insert(k.into(), x.clone());
                }
            }
            m.insert("sqp".into(), Value::Object(n));
        }
        Value::Object(m)
    };
    walk(&pick(this), &pick(stored)).unwrap_or_else(|| json!({}))
}

/// One closed loop's record.
#[derive(Default)]
struct Record {
    reports: Vec<SolveReport>,
    states: Vec<[f64; 6]>,
    inputs: Vec<[f64; 2]>,
    heading_err_sq: f64,
    surge_err_sq: f64,
    max_yaw_rate: f64,
    bound_violations: usize,
}

impl Record {
    fn timing(&self) -> Value {
        let ms: Vec<f64> = self.reports.iter().map(|r| r.solve_time_s * 1e3).collect();
        let qp: Vec<f64> = self.reports.iter().map(|r| r.qp_time_s * 1e3).collect();
        let its: Vec<u32> = self.reports.iter().map(|r| r.iterations).collect();
        json!({
            "solve_ms": Percentiles::of(&ms),
            "qp_solve_ms": Percentiles::of(&qp),
            "iterations": CountStats::of(&its),
            "failures": self.reports.iter().filter(|r| !r.applied()).count(),
        })
    }

    fn tracking(&self) -> Value {
        let n = self.reports.len().max(1) as f64;
        json!({
            "heading_error_rms_deg": (self.heading_err_sq / n).sqrt().to_degrees(),
            "surge_error_rms_mps": (self.surge_err_sq / n).sqrt(),
            "max_yaw_rate_degps": self.max_yaw_rate.to_degrees(),
            "plant_bound_violations": self.bound_violations,
        })
    }

    /// Largest differences of the closed loop against `other`.
    fn difference(&self, other: &Record) -> Value {
        let mut d = [0.0f64; 4];
        for (a, b) in self.states.iter().zip(&other.states) {
            d[0] = d[0].max(wrap_pi(a[2] - b[2]).abs().to_degrees());
            d[1] = d[1].max((a[3] - b[3]).abs());
        }
        for (a, b) in self.inputs.iter().zip(&other.inputs) {
            d[2] = d[2].max((a[0] - b[0]).abs());
            d[3] = d[3].max((a[1] - b[1]).abs());
        }
        json!({
            "max_heading_diff_deg": d[0],
            "max_surge_diff_mps": d[1],
            "max_tau_surge_diff_n": d[2],
            "max_tau_yaw_diff_nm": d[3],
        })
    }
}

/// Side problems solved on the main loop's instances.
struct Side<'a> {
    literal: Option<&'a mut Nmpc>,
    literal_reports: Vec<SolveReport>,
    literal_max_input_diff: [f64; 2],
    converged: Option<&'a mut Nmpc>,
    dump: Option<PathBuf>,
}

fn settings(args: &Args, mode: NmpcMode, formulation: NmpcFormulation) -> OcpSettings {
    let cfg = NmpcConfig {
        horizon: args.horizon,
        mode,
        formulation,
        ..Default::default()
    };
    OcpSettings::from_config(
        &cfg,
        VesselParams::telemetron().with_model_error(args.model_scale),
    )
}

fn closed_loop(args: &Args, nmpc: &mut Nmpc, mut side: Option<&mut Side<'_>>) -> Record {
    let mut plant = Plant::bench();
    let schedule = Schedule::bench();
    let s = nmpc.settings().clone();
    let (umin, umax) = (s.bounds.surge_mps[0], s.bounds.surge_mps[1]);
    let rmax = s.bounds.yaw_rate_radps[1];
    let mut rec = Record::default();
    for k in 0..args.steps {
        let t_s = k as f64 * s.dt_s;
        let (psi_des, u_des) = schedule.at(t_s);
        let d = if args.no_observer {
            [0.0; 3]
        } else {
            plant.equivalent_disturbance(&s.model)
        };
        let inst = OcpInstance::new(plant.x, psi_des, u_des, 0.0, d);
        let guess: Option<Trajectory> = nmpc.guess().cloned();
        if let Some(side) = side.as_deref_mut() {
            for other in [side.literal.as_deref_mut(), side.converged.as_deref_mut()]
                .into_iter()
                .flatten()
            {
                match &guess {
                    Some(g) => other.set_guess(g).expect("same horizon"),
                    None => other.forget_guess(),
                }
            }
        }
        let report = nmpc.solve(&inst);
        let tau = nmpc.plan().inputs[0];
        if let Some(side) = side.as_deref_mut() {
            if let Some(lit) = side.literal.as_deref_mut() {
                let r = lit.solve(&inst);
                if r.applied() && report.applied() {
                    for (a, b) in lit.plan().inputs.iter().zip(&nmpc.plan().inputs) {
                        for j in 0..2 {
                            side.literal_max_input_diff[j] =
                                side.literal_max_input_diff[j].max((a[j] - b[j]).abs());
                        }
                    }
                }
                side.literal_reports.push(r);
            }
            if let Some(dir) = &side.dump {
                let start = guess
                    .clone()
                    .unwrap_or_else(|| fairway_nmpc::solver::initial_guess(&s, &inst));
                let mut dump = OcpDump::new(&s, k, &inst, &start, SolutionDump::of(nmpc, &report));
                if let Some(conv) = side.converged.as_deref_mut() {
                    let r = conv.solve(&inst);
                    dump.converged = Some(SolutionDump::of(conv, &r));
                }
                dump.write(dir)
                    .unwrap_or_else(|e| panic!("cannot write {}: {e}", dir.display()));
            }
        }
        let e_psi = wrap_pi(psi_des - plant.x[2]);
        rec.heading_err_sq += e_psi * e_psi;
        rec.surge_err_sq += (u_des - plant.x[3]).powi(2);
        rec.states.push(plant.x);
        rec.inputs.push(tau);
        rec.reports.push(report);
        let (mut maxr, mut viol) = (rec.max_yaw_rate, 0);
        plant.advance(tau, s.dt_s, |x| {
            maxr = maxr.max(x[5].abs());
            if x[5].abs() > rmax + 1e-9 || x[3] < umin || x[3] > umax {
                viol += 1;
            }
        });
        rec.max_yaw_rate = maxr;
        rec.bound_violations += viol;
    }
    rec
}

/// Smallest positive step of the monotonic clock seen in a burst of reads \[ns\].
fn timer_resolution_ns() -> u128 {
    let mut best = u128::MAX;
    let mut last = Instant::now();
    for _ in 0..10_000 {
        let now = Instant::now();
        let d = now.duration_since(last).as_nanos();
        if d > 0 {
            best = best.min(d);
        }
        last = now;
    }
    best
}

/// Median and minimum wall time of a fixed CPU workload (600 RK4 intervals with Jacobians,
/// ten N = 60 linearisations) over 21 repeats: this machine's speed at the time, since
/// its clock varies by tens of percent from minute to minute (microseconds).
fn calibration_us() -> Value {
    let p = VesselParams::telemetron();
    let mut t = Vec::with_capacity(21);
    let mut sink = 0.0;
    for _ in 0..21 {
        let start = Instant::now();
        for k in 0..600 {
            let x = [0.0, 0.0, 0.1, 5.0 + 1e-3 * k as f64, 0.1, 0.05];
            sink += fairway_nmpc::rk4::interval(&p, &x, [7000.0, 500.0], [0.0; 3], 0.5).dx[3][3];
        }
        t.push(start.elapsed().as_secs_f64() * 1e6);
    }
    std::hint::black_box(sink);
    let pc = Percentiles::of(&t);
    json!({ "p50": pc.p50, "min": t.iter().copied().fold(f64::INFINITY, f64::min) })
}

fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

fn main() {
    let args = Args::parse();
    let formulation = match args.formulation.as_str() {
        "fast" => NmpcFormulation::Fast,
        "literal" => NmpcFormulation::Literal,
        other => {
            eprintln!("--formulation: expected fast or literal, found {other}");
            std::process::exit(2);
        }
    };
    if args.horizon == 0 || args.horizon > fairway_types::MAX_HORIZON {
        eprintln!("--horizon: expected 1..={}", fairway_types::MAX_HORIZON);
        std::process::exit(2);
    }
    if let Some(dir) = &args.dump {
        std::fs::create_dir_all(dir).unwrap_or_else(|e| {
            eprintln!("--dump {}: {e}", dir.display());
            std::process::exit(2);
        });
    }
    let build = |s: OcpSettings| Nmpc::new(s).unwrap_or_else(|e| panic!("{e}"));
    let load_before = load_average();
    let calibration_before = calibration_us();

    let main_settings = settings(&args, NmpcMode::Rti, formulation);
    let mut nmpc = build(main_settings.clone());
    let mut literal = (!args.no_baseline && formulation == NmpcFormulation::Fast)
        .then(|| build(settings(&args, NmpcMode::Rti, NmpcFormulation::Literal)));
    let mut converged = args
        .dump
        .is_some()
        .then(|| build(settings(&args, NmpcMode::Sqp, NmpcFormulation::Fast)));
    let mut side = Side {
        literal: literal.as_mut(),
        literal_reports: Vec::new(),
        literal_max_input_diff: [0.0; 2],
        converged: converged.as_mut(),
        dump: args.dump.clone(),
    };
    let main = closed_loop(&args, &mut nmpc, Some(&mut side));
    let (literal_reports, literal_diff) = (side.literal_reports, side.literal_max_input_diff);

    let mut out = json!({
        "horizon": args.horizon,
        "steps": args.steps,
        "dt_s": main_settings.dt_s,
        "mode": "rti",
        "formulation": args.formulation,
        "observer": !args.no_observer,
        "model_scale": args.model_scale,
        "qp_size": { "variables": nmpc.qp_size().0, "constraints": nmpc.qp_size().1 },
        "qp_settings": main_settings.qp,
    });
    let o = out.as_object_mut().expect("object");
    for (k, v) in main.timing().as_object().expect("object") {
        o.insert(k.clone(), v.clone());
    }
    o.insert("tracking".into(), main.tracking());

    if let Some(lit) = &literal {
        let rec = Record {
            reports: literal_reports,
            ..Default::default()
        };
        let mut v = rec.timing();
        let vo = v.as_object_mut().expect("object");
        vo.insert(
            "qp_size".into(),
            json!({ "variables": lit.qp_size().0, "constraints": lit.qp_size().1 }),
        );
        vo.insert(
            "max_input_diff_vs_fast".into(),
            json!({ "tau_surge_n": literal_diff[0], "tau_yaw_nm": literal_diff[1] }),
        );
        vo.insert(
            "note".into(),
            "the literal formulation on the main run's instances and linearisation points".into(),
        );
        o.insert("baseline_literal".into(), v);
    }

    if !args.no_baseline {
        // Tight tolerances, refined KKT solves, clarabel's default step fraction.
        let mut s = main_settings.clone();
        s.qp.gap = 1e-10;
        s.qp.feas = 1e-10;
        s.qp.iterative_refinement = true;
        s.qp.max_step_fraction = 0.99;
        let mut tight = build(s.clone());
        let rec = closed_loop(&args, &mut tight, None);
        let mut v = rec.timing();
        let vo = v.as_object_mut().expect("object");
        vo.insert("qp_settings".into(), json!(s.qp));
        vo.insert("closed_loop_diff_vs_main".into(), main.difference(&rec));
        o.insert("reference_tolerances".into(), v);
    }

    if args.sqp {
        let mut sqp = build(settings(&args, NmpcMode::Sqp, NmpcFormulation::Fast));
        let rec = closed_loop(&args, &mut sqp, None);
        let mut v = rec.timing();
        let qps: Vec<u32> = rec.reports.iter().map(|r| r.sqp_iterations).collect();
        let kkt: Vec<f64> = rec.reports.iter().map(|r| r.kkt_residual).collect();
        let vo = v.as_object_mut().expect("object");
        vo.insert("qp_solves".into(), json!(CountStats::of(&qps)));
        vo.insert(
            "converged".into(),
            json!(rec.reports.iter().filter(|r| r.converged).count()),
        );
        vo.insert("kkt_residual".into(), json!(Percentiles::of(&kkt)));
        vo.insert("kkt_tol".into(), json!(sqp.settings().sqp.kkt_tol));
        vo.insert("tracking".into(), rec.tracking());
        vo.insert("closed_loop_diff_vs_rti".into(), main.difference(&rec));
        o.insert("sqp".into(), v);
    }
    o.insert("timer_resolution_ns".into(), json!(timer_resolution_ns()));
    o.insert(
        "calibration_us".into(),
        json!({ "before": calibration_before, "after": calibration_us() }),
    );
    o.insert(
        "load_average_1min".into(),
        json!({ "before": load_before, "after": load_average() }),
    );
    if let Some(dir) = &args.dump {
        o.insert("dump_dir".into(), json!(dir.display().to_string()));
    }

    if let Some(path) = &args.compare {
        let stored: Value = std::fs::read_to_string(path)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str(t.trim()).map_err(|e| e.to_string()))
            .unwrap_or_else(|e| {
                eprintln!(
                    "--compare {}: expected a JSON run of nmpc-bench: {e}",
                    path.display()
                );
                std::process::exit(2);
            });
        if stored["horizon"] != out["horizon"] {
            eprintln!(
                "--compare {}: horizon {} against this run's {}",
                path.display(),
                stored["horizon"],
                out["horizon"]
            );
            std::process::exit(2);
        }
        let r = ratios(&out, &stored);
        out.as_object_mut().expect("object").insert(
            "compare".into(),
            json!({ "file": path.display().to_string(), "ratio_this_over_stored": r }),
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&out).expect("json"));
    } else {
        println!("{}", serde_json::to_string_pretty(&out).expect("json"));
    }
}
