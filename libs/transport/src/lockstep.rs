//! The lockstep clock protocol.
//!
//! The plant publishes the samples of tick k, then the [`ClockTick`] k, and waits until every
//! participant has acknowledged k on `fairway/clock/done`. A participant handles each tick in
//! order: it reads the samples of that tick (already in its buffers, since they were sent before
//! the tick), publishes what it derives from them, and only then acknowledges. So the plant
//! integrates step k with the command computed from the state of tick k, in every run: the
//! result is deterministic and runs as fast as the slowest participant allows.
//!
//! Start-up: participants announce [`DONE_FLAG_READY`] (repeatedly, until tick 0 arrives, since
//! the plant's subscriber may not exist yet); the plant starts once every expected role is ready.
//!
//! Faults: when the supervisor is among the expected roles it never acknowledges ticks; instead
//! it names a tick to hold at (`hold_tick`). After every participant has acknowledged that tick
//! the plant publishes it on `fairway/clock/hold` and waits for the supervisor's
//! acknowledgement, which names the next hold. Between the two the supervisor kills, stops,
//! resumes or restarts processes, so every fault lands between the same two ticks in every run.
//! A process that leaves (killed, stopped) is announced with [`DONE_FLAG_LEAVE`] and no longer
//! waited for; one that comes back is announced with [`DONE_FLAG_JOIN`] during a hold, and the
//! hold lasts until it is ready (a restart) or has acknowledged the held tick (a resumed
//! process, which skips the ticks it slept through). The supervisor may ask for an earlier hold
//! at any time with [`DONE_FLAG_HOLD`] (an unplanned crash).

use crate::{Bus, BusError, Pub, Stamp, Sub};
use core::time::Duration;
use fairway_types::{
    services, ClockTick, ProcessRole, TickDone, DONE_FLAG_HOLD, DONE_FLAG_JOIN, DONE_FLAG_LEAVE,
    DONE_FLAG_READY,
};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How long a participant waits per wake-up before it checks the stop flag again.
const POLL_SLICE: Duration = Duration::from_millis(50);

/// Errors of the lockstep protocol.
#[derive(Debug, thiserror::Error)]
pub enum LockstepError {
    /// Transport failure.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// Some participants never answered within the stall timeout.
    #[error("lockstep stalled for {waited_s:.1} s at tick {tick}: no answer from {missing:?}")]
    Stalled {
        /// Tick waited for (`u64::MAX` while waiting for ready).
        tick: u64,
        /// Roles that did not answer.
        missing: Vec<ProcessRole>,
        /// Wall time waited \[s\].
        waited_s: f64,
    },
    /// The process was asked to stop while waiting.
    #[error("stop requested")]
    Stopped,
}

/// Plant side: waits for the participants (and, at holds, for the supervisor).
pub struct LockstepCoordinator {
    done: Sub<TickDone>,
    hold: Option<Pub<ClockTick>>,
    expected: Vec<ProcessRole>,
    joining: Vec<ProcessRole>,
    next_hold: Option<u64>,
    stall_timeout: Duration,
}

/// What one wait is waiting for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    Ready,
    Tick(u64),
    Hold(u64),
}

impl LockstepCoordinator {
    /// Subscribes to acknowledgements from `expected` roles; gives up after `stall_timeout` of
    /// silence from any of them. With [`ProcessRole::Supervisor`] among them the supervisor holds
    /// the clock between ticks (see the module docs) and is never waited for otherwise.
    ///
    /// # Errors
    /// [`BusError`] when the service cannot be opened.
    pub fn new(
        bus: &Bus,
        mut expected: Vec<ProcessRole>,
        stall_timeout: Duration,
    ) -> Result<Self, BusError> {
        let supervised = expected.contains(&ProcessRole::Supervisor);
        expected.retain(|r| *r != ProcessRole::Supervisor);
        Ok(Self {
            done: bus.subscriber(services::CLOCK_DONE, services::CLOCK_DONE.max_buffer)?,
            hold: if supervised {
                Some(bus.publisher(services::CLOCK_HOLD)?)
            } else {
                None
            },
            expected,
            joining: Vec::new(),
            next_hold: None,
            stall_timeout,
        })
    }

    /// The roles this coordinator waits for each tick (it changes as processes leave and join).
    pub fn expected(&self) -> &[ProcessRole] {
        &self.expected
    }

    /// Blocks until every expected role (and the supervisor, when it holds the clock) has
    /// announced it is ready.
    ///
    /// # Errors
    /// [`LockstepError::Stalled`] after the stall timeout, [`LockstepError::Stopped`] on stop.
    pub fn wait_ready(&mut self, stop: &AtomicBool) -> Result<(), LockstepError> {
        self.wait_for(Phase::Ready, stop)
    }

    /// Blocks until every expected role has acknowledged `tick`, then, when the supervisor asked
    /// for a hold at or before `tick`, publishes the hold and waits for its acknowledgement.
    ///
    /// # Errors
    /// As [`LockstepCoordinator::wait_ready`].
    pub fn wait_done(&mut self, tick: u64, stop: &AtomicBool) -> Result<(), LockstepError> {
        self.wait_for(Phase::Tick(tick), stop)?;
        if self.next_hold.is_some_and(|h| h <= tick) {
            if let Some(hold) = self.hold.as_mut() {
                self.next_hold = None;
                hold.send(
                    crate::Stamp::at(0, tick),
                    &ClockTick {
                        tick,
                        ..Default::default()
                    },
                )?;
                self.wait_for(Phase::Hold(tick), stop)?;
            }
        }
        Ok(())
    }

    fn wait_for(&mut self, phase: Phase, stop: &AtomicBool) -> Result<(), LockstepError> {
        let mut pending: Vec<ProcessRole> = match phase {
            Phase::Hold(_) => vec![ProcessRole::Supervisor],
            Phase::Ready if self.hold.is_some() => {
                let mut all = self.expected.clone();
                all.push(ProcessRole::Supervisor);
                all
            }
            _ => self.expected.clone(),
        };
        let start = Instant::now();
        let mut early = Vec::new();
        loop {
            let (expected, joining, next_hold) =
                (&mut self.expected, &mut self.joining, &mut self.next_hold);
            self.done.drain(|_, d| {
                handle(
                    phase,
                    d,
                    expected,
                    joining,
                    &mut early,
                    next_hold,
                    &mut pending,
                );
            })?;
            // A hold ends once the supervisor has answered and whoever rejoins is back.
            if pending.is_empty() && (!matches!(phase, Phase::Hold(_)) || self.joining.is_empty()) {
                return Ok(());
            }
            if stop.load(Ordering::Relaxed) {
                return Err(LockstepError::Stopped);
            }
            if start.elapsed() > self.stall_timeout {
                let mut missing = pending;
                missing.extend(self.joining.iter().copied());
                return Err(LockstepError::Stalled {
                    tick: match phase {
                        Phase::Ready => u64::MAX,
                        Phase::Tick(t) | Phase::Hold(t) => t,
                    },
                    missing,
                    waited_s: start.elapsed().as_secs_f64(),
                });
            }
            self.done.wait(POLL_SLICE);
        }
    }
}

/// Applies one acknowledgement or notice to the barrier's membership and to `pending`.
fn handle(
    phase: Phase,
    d: &TickDone,
    expected: &mut Vec<ProcessRole>,
    joining: &mut Vec<ProcessRole>,
    early: &mut Vec<ProcessRole>,
    next_hold: &mut Option<u64>,
    pending: &mut Vec<ProcessRole>,
) {
    let Some(role) = ProcessRole::from_u32(d.role) else {
        tracing::warn!("lockstep: acknowledgement from unknown role {}", d.role);
        return;
    };
    let ready = d.flags & DONE_FLAG_READY != 0;
    if role == ProcessRole::Supervisor {
        let answers = match phase {
            Phase::Ready => ready,
            Phase::Hold(t) => !ready && d.flags & DONE_FLAG_HOLD == 0 && d.tick == t,
            Phase::Tick(_) => false,
        };
        if answers {
            // The answer names the next hold (0: none).
            *next_hold = (d.hold_tick != 0).then_some(d.hold_tick);
        } else if d.flags & DONE_FLAG_HOLD != 0 {
            // A request may only bring the next hold forward.
            *next_hold = Some(next_hold.map_or(d.hold_tick, |h| h.min(d.hold_tick)));
        }
        if answers {
            pending.retain(|r| *r != role);
        }
        return;
    }
    if d.flags & DONE_FLAG_LEAVE != 0 {
        tracing::info!("lockstep: {} left the barrier", role.name());
        expected.retain(|r| *r != role);
        joining.retain(|r| *r != role);
        pending.retain(|r| *r != role);
        return;
    }
    let acks_hold = matches!(phase, Phase::Hold(t) if !ready && d.tick == t);
    let joins = |expected: &mut Vec<ProcessRole>| {
        tracing::info!("lockstep: {} joined the barrier", role.name());
        expected.push(role);
    };
    if d.flags & DONE_FLAG_JOIN != 0 {
        // Samples of different publishers may be drained in any order: the newcomer's
        // answer may have come before the supervisor's notice.
        if early.contains(&role) {
            early.retain(|r| *r != role);
            joins(expected);
        } else if !joining.contains(&role) && !expected.contains(&role) {
            joining.push(role);
        }
        return;
    }
    if (ready || acks_hold) && !expected.contains(&role) {
        if joining.contains(&role) {
            joining.retain(|r| *r != role);
            joins(expected);
        } else if acks_hold || matches!(phase, Phase::Hold(_)) {
            early.push(role);
        }
        return;
    }
    let matches = match phase {
        Phase::Ready => ready,
        Phase::Tick(t) => !ready && d.tick == t,
        Phase::Hold(_) => false,
    };
    if matches {
        pending.retain(|r| *r != role);
    }
}

/// Participant side: receives ticks in order and acknowledges them.
pub struct LockstepParticipant {
    clock: Sub<ClockTick>,
    done: Pub<TickDone>,
    role: ProcessRole,
    queue: VecDeque<ClockTick>,
    started: bool,
    last_announce: Option<Instant>,
    created_mono_ns: u64,
}

impl LockstepParticipant {
    /// Subscribes to the clock and opens the acknowledgement publisher.
    ///
    /// # Errors
    /// [`BusError`] when a service cannot be opened.
    pub fn new(bus: &Bus) -> Result<Self, BusError> {
        Ok(Self {
            clock: bus.subscriber(services::CLOCK, 64)?,
            done: bus.publisher(services::CLOCK_DONE)?,
            role: bus.role(),
            queue: VecDeque::new(),
            started: false,
            last_announce: None,
            created_mono_ns: crate::mono_now_ns(),
        })
    }

    fn announce_if_due(&mut self) -> Result<(), BusError> {
        let due = self.last_announce.is_none_or(|t| t.elapsed() >= POLL_SLICE);
        if !self.started && due {
            self.done.send(
                Stamp::default(),
                &TickDone {
                    tick: 0,
                    role: self.role as u32,
                    flags: DONE_FLAG_READY,
                    hold_tick: 0,
                },
            )?;
            self.last_announce = Some(Instant::now());
        }
        Ok(())
    }

    /// Waits for the next tick, announcing readiness until the first one arrives.
    /// Returns `None` when `timeout` passes without a tick (call again; check your stop flag).
    ///
    /// A tick published before this participant existed (the clock's history, seen by a
    /// restarted process) is dropped: it belongs to the barrier this process was not part of.
    /// More than one tick waiting means the process was out of the barrier (stopped): it goes on
    /// with the newest and says how many it skipped.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn next_tick(&mut self, timeout: Duration) -> Result<Option<ClockTick>, BusError> {
        let start = Instant::now();
        loop {
            self.announce_if_due()?;
            let (queue, created) = (&mut self.queue, self.created_mono_ns);
            self.clock.drain(|h, t| {
                if h.publish_mono_ns >= created {
                    queue.push_back(*t);
                }
            })?;
            if self.queue.len() > 1 {
                tracing::warn!(
                    "lockstep: {} ticks arrived at once (this process was out of the barrier): going on with the newest",
                    self.queue.len()
                );
                let newest = self.queue.pop_back();
                self.queue.clear();
                self.queue.extend(newest);
            }
            if let Some(t) = self.queue.pop_front() {
                self.started = true;
                return Ok(Some(t));
            }
            let left = timeout.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Ok(None);
            }
            self.clock.wait(left.min(POLL_SLICE));
        }
    }

    /// Acknowledges `tick`: everything this participant derives from it has been published.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn done(&mut self, tick: &ClockTick) -> Result<(), BusError> {
        self.done.send(
            Stamp::at(tick.sim_time_ns, tick.tick),
            &TickDone {
                tick: tick.tick,
                role: self.role as u32,
                flags: 0,
                hold_tick: 0,
            },
        )?;
        Ok(())
    }
}

/// Supervisor side: holds the clock between ticks and tells the plant who leaves and joins.
pub struct LockstepHolder {
    hold: Sub<ClockTick>,
    done: Pub<TickDone>,
}

impl LockstepHolder {
    /// Opens the hold subscription and the acknowledgement publisher on the supervisor's `bus`.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn new(bus: &Bus) -> Result<Self, BusError> {
        Ok(Self {
            hold: bus.subscriber(services::CLOCK_HOLD, services::CLOCK_HOLD.max_buffer)?,
            done: bus.publisher(services::CLOCK_DONE)?,
        })
    }

    fn send(
        &mut self,
        role: ProcessRole,
        tick: u64,
        flags: u32,
        hold_tick: u64,
    ) -> Result<(), BusError> {
        self.done
            .send(
                Stamp::at(0, tick),
                &TickDone {
                    tick,
                    role: role as u32,
                    flags,
                    hold_tick,
                },
            )
            .map(|_| ())
    }

    /// Ready, with the first tick to hold at (0 = none); send until the first tick arrives.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn ready(&mut self, first_hold: u64) -> Result<(), BusError> {
        self.send(ProcessRole::Supervisor, 0, DONE_FLAG_READY, first_hold)
    }

    /// Waits up to `timeout` for the plant to hold; returns the held tick.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn held(&mut self, timeout: Duration) -> Result<Option<u64>, BusError> {
        let mut tick = None;
        self.hold.drain(|_, t| tick = Some(t.tick))?;
        if tick.is_none() && self.hold.wait(timeout) {
            self.hold.drain(|_, t| tick = Some(t.tick))?;
        }
        Ok(tick)
    }

    /// Ends the hold at `tick`; the next one is at `next_hold` (0 = none).
    ///
    /// # Errors
    /// [`BusError`].
    pub fn release(&mut self, tick: u64, next_hold: u64) -> Result<(), BusError> {
        self.send(ProcessRole::Supervisor, tick, 0, next_hold)
    }

    /// Asks for a hold at `tick` (or as soon as possible, if it has passed).
    ///
    /// # Errors
    /// [`BusError`].
    pub fn request_hold(&mut self, tick: u64) -> Result<(), BusError> {
        self.send(ProcessRole::Supervisor, 0, DONE_FLAG_HOLD, tick.max(1))
    }

    /// `role` has left the barrier: the plant stops waiting for it.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn leave(&mut self, role: ProcessRole) -> Result<(), BusError> {
        self.send(role, 0, DONE_FLAG_LEAVE, 0)
    }

    /// `role` rejoins during the current hold.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn join(&mut self, role: ProcessRole) -> Result<(), BusError> {
        self.send(role, 0, DONE_FLAG_JOIN, 0)
    }
}
