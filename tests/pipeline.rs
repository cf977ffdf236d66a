//! End-to-end: the real processes, started by the real supervisor, on shipped scenarios.

use fairway_e2e::{json, out_dir, scenario, supervisor};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.len() > 10_000,
        "{} is suspiciously small",
        path.display()
    );
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
}

/// Messages per topic in an MCAP file.
fn topic_counts(path: &Path) -> BTreeMap<String, usize> {
    let bytes = std::fs::read(path).unwrap();
    let mut counts = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        *counts.entry(m.unwrap().channel.topic.clone()).or_insert(0) += 1;
    }
    counts
}

fn assert_no_shared_memory_left(out: &Path) {
    let run = json(&out.join("run.json"));
    assert_eq!(run["shared_memory_left"], 0, "{run}");
    let prefix = run["prefix"].as_str().unwrap();
    let left = fairway_transport::cleanup::leftover_files(prefix);
    assert!(left.is_empty(), "left behind: {left:?}");
}

fn run_smoke(name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = out_dir(name);
    let s = scenario("smoke.toml");
    let o = out.display().to_string();
    let mut args = vec!["--scenario", s.as_str(), "--out", o.as_str()];
    args.extend_from_slice(extra);
    let result = supervisor(&args);
    assert!(
        result.status.success(),
        "exit {:?}\nstderr:\n{}\nlogs: {}",
        result.status.code(),
        String::from_utf8_lossy(&result.stderr),
        out.join("logs").display()
    );
    out
}

#[test]
fn lockstep_run_writes_every_output_of_the_contract() {
    let out = run_smoke("contract", &[]);
    let s = json(&out.join("summary.json"));
    assert_eq!(s["scenario"], "smoke");
    assert_eq!(s["controller"], "pid");
    assert_eq!(s["clock"], "lockstep");
    assert_eq!(s["completed"], true);
    assert!(
        (s["sim_time_s"].as_f64().unwrap() - 40.0).abs() < 1e-9,
        "{s}"
    );
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(s["collision"], false);
    assert!(
        s["grounded"].is_null() && s["min_grounding_distance_m"].is_null(),
        "no chart: null"
    );
    assert!(s["goal_reached"].is_boolean());
    assert!(s["min_target_distance_m"].as_f64().unwrap() > 30.0);
    for k in ["mean_abs", "max_abs", "rms"] {
        assert!(s["cross_track_error_m"][k].as_f64().unwrap() >= 0.0, "{k}");
    }
    let t = &s["targets"][0];
    assert_eq!(t["id"], 3);
    assert!(
        t["cpa_m"].as_f64().is_some() && t["t_cpa_s"].as_f64().is_some(),
        "{t}"
    );
    assert_png(&out.join("trajectory.png"));
    assert_png(&out.join("states.png"));

    // The log holds every tick of the plant's services and every 10 Hz command.
    let counts = topic_counts(&out.join("run.mcap"));
    let ticks = 40 * 50 + 1;
    for topic in [
        "/fairway/clock",
        "/fairway/ownship/state",
        "/fairway/ownship/applied",
        "/fairway/truth/ownship",
        "/fairway/truth/disturbance",
        "/fairway/truth/targets",
    ] {
        assert_eq!(counts.get(topic), Some(&ticks), "{topic}: {counts:?}");
    }
    // One command per 0.1 s, none on the final tick.
    assert_eq!(
        counts.get("/fairway/control/command"),
        Some(&400),
        "{counts:?}"
    );
    assert_eq!(counts.get("/fairway/guidance"), Some(&400), "{counts:?}");
    assert_eq!(
        s["log"]["messages"].as_u64().unwrap() as usize,
        counts.values().sum::<usize>()
    );
    for p in ["plant", "baseline", "recorder"] {
        assert!(
            s["processes"][p]["heartbeats"].as_u64().unwrap() >= 1,
            "{p}: {s}"
        );
        assert_eq!(s["processes"][p]["samples_skipped"], 0);
    }
    assert_no_shared_memory_left(&out);
}

#[test]
fn lockstep_runs_of_the_same_scenario_write_identical_logs() {
    let a = run_smoke("det-a", &[]);
    let b = run_smoke("det-b", &[]);
    let log_a = std::fs::read(a.join("run.mcap")).unwrap();
    let log_b = std::fs::read(b.join("run.mcap")).unwrap();
    assert!(log_a.len() > 100_000);
    assert!(log_a == log_b, "run.mcap differs between two lockstep runs");
    let strip = |mut v: serde_json::Value| {
        let o = v.as_object_mut().unwrap();
        o.remove("wall_time_s");
        o.remove("processes");
        v
    };
    assert_eq!(
        strip(json(&a.join("summary.json"))),
        strip(json(&b.join("summary.json")))
    );
}

#[test]
fn realtime_run_completes_on_a_scaled_clock() {
    let out = run_smoke("realtime", &["--clock", "realtime", "--time-scale", "20"]);
    let s = json(&out.join("summary.json"));
    assert_eq!(s["clock"], "realtime");
    assert_eq!(s["completed"], true);
    let sim = s["sim_time_s"].as_f64().unwrap();
    assert!((sim - 40.0).abs() < 1e-6, "{s}");
    // The controller ran against the wall clock: commands arrived, the boat moved on.
    let counts = topic_counts(&out.join("run.mcap"));
    assert!(
        counts.get("/fairway/control/command").copied().unwrap_or(0) > 100,
        "{counts:?}"
    );
    assert_no_shared_memory_left(&out);
}

#[test]
fn bad_input_exits_2_naming_the_file_and_the_key() {
    let dir = out_dir("bad-input");
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(scenario("smoke.toml"))
        .unwrap()
        .replace("duration_s = 40.0", "duration_s = 40.0\nwarp_factor = 9");
    std::fs::write(&bad, text).unwrap();
    let b = bad.display().to_string();
    let r = supervisor(&["--scenario", &b, "--out", &dir.display().to_string()]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains(&b) && err.contains("unknown field `warp_factor`"),
        "{err}"
    );

    let r = supervisor(&[
        "--scenario",
        &scenario("smoke.toml"),
        "--controller",
        "autopilot",
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--controller"));

    let r = supervisor(&["--scenario", "/nonexistent.toml"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("/nonexistent.toml"));
}

#[test]
fn interrupt_stops_every_process_and_leaves_nothing_behind() {
    let out = out_dir("interrupt");
    let mut child = std::process::Command::new(fairway_e2e::bin_dir().join("fairway-supervisor"))
        .args([
            "--scenario",
            &scenario("archipelago.toml"),
            "--out",
            &out.display().to_string(),
        ])
        .args(["--clock", "realtime", "--time-scale", "1", "--quiet"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the recorder has opened its log).
    let started = std::time::Instant::now();
    while !out.join("run.mcap").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let s = json(&out.join("summary.json"));
    assert_eq!(s["completed"], false, "{s}");
    assert!(s["sim_time_s"].as_f64().unwrap() > 0.5, "{s}");
    assert_no_shared_memory_left(&out);
}

/// Every message of a log, by topic, with the NMPC's wall-clock solve times taken out (they are
/// measurements of the machine, the one thing a lockstep run cannot reproduce).
fn deterministic_messages(path: &Path) -> Vec<(String, u64, serde_json::Value)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if m.channel.topic == "/fairway/nmpc/status" {
                v.as_object_mut().unwrap().remove("solve_time_ns");
            }
            (m.channel.topic.clone(), m.log_time, v)
        })
        .collect()
}

#[test]
fn nmpc_pipeline_runs_with_observer_guidance_and_fallback_standing_by() {
    let out = out_dir("nmpc");
    let s = scenario("smoke-nmpc.toml");
    let o = out.display().to_string();
    let r = supervisor(&["--scenario", &s, "--out", &o]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let sum = json(&out.join("summary.json"));
    assert_eq!(sum["controller"], "nmpc");
    assert_eq!(sum["completed"], true);
    let nmpc = &sum["nmpc"];
    // One solve per 0.5 s of the 40 s run.
    assert_eq!(nmpc["solves"], 80, "{sum}");
    assert_eq!(nmpc["failures"], 0, "{sum}");
    assert_eq!(nmpc["fallback_steps"], 0, "{sum}");
    for k in ["p50", "p99", "max"] {
        assert!(nmpc["solve_ms"][k].as_f64().unwrap() > 0.0, "{k}: {sum}");
    }
    let obs = &sum["observer"];
    assert_eq!(obs["rmse_n"].as_array().unwrap().len(), 3, "{sum}");
    assert!(obs["samples"].as_u64().unwrap() > 1000, "{sum}");
    let counts = topic_counts(&out.join("run.mcap"));
    for topic in [
        "/fairway/disturbance",
        "/fairway/nmpc/plan",
        "/fairway/nmpc/status",
        "/fairway/control/baseline",
    ] {
        assert!(
            counts.get(topic).copied().unwrap_or(0) > 0,
            "{topic}: {counts:?}"
        );
    }
    for p in ["guidance", "observer", "nmpc", "baseline"] {
        assert!(
            sum["processes"][p]["heartbeats"].as_u64().unwrap() >= 1,
            "{p}: {sum}"
        );
    }
    assert_no_shared_memory_left(&out);
}

#[test]
fn nmpc_lockstep_runs_are_deterministic_but_for_solve_times() {
    let run = |name: &str| {
        let out = out_dir(name);
        let r = supervisor(&[
            "--scenario",
            &scenario("smoke-nmpc.toml"),
            "--out",
            &out.display().to_string(),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        deterministic_messages(&out.join("run.mcap"))
    };
    let (a, b) = (run("nmpc-det-a"), run("nmpc-det-b"));
    assert!(a.len() > 10_000);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x, y);
    }
}

/// The summary's `colregs` entry of target `id` with `situation`.
fn colreg_entry<'a>(s: &'a serde_json::Value, id: u64, situation: &str) -> &'a serde_json::Value {
    s["colregs"]
        .as_array()
        .and_then(|c| {
            c.iter()
                .find(|e| e["id"] == id && e["situation"] == situation)
        })
        .unwrap_or_else(|| panic!("no {situation} entry for target {id}: {s}"))
}

#[test]
fn default_scenario_gives_way_to_starboard_among_the_islets_and_reaches_the_goal() {
    // What scripts/run-all.sh runs without arguments, on the chart shipped in config/charts.
    let default = std::fs::read_to_string(fairway_e2e::repo_root().join("scripts/run-all.sh"))
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("scenario=").map(str::to_string))
        .expect("run-all.sh names its default scenario");
    assert_eq!(default, "$fairway_root/config/scenarios/archipelago.toml");
    let out = out_dir("default");
    let r = supervisor(&[
        "--scenario",
        &scenario("archipelago.toml"),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = json(&out.join("summary.json"));
    assert_eq!(s["controller"], "nmpc");
    assert_eq!(s["collision"], false, "{s}");
    assert_eq!(s["grounded"], false, "{s}");
    assert!(
        s["min_grounding_distance_m"].as_f64().unwrap() > 8.45 / 2.0,
        "{s}"
    );
    assert_eq!(s["goal_reached"], true, "{s}");
    assert!(s["min_target_distance_m"].as_f64().unwrap() > 50.0, "{s}");
    let e = colreg_entry(&s, 1, "crossing-give-way");
    assert_eq!(e["role"], "give-way", "{e}");
    assert_eq!(e["turn"], "starboard", "{e}");
    assert!(e["first_action_s"].as_f64().is_some(), "{e}");
    assert_eq!(e["cpa_m"], s["targets"][0]["cpa_m"], "{s}");
    // Guidance published its classification with every reference.
    let counts = topic_counts(&out.join("run.mcap"));
    assert_eq!(
        counts.get("/fairway/guidance/colregs"),
        counts.get("/fairway/guidance"),
        "{counts:?}"
    );
}

#[test]
fn anti_grounding_on_the_real_chart_passes_the_islet_at_a_margin() {
    let out = out_dir("anti-grounding");
    let r = supervisor(&[
        "--scenario",
        &scenario("anti-grounding.toml"),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = json(&out.join("summary.json"));
    assert_eq!(s["grounded"], false, "{s}");
    let margin = s["min_grounding_distance_m"]
        .as_f64()
        .expect("a chart gives a number");
    // Three boat lengths off the shore at the closest, and past the islet to the goal.
    assert!(margin > 3.0 * 8.45, "{s}");
    assert_eq!(s["goal_reached"], true, "{s}");
    assert_no_shared_memory_left(&out);
}
