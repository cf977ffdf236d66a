//! Closed loop in-process, ticked like lockstep, with the vessel model as the plant.

mod common;

use common::{guidance, run, run_feedback, Trace};
use fairway_model::geometry::wrap_pi;
use fairway_model::params::VesselParams;
use fairway_nmpc::controller::NmpcController;
use fairway_nmpc::sim::Plant;
use fairway_scenario::nmpc::NmpcConfig;
use fairway_types::{ControllerKind, GuidanceReference, SolverOutcome};

fn controller(observer: bool) -> NmpcController {
    NmpcController::new(&NmpcConfig::default(), VesselParams::telemetron(), observer).unwrap()
}

/// No bound of the OCP broken by the plant or the commands, and every solve applied.
fn assert_within_bounds(ctl: &NmpcController, trace: &Trace) {
    let b = ctl.nmpc().settings().bounds;
    for x in &trace.states {
        assert!(
            x[5].abs() <= b.yaw_rate_radps[1] * (1.0 + 1e-6),
            "yaw rate {}",
            x[5]
        );
        assert!(
            x[3] >= b.surge_mps[0] && x[3] <= b.surge_mps[1],
            "surge {}",
            x[3]
        );
    }
    for c in &trace.applied {
        assert!(c.tau_surge_n >= b.tau_surge_n[0] && c.tau_surge_n <= b.tau_surge_n[1]);
        assert!(c.tau_yaw_nm.abs() <= b.tau_yaw_nm[1]);
    }
    for o in &trace.outputs {
        assert!(
            o.status.solver_status == SolverOutcome::Solved as u32,
            "{:?}",
            o.report
        );
        assert_eq!(o.status.in_charge, ctl.kind() as u32);
    }
}

fn heading_err_deg(x: &[f64; 6], h: f64) -> f64 {
    wrap_pi(h - x[2]).to_degrees()
}

#[test]
fn heading_step_and_speed_step_are_tracked_within_bounds() {
    // mu = 0 (no field) and mu = 1 (at the safety radius: heading and surge weigh double).
    let mut settle = Vec::new();
    for mu in [0.0, 1.0] {
        let mut ctl = controller(true);
        let mut plant = Plant::calm();
        plant.x[3] = 5.0;
        let reference = |t: f64| {
            if t < 40.0 {
                guidance(60f64.to_radians(), 8.0, mu)
            } else if t < 80.0 {
                guidance(-30f64.to_radians(), 3.0, mu)
            } else {
                guidance(-25f64.to_radians(), 3.0, mu)
            }
        };
        let trace = run(0.0, &mut ctl, &mut plant, reference, 100.0, true, None);
        assert_within_bounds(&ctl, &trace);
        // Settled on the first step by 40 s and on the second by 80 s.
        let at = |t: f64| trace.states[(t * 50.0) as usize - 1];
        let x = at(40.0);
        assert!(heading_err_deg(&x, 60f64.to_radians()).abs() < 0.5, "{x:?}");
        assert!((x[3] - 8.0).abs() < 0.02, "{x:?}");
        let x = at(80.0);
        assert!(
            heading_err_deg(&x, -30f64.to_radians()).abs() < 0.5,
            "{x:?}"
        );
        assert!((x[3] - 3.0).abs() < 0.02, "{x:?}");
        // The 90 deg turn used the yaw-rate bound: it is what limits turning.
        let rmax = trace.states.iter().map(|x| x[5].abs()).fold(0.0, f64::max);
        assert!(rmax > 0.95 * 15f64.to_radians(), "{rmax}");
        // A small 5 deg step (not rate-limited): time to within 0.5 deg.
        let t = trace.states[80 * 50..]
            .iter()
            .position(|x| heading_err_deg(x, -25f64.to_radians()).abs() < 0.5)
            .unwrap();
        settle.push(t as f64 * 0.02);
        // The command carries the reference it tracked.
        let c = trace.outputs.last().unwrap().command.unwrap();
        assert!((c.heading_ref_rad + 25f64.to_radians()).abs() < 1e-9);
        assert_eq!(c.surge_ref_mps, 3.0);
        assert_eq!(c.source, ControllerKind::Nmpc as u32);
        // One sample every 0.5 s from the first tick on.
        assert_eq!(trace.outputs.len(), 200);
        // The plan starts at the measured state and spans the horizon.
        let plan = &trace.outputs.last().unwrap().plan;
        assert_eq!(plan.count, 61);
        assert_eq!(plan.dt_s, 0.5);
    }
    // Near a field the heading is held tighter: the small step settles sooner.
    assert!(settle[1] < settle[0], "settling {settle:?} s for mu = 0, 1");
}

#[test]
fn heading_wrap_turns_the_short_way_across_180_deg() {
    for (from, to) in [(170.0f64, -170.0f64), (-170.0, 170.0)] {
        let mut ctl = controller(true);
        let mut plant = Plant::calm();
        plant.x[2] = from.to_radians();
        plant.x[3] = 7.0;
        let trace = run(
            0.0,
            &mut ctl,
            &mut plant,
            |_| guidance(to.to_radians(), 7.0, 0.0),
            30.0,
            true,
            None,
        );
        assert_within_bounds(&ctl, &trace);
        // 170 -> -170 deg is +20 deg, to starboard (r > 0); -170 -> 170 is to port.
        let sign = -(to - from).signum();
        for x in &trace.states {
            // Never more than a few degrees outside the 20 deg arc through 180.
            assert!(x[2].abs() > 165f64.to_radians(), "went the long way: {x:?}");
            assert!(x[5] * sign > -0.01, "turned the wrong way: {x:?}");
        }
        let last = trace.states.last().unwrap();
        assert!(
            heading_err_deg(last, to.to_radians()).abs() < 0.5,
            "{last:?}"
        );
    }
}

#[test]
fn the_observer_removes_the_offset_a_constant_disturbance_leaves() {
    // Guidance asks for a course of 0; the NMPC holds heading minus the model's crab angle.
    let run_with = |observer: bool| {
        let mut ctl = controller(observer);
        let mut plant = Plant::calm();
        plant.force_body = [-800.0, 500.0, 150.0];
        plant.current_ned_mps = [0.3, 0.0];
        plant.x[3] = 6.0;
        let trace = run(
            0.0,
            &mut ctl,
            &mut plant,
            |_| guidance(0.0, 6.0, 0.0),
            60.0,
            observer,
            None,
        );
        assert_within_bounds(&ctl, &trace);
        let used = trace.outputs.last().unwrap().status.disturbance_used;
        assert_eq!(used, u32::from(observer));
        let x = *trace.states.last().unwrap();
        (
            course_err_deg(&x, 0.0).abs(),
            (x[3] - 6.0).abs(),
            ctl.kind(),
        )
    };
    let (c_obs, u_obs, k_obs) = run_with(true);
    let (c_no, u_no, k_no) = run_with(false);
    assert_eq!(k_obs, ControllerKind::Nmpc);
    assert_eq!(k_no, ControllerKind::NmpcNoObserver);
    // Measured: 0.001 m/s and 0.001 deg of course with the estimate; 0.036 m/s and 7.3 deg
    // (the heading offset plus the uncorrected crab angle) without.
    assert!(
        u_obs < 0.005 && c_obs < 0.05,
        "observer: {u_obs} m/s, {c_obs} deg"
    );
    assert!(u_no > 0.02, "no observer: {u_no} m/s offset expected");
    assert!(c_no > 1.0, "no observer: {c_no} deg offset expected");
}

/// Course over ground minus `chi`: the plant's velocities are over ground.
fn course_err_deg(x: &[f64; 6], chi: f64) -> f64 {
    wrap_pi(x[2] + x[4].atan2(x[3]) - chi).to_degrees()
}

/// LOS along the line East = 0 heading North (method.md section 2, K_i = 0): the cross-track
/// error is the East coordinate.
fn los_north(delta_m: f64, u: f64) -> impl Fn(f64, &[f64; 6]) -> GuidanceReference {
    move |_, x| guidance((-x[1] / delta_m).atan(), u, 0.0)
}

/// Mean and largest |cross-track| over the states from `from_s` on (50 Hz).
fn cross_track(trace: &Trace, from_s: f64) -> (f64, f64) {
    let tail = &trace.states[(from_s * 50.0) as usize..];
    let mean = tail.iter().map(|x| x[1].abs()).sum::<f64>() / tail.len() as f64;
    (mean, tail.iter().map(|x| x[1].abs()).fold(0.0, f64::max))
}

#[test]
fn strong_side_disturbance_observer_nmpc_holds_the_path_without_d_it_keeps_an_offset() {
    // Port-side disturbance stronger than scenario 5's: 1 m/s of current setting East, 2500 N
    // pushing to starboard, 1200 N m turning to starboard (half the rudder), a head force.
    // LOS with the paper's 66.7 m lookahead and no integral action.
    let run_with = |observer: bool, model_scale: f64| {
        let model = VesselParams::telemetron().with_model_error(model_scale);
        let mut ctl = NmpcController::new(&NmpcConfig::default(), model, observer).unwrap();
        let mut plant = Plant::calm();
        plant.current_ned_mps = [0.0, 1.0];
        plant.force_body = [-1000.0, 2500.0, 1200.0];
        plant.x[3] = 7.0;
        let trace = run_feedback(
            0.0,
            &mut ctl,
            &mut plant,
            los_north(66.7, 7.0),
            150.0,
            observer,
            None,
        );
        // Every solve applied, the NMPC in charge throughout.
        for o in &trace.outputs {
            assert!(o.report.applied(), "{:?}", o.report);
            assert_eq!(o.status.in_charge, ctl.kind() as u32);
            assert_eq!(o.status.disturbance_used, u32::from(observer));
        }
        let last = *trace.states.last().unwrap();
        let crab = last[4].atan2(last[3]).to_degrees();
        (cross_track(&trace, 100.0), crab, last)
    };
    let ((mean_obs, max_obs), crab, x) = run_with(true, 1.0);
    let ((mean_no, _), _, x_no) = run_with(false, 1.0);
    // The drift is real: the boat crabs by more than 10 deg.
    assert!(crab.abs() > 10.0, "crab angle {crab} deg");
    // With d = tau_hat: on the path (measured 0.004 m; 0.03 m with 5 % model error) and on
    // course.
    assert!(
        mean_obs < 0.5 && max_obs < 1.0,
        "observer: |e| mean {mean_obs} m, max {max_obs} m"
    );
    assert!(course_err_deg(&x, 0.0).abs() < 0.5, "{x:?}");
    // With d = 0: an offset of metres (measured 59 m), downstream.
    assert!(mean_no > 5.0, "no observer: |e| mean {mean_no} m");
    assert!(x_no[1] > 5.0, "offset to starboard (East): {x_no:?}");
    // 5 % model error in the NMPC's model: the estimate absorbs it, the path still holds.
    let ((mean_me, max_me), _, _) = run_with(true, 1.05);
    assert!(
        mean_me < 0.5 && max_me < 1.0,
        "model error: |e| mean {mean_me} m, max {max_me} m"
    );
}

#[test]
fn a_disturbance_moment_beyond_the_rudder_gives_no_failures() {
    // 3000 N m turning to starboard against 2580 N m of rudder: the boat cannot hold its
    // heading, and while the NMPC turns it against its own limits the yaw rate exceeds its
    // bound. The paper's hard bound makes such QPs infeasible; the relaxed one keeps solving
    // and steers with full counter-rudder.
    let mut ctl = controller(true);
    let mut plant = Plant::calm();
    plant.force_body = [0.0, 0.0, 3000.0];
    plant.x[3] = 7.0;
    let reference = |t: f64| guidance(if t < 20.0 { 0.0 } else { -1.5 }, 7.0, 0.0);
    let trace = run(0.0, &mut ctl, &mut plant, reference, 60.0, true, None);
    for o in &trace.outputs {
        assert!(o.report.applied(), "{:?}", o.report);
    }
    let rmax = ctl.nmpc().settings().bounds.yaw_rate_radps[1];
    let r_peak = trace.states.iter().map(|x| x[5]).fold(0.0, f64::max);
    assert!(r_peak > rmax, "the yaw rate did leave its bound: {r_peak}");
    // Counter-rudder held at the limit once the moment wins.
    let tau_max = ctl.nmpc().settings().bounds.tau_yaw_nm[1];
    let late = &trace.applied[50 * 50..];
    assert!(late.iter().all(|c| c.tau_yaw_nm < -0.99 * tau_max));
    // With the paper's hard bound the same run fails.
    let mut hard = controller(true);
    hard.nmpc_mut().set_relax_unreachable_yaw_rate(false);
    let mut plant = Plant::calm();
    plant.force_body = [0.0, 0.0, 3000.0];
    plant.x[3] = 7.0;
    let trace = run(0.0, &mut hard, &mut plant, reference, 60.0, true, None);
    assert!(trace.outputs.iter().any(|o| !o.report.applied()));
}
