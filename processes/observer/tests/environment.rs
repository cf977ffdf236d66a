//! The observer in a real sea: wind, current and waves through `Environment`, the boat on LOS +
//! PID through two 90 degree turns, the estimate against `equivalent_disturbance`.
//!
//! Run with `--nocapture` for the tables.

mod common;

use common::*;
use fairway_model::params::VesselParams;
use fairway_observer::{Discretisation, DisturbanceObserver, DisturbanceObserverBuilder};

const DURATION_S: f64 = 300.0;
/// Statistics start after the first settle time of the slowest observer compared.
const FROM_S: f64 = 25.0;

fn build(model_scale: f64, gamma: f64, h_s: f64, d: Discretisation) -> DisturbanceObserver {
    DisturbanceObserverBuilder::new(VesselParams::telemetron().with_model_error(model_scale))
        .gains_per_s([gamma; 3])
        .update_period_s(h_s)
        .discretisation(d)
        .create()
        .unwrap()
}

fn default_observer() -> DisturbanceObserver {
    build(1.0, 1.0, DT_S, Discretisation::Trapezoidal)
}

/// The straight stretches of the dog-leg run once the boat has settled on them (the turns are
/// at about 100 s and 200 s; the run is deterministic).
fn on_straight_legs(t_s: f64) -> bool {
    (40.0..95.0).contains(&t_s) || (140.0..195.0).contains(&t_s) || (240.0..300.0).contains(&t_s)
}

fn mean_error(rec: &[Record], keep: impl Fn(f64) -> bool) -> [f64; 3] {
    let used: Vec<_> = rec.iter().filter(|r| keep(r.t_s)).collect();
    [0, 1, 2].map(|i| used.iter().map(|r| r.error()[i]).sum::<f64>() / used.len() as f64)
}

#[test]
fn estimate_follows_wind_current_and_waves() {
    let mut obs = [default_observer()];
    let rec = environment_run(&mut obs, scenario5_sea(true), DURATION_S, None).remove(0);
    let e = rmse(&rec, FROM_S);
    let m = max_abs_error(&rec, FROM_S);
    let t = rms_truth(&rec, FROM_S);
    let bias = mean_error(&rec, on_straight_legs);
    println!("scenario-5 sea, Gamma 1 /s @ 50 Hz: RMSE {e:.0?}, max {m:.0?}, RMS truth {t:.0?}");
    println!("  mean error on the straight legs {bias:.1?}");
    // Most of the error is first-order wave force at the encounter frequency (periods of a few
    // seconds), which a 1 s observer follows attenuated and late; on average it is unbiased.
    // Regression bounds with about 30 % margin over the measured [302, 1052, 692].
    let limit = [400.0, 1400.0, 900.0];
    for i in 0..3 {
        assert!(e[i] < limit[i], "axis {i}: {e:?}");
        assert!(bias[i].abs() < 0.05 * t[i], "axis {i}: bias {bias:?}");
    }
    assert!(rec
        .iter()
        .all(|r| r.est.tau_hat.iter().all(|x| x.is_finite())));
    assert_eq!(obs[0].stats().resets, 0);
}

#[test]
fn without_waves_the_estimate_is_exact_on_straight_legs_and_lags_in_turns() {
    let mut obs = [default_observer()];
    let rec = environment_run(&mut obs, scenario5_sea(false), DURATION_S, None).remove(0);
    let e = rmse(&rec, FROM_S);
    let m = max_abs_error(&rec, FROM_S);
    let t = rms_truth(&rec, FROM_S);
    println!("wind + current only: RMSE {e:.1?}, max {m:.1?}, RMS truth {t:.0?}");
    let mut worst_straight: [f64; 3] = [0.0; 3];
    for r in rec.iter().filter(|r| on_straight_legs(r.t_s)) {
        for (i, worst) in worst_straight.iter_mut().enumerate() {
            let err = r.error()[i].abs();
            *worst = worst.max(err);
            assert!(
                err <= 0.02 * r.truth[i].abs() + 10.0,
                "t = {}: {:?}",
                r.t_s,
                r.error()
            );
        }
    }
    println!("  worst error on the straight legs {worst_straight:.1?}");
    // In the turns the current's equivalent force swings by kilonewtons within seconds (the sway
    // damping is quadratic in the relative sway): the 1 s lag shows there. Regression bounds with
    // margin over the measured [84, 331, 60].
    let limit = [120.0, 450.0, 90.0];
    for i in 0..3 {
        assert!(e[i] < limit[i], "axis {i}: {e:?}");
    }
}

#[test]
fn gain_sweep_and_discretisation_in_the_scenario_5_sea() {
    let settings: Vec<(&str, f64, f64, Discretisation)> = vec![
        (
            "paper 0.2 @ 2 Hz, Euler",
            0.2,
            0.5,
            Discretisation::ExplicitEuler,
        ),
        (
            "0.2 @ 2 Hz, trapezoidal",
            0.2,
            0.5,
            Discretisation::Trapezoidal,
        ),
        ("0.2 @ 50 Hz", 0.2, DT_S, Discretisation::Trapezoidal),
        ("0.5 @ 50 Hz", 0.5, DT_S, Discretisation::Trapezoidal),
        (
            "1 @ 50 Hz (default)",
            1.0,
            DT_S,
            Discretisation::Trapezoidal,
        ),
        ("2 @ 50 Hz", 2.0, DT_S, Discretisation::Trapezoidal),
        ("5 @ 50 Hz", 5.0, DT_S, Discretisation::Trapezoidal),
    ];
    let mut obs: Vec<_> = settings
        .iter()
        .map(|&(_, g, h, d)| build(1.0, g, h, d))
        .collect();
    let noisy_obs = obs.clone();
    for (label, sea, noise) in [
        ("waves, no noise", true, None),
        ("no waves, no noise", false, None),
        (
            "waves, noise 0.05 m/s, 0.2 deg/s",
            true,
            Some(Noise {
                velocity_mps: 0.05,
                yaw_rate_radps: 0.2f64.to_radians(),
            }),
        ),
    ] {
        let mut o = if noise.is_some() {
            noisy_obs.clone()
        } else {
            obs.clone()
        };
        let recs = environment_run(&mut o, scenario5_sea(sea), DURATION_S, noise);
        println!("RMSE [N, N, N m] from {FROM_S} s, {label}:");
        let mut rmses = Vec::new();
        for ((name, ..), rec) in settings.iter().zip(&recs) {
            let e = rmse(rec, FROM_S);
            println!("  {name:<26} {e:>7.0?}");
            rmses.push(e);
        }
        // Larger gains follow the waves better but amplify noise: the default stays among the
        // best without noise and better than the fastest with it.
        if noise.is_some() {
            for i in 0..2 {
                assert!(rmses[4][i] < rmses[6][i], "noise: {rmses:?}");
            }
        } else {
            for i in 0..3 {
                assert!(
                    rmses[4][i] < rmses[0][i],
                    "default beats the paper's setting: {rmses:?}"
                );
            }
        }
    }
    obs.clear();
}

#[test]
fn five_percent_model_error_in_the_sea_stays_within_the_documented_bound() {
    // Bound (crate docs): the error against the true d is the exact-model error plus
    // (s - 1)(tau + d) filtered, so RMS(e_wrong) <= RMS(e_exact) + (s - 1) RMS(tau + d).
    let s = 1.05;
    let mut obs = [
        default_observer(),
        build(s, 1.0, DT_S, Discretisation::Trapezoidal),
    ];
    let mut recs = environment_run(&mut obs, scenario5_sea(true), DURATION_S, None);
    let wrong = recs.pop().unwrap();
    let exact = recs.pop().unwrap();
    let e_exact = rmse(&exact, FROM_S);
    let e_wrong = rmse(&wrong, FROM_S);
    let used: Vec<_> = wrong.iter().filter(|r| r.t_s >= FROM_S).collect();
    let rms_tau_d = [0, 1, 2].map(|i| {
        (used
            .iter()
            .map(|r| (r.applied[i] + r.truth[i]).powi(2))
            .sum::<f64>()
            / used.len() as f64)
            .sqrt()
    });
    let bound = [0, 1, 2].map(|i| e_exact[i] + (s - 1.0) * rms_tau_d[i]);
    println!("5 % model error: RMSE {e_wrong:.0?} (exact model {e_exact:.0?}), bound {bound:.0?}");
    println!("  max |e| {:.0?}", max_abs_error(&wrong, FROM_S));
    for i in 0..3 {
        assert!(e_wrong[i] <= bound[i], "axis {i}: {e_wrong:?} vs {bound:?}");
    }
}
