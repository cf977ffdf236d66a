//! Helpers for the end-to-end tests: find the release binaries, run the supervisor, read its
//! outputs (the run files through their one reader, `fairway_runfiles`).

use fairway_runfiles::log::RunLog;
use fairway_runfiles::summary::Summary;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Folder of the release binaries: `$FAIRWAY_BIN_DIR`, else the workspace's `target/release`.
///
/// # Panics
/// When the supervisor binary is missing: these tests run the real processes, so build them
/// first (`scripts/test.sh` does).
pub fn bin_dir() -> PathBuf {
    let dir = std::env::var_os("FAIRWAY_BIN_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| repo_root().join("target"))
                .join("release")
        });
    assert!(
        dir.join("fairway-supervisor").exists(),
        "no fairway-supervisor in {}: run `cargo build --release` (or scripts/test.sh) first",
        dir.display()
    );
    dir
}

/// A fresh output folder under the system temp dir.
pub fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fairway-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the supervisor with `args` and returns its output.
pub fn supervisor(args: &[&str]) -> Output {
    Command::new(bin_dir().join("fairway-supervisor"))
        .args(args)
        .arg("--quiet")
        .current_dir(repo_root())
        .output()
        .expect("cannot start fairway-supervisor")
}

/// Runs the supervisor on `scenario_file` into a fresh output folder `name` with the `extra`
/// flags and returns the folder.
///
/// # Panics
/// When the run does not exit 0 (with its stderr and where its logs are).
pub fn run_ok(name: &str, scenario_file: &str, extra: &[&str]) -> PathBuf {
    let out = out_dir(name);
    let o = out.display().to_string();
    let mut args = vec!["--scenario", scenario_file, "--out", o.as_str()];
    args.extend_from_slice(extra);
    let r = supervisor(&args);
    assert!(
        r.status.success(),
        "exit {:?}\nstderr:\n{}\nlogs: {}",
        r.status.code(),
        String::from_utf8_lossy(&r.stderr),
        out.join("logs").display()
    );
    out
}

/// The run's `summary.json`.
pub fn summary(out: &Path) -> Summary {
    Summary::read(&out.join(fairway_runfiles::SUMMARY)).unwrap_or_else(|e| panic!("{e}"))
}

/// The run's `run.mcap`.
pub fn run_log(out: &Path) -> RunLog {
    RunLog::open(&out.join(fairway_runfiles::RUN_LOG)).unwrap_or_else(|e| panic!("{e}"))
}

/// The run's `timing.mcap`.
pub fn timing_log(out: &Path) -> RunLog {
    RunLog::open(&out.join(fairway_runfiles::TIMING_LOG)).unwrap_or_else(|e| panic!("{e}"))
}

/// Reads a JSON file (the supervisor's `run.json`).
pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A scenario shipped in `config/scenarios/`.
pub fn scenario(name: &str) -> String {
    repo_root()
        .join("config/scenarios")
        .join(name)
        .display()
        .to_string()
}

pub use fairway_testdata::{shared_data, ALLOW_MISSING};

/// Whether the scripts build with GDAL here: the rule of `scripts/build-lib.sh` (pkg-config
/// finds GDAL and `FAIRWAY_GDAL` is not 0).
pub fn build_has_gdal() -> bool {
    std::env::var("FAIRWAY_GDAL").as_deref() != Ok("0")
        && Command::new("pkg-config")
            .args(["--exists", "gdal"])
            .status()
            .is_ok_and(|s| s.success())
}
