//! colav-simulator's first-order Gauss-Markov model of a wind or current (speed, direction).

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{finite, non_negative, InvalidParam};
use crate::geometry::wrap_pi;

/// Parameters of [`GaussMarkov`]. Defaults are colav-simulator's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaussMarkovParams {
    /// Mean-reversion rate of the speed `mu_V` \[1/s\] (default 1e-5).
    pub mu_speed_per_s: f64,
    /// Mean-reversion rate of the direction `mu_beta` \[1/s\] (default 1e-5).
    pub mu_dir_per_s: f64,
    /// Standard deviation of the speed noise `w_V` drawn each step \[m/s^2\] (default 0.005).
    pub sigma_speed: f64,
    /// Standard deviation of the direction noise `w_beta` drawn each step \[rad/s\] (default 0.005).
    pub sigma_dir: f64,
    /// Lower speed clamp \[m/s\] (default 0).
    pub speed_min_mps: f64,
    /// Upper speed clamp \[m/s\] (default 3).
    pub speed_max_mps: f64,
    /// Speed the process reverts to \[m/s\] (default 0, colav-simulator's `V' = -mu V + w`).
    pub speed_mean_mps: f64,
    /// Direction the process reverts to \[rad\] (default 0, colav-simulator's form).
    pub dir_mean_rad: f64,
}

impl Default for GaussMarkovParams {
    fn default() -> Self {
        Self {
            mu_speed_per_s: 1e-5,
            mu_dir_per_s: 1e-5,
            sigma_speed: 0.005,
            sigma_dir: 0.005,
            speed_min_mps: 0.0,
            speed_max_mps: 3.0,
            speed_mean_mps: 0.0,
            dir_mean_rad: 0.0,
        }
    }
}

impl GaussMarkovParams {
    /// Checks signs and the speed range.
    ///
    /// ## Errors
    /// [`InvalidParam`] for a negative rate or sigma, a non-finite value, or
    /// `speed_min_mps > speed_max_mps`.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        non_negative("GaussMarkovParams.mu_speed_per_s", self.mu_speed_per_s)?;
        non_negative("GaussMarkovParams.mu_dir_per_s", self.mu_dir_per_s)?;
        non_negative("GaussMarkovParams.sigma_speed", self.sigma_speed)?;
        non_negative("GaussMarkovParams.sigma_dir", self.sigma_dir)?;
        non_negative("GaussMarkovParams.speed_min_mps", self.speed_min_mps)?;
        finite("GaussMarkovParams.speed_max_mps", self.speed_max_mps)?;
        if self.speed_max_mps < self.speed_min_mps {
            return Err(InvalidParam::new(
                "GaussMarkovParams.speed_max_mps",
                ">= speed_min_mps",
                self.speed_max_mps,
            ));
        }
        finite("GaussMarkovParams.speed_mean_mps", self.speed_mean_mps)?;
        finite("GaussMarkovParams.dir_mean_rad", self.dir_mean_rad)
    }
}

/// Seeded Gauss-Markov process for a speed and a direction (vessel.md "Stochastic wind and
/// current"):
///
/// ```text
/// V'    = -mu_V    (V    - V_mean)           + w_V,     w_V    ~ N(0, sigma_V^2)
/// beta' = -mu_beta wrap(beta - beta_mean)    + w_beta,  w_beta ~ N(0, sigma_beta^2)
/// ```
///
/// integrated with explicit Euler and a fresh noise sample each step, exactly as colav-simulator
/// does; `V` is then clamped to its range and `beta` wrapped to `[-pi, pi)`. Because the noise is
/// drawn per step and multiplied by `dt`, the wander per unit time shrinks with the step
/// (`std ~ sigma sqrt(dt)` per second): keep the plant step fixed when comparing runs. The
/// direction is where the wind or water goes towards.
///
/// The generator is `StdRng` seeded from a `u64`: the same seed and step sequence give the same
/// values (within one `rand` 0.8 release).
#[derive(Debug, Clone)]
pub struct GaussMarkov {
    params: GaussMarkovParams,
    speed_mps: f64,
    dir_rad: f64,
    rng: StdRng,
    noise_speed: Normal<f64>,
    noise_dir: Normal<f64>,
}

impl GaussMarkov {
    /// A process starting at `initial_speed_mps` (clamped to the range) and `initial_dir_rad`.
    ///
    /// ## Errors
    /// [`InvalidParam`] when `params` fail [`GaussMarkovParams::validate`] or an initial value is
    /// not finite.
    pub fn new(
        params: GaussMarkovParams,
        initial_speed_mps: f64,
        initial_dir_rad: f64,
        seed: u64,
    ) -> Result<Self, InvalidParam> {
        params.validate()?;
        finite("GaussMarkov initial_speed_mps", initial_speed_mps)?;
        finite("GaussMarkov initial_dir_rad", initial_dir_rad)?;
        let normal = |s: f64| Normal::new(0.0, s).expect("sigma validated non-negative");
        Ok(Self {
            params,
            speed_mps: initial_speed_mps.clamp(params.speed_min_mps, params.speed_max_mps),
            dir_rad: wrap_pi(initial_dir_rad),
            rng: StdRng::seed_from_u64(seed),
            noise_speed: normal(params.sigma_speed),
            noise_dir: normal(params.sigma_dir),
        })
    }

    /// Advances the process by `dt_s` and returns the new `(speed_mps, dir_rad)`.
    pub fn step(&mut self, dt_s: f64) -> (f64, f64) {
        let p = &self.params;
        let w_v = self.noise_speed.sample(&mut self.rng);
        let w_b = self.noise_dir.sample(&mut self.rng);
        let v_dot = -p.mu_speed_per_s * (self.speed_mps - p.speed_mean_mps) + w_v;
        let b_dot = -p.mu_dir_per_s * wrap_pi(self.dir_rad - p.dir_mean_rad) + w_b;
        self.speed_mps = (self.speed_mps + v_dot * dt_s).clamp(p.speed_min_mps, p.speed_max_mps);
        self.dir_rad = wrap_pi(self.dir_rad + b_dot * dt_s);
        (self.speed_mps, self.dir_rad)
    }

    /// Present speed \[m/s\].
    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }

    /// Present direction (towards, NED) \[rad\].
    pub fn dir_rad(&self) -> f64 {
        self.dir_rad
    }

    /// The parameters.
    pub fn params(&self) -> &GaussMarkovParams {
        &self.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_sequence_other_seed_differs() {
        let p = GaussMarkovParams::default();
        let mut a = GaussMarkov::new(p, 1.0, 0.5, 42).unwrap();
        let mut b = GaussMarkov::new(p, 1.0, 0.5, 42).unwrap();
        let mut c = GaussMarkov::new(p, 1.0, 0.5, 43).unwrap();
        let mut differs = false;
        for _ in 0..10_000 {
            let (sa, da) = a.step(0.1);
            let (sb, db) = b.step(0.1);
            let (sc, dc) = c.step(0.1);
            assert_eq!(sa.to_bits(), sb.to_bits());
            assert_eq!(da.to_bits(), db.to_bits());
            differs |= sa != sc || da != dc;
        }
        assert!(differs);
    }

    #[test]
    fn speed_stays_in_range_and_direction_wrapped() {
        let p = GaussMarkovParams {
            sigma_speed: 5.0,
            sigma_dir: 5.0,
            ..Default::default()
        };
        let mut g = GaussMarkov::new(p, 2.9, 3.1, 7).unwrap();
        for _ in 0..10_000 {
            let (s, d) = g.step(0.5);
            assert!((0.0..=3.0).contains(&s));
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&d));
        }
    }

    #[test]
    fn noise_free_process_reverts_to_its_mean() {
        let p = GaussMarkovParams {
            mu_speed_per_s: 0.1,
            mu_dir_per_s: 0.1,
            sigma_speed: 0.0,
            sigma_dir: 0.0,
            speed_mean_mps: 1.0,
            dir_mean_rad: 3.0,
            ..Default::default()
        };
        // Starting just across the +-pi seam: reverts the short way.
        let mut g = GaussMarkov::new(p, 2.0, -3.0, 1).unwrap();
        for _ in 0..2000 {
            g.step(0.1);
        }
        assert!((g.speed_mps() - 1.0).abs() < 1e-6);
        assert!(wrap_pi(g.dir_rad() - 3.0).abs() < 1e-6);
    }

    #[test]
    fn default_wander_is_small() {
        // colav-simulator's defaults move a 1 m/s current by millimetres per second.
        let mut g = GaussMarkov::new(GaussMarkovParams::default(), 1.0, 0.0, 3).unwrap();
        for _ in 0..(600.0 / 0.1) as usize {
            g.step(0.1);
        }
        // Increment std 0.005 * 0.1 per step: about 0.04 m/s after 6000 steps.
        assert!((g.speed_mps() - 1.0).abs() < 0.2, "{}", g.speed_mps());
    }

    #[test]
    fn invalid_params_are_rejected() {
        let p = GaussMarkovParams {
            speed_max_mps: -1.0,
            ..Default::default()
        };
        assert!(GaussMarkov::new(p, 0.0, 0.0, 0).is_err());
        assert!(GaussMarkov::new(GaussMarkovParams::default(), f64::NAN, 0.0, 0).is_err());
    }
}
