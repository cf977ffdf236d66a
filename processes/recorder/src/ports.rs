//! The recorder's adapter to the bus: subscribes to every logged service with a deep buffer,
//! feeds the log and the [`Collector`], and writes the outputs at the end of the run.

use crate::collect::Collector;
use crate::controller_stats;
use crate::log::{LogWriteError, McapLog, PendingMessage, TickOrderer, TopicDef};
use crate::metrics::{summarize, thresholds, Blocks};
use crate::plots::{plot_states, plot_trajectory_on_chart};
use fairway_runfiles::records::{
    logged_nmpc_status, topic, LogHeader, SolveTimeRecord, SOLVE_TIME_SCHEMA, SOLVE_TIME_TOPIC,
};
use fairway_runfiles::summary::LogFile;
use fairway_runfiles::{RunFileError, RUN_LOG, STATES_PLOT, SUMMARY, TIMING_LOG, TRAJECTORY_PLOT};
use fairway_scenario::{ClockMode, Scenario};
use fairway_transport::lockstep::LockstepParticipant;
use fairway_transport::{health::HealthReporter, type_name_of, Bus, BusError, Sub};
use fairway_types::services::{self, RECORDER_BUFFER};
use fairway_types::*;
use std::borrow::Cow;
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
    /// Writing the summary.
    #[error(transparent)]
    Summary(#[from] RunFileError),
    /// Writing the plots.
    #[error("cannot write {path}: {detail}")]
    Output {
        /// The file.
        path: PathBuf,
        /// The cause.
        detail: String,
    },
}

/// The logged form of a sample: the sample itself, or what the `log with` function of
/// [`logged_services!`] makes of it.
macro_rules! logged_form {
    ($sample:expr) => {
        $sample
    };
    ($sample:expr, $log_with:path) => {
        &$log_with($sample)
    };
}

/// The table of logged services, one line per service:
///
/// `field: WireType = SERVICE [=> collector_method] [, log with function];`
///
/// in the order of the log's channels (after the clock, which comes first and is read in
/// [`run`]: in lockstep through the lockstep participant). `=>` names the [`Collector`] method
/// (`fn(&mut self, &SampleHeader, &WireType)`) that keeps the sample for the summary and the
/// plots; `log with` names a `fn(&WireType) -> WireType` that makes the form the log holds when
/// it must not be the sample as it is. From the table come the channel indices
/// ([`LogChannel`]), the channel definitions ([`topic_defs`]), the subscriptions and their
/// drain.
macro_rules! logged_services {
    ($($field:ident: $wire:ty = $service:ident $(=> $collect:ident)? $(, log with $log_with:path)?;)*) => {
        /// Index of each logged service among the log's channels.
        #[allow(non_camel_case_types)]
        #[derive(Debug, Clone, Copy)]
        enum LogChannel {
            clock,
            $($field,)*
        }

        /// The log's channels, in order.
        fn topic_defs() -> Vec<TopicDef> {
            vec![
                TopicDef::new::<ClockTick>(topic(&services::CLOCK), type_name_of::<ClockTick>()),
                $(TopicDef::new::<$wire>(topic(&services::$service), type_name_of::<$wire>()),)*
            ]
        }

        /// The subscriptions to the logged services (all but the clock).
        struct LoggedSubs {
            $($field: Sub<$wire>,)*
        }

        impl LoggedSubs {
            fn open(bus: &Bus) -> Result<Self, BusError> {
                Ok(Self {
                    $($field: bus.subscriber(services::$service, RECORDER_BUFFER)?,)*
                })
            }

            /// Queues every waiting sample for the log and hands it to the collector.
            fn drain(
                &mut self,
                orderer: &mut TickOrderer,
                collector: &mut Collector,
            ) -> Result<(), BusError> {
                $(
                    self.$field.drain(|h, v| {
                        orderer.push(PendingMessage::encode(
                            LogChannel::$field as usize,
                            log_header(h),
                            h.publisher_role,
                            h.sim_time_ns,
                            logged_form!(v $(, $log_with)?),
                        ));
                        $(collector.$collect(h, v);)?
                    })?;
                )*
                Ok(())
            }
        }
    };
}

// Heartbeats and lockstep acknowledgements are wall-clock driven and would make the log
// nondeterministic: they stay out (heartbeats go to the summary). The NMPC's solve time is a
// wall-clock measurement: the log holds the status with it zeroed, `timing.mcap` holds it.
logged_services! {
    state: VesselStateSample = OWNSHIP_STATE;
    applied: AppliedForces = OWNSHIP_APPLIED => applied;
    truth: VesselStateSample = TRUTH_OWNSHIP => own_truth;
    disturbance: TrueDisturbance = TRUTH_DISTURBANCE => true_disturbance;
    targets: TargetShips = TRUTH_TARGETS => targets;
    guidance: GuidanceReference = GUIDANCE => guidance;
    command: ControlCommand = CONTROL_COMMAND => command;
    baseline: ControlCommand = CONTROL_BASELINE;
    nmpc_proposal: ControlCommand = CONTROL_NMPC;
    helm: HelmDecision = HELM_DECISION => helm;
    estimate: DisturbanceEstimate = DISTURBANCE => estimate;
    nmpc_status: NmpcStatus = NMPC_STATUS => nmpc_status, log with logged_nmpc_status;
    nmpc_plan: NmpcPlan = NMPC_PLAN;
    radar: RadarScan = RADAR;
    ais: AisReports = AIS;
    tracks: TrackList = TRACKS => tracks;
    hazards: GroundingPoints = HAZARDS;
    colregs: ColregStatus = COLREGS => colregs;
}

fn log_header(h: &SampleHeader) -> LogHeader {
    LogHeader {
        seq: h.seq,
        tick: h.tick,
        sim_time_s: h.sim_time_ns as f64 * 1e-9,
        publisher: Cow::Borrowed(
            ProcessRole::from_u32(h.publisher_role).map_or("unknown", ProcessRole::name),
        ),
    }
}

/// All subscriptions of the recorder.
pub struct RecorderPorts {
    bus: Bus,
    logged: LoggedSubs,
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
            logged: LoggedSubs::open(&bus)?,
            health: bus.subscriber(services::HEALTH, RECORDER_BUFFER)?,
            bus,
        })
    }

    fn drain_all(&mut self, orderer: &mut TickOrderer, c: &mut Collector) -> Result<(), BusError> {
        self.logged.drain(orderer, c)?;
        self.health.drain(|_, h| c.heartbeat(h))?;
        Ok(())
    }
}

fn write_all(log: &mut McapLog, msgs: Vec<PendingMessage>) -> Result<(), LogWriteError> {
    msgs.iter().try_for_each(|m| log.write(m))
}

/// `run.mcap` is flushed (its chunk closed and written) every this many simulated ns: a killed
/// recorder loses at most the last 5 s.
pub const FLUSH_EVERY_NS: u64 = 5_000_000_000;

/// Records the run until its final tick (or a stop request), then writes `run.mcap`,
/// `timing.mcap`, `summary.json`, `trajectory.png` and `states.png` into `out_dir`.
///
/// # Errors
/// [`RecorderError`]; the outputs are still written where possible.
pub fn run(
    scenario: &Scenario,
    mut ports: RecorderPorts,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(), RecorderError> {
    let mut log = McapLog::create(&out_dir.join(RUN_LOG), &topic_defs())?;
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
    let mut next_flush_ns = FLUSH_EVERY_NS;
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
                    LogChannel::clock as usize,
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
                    publisher: Cow::Borrowed(ProcessRole::Plant.name()),
                };
                orderer.push(PendingMessage::encode(
                    LogChannel::clock as usize,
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
        // On simulated time, so chunk boundaries (and the bytes) are the same in every
        // lockstep run.
        if last_sim_ns >= next_flush_ns {
            log.flush()?;
            next_flush_ns = (last_sim_ns / FLUSH_EVERY_NS + 1) * FLUSH_EVERY_NS;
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
    let timing_messages = write_timing_log(&out_dir.join(TIMING_LOG), &collector.nmpc)?;
    health.set_state(HealthState::Stopping);
    health.publish_if_due();
    let logs = (
        LogFile::mcap(RUN_LOG, messages),
        LogFile::mcap(TIMING_LOG, timing_messages),
    );
    write_outputs(scenario, collector, wall_time_s, completed, logs, out_dir)
}

/// Writes the NMPC's solve times, one message per status on [`SOLVE_TIME_TOPIC`] with the
/// status's header, in canonical order; returns the number of messages.
fn write_timing_log(
    path: &Path,
    statuses: &[(SampleHeader, NmpcStatus)],
) -> Result<u64, LogWriteError> {
    let topic = TopicDef::new::<SolveTimeRecord>(SOLVE_TIME_TOPIC.into(), SOLVE_TIME_SCHEMA);
    let mut log = McapLog::create(path, &[topic])?;
    let mut orderer = TickOrderer::default();
    for (h, s) in statuses {
        orderer.push(PendingMessage::encode(
            0,
            log_header(h),
            h.publisher_role,
            h.sim_time_ns,
            &SolveTimeRecord::of(s),
        ));
    }
    write_all(&mut log, orderer.release_all())?;
    log.finish()
}

fn write_outputs(
    scenario: &Scenario,
    collector: Collector,
    wall_time_s: f64,
    completed: bool,
    (log, timing_log): (LogFile, LogFile),
    out_dir: &Path,
) -> Result<(), RecorderError> {
    let nmpc = controller_stats::nmpc_summary(collector.nmpc.iter().map(|(_, s)| s));
    let observer =
        controller_stats::observer_summary(&collector.estimates, &collector.true_disturbance);
    let track_lists = collector.track_lists.clone();
    let helm = collector.helm_summary();
    let degraded = helm.map(|h| {
        let primary = if scenario.controller.kind == fairway_scenario::ControllerName::Pid {
            h.baseline_s
        } else {
            h.nmpc_s
        };
        // Any time with anything but the configured controller in charge.
        let others = h.nmpc_s + h.baseline_s + h.mrc_s - primary;
        others > 0.0 || h.plant_mrc_s > 0.0 || h.rejected_proposals > 0 || h.stale_events > 0
    });
    let (mut run, processes) = collector.finish(wall_time_s, completed);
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
    let messages = log.messages;
    let blocks = Blocks {
        log,
        timing_log,
        processes,
        nmpc,
        observer,
        tracking,
        helm,
        degraded,
    };
    summarize(&run, &thresholds(&scenario.evaluation), blocks).write(&out_dir.join(SUMMARY))?;
    let mut first_error = None;
    for (name, result) in [
        (
            TRAJECTORY_PLOT,
            plot_trajectory_on_chart(&run, hazards.as_ref(), &out_dir.join(TRAJECTORY_PLOT)),
        ),
        (STATES_PLOT, plot_states(&run, &out_dir.join(STATES_PLOT))),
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
        "wrote {} ({messages} messages), {TIMING_LOG}, {SUMMARY}, plots",
        out_dir.join(RUN_LOG).display(),
    );
    first_error.map_or(Ok(()), Err)
}
