//! Solver failures and the documented fallback, on the controller (no IPC).

mod common;

use common::{guidance, run, sample};
use fairway_model::params::VesselParams;
use fairway_nmpc::controller::{Inputs, NmpcController, COMMAND_PREVIOUS_PLAN};
use fairway_nmpc::sim::Plant;
use fairway_scenario::nmpc::NmpcConfig;
use fairway_types::{
    ControlCommand, ControllerKind, DisturbanceEstimate, GuidanceReference, SolverOutcome,
};

fn baseline() -> ControlCommand {
    ControlCommand {
        tau_surge_n: 4321.0,
        tau_yaw_nm: -123.0,
        heading_ref_rad: 0.5,
        surge_ref_mps: 6.0,
        source: ControllerKind::Pid as u32,
        ..Default::default()
    }
}

#[test]
fn an_infeasible_bound_hands_over_to_the_baseline_and_back() {
    let mut ctl =
        NmpcController::new(&NmpcConfig::default(), VesselParams::telemetron(), true).unwrap();
    let mut plant = Plant::calm();
    plant.x[3] = 6.0;
    let reference = |_| guidance(0.5, 6.0, 0.0);
    // Nominal first: the NMPC is in charge.
    let t = run(
        0.0,
        &mut ctl,
        &mut plant,
        reference,
        2.0,
        true,
        Some(baseline()),
    );
    assert!(t.outputs.iter().all(|o| o.report.applied()));
    assert_eq!(ctl.in_charge(), ControllerKind::Nmpc);

    // Inject a surge bound no input can reach from 6 m/s within one interval (with the
    // paper's hard surge bounds: relaxed, it would only be moved within reach).
    let good = ctl.nmpc().settings().bounds;
    let mut bad = good;
    bad.surge_mps = [20.0, 25.0];
    ctl.nmpc_mut().set_bounds(bad);
    ctl.nmpc_mut().set_relax_unreachable_surge(false);
    let t = run(
        2.0,
        &mut ctl,
        &mut plant,
        reference,
        2.5,
        true,
        Some(baseline()),
    );
    let o: Vec<_> = t.outputs.iter().collect();
    assert_eq!(o.len(), 5);
    for (i, out) in o.iter().enumerate() {
        assert_eq!(out.status.solver_status, SolverOutcome::Infeasible as u32);
        assert_eq!(out.status.consecutive_failures, i as u32 + 1);
    }
    // Failures 1 and 2: the shifted previous plan, NMPC still in charge.
    for out in &o[..2] {
        let c = out.command.unwrap();
        assert_eq!(c.source, ControllerKind::Nmpc as u32);
        assert_eq!(c.status, COMMAND_PREVIOUS_PLAN);
        assert_eq!(out.status.in_charge, ControllerKind::Nmpc as u32);
    }
    // From the third on the status says the baseline should drive; the NMPC never forwards it:
    // it keeps proposing its shifted plan, marked as a failure, and the helm decides.
    for out in &o[2..] {
        let c = out.command.unwrap();
        assert_eq!(out.status.in_charge, ControllerKind::Pid as u32);
        assert_eq!(
            (c.source, c.status),
            (ControllerKind::Nmpc as u32, COMMAND_PREVIOUS_PLAN)
        );
    }
    assert_eq!(ctl.in_charge(), ControllerKind::Pid);
    let last = t.applied.last().unwrap();
    assert_eq!(last.source, ControllerKind::Pid as u32, "the test's helm");

    // Bounds restored: one success is not enough, the second takes back over.
    ctl.nmpc_mut().set_bounds(good);
    ctl.nmpc_mut().set_relax_unreachable_surge(true);
    let t = run(
        4.5,
        &mut ctl,
        &mut plant,
        reference,
        1.0,
        true,
        Some(baseline()),
    );
    assert_eq!(t.outputs.len(), 2);
    assert!(t.outputs.iter().all(|o| o.report.applied()));
    assert_eq!(t.outputs[0].status.in_charge, ControllerKind::Pid as u32);
    assert_eq!(t.outputs[1].status.in_charge, ControllerKind::Nmpc as u32);
    assert_eq!(
        t.outputs[1].command.unwrap().source,
        ControllerKind::Nmpc as u32
    );
}

#[test]
fn an_iteration_limit_is_a_failure_too_and_the_plan_is_still_proposed() {
    let cfg = NmpcConfig {
        max_iter: 1,
        ..Default::default()
    };
    let mut ctl = NmpcController::new(&cfg, VesselParams::telemetron(), true).unwrap();
    let mut plant = Plant::calm();
    let t = run(
        0.0,
        &mut ctl,
        &mut plant,
        |_| guidance(1.0, 7.0, 0.0),
        2.0,
        true,
        None,
    );
    for out in &t.outputs {
        assert_eq!(out.status.solver_status, SolverOutcome::Limit as u32);
        // The NMPC proposes its shifted plan, marked as a failure.
        assert_eq!(out.command.unwrap().status, COMMAND_PREVIOUS_PLAN);
        assert_eq!(out.command.unwrap().source, ControllerKind::Nmpc as u32);
        assert!(out.command.unwrap().tau_surge_n.is_finite());
    }
    assert!(t.outputs.len() >= 3);
}

#[test]
fn the_estimate_is_used_only_when_healthy_and_never_without_the_observer() {
    let state = sample(&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0]);
    let g = GuidanceReference {
        surge_des_mps: 5.0,
        ..Default::default()
    };
    for (observer, healthy, used) in [(true, 1, 1), (true, 0, 0), (false, 1, 0)] {
        let mut ctl =
            NmpcController::new(&NmpcConfig::default(), VesselParams::telemetron(), observer)
                .unwrap();
        let d = DisturbanceEstimate {
            healthy,
            ..Default::default()
        };
        let inputs = Inputs {
            state: Some(&state),
            guidance: Some(&g),
            disturbance: Some(&d),
        };
        let out = ctl.step(0, &inputs).unwrap();
        assert_eq!(out.status.disturbance_used, used, "{observer} {healthy}");
    }
    // No guidance yet: nothing to do, and the sample stays due.
    let mut ctl =
        NmpcController::new(&NmpcConfig::default(), VesselParams::telemetron(), true).unwrap();
    let inputs = Inputs {
        state: Some(&state),
        ..Default::default()
    };
    assert!(ctl.step(0, &inputs).is_none());
    assert!(ctl.due(20_000_000));
}
