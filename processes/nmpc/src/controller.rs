//! The NMPC as a controller: wire types in, command / plan / status out, on its own period of
//! simulated time, with the fallback. No IPC: [`crate::ports`] ties it to the bus, tests drive it
//! directly.

use crate::fallback::{Action, Fallback, FallbackPolicy, InCharge};
use crate::ocp::{crab_angle_rad, OcpInstance, OcpSettings};
use crate::solver::{Nmpc, NmpcNewError, SolveReport};
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_scenario::nmpc::NmpcConfig;
use fairway_scenario::Scenario;
use fairway_types::{
    ControlCommand, ControllerKind, DisturbanceEstimate, GuidanceReference, NmpcPlan, NmpcStatus,
    PlanPoint, VesselStateSample,
};

/// `ControlCommand::status` of an NMPC command: a fresh solution.
pub const COMMAND_SOLUTION: u32 = 0;
/// `ControlCommand::status`: the shifted previous plan's next input (the solve failed).
pub const COMMAND_PREVIOUS_PLAN: u32 = 1;

/// What the controller reads at a sample.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// Measured own-ship state.
    pub state: Option<&'a VesselStateSample>,
    /// Guidance reference (psi_des, u_des, mu).
    pub guidance: Option<&'a GuidanceReference>,
    /// The observer's estimate (used only when `healthy == 1` and the observer is on).
    pub disturbance: Option<&'a DisturbanceEstimate>,
}

/// What one sample produces.
#[derive(Debug, Clone)]
pub struct StepOutput {
    /// The proposal to publish for the helm (`None`: nothing to propose yet).
    pub command: Option<ControlCommand>,
    /// The predicted trajectory.
    pub plan: Box<NmpcPlan>,
    /// Solver status and who is in charge.
    pub status: NmpcStatus,
    /// The solve's report.
    pub report: SolveReport,
}

/// The NMPC controller.
#[derive(Debug)]
pub struct NmpcController {
    nmpc: Nmpc,
    fallback: Fallback,
    kind: ControllerKind,
    use_observer: bool,
    period_ns: u64,
    next_due_ns: Option<u64>,
}

impl NmpcController {
    /// From the `[nmpc]` section and the controller's model; `use_observer = false` is the
    /// paper's "NMPC without the observer" (d = 0 always, source `NmpcNoObserver`).
    ///
    /// # Errors
    /// [`NmpcNewError`].
    pub fn new(
        cfg: &NmpcConfig,
        model: VesselParams,
        use_observer: bool,
    ) -> Result<Self, NmpcNewError> {
        let settings = OcpSettings::from_config(cfg, model);
        Ok(Self {
            nmpc: Nmpc::new(settings)?,
            fallback: Fallback::new(FallbackPolicy {
                failures_to_fallback: cfg.failures_to_fallback,
                successes_to_recover: cfg.successes_to_recover,
            }),
            kind: if use_observer {
                ControllerKind::Nmpc
            } else {
                ControllerKind::NmpcNoObserver
            },
            use_observer,
            period_ns: (cfg.dt_s * 1e9).round() as u64,
            next_due_ns: None,
        })
    }

    /// The scenario's NMPC on the controller's model `telemetron().with_model_error(model_scale)`.
    ///
    /// # Errors
    /// [`NmpcNewError`].
    pub fn from_scenario(scenario: &Scenario, use_observer: bool) -> Result<Self, NmpcNewError> {
        let model = VesselParams::telemetron().with_model_error(scenario.controller.model_scale);
        let mut cfg = scenario.nmpc.clone();
        if scenario.clock.mode == fairway_scenario::ClockMode::Lockstep {
            // No wall-clock limit decides a lockstep outcome: iterations only, so a busy host
            // changes how long a run takes, never what it does.
            cfg.time_limit_s = 0.0;
        }
        let mut ctl = Self::new(&cfg, model, use_observer)?;
        // A wall-clock budget only where wall time is the clock (lockstep stays deterministic),
        // in wall seconds: the simulated budget over the time scale.
        if scenario.clock.mode == fairway_scenario::ClockMode::Realtime {
            ctl.nmpc
                .set_sqp_time_budget(scenario.nmpc.sqp_time_budget_s / scenario.clock.time_scale);
        }
        Ok(ctl)
    }

    /// The solver (for inspection and tests).
    pub fn nmpc(&self) -> &Nmpc {
        &self.nmpc
    }

    /// The solver, mutable (tests inject bounds through it).
    pub fn nmpc_mut(&mut self) -> &mut Nmpc {
        &mut self.nmpc
    }

    /// `Nmpc` or `NmpcNoObserver`.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// Who should be in charge by this NMPC's own count of failures: its kind, or `Pid` after
    /// `failures_to_fallback` failures until `successes_to_recover` successes (the helm applies
    /// the same rule to the proposals and decides).
    pub fn in_charge(&self) -> ControllerKind {
        match self.fallback.in_charge() {
            InCharge::Nmpc => self.kind,
            InCharge::Baseline => ControllerKind::Pid,
        }
    }

    /// Whether a sample is due at `sim_time_ns` (every `dt_s` from the first sample that had
    /// its data).
    pub fn due(&self, sim_time_ns: u64) -> bool {
        self.next_due_ns.is_none_or(|t| sim_time_ns >= t)
    }

    /// One sample at `sim_time_ns`. `None` (and the sample stays due) until state and
    /// guidance have arrived, and while either holds a non-finite value.
    pub fn step(&mut self, sim_time_ns: u64, inputs: &Inputs<'_>) -> Option<StepOutput> {
        let (state, guidance) = (inputs.state?, inputs.guidance?);
        let x0 = [
            state.north_m,
            state.east_m,
            state.heading_rad,
            state.surge_mps,
            state.sway_mps,
            state.yaw_rate_radps,
        ];
        let reference_ok =
            guidance.heading_des_rad.is_finite() && guidance.surge_des_mps.is_finite();
        if !reference_ok || !x0.iter().all(|v| v.is_finite()) {
            return None;
        }
        let next = match self.next_due_ns {
            None => sim_time_ns + self.period_ns,
            Some(mut t) => {
                while t <= sim_time_ns {
                    t += self.period_ns;
                }
                t
            }
        };
        self.next_due_ns = Some(next);

        let estimate = inputs
            .disturbance
            .filter(|d| self.use_observer && d.healthy == 1)
            .map(|d| d.tau_hat.to_array())
            .filter(|d| d.iter().all(|v| v.is_finite()));
        let d = estimate.unwrap_or([0.0; 3]);
        let settings = self.nmpc.settings();
        // Guidance's heading is a course: the heading that makes it good under d (d = 0: none).
        let crab = if settings.course_reference {
            crab_angle_rad(&settings.model, d, guidance.surge_des_mps)
        } else {
            0.0
        };
        let inst = OcpInstance::new(
            x0,
            guidance.heading_des_rad - crab,
            guidance.surge_des_mps,
            guidance.weight_mu,
            d,
        );
        let report = self.nmpc.solve(&inst);
        let action = self.fallback.on_solve(report.applied());
        if !report.applied() && self.fallback.in_charge() == InCharge::Baseline {
            // The old plan says nothing any more: the next try starts afresh.
            self.nmpc.forget_guess();
        }
        let own = |status: u32| {
            let tau = self
                .nmpc
                .settings()
                .bounds
                .clamp_input(self.nmpc.plan().inputs[0]);
            ControlCommand {
                tau_surge_n: tau[0],
                tau_yaw_nm: tau[1],
                heading_ref_rad: wrap_pi(inst.heading_ref_rad),
                surge_ref_mps: inst.surge_ref_mps,
                // The paper's x_tilde penalises r itself: the yaw-rate reference is 0.
                yaw_rate_ref_radps: 0.0,
                source: self.kind as u32,
                status,
            }
        };
        // A failed solve proposes the shifted previous plan; the helm counts it as a failure.
        let command = match action {
            Action::ApplySolution => own(COMMAND_SOLUTION),
            Action::ApplyPreviousPlan | Action::ApplyBaseline => own(COMMAND_PREVIOUS_PLAN),
        };
        let in_charge = self.in_charge();
        let status = NmpcStatus {
            solve_time_ns: (report.solve_time_s * 1e9).round() as u64,
            cost: report.cost,
            kkt_residual: report.kkt_residual,
            solver_status: report.outcome as u32,
            iterations: report.iterations,
            sqp_iterations: report.sqp_iterations,
            consecutive_failures: self.fallback.consecutive_failures(),
            in_charge: in_charge as u32,
            disturbance_used: u32::from(estimate.is_some()),
            horizon: self.nmpc.settings().horizon as u32,
            reserved: 0,
        };
        Some(StepOutput {
            command: Some(command),
            plan: Box::new(plan_of(&self.nmpc)),
            status,
            report,
        })
    }
}

/// The wire plan: the model's prediction under the plan's inputs (last point's input zero).
fn plan_of(nmpc: &Nmpc) -> NmpcPlan {
    let p = nmpc.prediction();
    let mut plan = NmpcPlan {
        count: p.states.len() as u32,
        dt_s: nmpc.settings().dt_s,
        ..Default::default()
    };
    for (k, x) in p.states.iter().enumerate() {
        let tau = p.inputs.get(k).copied().unwrap_or([0.0; 2]);
        plan.points[k] = PlanPoint {
            north_m: x[0],
            east_m: x[1],
            heading_rad: x[2],
            surge_mps: x[3],
            sway_mps: x[4],
            yaw_rate_radps: x[5],
            tau_surge_n: tau[0],
            tau_yaw_nm: tau[1],
        };
    }
    plan
}
