//! `fairway-supervisor --check`: a scenario checked without running it, with a run's exit
//! code and message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn supervisor(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway-supervisor"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("fairway-supervisor runs")
}

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../config/scenarios")
}

#[test]
fn a_valid_scenario_and_its_chart_check_ok_without_a_run_folder() {
    let dir = std::env::temp_dir().join(format!("fairway-check-ok-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = scenarios().join("archipelago.toml");
    let o = supervisor(&["--scenario", file.to_str().unwrap(), "--check"], &dir);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(out.contains(": ok (scenario archipelago"), "{out}");
    assert!(out.contains("hazards"), "the chart was read: {out}");
    assert!(!dir.join("out").exists(), "nothing was run");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_scenario_fails_the_check_as_it_fails_a_run() {
    let dir = std::env::temp_dir().join(format!("fairway-check-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(scenarios().join("smoke.toml")).unwrap();
    for (name, bad) in [
        (
            "key.toml",
            text.replace("duration_s = 40.0", "duration_s = 40.0\nspeed = 3"),
        ),
        (
            "range.toml",
            text.replace("duration_s = 40.0", "duration_s = -1.0"),
        ),
    ] {
        std::fs::write(dir.join(name), bad).unwrap();
        let check = supervisor(&["--scenario", name, "--check"], &dir);
        let run = supervisor(&["--scenario", name, "--quiet"], &dir);
        assert_eq!(check.status.code(), Some(2), "{check:?}");
        assert_eq!(run.status.code(), Some(2), "{run:?}");
        let message = String::from_utf8_lossy(&check.stderr);
        assert!(message.contains(name), "{message}");
        assert_eq!(check.stderr, run.stderr, "the same message as a run");
    }
    std::fs::remove_dir_all(&dir).ok();
}
