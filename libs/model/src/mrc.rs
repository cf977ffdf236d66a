//! The minimum-risk condition (MRC): what the boat does when no valid command has arrived for
//! longer than `timeout_s`.
//!
//! Hold the heading of the last good command (the measured heading if there never was one),
//! slow to `safe_speed_mps` (never speeding up to it), keep that for `safe_speed_hold_s`, then
//! stop (surge reference 0). The same rule runs in the helm (no valid proposal) and in the plant
//! or a hardware bridge (the helm fell silent), so a dead helm is survived as well. A valid
//! command ends the condition at once; a later loss of commands starts it afresh.
//!
//! Plain logic with time passed in:
//!
//! ```
//! use fairway_model::dynamics::VesselState;
//! use fairway_model::mrc::{MinimumRisk, MrcParams, MrcPhase};
//! use fairway_model::params::VesselParams;
//! let mut mrc = MinimumRisk::new(MrcParams::default(), Default::default());
//! mrc.valid_command(0, 0.5); // a good command at t = 0 with heading reference 0.5 rad
//! let x = VesselState { surge_mps: 7.0, ..Default::default() };
//! assert!(mrc.command(900_000_000, &x, &VesselParams::telemetron()).is_none(), "within 1 s");
//! let out = mrc.command(1_100_000_000, &x, &VesselParams::telemetron()).unwrap();
//! assert_eq!((out.phase, out.heading_ref_rad, out.surge_ref_mps), (MrcPhase::Slow, 0.5, 2.0));
//! ```

use crate::dynamics::{Tau, VesselState};
use crate::params::VesselParams;
use crate::pid::{FlshController, FlshGains};

/// Parameters of the rule (the scenario's `[helm]` keys).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MrcParams {
    /// Silence after which the condition starts \[s\] (default 1.0).
    pub timeout_s: f64,
    /// Speed to slow to \[m/s\] (default 2.0).
    pub safe_speed_mps: f64,
    /// Time at the safe speed before stopping, from the start of the condition \[s\]
    /// (default 30).
    pub safe_speed_hold_s: f64,
}

impl Default for MrcParams {
    fn default() -> Self {
        Self {
            timeout_s: 1.0,
            safe_speed_mps: 2.0,
            safe_speed_hold_s: 30.0,
        }
    }
}

/// Phase of the condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MrcPhase {
    /// Holding the heading, at (or slowing to) the safe speed.
    Slow,
    /// Holding the heading, stopping.
    Stop,
}

/// The minimum-risk command of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MrcCommand {
    /// Forces to apply (sway 0).
    pub tau: Tau,
    /// The held heading \[rad\].
    pub heading_ref_rad: f64,
    /// The surge reference \[m/s\].
    pub surge_ref_mps: f64,
    /// Phase.
    pub phase: MrcPhase,
}

/// The rule's state.
#[derive(Debug, Clone)]
pub struct MinimumRisk {
    params: MrcParams,
    pid: FlshController,
    /// Time of the last valid command (or of the start) and its heading reference.
    last_valid: Option<(u64, Option<f64>)>,
    /// Start of the current condition, with its held heading and surge reference.
    active: Option<(u64, f64, f64)>,
    last_step_ns: Option<u64>,
}

impl MinimumRisk {
    /// A rule with heading and speed control by the feedback-linearising PID of `gains`.
    pub fn new(params: MrcParams, gains: FlshGains) -> Self {
        Self {
            params,
            pid: FlshController::new(gains),
            last_valid: None,
            active: None,
            last_step_ns: None,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &MrcParams {
        &self.params
    }

    /// Starts the silence timer at `now_ns` without a command (the start of a run: the first
    /// command has `timeout_s` to arrive).
    pub fn start(&mut self, now_ns: u64) {
        if self.last_valid.is_none() {
            self.last_valid = Some((now_ns, None));
        }
    }

    /// A valid command arrived at `now_ns`, tracking `heading_ref_rad`: ends the condition.
    pub fn valid_command(&mut self, now_ns: u64, heading_ref_rad: f64) {
        let heading = heading_ref_rad.is_finite().then_some(heading_ref_rad);
        let kept = self.last_valid.and_then(|(_, h)| h);
        self.last_valid = Some((now_ns, heading.or(kept)));
        self.active = None;
    }

    /// Whether the condition is in force at `now_ns` (silence longer than `timeout_s`).
    pub fn due(&self, now_ns: u64) -> bool {
        match self.last_valid {
            Some((t, _)) => now_ns.saturating_sub(t) as f64 * 1e-9 > self.params.timeout_s,
            None => false,
        }
    }

    /// Whether a condition is running.
    pub fn active(&self) -> bool {
        self.active.is_some()
    }

    /// The minimum-risk command at `now_ns` for the measured state `x`, or `None` while the
    /// last valid command is recent enough (then the caller applies that command).
    pub fn command(
        &mut self,
        now_ns: u64,
        x: &VesselState,
        p: &VesselParams,
    ) -> Option<MrcCommand> {
        if !self.due(now_ns) {
            return None;
        }
        let (start_ns, heading, surge) = *self.active.get_or_insert_with(|| {
            let heading = self
                .last_valid
                .and_then(|(_, h)| h)
                .unwrap_or(x.heading_rad);
            // Slow to the safe speed, never speed up to it.
            let surge = self.params.safe_speed_mps.min(x.surge_mps.max(0.0));
            (now_ns, heading, surge)
        });
        let elapsed_s = now_ns.saturating_sub(start_ns) as f64 * 1e-9;
        let (phase, surge_ref) = if elapsed_s < self.params.safe_speed_hold_s {
            (MrcPhase::Slow, surge)
        } else {
            (MrcPhase::Stop, 0.0)
        };
        let dt_s = self
            .last_step_ns
            .map_or(0.0, |t| now_ns.saturating_sub(t) as f64 * 1e-9)
            .min(1.0);
        self.last_step_ns = Some(now_ns);
        let tau = self.pid.compute(p, x, heading, surge_ref, 0.0, dt_s);
        Some(MrcCommand {
            tau,
            heading_ref_rad: heading,
            surge_ref_mps: surge_ref,
            phase,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    #[test]
    fn silence_slows_holds_the_heading_then_stops() {
        let p = VesselParams::telemetron();
        let params = MrcParams {
            safe_speed_hold_s: 40.0,
            ..Default::default()
        };
        let mut mrc = MinimumRisk::new(params, FlshGains::default());
        mrc.valid_command(0, 0.3);
        let mut x = VesselState {
            surge_mps: 7.0,
            heading_rad: 0.25,
            ..Default::default()
        };
        let dt = 0.02;
        let mut t_ns = 0;
        let mut surge_at_30 = None;
        for k in 0..(80.0 / dt) as u64 {
            t_ns = k * 20_000_000;
            let tau = match mrc.command(t_ns, &x, &p) {
                Some(c) => {
                    assert!(t_ns > S, "not before the timeout");
                    assert_eq!(c.heading_ref_rad, 0.3, "the last good heading");
                    c.tau
                }
                None => {
                    assert!(t_ns <= S);
                    Tau::control(0.0, 0.0)
                }
            };
            x = x.rk4_step(&p, tau, Tau::default(), [0.0; 2], dt);
            if t_ns == 30 * S {
                surge_at_30 = Some(x.surge_mps);
            }
        }
        let u30 = surge_at_30.unwrap();
        assert!((u30 - 2.0).abs() < 0.3, "at the safe speed: {u30}");
        assert!(x.surge_mps.abs() < 0.3, "stopped at the end: {x:?}");
        assert!((x.heading_rad - 0.3).abs() < 0.05, "heading held: {x:?}");
        assert_eq!(mrc.command(t_ns, &x, &p).unwrap().phase, MrcPhase::Stop);
    }

    #[test]
    fn a_valid_command_ends_it_and_a_slow_boat_is_not_sped_up() {
        let p = VesselParams::telemetron();
        let mut mrc = MinimumRisk::new(MrcParams::default(), FlshGains::default());
        mrc.start(0);
        let x = VesselState {
            surge_mps: 1.0,
            heading_rad: -1.0,
            ..Default::default()
        };
        assert!(mrc.command(S, &x, &p).is_none(), "exactly 1 s is not more");
        let c = mrc.command(S + 1, &x, &p).unwrap();
        assert_eq!((c.heading_ref_rad, c.surge_ref_mps), (-1.0, 1.0));
        assert!(mrc.active());
        mrc.valid_command(2 * S, f64::NAN);
        assert!(!mrc.active() && mrc.command(2 * S, &x, &p).is_none());
        // The NaN heading did not replace the held one: the measured heading was never a command.
        let c = mrc.command(4 * S, &x, &p).unwrap();
        assert_eq!(c.heading_ref_rad, -1.0);
    }
}
