//! `[nmpc]`: settings of the nmpc process (documented in config/scenarios/README.md and in the
//! `fairway-nmpc` crate docs, which write the OCP out).
//!
//! Every key has a default, so an empty or missing `[nmpc]` section gives the paper's controller
//! (N = 60, dt = 0.5 s, Q = diag(0, 0, mu, mu, 0, 150), R = 1e-4 on the yaw moment,
//! W = diag(0, 0, 1e3, 1e3, 0, 1e3)) solved by real-time iteration.
//!
//! ```toml
//! [nmpc]
//! horizon = 60
//! dt_s = 0.5
//! mode = "rti"            # or "sqp"
//! formulation = "fast"    # or "literal"
//! ```

use crate::check::{InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// Longest horizon (the capacity of `fairway_types::NmpcPlan`).
pub const MAX_HORIZON: usize = fairway_types::MAX_HORIZON;

/// How the NMPC solves its nonlinear program each sample.
#[derive(
    Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq, Default,
)]
#[serde(rename_all = "kebab-case")]
pub enum NmpcMode {
    /// Real-time iteration: one QP per sample at the shifted previous solution (default).
    #[default]
    Rti,
    /// Sequential quadratic programming to convergence with a merit-function line search.
    Sqp,
}

/// Which QP the NMPC builds.
#[derive(
    Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq, Default,
)]
#[serde(rename_all = "kebab-case")]
pub enum NmpcFormulation {
    /// Slacks eliminated (W added to Q) and the decoupled position states taken out of the
    /// QP; the same optimum as `literal` (tested), about 3x smaller (default).
    #[default]
    Fast,
    /// The paper's OCP as written: six states, slack variables and slack constraints.
    Literal,
}

/// `[nmpc]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct NmpcConfig {
    /// Horizon N, shooting intervals (default 60; 1..=128).
    pub horizon: usize,
    /// Shooting interval and the NMPC's own sample period \[s\] (default 0.5).
    pub dt_s: f64,
    /// `rti` (default) or `sqp`.
    pub mode: NmpcMode,
    /// `fast` (default) or `literal`; `sqp` needs `fast`.
    pub formulation: NmpcFormulation,
    /// Heading and surge weight floor `w0` in `Q\[2\] = Q\[3\] = w0 + mu_gain * mu` (default 1).
    /// Far from every field mu = 0 and the paper's weight would vanish; the floor keeps the
    /// problem well posed even with the slack weights set to zero.
    pub mu_floor: f64,
    /// Gain on the normalised potential-field weight mu in \[0, 1\] (default 1000: at mu = 1,
    /// i.e. at the safety radius, heading and surge weigh twice what the slacks alone give).
    pub mu_gain: f64,
    /// Yaw-rate weight `Q\[5\]` \[1/(rad/s)^2\] (default 150, the paper's).
    pub yaw_rate_weight: f64,
    /// Surge-force weight `R\[0\]` \[1/N^2\] (default 1e-7: holding 7 m/s costs 5 per step, a
    /// 1.4 mm/s steady speed offset; the paper's R has 0 here).
    pub tau_surge_weight_per_n2: f64,
    /// Yaw-moment weight `R\[1\]` \[1/(N m)^2\] (default 1e-4, the paper's).
    pub tau_yaw_weight_per_nm2: f64,
    /// Slack weight `W\[2\]` on the heading error (default 1e3).
    pub slack_weight_heading: f64,
    /// Slack weight `W\[3\]` on the surge error (default 1e3).
    pub slack_weight_surge: f64,
    /// Slack weight `W\[5\]` on the yaw rate (default 1e3).
    pub slack_weight_yaw_rate: f64,
    /// Lower bound on the predicted surge speed \[m/s\] (default -2; the upper bound is the
    /// vessel's `speed_max_mps`, the yaw-rate bound its `yaw_rate_max_radps`).
    pub surge_min_mps: f64,
    /// Interior-point duality-gap tolerance, absolute and relative (default 1e-7).
    pub tol_gap: f64,
    /// Interior-point primal/dual feasibility tolerance (default 1e-7).
    pub tol_feas: f64,
    /// Interior-point iteration limit per QP (default 50).
    pub max_iter: u32,
    /// Iterative refinement of clarabel's KKT solves (default false: 40 % faster at N = 60
    /// and the same closed loop, see the bench; SQP always refines).
    pub iterative_refinement: bool,
    /// Interior-point step as a fraction of the step to the boundary (default 0.999, one
    /// iteration fewer than clarabel's 0.99).
    pub max_step_fraction: f64,
    /// Wall-time limit per QP \[s\] (default 0.25, half the period; 0 = none). Realtime only:
    /// in lockstep the NMPC ignores it (iterations alone bound a solve), so a lockstep outcome
    /// never depends on the host's load.
    pub time_limit_s: f64,
    /// SQP: iteration limit (default 20).
    pub sqp_max_iter: u32,
    /// SQP: KKT residual at which it stops (default 1e-6, in the QP's units).
    pub sqp_kkt_tol: f64,
    /// SQP: interior-point tolerances of its QPs (default 1e-10).
    pub sqp_qp_tol: f64,
    /// SQP: wall-time budget of one solve \[s\] (default 0.25, half the period; 0 = none),
    /// after which no further QP is started and the best iterate is applied. Only in
    /// `realtime`: in `lockstep` the outcome depends on iterations alone.
    pub sqp_time_budget_s: f64,
    /// Failed solves in a row after which the baseline takes over (default 3).
    pub failures_to_fallback: u32,
    /// Successful solves in a row after which the NMPC takes back over (default 2).
    pub successes_to_recover: u32,
    /// Beyond the paper (default true): where no input sequence can bring the predicted yaw
    /// rate within its bound, the bound of that stage moves to the nearest reachable yaw rate
    /// instead of making the QP infeasible (under strong wave moments the boat may already turn
    /// faster than the rudder can stop in one step). False: the paper's hard bound.
    pub relax_unreachable_yaw_rate: bool,
    /// Beyond the paper (default true): where the surge force cannot bring the predicted surge
    /// within its bounds (astern faster than about 4 m/s against the -2 m/s lower bound, or a
    /// following force beyond the reverse thrust), the bound of that stage moves to the nearest
    /// reachable speed instead of making the QP infeasible. False: the paper's hard bounds.
    pub relax_unreachable_surge: bool,
    /// Beyond the paper (default true): the RTI step is shortened by the SQP's merit-function
    /// line search (`J + rho |defects|_1`, Armijo, halving). With the surge force saturated
    /// (an 8 kN head force) the full Gauss-Newton step makes the rudder alternate by about
    /// 3600 N m from sample to sample; elsewhere the full step passes and nothing changes.
    /// False: the plain RTI step.
    pub rti_line_search: bool,
    /// Beyond the paper (default true): guidance's desired heading is taken as a desired course
    /// over ground, and the NMPC's heading reference is corrected by the crab angle of the
    /// model's steady drift under the disturbance estimate (zero for d = 0). False: the paper's
    /// heading reference as it is.
    pub course_reference: bool,
}

impl Default for NmpcConfig {
    fn default() -> Self {
        Self {
            horizon: 60,
            dt_s: 0.5,
            mode: NmpcMode::Rti,
            formulation: NmpcFormulation::Fast,
            mu_floor: 1.0,
            mu_gain: 1000.0,
            yaw_rate_weight: 150.0,
            tau_surge_weight_per_n2: 1e-7,
            tau_yaw_weight_per_nm2: 1e-4,
            slack_weight_heading: 1e3,
            slack_weight_surge: 1e3,
            slack_weight_yaw_rate: 1e3,
            surge_min_mps: -2.0,
            tol_gap: 1e-7,
            tol_feas: 1e-7,
            max_iter: 50,
            iterative_refinement: false,
            max_step_fraction: 0.999,
            time_limit_s: 0.25,
            sqp_max_iter: 20,
            sqp_kkt_tol: 1e-6,
            sqp_qp_tol: 1e-10,
            sqp_time_budget_s: 0.25,
            failures_to_fallback: 3,
            successes_to_recover: 2,
            relax_unreachable_yaw_rate: true,
            relax_unreachable_surge: true,
            rti_line_search: true,
            course_reference: true,
        }
    }
}

impl NmpcConfig {
    /// Checks ranges; the key of an error is relative to `[nmpc]`.
    ///
    /// # Errors
    /// [`InvalidValue`] naming the first key out of range; `dt_s` is at least one plant step
    /// (the NMPC's period counts in plant ticks; a shorter one has no tick to run on).
    pub fn validate(&self, plant_rate_hz: f64) -> Result<(), InvalidValue> {
        Range::at_least(1)
            .at_most(MAX_HORIZON)
            .check("horizon", self.horizon)
            .map_err(|e| e.because("the capacity of the wire plan"))?;
        Range::at_least(1.0 / plant_rate_hz)
            .at_most(10.0)
            .check("dt_s", self.dt_s)
            .map_err(|e| e.because("at least one plant step"))?;
        if self.mode == NmpcMode::Sqp && self.formulation != NmpcFormulation::Fast {
            return Err(InvalidValue::new(
                "formulation",
                "\"fast\" when mode = \"sqp\"",
                "\"literal\"",
            ));
        }
        let weight = Range::at_least(0.0).at_most(1e6);
        let input_weight = Range::at_least(0.0).at_most(1.0);
        weight.check("mu_floor", self.mu_floor)?;
        weight.check("mu_gain", self.mu_gain)?;
        weight.check("yaw_rate_weight", self.yaw_rate_weight)?;
        input_weight.check("tau_surge_weight_per_n2", self.tau_surge_weight_per_n2)?;
        input_weight.check("tau_yaw_weight_per_nm2", self.tau_yaw_weight_per_nm2)?;
        weight.check("slack_weight_heading", self.slack_weight_heading)?;
        weight.check("slack_weight_surge", self.slack_weight_surge)?;
        weight.check("slack_weight_yaw_rate", self.slack_weight_yaw_rate)?;
        // Without any weight on heading and surge the NMPC has nothing to track.
        if self.mu_floor + self.mu_gain + self.slack_weight_heading <= 0.0 {
            return Err(InvalidValue::new(
                "mu_floor",
                "a positive heading weight (mu_floor, mu_gain or slack_weight_heading > 0)",
                self.mu_floor,
            ));
        }
        Range::at_least(-10.0)
            .at_most(0.0)
            .check("surge_min_mps", self.surge_min_mps)?;
        let tolerance = Range::above(0.0).at_most(1e-2);
        tolerance.check("tol_gap", self.tol_gap)?;
        tolerance.check("tol_feas", self.tol_feas)?;
        Range::at_least(1)
            .at_most(1000)
            .check("max_iter", self.max_iter)?;
        Range::above(0.5)
            .below(1.0)
            .check("max_step_fraction", self.max_step_fraction)?;
        Range::at_least(0.0)
            .at_most(60.0)
            .check("time_limit_s", self.time_limit_s)?;
        Range::at_least(1)
            .at_most(200)
            .check("sqp_max_iter", self.sqp_max_iter)?;
        Range::above(0.0)
            .at_most(1.0)
            .check("sqp_kkt_tol", self.sqp_kkt_tol)?;
        tolerance.check("sqp_qp_tol", self.sqp_qp_tol)?;
        Range::at_least(0.0)
            .at_most(60.0)
            .check("sqp_time_budget_s", self.sqp_time_budget_s)?;
        let count = Range::at_least(1).at_most(100);
        count.check("failures_to_fallback", self.failures_to_fallback)?;
        count.check("successes_to_recover", self.successes_to_recover)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_the_papers() {
        let c = NmpcConfig::default();
        c.validate(50.0).unwrap();
        assert_eq!((c.horizon, c.dt_s), (60, 0.5));
        assert_eq!(c.yaw_rate_weight, 150.0);
        assert_eq!(c.tau_yaw_weight_per_nm2, 1e-4);
        assert_eq!(c.slack_weight_heading, 1e3);
    }

    #[test]
    fn parses_partial_sections_and_rejects_unknown_keys() {
        let c: NmpcConfig = toml::from_str("horizon = 20\nmode = \"sqp\"").unwrap();
        assert_eq!(c.horizon, 20);
        assert_eq!(c.mode, NmpcMode::Sqp);
        assert_eq!(c.dt_s, 0.5);
        assert!(toml::from_str::<NmpcConfig>("horizn = 20").is_err());
        assert!(toml::from_str::<NmpcConfig>("mode = \"fast\"").is_err());
    }

    #[test]
    fn validate_names_key_expected_and_found() {
        let c = NmpcConfig {
            horizon: 129,
            ..Default::default()
        };
        let e = c.validate(50.0).unwrap_err();
        assert_eq!(e.key, "horizon");
        assert!(e.expected.contains("128"), "{e:?}");
        assert_eq!(e.found, "129");
        let c = NmpcConfig {
            dt_s: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "dt_s");
        let c = NmpcConfig {
            mode: NmpcMode::Sqp,
            formulation: NmpcFormulation::Literal,
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "formulation");
        let c = NmpcConfig {
            surge_min_mps: 1.0,
            ..Default::default()
        };
        assert_eq!(c.validate(50.0).unwrap_err().key, "surge_min_mps");
        // A period shorter than the plant step would never advance the NMPC's schedule.
        let c = NmpcConfig {
            dt_s: 1e-300,
            ..Default::default()
        };
        let e = c.validate(50.0).unwrap_err();
        assert_eq!(e.key, "dt_s");
        assert!(e.expected.contains("0.02 <= x <= 10"), "{e:?}");
    }
}
