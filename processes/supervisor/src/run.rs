//! The run loop: starts the processes, watches them, carries out faults and restarts, and stops
//! them at the end.
//!
//! Each child runs in its own process group (a Ctrl-C at the terminal reaches only the
//! supervisor, which then stops the children in order) and gets SIGTERM should the supervisor
//! die (`PR_SET_PDEATHSIG`), so no child outlives it.
//!
//! In lockstep the supervisor holds the clock (see `fairway_transport::lockstep`): every fault,
//! restart and resume happens during a hold between two ticks, so a fault run is reproducible.
//! In realtime they happen when the clock passes their time.

use crate::monitor::Monitor;
use crate::supervision::{Action, Supervision};
use crate::{RunOutcome, RunPlan, SupervisorError};
use fairway_runfiles::summary::FaultRecord;
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::lockstep::LockstepHolder;
use fairway_types::ProcessRole;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// After the plant ends the scenario the others get this long (wall) to write their outputs.
const FINISH_GRACE: Duration = Duration::from_secs(120);

/// Shortest heartbeat silence (wall) taken for a hang.
const MIN_HUNG_WALL: Duration = Duration::from_secs(2);

/// A new instance gets this long (wall) for its first heartbeat: start-up (charts) takes a while.
const START_GRACE: Duration = Duration::from_secs(30);

/// How long one loop iteration waits for a hold or a tick.
const WAKE: Duration = Duration::from_millis(50);

/// One process of the run: its current instance, if any.
struct Proc {
    role: ProcessRole,
    args: Vec<String>,
    child: Option<Child>,
    /// The exit of the last instance.
    status: Option<ExitStatus>,
    /// Instances started (1 = the first).
    starts: u32,
    /// Given up (or killed on purpose and not yet restarted): its exit is no failure.
    out: bool,
    /// Wall time of the start of the current instance (the heartbeat watch counts from it).
    started_at: Instant,
}

impl Proc {
    fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    fn live(&self) -> bool {
        self.child.is_some() && self.status.is_none()
    }

    fn signal(&self, sig: libc::c_int) {
        if let (Some(pid), true) = (self.pid(), self.live()) {
            // SAFETY: kill() on a child pid we own and have not reaped; the worst case is ESRCH.
            unsafe { libc::kill(pid as libc::pid_t, sig) };
        }
    }
}

/// What a run ended with, and what the supervisor did on the way.
pub struct Ran {
    /// The outcome.
    pub outcome: RunOutcome,
    /// Faults and restarts, for `summary.json`.
    pub faults: Vec<FaultRecord>,
    /// A process was given up.
    pub degraded: bool,
}

fn open_log(plan: &RunPlan, role: ProcessRole, first: bool) -> Result<File, SupervisorError> {
    let path = plan
        .out_dir
        .join("logs")
        .join(format!("{}.log", role.name()));
    // A restarted instance appends: one log per role tells the whole story.
    OpenOptions::new()
        .create(true)
        .write(true)
        .append(!first)
        .truncate(first)
        .open(&path)
        .map_err(|source| SupervisorError::Io { path, source })
}

fn spawn(plan: &RunPlan, bin_dir: &Path, p: &mut Proc) -> Result<(), String> {
    let bin = bin_dir.join(format!("fairway-{}", p.role.name()));
    let first = p.starts == 0;
    let mut log = open_log(plan, p.role, first).map_err(|e| e.to_string())?;
    if !first {
        let _ = writeln!(log, "--- fairway-supervisor: restart {} ---", p.starts);
    }
    let log_err = log.try_clone().map_err(|e| e.to_string())?;
    // SAFETY: getpid() in the parent before fork; nothing shared.
    let parent = unsafe { libc::getpid() };
    let mut command = Command::new(&bin);
    command
        .args(&p.args)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err);
    // SAFETY: between fork and exec the closure only makes async-signal-safe calls (setpgid,
    // prctl, getppid) and touches no memory of the parent.
    unsafe {
        command.pre_exec(move || {
            // Own process group: a terminal's Ctrl-C goes to the supervisor only.
            libc::setpgid(0, 0);
            // SIGTERM when the supervisor dies; and if it died before this line, stop now.
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong);
            if libc::getppid() != parent {
                return Err(std::io::Error::other("the supervisor is gone"));
            }
            Ok(())
        });
    }
    let child = command
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", bin.display()))?;
    tracing::info!(
        "started {} (pid {}, instance {})",
        p.role.name(),
        child.id(),
        p.starts + 1
    );
    p.child = Some(child);
    p.status = None;
    p.starts += 1;
    p.out = false;
    p.started_at = Instant::now();
    Ok(())
}

/// The exit of a process, in words.
pub fn describe(role: ProcessRole, status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(0), _) => format!("{} exited before the scenario ended", role.name()),
        (Some(c), _) => format!(
            "{} exited with status {c} (see logs/{}.log)",
            role.name(),
            role.name()
        ),
        (None, Some(s)) => format!("{} was killed by signal {s}", role.name()),
        _ => format!("{} ended abnormally", role.name()),
    }
}

/// SIGTERM to every live child, then SIGKILL to whoever is still there after `grace`.
fn stop_all(procs: &mut [Proc], grace: Duration) {
    for p in procs.iter() {
        p.signal(libc::SIGCONT);
        p.signal(libc::SIGTERM);
    }
    let start = Instant::now();
    while start.elapsed() < grace {
        let mut live = false;
        for p in procs.iter_mut().filter(|p| p.live()) {
            match p.child.as_mut().map(Child::try_wait) {
                Some(Ok(Some(s))) => p.status = Some(s),
                _ => live = true,
            }
        }
        if !live {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    for p in procs.iter_mut().filter(|p| p.live()) {
        tracing::warn!(
            "{} did not stop within {grace:?}: killing it",
            p.role.name()
        );
        if let Some(c) = p.child.as_mut() {
            let _ = c.kill();
            p.status = c.wait().ok();
        }
    }
}

/// The tick a simulated time falls on (the first at or after it; never 0, which means "none").
fn tick_of(t_s: f64, dt_s: f64) -> u64 {
    ((t_s / dt_s - 1e-6).ceil().max(1.0)) as u64
}

struct Runner<'a> {
    plan: &'a RunPlan,
    bin_dir: &'a Path,
    procs: Vec<Proc>,
    supervision: Supervision,
    holder: Option<LockstepHolder>,
    dt_s: f64,
    hung_wall: Duration,
}

impl Runner<'_> {
    fn proc(&mut self, role: ProcessRole) -> Option<&mut Proc> {
        self.procs.iter_mut().find(|p| p.role == role)
    }

    fn leave(&mut self, role: ProcessRole) {
        if let Some(h) = self.holder.as_mut() {
            if let Err(e) = h.leave(role) {
                tracing::warn!("cannot tell the plant that {} left: {e}", role.name());
            }
        }
    }

    /// Clean-up after a dead instance, then the restart decision.
    fn on_exit(&mut self, role: ProcessRole, now_s: f64, how: &str) {
        self.leave(role);
        match fairway_transport::cleanup::remove_dead_nodes(&self.plan.prefix) {
            Ok(n) if n > 0 => tracing::info!("removed what {n} dead node(s) left in shared memory"),
            Ok(_) => {}
            Err(e) => tracing::warn!("dead-node clean-up failed: {e}"),
        }
        let restart = self.supervision.exited(role, now_s, how);
        if let Some(p) = self.proc(role) {
            p.out = true;
        }
        if let (Some(at), Some(h)) = (restart, self.holder.as_mut()) {
            // An unplanned exit: ask for a hold at the restart (a no-op during a hold, which
            // names its next one itself).
            let _ = h.request_hold(tick_of(at, self.dt_s));
        }
    }

    /// Carries out one action at simulated time `now_s`; `Err` fails the run.
    fn act(&mut self, action: Action, now_s: f64) -> Result<(), String> {
        match action {
            Action::Kill(role) => {
                let Some(p) = self.proc(role) else {
                    return Ok(());
                };
                tracing::warn!("fault: SIGKILL {} at {now_s:.2} s", role.name());
                p.signal(libc::SIGKILL);
                p.signal(libc::SIGCONT);
                if let Some(c) = p.child.as_mut() {
                    if p.status.is_none() {
                        p.status = c.wait().ok();
                    }
                }
                self.on_exit(role, now_s, "killed");
            }
            Action::Stop(role) => {
                tracing::warn!("fault: SIGSTOP {} at {now_s:.2} s", role.name());
                if let Some(p) = self.proc(role) {
                    p.signal(libc::SIGSTOP);
                }
                self.leave(role);
            }
            Action::Resume(role) => {
                tracing::info!("SIGCONT {} at {now_s:.2} s", role.name());
                if let Some(h) = self.holder.as_mut() {
                    // Before it runs: the hold then waits for its acknowledgement.
                    h.join(role).map_err(|e| e.to_string())?;
                }
                if let Some(p) = self.proc(role) {
                    p.signal(libc::SIGCONT);
                    // Its silence while stopped was ours: the heartbeat watch starts afresh.
                    p.started_at = Instant::now();
                }
            }
            Action::Restart(role) => {
                if let Some(h) = self.holder.as_mut() {
                    h.join(role).map_err(|e| e.to_string())?;
                }
                let (plan, bin_dir) = (self.plan, self.bin_dir);
                let Some(p) = self.proc(role) else {
                    return Ok(());
                };
                spawn(plan, bin_dir, p)?;
                self.supervision.restarted(role, now_s);
            }
        }
        Ok(())
    }

    /// Everything due at `now_s` (restarts with no backoff come due at once).
    fn act_due(&mut self, now_s: f64) -> Result<(), String> {
        loop {
            let actions = self.supervision.due(now_s);
            if actions.is_empty() {
                return Ok(());
            }
            for a in actions {
                self.act(a, now_s)?;
            }
        }
    }

    /// A lockstep hold at `tick`: act, then release with the next hold.
    fn hold(&mut self, tick: u64) -> Result<(), String> {
        let now_s = tick as f64 * self.dt_s;
        self.act_due(now_s)?;
        let next = self
            .supervision
            .next_due_s()
            .map_or(0, |t| tick_of(t, self.dt_s).max(tick + 1));
        if let Some(h) = self.holder.as_mut() {
            h.release(tick, next).map_err(|e| e.to_string())?;
        }
        // The hold ends only once whoever rejoined is back: from the next tick it works.
        let roles: Vec<_> = self.procs.iter().map(|p| p.role).collect();
        for role in roles {
            if self.supervision.awaits_recovery(role) {
                self.supervision
                    .recovered(role, (tick + 1) as f64 * self.dt_s);
            }
        }
        Ok(())
    }
}

/// Starts the plan's processes from `bin_dir` and supervises them until the run ends.
///
/// # Errors
/// [`SupervisorError::MissingBinary`] before anything starts.
pub fn execute(
    plan: &RunPlan,
    scenario: &Scenario,
    bin_dir: &Path,
    stop: &AtomicBool,
    monitor: &mut Monitor,
    holder: Option<LockstepHolder>,
) -> Result<Ran, SupervisorError> {
    for p in &plan.processes {
        let bin = bin_dir.join(format!("fairway-{}", p.role.name()));
        if !bin.exists() {
            return Err(SupervisorError::MissingBinary(bin));
        }
    }
    let roles: Vec<_> = plan.processes.iter().map(|p| p.role).collect();
    let lockstep = scenario.clock.mode == ClockMode::Lockstep;
    let hung_s = scenario.supervision.hung_after_s;
    let mut runner = Runner {
        plan,
        bin_dir,
        procs: plan
            .processes
            .iter()
            .map(|p| Proc {
                role: p.role,
                args: p.args.clone(),
                child: None,
                status: None,
                starts: 0,
                out: false,
                started_at: Instant::now(),
            })
            .collect(),
        supervision: Supervision::new(scenario.supervision.clone(), &scenario.faults, &roles),
        holder: if lockstep { holder } else { None },
        dt_s: scenario.plant_dt_s(),
        hung_wall: if lockstep {
            Duration::from_secs_f64(hung_s)
        } else {
            Duration::from_secs_f64(hung_s / scenario.clock.time_scale)
        }
        .max(MIN_HUNG_WALL),
    };
    let outcome = run(&mut runner, stop, monitor);
    Ok(Ran {
        outcome,
        faults: runner.supervision.records().to_vec(),
        degraded: runner.supervision.degraded(),
    })
}

fn run(r: &mut Runner<'_>, stop: &AtomicBool, monitor: &mut Monitor) -> RunOutcome {
    for i in 0..r.procs.len() {
        let (plan, bin_dir) = (r.plan, r.bin_dir);
        if let Err(e) = spawn(plan, bin_dir, &mut r.procs[i]) {
            stop_all(&mut r.procs, Duration::from_secs(5));
            return RunOutcome::Failed(e);
        }
        if stop.load(Ordering::Relaxed) {
            stop_all(&mut r.procs, Duration::from_secs(15));
            return RunOutcome::Interrupted;
        }
    }
    let first_hold = r.supervision.next_due_s().map_or(0, |t| tick_of(t, r.dt_s));
    let mut plant_done_at: Option<Instant> = None;
    loop {
        // The plant starts once the supervisor is ready too; say so until the clock runs.
        if monitor.sim_time_s().is_none() {
            if let Some(h) = r.holder.as_mut() {
                let _ = h.ready(first_hold);
            }
        }
        let now_s = monitor.sim_time_s().unwrap_or(0.0);
        // Exits.
        for i in 0..r.procs.len() {
            let p = &mut r.procs[i];
            if !p.live() {
                continue;
            }
            let Some(Ok(Some(status))) = p.child.as_mut().map(Child::try_wait) else {
                continue;
            };
            p.status = Some(status);
            let role = p.role;
            if status.success() {
                if role == ProcessRole::Plant {
                    plant_done_at = Some(Instant::now());
                }
                continue;
            }
            let what = describe(role, status);
            if role == ProcessRole::Plant || plant_done_at.is_some() {
                stop_all(&mut r.procs, Duration::from_secs(10));
                return RunOutcome::Failed(what);
            }
            tracing::error!("{what} at {now_s:.2} s");
            r.on_exit(role, now_s, &what);
        }
        if r.procs.iter().all(|p| !p.live()) && plant_done_at.is_some() {
            return RunOutcome::Completed;
        }
        if stop.load(Ordering::Relaxed) {
            stop_all(&mut r.procs, Duration::from_secs(15));
            return RunOutcome::Interrupted;
        }
        if let Some(t) = plant_done_at {
            if t.elapsed() > FINISH_GRACE {
                let late: Vec<_> = r
                    .procs
                    .iter()
                    .filter(|p| p.live())
                    .map(|p| p.role.name())
                    .collect();
                stop_all(&mut r.procs, Duration::from_secs(5));
                return RunOutcome::Failed(format!(
                    "{late:?} did not finish after the scenario ended"
                ));
            }
        }
        // Holds (lockstep) or due times (realtime).
        let step = match r.holder.as_mut() {
            Some(h) => match h.held(WAKE) {
                Ok(Some(tick)) => r.hold(tick),
                Ok(None) => Ok(()),
                Err(e) => Err(e.to_string()),
            },
            None => {
                monitor.wait(WAKE);
                match monitor.sim_time_s() {
                    Some(t) if plant_done_at.is_none() => r.act_due(t),
                    _ => Ok(()),
                }
            }
        };
        if let Err(e) = step {
            stop_all(&mut r.procs, Duration::from_secs(10));
            return RunOutcome::Failed(format!("supervision failed: {e}"));
        }
        monitor.poll();
        if plant_done_at.is_none() {
            watch_heartbeats(r, monitor);
        }
    }
}

/// Recoveries (realtime) and hangs (either mode) from the heartbeats.
fn watch_heartbeats(r: &mut Runner<'_>, monitor: &Monitor) {
    let lockstep = r.holder.is_some();
    let now = Instant::now();
    let mut hung = Vec::new();
    for p in r.procs.iter().filter(|p| p.live()) {
        let beat = p.pid().and_then(|pid| monitor.last_beat(p.role, pid));
        if !lockstep && r.supervision.awaits_recovery(p.role) {
            if let Some((b, _)) = beat.filter(|(b, _)| b.cycles > 0) {
                hung.push((p.role, Some(b.sim_time_ns as f64 * 1e-9)));
                continue;
            }
        }
        // The plant cannot be restarted, and in lockstep it is silent while it waits.
        if p.role == ProcessRole::Plant || r.supervision.is_out(p.role) {
            continue;
        }
        let (since, deadline) = match beat {
            Some((_, t)) => (t.max(p.started_at), r.hung_wall),
            None => (p.started_at, r.hung_wall.max(START_GRACE)),
        };
        if now.duration_since(since) > deadline {
            hung.push((p.role, None));
        }
    }
    let now_s = monitor.sim_time_s().unwrap_or(0.0);
    for (role, recovered_at) in hung {
        match recovered_at {
            Some(t) => r.supervision.recovered(role, t),
            None => {
                tracing::warn!(
                    "{} has sent no heartbeat for {:?}: hung, killing it",
                    role.name(),
                    r.hung_wall
                );
                if let Some(p) = r.proc(role) {
                    p.signal(libc::SIGKILL);
                    p.signal(libc::SIGCONT);
                    if let Some(c) = p.child.as_mut() {
                        p.status = c.wait().ok();
                    }
                }
                r.on_exit(role, now_s, "hung");
            }
        }
    }
}
