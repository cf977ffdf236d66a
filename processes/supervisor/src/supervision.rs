//! What the supervisor decides about faults and restarts, on simulated time, without touching a
//! process: the run loop feeds it what happened ([`Supervision::exited`],
//! [`Supervision::restarted`], ...) and carries out the [`Action`]s it returns.
//!
//! Rules (the `[supervision]` section): a process that exits or is killed is restarted after its
//! role's backoff; after `give_up_crashes` crashes within `give_up_window_s` it is given up and
//! the run goes on degraded. A stopped process that is not running again within `hung_after_s`
//! is hung: killed, then treated as a crash.

use fairway_runfiles::summary::FaultRecord;
use fairway_scenario::faults::{FaultConfig, FaultKind, SupervisionConfig};
use fairway_types::ProcessRole;
use std::collections::BTreeMap;

/// A crash-looping process is killed again this long after each restart \[s, simulated\].
pub const CRASH_LOOP_UPTIME_S: f64 = 0.2;

/// What the run loop is to do to a process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// SIGKILL it (and SIGCONT, should it be stopped), reap it, then report
    /// [`Supervision::exited`].
    Kill(ProcessRole),
    /// SIGSTOP it; in lockstep it leaves the barrier.
    Stop(ProcessRole),
    /// SIGCONT it; in lockstep it rejoins the barrier.
    Resume(ProcessRole),
    /// Start a new instance, then report [`Supervision::restarted`].
    Restart(ProcessRole),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Life {
    Running,
    Stopped,
    Down,
    GivenUp,
}

#[derive(Debug, Clone)]
struct RoleState {
    up: Life,
    crashes: Vec<f64>,
    restart_at: Option<f64>,
    resume_at: Option<f64>,
    hung_at: Option<f64>,
    loop_kill_at: Option<f64>,
    crash_loop: bool,
    /// Index of the record the current trouble of this role belongs to.
    record: Option<usize>,
}

impl RoleState {
    fn new() -> Self {
        Self {
            up: Life::Running,
            crashes: Vec::new(),
            restart_at: None,
            resume_at: None,
            hung_at: None,
            loop_kill_at: None,
            crash_loop: false,
            record: None,
        }
    }

    fn next_s(&self) -> Option<f64> {
        [
            self.restart_at,
            self.resume_at,
            self.hung_at,
            self.loop_kill_at,
        ]
        .into_iter()
        .flatten()
        .reduce(f64::min)
    }
}

/// The supervisor's fault and restart bookkeeping for one run.
#[derive(Debug)]
pub struct Supervision {
    config: SupervisionConfig,
    faults: Vec<(FaultConfig, bool)>,
    roles: BTreeMap<ProcessRole, RoleState>,
    records: Vec<FaultRecord>,
}

fn ms(dt_s: f64) -> Option<f64> {
    Some((dt_s * 1000.0 * 1000.0).round() / 1000.0)
}

impl Supervision {
    /// Bookkeeping for the `roles` of a run with `faults` (validated) and `config`.
    pub fn new(config: SupervisionConfig, faults: &[FaultConfig], roles: &[ProcessRole]) -> Self {
        let mut faults: Vec<(FaultConfig, bool)> =
            faults.iter().cloned().map(|f| (f, false)).collect();
        faults.sort_by(|a, b| a.0.at_s.total_cmp(&b.0.at_s));
        Self {
            config,
            faults,
            roles: roles.iter().map(|r| (*r, RoleState::new())).collect(),
            records: Vec::new(),
        }
    }

    /// The earliest simulated time something is scheduled (a fault, a restart, a resume, a hung
    /// deadline), if any.
    pub fn next_due_s(&self) -> Option<f64> {
        let fault = self
            .faults
            .iter()
            .filter(|(_, fired)| !fired)
            .map(|(f, _)| f.at_s)
            .reduce(f64::min);
        self.roles
            .values()
            .filter_map(RoleState::next_s)
            .chain(fault)
            .reduce(f64::min)
    }

    fn open_record(&mut self, role: ProcessRole, t_s: f64, kind: &str) -> usize {
        self.records.push(FaultRecord {
            t_s,
            process: role.name().to_string(),
            kind: kind.to_string(),
            detected_after_ms: None,
            fallback_after_ms: None,
            restarted_after_ms: None,
            recovered_after_ms: None,
            restarts: 0,
            gave_up: false,
        });
        self.records.len() - 1
    }

    /// Everything due at or before `now_s`, in order: faults first, then hung deadlines,
    /// resumes, restarts and crash-loop kills.
    pub fn due(&mut self, now_s: f64) -> Vec<Action> {
        let mut actions = Vec::new();
        for i in 0..self.faults.len() {
            let (fault, fired) = &self.faults[i];
            if *fired || fault.at_s > now_s + 1e-9 {
                continue;
            }
            let fault = fault.clone();
            self.faults[i].1 = true;
            let Some(role) = fault.role() else { continue };
            let record = self.open_record(role, fault.at_s, fault.kind.as_str());
            let Some(state) = self.roles.get_mut(&role) else {
                tracing::warn!("fault on {}, which this run does not start", role.name());
                continue;
            };
            if fault.kind == FaultKind::StallSolve {
                // Carried out by the NMPC itself, from the scenario: recorded, nothing to do.
                continue;
            }
            if state.up != Life::Running {
                tracing::warn!(
                    "fault {} on {} at {:.2} s: not running, nothing to do",
                    fault.kind.as_str(),
                    role.name(),
                    fault.at_s
                );
                continue;
            }
            state.record = Some(record);
            match fault.kind {
                FaultKind::Kill | FaultKind::CrashLoop => {
                    state.crash_loop = fault.kind == FaultKind::CrashLoop;
                    actions.push(Action::Kill(role));
                }
                FaultKind::Stop => {
                    let d = fault.duration_s.unwrap_or(0.0);
                    state.up = Life::Stopped;
                    state.resume_at = Some(fault.at_s + d);
                    // Back within the deadline: only a pause. Otherwise it is hung.
                    if self.config.hung_after_s < d {
                        state.hung_at = Some(fault.at_s + self.config.hung_after_s);
                    }
                    actions.push(Action::Stop(role));
                }
                FaultKind::StallSolve => {}
            }
        }
        let is_due = |t: Option<f64>| t.is_some_and(|t| t <= now_s + 1e-9);
        for (role, state) in &mut self.roles {
            if is_due(state.hung_at) {
                state.hung_at = None;
                state.resume_at = None;
                if let Some(r) = state.record {
                    let rec = &mut self.records[r];
                    rec.detected_after_ms = ms(now_s - rec.t_s);
                }
                tracing::warn!(
                    "{} is hung (stopped past the deadline): killing it",
                    role.name()
                );
                actions.push(Action::Kill(*role));
            } else if is_due(state.resume_at) {
                state.resume_at = None;
                state.up = Life::Running;
                if let Some(r) = state.record.take() {
                    let rec = &mut self.records[r];
                    rec.recovered_after_ms = ms(now_s - rec.t_s);
                }
                actions.push(Action::Resume(*role));
            }
            if is_due(state.restart_at) {
                state.restart_at = None;
                actions.push(Action::Restart(*role));
            }
            if is_due(state.loop_kill_at) {
                state.loop_kill_at = None;
                if state.up == Life::Running {
                    actions.push(Action::Kill(*role));
                }
            }
        }
        actions
    }

    /// `role` has exited (or been killed) at `now_s` and been reaped. Returns the simulated time
    /// of its restart, or `None` when it is given up (the run goes on degraded).
    pub fn exited(&mut self, role: ProcessRole, now_s: f64, how: &str) -> Option<f64> {
        let window = self.config.give_up_window_s;
        let give_up_after = self.config.give_up_crashes as usize;
        let policy = self.config.policy(role);
        let record = match self.roles.get(&role).and_then(|s| s.record) {
            Some(r) => r,
            None => {
                let r = self.open_record(role, now_s, how);
                if let Some(s) = self.roles.get_mut(&role) {
                    s.record = Some(r);
                }
                r
            }
        };
        let state = self.roles.entry(role).or_insert_with(RoleState::new);
        let rec = &mut self.records[record];
        if rec.detected_after_ms.is_none() {
            rec.detected_after_ms = ms(now_s - rec.t_s);
        }
        rec.recovered_after_ms = None;
        state.up = Life::Down;
        state.resume_at = None;
        state.hung_at = None;
        state.loop_kill_at = None;
        state.crashes.push(now_s);
        state.crashes.retain(|t| now_s - t < window);
        let n = state.crashes.len();
        if !policy.enabled || n >= give_up_after {
            state.up = Life::GivenUp;
            state.crash_loop = false;
            rec.gave_up = true;
            if policy.enabled {
                tracing::error!(
                    "{}: {n} crashes within {window} s: giving up, the run goes on without it",
                    role.name()
                );
            } else {
                tracing::error!(
                    "{} is not restarted (its policy): the run goes on without it",
                    role.name()
                );
            }
            return None;
        }
        let at = now_s + policy.backoff_after(n as u32);
        tracing::warn!(
            "{} {how} at {now_s:.2} s (crash {n} within {window} s): restart at {at:.2} s",
            role.name()
        );
        state.restart_at = Some(at);
        Some(at)
    }

    /// A new instance of `role` was started at `now_s`.
    pub fn restarted(&mut self, role: ProcessRole, now_s: f64) {
        let Some(state) = self.roles.get_mut(&role) else {
            return;
        };
        state.up = Life::Running;
        if state.crash_loop {
            state.loop_kill_at = Some(now_s + CRASH_LOOP_UPTIME_S);
        }
        if let Some(r) = state.record {
            let rec = &mut self.records[r];
            rec.restarted_after_ms = ms(now_s - rec.t_s);
            rec.restarts += 1;
        }
    }

    /// The new instance of `role` is at work from `now_s`: the trouble is over (a crash-looping
    /// one is not: it will crash again).
    pub fn recovered(&mut self, role: ProcessRole, now_s: f64) {
        let Some(state) = self.roles.get_mut(&role) else {
            return;
        };
        if state.crash_loop || state.up != Life::Running {
            return;
        }
        if let Some(r) = state.record.take() {
            let rec = &mut self.records[r];
            if rec.recovered_after_ms.is_none() {
                rec.recovered_after_ms = ms(now_s - rec.t_s);
            }
        }
    }

    /// Whether `role` is stopped on purpose (not to be taken for hung by its silence) or gone.
    pub fn is_out(&self, role: ProcessRole) -> bool {
        self.roles.get(&role).is_some_and(|s| s.up != Life::Running)
    }

    /// Whether `role` waits for its first cycle after a restart.
    pub fn awaits_recovery(&self, role: ProcessRole) -> bool {
        self.roles
            .get(&role)
            .is_some_and(|s| s.up == Life::Running && s.record.is_some() && !s.crash_loop)
    }

    /// A process was given up: the run is degraded.
    pub fn degraded(&self) -> bool {
        self.roles.values().any(|s| s.up == Life::GivenUp)
    }

    /// The records for `summary.json`, in the order the faults happened.
    pub fn records(&self) -> &[FaultRecord] {
        &self.records
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn supervision(faults: &[&str]) -> Supervision {
        let faults: Vec<_> = faults
            .iter()
            .map(|f| FaultConfig::parse_spec(f).unwrap())
            .collect();
        Supervision::new(
            SupervisionConfig::default(),
            &faults,
            &[
                ProcessRole::Guidance,
                ProcessRole::Nmpc,
                ProcessRole::Recorder,
            ],
        )
    }

    #[test]
    fn a_kill_is_restarted_after_the_backoff() {
        let mut s = supervision(&["guidance:kill:10"]);
        assert_eq!(s.next_due_s(), Some(10.0));
        assert!(s.due(9.98).is_empty());
        assert_eq!(s.due(10.0), vec![Action::Kill(ProcessRole::Guidance)]);
        assert_eq!(s.exited(ProcessRole::Guidance, 10.0, "killed"), Some(10.5));
        assert_eq!(s.next_due_s(), Some(10.5));
        assert_eq!(s.due(10.5), vec![Action::Restart(ProcessRole::Guidance)]);
        s.restarted(ProcessRole::Guidance, 10.5);
        assert!(s.awaits_recovery(ProcessRole::Guidance));
        s.recovered(ProcessRole::Guidance, 10.52);
        let r = &s.records()[0];
        assert_eq!(
            (
                r.detected_after_ms,
                r.restarted_after_ms,
                r.recovered_after_ms,
                r.restarts
            ),
            (Some(0.0), Some(500.0), Some(520.0), 1)
        );
        assert!(!r.gave_up && !s.degraded());
        assert_eq!(s.next_due_s(), None);
    }

    #[test]
    fn a_crash_loop_is_given_up_after_three_crashes() {
        let mut s = supervision(&["nmpc:crash_loop:5"]);
        let mut now = 5.0;
        assert_eq!(s.due(now), vec![Action::Kill(ProcessRole::Nmpc)]);
        let mut restarts = 0;
        while let Some(at) = s.exited(ProcessRole::Nmpc, now, "killed") {
            now = at;
            assert_eq!(s.due(now), vec![Action::Restart(ProcessRole::Nmpc)]);
            s.restarted(ProcessRole::Nmpc, now);
            restarts += 1;
            s.recovered(ProcessRole::Nmpc, now + 0.02);
            now = s.next_due_s().unwrap();
            assert_eq!(s.due(now), vec![Action::Kill(ProcessRole::Nmpc)]);
        }
        assert_eq!(restarts, 2, "crashes 1 and 2 restarted, 3 given up");
        let r = &s.records()[0];
        assert!(r.gave_up && r.recovered_after_ms.is_none(), "{r:?}");
        assert_eq!(r.restarts, 2);
        assert!(s.degraded());
        assert_eq!(s.next_due_s(), None);
    }

    #[test]
    fn a_short_stop_resumes_and_a_long_one_is_hung() {
        let mut s = supervision(&["guidance:stop:10:3", "nmpc:stop:20:8"]);
        assert_eq!(s.due(10.0), vec![Action::Stop(ProcessRole::Guidance)]);
        assert!(s.is_out(ProcessRole::Guidance));
        assert_eq!(
            s.next_due_s(),
            Some(13.0),
            "resumes before the 5 s deadline"
        );
        assert_eq!(s.due(13.0), vec![Action::Resume(ProcessRole::Guidance)]);
        assert_eq!(s.records()[0].recovered_after_ms, Some(3000.0));
        assert_eq!(s.records()[0].detected_after_ms, None, "a pause, not hung");
        assert_eq!(s.due(20.0), vec![Action::Stop(ProcessRole::Nmpc)]);
        assert_eq!(s.next_due_s(), Some(25.0));
        assert_eq!(s.due(25.0), vec![Action::Kill(ProcessRole::Nmpc)]);
        assert_eq!(s.exited(ProcessRole::Nmpc, 25.0, "killed"), Some(25.5));
        assert_eq!(s.records()[1].detected_after_ms, Some(5000.0));
    }

    #[test]
    fn an_unplanned_crash_gets_its_own_record_and_the_recorder_is_not_restarted() {
        let mut s = supervision(&[]);
        assert_eq!(
            s.exited(ProcessRole::Recorder, 7.0, "exited with status 101"),
            None
        );
        let r = &s.records()[0];
        assert_eq!((r.t_s, r.process.as_str()), (7.0, "recorder"));
        assert!(r.gave_up && s.degraded());
    }
}
