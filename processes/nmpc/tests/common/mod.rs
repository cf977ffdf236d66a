//! Shared by the integration tests: the NMPC controller on the model plant at 50 Hz, ticked
//! the way lockstep ticks it (state of tick k in, command applied from tick k on).

#![allow(dead_code)]

use fairway_nmpc::controller::{Inputs, NmpcController, StepOutput};
use fairway_nmpc::sim::Plant;
use fairway_types::{
    BodyForce, ControlCommand, ControllerKind, DisturbanceEstimate, GuidanceReference,
    VesselStateSample,
};

/// Plant tick [ns].
pub const TICK_NS: u64 = 20_000_000;

/// What a run saw.
#[derive(Debug, Default)]
pub struct Trace {
    /// Plant states after each tick.
    pub states: Vec<[f64; 6]>,
    /// Outputs of every NMPC sample.
    pub outputs: Vec<StepOutput>,
    /// Commands applied, per tick.
    pub applied: Vec<ControlCommand>,
}

/// The state sample the plant would publish.
pub fn sample(x: &[f64; 6]) -> VesselStateSample {
    VesselStateSample {
        north_m: x[0],
        east_m: x[1],
        heading_rad: x[2],
        surge_mps: x[3],
        sway_mps: x[4],
        yaw_rate_radps: x[5],
        ..Default::default()
    }
}

/// Guidance asking for `heading_rad` and `surge_mps` with field weight `mu`.
pub fn guidance(heading_rad: f64, surge_mps: f64, mu: f64) -> GuidanceReference {
    GuidanceReference {
        heading_des_rad: heading_rad,
        surge_des_mps: surge_mps,
        weight_mu: mu,
        ..Default::default()
    }
}

/// Runs `seconds` from `t0_s`; `reference(t_s)` gives the guidance; with
/// `observer` the controller is offered the plant's true equivalent disturbance (healthy).
/// `baseline` plays the helm's fallback: the plant applies it while the NMPC's own count of
/// failures says the baseline is in charge.
pub fn run(
    t0_s: f64,
    ctl: &mut NmpcController,
    plant: &mut Plant,
    reference: impl Fn(f64) -> GuidanceReference,
    seconds: f64,
    observer: bool,
    baseline: Option<ControlCommand>,
) -> Trace {
    run_feedback(
        t0_s,
        ctl,
        plant,
        |t, _| reference(t),
        seconds,
        observer,
        baseline,
    )
}

/// As [`run`], with guidance that also sees the plant's state (`reference(t_s, x)`, e.g. LOS).
pub fn run_feedback(
    t0_s: f64,
    ctl: &mut NmpcController,
    plant: &mut Plant,
    reference: impl Fn(f64, &[f64; 6]) -> GuidanceReference,
    seconds: f64,
    observer: bool,
    baseline: Option<ControlCommand>,
) -> Trace {
    let mut trace = Trace::default();
    let mut command: Option<ControlCommand> = None;
    let model = ctl.nmpc().settings().model;
    let k0 = (t0_s * 50.0).round() as u64;
    for k in k0..k0 + (seconds * 50.0).round() as u64 {
        let t_ns = k * TICK_NS;
        let guidance = reference(t_ns as f64 * 1e-9, &plant.x);
        let state = sample(&plant.x);
        let estimate = DisturbanceEstimate {
            tau_hat: BodyForce::from_array(plant.equivalent_disturbance(&model)),
            healthy: 1,
            resets: 0,
        };
        if ctl.due(t_ns) {
            let inputs = Inputs {
                state: Some(&state),
                guidance: Some(&guidance),
                disturbance: observer.then_some(&estimate),
            };
            if let Some(out) = ctl.step(t_ns, &inputs) {
                command = out.command.or(command);
                trace.outputs.push(out);
            }
        }
        if let Some(b) = baseline.filter(|_| ctl.in_charge() == ControllerKind::Pid) {
            command = Some(b);
        }
        let c = command.unwrap_or_default();
        trace.applied.push(c);
        plant.advance([c.tau_surge_n, c.tau_yaw_nm], 0.02, |_| {});
        trace.states.push(plant.x);
    }
    trace
}
