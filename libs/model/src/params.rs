//! Vessel parameters: the Telemetron (Viknes 830) set the paper ran with.
//!
//! Source: `shared/reference/vessel.md` (colav-simulator `ViknesParams`, Loe 2008). Mass matrix
//! `M = diag(m, m, I_z)` (no added mass, `x_g = 0`); damping acts as `D(nu) nu` on the left-hand
//! side with all coefficients positive.
//!
//! ```
//! use fairway_model::params::VesselParams;
//! let p = VesselParams::telemetron();
//! assert_eq!(p.tau_surge_max_n, 13_100.0);
//! // The 5 % model-error experiment: the controller's model is 5 % heavier and draggier.
//! let wrong = p.with_model_error(1.05);
//! assert!((wrong.mass_kg - 4179.0).abs() < 1e-9);
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{finite, non_negative, positive, InvalidParam};

/// Hull outline in the body frame (x forward, y starboard) \[m\], bow at index 1.
///
/// Order: starboard shoulder, bow, port shoulder, port stern, starboard stern; that is
/// counter-clockwise seen from above (bow up, starboard right), so the shoelace sum in (x, y)
/// order is negative. The polygon is 3.0 m wide, a little more than the 2.71 m beam.
pub const HULL_POLYGON_BODY_M: [[f64; 2]; 5] = [
    [3.75, 1.5],
    [4.25, 0.0],
    [3.75, -1.5],
    [-3.75, -1.5],
    [-3.75, 1.5],
];

/// Coefficients of the wind model (Fossen 2011 eqs. 8.23, 8.32-8.35, colav-simulator's guesses).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindParams {
    /// Air density \[kg/m^3\].
    pub rho_air_kgpm3: f64,
    /// Frontal projected area `A_F = 3.5 B` \[m^2\] (3.5 m assumed height).
    pub area_frontal_m2: f64,
    /// Lateral projected area `A_L = 0.45 * 3.5 L` \[m^2\] (the cabin covers about half the length).
    pub area_lateral_m2: f64,
    /// Longitudinal drag coefficient `CD_l_AF` for head-on relative wind (`gamma = 0`) \[-\].
    pub cd_l_af_0: f64,
    /// Longitudinal drag coefficient `CD_l_AF` for wind from astern (`gamma = pi`) \[-\].
    pub cd_l_af_pi: f64,
    /// Transverse drag coefficient `CD_t` \[-\].
    pub cd_t: f64,
    /// Cross-force parameter `delta` \[-\].
    pub delta_cross: f64,
    /// Longitudinal position `s_L` of the lateral area's centroid \[m\] (negative: aft of midship).
    pub s_l_m: f64,
}

impl WindParams {
    /// Telemetron wind coefficients for a hull of length `length_m` and beam `beam_m`.
    pub fn telemetron(length_m: f64, beam_m: f64) -> Self {
        Self {
            rho_air_kgpm3: 1.225,
            area_frontal_m2: 3.5 * beam_m,
            area_lateral_m2: 0.45 * 3.5 * length_m,
            cd_l_af_0: 0.55,
            cd_l_af_pi: 0.60,
            cd_t: 0.85,
            delta_cross: 0.60,
            s_l_m: -1.0,
        }
    }
}

impl Default for WindParams {
    fn default() -> Self {
        Self::telemetron(8.45, 2.71)
    }
}

/// Parameters of the 3-DOF manoeuvring model. Units in the field docs; frames: body (x fwd,
/// y starboard, z down), forces in N, moments in N m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VesselParams {
    /// Rigid-body mass `m` \[kg\] (also `M[0][0]` and `M[1][1]`: no added mass).
    pub mass_kg: f64,
    /// Yaw moment of inertia `I_z` \[kg m^2\].
    pub inertia_z_kgm2: f64,
    /// Linear surge damping `X_u` \[N s/m\].
    pub surge_damping_linear: f64,
    /// Quadratic surge damping `X_|u|u` \[N s^2/m^2\].
    pub surge_damping_quadratic: f64,
    /// Linear sway damping `Y_v` \[N s/m\].
    pub sway_damping_linear: f64,
    /// Quadratic sway damping `Y_|v|v` \[N s^2/m^2\].
    pub sway_damping_quadratic: f64,
    /// Linear yaw damping `N_r` \[N m s/rad\].
    pub yaw_damping_linear: f64,
    /// Cubic yaw damping `N_rrr` \[N m s^3/rad^3\].
    pub yaw_damping_cubic: f64,
    /// Most negative (astern) surge force \[N\].
    pub tau_surge_min_n: f64,
    /// Largest surge force \[N\].
    pub tau_surge_max_n: f64,
    /// Largest yaw moment magnitude, symmetric (645 N rudder force at 4 m) \[N m\].
    pub tau_yaw_max_nm: f64,
    /// Yaw-rate bound used by guidance and the NMPC; the dynamics do not enforce it \[rad/s\].
    pub yaw_rate_max_radps: f64,
    /// Speed bound used by guidance and the NMPC; the dynamics do not enforce it \[m/s\].
    pub speed_max_mps: f64,
    /// Length overall \[m\].
    pub length_m: f64,
    /// Beam \[m\].
    pub beam_m: f64,
    /// Draft \[m\].
    pub draft_m: f64,
    /// Rudder lever arm from the CG \[m\]; `tau_yaw_max_nm` = rudder force limit * this.
    pub rudder_lever_m: f64,
    /// Wind-load coefficients.
    pub wind: WindParams,
}

impl VesselParams {
    /// The parameter set of `shared/reference/vessel.md`.
    pub fn telemetron() -> Self {
        let length_m = 8.45;
        let beam_m = 2.71;
        Self {
            mass_kg: 3980.0,
            inertia_z_kgm2: 19703.0,
            surge_damping_linear: 50.0,
            surge_damping_quadratic: 135.0,
            sway_damping_linear: 200.0,
            sway_damping_quadratic: 2000.0,
            yaw_damping_linear: 1281.0,
            yaw_damping_cubic: 3224.0,
            tau_surge_min_n: -6550.0,
            tau_surge_max_n: 13100.0,
            tau_yaw_max_nm: 2580.0,
            yaw_rate_max_radps: 15.0_f64.to_radians(),
            speed_max_mps: 10.0,
            length_m,
            beam_m,
            draft_m: 0.5,
            rudder_lever_m: 4.0,
            wind: WindParams::telemetron(length_m, beam_m),
        }
    }

    /// A copy with mass, inertia and all six damping coefficients multiplied by `factor`.
    ///
    /// For the paper's model-error experiment: give the controller (NMPC, observer) the model
    /// `telemetron().with_model_error(1.05)` while the plant keeps `telemetron()`. Scaling mass
    /// and damping together keeps the steady speeds of the erroneous model close to the true ones
    /// at high speed (quadratic terms dominate) while the transients differ by `factor`; limits,
    /// geometry and wind coefficients are unchanged.
    pub fn with_model_error(&self, factor: f64) -> Self {
        let mut p = *self;
        p.mass_kg *= factor;
        p.inertia_z_kgm2 *= factor;
        p.surge_damping_linear *= factor;
        p.surge_damping_quadratic *= factor;
        p.sway_damping_linear *= factor;
        p.sway_damping_quadratic *= factor;
        p.yaw_damping_linear *= factor;
        p.yaw_damping_cubic *= factor;
        p
    }

    /// The diagonal of the mass matrix `M = diag(m, m, I_z)`.
    pub fn mass_diagonal(&self) -> [f64; 3] {
        [self.mass_kg, self.mass_kg, self.inertia_z_kgm2]
    }

    /// Checks signs and finiteness.
    ///
    /// ## Errors
    /// [`InvalidParam`] naming the first field that is not finite, not positive where a
    /// positive value is needed, or `tau_surge_min_n > 0`.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        positive("VesselParams.mass_kg", self.mass_kg)?;
        positive("VesselParams.inertia_z_kgm2", self.inertia_z_kgm2)?;
        non_negative(
            "VesselParams.surge_damping_linear",
            self.surge_damping_linear,
        )?;
        non_negative(
            "VesselParams.surge_damping_quadratic",
            self.surge_damping_quadratic,
        )?;
        non_negative("VesselParams.sway_damping_linear", self.sway_damping_linear)?;
        non_negative(
            "VesselParams.sway_damping_quadratic",
            self.sway_damping_quadratic,
        )?;
        non_negative("VesselParams.yaw_damping_linear", self.yaw_damping_linear)?;
        non_negative("VesselParams.yaw_damping_cubic", self.yaw_damping_cubic)?;
        finite("VesselParams.tau_surge_min_n", self.tau_surge_min_n)?;
        if self.tau_surge_min_n > 0.0 {
            return Err(InvalidParam::new(
                "VesselParams.tau_surge_min_n",
                "<= 0",
                self.tau_surge_min_n,
            ));
        }
        non_negative("VesselParams.tau_surge_max_n", self.tau_surge_max_n)?;
        non_negative("VesselParams.tau_yaw_max_nm", self.tau_yaw_max_nm)?;
        positive("VesselParams.yaw_rate_max_radps", self.yaw_rate_max_radps)?;
        positive("VesselParams.speed_max_mps", self.speed_max_mps)?;
        positive("VesselParams.length_m", self.length_m)?;
        positive("VesselParams.beam_m", self.beam_m)?;
        positive("VesselParams.draft_m", self.draft_m)?;
        positive("VesselParams.rudder_lever_m", self.rudder_lever_m)?;
        positive("WindParams.rho_air_kgpm3", self.wind.rho_air_kgpm3)?;
        positive("WindParams.area_frontal_m2", self.wind.area_frontal_m2)?;
        positive("WindParams.area_lateral_m2", self.wind.area_lateral_m2)?;
        non_negative("WindParams.cd_l_af_0", self.wind.cd_l_af_0)?;
        non_negative("WindParams.cd_l_af_pi", self.wind.cd_l_af_pi)?;
        positive("WindParams.cd_t", self.wind.cd_t)?;
        non_negative("WindParams.delta_cross", self.wind.delta_cross)?;
        finite("WindParams.s_l_m", self.wind.s_l_m)
    }
}

impl Default for VesselParams {
    fn default() -> Self {
        Self::telemetron()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn telemetron_values_and_derived_areas() {
        let p = VesselParams::telemetron();
        p.validate().unwrap();
        assert!((p.wind.area_frontal_m2 - 9.485).abs() < 1e-9);
        assert!((p.wind.area_lateral_m2 - 13.30875).abs() < 1e-9);
        assert!((p.yaw_rate_max_radps - 0.261_799).abs() < 1e-6);
        // 645 N rudder force at the 4 m lever.
        assert!((645.0 * p.rudder_lever_m - p.tau_yaw_max_nm).abs() < 1e-9);
    }

    #[test]
    fn model_error_scales_mass_inertia_and_damping_only() {
        let p = VesselParams::telemetron();
        let q = p.with_model_error(1.05);
        assert!((q.mass_kg / p.mass_kg - 1.05).abs() < 1e-12);
        assert!((q.inertia_z_kgm2 / p.inertia_z_kgm2 - 1.05).abs() < 1e-12);
        assert!((q.yaw_damping_cubic / p.yaw_damping_cubic - 1.05).abs() < 1e-12);
        assert!((q.sway_damping_quadratic / p.sway_damping_quadratic - 1.05).abs() < 1e-12);
        assert_eq!(q.tau_surge_max_n, p.tau_surge_max_n);
        assert_eq!(q.wind, p.wind);
    }

    #[test]
    fn validate_names_the_field() {
        let mut p = VesselParams::telemetron();
        p.mass_kg = -1.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "VesselParams.mass_kg");
        p = VesselParams::telemetron();
        p.tau_surge_min_n = 10.0;
        assert_eq!(
            p.validate().unwrap_err().field,
            "VesselParams.tau_surge_min_n"
        );
    }

    #[test]
    fn hull_polygon_fits_length_and_beam() {
        let p = VesselParams::telemetron();
        let xmax = HULL_POLYGON_BODY_M
            .iter()
            .map(|c| c[0])
            .fold(f64::MIN, f64::max);
        let xmin = HULL_POLYGON_BODY_M
            .iter()
            .map(|c| c[0])
            .fold(f64::MAX, f64::min);
        assert!((xmax - xmin) <= p.length_m);
        assert!(HULL_POLYGON_BODY_M
            .iter()
            .all(|c| 2.0 * c[1].abs() <= p.beam_m + 0.3));
    }
}
