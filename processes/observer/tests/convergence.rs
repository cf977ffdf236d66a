//! The observer against a known disturbance, with `fairway-model` as the plant.
//!
//! Run with `--nocapture` to see the measured figures.

mod common;

use common::*;
use fairway_model::params::VesselParams;
use fairway_observer::{Discretisation, DisturbanceObserverBuilder, StepKind};

/// A turning, accelerating boat: Coriolis and all damping terms are active.
const X0: [f64; 6] = [0.0, 0.0, 0.0, 3.0, 0.0, 0.0];
const TAU: [f64; 3] = [9000.0, 0.0, 1500.0];
const D: [f64; 3] = [600.0, -900.0, 400.0];

fn within(e: [f64; 3], d: [f64; 3], frac: f64) -> bool {
    (0..3).all(|i| e[i].abs() <= frac * d[i].abs())
}

#[test]
fn constant_disturbance_is_recovered_to_2_percent_in_5_time_constants() {
    // Default: Gamma = 1 /s at the plant's 50 Hz, so 5 time constants = 5 s = 250 ticks.
    let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron())
        .create()
        .unwrap();
    let rec = open_loop(&mut obs, X0, 3000, |_| TAU, |_| D, |_, _, _| {});
    let at = |t_s: f64| rec[(t_s / DT_S).round() as usize];
    let e5 = at(5.0).error();
    println!("Gamma 1 /s @ 50 Hz: error after 5 s = {e5:.2?} N (d = {D:?})");
    assert!(within(e5, D, 0.02), "{e5:?}");
    // It stays there while the boat keeps turning and accelerating.
    let worst = max_abs_error(&rec, 5.0);
    println!("  worst error 5..60 s = {worst:.2?}");
    assert!(within(worst, D, 0.02), "{worst:?}");
    // Exponential as designed: the error after 1 time constant is e^-1 of the start.
    let e1 = at(1.0).error();
    for i in 0..3 {
        let ratio = e1[i] / -D[i];
        assert!((ratio - (-1.0f64).exp()).abs() < 0.01, "axis {i}: {ratio}");
    }
    assert!(at(5.0).est.healthy && !at(4.9).est.healthy);
}

#[test]
fn the_papers_setting_converges_too() {
    // Gamma = 0.2 /s at h = 0.5 s (2 Hz), fed the 50 Hz plant ticks: 5 time constants = 25 s.
    for d in [Discretisation::Trapezoidal, Discretisation::ExplicitEuler] {
        let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron())
            .gains_per_s([0.2; 3])
            .update_period_s(0.5)
            .discretisation(d)
            .create()
            .unwrap();
        let rec = open_loop(&mut obs, X0, 5000, |_| TAU, |_| D, |_, _, _| {});
        let updates = rec.iter().filter(|r| r.kind == StepKind::Updated).count();
        assert_eq!(updates, 200, "2 Hz over 100 s");
        let e25 = rec[1250].error();
        let worst = max_abs_error(&rec, 25.0);
        println!("paper Gamma 0.2 @ 2 Hz {d:?}: error after 25 s = {e25:.1?}, worst 25..100 s = {worst:.1?}");
        if d == Discretisation::Trapezoidal {
            assert!(within(e25, D, 0.02), "{e25:?}");
        }
    }
}

#[test]
fn slowly_varying_disturbance_is_tracked_with_lag_one_over_gamma() {
    // A ramp: the steady error is slope * lag. The disturbance is sampled at the tick and held
    // over the next step (as the plant does), so against its value at t_k the lag is exactly
    // 1 / Gamma (the filter's 1/Gamma - h plus the one held step).
    let slope = [20.0, -15.0, 10.0];
    let gamma = 1.0;
    let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron())
        .gains_per_s([gamma; 3])
        .create()
        .unwrap();
    let rec = open_loop(
        &mut obs,
        X0,
        3000,
        |_| TAU,
        |t| slope.map(|s| s * t),
        |_, _, _| {},
    );
    let e = rec[3000].error();
    let lag_s = [0, 1, 2].map(|i| -e[i] / slope[i]);
    println!("ramp: error at 60 s = {e:.3?}, lag = {lag_s:.4?} s");
    for l in lag_s {
        assert!((l - 1.0 / gamma).abs() < 0.01, "{lag_s:?}");
    }

    // A sinusoid of period 60 s and 1 kN: first-order tracking, amplitude error
    // A w / sqrt(Gamma^2 + w^2) (105 N), lag atan(w / Gamma) / w (about 1 s).
    let w = std::f64::consts::TAU / 60.0;
    let amp = [1000.0, 1000.0, 1000.0];
    let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron())
        .create()
        .unwrap();
    let rec = open_loop(
        &mut obs,
        X0,
        9000,
        |_| TAU,
        |t| amp.map(|a| a * (w * t).sin()),
        |_, _, _| {},
    );
    let worst = max_abs_error(&rec, 20.0);
    let expected = 1000.0 * w / (gamma * gamma + w * w).sqrt();
    // Best shift of the truth against the estimate: the lag.
    let best_shift = (0..150)
        .min_by(|&a, &b| {
            let err = |s: usize| -> f64 {
                rec[1000..]
                    .iter()
                    .zip(&rec[1000 - s..])
                    .map(|(r, past)| (r.est.tau_hat[1] - past.truth[1]).powi(2))
                    .sum()
            };
            err(a).total_cmp(&err(b))
        })
        .unwrap();
    println!(
        "sinusoid 60 s, 1 kN: worst error {worst:.1?} N (first-order prediction {expected:.1}), lag {:.2} s",
        best_shift as f64 * DT_S
    );
    for m in worst {
        assert!(m < 1.1 * expected, "{worst:?} vs {expected}");
    }
    assert!(
        (best_shift as f64 * DT_S - 1.0).abs() <= 0.1,
        "{best_shift}"
    );
}

#[test]
fn five_percent_model_error_stays_bounded() {
    // The observer's model is 5 % heavier and draggier than the plant. Everything in the model
    // scales by s = 1.05, so the estimate converges to s d + (s - 1) tau: the error against the
    // true d is (s - 1)(tau + d) per axis, the documented bound.
    let s = 1.05;
    let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron().with_model_error(s))
        .create()
        .unwrap();
    let rec = open_loop(&mut obs, X0, 3000, |_| TAU, |_| D, |_, _, _| {});
    let bound = [0, 1, 2].map(|i| (s - 1.0) * (TAU[i] + D[i]));
    let e = rec[3000].error();
    println!("model error 5 %: error at 60 s = {e:.1?}, (s - 1)(tau + d) = {bound:.1?}");
    for i in 0..3 {
        // Converged to the predicted offset within 1 N, never beyond it by more than 2 % of d.
        assert!(
            (e[i] - bound[i]).abs() < 1.0,
            "axis {i}: {e:?} vs {bound:?}"
        );
    }
    for r in rec.iter().filter(|r| r.t_s >= 5.0) {
        let e = r.error();
        for i in 0..3 {
            assert!(
                e[i].abs() <= bound[i].abs() + 0.02 * D[i].abs(),
                "{}: {e:?}",
                r.t_s
            );
        }
    }
}

#[test]
fn explicit_euler_is_biased_in_transients_trapezoidal_is_not() {
    // Converged on a gentle cruise for 30 s (5 time constants of the slower setting), then full
    // thrust and full rudder: n(nu) changes fast for the next seconds.
    let bias = |d: Discretisation, h_s: f64, gamma: f64| {
        let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron())
            .gains_per_s([gamma; 3])
            .update_period_s(h_s)
            .settle_time_s(0.0)
            .discretisation(d)
            .create()
            .unwrap();
        let rec = open_loop(
            &mut obs,
            X0,
            3000,
            |t| {
                if t < 30.0 {
                    [3000.0, 0.0, 0.0]
                } else {
                    [13_100.0, 0.0, 2580.0]
                }
            },
            |_| D,
            |_, _, _| {},
        );
        // Stop before the end: at 2 Hz the last record may fall between updates.
        let before = max_abs_error(&rec[..1499], 25.0);
        let during = max_abs_error(&rec[..2999], 30.0);
        (before, during)
    };
    let (e50_0, euler_50) = bias(Discretisation::ExplicitEuler, 0.02, 1.0);
    let (t50_0, trap_50) = bias(Discretisation::Trapezoidal, 0.02, 1.0);
    let (e2_0, euler_2) = bias(Discretisation::ExplicitEuler, 0.5, 0.2);
    let (t2_0, trap_2) = bias(Discretisation::Trapezoidal, 0.5, 0.2);
    println!("worst error [N, N, N m] while cruising (25-30 s) / after full thrust and rudder (30-60 s):");
    println!("  50 Hz Gamma 1:  Euler {e50_0:.1?} / {euler_50:.1?}  trapezoidal {t50_0:.1?} / {trap_50:.1?}");
    println!(
        "  2 Hz Gamma 0.2: Euler {e2_0:.1?} / {euler_2:.1?}  trapezoidal {t2_0:.1?} / {trap_2:.1?}"
    );
    for i in 0..3 {
        assert!(
            trap_50[i] < 1.0 && euler_50[i] > 3.0 * trap_50[i],
            "axis {i}"
        );
        assert!(trap_2[i] < 0.3 * euler_2[i], "axis {i}");
    }
}
