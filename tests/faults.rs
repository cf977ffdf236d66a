//! Faults end to end: processes killed, stopped and crash-looping under the real supervisor, in
//! lockstep (so each run is reproducible), and the supervisor's own failure modes.

use fairway_e2e::{json, out_dir, repo_root, run_log, run_ok, scenario, summary, supervisor};
use fairway_runfiles::summary::{FaultRecord, Summary};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A shipped scenario with `duration_s` shortened (and any extra TOML appended), written into a
/// fresh folder; returns the file.
fn scenario_variant(name: &str, file: &str, duration_s: f64, extra: &str) -> String {
    let text = std::fs::read_to_string(scenario(file)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("duration_s") {
            out.push_str(&format!("duration_s = {duration_s}\n"));
        } else if line.starts_with("path = \"../charts") {
            // The chart path is relative to the shipped file.
            let rel = line.trim_start_matches("path = \"").trim_end_matches('"');
            let abs = repo_root().join("config/scenarios").join(rel);
            out.push_str(&format!("path = {:?}\n", abs.display().to_string()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out.push_str(extra);
    let dir = out_dir(&format!("{name}-scenario"));
    let path = dir.join(file);
    std::fs::write(&path, out).unwrap();
    path.display().to_string()
}

/// Processes still alive whose command line names `out` (every process of a run gets `--out`).
fn processes_of(out: &Path) -> Vec<String> {
    let needle = out.display().to_string();
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(cmdline) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
        if cmdline.contains(&needle) && cmdline.contains("fairway-") {
            found.push(format!(
                "{}: {cmdline}",
                entry.file_name().to_string_lossy()
            ));
        }
    }
    found
}

/// Nothing of the run is left: no process, no shared-memory file of its prefix.
fn assert_nothing_left(out: &Path) {
    let left = processes_of(out);
    assert!(left.is_empty(), "orphans: {left:?}");
    let run = json(&out.join("run.json"));
    assert_eq!(run["shared_memory_left"], 0, "{run}");
    let prefix = run["prefix"].as_str().unwrap();
    let files = fairway_transport::cleanup::leftover_files(prefix);
    assert!(files.is_empty(), "left behind: {files:?}");
}

fn faults(s: &Summary) -> &[FaultRecord] {
    s.faults.as_deref().expect("a faults block")
}

fn assert_restarted_once(r: &FaultRecord) {
    assert_eq!((r.restarts, r.gave_up), (1, false), "{r:?}");
    assert_eq!(
        r.detected_after_ms,
        Some(0.0),
        "killed between two ticks: {r:?}"
    );
    // The default backoff, then the first tick after the hold it rejoined in.
    assert_eq!(r.restarted_after_ms, Some(500.0), "{r:?}");
    assert_eq!(r.recovered_after_ms, Some(520.0), "{r:?}");
}

#[test]
fn killed_observer_guidance_and_tracking_are_restarted_and_head_on_ends_without_collision() {
    // Head-on to just past the encounter (the ships meet at about 200 s).
    let file = scenario_variant("kills", "head-on.toml", 260.0, "");
    let out = run_ok(
        "kills",
        &file,
        &[
            "--fault",
            "observer:kill:60",
            "--fault",
            "guidance:kill:120",
            "--fault",
            "tracking:kill:170",
        ],
    );
    let s = summary(&out);
    let f = faults(&s);
    assert_eq!(
        f.iter().map(|r| r.process.as_str()).collect::<Vec<_>>(),
        ["observer", "guidance", "tracking"]
    );
    f.iter().for_each(assert_restarted_once);
    assert_eq!(s.degraded, Some(false));
    assert!(s.completed && !s.collision, "{s:?}");
    assert!(s.min_target_distance_m.unwrap() > 30.0, "{s:?}");
    // The restarted ones were back at work: their heartbeats cover the run.
    for role in ["observer", "guidance", "tracking"] {
        let log = std::fs::read_to_string(out.join("logs").join(format!("{role}.log"))).unwrap();
        assert!(log.contains("restart 1"), "{role}: {log}");
    }
    assert_nothing_left(&out);
}

#[test]
fn a_crash_loop_is_given_up_after_three_crashes_and_the_run_completes_degraded() {
    let out = run_ok(
        "crash-loop",
        &scenario("smoke-nmpc.toml"),
        &["--fault", "observer:crash_loop:10"],
    );
    let s = summary(&out);
    let r = &faults(&s)[0];
    assert_eq!(
        (r.process.as_str(), r.kind.as_str()),
        ("observer", "crash_loop")
    );
    assert_eq!((r.restarts, r.gave_up), (2, true), "{r:?}");
    assert_eq!(r.recovered_after_ms, None, "{r:?}");
    assert_eq!(s.degraded, Some(true));
    assert!(s.completed && !s.collision, "{s:?}");
    let sup = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(sup.contains("\"degraded\": true"), "{sup}");
    assert_nothing_left(&out);
}

#[test]
fn faults_land_on_the_same_ticks_in_every_lockstep_run() {
    let run = |name| {
        run_ok(
            name,
            &scenario("smoke-nmpc.toml"),
            &[
                "--fault",
                "guidance:kill:8",
                "--fault",
                "tracking:stop:15:2",
                "--fault",
                "baseline:kill:25.5",
            ],
        )
    };
    let (a, b) = (run("repro-a"), run("repro-b"));
    // The supervisor's decisions are the same in both runs. The logs are not (yet) byte for
    // byte: a restarted or resumed consumer's first samples of its peers depend on when
    // iceoryx2 hands over the services' history (see the README).
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(faults(&sa), faults(&sb));
    assert!(!sa.collision && !sb.collision);
    let stop = &faults(&sa)[1];
    assert_eq!(
        (
            stop.detected_after_ms,
            stop.restarts,
            stop.recovered_after_ms
        ),
        (None, 0, Some(2000.0)),
        "a 2 s stop is a pause, within the 5 s hung deadline: {stop:?}"
    );
    assert_nothing_left(&a);
}

/// Deterministic pseudo-random numbers (splitmix64), so the chaos run is the same every time.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[test]
fn seeded_chaos_kills_a_process_every_5_to_30_s_and_head_on_ends_without_collision() {
    let victims = ["tracking", "guidance", "observer", "baseline", "nmpc"];
    let mut seed = 2026_u64;
    let mut t = 0.0;
    let mut faults_toml = String::new();
    let mut n = 0;
    loop {
        t += 5.0 + (splitmix(&mut seed) % 2501) as f64 / 100.0;
        if t >= 250.0 {
            break;
        }
        let victim = victims[(splitmix(&mut seed) % victims.len() as u64) as usize];
        faults_toml.push_str(&format!(
            "[[faults]]\nat_s = {t}\nprocess = \"{victim}\"\nkind = \"kill\"\n"
        ));
        n += 1;
    }
    println!("chaos: {n} kills\n{faults_toml}");
    // The give-up rule has its own test (the crash loop); here every kill is to be survived, and
    // with 60 s this seed kills the observer 3 times within one window.
    let supervision = "[supervision]\ngive_up_window_s = 20.0\n";
    let file = scenario_variant(
        "chaos",
        "head-on.toml",
        260.0,
        &format!("{faults_toml}{supervision}"),
    );
    let out = run_ok("chaos", &file, &[]);
    let s = summary(&out);
    let f = faults(&s);
    assert_eq!(f.len(), n);
    for r in f {
        assert!(r.restarts >= 1 && !r.gave_up, "{r:?}");
        // A fault lands on the first tick at or after its time: within one 20 ms plant step.
        let d = r.detected_after_ms.unwrap();
        assert!((0.0..20.0).contains(&d), "{r:?}");
    }
    assert_eq!(s.degraded, Some(false));
    assert!(s.completed && !s.collision, "{s:?}");
    println!(
        "chaos: min target distance {:.1} m",
        s.min_target_distance_m.unwrap()
    );
    assert_nothing_left(&out);
}

#[test]
fn a_killed_recorder_leaves_a_log_readable_to_its_last_flush() {
    let out = run_ok(
        "recorder-kill",
        &scenario("smoke-nmpc.toml"),
        &["--fault", "recorder:kill:22"],
    );
    let log = run_log(&out);
    assert!(!log.is_complete(), "the recorder could not close it");
    let (messages, truncated) = log.recovered_messages().unwrap();
    assert!(truncated);
    let last_tick_s = messages
        .iter()
        .filter(|m| m.topic() == "/fairway/clock")
        .map(|m| m.log_time_ns as f64 * 1e-9)
        .fold(0.0, f64::max);
    // Flushed every 5 s of simulated time: the chunk up to 20 s is there (the recorder writes a
    // tick once the next has begun), nothing after 22 s.
    assert!((19.9..22.0).contains(&last_tick_s), "{last_tick_s}");
    // The run went on without it (the recorder is not restarted), and says so.
    let run = json(&out.join("run.json"));
    assert_eq!(run["outcome"], "completed", "{run}");
    assert_eq!(run["degraded"], true, "{run}");
    assert_eq!(run["faults"][0]["process"], "recorder", "{run}");
    assert_nothing_left(&out);
}

#[test]
fn a_second_run_into_a_folder_a_live_run_holds_is_refused() {
    let out = out_dir("locked");
    let _held = fairway_supervisor::lock_out_dir(&out).unwrap();
    let o = out.display().to_string();
    let r = supervisor(&["--scenario", &scenario("smoke.toml"), "--out", &o]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("in use by another run"), "{err}");
    assert!(
        err.contains(&std::process::id().to_string()),
        "names the holder: {err}"
    );
    assert!(
        !out.join("logs").exists(),
        "nothing of the refused run was written"
    );
}

fn spawn_supervisor(out: &Path, args: &[&str]) -> std::process::Child {
    use std::os::unix::process::CommandExt;
    Command::new(fairway_e2e::bin_dir().join("fairway-supervisor"))
        .args(args)
        .args(["--out", &out.display().to_string(), "--quiet"])
        .current_dir(repo_root())
        .stderr(Stdio::piped())
        // Its own process group, like a shell job: a terminal's Ctrl-C goes to the group.
        .process_group(0)
        .spawn()
        .unwrap()
}

fn wait_until_gone(out: &Path, timeout: Duration) -> Vec<String> {
    let start = Instant::now();
    loop {
        let left = processes_of(out);
        if left.is_empty() || start.elapsed() > timeout {
            return left;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn ctrl_c_during_start_up_is_an_interrupt_with_nothing_left() {
    let out = out_dir("ctrl-c-start");
    let mut child = spawn_supervisor(&out, &["--scenario", &scenario("smoke-nmpc.toml")]);
    // The processes are starting: the log folder exists, the run has not got far.
    let started = Instant::now();
    while !out.join("logs").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(100));
    // SAFETY: signalling the process group of our own child, as a terminal does on Ctrl-C.
    unsafe { libc::kill(-(child.id() as libc::pid_t), libc::SIGINT) };
    let status = child.wait().unwrap();
    let mut err = String::new();
    use std::io::Read;
    let _ = child.stderr.take().unwrap().read_to_string(&mut err);
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(!err.contains("killed by signal"), "{err}");
    assert!(wait_until_gone(&out, Duration::from_secs(5)).is_empty());
    assert_nothing_left(&out);
}

#[test]
fn children_stop_when_the_supervisor_is_killed() {
    let out = out_dir("supervisor-kill");
    let mut child = spawn_supervisor(
        &out,
        &[
            "--scenario",
            &scenario("smoke-nmpc.toml"),
            "--clock",
            "realtime",
            "--time-scale",
            "1",
        ],
    );
    let started = Instant::now();
    while !out.join("run.mcap").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1000));
    assert!(processes_of(&out).len() >= 7, "{:?}", processes_of(&out));
    // SAFETY: our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGKILL) };
    let _ = child.wait();
    let left = wait_until_gone(&out, Duration::from_secs(10));
    assert!(left.is_empty(), "orphans: {left:?}");
    // They stopped on SIGTERM, as after Ctrl-C: the recorder closed its log.
    assert!(run_log(&out).is_complete());
}

/// Two busy threads per core for as long as the guard lives.
struct CpuHog {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl CpuHog {
    fn start() -> Self {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let n = 2 * std::thread::available_parallelism().map_or(2, |n| n.get());
        let threads = (0..n)
            .map(|_| {
                let stop = stop.clone();
                std::thread::spawn(move || {
                    let mut x = 0_u64;
                    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                        x = std::hint::black_box(
                            x.wrapping_mul(6364136223846793005).wrapping_add(1),
                        );
                    }
                })
            })
            .collect();
        Self { stop, threads }
    }
}

impl Drop for CpuHog {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

#[test]
fn a_lockstep_run_under_a_cpu_hog_gives_the_same_summary() {
    let quiet = run_ok("hog-quiet", &scenario("smoke-nmpc.toml"), &[]);
    let busy = {
        let _hog = CpuHog::start();
        run_ok("hog-busy", &scenario("smoke-nmpc.toml"), &[])
    };
    let part = |out: &PathBuf| {
        let mut s = summary(out);
        s.wall_time_s = 0.0;
        s.processes.clear();
        if let Some(n) = s.nmpc.as_mut() {
            n.solve_ms = Default::default();
        }
        s
    };
    assert_eq!(part(&quiet), part(&busy));
    let log = |out: &Path| std::fs::read(out.join("run.mcap")).unwrap();
    assert!(log(&quiet) == log(&busy), "run.mcap differs under load");
}
