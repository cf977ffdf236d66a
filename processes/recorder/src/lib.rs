//! The recorder: logs every sample of a run to MCAP (`run.mcap`, and the wall-clock solve
//! times to `timing.mcap`) and, at the end, writes `summary.json`, `trajectory.png` and
//! `states.png`. The files' contract (the summary types, the log format and its reader, the
//! percentile) is `fairway-runfiles`.
//!
//! Layers: [`run_data`] (plain collected data), [`metrics`] (the summary),
//! [`controller_stats`], [`tracking_stats`] and [`seamanship`] (its `nmpc`, `observer`,
//! `tracking` and `seamanship` blocks),
//! [`plots`], [`log`] (writing MCAP), [`collect`] (samples to run data) — none of them knows
//! IPC — and [`ports`], the adapter to the bus, with the table of logged services.

pub mod collect;
pub mod controller_stats;
pub mod log;
pub mod metrics;
pub mod plots;
pub mod ports;
pub mod run_data;
pub mod seamanship;
pub mod tracking_stats;
