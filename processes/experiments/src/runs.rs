//! Finished runs on disk: a run folder as the supervisor writes it (`summary.json`, `run.json`,
//! `scenario.toml`, `run.mcap`), read into typed records.
//!
//! The summary is the run files' [`Summary`], read through its one definition.
//!
//! A run that failed or is missing is a record too ([`RunStatus::Failed`], [`RunStatus::Missing`])
//! with the reason, so a report or a merged table shows it instead of dropping it.

pub use fairway_runfiles::summary::Summary;
use std::path::{Path, PathBuf};

/// A file of a run could not be read or parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunReadError {
    /// The file is missing or unreadable.
    #[error("{file}: cannot read: {detail}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        detail: String,
    },
    /// The file is not what was expected.
    #[error("{file}: {detail}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// What was wrong, with line and column.
        detail: String,
    },
}

/// What became of a run.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// A summary was read.
    Ok(Box<Summary>),
    /// The run folder exists but the run failed or its summary is unusable.
    Failed(String),
    /// The run was planned but its folder is missing.
    Missing,
}

/// One run: its folder, what it was meant to be, and what became of it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Run name (the folder name).
    pub name: String,
    /// The run folder.
    pub dir: PathBuf,
    /// Scenario name (from the plan, else the summary, else the folder name).
    pub scenario: String,
    /// Controller (from the plan, else the summary, else empty).
    pub controller: String,
    /// Outcome.
    pub status: RunStatus,
}

impl RunRecord {
    /// The summary, if the run produced one.
    pub fn summary(&self) -> Option<&Summary> {
        match &self.status {
            RunStatus::Ok(s) => Some(s),
            _ => None,
        }
    }

    /// A short status text for tables: `ok`, `incomplete`, `failed: ...`, `missing`.
    pub fn status_text(&self) -> String {
        match &self.status {
            RunStatus::Ok(s) if s.completed => "ok".into(),
            RunStatus::Ok(_) => "incomplete".into(),
            RunStatus::Failed(why) => format!("failed: {why}"),
            RunStatus::Missing => "missing".into(),
        }
    }
}

/// The supervisor's `run.json` outcome, when it is not `completed`.
fn run_json_failure(dir: &Path) -> Option<String> {
    let path = dir.join("run.json");
    let text = std::fs::read_to_string(&path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let outcome = v.get("outcome")?.as_str()?;
    (outcome != "completed").then(|| outcome.to_string())
}

/// The exit status a batch script recorded in `exit_code`, when it is not 0.
fn exit_code_failure(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("exit_code")).ok()?;
    let code = text.trim();
    (code != "0").then(|| format!("exit status {code}"))
}

/// Reads the run folder `dir`. `scenario` and `controller` name what was planned (empty: take
/// them from the summary).
pub fn read_run(dir: &Path, scenario: &str, controller: &str) -> RunRecord {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let status = if !dir.is_dir() {
        RunStatus::Missing
    } else {
        let failure = exit_code_failure(dir).or_else(|| run_json_failure(dir));
        match (Summary::read(&dir.join(fairway_runfiles::SUMMARY)), failure) {
            (Ok(s), None) => RunStatus::Ok(Box::new(s)),
            (Ok(_), Some(why)) => RunStatus::Failed(why),
            (Err(e), Some(why)) => RunStatus::Failed(format!("{why}; {e}")),
            (Err(e), None) => RunStatus::Failed(e.to_string()),
        }
    };
    let from_summary = |f: fn(&Summary) -> &str| match &status {
        RunStatus::Ok(s) => f(s).to_string(),
        _ => String::new(),
    };
    let scenario = if scenario.is_empty() {
        Some(from_summary(|s| &s.scenario))
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| name.clone())
    } else {
        scenario.to_string()
    };
    let controller = if controller.is_empty() {
        from_summary(|s| &s.controller)
    } else {
        controller.to_string()
    };
    RunRecord {
        name,
        dir: dir.to_path_buf(),
        scenario,
        controller,
        status,
    }
}

/// One planned run of a plan file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlannedRun {
    /// Run name (folder under the runs folder).
    pub name: String,
    /// Scenario name.
    pub scenario: String,
    /// Controller.
    pub controller: String,
}

/// Parses a plan: one run a line, `name<TAB>scenario<TAB>controller`; `#` starts a comment.
///
/// # Errors
/// [`RunReadError::Parse`] naming `file` and the line.
pub fn parse_plan(text: &str, file: &Path) -> Result<Vec<PlannedRun>, RunReadError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim_end();
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        let [name, scenario, controller] = fields[..] else {
            return Err(RunReadError::Parse {
                file: file.to_path_buf(),
                detail: format!(
                    "line {}: expected `name<TAB>scenario<TAB>controller`, found {line:?}",
                    i + 1
                ),
            });
        };
        out.push(PlannedRun {
            name: name.into(),
            scenario: scenario.into(),
            controller: controller.into(),
        });
    }
    Ok(out)
}

/// Reads every run of a plan from `runs_dir`, in plan order; missing folders become
/// [`RunStatus::Missing`].
pub fn read_planned(runs_dir: &Path, plan: &[PlannedRun]) -> Vec<RunRecord> {
    plan.iter()
        .map(|p| read_run(&runs_dir.join(&p.name), &p.scenario, &p.controller))
        .collect()
}

/// Every run folder under `roots`: a root that is itself a run folder (has `summary.json`,
/// `run.json` or `exit_code`) counts as one, else its sub-folders do, and a `runs/` sub-folder's
/// sub-folders (the layout of `scripts/batch.sh`). Sorted by name, then folder.
///
/// # Errors
/// [`RunReadError::Read`] when a root cannot be listed.
pub fn discover(roots: &[PathBuf]) -> Result<Vec<RunRecord>, RunReadError> {
    let is_run = |d: &Path| {
        ["summary.json", "run.json", "exit_code"]
            .iter()
            .any(|f| d.join(f).exists())
    };
    let mut dirs = Vec::new();
    for root in roots {
        if is_run(root) {
            dirs.push(root.clone());
            continue;
        }
        let mut stack = vec![root.clone()];
        if root.join("runs").is_dir() {
            stack.push(root.join("runs"));
        }
        for d in stack {
            let entries = std::fs::read_dir(&d).map_err(|e| RunReadError::Read {
                file: d.clone(),
                detail: e.to_string(),
            })?;
            for e in entries.flatten() {
                let p = e.path();
                if p.is_dir() && is_run(&p) {
                    dirs.push(p);
                }
            }
        }
    }
    let mut runs: Vec<RunRecord> = dirs.iter().map(|d| read_run(d, "", "")).collect();
    runs.sort_by(|a, b| a.name.cmp(&b.name).then_with(|| a.dir.cmp(&b.dir)));
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testdata::sample_summary;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fw-exp-runs-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_run_folder_reads_its_summary_through_the_contract() {
        let root = temp("summary");
        let dir = root.join("a-pid");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("summary.json"), sample_summary("a", "pid", true)).unwrap();
        let r = read_run(&dir, "", "");
        let s = r.summary().expect("a summary");
        assert!(s.collision);
        assert_eq!(s.targets[0].cpa_m, Some(120.0));
        assert_eq!(s.nmpc.unwrap().solve_ms.p99, 1.3);
        assert_eq!(s.grounded, None);
        assert_eq!((r.scenario.as_str(), r.controller.as_str()), ("a", "pid"));
        let _ = std::fs::remove_dir_all(root);
    }

    #[test]
    fn failed_and_missing_runs_are_records_with_reasons() {
        let root = temp("status");
        let ok = root.join("a-pid");
        std::fs::create_dir_all(&ok).unwrap();
        std::fs::write(ok.join("summary.json"), sample_summary("a", "pid", false)).unwrap();
        let failed = root.join("b-nmpc");
        std::fs::create_dir_all(&failed).unwrap();
        std::fs::write(failed.join("exit_code"), "1\n").unwrap();
        let broken = root.join("c-nmpc");
        std::fs::create_dir_all(&broken).unwrap();
        std::fs::write(broken.join("summary.json"), "not json").unwrap();

        let runs = discover(std::slice::from_ref(&root)).unwrap();
        let names: Vec<_> = runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["a-pid", "b-nmpc", "c-nmpc"]);
        assert_eq!(runs[0].status_text(), "ok");
        assert_eq!(runs[0].controller, "pid");
        assert!(runs[1].status_text().contains("exit status 1"));
        assert!(runs[1].status_text().contains("summary.json"));
        assert!(runs[2].status_text().contains("c-nmpc/summary.json"));

        let plan = parse_plan("# c\nd-pid\td\tpid\n", Path::new("plan.tsv")).unwrap();
        let planned = read_planned(&root, &plan);
        assert_eq!(planned[0].status, RunStatus::Missing);
        assert_eq!(planned[0].scenario, "d");
        assert!(parse_plan("only-one-field\n", Path::new("plan.tsv"))
            .unwrap_err()
            .to_string()
            .contains("plan.tsv: line 1"));
        let _ = std::fs::remove_dir_all(root);
    }
}
