//! Faults: NaN inputs, NaN and exploding estimates, and the recovery after a reset.

mod common;

use common::*;
use fairway_model::params::VesselParams;
use fairway_observer::{DisturbanceObserverBuilder, ResetCause, StepKind};

const X0: [f64; 6] = [0.0, 0.0, 0.0, 5.0, 0.0, 0.0];
const TAU: [f64; 3] = [7000.0, 0.0, 800.0];
const D: [f64; 3] = [600.0, -900.0, 400.0];

fn observer() -> fairway_observer::DisturbanceObserver {
    DisturbanceObserverBuilder::new(VesselParams::telemetron())
        .create()
        .unwrap()
}

fn within_2_percent(e: [f64; 3]) -> bool {
    (0..3).all(|i| e[i].abs() <= 0.02 * D[i].abs())
}

#[test]
fn nan_inputs_are_counted_and_never_reach_the_estimate() {
    let mut obs = observer();
    // Every 37th velocity, every 53rd force and one infinite yaw rate are garbage.
    let rec = open_loop(
        &mut obs,
        X0,
        3000,
        |_| TAU,
        |_| D,
        |k, nu, tau| {
            if k % 37 == 5 {
                nu[1] = f64::NAN;
            }
            if k % 53 == 7 {
                tau[0] = f64::NAN;
            }
            if k == 1000 {
                nu[2] = f64::INFINITY;
            }
        },
    );
    assert!(rec
        .iter()
        .all(|r| r.est.tau_hat.iter().all(|x| x.is_finite())));
    let s = obs.stats();
    let expected = (0..=3000u64)
        .filter(|k| k % 37 == 5 || k % 53 == 7 || *k == 1000)
        .count() as u64;
    assert_eq!(s.inputs_skipped, expected);
    assert_eq!(s.resets, 0);
    // A bad force breaks the force integral: held and re-anchored, not a fault.
    assert!(s.gaps > 0);
    assert!(rec.iter().filter(|r| r.t_s >= 5.0).all(|r| r.est.healthy));
    let worst = max_abs_error(&rec, 6.0);
    println!("with NaN inputs: worst error after 6 s {worst:.2?}, stats {s:?}");
    assert!(within_2_percent(worst), "{worst:?}");
}

#[test]
fn an_exploding_estimate_resets_reports_unhealthy_and_recovers() {
    let mut obs = observer();
    // A force glitch of 10 MN at t = 20 s (a corrupted sample that is still finite).
    let glitch_k = 1000;
    let rec = open_loop(
        &mut obs,
        X0,
        2000,
        |_| TAU,
        |_| D,
        |k, _, tau| {
            if k == glitch_k {
                tau[0] = 1e7;
            }
        },
    );
    let r = &rec[glitch_k as usize];
    assert_eq!(r.kind, StepKind::Reset(ResetCause::Implausible { axis: 0 }));
    assert_eq!(r.est.tau_hat, [0.0; 3]);
    assert!(!r.est.healthy);
    assert_eq!(r.est.resets, 1);
    assert_eq!(rec[glitch_k as usize + 1].kind, StepKind::Anchored);
    // Unhealthy for the settle time (5 s) after the re-anchor, then healthy and accurate again.
    let anchor_s = rec[glitch_k as usize + 1].t_s;
    for r in &rec[glitch_k as usize..] {
        let settled = r.t_s >= anchor_s + 5.0 - 1e-9;
        assert_eq!(r.est.healthy, settled, "t = {}", r.t_s);
        assert_eq!(r.est.resets, 1);
    }
    let back = rec
        .iter()
        .find(|r| r.t_s > anchor_s && r.est.healthy)
        .unwrap();
    println!(
        "reset at {:.2} s, healthy again at {:.2} s with error {:.2?}",
        r.t_s,
        back.t_s,
        back.error()
    );
    assert!(within_2_percent(back.error()), "{:?}", back.error());
    assert!(!obs.is_recovering());
    assert_eq!(obs.stats().resets, 1);
}

#[test]
fn a_nan_estimate_from_overflowing_inputs_resets() {
    let mut obs = observer();
    let mut saw_recovering = false;
    let mut rec = Vec::new();
    // Finite but absurd velocity: the damping overflows to infinity.
    let out = open_loop(
        &mut obs,
        X0,
        1000,
        |_| TAU,
        |_| D,
        |k, nu, _| {
            if k == 500 {
                nu[0] = 1e200;
            }
        },
    );
    rec.extend(out);
    assert_eq!(rec[500].kind, StepKind::Reset(ResetCause::NonFinite));
    assert!(rec
        .iter()
        .all(|r| r.est.tau_hat.iter().all(|x| x.is_finite())));
    // One glitch, one reset: the glitching sample is never used as the new anchor.
    assert_eq!(obs.stats().resets, 1);
    assert_eq!(rec[501].kind, StepKind::Anchored);
    let mut obs2 = observer();
    for k in 0..=600u64 {
        let nu = if k == 300 {
            [1e200, 0.0, 0.0]
        } else {
            [5.0, 0.0, 0.0]
        };
        obs2.update(t_ns(k), nu, [0.0; 3]);
        if k > 300 && k < 550 {
            saw_recovering |= obs2.is_recovering();
        }
    }
    assert!(
        saw_recovering,
        "the process reports Degraded while recovering"
    );
    assert!(!obs2.is_recovering(), "and Running once settled");
}
