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

use crate::{Bus, BusError, Pub, Stamp, Sub};
use core::time::Duration;
use fairway_types::{services, ClockTick, ProcessRole, TickDone, DONE_FLAG_READY};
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

/// Plant side: waits for the participants.
pub struct LockstepCoordinator {
    done: Sub<TickDone>,
    expected: Vec<ProcessRole>,
    stall_timeout: Duration,
}

impl LockstepCoordinator {
    /// Subscribes to acknowledgements from `expected` roles; gives up after `stall_timeout` of
    /// silence from any of them.
    ///
    /// # Errors
    /// [`BusError`] when the service cannot be opened.
    pub fn new(
        bus: &Bus,
        expected: Vec<ProcessRole>,
        stall_timeout: Duration,
    ) -> Result<Self, BusError> {
        Ok(Self {
            done: bus.subscriber(services::CLOCK_DONE, services::CLOCK_DONE.max_buffer)?,
            expected,
            stall_timeout,
        })
    }

    /// The roles this coordinator waits for.
    pub fn expected(&self) -> &[ProcessRole] {
        &self.expected
    }

    /// Blocks until every expected role has announced it is ready.
    ///
    /// # Errors
    /// [`LockstepError::Stalled`] after the stall timeout, [`LockstepError::Stopped`] on stop.
    pub fn wait_ready(&mut self, stop: &AtomicBool) -> Result<(), LockstepError> {
        self.wait_for(u64::MAX, stop, |d| d.flags & DONE_FLAG_READY != 0)
    }

    /// Blocks until every expected role has acknowledged `tick`.
    ///
    /// # Errors
    /// As [`LockstepCoordinator::wait_ready`].
    pub fn wait_done(&mut self, tick: u64, stop: &AtomicBool) -> Result<(), LockstepError> {
        self.wait_for(tick, stop, |d| {
            d.flags & DONE_FLAG_READY == 0 && d.tick == tick
        })
    }

    fn wait_for(
        &mut self,
        tick: u64,
        stop: &AtomicBool,
        matches: impl Fn(&TickDone) -> bool,
    ) -> Result<(), LockstepError> {
        let mut pending = self.expected.clone();
        let start = Instant::now();
        loop {
            self.done.drain(|_, d| {
                if matches(d) {
                    pending.retain(|r| *r as u32 != d.role);
                }
            })?;
            if pending.is_empty() {
                return Ok(());
            }
            if stop.load(Ordering::Relaxed) {
                return Err(LockstepError::Stopped);
            }
            if start.elapsed() > self.stall_timeout {
                return Err(LockstepError::Stalled {
                    tick,
                    missing: pending,
                    waited_s: start.elapsed().as_secs_f64(),
                });
            }
            self.done.wait(POLL_SLICE);
        }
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
                },
            )?;
            self.last_announce = Some(Instant::now());
        }
        Ok(())
    }

    /// Waits for the next tick, announcing readiness until the first one arrives.
    /// Returns `None` when `timeout` passes without a tick (call again; check your stop flag).
    ///
    /// # Errors
    /// [`BusError`].
    pub fn next_tick(&mut self, timeout: Duration) -> Result<Option<ClockTick>, BusError> {
        let start = Instant::now();
        loop {
            self.announce_if_due()?;
            let queue = &mut self.queue;
            self.clock.drain(|_, t| queue.push_back(*t))?;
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
            },
        )?;
        Ok(())
    }
}
