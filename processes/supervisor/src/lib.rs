//! The supervisor: owns the processes of one run.
//!
//! It resolves the scenario (file plus command-line overrides) into `DIR/scenario.toml`, picks
//! a fresh iceoryx2 prefix so the run shares nothing with any other, starts every process with
//! its stderr in `DIR/logs/<name>.log`, shows simulated time while they run, and stops them:
//! when the plant ends the scenario, when one of them fails, or on Ctrl-C. Afterwards it removes
//! what dead nodes left in shared memory and checks that no file of the run's prefix remains.
//!
//! The plan ([`RunPlan`]) is plain data, built without side effects, so tests check which
//! processes a scenario needs without starting any. A run goes [`resolve_scenario`] (bad input:
//! exit 2), [`plan`] and [`prepare_out_dir`], then [`supervise`] with its [`monitor`], which
//! returns the [`RunRecord`] written to `run.json` and the exit code; `src/main.rs` only parses
//! the command line and prints.

pub mod monitor;
pub mod progress;
pub mod run;
pub mod supervision;

use fairway_runfiles::summary::{FaultRecord, Summary};
use fairway_scenario::{ControllerName, Overrides, Scenario, ScenarioError};
use fairway_transport::cli::EXIT_FAILURE;
use fairway_transport::lockstep::LockstepHolder;
use fairway_transport::Bus;
use fairway_types::ProcessRole;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One process to start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcessSpec {
    /// Its role (and binary `fairway-<role>`).
    pub role: ProcessRole,
    /// Arguments after the binary.
    pub args: Vec<String>,
}

/// Everything needed to start a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    /// The run's iceoryx2 prefix.
    pub prefix: String,
    /// Output folder.
    pub out_dir: PathBuf,
    /// The resolved scenario file every process reads.
    pub scenario_file: PathBuf,
    /// Processes, in start order.
    pub processes: Vec<ProcessSpec>,
}

/// A fresh prefix: unique per supervisor process and start time.
pub fn fresh_prefix() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!("fw{}x{:x}_", std::process::id(), nanos)
}

/// The processes a scenario needs, with their arguments.
pub fn plan(scenario: &Scenario, out_dir: &Path, prefix: &str) -> RunPlan {
    let scenario_file = out_dir.join("scenario.toml");
    let common = || -> Vec<String> {
        vec![
            "--scenario".into(),
            scenario_file.display().to_string(),
            "--prefix".into(),
            prefix.into(),
            "--out".into(),
            out_dir.display().to_string(),
        ]
    };
    let spec = |role: ProcessRole, extra: &[&str]| {
        let mut args = common();
        args.extend(extra.iter().map(|s| s.to_string()));
        ProcessSpec { role, args }
    };
    let mut processes = vec![spec(ProcessRole::Recorder, &[])];
    match scenario.controller.kind {
        ControllerName::Pid => {
            // The paper's baseline: its own LOS, no potential fields; the helm forwards it.
            processes.push(spec(ProcessRole::Baseline, &[]));
            processes.push(spec(ProcessRole::Helm, &["--no-nmpc"]));
        }
        kind @ (ControllerName::Nmpc | ControllerName::NmpcNoObserver) => {
            // The observer runs for both (its estimate is logged and scored); only `nmpc` uses it.
            // Tracking turns the plant's radar and AIS into the tracks (and the chart into the
            // grounding points) guidance acts on. The NMPC and the baseline both propose; the
            // helm alone commands.
            processes.push(spec(ProcessRole::Tracking, &[]));
            processes.push(spec(ProcessRole::Guidance, &[]));
            processes.push(spec(ProcessRole::Observer, &[]));
            processes.push(spec(ProcessRole::Baseline, &["--follow-guidance"]));
            let nmpc: &[&str] = if kind == ControllerName::NmpcNoObserver {
                &["--no-observer"]
            } else {
                &[]
            };
            processes.push(spec(ProcessRole::Nmpc, nmpc));
            processes.push(spec(ProcessRole::Helm, &[]));
        }
    }
    // Every consumer of plant ticks takes part in lockstep; the supervisor holds the clock for
    // faults and restarts.
    let participants = processes
        .iter()
        .map(|p| p.role.name())
        .chain([ProcessRole::Supervisor.name()])
        .collect::<Vec<_>>()
        .join(",");
    processes.push(spec(ProcessRole::Plant, &["--participants", &participants]));
    RunPlan {
        prefix: prefix.into(),
        out_dir: out_dir.to_path_buf(),
        scenario_file,
        processes,
    }
}

/// Exit code after Ctrl-C or SIGTERM (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: i32 = 130;

/// The scenario of a run: `file` loaded, the command-line `overrides` applied, and validated
/// again (an override may be out of range).
///
/// # Errors
/// [`ScenarioError`] naming the file and the key: bad input, exit 2.
pub fn resolve_scenario(file: &Path, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
    let mut scenario = Scenario::load(file)?;
    scenario.apply(overrides);
    scenario.validate(file)?;
    Ok(scenario)
}

/// What `--check` found in a valid scenario (its one line of output).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// Targets in the scenario.
    pub targets: usize,
    /// Grounding hazards of the chart, when the scenario names one.
    pub chart_hazards: Option<usize>,
}

/// `--check`: everything a run checks before its processes start, without starting them: the
/// scenario ([`resolve_scenario`], done by the caller) and its chart, read and turned into
/// hazards as the tracking process does (so an unreadable chart fails here too).
///
/// # Errors
/// [`fairway_charts::ChartLoadError`] naming the file and layer, as tracking reports it.
pub fn check_scenario(scenario: &Scenario) -> Result<CheckReport, fairway_charts::ChartLoadError> {
    let hazards = fairway_scenario::convert::chart_hazards(scenario)?;
    Ok(CheckReport {
        targets: scenario.targets.len(),
        chart_hazards: hazards.map(|h| {
            let n = h.stats();
            n.areas + n.lines + n.points
        }),
    })
}

/// The output folder, absolute: `out`, or `out/<scenario name>` under the working directory.
pub fn out_dir_for(scenario: &Scenario, out: Option<&Path>) -> PathBuf {
    let dir = out.map_or_else(
        || PathBuf::from("out").join(&scenario.name),
        Path::to_path_buf,
    );
    std::path::absolute(&dir).unwrap_or(dir)
}

/// What the supervisor records of a run in `DIR/run.json`.
#[derive(Debug)]
pub struct RunRecord {
    /// The run's iceoryx2 prefix.
    pub prefix: String,
    /// How it ended, or why it could not start.
    pub outcome: Result<RunOutcome, SupervisorError>,
    /// Wall time from the start of the first process to the end of the clean-up \[s\].
    pub wall_time_s: f64,
    /// Shared-memory files of the prefix that could not be removed (0 after a clean run).
    pub shared_memory_left: usize,
    /// Faults and restarts (also in `summary.json`).
    pub faults: Vec<FaultRecord>,
    /// A process was given up and the run went on without it.
    pub degraded: bool,
}

impl RunRecord {
    /// `run.json`: prefix, outcome (`completed`, `interrupted`, `failed: why`), wall time and
    /// shared-memory files left.
    pub fn to_json(&self) -> String {
        let outcome = match &self.outcome {
            Ok(RunOutcome::Completed) => "completed".to_string(),
            Ok(RunOutcome::Interrupted) => "interrupted".to_string(),
            Ok(RunOutcome::Failed(why)) => format!("failed: {why}"),
            Err(e) => format!("failed: {e}"),
        };
        let record = serde_json::json!({
            "prefix": self.prefix,
            "outcome": outcome,
            "wall_time_s": self.wall_time_s,
            "shared_memory_left": self.shared_memory_left,
            "faults": serde_json::to_value(&self.faults).unwrap_or_default(),
            "degraded": self.degraded,
        });
        serde_json::to_string_pretty(&record).unwrap_or_default() + "\n"
    }

    /// The process exit code: 0 completed, 130 interrupted, 1 failed.
    pub fn exit_code(&self) -> i32 {
        match self.outcome {
            Ok(RunOutcome::Completed) => 0,
            Ok(RunOutcome::Interrupted) => EXIT_INTERRUPTED,
            Ok(RunOutcome::Failed(_)) | Err(_) => EXIT_FAILURE,
        }
    }

    /// The line the supervisor ends with, pointing at the outputs in `out_dir`.
    pub fn message(&self, out_dir: &Path) -> String {
        match &self.outcome {
            Ok(RunOutcome::Completed) => format!(
                "fairway: done in {:.1} s wall; summary: {}",
                self.wall_time_s,
                out_dir.join("summary.json").display()
            ),
            Ok(RunOutcome::Interrupted) => format!(
                "fairway: interrupted; partial outputs in {}",
                out_dir.display()
            ),
            Ok(RunOutcome::Failed(why)) => format!(
                "fairway: run failed: {why}; logs in {}",
                out_dir.join("logs").display()
            ),
            Err(e) => format!("fairway: {e}"),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunOutcome {
    /// The scenario ran to its end and every process exited cleanly.
    Completed,
    /// Ctrl-C / SIGTERM.
    Interrupted,
    /// A process failed or could not be started.
    Failed(String),
}

/// Errors before any process runs.
#[derive(Debug, thiserror::Error)]
pub enum SupervisorError {
    /// A binary is missing (build first).
    #[error("{0} not found: build with `cargo build --release` first")]
    MissingBinary(PathBuf),
    /// Another live run holds the output folder.
    #[error("{path} is in use by another run (supervisor pid {pid}): choose another --out or wait for it to end")]
    Busy {
        /// The folder.
        path: PathBuf,
        /// The pid written in its lock file (`?` when unreadable).
        pid: String,
    },
    /// Output folder problems.
    #[error("cannot prepare {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// The output folder's lock: held (an `flock` on `DIR/.lock`) for as long as the run lives, so a
/// second run with the same `--out` is refused instead of mixing its files in. The kernel drops
/// it when the supervisor dies, however it dies.
#[derive(Debug)]
pub struct OutDirLock {
    _file: File,
}

/// Takes `dir`'s lock.
///
/// # Errors
/// [`SupervisorError::Busy`] when a live run holds it, [`SupervisorError::Io`].
pub fn lock_out_dir(dir: &Path) -> Result<OutDirLock, SupervisorError> {
    use std::io::{Read, Seek, Write};
    use std::os::fd::AsRawFd;
    let path = dir.join(".lock");
    let io = |source| SupervisorError::Io {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io)?;
    // SAFETY: flock on a descriptor we own; it is released when the file is closed.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
        let mut pid = String::new();
        let _ = file.read_to_string(&mut pid);
        let pid = if pid.trim().is_empty() {
            "?".into()
        } else {
            pid.trim().to_string()
        };
        return Err(SupervisorError::Busy {
            path: dir.to_path_buf(),
            pid,
        });
    }
    file.set_len(0).map_err(io)?;
    file.rewind().map_err(io)?;
    writeln!(file, "{}", std::process::id()).map_err(io)?;
    Ok(OutDirLock { _file: file })
}

/// Locks the output folder, then writes the resolved scenario and the log folder.
///
/// # Errors
/// [`SupervisorError::Busy`], [`SupervisorError::Io`].
pub fn prepare_out_dir(plan: &RunPlan, scenario: &Scenario) -> Result<OutDirLock, SupervisorError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SupervisorError::Io { path, source }
    };
    let lock = lock_out_dir(&plan.out_dir)?;
    let logs = plan.out_dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(io(&logs))?;
    // Outputs of an earlier run in the same folder must not pass for this run's.
    for stale in fairway_runfiles::RECORDER_OUTPUTS {
        let _ = std::fs::remove_file(plan.out_dir.join(stale));
    }
    std::fs::write(&plan.scenario_file, scenario.to_toml()).map_err(io(&plan.scenario_file))?;
    Ok(lock)
}

/// Runs a prepared `plan` of `scenario` with the binaries of `bin_dir`: starts the processes,
/// shows progress (unless `progress` is false), carries out faults and restarts until the run
/// ends, removes what it left in shared memory, adds the faults to `summary.json` and writes
/// `run.json` (a failure to write either is logged).
pub fn supervise(
    plan: &RunPlan,
    scenario: &Scenario,
    bin_dir: &Path,
    progress: bool,
    stop: &AtomicBool,
) -> RunRecord {
    let started = Instant::now();
    let ran = {
        // The supervisor's own node lives only while the run does, so clean-up can check that
        // nothing of the prefix is left.
        let bus = Bus::new(ProcessRole::Supervisor, &plan.prefix);
        let mut monitor = monitor::Monitor::new(&bus, scenario.duration_s, progress);
        let holder = bus
            .as_ref()
            .ok()
            .and_then(|b| match LockstepHolder::new(b) {
                Ok(h) => Some(h),
                Err(e) => {
                    tracing::error!("cannot hold the lockstep clock (no faults, no restarts): {e}");
                    None
                }
            });
        let result = run::execute(plan, scenario, bin_dir, stop, &mut monitor, holder);
        monitor.finish();
        result
    };
    let left = clean_shared_memory(&plan.prefix);
    if !left.is_empty() {
        tracing::error!("could not remove {left:?}");
    }
    let (outcome, faults, degraded) = match ran {
        Ok(r) => (Ok(r.outcome), r.faults, r.degraded),
        Err(e) => (Err(e), Vec::new(), false),
    };
    if !faults.is_empty() {
        add_faults_to_summary(&plan.out_dir, &faults, degraded);
    }
    let record = RunRecord {
        prefix: plan.prefix.clone(),
        outcome,
        wall_time_s: started.elapsed().as_secs_f64(),
        shared_memory_left: left.len(),
        faults,
        degraded,
    };
    if let Err(e) = std::fs::write(plan.out_dir.join("run.json"), record.to_json()) {
        tracing::warn!("cannot write run.json: {e}");
    }
    record
}

/// Adds `faults` and `degraded` to the recorder's `summary.json` (the recorder cannot know what
/// the supervisor did), with each fault's `fallback_after_ms` from the helm's decisions in the
/// log. `degraded` stays true when the recorder found the run degraded already. A missing
/// summary (the recorder died) is logged: the faults are still in `run.json` and the log.
fn add_faults_to_summary(out_dir: &Path, faults: &[FaultRecord], degraded: bool) {
    let path = out_dir.join(fairway_runfiles::SUMMARY);
    let decisions = helm_sources(&out_dir.join(fairway_runfiles::RUN_LOG));
    match Summary::read(&path) {
        Ok(mut s) => {
            let mut faults = faults.to_vec();
            for f in &mut faults {
                f.fallback_after_ms = fallback_after_ms(&decisions, f.t_s);
            }
            s.faults = Some(faults);
            s.degraded = Some(degraded || s.degraded == Some(true));
            if let Err(e) = s.write(&path) {
                tracing::error!("cannot add the faults to the summary: {e}");
            }
        }
        Err(e) => tracing::error!("no summary to add the faults to: {e}"),
    }
}

/// The helm's decisions in the log, as (simulated time \[s\], source); empty without any (a PID
/// run without a helm, or a log that cannot be read, which is logged).
fn helm_sources(run_log: &Path) -> Vec<(f64, u32)> {
    let records = fairway_runfiles::log::RunLog::open(run_log).and_then(|log| {
        let topic = format!("/{}", fairway_types::services::HELM_DECISION.name);
        log.records::<fairway_types::HelmDecision>(&topic)
    });
    match records {
        Ok(r) => r
            .into_iter()
            .map(|r| (r.header.sim_time_s, r.data.source))
            .collect(),
        Err(e) => {
            tracing::warn!("no helm decisions for the faults' fallback times: {e}");
            Vec::new()
        }
    }
}

/// Simulated milliseconds from a fault at `t_s` to the first decision whose source differs from
/// the one in charge at the fault; `None` when the source never changed.
fn fallback_after_ms(decisions: &[(f64, u32)], t_s: f64) -> Option<f64> {
    let before = decisions.iter().rev().find(|(t, _)| *t <= t_s)?.1;
    decisions
        .iter()
        .find(|(t, s)| *t > t_s && *s != before)
        .map(|(t, _)| (t - t_s) * 1e3)
}

/// Removes what dead nodes of `prefix` left behind and any remaining file of the prefix;
/// returns the files that could not be removed (empty when the run left nothing).
pub fn clean_shared_memory(prefix: &str) -> Vec<PathBuf> {
    match fairway_transport::cleanup::remove_dead_nodes(prefix) {
        Ok(0) => {}
        Ok(n) => tracing::info!("removed the resources of {n} dead node(s)"),
        Err(e) => tracing::warn!("cannot list nodes for clean-up: {e}"),
    }
    let left = fairway_transport::cleanup::leftover_files(prefix);
    // iceoryx2 keeps one management segment per prefix for as long as the prefix is in use;
    // once the run's last node is gone it is ours to remove. Anything else is a leak.
    let unexpected = left
        .iter()
        .filter(|p| !p.to_string_lossy().ends_with(".global_mgmt"))
        .count();
    if unexpected > 0 {
        tracing::warn!(
            "{} shared-memory file(s) of this run remained, removing them: {left:?}",
            left.len()
        );
    }
    fairway_transport::cleanup::remove_files(&left)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        Scenario::parse(
            "name='t'\nduration_s=1.0\n[own_ship]\nstart={north_m=0.0,east_m=0.0}\nwaypoints=[{north_m=100.0,east_m=0.0}]\nspeed_mps=3.0\n",
            Path::new("t.toml"),
        )
        .unwrap()
    }

    fn roles(plan: &RunPlan) -> Vec<ProcessRole> {
        plan.processes.iter().map(|p| p.role).collect()
    }

    fn args_of(plan: &RunPlan, role: ProcessRole) -> &[String] {
        &plan.processes.iter().find(|p| p.role == role).unwrap().args
    }

    #[test]
    fn fallback_is_the_first_change_of_source_after_the_fault() {
        let d = [
            (9.9, 1),
            (10.0, 1),
            (10.5, 1),
            (11.2, 2),
            (12.0, 2),
            (15.0, 1),
        ];
        let ms = fallback_after_ms(&d, 10.2).unwrap();
        assert!((ms - 1000.0).abs() < 1e-6, "{ms}");
        assert_eq!(
            fallback_after_ms(&d[..3], 10.2),
            None,
            "no change, no fallback"
        );
        assert_eq!(
            fallback_after_ms(&d, 1.0),
            None,
            "no decision before the fault"
        );
    }

    #[test]
    fn pid_plan_runs_plant_baseline_helm_and_recorder_in_lockstep() {
        let mut s = scenario();
        s.controller.kind = ControllerName::Pid;
        let plan = plan(&s, Path::new("/tmp/out"), "fwtest_");
        assert_eq!(
            roles(&plan),
            vec![
                ProcessRole::Recorder,
                ProcessRole::Baseline,
                ProcessRole::Helm,
                ProcessRole::Plant
            ]
        );
        let plant = args_of(&plan, ProcessRole::Plant);
        let i = plant.iter().position(|a| a == "--participants").unwrap();
        assert_eq!(plant[i + 1], "recorder,baseline,helm,supervisor");
        assert!(args_of(&plan, ProcessRole::Helm).contains(&"--no-nmpc".to_string()));
        assert!(plan
            .processes
            .iter()
            .all(|p| p.args.contains(&"fwtest_".to_string())));
    }

    #[test]
    fn nmpc_plans_run_both_proposers_and_the_helm() {
        for (kind, no_observer) in [
            (ControllerName::Nmpc, false),
            (ControllerName::NmpcNoObserver, true),
        ] {
            let mut s = scenario();
            s.controller.kind = kind;
            let plan = plan(&s, Path::new("/tmp/out"), "fwtest_");
            assert_eq!(plan.processes.len(), 8);
            assert!(args_of(&plan, ProcessRole::Tracking).contains(&"fwtest_".to_string()));
            let nmpc = args_of(&plan, ProcessRole::Nmpc);
            assert_eq!(nmpc.contains(&"--no-observer".to_string()), no_observer);
            let baseline = args_of(&plan, ProcessRole::Baseline);
            assert!(baseline.contains(&"--follow-guidance".to_string()));
            assert!(!args_of(&plan, ProcessRole::Helm).contains(&"--no-nmpc".to_string()));
            let plant = args_of(&plan, ProcessRole::Plant);
            assert_eq!(
                plant.last().unwrap(),
                "recorder,tracking,guidance,observer,baseline,nmpc,helm,supervisor"
            );
        }
    }

    #[test]
    fn records_give_the_exit_codes_of_the_contract() {
        let record = |outcome| RunRecord {
            prefix: "fwtest_".into(),
            outcome,
            wall_time_s: 1.5,
            shared_memory_left: 0,
            faults: Vec::new(),
            degraded: false,
        };
        let out = Path::new("/tmp/out");
        let done = record(Ok(RunOutcome::Completed));
        assert_eq!(done.exit_code(), 0);
        assert!(done.message(out).contains("/tmp/out/summary.json"));
        let json: serde_json::Value = serde_json::from_str(&done.to_json()).unwrap();
        assert_eq!(json["outcome"], "completed");
        assert_eq!(json["shared_memory_left"], 0);
        assert_eq!(record(Ok(RunOutcome::Interrupted)).exit_code(), 130);
        let failed = record(Ok(RunOutcome::Failed("plant exited with status 1".into())));
        assert_eq!(failed.exit_code(), 1);
        assert!(failed.to_json().contains("failed: plant exited"));
        let missing = record(Err(SupervisorError::MissingBinary(
            "/x/fairway-plant".into(),
        )));
        assert_eq!(missing.exit_code(), 1);
    }

    #[test]
    fn overrides_are_validated_like_the_file() {
        let dir = std::env::temp_dir().join(format!("fw-sup-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("t.toml");
        std::fs::write(&file, scenario().to_toml()).unwrap();
        let s = resolve_scenario(&file, &Overrides::default()).unwrap();
        assert_eq!(out_dir_for(&s, None), std::path::absolute("out/t").unwrap());
        let slow = Overrides {
            time_scale: Some(1e-9),
            ..Default::default()
        };
        let e = resolve_scenario(&file, &slow).unwrap_err().to_string();
        assert!(e.contains("clock.time_scale"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn prefixes_are_unique_and_valid() {
        let a = fresh_prefix();
        std::thread::sleep(std::time::Duration::from_millis(1));
        let b = fresh_prefix();
        assert_ne!(a, b);
        assert!(fairway_transport::config_for_prefix(&a).is_ok());
    }
}
