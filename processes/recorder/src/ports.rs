//! The recorder's adapter to the bus: subscribes to every logged service with a deep buffer,
//! feeds the log and the [`Collector`], and writes the outputs at the end of the run.

use crate::collect::Collector;
use crate::controller_stats;
use crate::log::{LogHeader, LogWriteError, McapLog, PendingMessage, TickOrderer, TopicDef};
use crate::metrics::summarize;
use crate::plots::{plot_states, plot_trajectory_on_chart};
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::lockstep::LockstepParticipant;
use fairway_transport::{health::HealthReporter, type_name_of, Bus, BusError, Sub, Wire};
use fairway_types::services::{self, ServiceSpec, RECORDER_BUFFER};
use fairway_types::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Errors that end the recorder.
#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    /// Transport.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// Writing the log.
    #[error(transparent)]
    Log(#[from] LogWriteError),
    /// Writing summary or plots.
    #[error("cannot write {path}: {detail}")]
    Output {
        /// The file.
        path: PathBuf,
        /// The cause.
        detail: String,
    },
}

struct Topic<T: Wire> {
    sub: Sub<T>,
    index: usize,
}

/// The services the log holds, in canonical order (heartbeats and lockstep acknowledgements are
/// wall-clock driven and would make the log nondeterministic: they go to the summary instead).
fn logged_services() -> [ServiceSpec; 17] {
    [
        services::CLOCK,
        services::OWNSHIP_STATE,
        services::OWNSHIP_APPLIED,
        services::TRUTH_OWNSHIP,
        services::TRUTH_DISTURBANCE,
        services::TRUTH_TARGETS,
        services::GUIDANCE,
        services::CONTROL_COMMAND,
        services::CONTROL_BASELINE,
        services::DISTURBANCE,
        services::NMPC_STATUS,
        services::NMPC_PLAN,
        services::RADAR,
        services::AIS,
        services::TRACKS,
        services::HAZARDS,
        services::COLREGS,
    ]
}

fn topic_defs() -> Vec<TopicDef> {
    fn def<T: Wire + Serialize + Default>(spec: ServiceSpec) -> TopicDef {
        TopicDef::new::<T>(spec.name, type_name_of::<T>())
    }
    let s = logged_services();
    vec![
        def::<ClockTick>(s[0]),
        def::<VesselStateSample>(s[1]),
        def::<AppliedForces>(s[2]),
        def::<VesselStateSample>(s[3]),
        def::<TrueDisturbance>(s[4]),
        def::<TargetShips>(s[5]),
        def::<GuidanceReference>(s[6]),
        def::<ControlCommand>(s[7]),
        def::<ControlCommand>(s[8]),
        def::<DisturbanceEstimate>(s[9]),
        def::<NmpcStatus>(s[10]),
        def::<NmpcPlan>(s[11]),
        def::<RadarScan>(s[12]),
        def::<AisReports>(s[13]),
        def::<TrackList>(s[14]),
        def::<GroundingPoints>(s[15]),
        def::<ColregStatus>(s[16]),
    ]
}

fn log_header(h: &SampleHeader) -> LogHeader {
    LogHeader {
        seq: h.seq,
        tick: h.tick,
        sim_time_s: h.sim_time_ns as f64 * 1e-9,
        publisher: ProcessRole::from_u32(h.publisher_role).map_or("unknown", ProcessRole::name),
    }
}

impl<T: Wire + Serialize> Topic<T> {
    fn open(bus: &Bus, index: usize) -> Result<Self, BusError> {
        Ok(Self {
            sub: bus.subscriber(logged_services()[index], RECORDER_BUFFER)?,
            index,
        })
    }

    fn drain(
        &mut self,
        orderer: &mut TickOrderer,
        mut also: impl FnMut(&SampleHeader, &T),
    ) -> Result<usize, BusError> {
        let index = self.index;
        self.sub.drain(|h, v| {
            orderer.push(PendingMessage::encode(
                index,
                log_header(h),
                h.publisher_role,
                h.sim_time_ns,
                v,
            ));
            also(h, v);
        })
    }
}

/// All subscriptions of the recorder.
pub struct RecorderPorts {
    bus: Bus,
    state: Topic<VesselStateSample>,
    applied: Topic<AppliedForces>,
    truth: Topic<VesselStateSample>,
    disturbance: Topic<TrueDisturbance>,
    targets: Topic<TargetShips>,
    guidance: Topic<GuidanceReference>,
    command: Topic<ControlCommand>,
    baseline: Topic<ControlCommand>,
    estimate: Topic<DisturbanceEstimate>,
    nmpc_status: Topic<NmpcStatus>,
    nmpc_plan: Topic<NmpcPlan>,
    radar: Topic<RadarScan>,
    ais: Topic<AisReports>,
    tracks: Topic<TrackList>,
    hazards: Topic<GroundingPoints>,
    colregs: Topic<ColregStatus>,
    health: Sub<Heartbeat>,
}

impl RecorderPorts {
    /// Opens every subscription (before announcing readiness, so nothing of tick 0 is missed).
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Recorder, prefix)?;
        Ok(Self {
            state: Topic::open(&bus, 1)?,
            applied: Topic::open(&bus, 2)?,
            truth: Topic::open(&bus, 3)?,
            disturbance: Topic::open(&bus, 4)?,
            targets: Topic::open(&bus, 5)?,
            guidance: Topic::open(&bus, 6)?,
            command: Topic::open(&bus, 7)?,
            baseline: Topic::open(&bus, 8)?,
            estimate: Topic::open(&bus, 9)?,
            nmpc_status: Topic::open(&bus, 10)?,
            nmpc_plan: Topic::open(&bus, 11)?,
            radar: Topic::open(&bus, 12)?,
            ais: Topic::open(&bus, 13)?,
            tracks: Topic::open(&bus, 14)?,
            hazards: Topic::open(&bus, 15)?,
            colregs: Topic::open(&bus, 16)?,
            health: bus.subscriber(services::HEALTH, RECORDER_BUFFER)?,
            bus,
        })
    }

    fn drain_all(&mut self, orderer: &mut TickOrderer, c: &mut Collector) -> Result<(), BusError> {
        self.state.drain(orderer, |_, _| {})?;
        self.applied.drain(orderer, |_, _| {})?;
        self.truth
            .drain(orderer, |h, v| c.own_truth(h.sim_time_ns, v))?;
        self.disturbance
            .drain(orderer, |h, v| c.true_disturbance(h.tick, v))?;
        self.targets
            .drain(orderer, |h, v| c.targets(h.sim_time_ns, v))?;
        self.guidance.drain(orderer, |_, _| {})?;
        self.command
            .drain(orderer, |h, v| c.command(h.sim_time_ns, v))?;
        self.baseline.drain(orderer, |_, _| {})?;
        self.estimate.drain(orderer, |h, v| c.estimate(h.tick, v))?;
        self.nmpc_status.drain(orderer, |_, v| c.nmpc.push(*v))?;
        self.nmpc_plan.drain(orderer, |_, _| {})?;
        self.radar.drain(orderer, |_, _| {})?;
        self.ais.drain(orderer, |_, _| {})?;
        self.tracks
            .drain(orderer, |h, v| c.tracks(h.sim_time_ns, v))?;
        self.hazards.drain(orderer, |_, _| {})?;
        self.colregs
            .drain(orderer, |h, v| c.colregs(h.sim_time_ns, v))?;
        self.health.drain(|_, h| c.heartbeat(h))?;
        Ok(())
    }
}

fn write_all(log: &mut McapLog, msgs: Vec<PendingMessage>) -> Result<(), LogWriteError> {
    msgs.iter().try_for_each(|m| log.write(m))
}

/// Records the run until its final tick (or a stop request), then writes `run.mcap`,
/// `summary.json`, `trajectory.png` and `states.png` into `out_dir`.
///
/// # Errors
/// [`RecorderError`]; the outputs are still written where possible.
pub fn run(
    scenario: &Scenario,
    mut ports: RecorderPorts,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(), RecorderError> {
    let mut log = McapLog::create(&out_dir.join("run.mcap"), &topic_defs())?;
    let mut health = HealthReporter::new(&ports.bus)?;
    let mut collector = Collector::new(scenario);
    let mut orderer = TickOrderer::default();
    let lockstep = scenario.clock.mode == ClockMode::Lockstep;
    let mut participant = if lockstep {
        Some(LockstepParticipant::new(&ports.bus)?)
    } else {
        None
    };
    let mut clock: Option<Sub<ClockTick>> = if lockstep {
        None
    } else {
        Some(ports.bus.subscriber(services::CLOCK, RECORDER_BUFFER)?)
    };
    health.set_state(HealthState::Running);
    let mut started: Option<Instant> = None;
    let mut completed = false;
    let mut last_sim_ns = 0;
    while !stop.load(Ordering::Relaxed) {
        let cycle = Instant::now();
        let mut ticks = Vec::new();
        if let Some(p) = participant.as_mut() {
            if let Some(t) = p.next_tick(Duration::from_millis(100))? {
                ticks.push(t);
            }
        } else if let Some(c) = clock.as_mut() {
            // Realtime: wake on ticks, at most every few milliseconds of work.
            c.wait(Duration::from_millis(20));
            c.drain(|h, t| {
                orderer.push(PendingMessage::encode(
                    0,
                    log_header(h),
                    h.publisher_role,
                    h.sim_time_ns,
                    t,
                ));
                ticks.push(*t);
            })?;
        }
        if ticks.is_empty() {
            health.publish_if_due();
            continue;
        }
        started.get_or_insert_with(Instant::now);
        ports.drain_all(&mut orderer, &mut collector)?;
        let mut final_tick = false;
        for t in &ticks {
            if lockstep {
                let header = LogHeader {
                    seq: t.tick,
                    tick: t.tick,
                    sim_time_s: t.sim_time_ns as f64 * 1e-9,
                    publisher: ProcessRole::Plant.name(),
                };
                orderer.push(PendingMessage::encode(
                    0,
                    header,
                    ProcessRole::Plant as u32,
                    t.sim_time_ns,
                    t,
                ));
            }
            last_sim_ns = t.sim_time_ns;
            final_tick |= t.flags & TICK_FLAG_FINAL != 0;
        }
        let newest = ticks.iter().map(|t| t.tick).max().unwrap_or(0);
        if lockstep {
            // Everything of earlier ticks has arrived: their publishers acknowledged before
            // this tick was sent.
            if let Some(complete) = newest.checked_sub(1) {
                write_all(&mut log, orderer.release_through(complete))?;
            }
            if let Some(p) = participant.as_mut() {
                for t in &ticks {
                    p.done(t)?;
                }
            }
        } else {
            write_all(&mut log, orderer.release_all())?;
        }
        health.cycle(last_sim_ns, cycle.elapsed());
        if final_tick {
            completed = true;
            break;
        }
    }
    // Simulated time is over at the final tick: the grace period below is not part of the run.
    let wall_time_s = started.map_or(0.0, |s| s.elapsed().as_secs_f64());
    if !lockstep {
        // Late samples of the last ticks (slow publishers) still belong in the log.
        std::thread::sleep(Duration::from_millis(200));
    }
    ports.drain_all(&mut orderer, &mut collector)?;
    write_all(&mut log, orderer.release_all())?;
    let messages = log.finish()?;
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    write_outputs(
        scenario,
        collector,
        wall_time_s,
        completed,
        messages,
        out_dir,
    )
}

fn write_outputs(
    scenario: &Scenario,
    collector: Collector,
    wall_time_s: f64,
    completed: bool,
    messages: u64,
    out_dir: &Path,
) -> Result<(), RecorderError> {
    let nmpc =
        (!collector.nmpc.is_empty()).then(|| fairway_nmpc::summary::summarize(&collector.nmpc));
    let observer =
        controller_stats::observer_summary(&collector.estimates, &collector.true_disturbance);
    let track_lists = collector.track_lists.clone();
    let (mut run, health) = collector.finish(wall_time_s, completed);
    let tracking = crate::tracking_stats::tracking_summary(&track_lists, &run.targets);
    let hazards = match fairway_scenario::convert::chart_hazards(scenario) {
        Ok(h) => h,
        Err(e) => {
            tracing::error!("grounding metrics left null, chart not drawn: {e}");
            None
        }
    };
    if let Some(h) = &hazards {
        let (grounded, min_m) = crate::metrics::grounding(&run, h);
        run.grounded = Some(grounded);
        run.min_grounding_distance_m = min_m;
    }
    let (_, colregs_skipped) = crate::metrics::colregs(&run);
    if colregs_skipped > 0 {
        tracing::warn!(
            "colregs: {colregs_skipped} classification samples skipped (bad code or time)"
        );
    }
    let summary = summarize(&run, &crate::collect::thresholds(scenario));
    let mut json = serde_json::to_value(&summary).unwrap_or_default();
    if let Some(obj) = json.as_object_mut() {
        obj.insert(
            "log".into(),
            serde_json::json!({ "file": "run.mcap", "format": "mcap", "messages": messages }),
        );
        obj.insert(
            "processes".into(),
            serde_json::to_value(&health).unwrap_or_default(),
        );
        if let Some(n) = nmpc {
            obj.insert("nmpc".into(), serde_json::to_value(n).unwrap_or_default());
        }
        if let Some(t) = tracking {
            obj.insert(
                "tracking".into(),
                serde_json::to_value(t).unwrap_or_default(),
            );
        }
        if let Some(o) = observer {
            obj.insert(
                "observer".into(),
                serde_json::to_value(o).unwrap_or_default(),
            );
        }
    }
    let path = out_dir.join("summary.json");
    let text = serde_json::to_string_pretty(&json).unwrap_or_default() + "\n";
    std::fs::write(&path, text).map_err(|e| RecorderError::Output {
        path: path.clone(),
        detail: e.to_string(),
    })?;
    let mut first_error = None;
    for (name, result) in [
        (
            "trajectory.png",
            plot_trajectory_on_chart(&run, hazards.as_ref(), &out_dir.join("trajectory.png")),
        ),
        ("states.png", plot_states(&run, &out_dir.join("states.png"))),
    ] {
        if let Err(e) = result {
            tracing::error!("{name}: {e}");
            first_error.get_or_insert(RecorderError::Output {
                path: out_dir.join(name),
                detail: e.to_string(),
            });
        }
    }
    tracing::info!(
        "wrote {} ({} messages), summary.json, plots",
        out_dir.join("run.mcap").display(),
        messages
    );
    first_error.map_or(Ok(()), Err)
}
