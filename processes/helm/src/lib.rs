//! The helm: the only publisher of the actuator command (`fairway/control/command`).
//!
//! The NMPC and the baseline publish *proposals* (`fairway/control/nmpc`,
//! `fairway/control/baseline`); neither forwards the other. The helm forwards one of them, or the
//! minimum-risk command, and publishes its decision (`fairway/helm/decision`: source, reason,
//! ages, counts) every `[helm] rate_hz` of simulated time and whenever it changes.
//!
//! The rule, evaluated every cycle with the simulated time passed in:
//!
//! 1. **NMPC** while its newest proposal is younger than `nmpc_deadline_s` (1.0 s) and it is
//!    healthy. It stops being healthy after `failures_to_fallback` (3) failed solves in a row (a
//!    proposal whose `status` is not a fresh solution, or one with a non-finite or out-of-range
//!    field) and when it went stale while in charge (killed, hung); it is healthy again after
//!    `successes_to_recover` (2) valid solves in a row.
//! 2. Else the **baseline** while its newest proposal is younger than `baseline_deadline_s`.
//! 3. Else the **minimum-risk condition** ([`fairway_model::mrc`]) once no valid command has
//!    been forwarded for `mrc_timeout_s` (1.0 s): hold the last good heading, slow to
//!    `safe_speed_mps`, then stop. Until then the plant holds the last command.
//!
//! A proposal is forwarded once, as it arrives (the plant holds it until the next), with the
//! header time of the proposal; a change of source forwards the new source's newest proposal at
//! once. With the deadlines above, a killed or stopped NMPC is replaced within
//! `nmpc_deadline_s` + one helm cycle of its last proposal: 1.1 s, inside the 1.5 s required.
//!
//! [`Helm`] is the logic (no IPC, time passed in); [`ports`] ties it to the bus. In lockstep the
//! helm handles tick k after the proposers have acknowledged k, so the plant applies at tick k
//! the proposal computed from tick k, as it did when the NMPC published the command itself.

pub mod ports;

use fairway_model::mrc::MinimumRisk;
use fairway_model::params::VesselParams;
use fairway_scenario::{convert, Scenario};
use fairway_types::validate::Validate;
use fairway_types::{
    ControlCommand, ControllerKind, HelmDecision, HelmReason, HelmSource, SampleHeader,
    VesselStateSample, AGE_NEVER_NS,
};

/// `ControlCommand::status` of an NMPC proposal that is a fresh solution (any other status is
/// a failed solve: the shifted previous plan).
pub const NMPC_STATUS_SOLUTION: u32 = 0;

/// The thresholds of the rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmPolicy {
    /// The run has an NMPC (false: the baseline is the controller).
    pub nmpc_configured: bool,
    /// NMPC proposal deadline \[ns\].
    pub nmpc_deadline_ns: u64,
    /// Baseline proposal deadline \[ns\].
    pub baseline_deadline_ns: u64,
    /// Failed NMPC solves in a row that hand over to the baseline (>= 1).
    pub failures_to_fallback: u32,
    /// Valid NMPC solves in a row that take back (>= 1).
    pub successes_to_recover: u32,
    /// Period of the decisions (and of minimum-risk commands) \[ns\].
    pub decision_period_ns: u64,
}

impl HelmPolicy {
    /// The policy of `scenario`.
    pub fn of(scenario: &Scenario, nmpc_configured: bool) -> Self {
        let ns = |s: f64| (s * 1e9).round() as u64;
        Self {
            nmpc_configured,
            nmpc_deadline_ns: ns(scenario.helm.nmpc_deadline_s),
            baseline_deadline_ns: ns(scenario.helm.baseline_deadline_s),
            failures_to_fallback: scenario.nmpc.failures_to_fallback.max(1),
            successes_to_recover: scenario.nmpc.successes_to_recover.max(1),
            decision_period_ns: ns(1.0 / scenario.helm.rate_hz),
        }
    }
}

/// A proposal as received.
#[derive(Debug, Clone, Copy)]
struct Proposal {
    header: SampleHeader,
    command: ControlCommand,
    forwarded: bool,
}

/// What to publish after a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmStep {
    /// The decision, when one is due (rate, or a change).
    pub decision: Option<HelmDecision>,
    /// The command to publish now, with the header whose times it carries (the proposal's, or
    /// `None`: the minimum-risk command of this cycle, stamped with the state's).
    pub command: Option<(ControlCommand, Option<SampleHeader>)>,
}

/// Why a proposal was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// A field is non-finite or out of range (counted as a failed solve for the NMPC).
    Invalid(&'static str),
    /// Already seen (same epoch and sequence number).
    Duplicate,
}

/// The helm's state.
#[derive(Debug, Clone)]
pub struct Helm {
    policy: HelmPolicy,
    params: VesselParams,
    mrc: MinimumRisk,
    nmpc: Option<Proposal>,
    baseline: Option<Proposal>,
    nmpc_failures: u32,
    nmpc_successes: u32,
    nmpc_healthy: bool,
    source: HelmSource,
    reason: HelmReason,
    rejected_total: u32,
    stale_total: u32,
    last_decision_ns: Option<u64>,
    last_mrc_ns: Option<u64>,
    last_valid_ns: Option<u64>,
}

impl Helm {
    /// A helm with `policy`, applying `mrc` (with the baseline's gains) when nothing is valid.
    pub fn new(policy: HelmPolicy, mrc: MinimumRisk) -> Self {
        Self {
            policy,
            params: VesselParams::telemetron(),
            mrc,
            nmpc: None,
            baseline: None,
            nmpc_failures: 0,
            nmpc_successes: 0,
            // The first valid NMPC solve takes charge at once, as the NMPC did on its own.
            nmpc_healthy: true,
            source: HelmSource::Mrc,
            reason: HelmReason::NoValidCommand,
            rejected_total: 0,
            stale_total: 0,
            last_decision_ns: None,
            last_mrc_ns: None,
            last_valid_ns: None,
        }
    }

    /// The helm of `scenario` (`[helm]`, `[nmpc]` thresholds, the PID gains for the MRC).
    pub fn from_scenario(scenario: &Scenario, nmpc_configured: bool) -> Self {
        let mrc = MinimumRisk::new(
            scenario.helm.mrc(),
            convert::flsh_gains(&scenario.controller.pid),
        );
        Self::new(HelmPolicy::of(scenario, nmpc_configured), mrc)
    }

    /// The source in charge after the last cycle.
    pub fn source(&self) -> HelmSource {
        self.source
    }

    /// The reason of the last cycle.
    pub fn reason(&self) -> HelmReason {
        self.reason
    }

    /// Proposals rejected so far.
    pub fn rejected_total(&self) -> u32 {
        self.rejected_total
    }

    fn accept(
        slot: &mut Option<Proposal>,
        rejected: &mut u32,
        header: &SampleHeader,
        command: &ControlCommand,
    ) -> Result<(), Refused> {
        if let Err(e) = command.check() {
            *rejected += 1;
            return Err(Refused::Invalid(e.0));
        }
        if slot.is_some_and(|p| p.header.epoch == header.epoch && p.header.seq >= header.seq) {
            return Err(Refused::Duplicate);
        }
        *slot = Some(Proposal {
            header: *header,
            command: *command,
            forwarded: false,
        });
        Ok(())
    }

    /// A new NMPC proposal. Counts a failed or a valid solve.
    ///
    /// # Errors
    /// [`Refused`]: an invalid one is counted as a failed solve and never forwarded.
    pub fn offer_nmpc(
        &mut self,
        header: &SampleHeader,
        command: &ControlCommand,
    ) -> Result<(), Refused> {
        let accepted = Self::accept(&mut self.nmpc, &mut self.rejected_total, header, command);
        let solved = match accepted {
            Ok(()) => command.status == NMPC_STATUS_SOLUTION,
            Err(Refused::Duplicate) => return accepted,
            Err(Refused::Invalid(_)) => false,
        };
        if solved {
            self.nmpc_failures = 0;
            self.nmpc_successes = self.nmpc_successes.saturating_add(1);
            if self.nmpc_successes >= self.policy.successes_to_recover {
                self.nmpc_healthy = true;
            }
        } else {
            self.nmpc_successes = 0;
            self.nmpc_failures = self.nmpc_failures.saturating_add(1);
            if self.nmpc_failures >= self.policy.failures_to_fallback {
                self.nmpc_healthy = false;
            }
        }
        accepted
    }

    /// A new baseline proposal.
    ///
    /// # Errors
    /// [`Refused`].
    pub fn offer_baseline(
        &mut self,
        header: &SampleHeader,
        command: &ControlCommand,
    ) -> Result<(), Refused> {
        Self::accept(
            &mut self.baseline,
            &mut self.rejected_total,
            header,
            command,
        )
    }

    fn age_ns(p: Option<&Proposal>, now_ns: u64) -> u64 {
        p.map_or(AGE_NEVER_NS, |p| {
            now_ns.saturating_sub(p.header.sim_time_ns)
        })
    }

    /// One cycle at simulated time `now_ns`, with the newest own-ship state (for the
    /// minimum-risk command).
    pub fn step(&mut self, now_ns: u64, state: Option<&VesselStateSample>) -> HelmStep {
        self.mrc.start(now_ns);
        let nmpc_age = Self::age_ns(self.nmpc.as_ref(), now_ns);
        let baseline_age = Self::age_ns(self.baseline.as_ref(), now_ns);
        let nmpc_fresh = self.policy.nmpc_configured
            && self.nmpc.is_some()
            && nmpc_age <= self.policy.nmpc_deadline_ns;
        let baseline_fresh =
            self.baseline.is_some() && baseline_age <= self.policy.baseline_deadline_ns;
        if self.nmpc.is_some() && !nmpc_fresh && self.nmpc_healthy {
            // Gone silent: once it runs again it must prove itself with valid solves.
            self.nmpc_healthy = false;
            self.nmpc_successes = 0;
        }
        let (source, reason) = if nmpc_fresh && self.nmpc_healthy {
            (HelmSource::Nmpc, HelmReason::NmpcHealthy)
        } else {
            let why = if !self.policy.nmpc_configured {
                HelmReason::BaselineConfigured
            } else if !nmpc_fresh {
                HelmReason::NmpcStale
            } else if self.nmpc_failures > 0 {
                HelmReason::NmpcFailing
            } else {
                HelmReason::NmpcRecovering
            };
            if baseline_fresh {
                (HelmSource::Baseline, why)
            } else {
                (HelmSource::Mrc, HelmReason::NoValidCommand)
            }
        };
        if source != self.source && self.source != HelmSource::Mrc {
            self.stale_total += u32::from(match self.source {
                HelmSource::Nmpc => !nmpc_fresh,
                HelmSource::Baseline => !baseline_fresh,
                HelmSource::Mrc => false,
            });
        }
        let changed = (source, reason) != (self.source, self.reason);
        self.source = source;
        self.reason = reason;

        let proposal = match source {
            HelmSource::Nmpc => self.nmpc.as_mut(),
            HelmSource::Baseline => self.baseline.as_mut(),
            HelmSource::Mrc => None,
        };
        let mut command = None;
        if let Some(p) = proposal {
            if !p.forwarded || changed {
                p.forwarded = true;
                command = Some((p.command, Some(p.header)));
                self.mrc.valid_command(now_ns, p.command.heading_ref_rad);
                self.last_valid_ns = Some(now_ns);
                self.last_mrc_ns = None;
            }
        } else if let Some(s) = state.filter(|s| s.is_valid()) {
            let due = self
                .last_mrc_ns
                .is_none_or(|t| now_ns >= t + self.policy.decision_period_ns);
            if due {
                let x = convert::state_from_sample(s);
                if let Some(m) = self.mrc.command(now_ns, &x, &self.params) {
                    self.last_mrc_ns = Some(now_ns);
                    command = Some((
                        ControlCommand {
                            tau_surge_n: m.tau.surge_n,
                            tau_yaw_nm: m.tau.yaw_nm,
                            heading_ref_rad: m.heading_ref_rad,
                            surge_ref_mps: m.surge_ref_mps,
                            yaw_rate_ref_radps: 0.0,
                            source: ControllerKind::Mrc as u32,
                            status: m.phase as u32,
                        },
                        None,
                    ));
                }
            }
        }
        let decision_due = changed
            || command.is_some()
            || self
                .last_decision_ns
                .is_none_or(|t| now_ns >= t + self.policy.decision_period_ns);
        let decision = decision_due.then(|| {
            self.last_decision_ns = Some(now_ns);
            HelmDecision {
                source: source as u32,
                reason: reason as u32,
                nmpc_age_ns: nmpc_age,
                baseline_age_ns: baseline_age,
                since_valid_ns: self
                    .last_valid_ns
                    .map_or(AGE_NEVER_NS, |t| now_ns.saturating_sub(t)),
                nmpc_failures: self.nmpc_failures,
                nmpc_successes: self.nmpc_successes,
                rejected_total: self.rejected_total,
                stale_total: self.stale_total,
            }
        });
        HelmStep { decision, command }
    }
}

#[cfg(test)]
mod tests;
