//! The hardware bridge and the boat emulator.
//!
//! - [`nmea0183`]: the own-ship NMEA 0183 sentences in and the command sentences out.
#![warn(missing_docs)]

pub mod nmea0183;
