//! `fairway-observer`: the nonlinear disturbance observer of Menges & Rasheed (2023), as the
//! paper (Menges, Tengesdal, Rasheed, IFAC 2024) couples it to the NMPC.
//!
//! It estimates the generalised disturbance `tau_d` in `M nu' + C(nu) nu + D(nu) nu = tau + tau_d`
//! from the measured body velocity and the force the plant applied, at the plant's rate, and
//! publishes `tau_hat` with a health flag on `fairway/disturbance`. It is its own process so a
//! slow or stalled NMPC never delays it.
//!
//! - [`gain`]: `T` and `sigma` of the paper for a general mass matrix.
//! - [`observer`]: [`DisturbanceObserver`], the discrete observer with its health rules; plain
//!   data in and out, no IPC, no clock (time is passed in).
//! - [`ports`]: the adapter to the bus (lockstep and realtime).
//!
//! The observer's model is the controllers' model,
//! `VesselParams::telemetron().with_model_error(controller.model_scale)`: that is how the
//! paper's 5 % model error reaches it ([`from_scenario`]). With a model scaled by `s` the
//! converged estimate is `s tau_d + (s - 1) tau` (mass, Coriolis and damping all scale by `s`),
//! which is exactly the disturbance that makes the NMPC's equally wrong model reproduce the
//! measured motion; against the true `tau_d` its error is `(s - 1)(tau + tau_d)` per axis.
//!
//! ```
//! use fairway_observer::DisturbanceObserverBuilder;
//! use fairway_model::params::VesselParams;
//! let mut obs = DisturbanceObserverBuilder::new(VesselParams::telemetron()).create().unwrap();
//! let out = obs.update(0, [7.0, 0.0, 0.0], [0.0; 3]);
//! assert_eq!(out.estimate.tau_hat, [0.0; 3]);
//! ```

pub mod gain;
pub mod observer;
pub mod ports;

pub use observer::{
    Discretisation, DisturbanceObserver, DisturbanceObserverBuilder, Estimate, ObserverBuildError,
    ObserverStats, ResetCause, StepKind, StepOutcome,
};

use fairway_model::params::VesselParams;
use fairway_scenario::Scenario;

/// The observer a scenario asks for: `[observer]` at the plant's rate, with the controllers'
/// model of the boat (`controller.model_scale`).
///
/// # Errors
/// [`ObserverBuildError`], e.g. [`ObserverBuildError::Unstable`] for gains too large for the
/// update interval.
pub fn from_scenario(scenario: &Scenario) -> Result<DisturbanceObserver, ObserverBuildError> {
    let model = VesselParams::telemetron().with_model_error(scenario.controller.model_scale);
    DisturbanceObserverBuilder::from_config(&scenario.observer, model, scenario.clock.plant_rate_hz)
        .create()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const BASE: &str = "name = 't'\nduration_s = 10.0\n[own_ship]\nstart = { north_m = 0.0, east_m = 0.0 }\nwaypoints = [{ north_m = 1000.0, east_m = 0.0 }]\nspeed_mps = 7.0\n";

    fn load(extra: &str) -> Result<Scenario, fairway_scenario::ScenarioError> {
        let s = Scenario::parse(&format!("{BASE}{extra}"), Path::new("x.toml"))?;
        s.validate(Path::new("x.toml"))?;
        Ok(s)
    }

    #[test]
    fn scenario_sets_gains_rate_and_model_error() {
        let s = load("[controller]\nmodel_scale = 1.05\n[observer]\ngamma_surge_per_s = 0.2\ngamma_sway_per_s = 0.2\ngamma_yaw_per_s = 0.2\nrate_hz = 2.0\n").unwrap();
        let o = from_scenario(&s).unwrap();
        assert_eq!(o.period_ns(), 500_000_000);
        assert!((o.model().mass_kg - 3980.0 * 1.05).abs() < 1e-9);
        // T = Gamma m of the observer's (wrong) model.
        assert!((o.gain().t[(0, 0)] - 0.2 * 4179.0).abs() < 1e-9);
    }

    #[test]
    fn bad_values_name_the_key_and_unstable_gains_are_refused() {
        let e = load("[observer]\ngamma_sway_per_s = -1.0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("observer.gamma_sway_per_s"), "{e}");
        // Unstable at 2 Hz: the scenario refuses it, and so does the observer on its own.
        let text = format!("{BASE}[observer]\ngamma_yaw_per_s = 5.0\nrate_hz = 2.0\n");
        let s = Scenario::parse(&text, Path::new("x.toml")).unwrap();
        let e = s.validate(Path::new("x.toml")).unwrap_err().to_string();
        assert!(e.contains("observer.gamma_yaw_per_s"), "{e}");
        assert!(matches!(
            from_scenario(&s),
            Err(ObserverBuildError::Unstable { axis: 2, .. })
        ));
    }
}
