//! `fairway-nmpc`: the paper's NMPC (Menges, Tengesdal, Rasheed, IFAC 2024, eq. OCP) as a
//! library, solved by real-time iteration (or SQP) on clarabel, plus its process and a bench.
//!
//! - [`ocp`]: the problem as data (settings, instance, trajectories, cost, defects).
//! - [`rk4`]: one shooting interval and its exact Jacobians.
//! - [`qp`]: the QP of one iteration, in the literal and the fast formulation.
//! - [`solver`]: [`solver::Nmpc`], RTI / SQP, warm start, the plan.
//! - [`fallback`]: who drives when solves fail (plain logic).
//! - [`controller`]: [`controller::NmpcController`], wire types in and out, its own period.
//! - [`ports`]: the adapter to the bus; `src/main.rs` is the thin process main.
//! - [`sim`], [`dump`]: the in-process closed loop and the JSON dump of the bench.
//! - [`stress`]: the stress harness of `nmpc-stress` (the OCP at the edges of its envelope).
//!
//! ```
//! use fairway_nmpc::ocp::{OcpInstance, OcpSettings};
//! use fairway_nmpc::solver::Nmpc;
//! let mut nmpc = Nmpc::new(OcpSettings::paper(20)).unwrap();
//! // At 6 m/s heading north; turn to 90 deg and speed up to 8 m/s, no field, no disturbance.
//! let inst = OcpInstance::new([0.0, 0.0, 0.0, 6.0, 0.0, 0.0], 90f64.to_radians(), 8.0, 0.0, [0.0; 3]);
//! let report = nmpc.solve(&inst);
//! assert!(report.applied());
//! let [tau_u, tau_r] = nmpc.plan().inputs[0];
//! assert!(tau_u > 6965.0 && tau_r > 2000.0, "accelerates and turns to starboard");
//! ```
//!
//! # The OCP
//!
//! Direct multiple shooting over `N` intervals of `dt` (defaults 60 and 0.5 s, a 30 s horizon):
//!
//! ```text
//! min over x_0..x_N, tau_0..tau_{N-1}, xi_0..xi_{N-1}
//!     J = sum_{k=0}^{N-1}  x~_k' Q x~_k  +  tau_k' R tau_k  +  xi_k' W xi_k
//! s.t. x_{k+1} = F(x_k, tau_k, d)                         k = 0..N-1   (a)
//!      x_0     = x^  (the measured state)                               (b)
//!      u_min <= u_k <= U_max,  -r_max <= r_k <= r_max     k = 1..N     (c)
//!      tau_u,min <= tau_u,k <= tau_u,max, |tau_r,k| <= tau_r,max   k = 0..N-1   (d)
//!      d = tau_hat (observer, when healthy) or 0, constant over the horizon   (e)
//!      -xi_k <= x~_k <= xi_k,  xi_k >= 0                  k = 0..N-1   (f, g)
//!
//! x = [x, y, psi, u, v, r] (NED position, heading; body surge, sway, yaw rate), tau = [tau_u, tau_r]
//! x~_k = [0, 0, psi_ref - psi_k, u_ref - u_k, 0, r_k]
//! Q = diag(0, 0, q_mu, q_mu, 0, 150),  q_mu = mu_floor + mu_gain * mu  (1 + 1000 mu)
//! R = diag(1e-7 /N^2, 1e-4 /(N m)^2)
//! W = diag(0, 0, 1e3, 1e3, 0, 1e3)
//! F = one classical RK4 step of dt of fairway_model::dynamics::state_derivative with no
//!     current and tau = [tau_u, 0, tau_r]:  M nu' = tau + d - C(nu) nu - D(nu) nu
//! bounds: U_max = 10 m/s, u_min = -2 m/s, r_max = 15 deg/s, tau_u in [-6550, 13100] N,
//!         |tau_r| <= 2580 N m (the vessel's limits; `[nmpc] surge_min_mps` gives u_min);
//!         an r_max the inputs cannot reach at some stage is moved there to the nearest
//!         reachable yaw rate (below, "Unreachable yaw-rate bounds")
//! psi_ref = psi_des - beta(d): guidance's course made good under d (below, "a course")
//! ```
//!
//! # Choices where the paper leaves room
//!
//! - **mu.** `GuidanceReference::weight_mu` arrives normalised in \[0, 1\] (0 without any field).
//!   The heading and surge weight is `q_mu = mu_floor + mu_gain * mu` with a floor of 1 and a
//!   gain of 1000: with the slack terms (next point) heading and surge weigh `1001` far from
//!   every field and `2001` at mu = 1 (at the safety radius), twice as tight. The floor keeps
//!   the problem posed even with the slack weights at zero. Out-of-range or NaN mu is clamped
//!   (NaN counts as "no field").
//! - **The slacks weigh too.** With the quadratic slack penalty, `xi = |x~|` at the optimum, so
//!   `W` adds to `Q`: effective weights `1001..2001` on heading and surge and `1150` on yaw rate.
//!   So the turn is limited by `r_max`, not by the weights (the closed-loop test sees it).
//! - **R** (the paper's 6x6 `diag(0, 0, 0, 0, 0, 1e-4)` is a typo for the 2 inputs): `1e-4` on
//!   `tau_r` as the paper; on `tau_u` `1e-7 /N^2` rather than 0, so the QP is strictly convex in
//!   every input (its cost: DECISIONS.md, "NMPC: R on the surge force").
//! - **Units.** The QP works in kN and kN m (states in rad, m/s, rad/s); with newtons clarabel
//!   takes more iterations.
//! - **Heading.** The measured heading is wrapped to \[-pi, pi); the heading reference becomes
//!   `psi_ref = psi_0 + wrap(psi_des - psi_0)` and stays constant over the horizon, while the
//!   predicted headings are continuous (never wrapped), so 175 deg to -170 deg is a 15 deg turn
//!   to starboard.
//! - **Bounds on k = 1..N only.** `x_0` is the measurement; a measured state just outside a bound
//!   (noise, model error) must not make the problem infeasible. Sway and position are
//!   unbounded. As in the paper there is no terminal cost, so `tau_{N-1}` only pays `R`.
//! - **Unreachable yaw-rate bounds are relaxed** (a departure from the paper's hard bound,
//!   `[nmpc] relax_unreachable_yaw_rate`, default on). Waves can turn the boat faster than
//!   `r_max` = 15 deg/s, more than the rudder can take back within one interval; from such a
//!   state no input reaches `|r_1| <= r_max`, and the hard QP is primal infeasible (why and
//!   what it cost: DECISIONS.md, "NMPC: relaxing unreachable yaw-rate bounds"). The yaw rate's
//!   linearised dynamics are scalar, so the QP computes, stage by stage, the interval of yaw
//!   rates its inputs can reach, and moves a bound only where that interval misses it, to its
//!   nearest end (plus 1e-3 rad/s, [`qp::YawRateReach`]). Where the paper's QP is feasible it
//!   is unchanged (tested); otherwise the solution counter-steers fully until the yaw rate is
//!   back inside. It adds no variables or rows.
//! - **Unreachable surge bounds are relaxed** the same way (`[nmpc] relax_unreachable_surge`,
//!   default on, [`qp::SurgeReach`]): going astern faster than about 4 m/s the thrust cannot
//!   reach `u_min` = -2 m/s within one interval (and a following force beyond the reverse
//!   thrust would put `U_max` out of reach). The surge's reach is estimated from its own row
//!   and the thrust (its coupling to sway, yaw rate and rudder is weak), with a 0.05 m/s
//!   margin; where the bound is reachable nothing moves (tested), from astern the solution
//!   drives ahead at full thrust. (Measurements: DECISIONS.md, "NMPC: the edges of the
//!   envelope".)
//! - **The RTI step has a step-size rule** (`[nmpc] rti_line_search`, default on; a
//!   departure from the paper's plain RTI): the QP's step is halved, down to 1/16, until the
//!   model's rollout of the shortened inputs lowers `J` by a quarter of the QP's first-order
//!   prediction. With the surge force saturated (an 8 kN head force) the full Gauss-Newton
//!   step made the rudder alternate by thousands of N m from sample to sample; in the
//!   nominal loops the full step passes and the plan is exactly the QP's.
//! - **The first guess cancels the disturbance**: a cold start (and the one after a fallback)
//!   linearises at the measured state carried on with the rudder at `-d_N` and the thrust
//!   holding the speed against `d_X`; with the rudder amidships a steady yaw moment spun the
//!   guess up and, with the paper's hard yaw-rate bound, its QP was infeasible.
//! - **Guidance's heading is a course** (`[nmpc] course_reference`, default on): the
//!   OCP's heading reference is `psi_des - beta`, with `beta = atan2(v_ss, u_des)` the crab
//!   angle of the model's steady drift under `d` ([`ocp::crab_angle_rad`]; `v_ss` balances the
//!   sway damping against `d_Y`, 0 for d = 0; clamped to 30 deg, off below 0.5 m/s). LOS is a
//!   course law: holding the LOS angle as a heading leaves `Delta tan(beta)` of cross-track error
//!   under a side current (the offsets measured: DECISIONS.md, "NMPC: guidance's heading is a
//!   course"). Without the estimate nothing changes (d = 0 gives beta = 0), which is the
//!   comparison of the paper's section on disturbance correction. The command's
//!   `heading_ref_rad` is the corrected reference.
//! - **The yaw-rate reference is 0**: the paper's `x~` penalises `r` itself. The command's
//!   `yaw_rate_ref_radps` is therefore 0; `heading_ref_rad` and `surge_ref_mps` are the
//!   references of the OCP.
//! - **d.** The observer's `tau_hat` when `DisturbanceEstimate::healthy == 1` (and the process
//!   runs without `--no-observer`), else 0; a non-finite estimate counts as 0. `tau_hat` is in
//!   the body frame and in newtons, the model's own units (the observer uses the same model,
//!   `with_model_error(model_scale)`), so it enters `M nu' = tau + d - ...` as it is.
//!
//! # Real-time iteration
//!
//! One QP per sample, in deviations from a linearisation point: the previous plan's inputs
//! shifted by one interval (the last one repeated), **rolled out from the measured state**
//! through `F`. Every defect is then zero at the linearisation point. A rollout is always a
//! trajectory the model can reach (shifting the QP's own predicted states instead can start
//! from one RK4 cannot integrate: DECISIONS.md, "NMPC: the RTI linearisation point"), costs
//! nothing extra (the intervals are evaluated for the Jacobians anyway), and the
//! multiple-shooting QP is unchanged.
//!
//! The Hessian is Gauss-Newton: the cost is already quadratic in `(x, tau)`, so its Hessian is
//! exact (constant but for mu) and only the dynamics' curvature is left out. The Jacobians are
//! exact derivatives of RK4 ([`rk4`], tested against finite differences of
//! `fairway_model::dynamics::rk4_step`). The clarabel solver is built once with
//! `presolve_enable = false` and every structurally possible entry kept (explicit zeros
//! included); each sample only overwrites `P`, `q`, `A` and `b` in place, and `solve()` is
//! timed by the caller (clarabel's `solve_time` would include setup).
//!
//! The published plan ([`solver::Nmpc::prediction`]) is the model's simulation of the plan's
//! inputs from the measured state; after an RTI step the QP's own states are a linear
//! prediction that drifts from it in hard turns.
//!
//! # The fast formulation
//!
//! `[nmpc] formulation = "fast"` (default) solves the same optimum with a QP a third the size
//! (N = 60: 360 variables and 720 constraints against 846 and 1926):
//!
//! 1. **Slacks eliminated.** For `W_i > 0`, minimising `W_i xi_i^2` subject to
//!    `xi_i >= |x~_i|` gives `xi_i = |x~_i|`, so the term is `W_i x~_i^2`. For `W_i = 0` the
//!    slack is free and costs nothing (and `x~_i = 0` there anyway). The slacks and their
//!    `18 N` rows go, and `Q + W` is the stage weight.
//! 2. **Positions out of the QP.** Without current in the model, `x` and `y` enter neither the
//!    cost nor any bound nor the dynamics of `psi, u, v, r` (exact structural zeros, tested).
//!    The QP over `(psi, u, v, r, tau)` has the same optimum; the positions follow from the
//!    linearised dynamics afterwards, which is exactly what the literal QP gives them.
//! 3. **x_0 substituted** (it is fixed), and the structural zeros of the RK4 Jacobians left out
//!    of the pattern (the yaw rate depends on itself and `tau_r` only, the heading on itself,
//!    `r` and `tau_r`).
//!
//! `qp::tests::literal_and_fast_formulations_reach_the_same_optimum` solves both on the same
//! hard instances (bounds active, field weight, disturbance) and compares inputs (1e-3 N),
//! states (1e-5), slacks and cost; `nmpc-bench` solves the literal QP on every instance of its
//! closed loop and reports the largest input difference.
//!
//! # SQP
//!
//! `[nmpc] mode = "sqp"`: Gauss-Newton SQP on the fast formulation from the same linearisation
//! point, to a KKT residual below `sqp_kkt_tol` (1e-6). After each QP, a backtracking Armijo
//! line search on the merit function `phi = J + rho |h|_1` (`h` the defects of heading, surge,
//! sway and yaw rate, `rho = max(rho, 1.1 max |lambda|)`); multipliers move with the step. The
//! KKT residual at an iterate is `max(|grad J + A' z|, |h|, bound violation, |z_i s_i|)` in the
//! QP's units, evaluated from the QP data assembled there (its `q` is the cost gradient, `A` the
//! constraint Jacobian, `b` the residuals), so it costs no extra solve. SQP QPs use tolerances of
//! 1e-10 with refined KKT solves. The relaxed surge and yaw-rate bounds of the first
//! linearisation are kept for every later iterate (one NLP, not one whose bounds move). It stops
//! when converged, at `sqp_max_iter`, when 3 iterates in a row have not lowered the best KKT
//! residual, after a failing later QP, or (realtime only, `sqp_time_budget_s`) when the wall-time
//! budget is spent; not converged, the iterate of the lowest KKT residual is applied with
//! outcome `AlmostSolved`. In lockstep no clock enters, so outcomes depend on iterations alone.
//! If the first QP fails, the solve fails. Positions are finally integrated exactly.
//!
//! # Solver settings chosen for speed
//!
//! Interior-point tolerances 1e-7 (`tol_gap`, `tol_feas`), at most 50 iterations, 0.25 s wall
//! limit (half the period; only a failing solve ever reaches it), no iterative refinement of
//! the KKT solves, step fraction 0.999. `nmpc-bench` runs a second closed loop with 1e-10,
//! refinement on and clarabel's 0.99 in the same run and reports the largest differences (what
//! they were when the settings were chosen: DECISIONS.md, "NMPC: solver settings").
//!
//! # Failures
//!
//! Every clarabel status is mapped ([`qp::outcome_of`]): `Solved` and `AlmostSolved` apply;
//! infeasible (also "almost"), iteration or time limit, numerical error, insufficient progress,
//! callback or unsolved do not, and then the shifted previous plan's next input is proposed.
//! The NMPC only proposes (`fairway/control/nmpc`); the helm (`fairway-helm`) decides who
//! drives. `ControlCommand::status` is 0 for a fresh solution and 1 for the shifted previous
//! plan (a failed solve): the helm hands over to the baseline after `failures_to_fallback` (3)
//! failures in a row and takes back after `successes_to_recover` (2) valid solves. The NMPC
//! keeps the same count itself ([`fallback`]): `NmpcStatus::in_charge` says who should drive by
//! that count, and after the third failure the old plan is dropped, so the next try starts afresh.
//!
//! # The process
//!
//! `fairway-nmpc --scenario S --prefix P [--no-observer]`. It reads the own-ship state (newest),
//! guidance and the disturbance estimate (in lockstep the newest sample of a tick before the
//! current one), solves every `dt_s` of simulated time from the first tick with state and
//! guidance, and publishes its proposal (`fairway/control/nmpc`), the plan (`fairway/nmpc/plan`)
//! and the status (`fairway/nmpc/status`), once per sample: the helm forwards the proposal and
//! the plant holds it in between. In lockstep it acknowledges every tick (the final one without
//! acting). `--no-observer` is the paper's comparison: d = 0 and source `NmpcNoObserver`.
//!
//! # Dump format
//!
//! `nmpc-bench --dump DIR` writes `DIR/ocp_<step>.json` per sample ([`dump::OcpDump`]):
//!
//! ```text
//! format          "fairway-nmpc-ocp/v1"
//! step, time_s    sample index and simulated time [s]
//! horizon, dt_s   N and the interval [s]
//! x0              [x, y, psi, u, v, r] (m, rad, m/s, rad/s; psi in [-pi, pi))
//! reference       {heading_rad (psi_ref, within pi of x0[2]), surge_mps, yaw_rate_radps = 0}
//! weight_mu       mu in [0, 1]
//! disturbance     d = [X, Y, N] (N, N, N m), body frame, constant over the horizon
//! weights         {q: diag(Q) with mu applied, r: diag(R) per N^2 and (N m)^2, w: diag(W)}
//! bounds          {surge_mps, yaw_rate_radps, tau_surge_n, tau_yaw_nm: [min, max]}
//! bounds_apply_to "surge and yaw rate of x_1..x_N; inputs tau_0..tau_{N-1}; ..." (and how an
//!                 unreachable yaw-rate bound is relaxed)
//! model           fairway_model::params::VesselParams (mass_kg, inertia_z_kgm2, damping, ...)
//! integrator      one RK4 step per interval of the current-free model, tau = [tau_u, 0, tau_r]
//! initial_guess   {states: N+1 x 6, inputs: N x 2}: the shifted previous inputs (the states
//!                 are their rollout from x0, which the solver recomputes)
//! solution        {mode, formulation, states, inputs, slacks (N x 6), cost (J above),
//!                  status, iterations, qp_solves, solve_ms, kkt_residual}: what was applied
//! converged       the same for SQP to convergence from the same guess: the NLP's optimum
//! ```
//!
//! The cost `J` is evaluated at the solution with the slacks at `|x~|`. Give another solver
//! `x0`, the references, `weights`, `bounds`, `model`, `disturbance`, `N` and `dt_s`, and compare
//! its optimum with `converged`.

pub mod controller;
pub mod dump;
pub mod fallback;
pub mod ocp;
pub mod ports;
pub mod qp;
pub mod rk4;
pub mod sim;
pub mod solver;
pub mod stall;
pub mod stress;
