//! Service names and their settings, in one table so every process opens a service with the
//! same parameters (iceoryx2 refuses an open whose requirements exceed the creator's settings).
//!
//! Every data service has an event service of the same name beside it: a publisher notifies
//! after each send so consumers sleep instead of polling.

/// Settings of one publish-subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceSpec {
    /// Service name (without the run prefix, which lives in the iceoryx2 config).
    pub name: &'static str,
    /// Maximum publishers. 1 for plant-side services: a simulator and a hardware bridge can
    /// never publish at once (the second gets `ExceedsMaxSupportedPublishers`).
    pub max_publishers: usize,
    /// Deepest subscriber buffer allowed; the recorder asks for the deepest one.
    pub max_buffer: usize,
    /// Samples a late subscriber receives on connect.
    pub history: usize,
}

const fn single(name: &'static str) -> ServiceSpec {
    ServiceSpec {
        name,
        max_publishers: 1,
        max_buffer: RECORDER_BUFFER,
        history: 1,
    }
}

/// Buffer depth the recorder uses: in lockstep it holds far more than one tick of samples.
pub const RECORDER_BUFFER: usize = 512;

/// Maximum subscribers of any service.
pub const MAX_SUBSCRIBERS: usize = 16;

/// Maximum nodes attached to any service.
pub const MAX_NODES: usize = 32;

/// Clock tick; plant -> everyone.
pub const CLOCK: ServiceSpec = single("fairway/clock");
/// Lockstep acknowledgements; every participant -> plant.
pub const CLOCK_DONE: ServiceSpec = ServiceSpec {
    name: "fairway/clock/done",
    max_publishers: 16,
    max_buffer: 256,
    history: 0,
};
/// Lockstep holds; plant -> supervisor: the tick the plant has finished and holds at until the
/// supervisor acknowledges it (faults and restarts happen between ticks, so they are reproducible).
pub const CLOCK_HOLD: ServiceSpec = ServiceSpec {
    name: "fairway/clock/hold",
    max_publishers: 1,
    max_buffer: 16,
    history: 0,
};
/// Measured own-ship state; plant or bridge -> consumers.
pub const OWNSHIP_STATE: ServiceSpec = single("fairway/ownship/state");
/// Applied actuator forces; plant or bridge -> observer, recorder.
pub const OWNSHIP_APPLIED: ServiceSpec = single("fairway/ownship/applied");
/// True own-ship state; plant -> recorder only.
pub const TRUTH_OWNSHIP: ServiceSpec = single("fairway/truth/ownship");
/// True disturbance; plant -> recorder only.
pub const TRUTH_DISTURBANCE: ServiceSpec = single("fairway/truth/disturbance");
/// True target states; plant -> recorder (and, until tracking exists, the controllers).
pub const TRUTH_TARGETS: ServiceSpec = single("fairway/truth/targets");
/// Guidance reference; guidance -> controllers.
pub const GUIDANCE: ServiceSpec = single("fairway/guidance");
/// The command the plant applies; helm (its only publisher) -> plant or bridge.
pub const CONTROL_COMMAND: ServiceSpec = single("fairway/control/command");
/// The baseline's proposal; baseline -> helm.
pub const CONTROL_BASELINE: ServiceSpec = single("fairway/control/baseline");
/// The NMPC's proposal; NMPC -> helm.
pub const CONTROL_NMPC: ServiceSpec = single("fairway/control/nmpc");
/// The helm's decision (source in charge and why); helm -> recorder.
pub const HELM_DECISION: ServiceSpec = single("fairway/helm/decision");
/// Disturbance estimate; observer -> NMPC, recorder.
pub const DISTURBANCE: ServiceSpec = single("fairway/disturbance");
/// NMPC solver status; NMPC -> recorder.
pub const NMPC_STATUS: ServiceSpec = single("fairway/nmpc/status");
/// NMPC predicted trajectory; NMPC -> recorder.
pub const NMPC_PLAN: ServiceSpec = single("fairway/nmpc/plan");
/// Radar scans; plant (radar model) or bridge -> tracking, recorder.
pub const RADAR: ServiceSpec = single("fairway/sensors/radar");
/// AIS position reports; plant (AIS model) or bridge -> tracking, recorder.
pub const AIS: ServiceSpec = single("fairway/sensors/ais");
/// Target tracks; tracking -> guidance, recorder.
pub const TRACKS: ServiceSpec = single("fairway/tracks");
/// Closest grounding points; tracking (chart lookup) -> guidance, recorder.
pub const HAZARDS: ServiceSpec = single("fairway/hazards");
/// COLREG classification per track; guidance -> recorder.
pub const COLREGS: ServiceSpec = single("fairway/guidance/colregs");
/// Heartbeats; every process -> supervisor, recorder.
pub const HEALTH: ServiceSpec = ServiceSpec {
    name: "fairway/health",
    max_publishers: 16,
    max_buffer: RECORDER_BUFFER,
    history: 0,
};

/// Every service, in the canonical order the recorder writes them.
pub const ALL: [ServiceSpec; 22] = [
    CLOCK,
    CLOCK_DONE,
    CLOCK_HOLD,
    OWNSHIP_STATE,
    OWNSHIP_APPLIED,
    TRUTH_OWNSHIP,
    TRUTH_DISTURBANCE,
    TRUTH_TARGETS,
    GUIDANCE,
    CONTROL_COMMAND,
    CONTROL_BASELINE,
    CONTROL_NMPC,
    HELM_DECISION,
    DISTURBANCE,
    NMPC_STATUS,
    NMPC_PLAN,
    RADAR,
    AIS,
    TRACKS,
    HAZARDS,
    COLREGS,
    HEALTH,
];
