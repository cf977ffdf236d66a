//! The JSON dump of OCP instances and their solutions (`nmpc-bench --dump DIR`), so another
//! solver can be handed the very same problem. The format is described in the crate docs
//! ("Dump format").

use crate::ocp::{Bounds, OcpInstance, OcpSettings, Trajectory};
use crate::rk4::{NU, NX};
use crate::solver::{outcome_name, Nmpc, SolveReport};
use fairway_model::params::VesselParams;
use fairway_scenario::nmpc::{NmpcFormulation, NmpcMode};
use serde::Serialize;
use std::path::Path;

/// Format tag of a dump file.
pub const FORMAT: &str = "fairway-nmpc-ocp/v1";

/// The reference of the stage cost.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ReferenceDump {
    /// Heading reference as used: within pi of `x0[2]` \[rad\].
    pub heading_rad: f64,
    /// Surge reference [m/s].
    pub surge_mps: f64,
    /// Yaw-rate reference (0: the cost penalises r) [rad/s].
    pub yaw_rate_radps: f64,
}

/// The weight matrices' diagonals of this instance (SI units).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct WeightsDump {
    /// `diag(Q)`, mu applied: `[0, 0, q_mu, q_mu, 0, q_r]`.
    pub q: [f64; NX],
    /// `diag(R)` per N^2 and (N m)^2.
    pub r: [f64; NU],
    /// `diag(W)`.
    pub w: [f64; NX],
}

/// A solution.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionDump {
    /// `rti` or `sqp`.
    pub mode: &'static str,
    /// `fast` or `literal`.
    pub formulation: &'static str,
    /// `x_0..x_N`.
    pub states: Vec<[f64; NX]>,
    /// `tau_0..tau_{N-1}` [N, N m].
    pub inputs: Vec<[f64; NU]>,
    /// `xi_0..xi_{N-1}`.
    pub slacks: Vec<[f64; NX]>,
    /// The NLP cost at this solution (slacks at `|x_tilde|`).
    pub cost: f64,
    /// Solver outcome.
    pub status: &'static str,
    /// Interior-point iterations.
    pub iterations: u32,
    /// QPs solved.
    pub qp_solves: u32,
    /// Wall time of the step \[ms\].
    pub solve_ms: f64,
    /// KKT residual (SQP: of the NLP; RTI: of the QP).
    pub kkt_residual: f64,
}

impl SolutionDump {
    /// The last solve of `nmpc` with its report.
    pub fn of(nmpc: &Nmpc, report: &SolveReport) -> Self {
        let s = nmpc.settings();
        Self {
            mode: match s.mode {
                NmpcMode::Rti => "rti",
                NmpcMode::Sqp => "sqp",
            },
            formulation: match s.formulation {
                NmpcFormulation::Fast => "fast",
                NmpcFormulation::Literal => "literal",
            },
            states: nmpc.plan().states.clone(),
            inputs: nmpc.plan().inputs.clone(),
            slacks: nmpc.slacks().to_vec(),
            cost: report.cost,
            status: outcome_name(report.outcome),
            iterations: report.iterations,
            qp_solves: report.sqp_iterations,
            solve_ms: report.solve_time_s * 1e3,
            kkt_residual: report.kkt_residual,
        }
    }
}

/// One dump file.
#[derive(Debug, Clone, Serialize)]
pub struct OcpDump<'a> {
    /// [`FORMAT`].
    pub format: &'static str,
    /// Sample index.
    pub step: usize,
    /// Simulated time \[s\].
    pub time_s: f64,
    /// N.
    pub horizon: usize,
    /// Shooting interval \[s\].
    pub dt_s: f64,
    /// Initial state `[x, y, psi, u, v, r]`.
    pub x0: [f64; NX],
    /// Reference.
    pub reference: ReferenceDump,
    /// Normalised field weight mu.
    pub weight_mu: f64,
    /// Disturbance `[X, Y, N]` held over the horizon [N, N, N m].
    pub disturbance: [f64; 3],
    /// Weights.
    pub weights: WeightsDump,
    /// Bounds.
    pub bounds: &'a Bounds,
    /// Where the bounds apply.
    pub bounds_apply_to: &'static str,
    /// Model parameters.
    pub model: &'a VesselParams,
    /// How the dynamics are discretised.
    pub integrator: &'static str,
    /// The linearisation point (RTI's starting point).
    pub initial_guess: &'a Trajectory,
    /// What the controller computed and applied.
    pub solution: SolutionDump,
    /// The NLP optimum from the same starting point (SQP to convergence), when computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub converged: Option<SolutionDump>,
}

impl<'a> OcpDump<'a> {
    /// A dump of `inst` under `s`.
    pub fn new(
        s: &'a OcpSettings,
        step: usize,
        inst: &OcpInstance,
        guess: &'a Trajectory,
        solution: SolutionDump,
    ) -> Self {
        Self {
            format: FORMAT,
            step,
            time_s: step as f64 * s.dt_s,
            horizon: s.horizon,
            dt_s: s.dt_s,
            x0: inst.x0,
            reference: ReferenceDump {
                heading_rad: inst.heading_ref_rad,
                surge_mps: inst.surge_ref_mps,
                yaw_rate_radps: 0.0,
            },
            weight_mu: inst.weight_mu,
            disturbance: inst.disturbance,
            weights: WeightsDump {
                q: s.weights.q_diag(inst.weight_mu),
                r: s.weights.r_diag(),
                w: s.weights.w_diag(),
            },
            bounds: &s.bounds,
            bounds_apply_to: "surge and yaw rate of x_1..x_N; inputs tau_0..tau_{N-1}; a yaw-rate \
                              bound no input sequence reaches is moved to the nearest reachable \
                              yaw rate + 1e-3 rad/s (fairway_nmpc::qp::YawRateReach), a surge \
                              bound the thrust cannot reach to the nearest reachable surge + \
                              0.05 m/s (fairway_nmpc::qp::SurgeReach)",
            model: &s.model,
            integrator: "one classical RK4 step of dt_s per interval of the current-free model \
                         (fairway_model::dynamics::rk4_step, current 0), tau = [tau_u, 0, tau_r], \
                         d constant",
            initial_guess: guess,
            solution,
            converged: None,
        }
    }

    /// Writes `DIR/ocp_<step>.json`.
    ///
    /// # Errors
    /// I/O or serialisation errors.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let file = dir.join(format!("ocp_{:05}.json", self.step));
        let text = serde_json::to_string(self).map_err(std::io::Error::other)?;
        std::fs::write(file, text)
    }
}
