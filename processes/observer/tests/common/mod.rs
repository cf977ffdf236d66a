//! An in-process plant for the observer tests: the Telemetron of `fairway-model`, integrated with
//! RK4 on the plant's timing convention (at tick k: the state at t_k, the force held over
//! [t_{k-1}, t_k), the disturbance evaluated at t_k and held over the next step).

#![allow(dead_code)]

use fairway_model::dynamics::{equivalent_disturbance, rk4_step, saturate, Tau, VesselState};
use fairway_model::environment::{current_body, Environment, EnvironmentParams};
use fairway_model::los::{LosGuidance, LosParams};
use fairway_model::params::VesselParams;
use fairway_model::pid::FlshController;
use fairway_observer::{DisturbanceObserver, Estimate, StepKind};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Plant step \[s\] (50 Hz, the scenarios' default).
pub const DT_S: f64 = 0.02;

/// One tick as an observer saw it.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    /// Tick time \[s\].
    pub t_s: f64,
    /// What the observer returned.
    pub est: Estimate,
    /// What it did.
    pub kind: StepKind,
    /// The true equivalent disturbance at this tick.
    pub truth: [f64; 3],
    /// The force held over the step that ended here.
    pub applied: [f64; 3],
}

impl Record {
    /// `tau_hat - truth`.
    pub fn error(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.est.tau_hat[i] - self.truth[i])
    }
}

pub fn t_ns(k: u64) -> u64 {
    (k as f64 * DT_S * 1e9).round() as u64
}

pub fn nu(x: &[f64; 6]) -> [f64; 3] {
    [x[3], x[4], x[5]]
}

/// Open loop: the force `tau(t)` and the disturbance `d(t)` (both sampled at the tick and held
/// over the step), no current. `corrupt(k, nu, tau)` may spoil what the observer is fed.
pub fn open_loop(
    obs: &mut DisturbanceObserver,
    x0: [f64; 6],
    steps: u64,
    tau: impl Fn(f64) -> [f64; 3],
    d: impl Fn(f64) -> [f64; 3],
    mut corrupt: impl FnMut(u64, &mut [f64; 3], &mut [f64; 3]),
) -> Vec<Record> {
    let p = VesselParams::telemetron();
    let mut x = x0;
    let mut applied = [0.0; 3];
    let mut out = Vec::with_capacity(steps as usize + 1);
    for k in 0..=steps {
        let t_s = k as f64 * DT_S;
        let (mut nu_in, mut tau_in) = (nu(&x), applied);
        corrupt(k, &mut nu_in, &mut tau_in);
        let o = obs.update(t_ns(k), nu_in, tau_in);
        let dk = d(t_s);
        out.push(Record {
            t_s,
            est: o.estimate,
            kind: o.kind,
            truth: dk,
            applied,
        });
        applied = tau(t_s);
        x = rk4_step(&p, &x, applied, dk, [0.0; 2], DT_S);
    }
    out
}

/// Measurement noise on the velocities fed to the observers.
#[derive(Debug, Clone, Copy)]
pub struct Noise {
    /// Surge and sway \[m/s, 1 sigma\].
    pub velocity_mps: f64,
    /// Yaw rate \[rad/s, 1 sigma\].
    pub yaw_rate_radps: f64,
}

/// The scenario-5 sea (vessel.md, scenarios.md): wind 10 m/s and current 0.5 m/s setting towards
/// East, waves Hs 0.5 m, Tp 4 s, also towards East; optionally without the waves.
pub fn scenario5_sea(waves: bool) -> EnvironmentParams {
    let east = std::f64::consts::FRAC_PI_2;
    EnvironmentParams {
        wind_speed_mps: 10.0,
        wind_dir_rad: east,
        current_speed_mps: 0.5,
        current_dir_rad: east,
        waves: waves.then(|| fairway_model::environment::WaveParams {
            hs_m: 0.5,
            tp_s: 4.0,
            mean_dir_rad: east,
            ..Default::default()
        }),
        ..Default::default()
    }
}

/// Closed loop through the real environment: LOS + the feedback-linearising PID at 10 Hz along
/// a dog-leg path (north, east, north: two 90 degree turns at 7 m/s), every observer fed the
/// same (optionally noisy) measurements. Returns one record list per observer.
pub fn environment_run(
    observers: &mut [DisturbanceObserver],
    env_params: EnvironmentParams,
    duration_s: f64,
    noise: Option<Noise>,
) -> Vec<Vec<Record>> {
    let p = VesselParams::telemetron();
    let mut env = Environment::new(env_params, p, 7).unwrap();
    let mut los = LosGuidance::new(
        vec![[0.0, 0.0], [700.0, 0.0], [700.0, 700.0], [1800.0, 700.0]],
        vec![7.0; 4],
        LosParams::default(),
    )
    .unwrap();
    let mut pid = FlshController::default();
    let mut rng = StdRng::seed_from_u64(11);
    let (nv, nr) = noise.map_or((0.0, 0.0), |n| (n.velocity_mps, n.yaw_rate_radps));
    let nv = Normal::new(0.0, nv).unwrap();
    let nr = Normal::new(0.0, nr).unwrap();
    let mut x = VesselState {
        surge_mps: 7.0,
        ..Default::default()
    };
    let mut env_now = env.step(0.0, 0.0, &x);
    let mut applied = [0.0; 3];
    let mut command = Tau::default();
    let steps = (duration_s / DT_S).round() as u64;
    let mut out = vec![Vec::with_capacity(steps as usize + 1); observers.len()];
    for k in 0..=steps {
        let t_s = k as f64 * DT_S;
        let nu_c = current_body(
            x.heading_rad,
            env_now.current_speed_mps,
            env_now.current_dir_rad,
        );
        let truth = equivalent_disturbance(&p, x.nu(), nu_c, env_now.tau_env_body());
        let measured = [
            x.surge_mps + nv.sample(&mut rng),
            x.sway_mps + nv.sample(&mut rng),
            x.yaw_rate_radps + nr.sample(&mut rng),
        ];
        for (obs, rec) in observers.iter_mut().zip(out.iter_mut()) {
            let o = obs.update(t_ns(k), measured, applied);
            rec.push(Record {
                t_s,
                est: o.estimate,
                kind: o.kind,
                truth,
                applied,
            });
        }
        if k % 5 == 0 {
            let g = los.update(x.position(), 5.0 * DT_S);
            let mut m = x;
            m.surge_mps = measured[0];
            m.sway_mps = measured[1];
            m.yaw_rate_radps = measured[2];
            command = pid.compute(&p, &m, g.course_des_rad, g.speed_des_mps, 0.0, 5.0 * DT_S);
        }
        let tau = saturate(&p, command);
        applied = tau.to_array();
        x = x.rk4_step(
            &p,
            tau,
            Tau::from_array(env_now.tau_env_body()),
            env_now.current_ned_mps,
            DT_S,
        );
        env_now = env.step(t_s + DT_S, DT_S, &x);
    }
    out
}

/// RMS of the error per axis over the healthy records from `from_s` on.
pub fn rmse(records: &[Record], from_s: f64) -> [f64; 3] {
    let used: Vec<_> = records
        .iter()
        .filter(|r| r.t_s >= from_s && r.est.healthy)
        .collect();
    assert!(!used.is_empty());
    [0, 1, 2].map(|i| {
        (used.iter().map(|r| r.error()[i].powi(2)).sum::<f64>() / used.len() as f64).sqrt()
    })
}

/// RMS of the truth per axis from `from_s` on.
pub fn rms_truth(records: &[Record], from_s: f64) -> [f64; 3] {
    let used: Vec<_> = records.iter().filter(|r| r.t_s >= from_s).collect();
    [0, 1, 2]
        .map(|i| (used.iter().map(|r| r.truth[i].powi(2)).sum::<f64>() / used.len() as f64).sqrt())
}

/// Largest |error| per axis from `from_s` on.
pub fn max_abs_error(records: &[Record], from_s: f64) -> [f64; 3] {
    let mut m: [f64; 3] = [0.0; 3];
    for r in records.iter().filter(|r| r.t_s >= from_s) {
        for (mi, e) in m.iter_mut().zip(r.error()) {
            *mi = mi.max(e.abs());
        }
    }
    m
}
