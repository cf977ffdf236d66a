//! `[[faults]]` and `[supervision]`: faults the supervisor injects at simulated times, and how it
//! restarts what fails.
//!
//! ```toml
//! [[faults]]
//! at_s = 20.0            # simulated time of the fault
//! process = "guidance"   # tracking, guidance, observer, nmpc, baseline or recorder
//! kind = "kill"          # kill | stop (duration_s) | crash_loop | stall_solve (nmpc, duration_s)
//!
//! [supervision]
//! hung_after_s = 5.0     # simulated seconds a stopped or silent process may lag before a restart
//! give_up_crashes = 3    # crashes ...
//! give_up_window_s = 60.0 # ... within this many simulated seconds: no more restarts (degraded)
//!
//! [supervision.restart.guidance]   # per role; a role not listed gets the defaults below
//! enabled = true
//! backoff_s = 0.5        # first restart this long after the crash (simulated s)
//! backoff_factor = 2.0   # each further crash in the window multiplies it
//! max_backoff_s = 8.0
//! ```
//!
//! Every time here is simulated, so a fault run in lockstep is reproducible. The recorder is not
//! restarted by default: a second recorder would start a second log.

use crate::check::{InvalidValue, Range};
use fairway_types::ProcessRole;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a fault does to its process.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// SIGKILL once.
    Kill,
    /// SIGSTOP for `duration_s`, then SIGCONT (a hung process).
    Stop,
    /// SIGKILL now and again each time it has been restarted, until the supervisor gives up.
    CrashLoop,
    /// NMPC only: its solves take `duration_s` longer (simulated time in lockstep).
    StallSolve,
}

impl FaultKind {
    /// The name in the file and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Kill => "kill",
            Self::Stop => "stop",
            Self::CrashLoop => "crash_loop",
            Self::StallSolve => "stall_solve",
        }
    }

    /// Parses [`FaultKind::as_str`].
    pub fn parse(s: &str) -> Option<Self> {
        [Self::Kill, Self::Stop, Self::CrashLoop, Self::StallSolve]
            .into_iter()
            .find(|k| k.as_str() == s)
    }

    /// Whether the kind lasts (`duration_s` required) or is instant (`duration_s` refused).
    pub fn has_duration(self) -> bool {
        matches!(self, Self::Stop | Self::StallSolve)
    }
}

/// Processes a fault may hit: all but the plant (the simulated world) and the supervisor.
pub const FAULT_PROCESSES: [ProcessRole; 7] = [
    ProcessRole::Tracking,
    ProcessRole::Guidance,
    ProcessRole::Observer,
    ProcessRole::Nmpc,
    ProcessRole::Baseline,
    ProcessRole::Helm,
    ProcessRole::Recorder,
];

/// Looks a fault-able process up by name.
pub fn fault_process(name: &str) -> Option<ProcessRole> {
    FAULT_PROCESSES.into_iter().find(|r| r.name() == name)
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultConfig {
    /// Simulated time of the fault \[s\].
    pub at_s: f64,
    /// The process it hits (a name of [`FAULT_PROCESSES`]).
    pub process: String,
    /// What it does.
    pub kind: FaultKind,
    /// How long a `stop` or `stall_solve` lasts \[s, simulated\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

impl FaultConfig {
    /// Parses the command-line form `process:kind:at_s[:duration_s]`.
    ///
    /// # Errors
    /// A message naming the part that is wrong (the caller adds `--fault`).
    pub fn parse_spec(spec: &str) -> Result<Self, String> {
        let parts: Vec<&str> = spec.split(':').collect();
        if !(3..=4).contains(&parts.len()) {
            return Err(format!(
                "expected process:kind:at_s[:duration_s], found {spec:?}"
            ));
        }
        let kind = FaultKind::parse(parts[1]).ok_or_else(|| {
            format!(
                "kind {:?}: expected kill, stop, crash_loop or stall_solve",
                parts[1]
            )
        })?;
        let number = |what: &str, s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("{what} {s:?}: expected a number of seconds"))
        };
        Ok(Self {
            at_s: number("at_s", parts[2])?,
            process: parts[0].to_string(),
            kind,
            duration_s: parts.get(3).map(|d| number("duration_s", d)).transpose()?,
        })
    }

    /// The process, once validated.
    pub fn role(&self) -> Option<ProcessRole> {
        fault_process(&self.process)
    }

    /// Checks one fault of a scenario of `duration_s`; keys relative to the entry.
    ///
    /// # Errors
    /// [`InvalidValue`]: `at_s` in \[0, duration_s\), `process` one of [`FAULT_PROCESSES`],
    /// `duration_s` in (0, 600\] exactly for `stop` and `stall_solve`, `stall_solve` only on the
    /// NMPC.
    pub fn validate(&self, scenario_duration_s: f64) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .below(scenario_duration_s)
            .check("at_s", self.at_s)
            .map_err(|e| e.because("within the scenario's duration_s"))?;
        let Some(role) = self.role() else {
            let names: Vec<_> = FAULT_PROCESSES.iter().map(|r| r.name()).collect();
            return Err(InvalidValue::new(
                "process",
                format!("one of {}", names.join(", ")),
                format!("{:?}", self.process),
            ));
        };
        if self.kind == FaultKind::StallSolve && role != ProcessRole::Nmpc {
            return Err(InvalidValue::new(
                "process",
                "\"nmpc\" (only the NMPC solves)",
                format!("{:?}", self.process),
            ));
        }
        match (self.kind.has_duration(), self.duration_s) {
            (true, Some(d)) => Range::above(0.0).at_most(600.0).check("duration_s", d),
            (true, None) => Err(InvalidValue::new(
                "duration_s",
                format!("a duration for kind {}", self.kind.as_str()),
                "nothing",
            )),
            (false, Some(d)) => Err(InvalidValue::new(
                "duration_s",
                format!("no duration for kind {}", self.kind.as_str()),
                d,
            )),
            (false, None) => Ok(()),
        }
    }

    /// Checks a list; keys `[i].key`.
    ///
    /// # Errors
    /// The first [`InvalidValue`].
    pub fn validate_list(list: &[Self], scenario_duration_s: f64) -> Result<(), InvalidValue> {
        for (i, f) in list.iter().enumerate() {
            f.validate(scenario_duration_s)
                .map_err(|e| e.under(&format!("[{i}]")))?;
        }
        Ok(())
    }
}

/// How the supervisor restarts one role (`[supervision.restart.<role>]`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RestartPolicy {
    /// Restart at all (default true; false for the recorder).
    pub enabled: bool,
    /// Delay of the first restart after a crash \[s, simulated\] (default 0.5).
    pub backoff_s: f64,
    /// Factor per further crash within the give-up window (default 2).
    pub backoff_factor: f64,
    /// Longest delay \[s, simulated\] (default 8).
    pub max_backoff_s: f64,
}

impl Default for RestartPolicy {
    fn default() -> Self {
        Self {
            enabled: true,
            backoff_s: 0.5,
            backoff_factor: 2.0,
            max_backoff_s: 8.0,
        }
    }
}

impl RestartPolicy {
    /// The delay before the restart that follows crash number `n` (1 = first) of the window.
    pub fn backoff_after(&self, n: u32) -> f64 {
        let exp = n.saturating_sub(1).min(30) as i32;
        (self.backoff_s * self.backoff_factor.powi(exp)).min(self.max_backoff_s)
    }

    /// Checks ranges.
    ///
    /// # Errors
    /// [`InvalidValue`]: `backoff_s` in \[0, 60\], `backoff_factor` in \[1, 10\], `max_backoff_s`
    /// in \[backoff_s, 600\].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(0.0)
            .at_most(60.0)
            .check("backoff_s", self.backoff_s)?;
        Range::at_least(1.0)
            .at_most(10.0)
            .check("backoff_factor", self.backoff_factor)?;
        Range::at_least(self.backoff_s)
            .at_most(600.0)
            .check("max_backoff_s", self.max_backoff_s)
            .map_err(|e| e.because("at least backoff_s"))
    }
}

/// `[supervision]`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisionConfig {
    /// A process stopped or silent this long (simulated s) is hung: killed and restarted
    /// (default 5).
    pub hung_after_s: f64,
    /// Crashes within `give_up_window_s` after which a role is no longer restarted (default 3).
    pub give_up_crashes: u32,
    /// The give-up window \[s, simulated\] (default 60).
    pub give_up_window_s: f64,
    /// Per-role policies, by process name; roles not listed get [`SupervisionConfig::policy`]'s
    /// default.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub restart: BTreeMap<String, RestartPolicy>,
}

impl Default for SupervisionConfig {
    fn default() -> Self {
        Self {
            hung_after_s: 5.0,
            give_up_crashes: 3,
            give_up_window_s: 60.0,
            restart: BTreeMap::new(),
        }
    }
}

impl SupervisionConfig {
    /// The restart policy of `role`: its entry, else the default (disabled for the recorder).
    pub fn policy(&self, role: ProcessRole) -> RestartPolicy {
        self.restart
            .get(role.name())
            .copied()
            .unwrap_or(RestartPolicy {
                enabled: role != ProcessRole::Recorder,
                ..RestartPolicy::default()
            })
    }

    /// Checks ranges and role names; keys relative to `[supervision]`.
    ///
    /// # Errors
    /// [`InvalidValue`]: `hung_after_s` in \[0.1, 600\], `give_up_crashes` in \[1, 100\],
    /// `give_up_window_s` in (0, 3600\], `restart` keys in [`FAULT_PROCESSES`].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(0.1)
            .at_most(600.0)
            .check("hung_after_s", self.hung_after_s)?;
        Range::at_least(1_u32)
            .at_most(100)
            .check("give_up_crashes", self.give_up_crashes)?;
        Range::above(0.0)
            .at_most(3600.0)
            .check("give_up_window_s", self.give_up_window_s)?;
        for (name, policy) in &self.restart {
            if fault_process(name).is_none() {
                let names: Vec<_> = FAULT_PROCESSES.iter().map(|r| r.name()).collect();
                return Err(InvalidValue::new(
                    format!("restart.{name}"),
                    format!("a restartable process: {}", names.join(", ")),
                    format!("{name:?}"),
                ));
            }
            policy
                .validate()
                .map_err(|e| e.under(&format!("restart.{name}")))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_faults_parse_and_validate() {
        let f = FaultConfig::parse_spec("guidance:kill:20").unwrap();
        assert_eq!(
            (f.role(), f.kind, f.at_s),
            (Some(ProcessRole::Guidance), FaultKind::Kill, 20.0)
        );
        assert!(f.validate(60.0).is_ok());
        let s = FaultConfig::parse_spec("nmpc:stop:10:3").unwrap();
        assert_eq!(s.duration_s, Some(3.0));
        assert!(s.validate(60.0).is_ok());
        assert!(FaultConfig::parse_spec("nmpc:explode:1")
            .unwrap_err()
            .contains("explode"));
        assert!(FaultConfig::parse_spec("nmpc:kill").is_err());
        assert!(FaultConfig::parse_spec("nmpc:kill:soon")
            .unwrap_err()
            .contains("at_s"));
    }

    #[test]
    fn bad_faults_name_the_key() {
        let key = |spec: &str| {
            FaultConfig::parse_spec(spec)
                .unwrap()
                .validate(60.0)
                .unwrap_err()
                .key
        };
        assert_eq!(key("plant:kill:1"), "process");
        assert_eq!(key("guidance:stall_solve:1:2"), "process");
        assert_eq!(key("nmpc:stop:1"), "duration_s");
        assert_eq!(key("nmpc:kill:1:2"), "duration_s");
        assert_eq!(key("nmpc:kill:60"), "at_s");
        assert_eq!(key("nmpc:kill:-1"), "at_s");
        let list = [FaultConfig::parse_spec("nmpc:stop:1:0").unwrap()];
        assert_eq!(
            FaultConfig::validate_list(&list, 60.0).unwrap_err().key,
            "[0].duration_s"
        );
    }

    #[test]
    fn backoff_grows_to_its_cap_and_the_recorder_is_not_restarted() {
        let p = RestartPolicy::default();
        assert_eq!(
            (p.backoff_after(1), p.backoff_after(2), p.backoff_after(3)),
            (0.5, 1.0, 2.0)
        );
        assert_eq!(p.backoff_after(20), 8.0);
        let s = SupervisionConfig::default();
        assert!(!s.policy(ProcessRole::Recorder).enabled);
        assert!(s.policy(ProcessRole::Guidance).enabled);
        let mut bad = SupervisionConfig::default();
        bad.restart.insert("plant".into(), RestartPolicy::default());
        assert_eq!(bad.validate().unwrap_err().key, "restart.plant");
        bad.restart.clear();
        bad.restart.insert(
            "nmpc".into(),
            RestartPolicy {
                max_backoff_s: 0.1,
                ..RestartPolicy::default()
            },
        );
        assert_eq!(
            bad.validate().unwrap_err().key,
            "restart.nmpc.max_backoff_s"
        );
    }
}
