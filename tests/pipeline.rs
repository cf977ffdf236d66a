//! End-to-end: the real processes, started by the real supervisor, on shipped scenarios.

use fairway_e2e::{json, out_dir, run_log, run_ok, scenario, summary, supervisor, timing_log};
use fairway_runfiles::records::{SolveTimeRecord, SOLVE_TIME_TOPIC};
use fairway_runfiles::summary::Summary;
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

/// Messages per topic of the run's `run.mcap`.
fn topic_counts(out: &Path) -> BTreeMap<String, usize> {
    run_log(out).topic_counts().unwrap()
}

fn assert_no_shared_memory_left(out: &Path) {
    let run = json(&out.join("run.json"));
    assert_eq!(run["shared_memory_left"], 0, "{run}");
    let prefix = run["prefix"].as_str().unwrap();
    let left = fairway_transport::cleanup::leftover_files(prefix);
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// A run of a shipped scenario.
fn run_scenario(name: &str, file: &str, extra: &[&str]) -> std::path::PathBuf {
    run_ok(name, &scenario(file), extra)
}

fn run_smoke(name: &str, extra: &[&str]) -> std::path::PathBuf {
    run_scenario(name, "smoke.toml", extra)
}

#[test]
fn lockstep_run_writes_every_output_of_the_contract() {
    let out = run_smoke("contract", &[]);
    let s = summary(&out);
    assert_eq!(
        (s.scenario.as_str(), s.controller.as_str(), s.clock.as_str()),
        ("smoke", "pid", "lockstep")
    );
    assert!(s.completed);
    assert!((s.sim_time_s - 40.0).abs() < 1e-9, "{s:?}");
    assert!(s.wall_time_s > 0.0);
    assert!(!s.collision);
    assert!(
        s.grounded.is_none() && s.min_grounding_distance_m.is_none(),
        "no chart: null"
    );
    assert!(s.min_target_distance_m.unwrap() > 30.0);
    let x = s.cross_track_error_m;
    assert!(
        x.mean_abs >= 0.0 && x.max_abs >= x.mean_abs && x.rms >= x.mean_abs,
        "{x:?}"
    );
    let t = &s.targets[0];
    assert_eq!(t.id, 3);
    assert!(t.cpa_m.is_some() && t.t_cpa_s.is_some(), "{t:?}");
    assert!(
        s.nmpc.is_none() && s.observer.is_none(),
        "no NMPC, no observer"
    );
    assert_png(&out.join("trajectory.png"));
    assert_png(&out.join("states.png"));

    // The log holds every tick of the plant's services and every 10 Hz command.
    let counts = topic_counts(&out);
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
        (s.log.file.as_str(), s.log.messages as usize),
        ("run.mcap", counts.values().sum::<usize>())
    );
    // No NMPC, no solve times: the timing log is there, empty.
    let timing = s.timing_log.as_ref().expect("timing_log");
    assert_eq!((timing.file.as_str(), timing.messages), ("timing.mcap", 0));
    assert_eq!(timing_log(&out).topics().unwrap(), [SOLVE_TIME_TOPIC]);
    for p in ["plant", "baseline", "recorder"] {
        let h = s.processes[p];
        assert!(h.heartbeats >= 1, "{p}: {s:?}");
        assert_eq!(h.samples_skipped, 0);
    }
    assert_no_shared_memory_left(&out);
}

/// The summary without what the wall clock decides: wall time, heartbeats and NMPC solve times.
fn deterministic_part(mut s: Summary) -> Summary {
    s.wall_time_s = 0.0;
    s.processes.clear();
    if let Some(n) = s.nmpc.as_mut() {
        n.solve_ms = Default::default();
    }
    s
}

#[test]
fn lockstep_runs_of_the_same_scenario_write_identical_logs() {
    // With the NMPC, the observer, the tracker and guidance on: everything a run logs.
    let a = run_scenario("det-a", "smoke-nmpc.toml", &[]);
    let b = run_scenario("det-b", "smoke-nmpc.toml", &[]);
    let log_a = std::fs::read(a.join("run.mcap")).unwrap();
    let log_b = std::fs::read(b.join("run.mcap")).unwrap();
    assert!(log_a.len() > 100_000);
    assert!(log_a == log_b, "run.mcap differs between two lockstep runs");
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa.controller, "nmpc");
    assert_eq!(deterministic_part(sa), deterministic_part(sb));
    // The solve times are in the timing log, one per status, with the statuses' headers.
    let times = |out: &Path| {
        timing_log(out)
            .records::<SolveTimeRecord>(SOLVE_TIME_TOPIC)
            .unwrap()
    };
    let (ta, tb) = (times(&a), times(&b));
    assert_eq!(ta.len(), 80, "one solve per 0.5 s of 40 s");
    assert!(ta.iter().all(|t| t.data.solve_time_ns > 0));
    let headers = |t: &[fairway_runfiles::records::Logged<SolveTimeRecord>]| {
        t.iter().map(|r| r.header.clone()).collect::<Vec<_>>()
    };
    assert_eq!(headers(&ta), headers(&tb));
    assert_eq!(
        topic_counts(&a).get("/fairway/nmpc/status"),
        Some(&ta.len()),
        "a solve time per logged status"
    );
}

#[test]
fn realtime_run_completes_on_a_scaled_clock() {
    let out = run_smoke("realtime", &["--clock", "realtime", "--time-scale", "20"]);
    let s = summary(&out);
    assert_eq!(s.clock, "realtime");
    assert!(s.completed);
    assert!((s.sim_time_s - 40.0).abs() < 1e-6, "{s:?}");
    // The controller ran against the wall clock: commands arrived, the boat moved on.
    let counts = topic_counts(&out);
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
    let s = summary(&out);
    assert!(!s.completed, "{s:?}");
    assert!(s.sim_time_s > 0.5, "{s:?}");
    assert_no_shared_memory_left(&out);
}

#[test]
fn nmpc_pipeline_runs_with_observer_guidance_and_fallback_standing_by() {
    let out = out_dir("nmpc");
    let s = scenario("smoke-nmpc.toml");
    let o = out.display().to_string();
    let r = supervisor(&["--scenario", &s, "--out", &o]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let sum = summary(&out);
    assert_eq!(sum.controller, "nmpc");
    assert!(sum.completed);
    let nmpc = sum.nmpc.expect("an nmpc block");
    // One solve per 0.5 s of the 40 s run.
    assert_eq!(
        (nmpc.solves, nmpc.failures, nmpc.fallback_steps),
        (80, 0, 0),
        "{sum:?}"
    );
    let ms = nmpc.solve_ms;
    assert!(
        0.0 < ms.p50 && ms.p50 <= ms.p99 && ms.p99 <= ms.max,
        "{sum:?}"
    );
    // The summary's solve times are the timing log's, nearest-rank percentiles of them.
    let times: Vec<f64> = timing_log(&out)
        .records::<SolveTimeRecord>(SOLVE_TIME_TOPIC)
        .unwrap()
        .iter()
        .map(|t| t.data.solve_time_ns as f64 * 1e-6)
        .collect();
    assert_eq!(times.len(), 80);
    assert_eq!(fairway_runfiles::stats::Percentiles::of(&times), ms);
    let obs = sum.observer.expect("an observer block");
    assert!(obs.samples > 1000, "{sum:?}");
    assert!(obs.rmse_n.iter().all(|e| e.is_finite()), "{sum:?}");
    let counts = topic_counts(&out);
    for topic in [
        "/fairway/disturbance",
        "/fairway/nmpc/plan",
        "/fairway/nmpc/status",
        "/fairway/control/baseline",
        "/fairway/control/nmpc",
        "/fairway/helm/decision",
    ] {
        assert!(
            counts.get(topic).copied().unwrap_or(0) > 0,
            "{topic}: {counts:?}"
        );
    }
    for p in ["guidance", "observer", "nmpc", "baseline", "helm"] {
        assert!(sum.processes[p].heartbeats >= 1, "{p}: {sum:?}");
    }
    // The healthy NMPC is in charge all run: the helm forwards each of its 80 proposals, the
    // baseline stands by, and nothing is degraded.
    let helm = sum.helm.expect("a helm block");
    assert!(helm.nmpc_s > 39.9, "{helm:?}");
    assert_eq!(
        (helm.baseline_s, helm.mrc_s, helm.plant_mrc_s),
        (0.0, 0.0, 0.0)
    );
    assert_eq!((helm.rejected_proposals, helm.stale_events), (0, 0));
    assert_eq!(sum.degraded, Some(false), "{sum:?}");
    assert_eq!(counts.get("/fairway/control/command"), Some(&80));
    // The log's statuses carry no wall-clock time: their solve time is zeroed.
    let log = run_log(&out);
    let statuses: Vec<serde_json::Value> = log
        .messages()
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.topic() == "/fairway/nmpc/status")
        .map(|m| m.json().unwrap())
        .collect();
    assert_eq!(statuses.len(), 80);
    for v in &statuses {
        assert_eq!(v["solve_time_ns"], 0, "{v}");
        assert!(v["iterations"].as_u64().unwrap() > 0, "{v}");
    }
    assert_no_shared_memory_left(&out);
}

/// The summary's `colregs` entry of target `id` with `situation`.
fn colreg_entry<'a>(
    s: &'a Summary,
    id: u32,
    situation: &str,
) -> &'a fairway_runfiles::summary::ColregSummary {
    s.colregs
        .iter()
        .find(|e| e.id == Some(id) && e.situation == situation)
        .unwrap_or_else(|| panic!("no {situation} entry for target {id}: {s:?}"))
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
    let s = summary(&out);
    assert_eq!(s.controller, "nmpc");
    assert!(!s.collision, "{s:?}");
    assert_eq!(s.grounded, Some(false), "{s:?}");
    assert!(s.min_grounding_distance_m.unwrap() > 8.45 / 2.0, "{s:?}");
    assert!(s.goal_reached, "{s:?}");
    assert!(s.min_target_distance_m.unwrap() > 50.0, "{s:?}");
    let e = colreg_entry(&s, 1, "crossing-give-way");
    assert_eq!(e.role, "give-way", "{e:?}");
    assert_eq!(e.turn, "starboard", "{e:?}");
    assert!(e.first_action_s.is_some(), "{e:?}");
    assert_eq!(e.cpa_m, s.targets[0].cpa_m, "{s:?}");
    // Guidance published its classification with every reference.
    let counts = topic_counts(&out);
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
    let s = summary(&out);
    assert_eq!(s.grounded, Some(false), "{s:?}");
    let margin = s.min_grounding_distance_m.expect("a chart gives a number");
    // Three boat lengths off the shore at the closest, and past the islet to the goal.
    assert!(margin > 3.0 * 8.45, "{s:?}");
    assert!(s.goal_reached, "{s:?}");
    assert_no_shared_memory_left(&out);
}
