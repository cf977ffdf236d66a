//! The stress harness behind `nmpc-stress`: the OCP at the edges of its envelope, in RTI and
//! SQP, counted as JSON (failures, iterations, SQP convergence, the rudder's step-to-step
//! change).
//!
//! Families (every random number from one seeded generator, so a run is reproducible):
//!
//! - `random_hard`: cold solves of random instances: any heading error, surge -1..10 m/s,
//!   sway +-1 m/s, yaw rate +-0.25 rad/s, mu 0..1, d up to (4 kN, 3 kN, 1.5 kN m).
//! - `infeasible_start`: cold solves from a yaw rate beyond `r_max` with the moment pushing
//!   on, or a surge beyond `U_max` with a following force.
//! - closed loops on the model plant (the bench's schedule, an ideal observer):
//!   `head_force` (8 kN against the bow), `cross_current` (1.5 m/s setting east),
//!   `model_scale_<s>` (the controller's model scaled by 0.5 .. 1.5), `astern` (from
//!   -5 m/s, asked for 6 m/s) and `cold_yaw_moment` (2 kN m of yaw moment from a calm start,
//!   the yaw-rate relaxation off: the paper-literal setting).
// Index loops mirror the math; iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use crate::ocp::{OcpInstance, OcpSettings};
use crate::sim::{run_closed_loop, DisturbanceFeed, Plant, Schedule};
use crate::solver::{Nmpc, SolveReport};
use fairway_model::params::VesselParams;
use fairway_runfiles::stats::{CountStats, Percentiles};
use fairway_scenario::nmpc::{NmpcConfig, NmpcMode};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::{json, Value};

/// The smallest step-to-step change of the yaw moment a reversal counts as chatter \[N m\].
pub const CHATTER_STEP_NM: f64 = 500.0;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct StressConfig {
    /// Horizon N.
    pub horizon: usize,
    /// Seed of the instance generator.
    pub seed: u64,
    /// Instances of each cold-solve family.
    pub instances: usize,
    /// Samples of each closed loop.
    pub steps: usize,
    /// Modes to run each family in.
    pub modes: Vec<NmpcMode>,
    /// Only the families whose name contains this (all when `None`).
    pub only: Option<String>,
}

impl StressConfig {
    /// The full run: N = 60, 100 instances, 240 samples, RTI and SQP.
    pub fn full() -> Self {
        Self {
            horizon: 60,
            seed: 15,
            instances: 100,
            steps: 240,
            modes: vec![NmpcMode::Rti, NmpcMode::Sqp],
            only: None,
        }
    }

    /// The short run a test affords: N = 20, 12 instances, 30 samples.
    pub fn short() -> Self {
        Self {
            horizon: 20,
            instances: 12,
            steps: 30,
            ..Self::full()
        }
    }
}

/// Counts of one family in one mode.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    reports: Vec<SolveReport>,
    rudder_steps_nm: Vec<f64>,
    rudder_signed_nm: Vec<f64>,
    /// Extra numbers of the family (recovery times and the like).
    extra: serde_json::Map<String, Value>,
}

impl Tally {
    fn push(&mut self, r: SolveReport) {
        self.reports.push(r);
    }

    /// Solves that were not applied.
    pub fn failures(&self) -> usize {
        self.reports.iter().filter(|r| !r.applied()).count()
    }

    /// Solves whose KKT residual met the tolerance (SQP) or whose QP solved (RTI).
    pub fn converged(&self) -> usize {
        self.reports.iter().filter(|r| r.converged).count()
    }

    /// Largest step-to-step change of the applied yaw moment \[N m\] (closed loops).
    pub fn max_rudder_step_nm(&self) -> f64 {
        self.rudder_steps_nm.iter().copied().fold(0.0, f64::max)
    }

    /// Step-to-step reversals of the applied yaw moment, both steps above
    /// [`CHATTER_STEP_NM`]: a turn's full-rudder flips count once, an oscillation every sample.
    pub fn rudder_chatter(&self) -> usize {
        self.rudder_signed_nm
            .windows(2)
            .filter(|w| w[0] * w[1] < 0.0 && w[0].abs().min(w[1].abs()) > CHATTER_STEP_NM)
            .count()
    }

    fn json(&self) -> Value {
        let its: Vec<u32> = self.reports.iter().map(|r| r.iterations).collect();
        let qps: Vec<u32> = self.reports.iter().map(|r| r.sqp_iterations).collect();
        let ms: Vec<f64> = self.reports.iter().map(|r| r.solve_time_s * 1e3).collect();
        let mut v = json!({
            "solves": self.reports.len(),
            "failures": self.failures(),
            "converged": self.converged(),
            "iterations": CountStats::of(&its),
            "qp_solves": CountStats::of(&qps),
            "solve_ms": Percentiles::of(&ms),
            "shortened_steps": self.reports.iter().filter(|r| r.step < 1.0).count(),
        });
        let o = v.as_object_mut().expect("object");
        if !self.rudder_steps_nm.is_empty() {
            o.insert(
                "rudder_step_nm".into(),
                json!(Percentiles::of(&self.rudder_steps_nm)),
            );
            o.insert("rudder_chatter".into(), json!(self.rudder_chatter()));
        }
        for (k, x) in &self.extra {
            o.insert(k.clone(), x.clone());
        }
        v
    }
}

fn mode_name(m: NmpcMode) -> &'static str {
    match m {
        NmpcMode::Rti => "rti",
        NmpcMode::Sqp => "sqp",
    }
}

fn settings(cfg: &StressConfig, mode: NmpcMode, scale: f64, relax: bool) -> OcpSettings {
    let c = NmpcConfig {
        horizon: cfg.horizon,
        mode,
        relax_unreachable_yaw_rate: relax,
        ..Default::default()
    };
    OcpSettings::from_config(&c, VesselParams::telemetron().with_model_error(scale))
}

fn build(s: OcpSettings) -> Nmpc {
    Nmpc::new(s).unwrap_or_else(|e| panic!("the stress settings are valid: {e}"))
}

fn random_hard(rng: &mut StdRng) -> OcpInstance {
    use std::f64::consts::PI;
    let x0 = [
        0.0,
        0.0,
        rng.gen_range(-PI..PI),
        rng.gen_range(-1.0..10.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-0.25..0.25),
    ];
    let d = [
        rng.gen_range(-4000.0..4000.0),
        rng.gen_range(-3000.0..3000.0),
        rng.gen_range(-1500.0..1500.0),
    ];
    OcpInstance::new(
        x0,
        rng.gen_range(-PI..PI),
        rng.gen_range(0.0..10.0),
        rng.gen_range(0.0..1.0),
        d,
    )
}

fn infeasible_start(rng: &mut StdRng, i: usize) -> OcpInstance {
    let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    let (x0, d) = if i.is_multiple_of(2) {
        let r = sign * rng.gen_range(16.0f64..25.0).to_radians();
        (
            [0.0, 0.0, 0.0, rng.gen_range(3.0..8.0), 0.0, r],
            [0.0, 0.0, sign * rng.gen_range(0.0..2500.0)],
        )
    } else {
        (
            [0.0, 0.0, 0.0, rng.gen_range(10.5..12.0), 0.0, 0.0],
            [rng.gen_range(0.0..3000.0), 0.0, 0.0],
        )
    };
    OcpInstance::new(x0, rng.gen_range(-1.0..1.0), 8.0, 0.0, d)
}

/// One closed loop's tally; `recovery` records the first sample from which the surge stays
/// inside its bounds.
fn closed_loop(
    nmpc: &mut Nmpc,
    mut plant: Plant,
    schedule: &Schedule,
    steps: usize,
    recovery: bool,
) -> Tally {
    let mut t = Tally::default();
    let mut last: Option<f64> = None;
    let [umin, umax] = nmpc.settings().bounds.surge_mps;
    let mut inside_from: Option<usize> = None;
    let mut k = 0;
    run_closed_loop(
        nmpc,
        &mut plant,
        schedule,
        DisturbanceFeed::Ideal,
        steps,
        |sample, _, _| {
            t.push(sample.report);
            if let Some(prev) = last {
                t.rudder_steps_nm.push((sample.tau[1] - prev).abs());
                t.rudder_signed_nm.push(sample.tau[1] - prev);
            }

            last = Some(sample.tau[1]);
            let inside = (umin..=umax).contains(&sample.x[3]);
            match (inside, inside_from) {
                (true, None) => inside_from = Some(k),
                (false, Some(_)) => inside_from = None,
                _ => {}
            }
            k += 1;
        },
        |_| {},
    );
    if recovery {
        let s = nmpc.settings().dt_s;
        t.extra.insert(
            "surge_inside_bounds_from_s".into(),
            json!(inside_from.map(|k| k as f64 * s)),
        );
        t.extra.insert("final_surge_mps".into(), json!(plant.x[3]));
    }
    t
}

/// Runs every family in every mode; one JSON object `{config, families: {name: {mode:
/// tally}}, totals: {mode: {solves, failures}}}`.
pub fn run(cfg: &StressConfig) -> Value {
    let mut families = serde_json::Map::new();
    let mut totals: Vec<(NmpcMode, usize, usize)> = Vec::new();
    let mut record = |name: &str, mode: NmpcMode, t: Tally| {
        let entry = families
            .entry(name.to_string())
            .or_insert_with(|| json!({}));
        entry[mode_name(mode)] = t.json();
        match totals.iter_mut().find(|(m, _, _)| *m == mode) {
            Some(e) => {
                e.1 += t.reports.len();
                e.2 += t.failures();
            }
            None => totals.push((mode, t.reports.len(), t.failures())),
        }
    };
    let wanted = |name: &str| cfg.only.as_deref().is_none_or(|o| name.contains(o));
    for &mode in &cfg.modes {
        // Cold solves: a fresh guess for every instance.
        let mut rng = StdRng::seed_from_u64(cfg.seed);
        let mut nmpc = build(settings(cfg, mode, 1.0, true));
        let instances: Vec<OcpInstance> =
            (0..cfg.instances).map(|_| random_hard(&mut rng)).collect();
        if wanted("random_hard") {
            let mut t = Tally::default();
            for inst in &instances {
                nmpc.forget_guess();
                t.push(nmpc.solve(inst));
            }
            record("random_hard", mode, t);
        }
        let instances: Vec<OcpInstance> = (0..cfg.instances)
            .map(|i| infeasible_start(&mut rng, i))
            .collect();
        if wanted("infeasible_start") {
            let mut t = Tally::default();
            for inst in &instances {
                nmpc.forget_guess();
                t.push(nmpc.solve(inst));
            }
            record("infeasible_start", mode, t);
        }

        let bench = Schedule::bench();
        let loops: Vec<(String, f64, bool, Plant, Schedule, bool)> = {
            let mut v = vec![
                (
                    "head_force".to_string(),
                    1.0,
                    true,
                    Plant {
                        force_body: [-8000.0, 0.0, 0.0],
                        ..Plant::calm()
                    },
                    bench.clone(),
                    false,
                ),
                (
                    "cross_current".to_string(),
                    1.0,
                    true,
                    Plant {
                        current_ned_mps: [0.0, 1.5],
                        ..Plant::calm()
                    },
                    bench.clone(),
                    false,
                ),
                (
                    "astern".to_string(),
                    1.0,
                    true,
                    Plant {
                        x: [0.0, 0.0, 0.0, -5.0, 0.0, 0.0],
                        ..Plant::calm()
                    },
                    Schedule(vec![(0.0, 0.0, 6.0)]),
                    true,
                ),
                (
                    "cold_yaw_moment".to_string(),
                    1.0,
                    false,
                    Plant {
                        force_body: [0.0, 0.0, 2000.0],
                        ..Plant::calm()
                    },
                    bench.clone(),
                    false,
                ),
            ];
            for scale in [0.5, 0.75, 1.25, 1.5] {
                v.push((
                    format!("model_scale_{scale}"),
                    scale,
                    true,
                    Plant::bench(),
                    bench.clone(),
                    false,
                ));
            }
            v
        };
        for (name, scale, relax, plant, schedule, recovery) in loops {
            if !wanted(&name) {
                continue;
            }
            let mut nmpc = build(settings(cfg, mode, scale, relax));
            let t = closed_loop(&mut nmpc, plant, &schedule, cfg.steps, recovery);
            record(&name, mode, t);
        }
    }
    let totals: serde_json::Map<String, Value> = totals
        .into_iter()
        .map(|(m, n, f)| (mode_name(m).into(), json!({ "solves": n, "failures": f })))
        .collect();
    json!({
        "config": {
            "horizon": cfg.horizon,
            "seed": cfg.seed,
            "instances": cfg.instances,
            "steps": cfg.steps,
        },
        "families": families,
        "totals": totals,
    })
}
