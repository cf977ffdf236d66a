//! Fairway's transport adapter: the one place that knows iceoryx2.
//!
//! Processes build a [`Bus`] (one iceoryx2 node, in the run's isolated prefix), open typed
//! [`Pub`]lishers and [`Sub`]scribers from the service table in `fairway_types::services`, and
//! never touch iceoryx2 themselves. Every publisher fills the [`SampleHeader`] (sequence,
//! epoch, timestamps) and notifies the event service of the same name after each send, so
//! consumers block on [`Sub::wait`] instead of polling.
//!
//! [`lockstep`] holds the deterministic clock protocol, [`cleanup`] the shared-memory
//! housekeeping the supervisor does after a run.
//!
//! ```no_run
//! use fairway_transport::{Bus, Stamp};
//! use fairway_types::{services, ProcessRole, VesselStateSample};
//! let bus = Bus::new(ProcessRole::Plant, "fw_demo_")?;
//! let mut state = bus.publisher::<VesselStateSample>(services::OWNSHIP_STATE)?;
//! state.send(Stamp::at(0, 0), &VesselStateSample::default())?;
//! # Ok::<(), fairway_transport::BusError>(())
//! ```

pub mod cleanup;
pub mod cli;
pub mod driver;
pub mod freshness;
pub mod health;
pub mod lockstep;
pub mod shutdown;

use core::fmt::Debug;
use core::time::Duration;
use fairway_types::services::{ServiceSpec, MAX_NODES, MAX_SUBSCRIBERS};
use fairway_types::{ProcessRole, SampleHeader};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

/// The iceoryx2 service flavour Fairway uses between processes.
pub type Ipc = ipc::Service;

/// What a sample type must be to travel: plain, copyable, shared-memory safe.
pub trait Wire: Debug + Copy + ZeroCopySend + 'static {}
impl<T: Debug + Copy + ZeroCopySend + 'static> Wire for T {}

/// The versioned wire name of `T` (e.g. `fairway::ClockTick/v1`).
pub fn type_name_of<T: Wire>() -> &'static str {
    // SAFETY: `type_name` only reads the constant the derive generated for `T`.
    unsafe { <T as ZeroCopySend>::type_name() }
}

/// Errors of the transport. Each names the service it happened on.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// The run prefix is not a valid file-name prefix.
    #[error("invalid iceoryx2 prefix {0:?}: use letters, digits, '_' or '-'")]
    InvalidPrefix(String),
    /// The node could not be created.
    #[error("cannot create iceoryx2 node {name}: {detail}")]
    Node {
        /// Node name.
        name: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// A service could not be opened or created (often: incompatible type version).
    #[error("cannot open service {service}: {detail}")]
    Open {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// A port could not be created (e.g. a second publisher on a single-publisher service).
    #[error("cannot create a port on {service}: {detail}")]
    Port {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// Sending failed.
    #[error("send on {service} failed: {detail}")]
    Send {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// Receiving failed.
    #[error("receive on {service} failed: {detail}")]
    Receive {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
}

/// CLOCK_MONOTONIC now, in nanoseconds (comparable across the processes of one machine).
pub fn mono_now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own; CLOCK_MONOTONIC always exists.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// The iceoryx2 config of a run: the default with the run's file prefix, which keeps parallel
/// runs and tests from ever seeing each other's services.
pub fn config_for_prefix(prefix: &str) -> Result<Config, BusError> {
    let valid = !prefix.is_empty()
        && prefix.len() < 64
        && prefix
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if !valid {
        return Err(BusError::InvalidPrefix(prefix.to_string()));
    }
    let mut config = Config::default();
    config.global.prefix = FileName::new(prefix.as_bytes())
        .map_err(|_| BusError::InvalidPrefix(prefix.to_string()))?;
    Ok(config)
}

/// Time stamps a publisher puts into a header (the rest it fills itself).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stamp {
    /// Simulated time the sample refers to \[ns\].
    pub sim_time_ns: u64,
    /// Clock tick the sample belongs to.
    pub tick: u64,
    /// CLOCK_MONOTONIC ns when the source data was taken; 0 = "now, at publish".
    pub origin_mono_ns: u64,
    /// Trace id; 0 = use the tick.
    pub trace_id: u64,
}

impl Stamp {
    /// A stamp for simulated time `sim_time_ns` at `tick`, originating now.
    pub fn at(sim_time_ns: u64, tick: u64) -> Self {
        Self {
            sim_time_ns,
            tick,
            origin_mono_ns: 0,
            trace_id: 0,
        }
    }

    /// The stamp of a sample derived from `header`: same time, tick, origin and trace.
    pub fn derived_from(header: &SampleHeader) -> Self {
        Self {
            sim_time_ns: header.sim_time_ns,
            tick: header.tick,
            origin_mono_ns: header.origin_mono_ns,
            trace_id: header.trace_id,
        }
    }
}

/// One process's connection to the run: an iceoryx2 node in the run's prefix.
pub struct Bus {
    node: Node<Ipc>,
    role: ProcessRole,
}

impl Debug for Bus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Bus").field("role", &self.role).finish()
    }
}

impl Bus {
    /// Creates the node `role.name()` in the run isolated by `prefix`.
    ///
    /// Signal handling is left to the process ([`shutdown`]), so iceoryx2 installs none.
    ///
    /// # Errors
    /// [`BusError::InvalidPrefix`] or [`BusError::Node`].
    pub fn new(role: ProcessRole, prefix: &str) -> Result<Self, BusError> {
        let config = config_for_prefix(prefix)?;
        let node_error = |detail: String| BusError::Node {
            name: role.name().to_string(),
            detail,
        };
        let name: NodeName = role
            .name()
            .try_into()
            .map_err(|e| node_error(format!("{e:?}")))?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| node_error(format!("{e:?}")))?;
        Ok(Self { node, role })
    }

    /// The role this bus publishes as.
    pub fn role(&self) -> ProcessRole {
        self.role
    }

    fn service_name(spec: &ServiceSpec) -> Result<ServiceName, BusError> {
        spec.name.try_into().map_err(|e| BusError::Open {
            service: spec.name.to_string(),
            detail: format!("{e:?}"),
        })
    }

    fn pubsub<T: Wire>(
        &self,
        spec: ServiceSpec,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, SampleHeader>,
        BusError,
    > {
        self.node
            .service_builder(&Self::service_name(&spec)?)
            .publish_subscribe::<T>()
            .user_header::<SampleHeader>()
            .max_publishers(spec.max_publishers)
            .max_subscribers(MAX_SUBSCRIBERS)
            .max_nodes(MAX_NODES)
            .history_size(spec.history)
            .subscriber_max_buffer_size(spec.max_buffer)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| BusError::Open {
                service: spec.name.to_string(),
                detail: format!("{e:?}"),
            })
    }

    fn event(
        &self,
        spec: ServiceSpec,
    ) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>, BusError> {
        self.node
            .service_builder(&Self::service_name(&spec)?)
            .event()
            .max_notifiers(MAX_SUBSCRIBERS + spec.max_publishers)
            .max_listeners(MAX_SUBSCRIBERS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(|e| BusError::Open {
                service: format!("{} (event)", spec.name),
                detail: format!("{e:?}"),
            })
    }

    /// Opens (or creates) `spec` and a publisher on it.
    ///
    /// # Errors
    /// [`BusError::Open`] when the service exists with another type version or settings,
    /// [`BusError::Port`] when its publishers are all taken.
    pub fn publisher<T: Wire>(&self, spec: ServiceSpec) -> Result<Pub<T>, BusError> {
        let port_error = |detail: String| BusError::Port {
            service: spec.name.to_string(),
            detail,
        };
        let publisher = self
            .pubsub::<T>(spec)?
            .publisher_builder()
            .create()
            .map_err(|e| port_error(format!("{e:?}")))?;
        let notifier = self
            .event(spec)?
            .notifier_builder()
            .create()
            .map_err(|e| port_error(format!("{e:?}")))?;
        Ok(Pub {
            publisher,
            notifier,
            spec,
            seq: 0,
            epoch: new_epoch(),
            role: self.role as u32,
        })
    }

    /// Opens (or creates) `spec` and a subscriber with a buffer of `buffer` samples
    /// (1 = latest value wins; the recorder asks for [`fairway_types::services::RECORDER_BUFFER`]).
    ///
    /// # Errors
    /// As [`Bus::publisher`].
    pub fn subscriber<T: Wire>(
        &self,
        spec: ServiceSpec,
        buffer: usize,
    ) -> Result<Sub<T>, BusError> {
        let port_error = |detail: String| BusError::Port {
            service: spec.name.to_string(),
            detail,
        };
        let subscriber = self
            .pubsub::<T>(spec)?
            .subscriber_builder()
            .buffer_size(buffer.clamp(1, spec.max_buffer))
            .create()
            .map_err(|e| port_error(format!("{e:?}")))?;
        let listener = self
            .event(spec)?
            .listener_builder()
            .create()
            .map_err(|e| port_error(format!("{e:?}")))?;
        Ok(Sub {
            subscriber,
            listener,
            spec,
            latest: None,
            previous: None,
        })
    }
}

/// Epochs are CLOCK_MONOTONIC ns at creation, mixed with the pid so two publishers created in the
/// same nanosecond by different processes still differ.
fn new_epoch() -> u64 {
    mono_now_ns() ^ ((std::process::id() as u64) << 48)
}

/// A typed publisher that stamps headers and wakes listeners.
pub struct Pub<T: Wire> {
    publisher: Publisher<Ipc, T, SampleHeader>,
    notifier: Notifier<Ipc>,
    spec: ServiceSpec,
    seq: u64,
    epoch: u64,
    role: u32,
}

impl<T: Wire> Pub<T> {
    /// Sends `value` with a header built from `stamp`, then notifies listeners.
    ///
    /// # Errors
    /// [`BusError::Send`]; the sequence number still advances so a receiver sees the gap.
    pub fn send(&mut self, stamp: Stamp, value: &T) -> Result<SampleHeader, BusError> {
        let send_error = |detail: String| BusError::Send {
            service: self.spec.name.to_string(),
            detail,
        };
        let now = mono_now_ns();
        let header = SampleHeader {
            seq: self.seq,
            epoch: self.epoch,
            origin_mono_ns: if stamp.origin_mono_ns == 0 {
                now
            } else {
                stamp.origin_mono_ns
            },
            publish_mono_ns: now,
            sim_time_ns: stamp.sim_time_ns,
            tick: stamp.tick,
            trace_id: if stamp.trace_id == 0 {
                stamp.tick
            } else {
                stamp.trace_id
            },
            publisher_role: self.role,
            reserved: 0,
        };
        self.seq += 1;
        let mut sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| send_error(format!("{e:?}")))?;
        *sample.user_header_mut() = header;
        sample
            .write_payload(*value)
            .send()
            .map_err(|e| send_error(format!("{e:?}")))?;
        self.notifier
            .notify()
            .map_err(|e| send_error(format!("notify: {e:?}")))?;
        Ok(header)
    }

    /// The epoch this publisher stamps.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }
}

/// A typed subscriber with its wake-up listener.
pub struct Sub<T: Wire> {
    subscriber: Subscriber<Ipc, T, SampleHeader>,
    listener: Listener<Ipc>,
    spec: ServiceSpec,
    latest: Option<(SampleHeader, T)>,
    previous: Option<(SampleHeader, T)>,
}

impl<T: Wire> Sub<T> {
    /// Calls `f` for every buffered sample, oldest first; returns how many.
    ///
    /// # Errors
    /// [`BusError::Receive`].
    pub fn drain(&mut self, mut f: impl FnMut(&SampleHeader, &T)) -> Result<usize, BusError> {
        let mut n = 0;
        loop {
            let sample = self.subscriber.receive().map_err(|e| BusError::Receive {
                service: self.spec.name.to_string(),
                detail: format!("{e:?}"),
            })?;
            let Some(sample) = sample else { break };
            let header = *sample.user_header();
            let value = *sample.payload();
            f(&header, &value);
            self.previous = self.latest.replace((header, value));
            n += 1;
        }
        Ok(n)
    }

    /// Drains the buffer and returns the newest sample ever received (latest value wins).
    ///
    /// # Errors
    /// [`BusError::Receive`].
    pub fn latest(&mut self) -> Result<Option<(SampleHeader, T)>, BusError> {
        self.drain(|_, _| {})?;
        Ok(self.latest)
    }

    /// Drains the buffer and returns the newest sample that belongs to a tick before `tick`.
    ///
    /// This is how a lockstep participant reads a peer (not the plant) deterministically: at tick
    /// k, every sample of ticks before k is guaranteed to have arrived, one of tick k may or may
    /// not have. A publisher sends at most one sample per tick, so the two newest suffice: open
    /// such a subscriber with a buffer of at least 2.
    ///
    /// # Errors
    /// [`BusError::Receive`].
    pub fn latest_before(&mut self, tick: u64) -> Result<Option<(SampleHeader, T)>, BusError> {
        self.drain(|_, _| {})?;
        Ok([self.latest, self.previous]
            .into_iter()
            .flatten()
            .find(|(h, _)| h.tick < tick))
    }

    /// How a participant reads a peer in either clock mode: in lockstep (`Some(tick)`) the
    /// newest sample of an earlier tick ([`Sub::latest_before`]), in realtime (`None`) the
    /// newest one ([`Sub::latest`]).
    ///
    /// # Errors
    /// [`BusError::Receive`].
    pub fn latest_peer(
        &mut self,
        tick: Option<u64>,
    ) -> Result<Option<(SampleHeader, T)>, BusError> {
        match tick {
            Some(t) => self.latest_before(t),
            None => self.latest(),
        }
    }

    /// Blocks until a publisher notifies or `timeout` passes; true when woken by an event.
    /// Consumes the pending notifications (the samples stay buffered).
    pub fn wait(&self, timeout: Duration) -> bool {
        matches!(self.listener.timed_wait(|_| {}, timeout), Ok(n) if n > 0)
    }

    /// The service this subscriber reads.
    pub fn spec(&self) -> ServiceSpec {
        self.spec
    }
}
