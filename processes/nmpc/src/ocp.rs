//! The optimal control problem as data: settings (horizon, weights, bounds, model), one instance
//! (initial state, reference, mu, disturbance), trajectories, and the NLP's cost and defects.
//!
//! Everything here is in SI units (N, N m, rad, m/s); the QP builders scale inputs to kN / kN m.
// Index loops mirror the math (x_k[i], A[i][j]); iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use crate::rk4::{self, NU, NX};
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_scenario::nmpc::{NmpcConfig, NmpcFormulation, NmpcMode};
use serde::Serialize;

/// Index of the heading in the state.
pub const PSI: usize = 2;
/// Index of the surge speed in the state.
pub const SURGE: usize = 3;
/// Index of the yaw rate in the state.
pub const YAW_RATE: usize = 5;

/// Cost weights. `Q = diag(0, 0, q_mu, q_mu, 0, yaw_rate)` with `q_mu = mu_floor + mu_gain mu`,
/// `R = diag(tau_surge, tau_yaw)`, `W = diag(0, 0, slack_heading, slack_surge, 0, slack_yaw_rate)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weights {
    /// Floor under the heading and surge weight.
    pub mu_floor: f64,
    /// Gain on the normalised field weight mu in [0, 1].
    pub mu_gain: f64,
    /// `Q[5]` [1/(rad/s)^2].
    pub yaw_rate: f64,
    /// `R[0]` [1/N^2].
    pub tau_surge_per_n2: f64,
    /// `R[1]` [1/(N m)^2].
    pub tau_yaw_per_nm2: f64,
    /// `W[2]` [1/rad^2].
    pub slack_heading: f64,
    /// `W[3]` [1/(m/s)^2].
    pub slack_surge: f64,
    /// `W[5]` [1/(rad/s)^2].
    pub slack_yaw_rate: f64,
}

impl Weights {
    /// `diag(Q)` for the normalised field weight `mu`.
    pub fn q_diag(&self, mu: f64) -> [f64; NX] {
        let q_mu = self.mu_floor + self.mu_gain * mu;
        [0.0, 0.0, q_mu, q_mu, 0.0, self.yaw_rate]
    }

    /// `diag(W)`.
    pub fn w_diag(&self) -> [f64; NX] {
        [
            0.0,
            0.0,
            self.slack_heading,
            self.slack_surge,
            0.0,
            self.slack_yaw_rate,
        ]
    }

    /// `diag(R)` in SI units.
    pub fn r_diag(&self) -> [f64; NU] {
        [self.tau_surge_per_n2, self.tau_yaw_per_nm2]
    }

    /// `diag(Q + W)`: the weight the optimal slacks `xi = |x_tilde|` amount to.
    pub fn q_plus_w(&self, mu: f64) -> [f64; NX] {
        let q = self.q_diag(mu);
        let w = self.w_diag();
        std::array::from_fn(|i| q[i] + w[i])
    }
}

/// Bounds of the OCP (states on k = 1..N, inputs on k = 0..N-1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// Surge speed `[min, max]` [m/s].
    pub surge_mps: [f64; 2],
    /// Yaw rate `[min, max]` [rad/s].
    pub yaw_rate_radps: [f64; 2],
    /// Surge force `[min, max]` \[N\].
    pub tau_surge_n: [f64; 2],
    /// Yaw moment `[min, max]` \[N m\].
    pub tau_yaw_nm: [f64; 2],
}

impl Bounds {
    /// The vessel's limits, with `surge_min_mps` as the lower speed bound.
    pub fn from_vessel(p: &VesselParams, surge_min_mps: f64) -> Self {
        Self {
            surge_mps: [surge_min_mps, p.speed_max_mps],
            yaw_rate_radps: [-p.yaw_rate_max_radps, p.yaw_rate_max_radps],
            tau_surge_n: [p.tau_surge_min_n, p.tau_surge_max_n],
            tau_yaw_nm: [-p.tau_yaw_max_nm, p.tau_yaw_max_nm],
        }
    }

    /// `[min, max]` of input `j` (0 surge force, 1 yaw moment).
    pub fn input(&self, j: usize) -> [f64; 2] {
        if j == 0 {
            self.tau_surge_n
        } else {
            self.tau_yaw_nm
        }
    }

    /// Clamps an input into its bounds.
    pub fn clamp_input(&self, tau: [f64; NU]) -> [f64; NU] {
        std::array::from_fn(|j| {
            let [lo, hi] = self.input(j);
            tau[j].clamp(lo, hi)
        })
    }
}

/// Interior-point settings of each QP.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QpTolerances {
    /// Duality gap, absolute and relative.
    pub gap: f64,
    /// Primal and dual feasibility.
    pub feas: f64,
    /// Iteration limit.
    pub max_iter: u32,
    /// Wall-time limit \[s\] (infinite when 0 was configured).
    pub time_limit_s: f64,
    /// Iterative refinement of each KKT solve.
    pub iterative_refinement: bool,
    /// Largest fraction of the step to the cone boundary.
    pub max_step_fraction: f64,
}

/// SQP settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SqpSettings {
    /// Iteration limit.
    pub max_iter: u32,
    /// KKT residual at which it stops.
    pub kkt_tol: f64,
    /// Wall-time budget of one solve \[s\]: no new QP is started after it (infinite unless the
    /// process runs in realtime; in lockstep the outcome depends on iterations only).
    pub time_budget_s: f64,
}

/// Everything fixed about the OCP and its solver.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OcpSettings {
    /// Horizon N.
    pub horizon: usize,
    /// Shooting interval \[s\].
    pub dt_s: f64,
    /// Weights.
    pub weights: Weights,
    /// Bounds.
    pub bounds: Bounds,
    /// Relax the yaw-rate bound of a stage that no input sequence can reach to the nearest
    /// reachable yaw rate (default true; false: the paper's hard bound, infeasible then). See
    /// [`crate::qp::YawRateReach`].
    pub relax_unreachable_yaw_rate: bool,
    /// Relax a surge bound of a stage the surge force cannot reach (from astern, or under a
    /// following force beyond the reverse thrust) to the nearest reachable speed (default true;
    /// false: the paper's hard bound). See [`crate::qp::SurgeReach`].
    pub relax_unreachable_surge: bool,
    /// RTI: shorten the QP's step by the SQP's merit-function line search (default true; see
    /// `[nmpc] rti_line_search`).
    pub rti_line_search: bool,
    /// Read guidance's desired heading as a desired course over ground (default true): the
    /// heading reference becomes `psi_des - beta(d)`, the crab angle of the model's steady
    /// drift under the disturbance ([`crab_angle_rad`]); 0 for d = 0. False: the paper's
    /// heading reference as it is.
    pub course_reference: bool,
    /// The controller's model.
    pub model: VesselParams,
    /// RTI or SQP.
    #[serde(skip)]
    pub mode: NmpcMode,
    /// Fast or literal QP.
    #[serde(skip)]
    pub formulation: NmpcFormulation,
    /// QP tolerances.
    pub qp: QpTolerances,
    /// SQP settings.
    pub sqp: SqpSettings,
}

impl OcpSettings {
    /// From the scenario's `[nmpc]` section and the controller's model (which gives the bounds).
    pub fn from_config(cfg: &NmpcConfig, model: VesselParams) -> Self {
        let qp_tol = if cfg.mode == NmpcMode::Sqp {
            cfg.sqp_qp_tol
        } else {
            cfg.tol_gap
        };
        Self {
            horizon: cfg.horizon,
            dt_s: cfg.dt_s,
            weights: Weights {
                mu_floor: cfg.mu_floor,
                mu_gain: cfg.mu_gain,
                yaw_rate: cfg.yaw_rate_weight,
                tau_surge_per_n2: cfg.tau_surge_weight_per_n2,
                tau_yaw_per_nm2: cfg.tau_yaw_weight_per_nm2,
                slack_heading: cfg.slack_weight_heading,
                slack_surge: cfg.slack_weight_surge,
                slack_yaw_rate: cfg.slack_weight_yaw_rate,
            },
            bounds: Bounds::from_vessel(&model, cfg.surge_min_mps),
            relax_unreachable_yaw_rate: cfg.relax_unreachable_yaw_rate,
            relax_unreachable_surge: cfg.relax_unreachable_surge,
            rti_line_search: cfg.rti_line_search,
            course_reference: cfg.course_reference,
            model,
            mode: cfg.mode,
            formulation: cfg.formulation,
            qp: QpTolerances {
                gap: qp_tol,
                feas: if cfg.mode == NmpcMode::Sqp {
                    cfg.sqp_qp_tol
                } else {
                    cfg.tol_feas
                },
                max_iter: cfg.max_iter,
                time_limit_s: if cfg.time_limit_s > 0.0 {
                    cfg.time_limit_s
                } else {
                    f64::INFINITY
                },
                // SQP's 1e-10 tolerances need refined KKT solves; RTI's do not (tested).
                iterative_refinement: cfg.mode == NmpcMode::Sqp || cfg.iterative_refinement,
                max_step_fraction: cfg.max_step_fraction,
            },
            sqp: SqpSettings {
                max_iter: cfg.sqp_max_iter,
                kkt_tol: cfg.sqp_kkt_tol,
                time_budget_s: f64::INFINITY,
            },
        }
    }

    /// The defaults of `[nmpc]` with horizon `n` on the Telemetron model.
    pub fn paper(n: usize) -> Self {
        let cfg = NmpcConfig {
            horizon: n,
            ..Default::default()
        };
        Self::from_config(&cfg, VesselParams::telemetron())
    }
}

/// One OCP instance: what changes from sample to sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OcpInstance {
    /// Measured state `[x, y, psi, u, v, r]`, `psi` in [-pi, pi).
    pub x0: [f64; NX],
    /// Heading reference, shifted to within pi of `x0[2]`: `psi0 + wrap(psi_des - psi0)` \[rad\].
    pub heading_ref_rad: f64,
    /// Surge reference [m/s].
    pub surge_ref_mps: f64,
    /// Normalised field weight mu in [0, 1].
    pub weight_mu: f64,
    /// Disturbance `d` held over the horizon, body frame `[X, Y, N]` [N, N, N m].
    pub disturbance: [f64; 3],
}

impl OcpInstance {
    /// An instance for the measured state `x0` and guidance's desired heading and speed.
    ///
    /// The heading reference becomes `psi0 + wrap(psi_des - psi0)`, so the error is the short
    /// way round (175 deg to -170 deg is +15 deg, not -345 deg). `weight_mu` is clamped into
    /// [0, 1] (NaN counts as 0, "no field"); a non-finite disturbance counts as zero.
    pub fn new(
        x0: [f64; NX],
        heading_des_rad: f64,
        surge_des_mps: f64,
        weight_mu: f64,
        disturbance: [f64; 3],
    ) -> Self {
        let mut x0 = x0;
        x0[PSI] = wrap_pi(x0[PSI]);
        let mu = if weight_mu.is_finite() {
            weight_mu.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = if disturbance.iter().all(|v| v.is_finite()) {
            disturbance
        } else {
            [0.0; 3]
        };
        Self {
            x0,
            heading_ref_rad: x0[PSI] + wrap_pi(heading_des_rad - x0[PSI]),
            surge_ref_mps: surge_des_mps,
            weight_mu: mu,
            disturbance: d,
        }
    }

    /// `x_tilde = [0, 0, psi_ref - psi, u_ref - u, 0, r]`.
    pub fn error(&self, x: &[f64; NX]) -> [f64; NX] {
        [
            0.0,
            0.0,
            self.heading_ref_rad - x[PSI],
            self.surge_ref_mps - x[SURGE],
            0.0,
            x[YAW_RATE],
        ]
    }
}

/// Fastest reference speed below which no crab angle is applied \[m/s\]: the course of a boat
/// that hardly moves says nothing about its heading.
pub const CRAB_MIN_SPEED_MPS: f64 = 0.5;
/// Largest crab angle applied \[rad\] (30 deg).
pub const CRAB_MAX_RAD: f64 = std::f64::consts::FRAC_PI_6;

/// The sway speed at which the model's sway damping balances the sway disturbance `d_y`,
/// going straight (`r = 0`): `(Y_v + Y_|v|v |v|) v = d_y` [m/s].
pub fn steady_sway_mps(p: &VesselParams, d_y: f64) -> f64 {
    let (a, b) = (p.sway_damping_linear, p.sway_damping_quadratic);
    let f = d_y.abs();
    let v = if b > 0.0 {
        (-a + (a * a + 4.0 * b * f).sqrt()) / (2.0 * b)
    } else if a > 0.0 {
        f / a
    } else {
        0.0
    };
    v.copysign(d_y)
}

/// The crab angle `beta = atan2(v_ss, u_ref)` of the model's steady drift under `d`: the
/// angle between course and heading when the boat holds `u_ref` straight ahead. The NMPC's
/// model has no current; a current (and the steady sway push of wind and waves) reaches it
/// only through `d`, as the sway force that holds the over-ground drift `v_ss`. LOS guidance
/// asks for a course; holding `psi = chi_des` instead leaves the boat crabbing off the path by
/// `Delta tan(beta)` (12 m for 10 deg at a 66.7 m lookahead). 0 below
/// [`CRAB_MIN_SPEED_MPS`], clamped to [`CRAB_MAX_RAD`].
pub fn crab_angle_rad(p: &VesselParams, d: [f64; 3], u_ref: f64) -> f64 {
    let moving = u_ref.is_finite() && u_ref >= CRAB_MIN_SPEED_MPS;
    if !moving || !d[1].is_finite() {
        return 0.0;
    }
    steady_sway_mps(p, d[1])
        .atan2(u_ref)
        .clamp(-CRAB_MAX_RAD, CRAB_MAX_RAD)
}

/// A state and input trajectory over the horizon: `states[0..=N]`, `inputs[0..N]` (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// States `x_0..x_N`, heading continuous (not wrapped).
    pub states: Vec<[f64; NX]>,
    /// Inputs `tau_0..tau_{N-1}` `[N, N m]`.
    pub inputs: Vec<[f64; NU]>,
}

impl Trajectory {
    /// The forward simulation of `x0` under the constant input `tau`.
    pub fn simulate(s: &OcpSettings, x0: [f64; NX], tau: [f64; NU], d: [f64; 3]) -> Self {
        let mut states = Vec::with_capacity(s.horizon + 1);
        states.push(x0);
        for k in 0..s.horizon {
            let next = rk4::step(&s.model, &states[k], tau, d, s.dt_s);
            states.push(next);
        }
        Self {
            states,
            inputs: vec![tau; s.horizon],
        }
    }

    /// Horizon N.
    pub fn horizon(&self) -> usize {
        self.inputs.len()
    }

    /// Moves the trajectory one interval ahead: `x_k <- x_{k+1}`, `tau_k <- tau_{k+1}`, the last
    /// input repeated and the last state simulated with it.
    pub fn shift(&mut self, s: &OcpSettings, d: [f64; 3]) {
        let n = self.horizon();
        if n == 0 {
            return;
        }
        self.states.rotate_left(1);
        self.inputs.rotate_left(1);
        self.inputs[n - 1] = self.inputs[n.saturating_sub(2)];
        self.states[n] = rk4::step(&s.model, &self.states[n - 1], self.inputs[n - 1], d, s.dt_s);
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.states.iter().flatten().all(|v| v.is_finite())
            && self.inputs.iter().flatten().all(|v| v.is_finite())
    }
}

/// The NLP's cost at `traj` with the slacks at their optimum `xi = |x_tilde|`:
/// `sum_{k=0}^{N-1} x_tilde_k' (Q + W) x_tilde_k + tau_k' R tau_k`.
pub fn cost(s: &OcpSettings, inst: &OcpInstance, traj: &Trajectory) -> f64 {
    let q = s.weights.q_plus_w(inst.weight_mu);
    let r = s.weights.r_diag();
    let mut j = 0.0;
    for k in 0..s.horizon {
        let e = inst.error(&traj.states[k]);
        for i in 0..NX {
            j += q[i] * e[i] * e[i];
        }
        for i in 0..NU {
            j += r[i] * traj.inputs[k][i] * traj.inputs[k][i];
        }
    }
    j
}

/// The slacks the literal formulation reaches, `xi_k = |x_tilde_k|` (k = 0..N-1), into `out`.
pub fn optimal_slacks_into(inst: &OcpInstance, traj: &Trajectory, out: &mut Vec<[f64; NX]>) {
    out.clear();
    out.extend(
        traj.states[..traj.horizon()]
            .iter()
            .map(|x| inst.error(x).map(f64::abs)),
    );
}

/// Largest defect `|F(x_k, tau_k) - x_{k+1}|` over the horizon, heading to surge and yaw rate
/// (the states the QP carries), and the largest bound violation.
pub fn infeasibility(s: &OcpSettings, inst: &OcpInstance, traj: &Trajectory) -> (f64, f64) {
    let mut defect: f64 = (traj.states[0][PSI] - inst.x0[PSI]).abs();
    let mut violation: f64 = 0.0;
    let b = &s.bounds;
    for k in 0..s.horizon {
        let f = rk4::step(
            &s.model,
            &traj.states[k],
            traj.inputs[k],
            inst.disturbance,
            s.dt_s,
        );
        for i in PSI..NX {
            defect = defect.max((f[i] - traj.states[k + 1][i]).abs());
        }
        for j in 0..NU {
            let [lo, hi] = b.input(j);
            violation = violation
                .max(lo - traj.inputs[k][j])
                .max(traj.inputs[k][j] - hi);
        }
        let x = &traj.states[k + 1];
        violation = violation
            .max(b.surge_mps[0] - x[SURGE])
            .max(x[SURGE] - b.surge_mps[1])
            .max(b.yaw_rate_radps[0] - x[YAW_RATE])
            .max(x[YAW_RATE] - b.yaw_rate_radps[1]);
    }
    (defect, violation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_beyond_the_paper_switches_come_from_the_config() {
        let text = "name = \"x\"\nduration_s = 10.0\n[own_ship]\nstart = { north_m = 0.0, east_m = 0.0 }\nwaypoints = [{ north_m = 100.0, east_m = 0.0 }]\nspeed_mps = 5.0\n[nmpc]\nrelax_unreachable_yaw_rate = false\ncourse_reference = false\n";
        let scenario =
            fairway_scenario::Scenario::parse(text, std::path::Path::new("x.toml")).unwrap();
        let literal = OcpSettings::from_config(&scenario.nmpc, VesselParams::telemetron());
        assert!(!literal.relax_unreachable_yaw_rate && !literal.course_reference);
        let default = OcpSettings::from_config(&NmpcConfig::default(), VesselParams::telemetron());
        assert!(default.relax_unreachable_yaw_rate && default.course_reference);
    }

    #[test]
    fn heading_reference_takes_the_short_way_across_pi() {
        let x0 = [0.0, 0.0, 175f64.to_radians(), 7.0, 0.0, 0.0];
        let i = OcpInstance::new(x0, -170f64.to_radians(), 7.0, 0.0, [0.0; 3]);
        let e = i.error(&x0)[PSI];
        assert!((e - 15f64.to_radians()).abs() < 1e-12, "{}", e.to_degrees());
        let x0 = [0.0, 0.0, -175f64.to_radians(), 7.0, 0.0, 0.0];
        let i = OcpInstance::new(x0, 170f64.to_radians(), 7.0, 0.0, [0.0; 3]);
        assert!((i.error(&x0)[PSI] + 15f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn mu_is_clamped_and_nan_is_no_field() {
        let i = OcpInstance::new([0.0; NX], 0.0, 0.0, 3.0, [0.0; 3]);
        assert_eq!(i.weight_mu, 1.0);
        let i = OcpInstance::new([0.0; NX], 0.0, 0.0, f64::NAN, [f64::NAN; 3]);
        assert_eq!(i.weight_mu, 0.0);
        assert_eq!(i.disturbance, [0.0; 3]);
    }

    #[test]
    fn crab_angle_is_that_of_the_models_steady_drift_under_d() {
        let p = VesselParams::telemetron();
        assert_eq!(
            crab_angle_rad(&p, [0.0; 3], 7.0),
            0.0,
            "d = 0: heading is course"
        );
        // The steady sway balances the damping, and the model, driven by d_Y alone going
        // straight, settles there.
        for d_y in [3358.0, -800.0] {
            let v = steady_sway_mps(&p, d_y);
            let damping = fairway_model::dynamics::damping(&p, [7.0, v, 0.0])[1];
            assert!(
                (damping - d_y).abs() < 1e-9 * d_y.abs(),
                "{damping} vs {d_y}"
            );
            let mut x = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            for _ in 0..400 {
                x = rk4::step(&p, &x, [0.0, 0.0], [0.0, d_y, 0.0], 0.5);
            }
            assert!((x[4] - v).abs() < 1e-6, "{} vs {v}", x[4]);
            let beta = crab_angle_rad(&p, [0.0, d_y, 0.0], 7.0);
            assert!((beta - v.atan2(7.0)).abs() < 1e-12);
            assert_eq!(
                beta.signum(),
                d_y.signum(),
                "pushed to starboard: bow to port of course"
            );
        }
        // Scenario 5's estimate: 1.25 m/s of drift, 10 deg at 7 m/s.
        let beta = crab_angle_rad(&p, [0.0, 3358.0, 0.0], 7.0).to_degrees();
        assert!((beta - 10.1).abs() < 0.1, "{beta}");
        // Clamped, and off when (nearly) stopped or with nonsense.
        assert_eq!(crab_angle_rad(&p, [0.0, 1e6, 0.0], 7.0), CRAB_MAX_RAD);
        assert_eq!(crab_angle_rad(&p, [0.0, 3358.0, 0.0], 0.2), 0.0);
        assert_eq!(crab_angle_rad(&p, [0.0, f64::NAN, 0.0], 7.0), 0.0);
        assert_eq!(crab_angle_rad(&p, [0.0, 3358.0, 0.0], f64::NAN), 0.0);
    }

    #[test]
    fn shift_moves_one_interval() {
        let s = OcpSettings::paper(10);
        let x0 = [0.0, 0.0, 3.1, 5.0, 0.0, 0.1];
        let mut t = Trajectory::simulate(&s, x0, [5000.0, 500.0], [0.0; 3]);
        let second = t.states[1];
        t.shift(&s, [0.0; 3]);
        assert_eq!(t.states[0], second);
        assert_eq!(t.states.len(), 11);
        assert_eq!(t.inputs[9], [5000.0, 500.0]);
    }
}
