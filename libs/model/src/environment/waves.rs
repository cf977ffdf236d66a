//! Wave loads: a JONSWAP sea as a sum of sinusoids, Froude-Krylov forces on a box-shaped hull
//! and a second-order mean drift force.
//!
//! colav-simulator has no waves; this is the Fossen (2011, ch. 10) style choice vessel.md asks
//! for, kept simple enough to reason about.
//!
//! **Sea.** JONSWAP spectrum `S(w) ~ w^-5 exp(-1.25 (w_p/w)^4) gamma^r`,
//! `r = exp(-(w - w_p)^2 / (2 s^2 w_p^2))`, `s = 0.07` below and `0.09` above the peak, scaled
//! numerically so that its zeroth moment is `m0 = Hs^2/16` (exact for any `gamma`, unlike the
//! `1 - 0.287 ln gamma` approximation). The band `[f_min w_p, f_max w_p]` is cut into `N` equal
//! bins; each bin gives one component with the bin's variance (integrated, not sampled at a
//! point), so amplitude `a_i = sqrt(2 int_bin S)`, a frequency drawn uniformly inside the bin (so
//! the sum does not repeat with the bin spacing's period), deep-water wave number `k = w^2/g`, a
//! uniform random phase, and a direction drawn from a `cos^2` spreading function of the given
//! half-width around the mean direction (0: long-crested). Directions are where the waves travel
//! TOWARDS, in NED.
//!
//! **First-order forces.** The undisturbed (Froude-Krylov) dynamic pressure
//! `p = rho g a e^(-k z) cos(theta)` integrated over a box of the hull's length `L`, beam `B` and
//! draft `T`, with `chi = beta - psi` the wave direction relative to the bow,
//! `k_x = k cos chi`, `k_y = k sin chi`, `T_k = (1 - e^(-kT))/k`, `theta` the wave phase at the CG:
//!
//! ```text
//! X = -2 c rho g a T_k B sin(k_x L/2) sinc(k_y B/2) sin(theta)
//! Y = -2 c rho g a T_k L sin(k_y B/2) sinc(k_x L/2) sin(theta)
//! N =  2 c rho g a T_k [sin(k_y B/2) J(k_x, L/2) - sin(k_x L/2) J(k_y, B/2)] cos(theta)
//! J(q, h) = int_{-h}^{h} x sin(q x) dx
//! ```
//!
//! For long waves this is `X ~ cos(chi)`, `Y ~ sin(chi)`, `N ~ sin(2 chi)` times the displaced
//! mass and the water-particle acceleration; for waves shorter than the hull the sine and `sinc`
//! factors attenuate it. `c = C_b * first_order_scale` with the block coefficient
//! `C_b = displacement / (rho L B T)` (0.34 for the Telemetron), so the long-wave limit is the
//! real displaced volume's Froude-Krylov force rather than the box's. Diffraction and radiation
//! are neglected (the Froude-Krylov hypothesis, fair while the waves are long against the beam).
//! Phases are evaluated at the vessel's actual position,
//! `theta = w t - k (x cos beta + y sin beta) + eps`, so their rate is the encounter frequency
//! `w_e = w - k (V . e_beta)` for whatever speed and heading the boat has, without phase jumps
//! when it changes speed.
//!
//! **Second-order mean drift.** Per component, a wall-sided body reflecting the part of the wave
//! energy flux that passes above its keel: `F = C_drift rho g (a^2/2) (1 - e^(-2kT)) L_p(chi)` in
//! the component's direction, with the projected length `L_p = L |sin chi| + B |cos chi|`; its sum
//! is of order `rho g Hs^2/16 L_p` times the documented coefficient. Slowly varying
//! (difference-frequency) drift and the drift moment are neglected.
//!
//! Magnitudes for the Telemetron in Hs = 0.5 m, Tp = 4 s, long-crested (measured in the tests):
//! first-order sway force 1.5 kN RMS in beam seas, surge 0.9 kN RMS in head seas, yaw 1.5 kN m RMS
//! in quartering seas, mean drift 0.4 kN abeam. That is the displaced mass times the
//! water-particle acceleration, and a drifting boat then sways with the orbital velocity
//! (0.19 m/s RMS against 0.24 m/s for the water), as a small boat should. Short-crested seas
//! (`spreading_rad = pi/2`) give about 20 % less; `first_order_scale` scales it further.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::dynamics::VesselState;
use crate::error::{finite, non_negative, positive, InvalidParam};
use crate::geometry::rotate_ned_to_body;
use crate::params::VesselParams;

/// Sea state and model options for [`WaveModel`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WaveParams {
    /// Significant wave height `Hs` \[m\] (default 0.5).
    pub hs_m: f64,
    /// Peak period `Tp` \[s\] (default 4.0, a fetch-limited sea for Hs 0.5 m).
    pub tp_s: f64,
    /// JONSWAP peak enhancement `gamma` \[-\] (default 3.3; 1 gives Pierson-Moskowitz).
    pub gamma: f64,
    /// Number of sinusoidal components `N` (default 20).
    pub n_components: usize,
    /// Mean direction the waves travel towards, NED \[rad\] (default 0: towards North).
    pub mean_dir_rad: f64,
    /// Half-width of the `cos^2` directional spreading \[rad\] (default 0: long-crested; `pi/2` is
    /// the usual short-crested `cos^2` sea).
    pub spreading_rad: f64,
    /// Lower band edge as a multiple of the peak frequency (default 0.5).
    pub omega_min_factor: f64,
    /// Upper band edge as a multiple of the peak frequency (default 3.5; the tail beyond holds
    /// about 0.5 % of `m0`).
    pub omega_max_factor: f64,
    /// Extra factor on the first-order forces (default 1).
    pub first_order_scale: f64,
    /// Drift coefficient `C_drift` (default 1: the part of the wave above the keel fully
    /// reflected, an upper bound).
    pub drift_coefficient: f64,
    /// Water density \[kg/m^3\] (default 1025).
    pub rho_water_kgpm3: f64,
    /// Gravity \[m/s^2\] (default 9.81).
    pub g_mps2: f64,
}

impl Default for WaveParams {
    fn default() -> Self {
        Self {
            hs_m: 0.5,
            tp_s: 4.0,
            gamma: 3.3,
            n_components: 20,
            mean_dir_rad: 0.0,
            spreading_rad: 0.0,
            omega_min_factor: 0.5,
            omega_max_factor: 3.5,
            first_order_scale: 1.0,
            drift_coefficient: 1.0,
            rho_water_kgpm3: 1025.0,
            g_mps2: 9.81,
        }
    }
}

impl WaveParams {
    /// Checks ranges.
    ///
    /// ## Errors
    /// [`InvalidParam`] naming the first field out of range: `hs_m >= 0`, `tp_s > 0`,
    /// `gamma >= 1`, `n_components >= 1`, `0 < omega_min_factor < omega_max_factor`,
    /// `0 <= spreading_rad <= pi`, scales `>= 0`, densities and gravity `> 0`.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        non_negative("WaveParams.hs_m", self.hs_m)?;
        positive("WaveParams.tp_s", self.tp_s)?;
        finite("WaveParams.gamma", self.gamma)?;
        if self.gamma < 1.0 {
            return Err(InvalidParam::new("WaveParams.gamma", ">= 1", self.gamma));
        }
        if self.n_components == 0 {
            return Err(InvalidParam::new("WaveParams.n_components", ">= 1", 0.0));
        }
        finite("WaveParams.mean_dir_rad", self.mean_dir_rad)?;
        non_negative("WaveParams.spreading_rad", self.spreading_rad)?;
        if self.spreading_rad > PI {
            return Err(InvalidParam::new(
                "WaveParams.spreading_rad",
                "<= pi",
                self.spreading_rad,
            ));
        }
        positive("WaveParams.omega_min_factor", self.omega_min_factor)?;
        finite("WaveParams.omega_max_factor", self.omega_max_factor)?;
        if self.omega_max_factor <= self.omega_min_factor {
            return Err(InvalidParam::new(
                "WaveParams.omega_max_factor",
                "> omega_min_factor",
                self.omega_max_factor,
            ));
        }
        non_negative("WaveParams.first_order_scale", self.first_order_scale)?;
        non_negative("WaveParams.drift_coefficient", self.drift_coefficient)?;
        positive("WaveParams.rho_water_kgpm3", self.rho_water_kgpm3)?;
        positive("WaveParams.g_mps2", self.g_mps2)
    }

    /// Peak frequency `w_p = 2 pi / Tp` \[rad/s\].
    pub fn omega_peak_radps(&self) -> f64 {
        TAU / self.tp_s
    }

    /// Zeroth spectral moment `m0 = Hs^2/16` \[m^2\].
    pub fn m0_m2(&self) -> f64 {
        self.hs_m * self.hs_m / 16.0
    }
}

/// The hull box the wave forces act on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveHull {
    /// Length \[m\].
    pub length_m: f64,
    /// Beam \[m\].
    pub beam_m: f64,
    /// Draft \[m\].
    pub draft_m: f64,
    /// Displacement \[kg\] (the mass for a floating hull).
    pub displacement_kg: f64,
}

impl WaveHull {
    /// The box of a vessel: its length, beam, draft and mass.
    pub fn from_vessel(p: &VesselParams) -> Self {
        Self {
            length_m: p.length_m,
            beam_m: p.beam_m,
            draft_m: p.draft_m,
            displacement_kg: p.mass_kg,
        }
    }
}

/// One regular wave of the sea.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveComponent {
    /// Amplitude `a` \[m\]; its variance is `a^2/2`.
    pub amplitude_m: f64,
    /// Frequency `w` in the earth frame \[rad/s\].
    pub omega_radps: f64,
    /// Deep-water wave number `k = w^2/g` \[rad/m\].
    pub wavenumber_radpm: f64,
    /// Direction of travel (towards), NED \[rad\].
    pub dir_rad: f64,
    /// Random phase `eps` \[rad\].
    pub phase_rad: f64,
}

impl WaveComponent {
    /// Encounter frequency `w_e = w - k (V . e_beta)` seen by a vessel with this state \[rad/s\].
    pub fn encounter_frequency_radps(&self, state: &VesselState) -> f64 {
        let chi = self.dir_rad - state.heading_rad;
        let along = state.surge_mps * chi.cos() + state.sway_mps * chi.sin();
        self.omega_radps - self.wavenumber_radpm * along
    }

    fn phase_at(&self, t_s: f64, north_m: f64, east_m: f64) -> f64 {
        let (s, c) = self.dir_rad.sin_cos();
        self.omega_radps * t_s - self.wavenumber_radpm * (north_m * c + east_m * s) + self.phase_rad
    }
}

/// A seeded irregular sea acting on one hull (module docs). Deterministic: the same parameters,
/// hull and seed give the same components and forces.
#[derive(Debug, Clone)]
pub struct WaveModel {
    params: WaveParams,
    hull: WaveHull,
    components: Vec<WaveComponent>,
}

/// Unnormalised JONSWAP shape (the `5/16 Hs^2 w_p^4` factor cancels in the normalisation).
fn jonswap_shape(omega: f64, omega_p: f64, gamma: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let s = if omega <= omega_p { 0.07 } else { 0.09 };
    let r = (-(omega - omega_p).powi(2) / (2.0 * s * s * omega_p * omega_p)).exp();
    let x = omega_p / omega;
    omega.powi(-5) * (-1.25 * x.powi(4)).exp() * gamma.powf(r)
}

/// Composite Simpson integral of `f` over `[a, b]` with `n` (made even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let n = n.max(2) + n % 2;
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * f(a + i as f64 * h);
    }
    s * h / 3.0
}

/// `sin(z)/z`, exact at 0.
fn sinc(z: f64) -> f64 {
    if z.abs() < 1e-4 {
        1.0 - z * z / 6.0
    } else {
        z.sin() / z
    }
}

/// `int_{-h}^{h} x sin(q x) dx = 2 (sin(qh)/q^2 - h cos(qh)/q)`, series near `q = 0`.
fn moment_integral(q: f64, h: f64) -> f64 {
    let z = q * h;
    if z.abs() < 1e-3 {
        2.0 * q * h.powi(3) / 3.0 * (1.0 - z * z / 10.0)
    } else {
        2.0 * (z.sin() / (q * q) - h * z.cos() / q)
    }
}

impl WaveModel {
    /// Draws the sea for the Telemetron hull (use [`WaveModel::with_hull`] for another).
    ///
    /// ## Errors
    /// [`InvalidParam`] when `params` fail [`WaveParams::validate`].
    pub fn new(params: WaveParams, seed: u64) -> Result<Self, InvalidParam> {
        params.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let wp = params.omega_peak_radps();
        let g = params.gamma;
        // The shape is negligible below 0.1 w_p (exp(-12500)); above 20 w_p it is w^-5 to within
        // 1e-7, so its tail integrates in closed form.
        let hi = 20.0 * wp;
        let m0_shape =
            simpson(|w| jonswap_shape(w, wp, g), 0.1 * wp, hi, 40_000) + hi.powi(-4) / 4.0;
        let scale = params.m0_m2() / m0_shape;
        let lo = params.omega_min_factor * wp;
        let width =
            (params.omega_max_factor - params.omega_min_factor) * wp / params.n_components as f64;
        let mut components = Vec::with_capacity(params.n_components);
        for i in 0..params.n_components {
            let a = lo + i as f64 * width;
            let variance = scale * simpson(|w| jonswap_shape(w, wp, g), a, a + width, 64);
            let omega = a + rng.gen::<f64>() * width;
            let phase = rng.gen::<f64>() * TAU;
            let dir = params.mean_dir_rad + Self::draw_spread(&mut rng, params.spreading_rad);
            components.push(WaveComponent {
                amplitude_m: (2.0 * variance).sqrt(),
                omega_radps: omega,
                wavenumber_radpm: omega * omega / params.g_mps2,
                dir_rad: dir,
                phase_rad: phase,
            });
        }
        Ok(Self {
            params,
            hull: WaveHull::from_vessel(&VesselParams::telemetron()),
            components,
        })
    }

    /// The same sea acting on another hull.
    pub fn with_hull(mut self, hull: WaveHull) -> Self {
        self.hull = hull;
        self
    }

    /// Offset from the mean direction with density `~ cos^2(pi d / (2 w))` on `|d| <= w`
    /// (rejection sampling; always draws so the sequence does not depend on `w`).
    fn draw_spread(rng: &mut StdRng, half_width: f64) -> f64 {
        loop {
            let x: f64 = rng.gen::<f64>() * 2.0 - 1.0;
            let y: f64 = rng.gen();
            if y <= (FRAC_PI_2 * x).cos().powi(2) {
                return x * half_width;
            }
        }
    }

    /// The parameters.
    pub fn params(&self) -> &WaveParams {
        &self.params
    }

    /// The hull box.
    pub fn hull(&self) -> &WaveHull {
        &self.hull
    }

    /// The components of the sea.
    pub fn components(&self) -> &[WaveComponent] {
        &self.components
    }

    /// Sum of the component variances `sum a_i^2 / 2` \[m^2\] (close to `Hs^2/16`).
    pub fn variance_m2(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude_m * c.amplitude_m)
            .sum()
    }

    /// Wave elevation at an NED point and time \[m\].
    pub fn elevation_m(&self, t_s: f64, north_m: f64, east_m: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude_m * c.phase_at(t_s, north_m, east_m).cos())
            .sum()
    }

    fn coefficient(&self) -> f64 {
        let h = &self.hull;
        let box_mass = self.params.rho_water_kgpm3 * h.length_m * h.beam_m * h.draft_m;
        (h.displacement_kg / box_mass).min(1.0) * self.params.first_order_scale
    }

    /// First-order (wave-frequency) force in body axes `[X_n, Y_n, N_nm]`; zero mean.
    pub fn first_order_force_body(&self, t_s: f64, state: &VesselState) -> [f64; 3] {
        let h = &self.hull;
        let (half_l, half_b) = (0.5 * h.length_m, 0.5 * h.beam_m);
        let rg = self.params.rho_water_kgpm3 * self.params.g_mps2 * self.coefficient();
        let mut f = [0.0; 3];
        for c in &self.components {
            if c.amplitude_m == 0.0 {
                continue;
            }
            let k = c.wavenumber_radpm;
            let chi = c.dir_rad - state.heading_rad;
            let (kx, ky) = (k * chi.cos(), k * chi.sin());
            let t_k = -(-k * h.draft_m).exp_m1() / k;
            let amp = 2.0 * rg * c.amplitude_m * t_k;
            let (s_th, c_th) = c.phase_at(t_s, state.north_m, state.east_m).sin_cos();
            let (sx, sy) = ((kx * half_l).sin(), (ky * half_b).sin());
            f[0] -= amp * h.beam_m * sx * sinc(ky * half_b) * s_th;
            f[1] -= amp * h.length_m * sy * sinc(kx * half_l) * s_th;
            f[2] +=
                amp * (sy * moment_integral(kx, half_l) - sx * moment_integral(ky, half_b)) * c_th;
        }
        f
    }

    /// Second-order mean drift force in body axes `[X_n, Y_n, 0]`; it pushes along the waves.
    pub fn drift_force_body(&self, state: &VesselState) -> [f64; 3] {
        let h = &self.hull;
        let rg = self.params.rho_water_kgpm3 * self.params.g_mps2 * self.params.drift_coefficient;
        let mut ned = [0.0; 2];
        for c in &self.components {
            let chi = c.dir_rad - state.heading_rad;
            let reflected = -(-2.0 * c.wavenumber_radpm * h.draft_m).exp_m1();
            let l_p = h.length_m * chi.sin().abs() + h.beam_m * chi.cos().abs();
            let f = rg * 0.5 * c.amplitude_m * c.amplitude_m * reflected * l_p;
            let (s, co) = c.dir_rad.sin_cos();
            ned[0] += f * co;
            ned[1] += f * s;
        }
        let b = rotate_ned_to_body(state.heading_rad, ned);
        [b[0], b[1], 0.0]
    }

    /// Total wave force in body axes: first order plus mean drift.
    pub fn force_body(&self, t_s: f64, state: &VesselState) -> [f64; 3] {
        let a = self.first_order_force_body(t_s, state);
        let b = self.drift_force_body(state);
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn heading(psi: f64) -> VesselState {
        VesselState {
            heading_rad: psi,
            ..Default::default()
        }
    }

    /// Mean and RMS of the first-order force over `t_end` at 0.1 s.
    fn stats(m: &WaveModel, s: &VesselState, t_end: f64) -> ([f64; 3], [f64; 3]) {
        let n = (t_end / 0.1) as usize;
        let (mut mean, mut sq) = ([0.0; 3], [0.0; 3]);
        for i in 0..n {
            let f = m.first_order_force_body(i as f64 * 0.1, s);
            for j in 0..3 {
                mean[j] += f[j] / n as f64;
                sq[j] += f[j] * f[j] / n as f64;
            }
        }
        (mean, sq.map(f64::sqrt))
    }

    #[test]
    fn calm_sea_gives_no_force() {
        let m = WaveModel::new(
            WaveParams {
                hs_m: 0.0,
                ..Default::default()
            },
            1,
        )
        .unwrap();
        for t in [0.0, 1.3, 100.0] {
            assert_eq!(m.force_body(t, &heading(0.4)), [0.0; 3]);
        }
        assert_eq!(m.variance_m2(), 0.0);
    }

    #[test]
    fn component_variances_sum_to_m0() {
        for (gamma, n, tp) in [
            (3.3, 20, 4.0),
            (1.0, 20, 6.0),
            (3.3, 50, 3.0),
            (5.0, 10, 8.0),
        ] {
            let p = WaveParams {
                gamma,
                n_components: n,
                tp_s: tp,
                ..Default::default()
            };
            let m = WaveModel::new(p, 9).unwrap();
            let rel = m.variance_m2() / p.m0_m2();
            println!("waves gamma {gamma} N {n} Tp {tp}: sum a^2/2 / m0 = {rel:.4}");
            assert!((rel - 1.0).abs() < 0.02, "gamma {gamma} n {n}: {rel}");
            // The elevation's sample variance agrees too (long record, fixed point).
            let mut v = 0.0;
            let k = 40_000;
            for i in 0..k {
                v += m.elevation_m(i as f64 * 0.25, 0.0, 0.0).powi(2) / k as f64;
            }
            assert!((v / p.m0_m2() - 1.0).abs() < 0.1, "{}", v / p.m0_m2());
        }
    }

    #[test]
    fn first_order_mean_is_zero_and_drift_follows_the_waves() {
        // Waves travelling East hit a boat heading North on its port side.
        let p = WaveParams {
            mean_dir_rad: FRAC_PI_2,
            ..Default::default()
        };
        let m = WaveModel::new(p, 5).unwrap();
        let s = heading(0.0);
        let (mean, rms) = stats(&m, &s, 3600.0);
        assert!(rms[1] > 0.0);
        for j in 0..3 {
            assert!(
                mean[j].abs() < 0.03 * rms[j].max(1.0),
                "{j}: mean {mean:?} rms {rms:?}"
            );
        }
        let drift = m.drift_force_body(&s);
        assert!(drift[1] > 0.0 && drift[0].abs() < 1e-9, "{drift:?}");
        // Head seas push astern.
        let head = m.drift_force_body(&heading(-FRAC_PI_2));
        assert!(head[0] < 0.0 && head[1].abs() < 1e-9, "{head:?}");
        // Beam seas present the long side: more drift than head seas.
        assert!(drift[1] > 2.0 * head[0].abs());
    }

    #[test]
    fn magnitudes_are_plausible_for_an_8_m_boat() {
        let p = WaveParams {
            mean_dir_rad: FRAC_PI_2,
            ..Default::default()
        };
        let m = WaveModel::new(p, 11).unwrap();
        let (_, beam) = stats(&m, &heading(0.0), 1200.0);
        let (_, quarter) = stats(&m, &heading(FRAC_PI_2 - PI / 4.0), 1200.0);
        let (_, head) = stats(&m, &heading(-FRAC_PI_2), 1200.0);
        let drift = m.drift_force_body(&heading(0.0))[1];
        println!(
            "waves Hs 0.5 Tp 4: beam sway rms {:.0} N, head surge rms {:.0} N, quartering yaw \
             rms {:.0} N m, beam drift {drift:.0} N",
            beam[1], head[0], quarter[2]
        );
        // Hundreds of newtons to about a kilonewton, never tens of kilonewtons.
        assert!(
            (300.0..2000.0).contains(&beam[1]),
            "beam sway rms {}",
            beam[1]
        );
        assert!(beam[0] < 0.05 * beam[1], "beam surge rms {}", beam[0]);
        assert!(
            (100.0..2000.0).contains(&head[0]),
            "head surge rms {}",
            head[0]
        );
        assert!(head[1] < 0.05 * head[0]);
        assert!(
            (100.0..3000.0).contains(&quarter[2]),
            "quarter yaw rms {}",
            quarter[2]
        );
        assert!(beam[2] < 0.05 * quarter[2] && head[2] < 0.05 * quarter[2]);
        assert!((100.0..1000.0).contains(&drift), "drift {drift}");
        // Long-wave check of the Froude-Krylov sway force: displaced mass times particle
        // acceleration, within the short-wave attenuation.
        let acc_rms: f64 = m
            .components()
            .iter()
            .map(|c| 0.5 * (p.g_mps2 * c.wavenumber_radpm * c.amplitude_m).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            beam[1] < 3980.0 * acc_rms,
            "{} vs {}",
            beam[1],
            3980.0 * acc_rms
        );
    }

    #[test]
    fn same_seed_same_forces() {
        let p = WaveParams {
            spreading_rad: FRAC_PI_2,
            mean_dir_rad: 1.0,
            ..Default::default()
        };
        let a = WaveModel::new(p, 77).unwrap();
        let b = WaveModel::new(p, 77).unwrap();
        let c = WaveModel::new(p, 78).unwrap();
        let s = VesselState {
            north_m: 10.0,
            east_m: -3.0,
            heading_rad: 0.3,
            surge_mps: 5.0,
            ..Default::default()
        };
        for i in 0..100 {
            let t = i as f64 * 0.37;
            let fa = a.force_body(t, &s);
            assert_eq!(fa.map(f64::to_bits), b.force_body(t, &s).map(f64::to_bits));
            assert_ne!(fa, c.force_body(t, &s));
        }
        // Spreading stays within its half-width.
        assert!(a
            .components()
            .iter()
            .all(|c| (c.dir_rad - 1.0).abs() <= FRAC_PI_2));
    }

    #[test]
    fn phase_rate_is_the_encounter_frequency() {
        let m = WaveModel::new(WaveParams::default(), 3).unwrap();
        // Heading into the waves (they travel North, the boat goes South) at 5 m/s.
        let s0 = VesselState {
            heading_rad: PI,
            surge_mps: 5.0,
            ..Default::default()
        };
        let dt = 1e-4;
        let s1 = VesselState {
            north_m: -5.0 * dt,
            ..s0
        };
        for c in m.components() {
            let rate = (c.phase_at(dt, s1.north_m, s1.east_m) - c.phase_at(0.0, 0.0, 0.0)) / dt;
            assert!((rate - c.encounter_frequency_radps(&s0)).abs() < 1e-6);
            assert!(c.encounter_frequency_radps(&s0) > c.omega_radps);
        }
    }

    #[test]
    fn a_drifting_boat_rides_the_orbital_motion() {
        // The calibration check of the first-order forces: a small boat in long waves should
        // sway with the water particles, neither much more nor much less.
        let vp = VesselParams::telemetron();
        let p = WaveParams {
            mean_dir_rad: FRAC_PI_2,
            ..Default::default()
        };
        let m = WaveModel::new(p, 4).unwrap();
        let orbital: f64 = m
            .components()
            .iter()
            .map(|c| 0.5 * (c.omega_radps * c.amplitude_m).powi(2))
            .sum::<f64>()
            .sqrt();
        let mut x = [0.0; 6];
        let dt = 0.02;
        let n = (600.0 / dt) as usize;
        let (mut s1, mut s2, mut cnt) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let f = m.first_order_force_body(k as f64 * dt, &VesselState::from_array(x));
            x = crate::dynamics::rk4_step(&vp, &x, [0.0; 3], f, [0.0; 2], dt);
            if k > n / 5 {
                s1 += x[4];
                s2 += x[4] * x[4];
                cnt += 1.0;
            }
        }
        let v_rms = (s2 / cnt - (s1 / cnt).powi(2)).sqrt();
        println!("waves: wave-frequency sway {v_rms:.3} m/s rms, orbital velocity {orbital:.3}");
        assert!(v_rms > 0.5 * orbital && v_rms < 1.2 * orbital);
    }

    #[test]
    fn box_integrals() {
        // J against a numerical integral, both branches.
        for (q, h) in [(1e-5, 4.0), (0.3, 4.225), (2.0, 1.355), (-0.7, 4.0)] {
            let num = simpson(|x| x * (q * x).sin(), -h, h, 2000);
            assert!((moment_integral(q, h) - num).abs() < 1e-9, "{q} {h}");
        }
        assert!((sinc(1e-6) - 1.0).abs() < 1e-12 && (sinc(1.0) - 1f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn invalid_params_are_rejected() {
        let bad = [
            WaveParams {
                tp_s: 0.0,
                ..Default::default()
            },
            WaveParams {
                gamma: 0.5,
                ..Default::default()
            },
            WaveParams {
                n_components: 0,
                ..Default::default()
            },
            WaveParams {
                omega_max_factor: 0.4,
                ..Default::default()
            },
            WaveParams {
                hs_m: f64::NAN,
                ..Default::default()
            },
        ];
        for p in bad {
            assert!(WaveModel::new(p, 0).is_err(), "{p:?}");
        }
    }
}
