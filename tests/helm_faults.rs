//! Faults on the command path, in realtime (time scale 5) on a short head-on encounter with the
//! NMPC in charge: the real release binaries, started from the supervisor's own plan, one of
//! them killed or stopped at a given simulated time. Each asserts from the recorded log.
//!
//! The processes are started here rather than by `fairway-supervisor`, which today ends a run
//! when any process dies: these tests are about what the helm and the plant do when a process
//! dies, whatever the supervisor then does.

use fairway_e2e::{bin_dir, out_dir, run_log, summary};
use fairway_runfiles::records::Logged;
use fairway_scenario::Overrides;
use fairway_transport::{Bus, Sub};
use fairway_types::{
    services, AppliedForces, ClockTick, ControllerKind, HelmDecision, HelmSource, ProcessRole,
    VesselStateSample,
};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Own ship north from the origin at 7 m/s, the target 800 m ahead on the same line coming
/// south at 7 m/s: without avoidance they would meet at about 57 s.
const HEAD_ON: &str = r#"
name = "fault-head-on"
duration_s = 90.0

[clock]
mode = "realtime"
time_scale = 5.0

[controller]
kind = "nmpc"

[own_ship]
start = { north_m = 0.0, east_m = 0.0, surge_mps = 7.0 }
waypoints = [{ north_m = 1400.0, east_m = 0.0 }]
speed_mps = 7.0

[[targets]]
id = 1
waypoints = [{ north_m = 800.0, east_m = 0.0 }, { north_m = -800.0, east_m = 0.0 }]
speed_mps = 7.0
"#;

struct Proc {
    role: ProcessRole,
    child: Child,
}

/// A run started from the supervisor's plan, with a clock subscription to follow it.
struct FaultRun {
    out: PathBuf,
    prefix: String,
    procs: Vec<Proc>,
    _bus: Bus,
    clock: Sub<ClockTick>,
}

impl FaultRun {
    fn start(name: &str) -> Self {
        let out = out_dir(name);
        let input = out.join("input.toml");
        std::fs::write(&input, HEAD_ON).unwrap();
        let scenario = fairway_supervisor::resolve_scenario(&input, &Overrides::default()).unwrap();
        let prefix = fairway_supervisor::fresh_prefix();
        let plan = fairway_supervisor::plan(&scenario, &out, &prefix);
        fairway_supervisor::prepare_out_dir(&plan, &scenario).unwrap();
        let bus = Bus::new(ProcessRole::Supervisor, &prefix).unwrap();
        let clock = bus.subscriber::<ClockTick>(services::CLOCK, 1).unwrap();
        let procs = plan
            .processes
            .iter()
            .map(|p| {
                let log =
                    File::create(out.join("logs").join(format!("{}.log", p.role.name()))).unwrap();
                let child = Command::new(bin_dir().join(format!("fairway-{}", p.role.name())))
                    .args(&p.args)
                    .stdin(Stdio::null())
                    .stdout(log.try_clone().unwrap())
                    .stderr(log)
                    .spawn()
                    .unwrap();
                Proc {
                    role: p.role,
                    child,
                }
            })
            .collect();
        Self {
            out,
            prefix,
            procs,
            _bus: bus,
            clock,
        }
    }

    /// Blocks until the plant's clock reaches `t_s` of simulated time.
    fn wait_until(&mut self, t_s: f64) {
        let start = Instant::now();
        loop {
            if let Ok(Some((_, t))) = self.clock.latest() {
                if t.sim_time_ns as f64 * 1e-9 >= t_s {
                    return;
                }
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the run did not reach {t_s} s; logs in {}",
                self.out.join("logs").display()
            );
            self.clock.wait(Duration::from_millis(20));
        }
    }

    fn signal(&self, role: ProcessRole, signal: i32) {
        let p = self.procs.iter().find(|p| p.role == role).unwrap();
        // SAFETY: kill() on a child pid this test started and has not reaped.
        let r = unsafe { libc::kill(p.child.id() as libc::pid_t, signal) };
        assert_eq!(r, 0, "kill {} {signal}", role.name());
    }

    /// Waits for every process to end (the plant ends the scenario, the others follow on the
    /// final tick), then removes what the dead left in shared memory and checks nothing is left.
    fn finish(mut self) -> PathBuf {
        let start = Instant::now();
        for p in &mut self.procs {
            loop {
                if p.child.try_wait().unwrap().is_some() {
                    break;
                }
                if start.elapsed() > Duration::from_secs(90) {
                    let _ = p.child.kill();
                    let _ = p.child.wait();
                    panic!(
                        "{} did not end; logs in {}",
                        p.role.name(),
                        self.out.display()
                    );
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        }
        drop(self.clock);
        drop(self._bus);
        let left = fairway_supervisor::clean_shared_memory(&self.prefix);
        assert!(left.is_empty(), "shared memory left: {left:?}");
        self.out
    }
}

/// The helm's decisions from the log: (time, source).
fn decisions(out: &Path) -> Vec<(f64, HelmSource)> {
    run_log(out)
        .records::<HelmDecision>("/fairway/helm/decision")
        .unwrap()
        .into_iter()
        .map(|r: Logged<HelmDecision>| {
            (
                r.header.sim_time_s,
                HelmSource::from_u32(r.data.source).unwrap(),
            )
        })
        .collect()
}

fn first_after(d: &[(f64, HelmSource)], t_s: f64, source: HelmSource) -> Option<f64> {
    d.iter()
        .find(|(t, s)| *t >= t_s && *s == source)
        .map(|(t, _)| *t)
}

/// No target came within the collision line and the summary says so.
fn assert_no_collision(out: &Path) {
    let s = summary(out);
    assert!(!s.collision, "collision: {:?}", s.targets);
    let cpa = s.min_target_distance_m.unwrap();
    assert!(cpa > s.thresholds.collision_m, "CPA {cpa} m");
    println!("min CPA {cpa:.1} m");
}

const FAULT_S: f64 = 20.0;

#[test]
fn nmpc_killed_the_baseline_takes_over_within_1_5_s() {
    let mut run = FaultRun::start("kill-nmpc");
    run.wait_until(FAULT_S);
    run.signal(ProcessRole::Nmpc, libc::SIGKILL);
    let out = run.finish();
    let d = decisions(&out);
    // The NMPC was in charge before the fault.
    assert!(d
        .iter()
        .filter(|(t, _)| (2.0..FAULT_S - 1.0).contains(t))
        .all(|(_, s)| *s == HelmSource::Nmpc));
    let takeover = first_after(&d, FAULT_S, HelmSource::Baseline).expect("baseline in charge");
    println!("kill nmpc at {FAULT_S} s: baseline at {takeover:.2} s");
    assert!(
        takeover - FAULT_S <= 1.5,
        "takeover after {:.2} s",
        takeover - FAULT_S
    );
    // It stays with the baseline (the NMPC is dead) and never needs the MRC.
    assert!(d
        .iter()
        .filter(|(t, _)| *t > takeover)
        .all(|(_, s)| *s == HelmSource::Baseline));
    assert_no_collision(&out);
    let s = summary(&out);
    let h = s.helm.unwrap();
    assert!(h.baseline_s > 60.0 && h.plant_mrc_s == 0.0, "{h:?}");
    assert_eq!(s.degraded, Some(true));
}

#[test]
fn nmpc_stopped_for_3_s_hands_over_and_takes_back() {
    let mut run = FaultRun::start("stop-nmpc");
    run.wait_until(FAULT_S);
    run.signal(ProcessRole::Nmpc, libc::SIGSTOP);
    run.wait_until(FAULT_S + 3.0);
    run.signal(ProcessRole::Nmpc, libc::SIGCONT);
    let out = run.finish();
    let d = decisions(&out);
    let takeover = first_after(&d, FAULT_S, HelmSource::Baseline).expect("baseline in charge");
    let back = first_after(&d, takeover, HelmSource::Nmpc).expect("NMPC back in charge");
    println!(
        "SIGSTOP nmpc at {FAULT_S} s for 3 s: baseline at {takeover:.2} s, NMPC at {back:.2} s"
    );
    assert!(
        takeover - FAULT_S <= 1.5,
        "takeover after {:.2} s",
        takeover - FAULT_S
    );
    // Back after it resumes: two valid solves, 0.5 s apart, after SIGCONT.
    assert!(back > FAULT_S + 3.0, "{back}");
    assert!(back < FAULT_S + 3.0 + 3.0, "NMPC back only at {back}");
    assert!(d
        .iter()
        .filter(|(t, _)| *t > back)
        .all(|(_, s)| *s == HelmSource::Nmpc));
    assert_no_collision(&out);
}

#[test]
fn helm_killed_the_plant_applies_the_minimum_risk_condition() {
    let mut run = FaultRun::start("kill-helm");
    run.wait_until(FAULT_S);
    run.signal(ProcessRole::Helm, libc::SIGKILL);
    let out = run.finish();
    let log = run_log(&out);
    let applied = log
        .records::<AppliedForces>("/fairway/ownship/applied")
        .unwrap();
    let first_mrc = applied
        .iter()
        .find(|r| r.data.command_source == ControllerKind::Mrc as u32)
        .map(|r| r.header.sim_time_s)
        .expect("the plant applied the MRC");
    println!("kill helm at {FAULT_S} s: plant MRC from {first_mrc:.2} s");
    // The last command came before the kill; the MRC starts 1.0 s after it.
    assert!(
        first_mrc > FAULT_S - 1.0 && first_mrc <= FAULT_S + 1.5,
        "{first_mrc}"
    );
    assert!(applied
        .iter()
        .filter(|r| r.header.sim_time_s > first_mrc)
        .all(|r| r.data.command_source == ControllerKind::Mrc as u32));
    // Slowed to the safe speed (2 m/s) within 30 s.
    let truth = log
        .records::<VesselStateSample>("/fairway/truth/ownship")
        .unwrap();
    let late: Vec<_> = truth
        .iter()
        .filter(|r| r.header.sim_time_s > first_mrc + 30.0)
        .collect();
    assert!(!late.is_empty());
    assert!(
        late.iter().all(|r| r.data.surge_mps < 2.5),
        "surge {:?}",
        late.last().map(|r| r.data.surge_mps)
    );
    let s = summary(&out);
    assert!(s.helm.unwrap().plant_mrc_s > 30.0, "{:?}", s.helm);
    assert_eq!(s.degraded, Some(true));
}
