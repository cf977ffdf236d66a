//! The bench binary runs, prints the documented JSON and writes readable dumps.

use std::process::Command;

#[test]
fn bench_prints_its_json_and_dumps_instances() {
    let dir = std::env::temp_dir().join(format!("fwnmpc-bench-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_nmpc-bench"))
        .args([
            "--horizon",
            "10",
            "--steps",
            "12",
            "--json",
            "--sqp",
            "--dump",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim().lines().count(),
        1,
        "one JSON object on one line"
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["horizon"], 10);
    assert_eq!(v["steps"], 12);
    for key in ["p50", "p99", "max"] {
        assert!(v["solve_ms"][key].as_f64().unwrap() > 0.0);
    }
    assert!(v["iterations"]["p50"].as_u64().unwrap() > 0);
    assert_eq!(v["failures"], 0);
    assert_eq!(v["baseline_literal"]["failures"], 0);
    assert_eq!(v["sqp"]["converged"], 12);

    let dump: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ocp_00003.json")).unwrap())
            .unwrap();
    assert_eq!(dump["format"], "fairway-nmpc-ocp/v1");
    assert_eq!(dump["horizon"], 10);
    assert_eq!(dump["solution"]["states"].as_array().unwrap().len(), 11);
    assert_eq!(dump["solution"]["inputs"].as_array().unwrap().len(), 10);
    assert_eq!(dump["solution"]["slacks"].as_array().unwrap().len(), 10);
    assert_eq!(dump["converged"]["status"], "Solved");
    assert_eq!(dump["model"]["mass_kg"], 3980.0);
    let _ = std::fs::remove_dir_all(&dir);
}
