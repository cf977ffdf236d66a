//! The QP of one (RTI or SQP) iteration, in two formulations, on one clarabel solver each.
//!
//! Both are written in deviations `delta` from the linearisation point (the shifted previous
//! solution), with inputs in kN / kN m. Each builds its sparsity pattern once, keeps every
//! structurally possible entry (explicit zeros included) and afterwards only overwrites values,
//! so clarabel's symbolic factorisation and equilibration survive every update
//! (`presolve_enable = false`, `input_sparse_dropzeros = false`). See the crate docs for the
//! two formulations written out.
#![allow(non_snake_case)]
// Index loops mirror the math (x_k[i], A[i][j]); iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

use crate::ocp::{OcpInstance, OcpSettings, QpTolerances, Trajectory, PSI, SURGE, YAW_RATE};
use crate::rk4::{Interval, NU, NX};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
};
use fairway_types::SolverOutcome;
use std::time::Instant;

/// Newtons per QP input unit: the QP works in kN and kN m, so inputs and states are within a
/// few orders of magnitude of each other (with newtons clarabel needs more iterations).
pub const TAU_SCALE: f64 = 1000.0;

/// Errors building a QP.
#[derive(Debug, thiserror::Error)]
pub enum QpBuildError {
    /// clarabel refused the problem or the settings.
    #[error("clarabel setup failed: {0}")]
    Solver(String),
}

/// Errors updating a QP in place.
#[derive(Debug, thiserror::Error)]
pub enum QpUpdateError {
    /// clarabel refused the update (a changed sparsity pattern would be a bug here).
    #[error("clarabel data update failed: {0}")]
    Update(String),
}

/// What one QP solve gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpResult {
    /// The outcome, mapped from clarabel's status.
    pub outcome: SolverOutcome,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of `solve()` alone \[s\].
    pub solve_time_s: f64,
    /// `max(res_primal, res_dual)` of clarabel's last iterate.
    pub residual: f64,
}

/// Maps every clarabel status: Solved and AlmostSolved apply, everything else does not.
pub fn outcome_of(status: SolverStatus) -> SolverOutcome {
    match status {
        SolverStatus::Solved => SolverOutcome::Solved,
        SolverStatus::AlmostSolved => SolverOutcome::AlmostSolved,
        SolverStatus::PrimalInfeasible
        | SolverStatus::DualInfeasible
        | SolverStatus::AlmostPrimalInfeasible
        | SolverStatus::AlmostDualInfeasible => SolverOutcome::Infeasible,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => SolverOutcome::Limit,
        SolverStatus::Unsolved
        | SolverStatus::NumericalError
        | SolverStatus::InsufficientProgress
        | SolverStatus::CallbackTerminated => SolverOutcome::Failed,
    }
}

/// Whether an outcome's solution is applied.
pub fn applies(outcome: SolverOutcome) -> bool {
    outcome.is_solution()
}

/// clarabel settings for in-place updates.
fn clarabel_settings(tol: &QpTolerances) -> Result<DefaultSettings<f64>, QpBuildError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(tol.gap)
        .tol_gap_rel(tol.gap)
        .tol_feas(tol.feas)
        .max_iter(tol.max_iter)
        .time_limit(tol.time_limit_s)
        .iterative_refinement_enable(tol.iterative_refinement)
        .max_step_fraction(tol.max_step_fraction)
        .build()
        .map_err(|e| QpBuildError::Solver(e.to_string()))
}

/// A sparsity pattern collected entry by entry; each entry gets a slot that later writes go to.
struct Pattern {
    m: usize,
    n: usize,
    entries: Vec<(usize, usize)>,
}

impl Pattern {
    fn new(m: usize, n: usize) -> Self {
        Self {
            m,
            n,
            entries: Vec::new(),
        }
    }

    /// Adds entry `(row, col)` and returns its slot.
    fn add(&mut self, row: usize, col: usize) -> usize {
        debug_assert!(row < self.m && col < self.n);
        self.entries.push((row, col));
        self.entries.len() - 1
    }

    /// The CSC matrix (all values 0) and, per slot, its index into `nzval`.
    fn build(self) -> (CscMatrix<f64>, Vec<usize>) {
        let mut order: Vec<usize> = (0..self.entries.len()).collect();
        order.sort_by_key(|&s| (self.entries[s].1, self.entries[s].0));
        let mut colptr = vec![0usize; self.n + 1];
        let mut rowval = Vec::with_capacity(order.len());
        let mut nz_of_slot = vec![0usize; order.len()];
        for (nz, &s) in order.iter().enumerate() {
            let (r, c) = self.entries[s];
            if nz > 0 {
                let (pr, pc) = self.entries[order[nz - 1]];
                assert!((pr, pc) != (r, c), "duplicate entry ({r}, {c})");
            }
            colptr[c + 1] += 1;
            rowval.push(r);
            nz_of_slot[s] = nz;
        }
        for c in 0..self.n {
            colptr[c + 1] += colptr[c];
        }
        let nnz = rowval.len();
        (
            CscMatrix::new(self.m, self.n, colptr, rowval, vec![0.0; nnz]),
            nz_of_slot,
        )
    }
}

/// `y += A' z` for a CSC matrix.
fn add_At_z(A: &CscMatrix<f64>, z: &[f64], y: &mut [f64]) {
    for (c, yc) in y.iter_mut().enumerate() {
        for nz in A.colptr[c]..A.colptr[c + 1] {
            *yc += A.nzval[nz] * z[A.rowval[nz]];
        }
    }
}

/// Problem data kept by the formulation (unscaled, as handed to clarabel).
struct Data {
    P: CscMatrix<f64>,
    /// `nzval` index of each diagonal entry of P, in the order the fill functions write them.
    p_slots: Vec<usize>,
    q: Vec<f64>,
    A: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Data {
    fn solver(&self, tol: &QpTolerances) -> Result<DefaultSolver<f64>, QpBuildError> {
        DefaultSolver::new(
            &self.P,
            &self.q,
            &self.A,
            &self.b,
            &self.cones,
            clarabel_settings(tol)?,
        )
        .map_err(|e| QpBuildError::Solver(e.to_string()))
    }

    fn push(&self, solver: &mut DefaultSolver<f64>) -> Result<(), QpUpdateError> {
        let e = |e: clarabel::solver::DataUpdateError| QpUpdateError::Update(e.to_string());
        solver.update_P(&self.P.nzval).map_err(e)?;
        solver.update_q(&self.q).map_err(e)?;
        solver.update_A(&self.A.nzval).map_err(e)?;
        solver.update_b(&self.b).map_err(e)
    }
}

fn solve_timed(solver: &mut DefaultSolver<f64>) -> QpResult {
    let t = Instant::now();
    solver.solve();
    let solve_time_s = t.elapsed().as_secs_f64();
    let sol = &solver.solution;
    let mut outcome = outcome_of(sol.status);
    if applies(outcome) && !sol.x.iter().all(|v| v.is_finite()) {
        outcome = SolverOutcome::Failed;
    }
    QpResult {
        outcome,
        iterations: sol.iterations,
        solve_time_s,
        residual: solver.info.res_primal.max(solver.info.res_dual),
    }
}

/// The reduced state the fast formulation carries: heading, surge, sway, yaw rate.
const NS: usize = 4;
/// Offset of the reduced state in the full one.
const S0: usize = 2;
/// How far beyond the nearest reachable yaw rate a relaxed bound lies \[rad/s\] (0.06 deg/s): the
/// feasible set keeps an interior for the interior-point method.
pub const YAW_RATE_RELAX_MARGIN: f64 = 1e-3;

/// The yaw-rate bounds the QP imposes on `x_1..x_N`: the vessel's `[-r_max, r_max]`, except
/// where no input sequence of the linearised dynamics can reach them.
///
/// The yaw rate's linearised dynamics are scalar and decoupled (the yaw row of the RK4
/// Jacobians holds only `dr'/dr` and `dr'/dtau_r`, exact structural zeros, see
/// [`crate::rk4`]): `dr_{k+1} = a_k dr_k + b_k dtau_r,k + c_k` with `c_k` the defect. So the
/// set of yaw rates the QP can reach at stage `k + 1` while meeting every bound before it is an
/// interval, propagated forward from the fixed `dr_0 = 0` over the input interval, and the hard
/// QP is feasible in the yaw rate exactly when every propagated interval meets the bound. Where
/// one misses it (turning faster than `r_max` with too little rudder left to slow down within
/// one interval, or a disturbance moment beyond the rudder's), that stage's violated bound moves
/// to the interval's nearest end plus [`YAW_RATE_RELAX_MARGIN`]; nothing else changes. So the
/// QP is the paper's wherever the paper's is feasible, and otherwise it brings the yaw rate back
/// as fast as the rudder allows.
#[derive(Debug, Clone, Copy)]
pub struct YawRateReach(Reach);

impl YawRateReach {
    /// At `x_0` (a fixed deviation of 0).
    pub fn new(s: &OcpSettings) -> Self {
        Self(Reach::new(
            s.relax_unreachable_yaw_rate,
            YAW_RATE,
            1,
            YAW_RATE_RELAX_MARGIN,
        ))
    }

    /// The bounds `[min, max]` of the yaw rate of `x_{k+1}`, given stage `k`'s interval; moves
    /// on to stage `k + 1`. Call for `k = 0, 1, .., N-1` in order.
    pub fn next(
        &mut self,
        s: &OcpSettings,
        guess: &Trajectory,
        lin: &[Interval],
        k: usize,
    ) -> [f64; 2] {
        self.0
            .next(s.bounds.yaw_rate_radps, s.bounds.tau_yaw_nm, guess, lin, k)
    }
}

/// How far beyond the nearest reachable surge speed a relaxed surge bound lies \[m/s\]: the
/// surge's reach is estimated from its own dynamics and thrust alone (below), so the margin
/// also covers what sway, yaw rate and rudder add through the coupling.
pub const SURGE_RELAX_MARGIN: f64 = 0.05;

/// The surge bounds the QP imposes on `x_1..x_N`: `[u_min, U_max]`, except where the surge
/// force cannot reach them (going astern faster than about 4 m/s against `u_min` = -2 m/s, or
/// a following force beyond the reverse thrust against `U_max`).
///
/// Unlike the yaw rate, the linearised surge also depends on sway, yaw rate and rudder, but
/// weakly (through the Coriolis terms, nothing at `v = r = 0`), so the reach is the yaw rate's
/// interval propagation on the surge row's own coefficient and the surge force alone,
/// `du_{k+1} = a_k du_k + b_k dtau_u,k + c_k`, and a violated bound moves to the interval's
/// nearest end plus [`SURGE_RELAX_MARGIN`]. Where the thrust can reach the bound nothing moves;
/// from astern the solution drives ahead at full thrust until the speed is back inside.
/// `[nmpc] relax_unreachable_surge` (default on; off: the paper's hard bound).
#[derive(Debug, Clone, Copy)]
pub struct SurgeReach(Reach);

impl SurgeReach {
    /// At `x_0` (a fixed deviation of 0).
    pub fn new(s: &OcpSettings) -> Self {
        Self(Reach::new(
            s.relax_unreachable_surge,
            SURGE,
            0,
            SURGE_RELAX_MARGIN,
        ))
    }

    /// The bounds `[min, max]` of the surge of `x_{k+1}`; as [`YawRateReach::next`].
    pub fn next(
        &mut self,
        s: &OcpSettings,
        guess: &Trajectory,
        lin: &[Interval],
        k: usize,
    ) -> [f64; 2] {
        self.0
            .next(s.bounds.surge_mps, s.bounds.tau_surge_n, guess, lin, k)
    }
}

/// The interval propagation behind [`YawRateReach`] and [`SurgeReach`]: one state, its own
/// linearised coefficient and one input.
#[derive(Debug, Clone, Copy)]
struct Reach {
    /// Reachable deviations `[lo, hi]` of the current stage.
    delta: [f64; 2],
    relax: bool,
    state: usize,
    input: usize,
    margin: f64,
}

impl Reach {
    fn new(relax: bool, state: usize, input: usize, margin: f64) -> Self {
        Self {
            delta: [0.0; 2],
            relax,
            state,
            input,
            margin,
        }
    }

    fn next(
        &mut self,
        nominal: [f64; 2],
        tau_bounds: [f64; 2],
        guess: &Trajectory,
        lin: &[Interval],
        k: usize,
    ) -> [f64; 2] {
        if !self.relax {
            return nominal;
        }
        let (i, j) = (self.state, self.input);
        let (a, b) = (lin[k].dx[i][i], lin[k].dtau[i][j]);
        let [tlo, thi] = tau_bounds;
        let t = guess.inputs[k][j];
        let x = guess.states[k + 1][i];
        let c = lin[k].next[i] - x;
        let ends = |p: f64, q: f64| [p.min(q), p.max(q)];
        let from_state = ends(a * self.delta[0], a * self.delta[1]);
        let from_input = ends(b * (tlo - t), b * (thi - t));
        let lo = x + c + from_state[0] + from_input[0];
        let hi = x + c + from_state[1] + from_input[1];
        let mut bound = nominal;
        if lo > nominal[1] {
            bound[1] = lo + self.margin;
        }
        if hi < nominal[0] {
            bound[0] = hi - self.margin;
        }
        self.delta = [lo.max(bound[0]) - x, hi.min(bound[1]) - x];
        bound
    }
}

/// Variables per stage in the fast formulation: `tau_k` (2) then `s_{k+1}` (4).
const FAST_STAGE: usize = NU + NS;
/// Structurally nonzero entries of `dF/dx` in the reduced rows/columns (psi, u, v, r): the yaw
/// rate depends on itself alone, the heading on itself and the yaw rate, surge and sway on
/// each other and the yaw rate (and nothing on the position or, without current, the heading).
const A_PATTERN: [&[usize]; NS] = [&[0, 3], &[1, 2, 3], &[1, 2, 3], &[3]];
/// Structurally nonzero entries of `dF/dtau` in the reduced rows.
const B_PATTERN: [&[usize]; NS] = [&[1], &[0, 1], &[0, 1], &[1]];
/// The sign of the state in `x_tilde`: `-psi`, `-u`, `+r`.
const ERROR_SIGN: [f64; NX] = [0.0, 0.0, -1.0, -1.0, 0.0, 1.0];

/// The fast formulation: slacks eliminated (`Q + W`) and position states out of the QP.
pub struct FastQp {
    n: usize,
    data: Data,
    solver: DefaultSolver<f64>,
    /// Slots of `-dF/dx` entries per stage k >= 1, in `A_PATTERN` order.
    a_slots: Vec<usize>,
    /// Slots of `-dF/dtau` entries per stage, in `B_PATTERN` order.
    b_slots: Vec<usize>,
    n_eq: usize,
    /// The surge and yaw-rate bounds `[[u_lo, u_hi], [r_lo, r_hi]]` of `x_1..x_N` the last
    /// update imposed (relaxed where unreachable); [`FastQp::update_frozen`] keeps them.
    state_bounds: Vec<[[f64; 2]; 2]>,
}

impl FastQp {
    fn tau(k: usize, j: usize) -> usize {
        FAST_STAGE * k + j
    }

    /// Reduced state `i` (0 psi .. 3 r) of `x_k`, `k >= 1`.
    fn s(k: usize, i: usize) -> usize {
        FAST_STAGE * (k - 1) + NU + i
    }

    /// Builds the pattern and the solver on the given data.
    ///
    /// # Errors
    /// [`QpBuildError`].
    pub fn new(
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<Self, QpBuildError> {
        let n = s.horizon;
        let nv = FAST_STAGE * n;
        let n_eq = NS * n;
        let n_in = 8 * n;
        let mut pa = Pattern::new(n_eq + n_in, nv);
        let mut a_slots = Vec::new();
        let mut b_slots = Vec::new();
        let mut ones = Vec::new();
        for k in 0..n {
            for i in 0..NS {
                let row = NS * k + i;
                ones.push((pa.add(row, Self::s(k + 1, i)), 1.0));
                if k >= 1 {
                    for &j in A_PATTERN[i] {
                        a_slots.push(pa.add(row, Self::s(k, j)));
                    }
                }
                for &j in B_PATTERN[i] {
                    b_slots.push(pa.add(row, Self::tau(k, j)));
                }
            }
        }
        let base = n_eq;
        for k in 0..n {
            for j in 0..NU {
                ones.push((pa.add(base + 4 * k + 2 * j, Self::tau(k, j)), 1.0));
                ones.push((pa.add(base + 4 * k + 2 * j + 1, Self::tau(k, j)), -1.0));
            }
        }
        let base = n_eq + 4 * n;
        for k in 1..=n {
            let r = base + 4 * (k - 1);
            ones.push((pa.add(r, Self::s(k, SURGE - S0)), 1.0));
            ones.push((pa.add(r + 1, Self::s(k, SURGE - S0)), -1.0));
            ones.push((pa.add(r + 2, Self::s(k, YAW_RATE - S0)), 1.0));
            ones.push((pa.add(r + 3, Self::s(k, YAW_RATE - S0)), -1.0));
        }
        let (mut A, slot) = pa.build();
        for (sl, v) in ones {
            A.nzval[slot[sl]] = v;
        }
        let a_slots: Vec<usize> = a_slots.into_iter().map(|s| slot[s]).collect();
        let b_slots: Vec<usize> = b_slots.into_iter().map(|s| slot[s]).collect();

        // P is diagonal: inputs everywhere, psi / u / r on the costed stages 1..N-1.
        let mut pp = Pattern::new(nv, nv);
        let mut p_slots = Vec::new();
        for k in 0..n {
            for j in 0..NU {
                p_slots.push(pp.add(Self::tau(k, j), Self::tau(k, j)));
            }
            if k >= 1 {
                for i in [PSI, SURGE, YAW_RATE] {
                    p_slots.push(pp.add(Self::s(k, i - S0), Self::s(k, i - S0)));
                }
            }
        }
        let (P, pslot) = pp.build();
        let mut data = Data {
            P,
            p_slots: p_slots.into_iter().map(|s| pslot[s]).collect(),
            q: vec![0.0; nv],
            A,
            b: vec![0.0; n_eq + n_in],
            cones: vec![ZeroConeT(n_eq), NonnegativeConeT(n_in)],
        };
        let mut state_bounds = vec![[[0.0; 2]; 2]; n];
        fill_fast(
            &mut data,
            &a_slots,
            &b_slots,
            (&mut state_bounds, false),
            s,
            inst,
            guess,
            lin,
        );
        let solver = data.solver(&s.qp)?;
        Ok(Self {
            n,
            data,
            solver,
            a_slots,
            b_slots,
            n_eq,
            state_bounds,
        })
    }

    /// Overwrites the data for a new linearisation and instance (same pattern).
    ///
    /// # Errors
    /// [`QpUpdateError`].
    pub fn update(
        &mut self,
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<(), QpUpdateError> {
        self.fill(s, inst, guess, lin, false)
    }

    /// As [`FastQp::update`], but the surge and yaw-rate bounds stay those of the last
    /// [`FastQp::update`] (relaxed or not): SQP iterates towards one NLP, not one whose
    /// relaxed bounds move with each linearisation.
    ///
    /// # Errors
    /// [`QpUpdateError`].
    pub fn update_frozen(
        &mut self,
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<(), QpUpdateError> {
        self.fill(s, inst, guess, lin, true)
    }

    fn fill(
        &mut self,
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
        frozen: bool,
    ) -> Result<(), QpUpdateError> {
        debug_assert_eq!(s.horizon, self.n);
        fill_fast(
            &mut self.data,
            &self.a_slots,
            &self.b_slots,
            (&mut self.state_bounds, frozen),
            s,
            inst,
            guess,
            lin,
        );
        self.data.push(&mut self.solver)
    }

    /// Solves the current data.
    pub fn solve(&mut self) -> QpResult {
        solve_timed(&mut self.solver)
    }

    /// `out = guess + delta`: reduced states and inputs from the QP, positions through the
    /// linearised dynamics (what the literal QP gives them).
    pub fn step_into(&self, guess: &Trajectory, lin: &[Interval], out: &mut Trajectory) {
        let x = &self.solver.solution.x;
        let mut dx = [0.0; NX];
        out.states[0] = guess.states[0];
        for k in 0..self.n {
            let dtau = [
                x[Self::tau(k, 0)] * TAU_SCALE,
                x[Self::tau(k, 1)] * TAU_SCALE,
            ];
            let mut next = [0.0; NX];
            for i in 0..S0 {
                let mut v = lin[k].next[i] - guess.states[k + 1][i];
                for (c, dxc) in dx.iter().enumerate() {
                    v += lin[k].dx[i][c] * dxc;
                }
                v += lin[k].dtau[i][0] * dtau[0] + lin[k].dtau[i][1] * dtau[1];
                next[i] = v;
            }
            for i in 0..NS {
                next[S0 + i] = x[Self::s(k + 1, i)];
            }
            dx = next;
            for j in 0..NU {
                out.inputs[k][j] = guess.inputs[k][j] + dtau[j];
            }
            for i in 0..NX {
                out.states[k + 1][i] = guess.states[k + 1][i] + dx[i];
            }
        }
    }

    /// The multipliers of the last solve (equalities first, then inequalities).
    pub fn duals(&self) -> &[f64] {
        &self.solver.solution.z
    }

    /// The primal step of the last solve, in QP units.
    pub fn primal(&self) -> &[f64] {
        &self.solver.solution.x
    }

    /// `q' x` for a QP-unit step `x` (the cost's directional derivative).
    pub fn gradient_dot(&self, x: &[f64]) -> f64 {
        self.data.q.iter().zip(x).map(|(a, b)| a * b).sum()
    }

    /// Largest equality multiplier (the merit function's penalty must exceed it).
    pub fn max_eq_dual(&self, z: &[f64]) -> f64 {
        z[..self.n_eq].iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// The NLP's KKT residual at the linearisation point of the current data, with
    /// multipliers `z`: since `q` is the cost gradient, `A` the constraint Jacobian and `b` the
    /// constraint residual at that point, it is `max(|q + A'z|, |b_eq|, max(0, -b_in),
    /// |z_in b_in|)` (stationarity, equality and bound feasibility, complementarity).
    pub fn kkt_residual(&self, z: &[f64]) -> f64 {
        let mut g = self.data.q.clone();
        add_At_z(&self.data.A, z, &mut g);
        let stat = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let eq = self.data.b[..self.n_eq]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let mut ineq = 0.0f64;
        let mut comp = 0.0f64;
        for (bi, zi) in self.data.b[self.n_eq..].iter().zip(&z[self.n_eq..]) {
            ineq = ineq.max(-bi);
            comp = comp.max((bi * zi).abs());
        }
        stat.max(eq).max(ineq).max(comp)
    }

    /// Variables and constraint rows (for the bench).
    pub fn size(&self) -> (usize, usize) {
        (self.data.q.len(), self.data.b.len())
    }
}

/// Writes P, q, A (dynamics entries) and b of the fast formulation; the surge and yaw-rate
/// bounds go to (or, when `frozen`, come from) `state_bounds`.
#[allow(clippy::too_many_arguments)]
fn fill_fast(
    d: &mut Data,
    a_slots: &[usize],
    b_slots: &[usize],
    (state_bounds, frozen): (&mut [[[f64; 2]; 2]], bool),
    s: &OcpSettings,
    inst: &OcpInstance,
    guess: &Trajectory,
    lin: &[Interval],
) {
    let n = s.horizon;
    let qw = s.weights.q_plus_w(inst.weight_mu);
    let r = s.weights.r_diag();
    let bd = &s.bounds;
    // P (diagonal, in pattern order: per stage tau_u, tau_r, then psi, u, r for k >= 1).
    let mut p = 0;
    for k in 0..n {
        for rj in r {
            d.P.nzval[d.p_slots[p]] = 2.0 * rj * TAU_SCALE * TAU_SCALE;
            p += 1;
        }
        if k >= 1 {
            for i in [PSI, SURGE, YAW_RATE] {
                d.P.nzval[d.p_slots[p]] = 2.0 * qw[i];
                p += 1;
            }
        }
    }
    // q: the cost gradient at the linearisation point.
    d.q.fill(0.0);
    for k in 0..n {
        for j in 0..NU {
            d.q[FastQp::tau(k, j)] = 2.0 * r[j] * TAU_SCALE * guess.inputs[k][j];
        }
        if k >= 1 {
            let e = inst.error(&guess.states[k]);
            for i in [PSI, SURGE, YAW_RATE] {
                d.q[FastQp::s(k, i - S0)] = 2.0 * qw[i] * ERROR_SIGN[i] * e[i];
            }
        }
    }
    // A: -dF/dx (k >= 1) and -dF/dtau per stage; b: the defects F(x_k, tau_k) - x_{k+1}
    // (x_0 of the guess is the measurement, so its deviation is zero).
    let (mut ia, mut ib) = (0, 0);
    for k in 0..n {
        let iv = &lin[k];
        for i in 0..NS {
            if k >= 1 {
                for &j in A_PATTERN[i] {
                    d.A.nzval[a_slots[ia]] = -iv.dx[S0 + i][S0 + j];
                    ia += 1;
                }
            }
            for &j in B_PATTERN[i] {
                d.A.nzval[b_slots[ib]] = -iv.dtau[S0 + i][j] * TAU_SCALE;
                ib += 1;
            }
            d.b[NS * k + i] = iv.next[S0 + i] - guess.states[k + 1][S0 + i];
        }
    }
    let base = NS * n;
    for k in 0..n {
        for j in 0..NU {
            let [lo, hi] = bd.input(j);
            let t = guess.inputs[k][j];
            d.b[base + 4 * k + 2 * j] = (hi - t) / TAU_SCALE;
            d.b[base + 4 * k + 2 * j + 1] = (t - lo) / TAU_SCALE;
        }
    }
    let base = NS * n + 4 * n;
    let mut reach = YawRateReach::new(s);
    let mut surge_reach = SurgeReach::new(s);
    for k in 1..=n {
        let x = &guess.states[k];
        let r0 = base + 4 * (k - 1);
        if !frozen {
            state_bounds[k - 1] = [
                surge_reach.next(s, guess, lin, k - 1),
                reach.next(s, guess, lin, k - 1),
            ];
        }
        let [surge, yaw_rate] = state_bounds[k - 1];
        d.b[r0] = surge[1] - x[SURGE];
        d.b[r0 + 1] = x[SURGE] - surge[0];
        d.b[r0 + 2] = yaw_rate[1] - x[YAW_RATE];
        d.b[r0 + 3] = x[YAW_RATE] - yaw_rate[0];
    }
}

/// Variables per stage in the literal formulation: `x_k` (6), `tau_k` (2), `xi_k` (6).
const LIT_STAGE: usize = NX + NU + NX;

/// The literal formulation: the paper's OCP with six states, slacks and slack constraints.
pub struct LiteralQp {
    n: usize,
    data: Data,
    solver: DefaultSolver<f64>,
    /// Slots of the dense `-dF/dx` (36) and `-dF/dtau` (12) blocks per stage.
    dyn_slots: Vec<usize>,
    /// Slots of the `E delta x` entries of the slack rows (psi, u, r; two rows each) per stage.
    slack_slots: Vec<usize>,
}

impl LiteralQp {
    fn x(k: usize, i: usize) -> usize {
        LIT_STAGE * k + i
    }
    fn tau(k: usize, j: usize) -> usize {
        LIT_STAGE * k + NX + j
    }
    fn xi(k: usize, i: usize) -> usize {
        LIT_STAGE * k + NX + NU + i
    }

    /// Builds the pattern and the solver on the given data.
    ///
    /// # Errors
    /// [`QpBuildError`].
    pub fn new(
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<Self, QpBuildError> {
        let n = s.horizon;
        let nv = LIT_STAGE * n + NX;
        let n_eq = NX * (n + 1);
        let n_in = 4 * n + 4 * n + 2 * NX * n + NX * n;
        let mut pa = Pattern::new(n_eq + n_in, nv);
        let mut consts = Vec::new();
        let mut dyn_slots = Vec::new();
        let mut slack_slots = Vec::new();
        for i in 0..NX {
            consts.push((pa.add(i, Self::x(0, i)), 1.0));
        }
        for k in 0..n {
            for i in 0..NX {
                let row = NX * (k + 1) + i;
                consts.push((pa.add(row, Self::x(k + 1, i)), 1.0));
                for j in 0..NX {
                    dyn_slots.push(pa.add(row, Self::x(k, j)));
                }
                for j in 0..NU {
                    dyn_slots.push(pa.add(row, Self::tau(k, j)));
                }
            }
        }
        let mut row = n_eq;
        for k in 1..=n {
            for i in [SURGE, YAW_RATE] {
                consts.push((pa.add(row, Self::x(k, i)), 1.0));
                consts.push((pa.add(row + 1, Self::x(k, i)), -1.0));
                row += 2;
            }
        }
        for k in 0..n {
            for j in 0..NU {
                consts.push((pa.add(row, Self::tau(k, j)), 1.0));
                consts.push((pa.add(row + 1, Self::tau(k, j)), -1.0));
                row += 2;
            }
        }
        for k in 0..n {
            for i in 0..NX {
                // x_tilde - xi <= 0 and -x_tilde - xi <= 0.
                if ERROR_SIGN[i] != 0.0 {
                    slack_slots.push(pa.add(row, Self::x(k, i)));
                    slack_slots.push(pa.add(row + 1, Self::x(k, i)));
                }
                consts.push((pa.add(row, Self::xi(k, i)), -1.0));
                consts.push((pa.add(row + 1, Self::xi(k, i)), -1.0));
                row += 2;
            }
        }
        for k in 0..n {
            for i in 0..NX {
                consts.push((pa.add(row, Self::xi(k, i)), -1.0));
                row += 1;
            }
        }
        debug_assert_eq!(row, n_eq + n_in);
        let (mut A, slot) = pa.build();
        for (sl, v) in consts {
            A.nzval[slot[sl]] = v;
        }
        let dyn_slots: Vec<usize> = dyn_slots.into_iter().map(|s| slot[s]).collect();
        let slack_slots: Vec<usize> = slack_slots.into_iter().map(|s| slot[s]).collect();
        let mut k_slack = 0;
        for _k in 0..n {
            for i in 0..NX {
                if ERROR_SIGN[i] != 0.0 {
                    A.nzval[slack_slots[k_slack]] = ERROR_SIGN[i];
                    A.nzval[slack_slots[k_slack + 1]] = -ERROR_SIGN[i];
                    k_slack += 2;
                }
            }
        }

        let mut pp = Pattern::new(nv, nv);
        let mut p_slots = Vec::new();
        for k in 0..n {
            for i in [PSI, SURGE, YAW_RATE] {
                p_slots.push(pp.add(Self::x(k, i), Self::x(k, i)));
            }
            for j in 0..NU {
                p_slots.push(pp.add(Self::tau(k, j), Self::tau(k, j)));
            }
            for i in 0..NX {
                p_slots.push(pp.add(Self::xi(k, i), Self::xi(k, i)));
            }
        }
        let (P, pslot) = pp.build();
        let mut data = Data {
            P,
            p_slots: p_slots.into_iter().map(|s| pslot[s]).collect(),
            q: vec![0.0; nv],
            A,
            b: vec![0.0; n_eq + n_in],
            cones: vec![ZeroConeT(n_eq), NonnegativeConeT(n_in)],
        };
        fill_literal(&mut data, &dyn_slots, s, inst, guess, lin);
        let solver = data.solver(&s.qp)?;
        Ok(Self {
            n,
            data,
            solver,
            dyn_slots,
            slack_slots,
        })
    }

    /// Overwrites the data for a new linearisation and instance (same pattern).
    ///
    /// # Errors
    /// [`QpUpdateError`].
    pub fn update(
        &mut self,
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<(), QpUpdateError> {
        debug_assert_eq!(s.horizon, self.n);
        debug_assert!(!self.slack_slots.is_empty());
        fill_literal(&mut self.data, &self.dyn_slots, s, inst, guess, lin);
        self.data.push(&mut self.solver)
    }

    /// Solves the current data.
    pub fn solve(&mut self) -> QpResult {
        solve_timed(&mut self.solver)
    }

    /// `out = guess + delta`, and the slacks.
    pub fn step_into(&self, guess: &Trajectory, out: &mut Trajectory) -> Vec<[f64; NX]> {
        let x = &self.solver.solution.x;
        for k in 0..=self.n {
            for i in 0..NX {
                out.states[k][i] = guess.states[k][i] + x[Self::x(k, i)];
            }
        }
        let mut xi = Vec::with_capacity(self.n);
        for k in 0..self.n {
            for j in 0..NU {
                out.inputs[k][j] = guess.inputs[k][j] + x[Self::tau(k, j)] * TAU_SCALE;
            }
            xi.push(std::array::from_fn(|i| x[Self::xi(k, i)]));
        }
        xi
    }

    /// Variables and constraint rows (for the bench).
    pub fn size(&self) -> (usize, usize) {
        (self.data.q.len(), self.data.b.len())
    }
}

/// Writes P, q, A (dynamics entries) and b of the literal formulation.
fn fill_literal(
    d: &mut Data,
    dyn_slots: &[usize],
    s: &OcpSettings,
    inst: &OcpInstance,
    guess: &Trajectory,
    lin: &[Interval],
) {
    let n = s.horizon;
    let q = s.weights.q_diag(inst.weight_mu);
    let w = s.weights.w_diag();
    let r = s.weights.r_diag();
    let bd = &s.bounds;
    let mut p = 0;
    for _k in 0..n {
        for i in [PSI, SURGE, YAW_RATE] {
            d.P.nzval[d.p_slots[p]] = 2.0 * q[i];
            p += 1;
        }
        for rj in r {
            d.P.nzval[d.p_slots[p]] = 2.0 * rj * TAU_SCALE * TAU_SCALE;
            p += 1;
        }
        for wi in w {
            d.P.nzval[d.p_slots[p]] = 2.0 * wi;
            p += 1;
        }
    }
    d.q.fill(0.0);
    for k in 0..n {
        let e = inst.error(&guess.states[k]);
        for i in [PSI, SURGE, YAW_RATE] {
            d.q[LiteralQp::x(k, i)] = 2.0 * q[i] * ERROR_SIGN[i] * e[i];
        }
        for j in 0..NU {
            d.q[LiteralQp::tau(k, j)] = 2.0 * r[j] * TAU_SCALE * guess.inputs[k][j];
        }
    }
    let mut sl = 0;
    for k in 0..n {
        let iv = &lin[k];
        for i in 0..NX {
            for j in 0..NX {
                d.A.nzval[dyn_slots[sl]] = -iv.dx[i][j];
                sl += 1;
            }
            for j in 0..NU {
                d.A.nzval[dyn_slots[sl]] = -iv.dtau[i][j] * TAU_SCALE;
                sl += 1;
            }
        }
    }
    for i in 0..NX {
        d.b[i] = inst.x0[i] - guess.states[0][i];
    }
    for k in 0..n {
        for i in 0..NX {
            d.b[NX * (k + 1) + i] = lin[k].next[i] - guess.states[k + 1][i];
        }
    }
    let mut row = NX * (n + 1);
    let mut reach = YawRateReach::new(s);
    let mut surge_reach = SurgeReach::new(s);
    for k in 1..=n {
        let x = &guess.states[k];
        let yaw_rate = reach.next(s, guess, lin, k - 1);
        let surge = surge_reach.next(s, guess, lin, k - 1);
        for (i, [lo, hi]) in [(SURGE, surge), (YAW_RATE, yaw_rate)] {
            d.b[row] = hi - x[i];
            d.b[row + 1] = x[i] - lo;
            row += 2;
        }
    }
    for k in 0..n {
        for j in 0..NU {
            let [lo, hi] = bd.input(j);
            let t = guess.inputs[k][j];
            d.b[row] = (hi - t) / TAU_SCALE;
            d.b[row + 1] = (t - lo) / TAU_SCALE;
            row += 2;
        }
    }
    for k in 0..n {
        let e = inst.error(&guess.states[k]);
        for ei in e {
            // x_tilde = e + E delta: E delta - xi <= -e and -E delta - xi <= e.
            d.b[row] = -ei;
            d.b[row + 1] = ei;
            row += 2;
        }
    }
    for _ in 0..n * NX {
        d.b[row] = 0.0;
        row += 1;
    }
}

/// One formulation or the other.
pub enum Qp {
    /// See [`FastQp`].
    Fast(Box<FastQp>),
    /// See [`LiteralQp`].
    Literal(Box<LiteralQp>),
}

impl Qp {
    /// Overwrites the data.
    ///
    /// # Errors
    /// [`QpUpdateError`].
    pub fn update(
        &mut self,
        s: &OcpSettings,
        inst: &OcpInstance,
        guess: &Trajectory,
        lin: &[Interval],
    ) -> Result<(), QpUpdateError> {
        match self {
            Self::Fast(q) => q.update(s, inst, guess, lin),
            Self::Literal(q) => q.update(s, inst, guess, lin),
        }
    }

    /// Solves.
    pub fn solve(&mut self) -> QpResult {
        match self {
            Self::Fast(q) => q.solve(),
            Self::Literal(q) => q.solve(),
        }
    }

    /// `out = guess + delta`.
    pub fn step_into(&self, guess: &Trajectory, lin: &[Interval], out: &mut Trajectory) {
        match self {
            Self::Fast(q) => q.step_into(guess, lin, out),
            Self::Literal(q) => {
                q.step_into(guess, out);
            }
        }
    }

    /// Variables and constraint rows.
    pub fn size(&self) -> (usize, usize) {
        match self {
            Self::Fast(q) => q.size(),
            Self::Literal(q) => q.size(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::OcpInstance;
    use crate::solver::{initial_guess, linearise};

    /// Tight tolerances and refined KKT solves, so solutions compare to ~1e-8.
    fn tight(n: usize) -> OcpSettings {
        let mut s = OcpSettings::paper(n);
        s.qp.gap = 1e-11;
        s.qp.feas = 1e-11;
        s.qp.iterative_refinement = true;
        s.qp.max_step_fraction = 0.99;
        s
    }

    /// A hard instance: a 100 deg heading step and a speed step, with field weight and
    /// disturbance, from a turning, drifting state; the guess is a cold straight run.
    fn hard(s: &OcpSettings, psi_des_deg: f64) -> (OcpInstance, Trajectory, Vec<Interval>) {
        let x0 = [100.0, -50.0, 0.3, 6.0, -0.4, 0.05];
        let inst = OcpInstance::new(
            x0,
            psi_des_deg.to_radians(),
            8.5,
            0.4,
            [200.0, -500.0, 100.0],
        );
        let mut g = initial_guess(s, &inst);
        let lin = linearise(s, &inst, &mut g, true);
        (inst, g, lin)
    }

    #[test]
    fn every_status_is_mapped_and_only_solved_applies() {
        use SolverStatus::*;
        for (st, o) in [
            (Solved, SolverOutcome::Solved),
            (AlmostSolved, SolverOutcome::AlmostSolved),
            (PrimalInfeasible, SolverOutcome::Infeasible),
            (DualInfeasible, SolverOutcome::Infeasible),
            (AlmostPrimalInfeasible, SolverOutcome::Infeasible),
            (AlmostDualInfeasible, SolverOutcome::Infeasible),
            (MaxIterations, SolverOutcome::Limit),
            (MaxTime, SolverOutcome::Limit),
            (NumericalError, SolverOutcome::Failed),
            (InsufficientProgress, SolverOutcome::Failed),
            (CallbackTerminated, SolverOutcome::Failed),
            (Unsolved, SolverOutcome::Failed),
        ] {
            assert_eq!(outcome_of(st), o);
            assert_eq!(applies(o), matches!(st, Solved | AlmostSolved));
        }
    }

    #[test]
    fn updated_solver_equals_a_freshly_built_one() {
        for s in [tight(30), OcpSettings::paper(30)] {
            let (i1, g1, l1) = hard(&s, 100.0);
            let (mut i2, mut g2, _) = hard(&s, -20.0);
            i2.weight_mu = 0.9;
            i2.x0[SURGE] = 4.0;
            g2.states[0] = i2.x0;
            let l2 = linearise(&s, &i2, &mut g2, true);
            let tol = if s.qp.gap < 1e-9 { 1e-7 } else { 1e-4 };

            let mut updated = FastQp::new(&s, &i1, &g1, &l1).unwrap();
            assert!(applies(updated.solve().outcome));
            updated.update(&s, &i2, &g2, &l2).unwrap();
            assert!(applies(updated.solve().outcome));
            let mut fresh = FastQp::new(&s, &i2, &g2, &l2).unwrap();
            assert!(applies(fresh.solve().outcome));
            let d = max_diff(updated.primal(), fresh.primal());
            assert!(d < tol, "fast: updated vs fresh differ by {d}");
            // Same data handed to both: identical right-hand sides and matrices.
            assert_eq!(updated.data.b, fresh.data.b);
            assert_eq!(updated.data.A.nzval, fresh.data.A.nzval);
            assert_eq!(updated.data.P.nzval, fresh.data.P.nzval);
            assert_eq!(updated.data.q, fresh.data.q);

            let mut updated = LiteralQp::new(&s, &i1, &g1, &l1).unwrap();
            assert!(applies(updated.solve().outcome));
            updated.update(&s, &i2, &g2, &l2).unwrap();
            assert!(applies(updated.solve().outcome));
            let mut fresh = LiteralQp::new(&s, &i2, &g2, &l2).unwrap();
            assert!(applies(fresh.solve().outcome));
            let (mut a, mut b) = (g2.clone(), g2.clone());
            updated.step_into(&g2, &mut a);
            fresh.step_into(&g2, &mut b);
            let d = traj_diff(&a, &b);
            assert!(d < 10.0 * tol, "literal: updated vs fresh differ by {d}");
        }
    }

    #[test]
    fn literal_and_fast_formulations_reach_the_same_optimum() {
        let s = tight(40);
        for psi_des in [100.0, -179.0, 5.0] {
            let (inst, g, lin) = hard(&s, psi_des);
            let mut fast = FastQp::new(&s, &inst, &g, &lin).unwrap();
            let mut lit = LiteralQp::new(&s, &inst, &g, &lin).unwrap();
            let rf = fast.solve();
            let rl = lit.solve();
            assert_eq!(rf.outcome, SolverOutcome::Solved);
            assert_eq!(rl.outcome, SolverOutcome::Solved);
            let (mut a, mut b) = (g.clone(), g.clone());
            fast.step_into(&g, &lin, &mut a);
            let xi = lit.step_into(&g, &mut b);
            // Inputs in newtons, states in rad and m/s, positions in metres.
            let du = a
                .inputs
                .iter()
                .zip(&b.inputs)
                .flat_map(|(x, y)| (0..NU).map(move |j| (x[j] - y[j]).abs()))
                .fold(0.0, f64::max);
            assert!(du < 1e-3, "inputs differ by {du} N");
            let dx = traj_diff(&a, &b);
            assert!(dx < 1e-5, "states differ by {dx}");
            // Slacks of the literal QP sit at |x_tilde| where W > 0.
            let w = s.weights.w_diag();
            for (k, xk) in xi.iter().enumerate() {
                let e = inst.error(&b.states[k]);
                for i in 0..NX {
                    if w[i] > 0.0 {
                        assert!((xk[i] - e[i].abs()).abs() < 1e-6, "xi[{k}][{i}]");
                    }
                }
            }
            // Same optimal value of the NLP cost model.
            let (ja, jb) = (
                crate::ocp::cost(&s, &inst, &a),
                crate::ocp::cost(&s, &inst, &b),
            );
            assert!((ja - jb).abs() < 1e-6 * ja.max(1.0), "{ja} vs {jb}");
            // And the bounds hold (the yaw-rate bound is active in these turns).
            let (_, viol) = crate::ocp::infeasibility(&s, &inst, &a);
            assert!(viol < 1e-6, "bound violation {viol}");
        }
    }

    #[test]
    fn yaw_rate_relaxation_is_inactive_where_the_bound_is_reachable_and_minimal_where_not() {
        let s = tight(40);
        // The hard instances turn at the yaw-rate bound: reachable everywhere, nothing moves.
        for psi_des in [100.0, -179.0, 5.0] {
            let (_, g, lin) = hard(&s, psi_des);
            let mut reach = YawRateReach::new(&s);
            for k in 0..s.horizon {
                assert_eq!(
                    reach.next(&s, &g, &lin, k),
                    s.bounds.yaw_rate_radps,
                    "k {k}"
                );
            }
        }
        // 22 deg/s with 2000 N m pushing on: the upper bound moves, to just beyond the
        // fastest slowing-down the rudder gives (full counter-rudder from x_0 on).
        let x0 = [0.0, 0.0, 0.3, 6.0, -0.5, 22f64.to_radians()];
        let inst = OcpInstance::new(x0, 80f64.to_radians(), 6.0, 0.0, [0.0, 1500.0, 2000.0]);
        let mut g = initial_guess(&s, &inst);
        let lin = linearise(&s, &inst, &mut g, true);
        let mut reach = YawRateReach::new(&s);
        let first = reach.next(&s, &g, &lin, 0);
        let linear = lin[0].next[YAW_RATE] + lin[0].dtau[YAW_RATE][1] * (-2580.0 - g.inputs[0][1]);
        assert_eq!(first[0], s.bounds.yaw_rate_radps[0]);
        assert!(
            (first[1] - YAW_RATE_RELAX_MARGIN - linear).abs() < 1e-12,
            "{first:?} vs {linear}"
        );
        // (The linearisation's own reach; RK4 itself, 1e-4 rad/s away.)
        let full = crate::rk4::step(
            &s.model,
            &x0,
            [g.inputs[0][0], -2580.0],
            inst.disturbance,
            s.dt_s,
        );
        assert!(
            (linear - full[YAW_RATE]).abs() < 1e-3 && full[YAW_RATE] > s.bounds.yaw_rate_radps[1]
        );
        // Both formulations solve it, to the same optimum.
        let mut fast = FastQp::new(&s, &inst, &g, &lin).unwrap();
        let mut lit = LiteralQp::new(&s, &inst, &g, &lin).unwrap();
        assert_eq!(fast.solve().outcome, SolverOutcome::Solved);
        assert_eq!(lit.solve().outcome, SolverOutcome::Solved);
        let (mut a, mut b) = (g.clone(), g.clone());
        fast.step_into(&g, &lin, &mut a);
        lit.step_into(&g, &mut b);
        let d = traj_diff(&a, &b);
        assert!(d < 1e-5, "fast and literal differ by {d}");
        // The paper's hard bound: infeasible in both.
        let mut hard_s = s.clone();
        hard_s.relax_unreachable_yaw_rate = false;
        let mut fast = FastQp::new(&hard_s, &inst, &g, &lin).unwrap();
        let mut lit = LiteralQp::new(&hard_s, &inst, &g, &lin).unwrap();
        assert_eq!(fast.solve().outcome, SolverOutcome::Infeasible);
        assert_eq!(lit.solve().outcome, SolverOutcome::Infeasible);
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn traj_diff(a: &Trajectory, b: &Trajectory) -> f64 {
        let s = a
            .states
            .iter()
            .zip(&b.states)
            .flat_map(|(x, y)| (0..NX).map(move |i| (x[i] - y[i]).abs()))
            .fold(0.0, f64::max);
        let u = a
            .inputs
            .iter()
            .zip(&b.inputs)
            .flat_map(|(x, y)| (0..NU).map(move |j| (x[j] - y[j]).abs() / TAU_SCALE))
            .fold(0.0, f64::max);
        s.max(u)
    }
}
