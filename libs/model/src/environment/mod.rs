//! Environmental loads: wind, current, waves, and their stochastic variation.
//!
//! All directions are where the wind, water or waves go TOWARDS, in NED, clockwise from North
//! (`pi/2`: towards East). Forces are in body axes. Nothing here reads a clock or a global
//! generator: time and step are passed in and every random process is seeded, so a run repeats
//! bit for bit.
//!
//! ```
//! use fairway_model::dynamics::VesselState;
//! use fairway_model::environment::{Environment, EnvironmentParams};
//! use fairway_model::params::VesselParams;
//! let params = EnvironmentParams {
//!     wind_speed_mps: 10.0,
//!     wind_dir_rad: std::f64::consts::FRAC_PI_2,
//!     current_speed_mps: 0.5,
//!     current_dir_rad: std::f64::consts::FRAC_PI_2,
//!     ..Default::default()
//! };
//! let mut env = Environment::new(params, VesselParams::telemetron(), 1).unwrap();
//! let s = env.step(0.0, 0.05, &VesselState::default());
//! assert!(s.wind_body[1] > 600.0 && s.wind_body[1] < 800.0);
//! assert!((s.current_ned_mps[1] - 0.5).abs() < 1e-12);
//! ```

mod gauss_markov;
mod waves;
mod wind;

pub use gauss_markov::{GaussMarkov, GaussMarkovParams};
pub use waves::{WaveComponent, WaveHull, WaveModel, WaveParams};
pub use wind::wind_force_body;

use serde::{Deserialize, Serialize};

use crate::dynamics::VesselState;
use crate::error::{finite, non_negative, InvalidParam};
use crate::geometry::rotate_ned_to_body;
use crate::params::VesselParams;

/// Current velocity in NED `[north, east]` \[m/s\] for a current flowing towards `dir_rad`.
pub fn current_ned(speed_mps: f64, dir_rad: f64) -> [f64; 2] {
    let (s, c) = dir_rad.sin_cos();
    [speed_mps * c, speed_mps * s]
}

/// Current velocity in body axes `nu_c = R(psi)^T \[V cos b, V sin b, 0\]` \[m/s\] (irrotational, so
/// the third entry is 0).
pub fn current_body(psi_rad: f64, speed_mps: f64, dir_rad: f64) -> [f64; 3] {
    let b = rotate_ned_to_body(psi_rad, current_ned(speed_mps, dir_rad));
    [b[0], b[1], 0.0]
}

/// What an [`Environment`] contains: constant wind and current, each optionally varied by a
/// Gauss-Markov process that starts from the constant value, and optional waves. The default is
/// calm water.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentParams {
    /// Wind speed (the Gauss-Markov start value if `wind_gm` is set) \[m/s\].
    pub wind_speed_mps: f64,
    /// Direction the wind blows towards, NED \[rad\].
    pub wind_dir_rad: f64,
    /// Stochastic variation of the wind, if any.
    pub wind_gm: Option<GaussMarkovParams>,
    /// Current speed (the Gauss-Markov start value if `current_gm` is set) \[m/s\].
    pub current_speed_mps: f64,
    /// Direction the water flows towards, NED \[rad\].
    pub current_dir_rad: f64,
    /// Stochastic variation of the current, if any.
    pub current_gm: Option<GaussMarkovParams>,
    /// Waves, if any.
    pub waves: Option<WaveParams>,
}

impl EnvironmentParams {
    /// Checks every part.
    ///
    /// ## Errors
    /// [`InvalidParam`] for a negative or non-finite speed, a non-finite direction, or invalid
    /// Gauss-Markov or wave parameters.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        non_negative("EnvironmentParams.wind_speed_mps", self.wind_speed_mps)?;
        finite("EnvironmentParams.wind_dir_rad", self.wind_dir_rad)?;
        non_negative(
            "EnvironmentParams.current_speed_mps",
            self.current_speed_mps,
        )?;
        finite("EnvironmentParams.current_dir_rad", self.current_dir_rad)?;
        if let Some(g) = &self.wind_gm {
            g.validate()?;
        }
        if let Some(g) = &self.current_gm {
            g.validate()?;
        }
        if let Some(w) = &self.waves {
            w.validate()?;
        }
        Ok(())
    }
}

/// The environment at one step, in the frames the plant needs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnvSample {
    /// Wind force and moment, body axes \[N, N, N m\].
    pub wind_body: [f64; 3],
    /// Wave force and moment (first order plus drift), body axes \[N, N, N m\].
    pub wave_body: [f64; 3],
    /// Current velocity `[north, east]` \[m/s\], for [`crate::dynamics::state_derivative`].
    pub current_ned_mps: [f64; 2],
    /// Wind speed \[m/s\].
    pub wind_speed_mps: f64,
    /// Direction the wind blows towards, NED \[rad\].
    pub wind_dir_rad: f64,
    /// Current speed \[m/s\].
    pub current_speed_mps: f64,
    /// Direction the water flows towards, NED \[rad\].
    pub current_dir_rad: f64,
}

impl EnvSample {
    /// Wind plus waves: the `d` to pass to the dynamics (the current goes in separately).
    pub fn tau_env_body(&self) -> [f64; 3] {
        [
            self.wind_body[0] + self.wave_body[0],
            self.wind_body[1] + self.wave_body[1],
            self.wind_body[2] + self.wave_body[2],
        ]
    }
}

/// Wind, current and waves for one vessel, seeded.
#[derive(Debug, Clone)]
pub struct Environment {
    params: EnvironmentParams,
    vessel: VesselParams,
    wind_gm: Option<GaussMarkov>,
    current_gm: Option<GaussMarkov>,
    waves: Option<WaveModel>,
}

/// Independent stream seeds from one run seed (SplitMix64 finaliser).
fn sub_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Environment {
    /// Builds the processes; wind, current and waves draw from independent streams of `seed`.
    /// Waves act on the box of `vessel` (its length, beam, draft and mass).
    ///
    /// ## Errors
    /// [`InvalidParam`] when [`EnvironmentParams::validate`] or [`VesselParams::validate`] fails.
    pub fn new(
        params: EnvironmentParams,
        vessel: VesselParams,
        seed: u64,
    ) -> Result<Self, InvalidParam> {
        params.validate()?;
        vessel.validate()?;
        let wind_gm = params
            .wind_gm
            .map(|g| {
                GaussMarkov::new(
                    g,
                    params.wind_speed_mps,
                    params.wind_dir_rad,
                    sub_seed(seed, 1),
                )
            })
            .transpose()?;
        let current_gm = params
            .current_gm
            .map(|g| {
                GaussMarkov::new(
                    g,
                    params.current_speed_mps,
                    params.current_dir_rad,
                    sub_seed(seed, 2),
                )
            })
            .transpose()?;
        let waves = params
            .waves
            .map(|w| {
                WaveModel::new(w, sub_seed(seed, 3))
                    .map(|m| m.with_hull(WaveHull::from_vessel(&vessel)))
            })
            .transpose()?;
        Ok(Self {
            params,
            vessel,
            wind_gm,
            current_gm,
            waves,
        })
    }

    /// The environment acting on `state` over `[t_s, t_s + dt_s)`, then advances the stochastic
    /// processes by `dt_s`. The first call returns the configured start values exactly.
    pub fn step(&mut self, t_s: f64, dt_s: f64, state: &VesselState) -> EnvSample {
        let (ws, wd) = match &self.wind_gm {
            Some(g) => (g.speed_mps(), g.dir_rad()),
            None => (self.params.wind_speed_mps, self.params.wind_dir_rad),
        };
        let (cs, cd) = match &self.current_gm {
            Some(g) => (g.speed_mps(), g.dir_rad()),
            None => (self.params.current_speed_mps, self.params.current_dir_rad),
        };
        let sample = EnvSample {
            wind_body: wind_force_body(&self.vessel, state, ws, wd),
            wave_body: self
                .waves
                .as_ref()
                .map_or([0.0; 3], |w| w.force_body(t_s, state)),
            current_ned_mps: current_ned(cs, cd),
            wind_speed_mps: ws,
            wind_dir_rad: wd,
            current_speed_mps: cs,
            current_dir_rad: cd,
        };
        if let Some(g) = &mut self.wind_gm {
            g.step(dt_s);
        }
        if let Some(g) = &mut self.current_gm {
            g.step(dt_s);
        }
        sample
    }

    /// The wave model, if waves are on.
    pub fn waves(&self) -> Option<&WaveModel> {
        self.waves.as_ref()
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &EnvironmentParams {
        &self.params
    }

    /// The vessel the loads are computed for.
    pub fn vessel(&self) -> &VesselParams {
        &self.vessel
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{equivalent_disturbance, rk4_step};
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn current_frames() {
        let n = current_ned(0.5, FRAC_PI_2);
        assert!(n[0].abs() < 1e-15 && (n[1] - 0.5).abs() < 1e-15);
        // Heading East, current towards East: straight from astern.
        let b = current_body(FRAC_PI_2, 0.5, FRAC_PI_2);
        assert!((b[0] - 0.5).abs() < 1e-12 && b[1].abs() < 1e-12 && b[2] == 0.0);
    }

    fn stormy() -> EnvironmentParams {
        EnvironmentParams {
            wind_speed_mps: 8.0,
            wind_dir_rad: 1.0,
            wind_gm: Some(GaussMarkovParams {
                speed_max_mps: 20.0,
                sigma_speed: 0.5,
                sigma_dir: 0.2,
                ..Default::default()
            }),
            current_speed_mps: 0.5,
            current_dir_rad: -2.0,
            current_gm: Some(GaussMarkovParams {
                sigma_speed: 0.2,
                ..Default::default()
            }),
            waves: Some(WaveParams {
                spreading_rad: 0.5,
                ..Default::default()
            }),
        }
    }

    fn run(seed: u64) -> Vec<([f64; 6], EnvSample)> {
        let p = VesselParams::telemetron();
        let mut env = Environment::new(stormy(), p, seed).unwrap();
        let mut x = [0.0, 0.0, 0.0, 5.0, 0.0, 0.0];
        let dt = 0.05;
        let mut out = Vec::new();
        for k in 0..2000 {
            let s = env.step(k as f64 * dt, dt, &VesselState::from_array(x));
            x = rk4_step(
                &p,
                &x,
                [8000.0, 0.0, 300.0],
                s.tau_env_body(),
                s.current_ned_mps,
                dt,
            );
            out.push((x, s));
        }
        out
    }

    #[test]
    fn deterministic_for_a_seed() {
        let a = run(2024);
        let b = run(2024);
        let c = run(2025);
        for ((xa, sa), (xb, sb)) in a.iter().zip(&b) {
            assert_eq!(xa.map(f64::to_bits), xb.map(f64::to_bits));
            assert_eq!(sa, sb);
        }
        assert_ne!(a.last().unwrap().1, c.last().unwrap().1);
        // The processes did move.
        let first = a[0].1;
        let last = a.last().unwrap().1;
        assert_eq!(first.wind_speed_mps, 8.0);
        assert!(last.wind_speed_mps != 8.0 && last.current_speed_mps != 0.5);
    }

    #[test]
    fn constant_environment_matches_the_plain_functions() {
        let p = VesselParams::telemetron();
        let params = EnvironmentParams {
            wind_speed_mps: 10.0,
            wind_dir_rad: FRAC_PI_2,
            current_speed_mps: 0.5,
            current_dir_rad: FRAC_PI_2,
            ..Default::default()
        };
        let mut env = Environment::new(params, p, 0).unwrap();
        let st = VesselState {
            surge_mps: 3.0,
            ..Default::default()
        };
        for k in 0..10 {
            let s = env.step(k as f64, 1.0, &st);
            assert_eq!(s.wind_body, wind_force_body(&p, &st, 10.0, FRAC_PI_2));
            assert_eq!(s.wave_body, [0.0; 3]);
            assert_eq!(s.current_ned_mps, current_ned(0.5, FRAC_PI_2));
        }
        // The combined disturbance abeam: wind ~0.7 kN plus current ~0.6 kN at rest.
        let s = env.step(10.0, 1.0, &VesselState::default());
        let d = equivalent_disturbance(
            &p,
            [0.0; 3],
            current_body(0.0, s.current_speed_mps, s.current_dir_rad),
            s.tau_env_body(),
        );
        assert!((d[1] - 1300.0).abs() < 200.0, "{d:?}");
    }

    #[test]
    fn invalid_environment_is_rejected() {
        let mut p = stormy();
        p.current_speed_mps = -1.0;
        let e = Environment::new(p, VesselParams::telemetron(), 0).unwrap_err();
        assert_eq!(e.field, "EnvironmentParams.current_speed_mps");
        let mut p = stormy();
        p.waves = Some(WaveParams {
            tp_s: -1.0,
            ..Default::default()
        });
        assert!(Environment::new(p, VesselParams::telemetron(), 0).is_err());
    }
}
