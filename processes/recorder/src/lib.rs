//! The recorder: logs every sample of a run to MCAP and, at the end, writes `summary.json`,
//! `trajectory.png` and `states.png`.
//!
//! Layers: [`run_data`] (plain collected data), [`metrics`] (the summary), [`plots`],
//! [`log`] (the MCAP format, documented there), [`collect`] (samples to run data) — none of
//! them knows IPC — and [`ports`], the adapter to the bus.

pub mod collect;
pub mod controller_stats;
pub mod log;
pub mod metrics;
pub mod plots;
pub mod ports;
pub mod run_data;
pub mod tracking_stats;
