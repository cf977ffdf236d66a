//! The hardware bridge and the boat emulator.
//!
//! - [`nmea0183`] (from `fairway-nmea`, shared with tracking): the own-ship NMEA 0183
//!   sentences in and the command sentences out.
//! - [`geo`]: WGS84 to the run's local NED frame and back, from a configured origin.
//! - [`actuators`]: forces to rudder angle and lever demand, and back.
//! - [`bridge`]: own-ship state from the inputs, and HTC / TRC from the command with the
//!   minimum-risk fall-back (the `fairway-bridge` binary puts it on the bus and the network).
//! - [`emulator`]: the Telemetron answering command sentences with own-ship sentences (the
//!   `fairway-boat-emulator` binary puts it on UDP).
#![warn(missing_docs)]

pub mod actuators;
pub mod bridge;
pub mod emulator;
pub mod geo;
pub mod input;
pub use fairway_nmea::nmea0183;
pub mod ports;
