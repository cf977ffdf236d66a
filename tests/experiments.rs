//! End-to-end: `scripts/batch.sh` on generated Monte Carlo scenarios, in two shards, then the
//! merge of both shards; checks the merged CSV.

use fairway_e2e::{bin_dir, out_dir, repo_root};
use std::path::Path;
use std::process::Command;

fn batch(args: &[&str]) -> std::process::Output {
    Command::new(repo_root().join("scripts/batch.sh"))
        .args(args)
        .env("FAIRWAY_BIN_DIR", bin_dir())
        .current_dir(repo_root())
        .output()
        .expect("cannot start scripts/batch.sh")
}

fn csv(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // The generated names and statuses hold no commas or quotes, so a plain split is exact.
    text.lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn batch_runs_generated_scenarios_in_shards_and_merges_them() {
    let dir = out_dir("batch");
    let scenarios = dir.join("scenarios");
    let out = dir.join("out");
    let gen = Command::new(bin_dir().join("fairway-scenario-gen"))
        .args(["--count", "3", "--seed", "11", "--duration", "20", "--out"])
        .arg(&scenarios)
        .output()
        .expect("cannot start fairway-scenario-gen");
    assert!(
        gen.status.success(),
        "{}",
        String::from_utf8_lossy(&gen.stderr)
    );

    let (s, o) = (scenarios.to_str().unwrap(), out.to_str().unwrap());
    for shard in ["0/2", "1/2"] {
        let r = batch(&[
            s,
            "--out",
            o,
            "--jobs",
            "1",
            "--controller",
            "pid",
            "--shard",
            shard,
        ]);
        assert!(
            r.status.success(),
            "shard {shard}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    // Shard 0 of 2 took the first and third file, shard 1 the second.
    let shard0 = csv(&out.join("shard-0-of-2/summary.csv"));
    let shard1 = csv(&out.join("shard-1-of-2/summary.csv"));
    assert_eq!((shard0.len(), shard1.len()), (3, 2));
    assert!(shard0[1][0].contains("-00000-") && shard0[2][0].contains("-00002-"));
    assert!(shard1[1][0].contains("-00001-"));

    let r = batch(&["--merge-only", o]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rows = csv(&out.join("summary.csv"));
    assert_eq!(rows.len(), 4, "header and one row per scenario");
    let col = |name: &str| rows[0].iter().position(|h| h == name).unwrap();
    for row in &rows[1..] {
        assert_eq!(row.len(), rows[0].len());
        assert_eq!(row[col("status")], "ok", "{row:?}");
        assert_eq!(row[col("controller")], "pid");
        assert_eq!(row[col("sim_time_s")].parse::<f64>().unwrap(), 20.0);
        let cpa: f64 = row[col("min_cpa_m")].parse().unwrap();
        assert!(cpa.is_finite() && cpa >= 0.0);
    }
    assert!(std::fs::read_to_string(out.join("summary.md"))
        .unwrap()
        .contains("3 runs: 3 with a summary, 0 failed or missing"));

    // A run that cannot start is a row with its status, and the exit status says so.
    std::fs::write(scenarios.join("zz-broken.toml"), "name = \"zz\"\n").unwrap();
    let r = batch(&[s, "--out", o, "--jobs", "1", "--controller", "pid"]);
    assert_eq!(r.status.code(), Some(1));
    let rows = csv(&out.join("summary.csv"));
    let broken = rows
        .iter()
        .find(|r| r[0] == "zz-broken")
        .expect("no row for the broken file");
    assert!(
        broken[col("status")].starts_with("failed: exit status 2"),
        "{broken:?}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
