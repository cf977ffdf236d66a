//! End-to-end: the scripts run from another directory resolve paths against it (scenario
//! files, scenario folders, output folders, the default output folder), and `batch.sh` fails
//! with exit 2 when its scenario selection does.

use fairway_e2e::{bin_dir, json, out_dir, repo_root};
use std::path::Path;
use std::process::{Command, Output};

/// Runs `scripts/NAME` with `args` in `cwd`, on the built binaries.
fn script(name: &str, cwd: &Path, args: &[&str]) -> Output {
    Command::new(repo_root().join("scripts").join(name))
        .args(args)
        .env("FAIRWAY_BIN_DIR", bin_dir())
        .current_dir(cwd)
        .output()
        .unwrap_or_else(|e| panic!("cannot start scripts/{name}: {e}"))
}

/// The smoke scenario cut to 10 s, written to `dir/name`.
fn short_scenario(dir: &Path, name: &str) {
    let text = std::fs::read_to_string(repo_root().join("config/scenarios/smoke.toml")).unwrap();
    let text = text.replace("duration_s = 40.0", "duration_s = 10.0");
    assert!(text.contains("duration_s = 10.0"));
    std::fs::write(dir.join(name), text).unwrap();
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_all_reads_and_writes_where_it_is_called() {
    let trips = out_dir("scripts-run-all");
    short_scenario(&trips, "my.toml");
    let r = script("run-all.sh", &trips, &["--scenario", "my.toml", "--quiet"]);
    assert!(r.status.success(), "{}", stderr(&r));
    // the default output folder is out/<scenario name> in the caller's directory
    let s = json(&trips.join("out/smoke/summary.json"));
    assert_eq!(s["completed"], true, "{s}");

    let r = script(
        "run-all.sh",
        &trips,
        &["--scenario", "my.toml", "--out", "elsewhere", "--quiet"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(trips.join("elsewhere/summary.json").is_file());

    // a file that is not there is named as the caller gave it, resolved against the caller
    let r = script("run-all.sh", &trips, &["--scenario", "missing.toml"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains(&trips.join("missing.toml").display().to_string()),
        "{}",
        stderr(&r)
    );
}

#[test]
fn batch_resolves_its_folders_against_the_caller_and_fails_on_a_bad_selection() {
    let trips = out_dir("scripts-batch");
    std::fs::create_dir_all(trips.join("mc")).unwrap();
    short_scenario(&trips.join("mc"), "a.toml");
    let r = script("batch.sh", &trips, &["mc", "--jobs", "1"]);
    assert!(r.status.success(), "{}", stderr(&r));
    // default out: out/batch/<folder name> in the caller's directory
    let table = std::fs::read_to_string(trips.join("out/batch/mc/summary.csv")).unwrap();
    assert_eq!(table.lines().count(), 2, "a header and one run: {table}");

    // merge-only with relative roots and --out
    let r = script(
        "batch.sh",
        &trips,
        &["--merge-only", "out/batch/mc", "--out", "merged"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(trips.join("merged/summary.md").is_file());

    // a folder without scenarios is bad input, not an empty success
    std::fs::create_dir_all(trips.join("empty")).unwrap();
    let r = script("batch.sh", &trips, &["empty"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("no scenario files"), "{}", stderr(&r));
    assert!(!trips.join("out/batch/empty").exists());
}

#[test]
fn bench_pipeline_help_exits_0_and_a_bad_count_2() {
    let here = out_dir("scripts-bench-help");
    let r = script("bench-pipeline.sh", &here, &["--help"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(String::from_utf8_lossy(&r.stdout).contains("bench-pipeline.sh [RUNS]"));
    let r = script("bench-pipeline.sh", &here, &["many"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("RUNS"), "{}", stderr(&r));
}
