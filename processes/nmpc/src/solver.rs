//! The NMPC solver: real-time iteration or SQP on one OCP, warm-started from the shifted
//! previous solution. Plain logic: no IPC, no clock except the wall-time measurement of solves.
// Index loops mirror the math (x_k[i], A[i][j]); iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use crate::ocp::{self, Bounds, OcpInstance, OcpSettings, Trajectory, PSI, SURGE};
use crate::qp::{self, FastQp, LiteralQp, Qp, QpBuildError};
use crate::rk4::{self, Interval, NU, NX};
use fairway_model::dynamics::surge_force_for_speed;
use fairway_scenario::nmpc::{NmpcFormulation, NmpcMode};
use fairway_types::SolverOutcome;
use serde::Serialize;
use std::time::Instant;

/// Errors creating an [`Nmpc`].
#[derive(Debug, thiserror::Error)]
pub enum NmpcNewError {
    /// The horizon is 0 or beyond the plan's capacity.
    #[error("horizon {0} out of range 1..={max}", max = fairway_types::MAX_HORIZON)]
    Horizon(usize),
    /// SQP needs the fast formulation (its KKT residual is defined on it).
    #[error("mode sqp needs the fast formulation")]
    SqpNeedsFast,
    /// The solver could not be built.
    #[error(transparent)]
    Qp(#[from] QpBuildError),
}

/// Errors replacing the linearisation point.
#[derive(Debug, thiserror::Error)]
pub enum SetGuessError {
    /// The trajectory's horizon differs from the OCP's.
    #[error("guess has horizon {found}, the OCP {expected}")]
    Horizon {
        /// The OCP's horizon.
        expected: usize,
        /// The guess's.
        found: usize,
    },
    /// The trajectory holds NaN or infinity.
    #[error("guess is not finite")]
    NotFinite,
}

/// What one solve did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolveReport {
    /// The outcome; `Solved` / `AlmostSolved` mean the new plan is applied.
    #[serde(serialize_with = "serialize_outcome")]
    pub outcome: SolverOutcome,
    /// Interior-point iterations, summed over SQP iterations.
    pub iterations: u32,
    /// QPs solved (1 for RTI).
    pub sqp_iterations: u32,
    /// Wall time of the whole step: linearisation, QP updates and solves, line search \[s\].
    pub solve_time_s: f64,
    /// Wall time inside clarabel's `solve()` alone \[s\].
    pub qp_time_s: f64,
    /// The NLP cost of the plan.
    pub cost: f64,
    /// SQP: the NLP's KKT residual at the final iterate; RTI: clarabel's residual of the QP.
    pub kkt_residual: f64,
    /// SQP: KKT residual below the tolerance; RTI: the QP solved.
    pub converged: bool,
    /// Length of the last step taken along the QP's direction (1 a full step; below 1 the
    /// merit line search shortened it; NaN without a step).
    pub step: f64,
}

fn serialize_outcome<S: serde::Serializer>(o: &SolverOutcome, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(outcome_name(*o))
}

/// The name of an outcome, as written to JSON.
pub fn outcome_name(o: SolverOutcome) -> &'static str {
    match o {
        SolverOutcome::Solved => "Solved",
        SolverOutcome::AlmostSolved => "AlmostSolved",
        SolverOutcome::Infeasible => "Infeasible",
        SolverOutcome::Limit => "Limit",
        SolverOutcome::Failed => "Failed",
        SolverOutcome::NotRun => "NotRun",
    }
}

impl SolveReport {
    /// Whether the new plan is applied.
    pub fn applied(&self) -> bool {
        qp::applies(self.outcome)
    }
}

/// Armijo constant of the SQP line search.
const ARMIJO: f64 = 1e-4;
/// Relative rounding allowance of the line search's decrease test.
const MERIT_ROUNDING: f64 = 1e-10;
/// Armijo constant of the RTI's step-size rule: a full step passes if the rollout's cost falls
/// by at least a quarter of the QP's first-order prediction (an exact quadratic model gives
/// half). Measured on `nmpc-stress`: 1e-4 still let 24 of 69 rudder reversals through under
/// the 8 kN head force, 0.25 leaves 1; 0.4 starts shortening steps in the nominal loops.
const RTI_ARMIJO: f64 = 0.25;
/// Smallest RTI step length tried.
const RTI_MIN_STEP: f64 = 1.0 / 16.0;
/// Smallest SQP step length tried.
const MIN_STEP: f64 = 1.0 / 1024.0;
/// SQP stops when this many iterates in a row have not lowered the best KKT residual (and
/// applies the best one): past that it is cycling, not converging.
const SQP_STALL_ITERS: u32 = 3;

/// The NMPC: its OCP settings, one clarabel solver built at construction, the linearisation
/// point (the shifted previous plan) and the last plan.
pub struct Nmpc {
    s: OcpSettings,
    qp: Qp,
    lin: Vec<Interval>,
    guess: Trajectory,
    has_guess: bool,
    plan: Trajectory,
    prediction: Trajectory,
    full_step: Trajectory,
    trial: Trajectory,
    best: Trajectory,
    multipliers: Vec<f64>,
    slacks: Vec<[f64; NX]>,
}

impl std::fmt::Debug for Nmpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Nmpc")
            .field("settings", &self.s)
            .field("qp_size", &self.qp.size())
            .finish_non_exhaustive()
    }
}

impl Nmpc {
    /// Builds the solver (once) on a nominal instance: straight ahead at 5 m/s.
    ///
    /// # Errors
    /// [`NmpcNewError`].
    pub fn new(s: OcpSettings) -> Result<Self, NmpcNewError> {
        if s.horizon == 0 || s.horizon > fairway_types::MAX_HORIZON {
            return Err(NmpcNewError::Horizon(s.horizon));
        }
        if s.mode == NmpcMode::Sqp && s.formulation != NmpcFormulation::Fast {
            return Err(NmpcNewError::SqpNeedsFast);
        }
        let x0 = [0.0, 0.0, 0.0, 5.0, 0.0, 0.0];
        let inst = OcpInstance::new(x0, 0.0, 5.0, 0.0, [0.0; 3]);
        let mut guess = initial_guess(&s, &inst);
        let lin = linearise(&s, &inst, &mut guess, true);
        let qp = match s.formulation {
            NmpcFormulation::Fast => Qp::Fast(Box::new(FastQp::new(&s, &inst, &guess, &lin)?)),
            NmpcFormulation::Literal => {
                Qp::Literal(Box::new(LiteralQp::new(&s, &inst, &guess, &lin)?))
            }
        };
        Ok(Self {
            plan: guess.clone(),
            prediction: guess.clone(),
            full_step: guess.clone(),
            trial: guess.clone(),
            best: guess.clone(),
            guess,
            has_guess: false,
            lin,
            qp,
            multipliers: Vec::new(),
            slacks: Vec::new(),
            s,
        })
    }

    /// The OCP settings.
    pub fn settings(&self) -> &OcpSettings {
        &self.s
    }

    /// Replaces the bounds from the next solve on: only the QP's right-hand side changes, so
    /// any bound (even an infeasible one, to test the fallback) keeps the solver's pattern.
    pub fn set_bounds(&mut self, bounds: Bounds) {
        self.s.bounds = bounds;
    }

    /// Switches the relaxation of unreachable surge bounds ([`crate::qp::SurgeReach`]) from
    /// the next solve on (false: the paper's hard bounds).
    pub fn set_relax_unreachable_surge(&mut self, relax: bool) {
        self.s.relax_unreachable_surge = relax;
    }

    /// Switches the relaxation of unreachable yaw-rate bounds ([`crate::qp::YawRateReach`])
    /// from the next solve on (false: the paper's hard bounds); the pattern is kept.
    pub fn set_relax_unreachable_yaw_rate(&mut self, relax: bool) {
        self.s.relax_unreachable_yaw_rate = relax;
    }

    /// Sets the SQP's wall-time budget per solve \[s\] (0 or infinity: none). The process
    /// sets it only in realtime; in lockstep outcomes must depend on iterations alone.
    pub fn set_sqp_time_budget(&mut self, budget_s: f64) {
        self.s.sqp.time_budget_s = if budget_s > 0.0 {
            budget_s
        } else {
            f64::INFINITY
        };
    }

    /// QP variables and constraint rows.
    pub fn qp_size(&self) -> (usize, usize) {
        self.qp.size()
    }

    /// The plan of the last solve: the new solution, or the shifted previous plan after a
    /// failure. `plan().inputs[0]` is the input to apply now.
    pub fn plan(&self) -> &Trajectory {
        &self.plan
    }

    /// The model's prediction under the last plan's inputs: their simulation from the measured
    /// state (the NLP-consistent trajectory; after an RTI step the plan's own states are the
    /// QP's linear prediction, which drifts from it in hard turns). This is what the process
    /// publishes as the predicted trajectory.
    pub fn prediction(&self) -> &Trajectory {
        &self.prediction
    }

    /// The slacks of the last plan: the literal QP's `xi`, or `|x_tilde|` for the fast one
    /// (where they are eliminated at that value).
    pub fn slacks(&self) -> &[[f64; NX]] {
        &self.slacks
    }

    /// The linearisation point the next solve starts from (`None` before the first solve or
    /// after [`Nmpc::forget_guess`]).
    pub fn guess(&self) -> Option<&Trajectory> {
        self.has_guess.then_some(&self.guess)
    }

    /// Replaces the linearisation point of the next solve. Only its inputs matter: the states
    /// are rolled out from the measurement then.
    ///
    /// # Errors
    /// [`SetGuessError`].
    pub fn set_guess(&mut self, guess: &Trajectory) -> Result<(), SetGuessError> {
        if guess.horizon() != self.s.horizon || guess.states.len() != self.s.horizon + 1 {
            return Err(SetGuessError::Horizon {
                expected: self.s.horizon,
                found: guess.horizon(),
            });
        }
        if !guess.is_finite() {
            return Err(SetGuessError::NotFinite);
        }
        self.guess.clone_from(guess);
        self.has_guess = true;
        Ok(())
    }

    /// Drops the linearisation point: the next solve starts from a forward simulation at the
    /// measured speed (after a fallback period, when the old plan says nothing any more).
    pub fn forget_guess(&mut self) {
        self.has_guess = false;
    }

    /// One sample: RTI (one QP) or SQP (to convergence), from the shifted previous plan.
    ///
    /// The linearisation point is the guess's inputs (the previous plan's, shifted) rolled out
    /// from `inst.x0`. On success the plan is the new solution; otherwise it is that shifted
    /// previous plan, so `plan().inputs[0]` is its next input. Either way the next guess is the
    /// plan shifted by one interval.
    pub fn solve(&mut self, inst: &OcpInstance) -> SolveReport {
        let start = Instant::now();
        if !self.has_guess || !self.guess.is_finite() {
            self.guess = initial_guess(&self.s, inst);
        }
        // The linearisation point: the shifted inputs rolled out from the measurement.
        self.guess.states[0] = inst.x0;
        linearise_into(&self.s, inst, &mut self.guess, &mut self.lin, true);
        let mut report = match self.s.mode {
            NmpcMode::Rti => self.rti(inst),
            NmpcMode::Sqp => self.sqp(inst),
        };
        if report.applied() && !self.plan.is_finite() {
            report.outcome = SolverOutcome::Failed;
            report.converged = false;
        }
        if !report.applied() {
            self.plan.clone_from(&self.guess);
            ocp::optimal_slacks_into(inst, &self.plan, &mut self.slacks);
        }
        report.cost = ocp::cost(&self.s, inst, &self.plan);
        self.prediction.inputs.clone_from(&self.plan.inputs);
        self.prediction.states[0] = inst.x0;
        for k in 0..self.s.horizon {
            self.prediction.states[k + 1] = rk4::step(
                &self.s.model,
                &self.prediction.states[k],
                self.prediction.inputs[k],
                inst.disturbance,
                self.s.dt_s,
            );
        }
        self.guess.clone_from(&self.plan);
        self.guess.shift(&self.s, inst.disturbance);
        self.has_guess = true;
        report.solve_time_s = start.elapsed().as_secs_f64();
        report
    }

    fn rti(&mut self, inst: &OcpInstance) -> SolveReport {
        let mut report = SolveReport {
            outcome: SolverOutcome::Failed,
            iterations: 0,
            sqp_iterations: 1,
            solve_time_s: 0.0,
            qp_time_s: 0.0,
            cost: f64::NAN,
            kkt_residual: f64::NAN,
            converged: false,
            step: f64::NAN,
        };
        if self
            .qp
            .update(&self.s, inst, &self.guess, &self.lin)
            .is_err()
        {
            return report;
        }
        let r = self.qp.solve();
        report.outcome = r.outcome;
        report.iterations = r.iterations;
        report.qp_time_s = r.solve_time_s;
        report.kkt_residual = r.residual;
        report.converged = qp::applies(r.outcome);
        if report.converged {
            report.step = 1.0;
            match &self.qp {
                Qp::Fast(q) if self.s.rti_line_search => {
                    q.step_into(&self.guess, &self.lin, &mut self.full_step);
                    // The guess is a rollout (no defects): the step's slope is the cost's.
                    let slope = q.gradient_dot(q.primal());
                    report.step = rti_line_search(
                        &self.s,
                        inst,
                        slope,
                        (&self.guess, &self.full_step),
                        &mut self.plan,
                    );
                    ocp::optimal_slacks_into(inst, &self.plan, &mut self.slacks);
                }
                Qp::Fast(q) => {
                    q.step_into(&self.guess, &self.lin, &mut self.plan);
                    ocp::optimal_slacks_into(inst, &self.plan, &mut self.slacks);
                }
                Qp::Literal(q) => self.slacks = q.step_into(&self.guess, &mut self.plan),
            }
        }
        report
    }

    fn sqp(&mut self, inst: &OcpInstance) -> SolveReport {
        let start = Instant::now();
        let mut report = SolveReport {
            outcome: SolverOutcome::Failed,
            iterations: 0,
            sqp_iterations: 0,
            solve_time_s: 0.0,
            qp_time_s: 0.0,
            cost: f64::NAN,
            kkt_residual: f64::NAN,
            converged: false,
            step: f64::NAN,
        };
        // The iterate lives in `plan`; the guess stays the fallback.
        self.plan.clone_from(&self.guess);
        let mut rho: f64 = 0.0;
        let max_iter = self.s.sqp.max_iter;
        // The best iterate by KKT residual, and how many iterates in a row have not beaten it.
        let mut best_kkt = f64::INFINITY;
        let mut stalled = 0;
        for j in 0..=max_iter {
            if j > 0 {
                linearise_into(&self.s, inst, &mut self.plan, &mut self.lin, false);
            }
            let Qp::Fast(fast) = &mut self.qp else {
                return report;
            };
            // The relaxed bounds of the first linearisation stay for the whole solve.
            let updated = if j == 0 {
                fast.update(&self.s, inst, &self.plan, &self.lin)
            } else {
                fast.update_frozen(&self.s, inst, &self.plan, &self.lin)
            };
            if updated.is_err() {
                report.outcome = SolverOutcome::Failed;
                break;
            }
            if j > 0 {
                let kkt = fast.kkt_residual(&self.multipliers);
                report.kkt_residual = kkt;

                if kkt < self.s.sqp.kkt_tol {
                    report.converged = true;
                    break;
                }
                if kkt < best_kkt {
                    best_kkt = kkt;
                    self.best.clone_from(&self.plan);
                    stalled = 0;
                } else {
                    stalled += 1;
                }
                let over_budget = start.elapsed().as_secs_f64() >= self.s.sqp.time_budget_s;
                if j == max_iter || stalled >= SQP_STALL_ITERS || over_budget {
                    break;
                }
            }
            let r = fast.solve();
            report.iterations += r.iterations;
            report.qp_time_s += r.solve_time_s;
            report.sqp_iterations += 1;
            if !qp::applies(r.outcome) {
                // A later QP failing leaves the last accepted iterate, which is at least one
                // full RTI step: apply it (not converged). The first failing is a failure.
                report.outcome = if j == 0 {
                    r.outcome
                } else {
                    SolverOutcome::AlmostSolved
                };
                break;
            }
            report.outcome = SolverOutcome::Solved;
            fast.step_into(&self.plan, &self.lin, &mut self.full_step);
            let z = fast.duals();
            rho = rho.max(1.1 * fast.max_eq_dual(z));
            let slope = fast.gradient_dot(fast.primal())
                - rho * defect_l1(fast_b_eq(&self.lin, &self.plan));
            let alpha = line_search(
                &self.s,
                inst,
                rho,
                slope,
                (&self.plan, &self.full_step),
                &mut self.trial,
            );
            report.step = alpha;

            if j == 0 || self.multipliers.len() != z.len() {
                self.multipliers.clear();
                self.multipliers.extend_from_slice(z);
            } else {
                for (m, zi) in self.multipliers.iter_mut().zip(z) {
                    *m += alpha * (zi - *m);
                }
            }
            std::mem::swap(&mut self.plan, &mut self.trial);
        }
        if !report.converged && best_kkt < report.kkt_residual {
            // Stopped without converging: the best iterate seen, not the last.
            self.plan.clone_from(&self.best);
            report.kkt_residual = best_kkt;
        }
        if report.converged || report.outcome == SolverOutcome::AlmostSolved {
            report.outcome = if report.converged {
                SolverOutcome::Solved
            } else {
                SolverOutcome::AlmostSolved
            };
        } else if report.outcome == SolverOutcome::Solved {
            // Stopped (limit, stall or budget) with every QP solved: apply, flagged as not
            // converged.
            report.outcome = SolverOutcome::AlmostSolved;
        }
        if qp::applies(report.outcome) {
            // Positions by exact integration of the converged heading and velocities.
            for k in 0..self.s.horizon {
                let f = rk4::step(
                    &self.s.model,
                    &self.plan.states[k],
                    self.plan.inputs[k],
                    inst.disturbance,
                    self.s.dt_s,
                );
                self.plan.states[k + 1][0] = f[0];
                self.plan.states[k + 1][1] = f[1];
            }
            ocp::optimal_slacks_into(inst, &self.plan, &mut self.slacks);
        }
        report
    }
}

/// Backtracking Armijo line search on `merit(., rho)` from `from` towards `full` (the QP's
/// step, of directional derivative `slope`): the first of `alpha = 1, 1/2, ..` down to
/// [`MIN_STEP`] with sufficient decrease, blended into `out`. Returns `alpha`; a full step is
/// copied as it is (no blend rounding).
fn line_search(
    s: &OcpSettings,
    inst: &OcpInstance,
    rho: f64,
    slope: f64,
    (from, full): (&Trajectory, &Trajectory),
    out: &mut Trajectory,
) -> f64 {
    let phi0 = merit(s, inst, from, rho);
    // Near convergence both the decrease and the slope vanish into rounding; a step that only
    // loses to rounding is not a worse one.
    let rounding = MERIT_ROUNDING * phi0.abs().max(1.0);
    let mut alpha = 1.0;
    loop {
        if alpha == 1.0 {
            out.clone_from(full);
        } else {
            blend(from, full, alpha, out);
        }
        let phi = merit(s, inst, out, rho);
        if phi <= phi0 + ARMIJO * alpha * slope.min(0.0) + rounding || alpha <= MIN_STEP {
            return alpha;
        }
        alpha *= 0.5;
    }
}

/// The RTI's step-size rule: backtracking Armijo on the cost of the model's rollout of the
/// inputs `from + alpha (full - from)` (`from` is itself a rollout, so `slope`, the QP's
/// predicted directional derivative of `J`, is the rollout's too). The first of `alpha = 1,
/// 1/2, ..` down to [`RTI_MIN_STEP`] with sufficient decrease goes to `out`: a full step as
/// the QP gave it (its linear states, as without the rule), a shorter one as its rollout.
fn rti_line_search(
    s: &OcpSettings,
    inst: &OcpInstance,
    slope: f64,
    (from, full): (&Trajectory, &Trajectory),
    out: &mut Trajectory,
) -> f64 {
    let j0 = ocp::cost(s, inst, from);
    let rounding = MERIT_ROUNDING * j0.abs().max(1.0);
    let mut alpha = 1.0;
    loop {
        out.states[0] = from.states[0];
        for k in 0..s.horizon {
            for j in 0..NU {
                out.inputs[k][j] =
                    from.inputs[k][j] + alpha * (full.inputs[k][j] - from.inputs[k][j]);
            }
            out.states[k + 1] = rk4::step(
                &s.model,
                &out.states[k],
                out.inputs[k],
                inst.disturbance,
                s.dt_s,
            );
        }
        let j = ocp::cost(s, inst, out);
        if j <= j0 + RTI_ARMIJO * alpha * slope.min(0.0) + rounding || alpha <= RTI_MIN_STEP {
            if alpha == 1.0 {
                out.clone_from(full);
            }
            return alpha;
        }
        alpha *= 0.5;
    }
}

/// `J + rho |h|_1` with `h` the defects of heading, surge, sway and yaw rate.
fn merit(s: &OcpSettings, inst: &OcpInstance, w: &Trajectory, rho: f64) -> f64 {
    let mut h1 = 0.0;
    for k in 0..s.horizon {
        let f = rk4::step(
            &s.model,
            &w.states[k],
            w.inputs[k],
            inst.disturbance,
            s.dt_s,
        );
        for i in PSI..NX {
            h1 += (f[i] - w.states[k + 1][i]).abs();
        }
    }
    ocp::cost(s, inst, w) + rho * h1
}

/// The reduced defects `F(x_k, tau_k) - x_{k+1}` (heading .. yaw rate) at the linearisation.
fn fast_b_eq<'a>(lin: &'a [Interval], w: &'a Trajectory) -> impl Iterator<Item = f64> + 'a {
    lin.iter()
        .enumerate()
        .flat_map(move |(k, iv)| (PSI..NX).map(move |i| iv.next[i] - w.states[k + 1][i]))
}

fn defect_l1(h: impl Iterator<Item = f64>) -> f64 {
    h.map(f64::abs).sum()
}

/// `out = a + alpha (b - a)`.
fn blend(a: &Trajectory, b: &Trajectory, alpha: f64, out: &mut Trajectory) {
    for (o, (x, y)) in out.states.iter_mut().zip(a.states.iter().zip(&b.states)) {
        for i in 0..NX {
            o[i] = x[i] + alpha * (y[i] - x[i]);
        }
    }
    for (o, (x, y)) in out.inputs.iter_mut().zip(a.inputs.iter().zip(&b.inputs)) {
        for j in 0..NU {
            o[j] = x[j] + alpha * (y[j] - x[j]);
        }
    }
}

/// A first linearisation point: the measured state carried on at the force that holds its
/// speed against the disturbance's surge force, the rudder cancelling its yaw moment (both
/// clamped to the inputs' bounds; in calm water the calm-water force and rudder amidships).
///
/// With the rudder amidships under a steady yaw moment the guess spins up, and the QP
/// linearised there can be infeasible with the paper's hard yaw-rate bound although the NLP is
/// not (a 2 kN m moment failed every cold start; `stress` family `cold_yaw_moment`).
pub fn initial_guess(s: &OcpSettings, inst: &OcpInstance) -> Trajectory {
    let d = inst.disturbance;
    let tau = s.bounds.clamp_input([
        surge_force_for_speed(&s.model, inst.x0[SURGE]) - d[0],
        -d[2],
    ]);
    Trajectory::simulate(s, inst.x0, tau, inst.disturbance)
}

/// The shooting intervals at `guess`; with `rollout` the guess's states are first replaced by
/// the simulation of its inputs from its first state (then every defect is zero).
pub fn linearise(
    s: &OcpSettings,
    inst: &OcpInstance,
    guess: &mut Trajectory,
    rollout: bool,
) -> Vec<Interval> {
    let mut lin = Vec::with_capacity(s.horizon);
    linearise_into(s, inst, guess, &mut lin, rollout);
    lin
}

fn linearise_into(
    s: &OcpSettings,
    inst: &OcpInstance,
    guess: &mut Trajectory,
    lin: &mut Vec<Interval>,
    rollout: bool,
) {
    lin.clear();
    for k in 0..s.horizon {
        let iv = rk4::interval(
            &s.model,
            &guess.states[k],
            guess.inputs[k],
            inst.disturbance,
            s.dt_s,
        );
        if rollout {
            guess.states[k + 1] = iv.next;
        }
        lin.push(iv);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_model::params::VesselParams;
    use fairway_scenario::nmpc::NmpcConfig;

    fn settings(mode: NmpcMode, n: usize) -> OcpSettings {
        let cfg = NmpcConfig {
            horizon: n,
            mode,
            ..Default::default()
        };
        OcpSettings::from_config(&cfg, VesselParams::telemetron().with_model_error(1.05))
    }

    fn hard() -> OcpInstance {
        OcpInstance::new(
            [50.0, 20.0, 0.2, 5.0, 0.3, 0.05],
            120f64.to_radians(),
            8.0,
            0.5,
            [300.0, -600.0, 150.0],
        )
    }

    #[test]
    fn sqp_reaches_a_kkt_point() {
        let s = settings(NmpcMode::Sqp, 40);
        let mut sqp = Nmpc::new(s.clone()).unwrap();
        let inst = hard();
        let r = sqp.solve(&inst);
        assert_eq!(r.outcome, SolverOutcome::Solved, "{r:?}");
        assert!(r.converged && r.kkt_residual < s.sqp.kkt_tol, "{r:?}");
        assert!(
            r.sqp_iterations > 1,
            "a cold start needs more than one QP: {r:?}"
        );
        let (defect, violation) = ocp::infeasibility(&s, &inst, sqp.plan());
        assert!(defect < 1e-6 && violation < 1e-9, "{defect} {violation}");

        // Independent of the residual's definition: a QP linearised at a KKT point of the NLP
        // does not move it.
        let mut t = settings(NmpcMode::Rti, 40);
        t.qp.gap = 1e-11;
        t.qp.feas = 1e-11;
        t.qp.iterative_refinement = true;
        let mut rti = Nmpc::new(t).unwrap();
        rti.set_guess(sqp.plan()).unwrap();
        let r2 = rti.solve(&inst);
        assert!(r2.applied());
        let du = rti
            .plan()
            .inputs
            .iter()
            .zip(&sqp.plan().inputs)
            .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
            .fold(0.0, f64::max);
        assert!(
            du < 1e-2,
            "the RTI step from the SQP solution moved inputs by {du} N"
        );
        // The SQP optimum is no worse than the feasible trajectory one RTI step from the same
        // cold start leads to (its inputs simulated; the QP's own states are only linear).
        let mut cold = Nmpc::new(settings(NmpcMode::Rti, 40)).unwrap();
        assert!(cold.solve(&inst).applied());
        let rollout = cold.prediction().clone();
        let (_, viol) = ocp::infeasibility(&s, &inst, &rollout);
        let j_rti = ocp::cost(&s, &inst, &rollout);
        if viol < 1e-9 {
            assert!(r.cost <= j_rti * (1.0 + 1e-9), "{} vs {j_rti}", r.cost);
        }
        assert!(r.cost <= 1.01 * j_rti, "{} vs {j_rti}", r.cost);
    }

    #[test]
    fn failed_solve_keeps_the_shifted_previous_plan() {
        let mut n = Nmpc::new(settings(NmpcMode::Rti, 20)).unwrap();
        let inst = hard();
        assert!(n.solve(&inst).applied());
        let next_input = n.plan().inputs[1];
        let good = n.settings().bounds;
        let mut bad = good;
        bad.surge_mps = [20.0, 25.0];
        n.set_bounds(bad);
        n.set_relax_unreachable_surge(false);
        let r = n.solve(&inst);
        assert_eq!(r.outcome, SolverOutcome::Infeasible);
        assert_eq!(n.plan().inputs[0], next_input);
        n.set_bounds(good);
        assert!(n.solve(&inst).applied());
    }

    #[test]
    fn an_unreachable_yaw_rate_bound_is_relaxed_not_infeasible() {
        // Turning at 22 deg/s with 2000 N m of disturbance moment pushing the turn on: the
        // rudder's 2580 N m slows it by about 2 deg/s per interval, so |r_1| <= 15 deg/s is out of
        // reach. The paper's hard bound is infeasible; the relaxed one counter-steers fully
        // until the yaw rate is back inside, and keeps it there.
        let x0 = [0.0, 0.0, 0.3, 6.0, -0.5, 22f64.to_radians()];
        let inst = OcpInstance::new(x0, 80f64.to_radians(), 6.0, 0.0, [0.0, 1500.0, 2000.0]);
        for mode in [NmpcMode::Rti, NmpcMode::Sqp] {
            let mut n = Nmpc::new(settings(mode, 30)).unwrap();
            n.set_relax_unreachable_yaw_rate(false);
            let r = n.solve(&inst);
            assert_eq!(r.outcome, SolverOutcome::Infeasible, "{mode:?}");
            n.forget_guess();
            n.set_relax_unreachable_yaw_rate(true);
            let r = n.solve(&inst);
            assert!(r.applied(), "{mode:?}: {r:?}");
            let s = n.settings().clone();
            let rmax = s.bounds.yaw_rate_radps[1];
            let tau_max = s.bounds.tau_yaw_nm[1];
            let p = n.prediction();
            let back = p.states[1..]
                .iter()
                .position(|x| x[5] <= rmax + 1e-4)
                .expect("the yaw rate gets back inside its bound");
            assert!(back >= 2, "back inside at k = {}", back + 1);
            for k in 0..back {
                assert!(p.inputs[k][1] < -tau_max + 1.0, "k {k}: {:?}", p.inputs[k]);
                assert!(p.states[k + 1][5] < p.states[k][5], "k {k}: slowing down");
            }
            for x in &p.states[back + 1..] {
                assert!(x[5].abs() <= rmax + 1e-4, "{mode:?}: {x:?}");
            }
        }
    }

    #[test]
    fn set_guess_checks_horizon_and_finiteness() {
        let mut n = Nmpc::new(settings(NmpcMode::Rti, 10)).unwrap();
        let s = settings(NmpcMode::Rti, 11);
        let g = initial_guess(&s, &hard());
        assert!(matches!(
            n.set_guess(&g),
            Err(SetGuessError::Horizon { .. })
        ));
        let mut g = initial_guess(n.settings(), &hard());
        g.inputs[3][0] = f64::NAN;
        assert!(matches!(n.set_guess(&g), Err(SetGuessError::NotFinite)));
        let cfg = NmpcConfig {
            mode: NmpcMode::Sqp,
            formulation: NmpcFormulation::Literal,
            ..Default::default()
        };
        let s = OcpSettings::from_config(&cfg, VesselParams::telemetron());
        assert!(matches!(Nmpc::new(s), Err(NmpcNewError::SqpNeedsFast)));
    }
}
