//! The disturbance observer itself: plain data in, estimate out, no IPC and no clock.
//!
//! # The update
//!
//! Continuous form (method.md section 1): `tau_hat = zeta + T nu`,
//! `zeta' = -T nu'(tau_d = tau_hat)`, `nu'(d) = M^-1 (tau - C(nu) nu - D(nu) nu + d)`.
//!
//! Discrete form. The caller passes, at each plant tick `t_k`, the measured `nu_k` and the force
//! that was held over `[t_{k-1}, t_k)`. An update spans the interval `h` since the previous one
//! (one plant step, or several when `update_period_s` is longer: their forces are averaged by
//! time, so the impulse is exact for the plant's zero-order hold):
//!
//! ```text
//! zeta_k    = zeta_{k-1} - h T M^-1 (tau_mean - n_mean + tau_hat_{k-1})
//! tau_hat_k = zeta_k + T nu_k                      n(nu) = C(nu) nu + D(nu) nu
//! ```
//!
//! [`Discretisation::ExplicitEuler`] takes `n_mean = n(nu_{k-1})`, the method.md form.
//! [`Discretisation::Trapezoidal`] (the default) takes `n_mean = (n(nu_{k-1}) + n(nu_k)) / 2`:
//! `nu_k` has been measured already, so this costs nothing, and it removes the first-order bias
//! `(h/2) dn/dt` Euler leaves while the boat accelerates or turns (its size: DECISIONS.md,
//! "Observer: trapezoidal velocity terms"). Both keep the error pole at `1 - Gamma sigma h`:
//! subtracting the plant's `M (nu_k - nu_{k-1}) = h (tau_mean - n_mean + tau_d_mean)` gives
//! `z_k = (1 - Gamma sigma h) z_{k-1}` for a constant disturbance, stable while
//! `Gamma sigma h < 2` (checked when the observer is built) and without overshoot while it is
//! below 1. A slowly varying disturbance is followed with a lag of `1/Gamma - h/2` seconds
//! (tested on a ramp).
//!
//! # Health
//!
//! - A non-finite input is counted ([`ObserverStats::inputs_skipped`]) and skipped; it never
//!   reaches the state. A non-finite force breaks the force integral, so the estimate is held and
//!   the next good sample re-anchors the observer (a "gap", [`ObserverStats::gaps`]); so does an
//!   interval so long that `Gamma sigma h >= 2`.
//! - A non-finite estimate, or one beyond the plausible bound on any axis, resets the observer:
//!   the estimate becomes 0, the next good sample re-anchors `zeta = -T nu` (so `tau_hat = 0`
//!   there), [`Estimate::resets`] counts it and the estimate is unhealthy until `settle_time_s`
//!   has passed without another fault ([`DisturbanceObserver::is_recovering`] meanwhile).
//! - The estimate is also unhealthy for `settle_time_s` after the first sample (it converges from
//!   0), and when no good sample has arrived for longer than the settle time (stale).
//!
//! ```
//! use fairway_model::dynamics::rk4_step;
//! use fairway_model::params::VesselParams;
//! use fairway_observer::DisturbanceObserverBuilder;
//!
//! let p = VesselParams::telemetron();
//! let mut obs = DisturbanceObserverBuilder::new(p).update_period_s(0.02).create().unwrap();
//! let (tau, d) = ([6000.0, 0.0, 500.0], [400.0, -900.0, 250.0]);
//! let mut x = [0.0, 0.0, 0.0, 5.0, 0.0, 0.0];
//! let mut est = obs.update(0, [x[3], x[4], x[5]], [0.0; 3]).estimate;
//! for k in 1..=500u64 {
//!     x = rk4_step(&p, &x, tau, d, [0.0; 2], 0.02);
//!     est = obs.update(k * 20_000_000, [x[3], x[4], x[5]], tau).estimate;
//! }
//! assert!(est.healthy);
//! assert!((est.tau_hat[1] - d[1]).abs() < 1.0);
//! ```

use crate::gain::{GainMatrix, GainMatrixError, Mat3};
use fairway_model::dynamics::coriolis_damping;
use fairway_model::params::VesselParams;
use fairway_model::InvalidParam;
use fairway_scenario::observer::ObserverConfig;
use fairway_types::{BodyForce, DisturbanceEstimate};
use nalgebra::Vector3;

/// Times within this of an update's due time count as due (plant ticks are rounded to ns).
const DUE_TOLERANCE_NS: u64 = 1_000;

/// How the model's velocity terms are averaged over an update interval (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Discretisation {
    /// `n(nu_{k-1})`: explicit Euler, as method.md writes it.
    ExplicitEuler,
    /// `(n(nu_{k-1}) + n(nu_k)) / 2`: second order in the velocity terms.
    #[default]
    Trapezoidal,
}

/// Building the observer failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObserverBuildError {
    /// The vessel model is invalid.
    #[error("observer model: {0}")]
    Model(#[from] InvalidParam),
    /// The gain matrix cannot be formed.
    #[error("observer gain matrix: {0}")]
    Gain(#[from] GainMatrixError),
    /// A gain is not a positive finite number.
    #[error("observer gain {axis} = {value} /s: expected a positive finite number")]
    InvalidGain {
        /// Axis (0 surge, 1 sway, 2 yaw).
        axis: usize,
        /// The value.
        value: f64,
    },
    /// The update period is not a positive finite number.
    #[error("observer update period {value} s: expected a positive finite number")]
    InvalidPeriod {
        /// The value.
        value: f64,
    },
    /// `Gamma sigma h >= 2`: the discrete error pole `1 - Gamma sigma h` leaves the unit circle.
    #[error(
        "observer unstable on axis {axis}: gamma {gain_per_s} /s x sigma {sigma} x h {period_s} s = {product} >= 2"
    )]
    Unstable {
        /// Axis (0 surge, 1 sway, 2 yaw).
        axis: usize,
        /// Its gain \[1/s\].
        gain_per_s: f64,
        /// The coupling factor.
        sigma: f64,
        /// The update period \[s\].
        period_s: f64,
        /// `Gamma sigma h`.
        product: f64,
    },
    /// A plausibility bound is not a positive number.
    #[error("observer bound {axis} = {value}: expected a positive number")]
    InvalidBound {
        /// Axis (0 surge, 1 sway, 2 yaw).
        axis: usize,
        /// The value.
        value: f64,
    },
    /// The settle time is negative or not finite.
    #[error("observer settle time {value} s: expected a finite number >= 0")]
    InvalidSettleTime {
        /// The value.
        value: f64,
    },
}

/// The observer's output at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// `tau_hat` in body axes: `[surge N, sway N, yaw N m]`.
    pub tau_hat: [f64; 3],
    /// Trustworthy: settled, no recent fault, not stale.
    pub healthy: bool,
    /// Resets so far.
    pub resets: u32,
}

impl Estimate {
    /// The wire form published on `fairway/disturbance`.
    pub fn to_wire(&self) -> DisturbanceEstimate {
        DisturbanceEstimate {
            tau_hat: BodyForce::from_array(self.tau_hat),
            healthy: u32::from(self.healthy),
            resets: self.resets,
        }
    }
}

/// Why the observer reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetCause {
    /// The estimate became NaN or infinite.
    NonFinite,
    /// The estimate left the plausible bound on this axis (0 surge, 1 sway, 2 yaw).
    Implausible {
        /// The axis.
        axis: usize,
    },
}

/// What one call of [`DisturbanceObserver::update`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// First good sample (or first after a reset): `zeta` initialised, estimate unchanged.
    Anchored,
    /// A regular update.
    Updated,
    /// Between updates (lower `update_period_s` than the call rate): force accumulated only.
    NotDue,
    /// A non-finite input (or time not advancing) was skipped.
    SkippedInput,
    /// The force integral was broken or the interval too long: estimate held, re-anchored.
    Gap,
    /// The estimate was non-finite or implausible: reset to 0.
    Reset(ResetCause),
}

impl StepKind {
    /// Whether the caller should publish the estimate (everything but [`StepKind::NotDue`]).
    pub fn publishes(self) -> bool {
        !matches!(self, Self::NotDue)
    }
}

/// [`DisturbanceObserver::update`]'s result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The estimate after the call.
    pub estimate: Estimate,
    /// What happened.
    pub kind: StepKind,
}

/// Counters since construction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ObserverStats {
    /// Regular updates.
    pub updates: u64,
    /// Inputs skipped: non-finite (or missing) velocity or force, time not advancing.
    pub inputs_skipped: u64,
    /// Re-anchors after a broken force integral or a too long interval.
    pub gaps: u64,
    /// Resets (non-finite or implausible estimates).
    pub resets: u32,
}

/// Where the observer's integration stands.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Anchor {
    /// Time of the last update or anchor \[ns\].
    t_ns: u64,
    /// `n(nu)` there.
    n: Vector3<f64>,
    /// Force impulse since then \[N s, N s, N m s\].
    impulse: Vector3<f64>,
    /// False once a force of the interval was unusable.
    impulse_valid: bool,
}

/// Builds a [`DisturbanceObserver`].
///
/// ```
/// use fairway_model::params::VesselParams;
/// use fairway_observer::{DisturbanceObserverBuilder, ObserverBuildError};
/// // The paper: Gamma = 0.2 /s at h = 0.5 s, with the 5 % model error.
/// let paper = DisturbanceObserverBuilder::new(VesselParams::telemetron().with_model_error(1.05))
///     .gains_per_s([0.2; 3])
///     .update_period_s(0.5)
///     .create();
/// assert!(paper.is_ok());
/// // Gamma h = 2.5: unstable, refused.
/// let bad = DisturbanceObserverBuilder::new(VesselParams::telemetron())
///     .gains_per_s([5.0; 3])
///     .update_period_s(0.5)
///     .create();
/// assert!(matches!(bad, Err(ObserverBuildError::Unstable { .. })));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceObserverBuilder {
    model: VesselParams,
    gains_per_s: [f64; 3],
    period_s: f64,
    max_abs: [f64; 3],
    settle_time_s: Option<f64>,
    discretisation: Discretisation,
}

impl DisturbanceObserverBuilder {
    /// An observer of `model` with the defaults of [`ObserverConfig`] at a 50 Hz update rate.
    pub fn new(model: VesselParams) -> Self {
        let c = ObserverConfig::default();
        Self {
            model,
            gains_per_s: c.gains_per_s(),
            period_s: 0.02,
            max_abs: c.max_abs_estimate(),
            settle_time_s: c.settle_time_s,
            discretisation: Discretisation::default(),
        }
    }

    /// The observer `[observer]` describes, for a plant at `plant_rate_hz` and the observer's
    /// own `model` (`VesselParams::telemetron().with_model_error(controller.model_scale)`).
    pub fn from_config(config: &ObserverConfig, model: VesselParams, plant_rate_hz: f64) -> Self {
        Self {
            model,
            gains_per_s: config.gains_per_s(),
            period_s: config.update_period_s(plant_rate_hz),
            max_abs: config.max_abs_estimate(),
            settle_time_s: config.settle_time_s,
            discretisation: Discretisation::default(),
        }
    }

    /// `[Gamma_1, Gamma_2, Gamma_3]` \[1/s\].
    pub fn gains_per_s(mut self, gains: [f64; 3]) -> Self {
        self.gains_per_s = gains;
        self
    }

    /// Interval between updates `h` \[s\]. Calls at a higher rate accumulate the force between
    /// updates; calls at exactly this rate update every time.
    pub fn update_period_s(mut self, h_s: f64) -> Self {
        self.period_s = h_s;
        self
    }

    /// Plausible bound per axis `[N, N, N m]`.
    pub fn max_abs_estimate(mut self, bound: [f64; 3]) -> Self {
        self.max_abs = bound;
        self
    }

    /// Settle time after a (re)start or reset \[s\] (default `5 / min(gamma)`).
    pub fn settle_time_s(mut self, s: f64) -> Self {
        self.settle_time_s = Some(s);
        self
    }

    /// The discretisation (default [`Discretisation::Trapezoidal`]).
    pub fn discretisation(mut self, d: Discretisation) -> Self {
        self.discretisation = d;
        self
    }

    /// Checks everything and builds the observer.
    ///
    /// # Errors
    /// [`ObserverBuildError`]; in particular [`ObserverBuildError::Unstable`] when
    /// `Gamma_i sigma h >= 2` on some axis.
    pub fn create(self) -> Result<DisturbanceObserver, ObserverBuildError> {
        self.model.validate()?;
        for (axis, &g) in self.gains_per_s.iter().enumerate() {
            if !(g.is_finite() && g > 0.0) {
                return Err(ObserverBuildError::InvalidGain { axis, value: g });
            }
        }
        if !(self.period_s.is_finite() && self.period_s > 0.0) {
            return Err(ObserverBuildError::InvalidPeriod {
                value: self.period_s,
            });
        }
        for (axis, &b) in self.max_abs.iter().enumerate() {
            if b.is_nan() || b <= 0.0 {
                return Err(ObserverBuildError::InvalidBound { axis, value: b });
            }
        }
        let settle_s = self
            .settle_time_s
            .unwrap_or_else(|| 5.0 / self.gains_per_s.into_iter().fold(f64::INFINITY, f64::min));
        if !(settle_s.is_finite() && settle_s >= 0.0) {
            return Err(ObserverBuildError::InvalidSettleTime { value: settle_s });
        }
        let mass = Mat3::from_diagonal(&self.model.mass_diagonal().into());
        let gain = GainMatrix::new(&mass, self.gains_per_s)?;
        let mut rates = [0.0; 3];
        for (axis, &g) in self.gains_per_s.iter().enumerate() {
            let product = g * gain.sigma * self.period_s;
            if product.is_nan() || product >= 2.0 {
                return Err(ObserverBuildError::Unstable {
                    axis,
                    gain_per_s: g,
                    sigma: gain.sigma,
                    period_s: self.period_s,
                    product,
                });
            }
            rates[axis] = g * gain.sigma;
        }
        let period_ns = (self.period_s * 1e9).round() as u64;
        Ok(DisturbanceObserver {
            model: self.model,
            gain,
            error_rates_per_s: rates,
            discretisation: self.discretisation,
            period_ns,
            max_abs: self.max_abs,
            settle_ns: (settle_s * 1e9).round() as u64,
            zeta: Vector3::zeros(),
            tau_hat: Vector3::zeros(),
            anchor: None,
            next_due_ns: 0,
            settled_at_ns: None,
            last_good_ns: None,
            last_input_ns: None,
            recovering: false,
            stats: ObserverStats::default(),
        })
    }
}

/// The nonlinear disturbance observer of Menges & Rasheed (2023), as the paper uses it.
///
/// Build it with [`DisturbanceObserverBuilder`]; feed it every plant tick with
/// [`DisturbanceObserver::update`]. See the module docs for the update and the health rules.
#[derive(Debug, Clone)]
pub struct DisturbanceObserver {
    model: VesselParams,
    gain: GainMatrix,
    error_rates_per_s: [f64; 3],
    discretisation: Discretisation,
    period_ns: u64,
    max_abs: [f64; 3],
    settle_ns: u64,
    zeta: Vector3<f64>,
    tau_hat: Vector3<f64>,
    anchor: Option<Anchor>,
    next_due_ns: u64,
    /// When the estimate counts as settled (set at every (re)anchor after a fault or start).
    settled_at_ns: Option<u64>,
    /// Time of the last good (finite) sample.
    last_good_ns: Option<u64>,
    /// Time of the last sample of any kind (force accounting).
    last_input_ns: Option<u64>,
    recovering: bool,
    stats: ObserverStats,
}

fn finite3<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

impl DisturbanceObserver {
    /// The gain matrix `T`, `sigma` and `M^-1` in use.
    pub fn gain(&self) -> &GainMatrix {
        &self.gain
    }

    /// The error decay rates `Gamma_i sigma` \[1/s\] (time constants are their inverses).
    pub fn error_rates_per_s(&self) -> [f64; 3] {
        self.error_rates_per_s
    }

    /// The observer's model of the boat.
    pub fn model(&self) -> &VesselParams {
        &self.model
    }

    /// Interval between updates \[ns\].
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Settle time \[ns\].
    pub fn settle_ns(&self) -> u64 {
        self.settle_ns
    }

    /// Counters.
    pub fn stats(&self) -> ObserverStats {
        self.stats
    }

    /// True after a reset until the estimate is healthy again (the process reports Degraded).
    pub fn is_recovering(&self) -> bool {
        self.recovering
    }

    /// The estimate as of simulated time `t_ns`.
    pub fn estimate_at(&self, t_ns: u64) -> Estimate {
        let settled = self.settled_at_ns.is_some_and(|s| t_ns >= s);
        let fresh = self
            .last_good_ns
            .is_some_and(|g| t_ns.saturating_sub(g) <= self.settle_ns.max(2 * self.period_ns));
        Estimate {
            tau_hat: self.tau_hat.into(),
            healthy: self.anchor.is_some() && settled && fresh,
            resets: self.stats.resets,
        }
    }

    fn outcome(&mut self, t_ns: u64, kind: StepKind) -> StepOutcome {
        let estimate = self.estimate_at(t_ns);
        if estimate.healthy {
            self.recovering = false;
        }
        StepOutcome { estimate, kind }
    }

    /// Starts the integration at `(t_ns, nu)` with the present estimate: `zeta = tau_hat - T nu`.
    fn anchor_at(&mut self, t_ns: u64, nu: [f64; 3]) {
        self.zeta = self.tau_hat - self.gain.t * Vector3::from(nu);
        self.anchor = Some(Anchor {
            t_ns,
            n: coriolis_damping(&self.model, nu).into(),
            impulse: Vector3::zeros(),
            impulse_valid: true,
        });
        self.next_due_ns = t_ns + self.period_ns;
    }

    fn reset(&mut self, t_ns: u64, cause: ResetCause) -> StepOutcome {
        self.stats.resets = self.stats.resets.saturating_add(1);
        self.tau_hat = Vector3::zeros();
        self.zeta = Vector3::zeros();
        // The offending sample is not trusted as an anchor: the next good one is.
        self.anchor = None;
        self.settled_at_ns = None;
        self.recovering = true;
        self.outcome(t_ns, StepKind::Reset(cause))
    }

    /// Forgets the integration (keeps the counters and the recovering flag): the next
    /// good sample anchors anew with `tau_hat = 0` and the settle time starts again.
    pub fn restart(&mut self) {
        self.tau_hat = Vector3::zeros();
        self.zeta = Vector3::zeros();
        self.anchor = None;
        self.settled_at_ns = None;
        self.last_input_ns = None;
        self.last_good_ns = None;
    }

    /// Feeds the sample of one plant tick and returns the estimate at `t_ns`.
    ///
    /// `t_ns` is the tick's simulated time, `nu = \[u, v, r\]` the measured body velocity there
    /// \[m/s, m/s, rad/s\], `tau_applied` the force the plant held over the step that ended at
    /// `t_ns` `[N, N, N m]` (ignored on the very first call). Pass NaN for a missing part: it is
    /// counted and skipped like a malformed one. Time going backwards restarts the observer (a
    /// restarted plant).
    pub fn update(&mut self, t_ns: u64, nu: [f64; 3], tau_applied: [f64; 3]) -> StepOutcome {
        if let Some(last) = self.last_input_ns {
            if t_ns == last {
                self.stats.inputs_skipped += 1;
                return self.outcome(t_ns, StepKind::SkippedInput);
            }
            if t_ns < last {
                self.stats.gaps += 1;
                self.restart();
            }
        }
        let nu_ok = finite3(&nu);
        let tau_ok = finite3(&tau_applied);
        // Account the force held over (last input, t_ns] to the open interval.
        if let (Some(a), Some(last)) = (self.anchor.as_mut(), self.last_input_ns) {
            let dt_s = (t_ns - last) as f64 * 1e-9;
            if tau_ok {
                a.impulse += Vector3::from(tau_applied) * dt_s;
            } else {
                a.impulse_valid = false;
            }
        }
        self.last_input_ns = Some(t_ns);
        // Before the first anchor the force is not used, so only the velocity matters.
        let anchored = self.anchor.is_some();
        if !nu_ok || (anchored && !tau_ok) {
            self.stats.inputs_skipped += 1;
            // A good velocity with a bad force can start the next interval at once.
            if nu_ok {
                self.stats.gaps += 1;
                self.hold_and_reanchor(t_ns, nu);
                return self.outcome(t_ns, StepKind::Gap);
            }
            return self.outcome(t_ns, StepKind::SkippedInput);
        }
        self.last_good_ns = Some(t_ns);
        let Some(anchor) = self.anchor else {
            self.anchor_at(t_ns, nu);
            if self.settled_at_ns.is_none() {
                self.settled_at_ns = Some(t_ns + self.settle_ns);
            }
            return self.outcome(t_ns, StepKind::Anchored);
        };
        if t_ns + DUE_TOLERANCE_NS < self.next_due_ns {
            return self.outcome(t_ns, StepKind::NotDue);
        }
        let h_s = (t_ns - anchor.t_ns) as f64 * 1e-9;
        let stable = self.error_rates_per_s.iter().all(|r| r * h_s < 2.0);
        if !anchor.impulse_valid || !stable {
            self.stats.gaps += 1;
            self.hold_and_reanchor(t_ns, nu);
            return self.outcome(t_ns, StepKind::Gap);
        }
        self.step(t_ns, h_s, nu, &anchor)
    }

    fn hold_and_reanchor(&mut self, t_ns: u64, nu: [f64; 3]) {
        let since = self.anchor.map_or(0, |a| t_ns.saturating_sub(a.t_ns));
        self.anchor_at(t_ns, nu);
        // A held estimate older than the settle time has to prove itself again.
        if since > self.settle_ns {
            self.settled_at_ns = Some(t_ns + self.settle_ns);
        }
    }

    #[allow(non_snake_case)]
    fn step(&mut self, t_ns: u64, h_s: f64, nu: [f64; 3], a: &Anchor) -> StepOutcome {
        let T = &self.gain.t;
        let n_now = Vector3::from(coriolis_damping(&self.model, nu));
        let n_mean = match self.discretisation {
            Discretisation::ExplicitEuler => a.n,
            Discretisation::Trapezoidal => (a.n + n_now) * 0.5,
        };
        let nu_dot_hat = self.gain.m_inv * (a.impulse / h_s - n_mean + self.tau_hat);
        let zeta = self.zeta - T * nu_dot_hat * h_s;
        let tau_hat = zeta + T * Vector3::from(nu);
        if !finite3(&tau_hat) || !finite3(&zeta) {
            return self.reset(t_ns, ResetCause::NonFinite);
        }
        if let Some(axis) = (0..3).find(|&i| tau_hat[i].abs() > self.max_abs[i]) {
            return self.reset(t_ns, ResetCause::Implausible { axis });
        }
        self.zeta = zeta;
        self.tau_hat = tau_hat;
        self.anchor = Some(Anchor {
            t_ns,
            n: n_now,
            impulse: Vector3::zeros(),
            impulse_valid: true,
        });
        while self.next_due_ns <= t_ns + DUE_TOLERANCE_NS {
            self.next_due_ns += self.period_ns;
        }
        self.stats.updates += 1;
        self.outcome(t_ns, StepKind::Updated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs() -> DisturbanceObserver {
        DisturbanceObserverBuilder::new(VesselParams::telemetron())
            .create()
            .unwrap()
    }

    #[test]
    fn builder_checks_every_setting() {
        let b = DisturbanceObserverBuilder::new(VesselParams::telemetron());
        assert!(matches!(
            b.gains_per_s([1.0, -1.0, 1.0]).create(),
            Err(ObserverBuildError::InvalidGain { axis: 1, .. })
        ));
        assert!(matches!(
            b.update_period_s(0.0).create(),
            Err(ObserverBuildError::InvalidPeriod { .. })
        ));
        assert!(matches!(
            b.max_abs_estimate([1.0, 1.0, f64::NAN]).create(),
            Err(ObserverBuildError::InvalidBound { axis: 2, .. })
        ));
        assert!(matches!(
            b.settle_time_s(-1.0).create(),
            Err(ObserverBuildError::InvalidSettleTime { .. })
        ));
        // Gamma h = 2 exactly is the marginal pole -1: refused.
        assert!(matches!(
            b.gains_per_s([1.0, 1.0, 4.0]).update_period_s(0.5).create(),
            Err(ObserverBuildError::Unstable { axis: 2, .. })
        ));
        let mut bad = VesselParams::telemetron();
        bad.mass_kg = -1.0;
        assert!(matches!(
            DisturbanceObserverBuilder::new(bad).create(),
            Err(ObserverBuildError::Model(_))
        ));
        let o = b.create().unwrap();
        assert_eq!(o.error_rates_per_s(), [1.0; 3]);
        assert_eq!(o.period_ns(), 20_000_000);
        assert_eq!(o.settle_ns(), 5_000_000_000);
    }

    #[test]
    fn from_config_follows_the_file() {
        let c = ObserverConfig {
            gamma_surge_per_s: 0.2,
            gamma_sway_per_s: 0.3,
            gamma_yaw_per_s: 0.4,
            rate_hz: Some(2.0),
            ..Default::default()
        };
        let o = DisturbanceObserverBuilder::from_config(&c, VesselParams::telemetron(), 50.0)
            .create()
            .unwrap();
        assert_eq!(o.period_ns(), 500_000_000);
        assert_eq!(o.settle_ns(), 25_000_000_000);
        assert!((o.gain().t[(1, 1)] - 0.3 * 3980.0).abs() < 1e-9);
    }

    #[test]
    fn first_sample_anchors_with_zero_estimate_and_is_not_yet_healthy() {
        let mut o = obs();
        let out = o.update(0, [3.0, 0.2, 0.01], [f64::NAN; 3]);
        // The force before the first sample is never used, so a NaN there is harmless.
        assert_eq!(out.kind, StepKind::Anchored);
        assert_eq!(out.estimate.tau_hat, [0.0; 3]);
        assert!(!out.estimate.healthy);
    }

    #[test]
    fn non_finite_inputs_are_skipped_and_counted() {
        let mut o = obs();
        o.update(0, [0.0; 3], [0.0; 3]);
        let out = o.update(20_000_000, [f64::NAN, 0.0, 0.0], [100.0, 0.0, 0.0]);
        assert_eq!(out.kind, StepKind::SkippedInput);
        assert!(finite3(&out.estimate.tau_hat));
        let out = o.update(40_000_000, [0.0; 3], [f64::INFINITY, 0.0, 0.0]);
        assert_eq!(out.kind, StepKind::Gap);
        let out = o.update(40_000_000, [0.0; 3], [0.0; 3]);
        assert_eq!(out.kind, StepKind::SkippedInput, "time did not advance");
        let out = o.update(60_000_000, [0.0; 3], [0.0; 3]);
        assert_eq!(out.kind, StepKind::Updated);
        let s = o.stats();
        assert_eq!(
            (s.inputs_skipped, s.gaps, s.updates, s.resets),
            (3, 1, 1, 0)
        );
    }

    #[test]
    fn a_long_silence_makes_the_estimate_stale() {
        let mut o = obs();
        for k in 0..=400u64 {
            o.update(k * 20_000_000, [0.0; 3], [0.0; 3]);
        }
        assert!(o.estimate_at(8_000_000_000).healthy);
        let mut out = None;
        for k in 401..=800u64 {
            out = Some(o.update(k * 20_000_000, [f64::NAN; 3], [0.0; 3]));
        }
        assert!(!out.unwrap().estimate.healthy, "8 s without a velocity");
        // The next good sample spans 8 s: Gamma h >= 2, a gap; it then settles again.
        let out = o.update(801 * 20_000_000, [0.0; 3], [0.0; 3]);
        assert_eq!(out.kind, StepKind::Gap);
        assert!(!out.estimate.healthy);
        assert!(!o.is_recovering(), "a gap is not a fault");
    }

    #[test]
    fn time_going_backwards_restarts() {
        let mut o = obs();
        o.update(1_000_000_000, [1.0, 0.0, 0.0], [0.0; 3]);
        let out = o.update(0, [1.0, 0.0, 0.0], [0.0; 3]);
        assert_eq!(out.kind, StepKind::Anchored);
        assert_eq!(o.stats().gaps, 1);
    }

    #[test]
    fn wire_form_carries_health_and_resets() {
        let e = Estimate {
            tau_hat: [1.0, 2.0, 3.0],
            healthy: true,
            resets: 4,
        };
        let w = e.to_wire();
        assert_eq!(w.tau_hat.to_array(), [1.0, 2.0, 3.0]);
        assert_eq!((w.healthy, w.resets), (1, 4));
    }
}
