//! The NMPC at the edges of its envelope (issue 15): astern starts, cold starts under a yaw
//! moment with the paper's hard yaw-rate bound, the RTI under a strong head force, the SQP's
//! stop rules, and the stress harness's short run.

use fairway_model::params::VesselParams;
use fairway_nmpc::ocp::{OcpInstance, OcpSettings};
use fairway_nmpc::sim::{run_closed_loop, DisturbanceFeed, Plant, Schedule};
use fairway_nmpc::solver::{Nmpc, SolveReport};
use fairway_nmpc::stress::{run, StressConfig};
use fairway_scenario::nmpc::{NmpcConfig, NmpcMode};
use fairway_types::SolverOutcome;

fn nmpc(mode: NmpcMode, n: usize, f: impl FnOnce(&mut NmpcConfig)) -> Nmpc {
    let mut cfg = NmpcConfig {
        horizon: n,
        mode,
        ..Default::default()
    };
    f(&mut cfg);
    Nmpc::new(OcpSettings::from_config(&cfg, VesselParams::telemetron())).unwrap()
}

struct Loop {
    reports: Vec<SolveReport>,
    surge: Vec<f64>,
    rudder: Vec<f64>,
}

fn closed_loop(n: &mut Nmpc, plant: Plant, schedule: &Schedule, steps: usize) -> Loop {
    let mut plant = plant;
    let mut l = Loop {
        reports: Vec::new(),
        surge: Vec::new(),
        rudder: Vec::new(),
    };
    run_closed_loop(
        n,
        &mut plant,
        schedule,
        DisturbanceFeed::Ideal,
        steps,
        |s, _, _| {
            l.reports.push(s.report);
            l.surge.push(s.x[3]);
            l.rudder.push(s.tau[1]);
        },
        |_| {},
    );
    l
}

fn failures(l: &Loop) -> usize {
    l.reports.iter().filter(|r| !r.applied()).count()
}

#[test]
fn astern_at_5_mps_every_solve_applies_and_the_boat_recovers() {
    // From -5 m/s the thrust cannot reach u_min = -2 m/s within one interval: the paper's hard
    // bound is infeasible, the relaxed one drives ahead at full thrust.
    let x0 = [0.0, 0.0, 0.0, -5.0, 0.0, 0.0];
    let inst = OcpInstance::new(x0, 0.0, 6.0, 0.0, [0.0; 3]);
    for mode in [NmpcMode::Rti, NmpcMode::Sqp] {
        let mut hard = nmpc(mode, 30, |c| c.relax_unreachable_surge = false);
        assert_eq!(
            hard.solve(&inst).outcome,
            SolverOutcome::Infeasible,
            "{mode:?}"
        );
        let mut n = nmpc(mode, 30, |_| {});
        let r = n.solve(&inst);
        assert!(r.applied(), "{mode:?}: {r:?}");
        let tmax = n.settings().bounds.tau_surge_n[1];
        assert!(n.plan().inputs[0][0] > tmax - 1.0, "{mode:?}: full ahead");

        let mut n = nmpc(mode, 30, |_| {});
        let plant = Plant {
            x: x0,
            ..Plant::calm()
        };
        let l = closed_loop(&mut n, plant, &Schedule(vec![(0.0, 0.0, 6.0)]), 60);
        assert_eq!(failures(&l), 0, "{mode:?}");
        let back = l
            .surge
            .iter()
            .position(|&u| u >= -2.0)
            .expect("back inside");
        assert!(back <= 4, "{mode:?}: inside u_min after {back} samples");
        assert!(l.surge[back..].iter().all(|&u| u >= -2.0), "{mode:?}");
        assert!((l.surge[59] - 6.0).abs() < 0.3, "{mode:?}: {}", l.surge[59]);
    }
}

#[test]
fn the_surge_relaxation_leaves_reachable_bounds_alone() {
    // The bench's closed loop (turns, speed steps, a current): identical with the surge
    // relaxation on and off, where every bound is reachable.
    for mode in [NmpcMode::Rti, NmpcMode::Sqp] {
        let mut on = nmpc(mode, 20, |_| {});
        let mut off = nmpc(mode, 20, |c| c.relax_unreachable_surge = false);
        let a = closed_loop(&mut on, Plant::bench(), &Schedule::bench(), 40);
        let b = closed_loop(&mut off, Plant::bench(), &Schedule::bench(), 40);
        assert_eq!(a.rudder, b.rudder, "{mode:?}");
        assert_eq!(a.surge, b.surge, "{mode:?}");
    }
}

#[test]
fn cold_start_under_a_2_knm_yaw_moment_with_the_hard_yaw_rate_bound() {
    // The paper-literal setting (no yaw-rate relaxation): a constant 2 kN m moment, well
    // within the rudder's 2580 N m, from a calm start. The first guess's rudder cancels the
    // estimated moment, so its linearisation is feasible.
    for mode in [NmpcMode::Rti, NmpcMode::Sqp] {
        let mut n = nmpc(mode, 30, |c| c.relax_unreachable_yaw_rate = false);
        let plant = Plant {
            force_body: [0.0, 0.0, 2000.0],
            ..Plant::calm()
        };
        let l = closed_loop(&mut n, plant, &Schedule::bench(), 60);
        assert_eq!(failures(&l), 0, "{mode:?}");
        // Holding the first heading takes about -2000 N m of rudder.
        let mean: f64 = l.rudder[10..30].iter().sum::<f64>() / 20.0;
        assert!((mean + 2000.0).abs() < 300.0, "{mode:?}: {mean}");
    }
}

/// Reversals of the applied yaw moment with both steps above 500 N m, and the largest step
/// from `from` on.
fn chatter(rudder: &[f64], from: usize) -> (usize, f64) {
    let d: Vec<f64> = rudder.windows(2).map(|w| w[1] - w[0]).collect();
    let reversals = d
        .windows(2)
        .filter(|w| w[0] * w[1] < 0.0 && w[0].abs().min(w[1].abs()) > 500.0)
        .count();
    let max = d[from..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (reversals, max)
}

#[test]
fn under_an_8_kn_head_force_the_rti_rudder_does_not_chatter() {
    // 8 kN against the bow saturates the surge force; the plain RTI step then makes the
    // rudder alternate by thousands of N m from sample to sample through the turn. The
    // line search damps it.
    let plant = Plant {
        force_body: [-8000.0, 0.0, 0.0],
        ..Plant::calm()
    };
    let schedule = Schedule(vec![(0.0, 0.0, 7.0), (5.0, 90.0, 7.0)]);
    let mut plain = nmpc(NmpcMode::Rti, 60, |c| c.rti_line_search = false);
    let l = closed_loop(&mut plain, plant, &schedule, 60);
    let (rev_plain, max_plain) = chatter(&l.rudder, 15);
    let mut damped = nmpc(NmpcMode::Rti, 60, |_| {});
    let l = closed_loop(&mut damped, plant, &schedule, 60);
    let (rev, max) = chatter(&l.rudder, 15);
    eprintln!("plain: {rev_plain} reversals, max step {max_plain:.0}; damped: {rev}, {max:.0}");
    assert!(rev_plain >= 10, "the plain RTI chatters here: {rev_plain}");
    assert_eq!(failures(&l), 0);
    assert!(rev <= 3, "{rev} reversals");
    // Past the turn's first full-rudder samples, no step beyond 1000 N m (the plain RTI's
    // reach 3600 N m).
    assert!(max < 1000.0, "largest step {max} N m");
}

#[test]
fn sqp_stops_by_its_rules_and_keeps_the_best_iterate() {
    // A yaw moment beyond the rudder (3500 N m against 2580): no input holds the heading or
    // the yaw rate within its bound. With the relaxed bound recomputed at every iterate the
    // SQP chased a moving target to its iteration limit; frozen after the first it converges.
    let plant = Plant {
        force_body: [0.0, 0.0, 3500.0],
        ..Plant::calm()
    };
    let run = || {
        let mut n = nmpc(NmpcMode::Sqp, 30, |_| {});
        closed_loop(&mut n, plant, &Schedule(vec![(0.0, 0.0, 6.0)]), 20)
    };
    let a = run();
    assert_eq!(failures(&a), 0);
    let converged = a.reports.iter().filter(|r| r.converged).count();
    eprintln!("{converged} of {} converged", a.reports.len());
    assert!(converged >= 15, "{converged} of 20 converged");
    for r in &a.reports {
        assert!(
            r.converged || r.outcome == SolverOutcome::AlmostSolved,
            "{r:?}"
        );
    }
    // Lockstep has no time budget: the same iterations, the same plan, bit for bit.
    let b = run();
    assert_eq!(a.rudder, b.rudder);

    // A budget (realtime only) stops after the first QP and applies its iterate.
    let mut n = nmpc(NmpcMode::Sqp, 30, |_| {});
    n.set_sqp_time_budget(1e-9);
    let inst = OcpInstance::new([0.0, 0.0, 0.0, 5.0, 0.0, 0.0], 1.5, 8.0, 0.0, [0.0; 3]);
    let r = n.solve(&inst);
    assert_eq!(r.sqp_iterations, 1, "{r:?}");
    assert_eq!(r.outcome, SolverOutcome::AlmostSolved);
    let mut free = nmpc(NmpcMode::Sqp, 30, |_| {});
    let r = free.solve(&inst);
    assert!(r.converged && r.sqp_iterations > 1, "{r:?}");
}

#[test]
fn the_stress_harness_short_run_has_no_failures() {
    let v = run(&StressConfig::short());
    for mode in ["rti", "sqp"] {
        assert_eq!(v["totals"][mode]["failures"], 0, "{mode}: {}", v["totals"]);
        assert!(v["totals"][mode]["solves"].as_u64().unwrap() > 200);
        let astern = &v["families"]["astern"][mode];
        assert!(
            astern["surge_inside_bounds_from_s"].as_f64().unwrap() <= 2.0,
            "{astern}"
        );
    }
    assert_eq!(v["families"]["head_force"]["rti"]["rudder_chatter"], 0);
}
