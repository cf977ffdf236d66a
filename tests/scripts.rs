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

/// `scripts/slurm/submit.sh` against a stand-in `sbatch` that records its calls: one array of
/// `--shards` tasks, then a merge that waits for the whole array; and `batch.sbatch` run as
/// task 1 of 2 runs exactly its shard.
#[test]
fn slurm_submits_one_array_and_a_merge_that_waits_for_it_and_a_task_runs_its_shard() {
    let dir = out_dir("scripts-slurm");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    for name in ["a.toml", "b.toml", "c.toml"] {
        short_scenario(&scenarios, name);
    }
    let fake = dir.join("fake-bin");
    std::fs::create_dir_all(&fake).unwrap();
    let log = dir.join("sbatch-calls.txt");
    let sbatch = fake.join("sbatch");
    std::fs::write(
        &sbatch,
        format!(
            "#!/bin/sh\necho \"$*\" >> '{}'\nn=$(wc -l < '{}')\necho \"$((n + 40));cluster\"\n",
            log.display(),
            log.display()
        ),
    )
    .unwrap();
    Command::new("chmod")
        .arg("+x")
        .arg(&sbatch)
        .status()
        .unwrap();
    let path = format!(
        "{}:{}",
        fake.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = dir.join("out");
    let submit = |args: &[&str]| {
        Command::new(repo_root().join("scripts/slurm/submit.sh"))
            .args(args)
            .env("FAIRWAY_BIN_DIR", bin_dir())
            .env("PATH", &path)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let r = submit(&[
        "scenarios",
        "--out",
        "out",
        "--shards",
        "2",
        "--",
        "--partition=p",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        stdout.contains("array job 41 (2 shards), merge job 42"),
        "{stdout}"
    );
    let calls = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(calls[0].contains("--array=0-1") && calls[0].ends_with("scripts/slurm/batch.sbatch"));
    assert!(calls[0].contains("--partition=p") && calls[1].contains("--partition=p"));
    assert!(
        calls[1].contains("--dependency=afterany:41"),
        "{}",
        calls[1]
    );
    assert!(calls[1].contains("--merge-only") && calls[1].contains(&*out.display().to_string()));

    let bad = submit(&["scenarios", "--shards", "0", "--out", "out"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    let no_out = submit(&["scenarios"]);
    assert_eq!(no_out.status.code(), Some(2), "{}", stderr(&no_out));
    assert!(stderr(&no_out).contains("--out"), "{}", stderr(&no_out));

    // task 1 of 2 runs the sorted files with index % 2 == 1: b.toml only
    let task = Command::new(repo_root().join("scripts/slurm/batch.sbatch"))
        .env("FAIRWAY_SCENARIOS", &scenarios)
        .env("FAIRWAY_OUT", &out)
        .env("FAIRWAY_BIN_DIR", bin_dir())
        .env("FAIRWAY_ROOT", repo_root())
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(task.status.success(), "{}", stderr(&task));
    let mut runs: Vec<String> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    runs.sort();
    assert_eq!(runs.len(), 1, "{runs:?}");
    assert!(runs[0].starts_with('b'), "{runs:?}");
    assert!(out.join("shard-1-of-2/summary.csv").is_file());
}

/// `bench-pipeline.sh`: `--help` answers, `--json` is one document with the figures per
/// scenario, and a run that fails stops it with the run's status and the reason on stderr.
#[test]
fn bench_pipeline_prints_json_and_fails_loudly() {
    let dir = out_dir("scripts-bench-pipeline");
    short_scenario(&dir, "short.toml");
    let help = script("bench-pipeline.sh", &dir, &["--help"]);
    assert!(help.status.success(), "{}", stderr(&help));
    assert!(String::from_utf8_lossy(&help.stdout).contains("--runs N"));

    let r = script(
        "bench-pipeline.sh",
        &dir,
        &[
            "--runs",
            "1",
            "--no-realtime",
            "--scenario",
            "short.toml",
            "--json",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let doc: serde_json::Value = serde_json::from_slice(&r.stdout).expect("one JSON document");
    let short = &doc["scenarios"]["short"];
    for key in [
        "lockstep_speedup",
        "lockstep_speedup_incl_startup",
        "pid_only_lockstep_speedup",
    ] {
        let p50 = short[key]["p50"]
            .as_f64()
            .unwrap_or_else(|| panic!("{key}: {doc}"));
        assert!(
            p50 > 0.0 && p50 <= short[key]["max"].as_f64().unwrap(),
            "{doc}"
        );
    }
    assert_eq!(short["sim_time_s"], 10.0, "{doc}");

    let text = std::fs::read_to_string(dir.join("short.toml")).unwrap();
    std::fs::write(
        dir.join("broken.toml"),
        text.replace("duration_s = 10.0", "duration_s = -1.0"),
    )
    .unwrap();
    let bad = script(
        "bench-pipeline.sh",
        &dir,
        &["--runs", "1", "--no-realtime", "--scenario", "broken.toml"],
    );
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(
        stderr(&bad).contains("run broken-full-1 failed") && stderr(&bad).contains("duration_s"),
        "{}",
        stderr(&bad)
    );
    let unknown = script("bench-pipeline.sh", &dir, &["5"]);
    assert_eq!(unknown.status.code(), Some(2), "{}", stderr(&unknown));
}
