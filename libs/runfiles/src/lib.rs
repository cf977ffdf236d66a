//! The run-file contract: what a run folder holds and how to read it, in one place for the
//! recorder (which writes it), the offline tools (`fairway-report`, `fairway-batch`) and the
//! tests.
//!
//! - [`summary`]: `summary.json`, one typed definition ([`summary::Summary`]) that the recorder
//!   serialises and every reader deserialises;
//! - [`log`]: reading `run.mcap` (the deterministic log) and `timing.mcap` (the wall-clock
//!   measurements kept out of it), [`log::RunLog`];
//! - [`records`]: a logged message as a typed record ([`records::Logged`]: the header beside
//!   the wire sample of `fairway-types`), the NMPC status as the log holds it, the solve times
//!   of `timing.mcap`, and the plain samples derived from the messages
//!   ([`records::OwnSample`], [`records::TargetSample`], [`records::ForceSample`]);
//! - [`stats`]: the one percentile definition (nearest rank) behind every `p50`/`p95`/`p99`.
//!
//! ```
//! use fairway_runfiles::{summary::Summary, RUN_LOG, SUMMARY};
//! let dir = std::path::Path::new("out/head-on");
//! match Summary::read(&dir.join(SUMMARY)) {
//!     Ok(s) => println!("{}: collision {}, log {}", s.scenario, s.collision, dir.join(RUN_LOG).display()),
//!     Err(e) => println!("{e}"), // names the file, and the key when one is missing
//! }
//! ```

pub mod log;
pub mod records;
pub mod stats;
pub mod summary;

use std::path::{Path, PathBuf};

/// The metrics of the run.
pub const SUMMARY: &str = "summary.json";
/// The deterministic log.
pub const RUN_LOG: &str = "run.mcap";
/// The wall-clock measurements (NMPC solve times).
pub const TIMING_LOG: &str = "timing.mcap";
/// Own ship and targets over the chart.
pub const TRAJECTORY_PLOT: &str = "trajectory.png";
/// States against their references.
pub const STATES_PLOT: &str = "states.png";
/// Everything the recorder writes into the run folder.
pub const RECORDER_OUTPUTS: [&str; 5] =
    [SUMMARY, RUN_LOG, TIMING_LOG, TRAJECTORY_PLOT, STATES_PLOT];

/// A run file could not be read, parsed or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunFileError {
    /// The file is missing or unreadable.
    #[error("{file}: cannot read: {detail}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        detail: String,
    },
    /// The file is not what the contract says (a missing or mistyped key, not MCAP, a
    /// damaged record).
    #[error("{file}: {detail}")]
    Format {
        /// The file.
        file: PathBuf,
        /// What was wrong, with line and column or topic and time.
        detail: String,
    },
    /// The file could not be written.
    #[error("{file}: cannot write: {detail}")]
    Write {
        /// The file.
        file: PathBuf,
        /// The cause.
        detail: String,
    },
}

impl RunFileError {
    fn read(file: &Path, e: &dyn std::fmt::Display) -> Self {
        Self::Read {
            file: file.to_path_buf(),
            detail: e.to_string(),
        }
    }

    fn format(file: &Path, e: &dyn std::fmt::Display) -> Self {
        Self::Format {
            file: file.to_path_buf(),
            detail: e.to_string(),
        }
    }

    fn write(file: &Path, e: &dyn std::fmt::Display) -> Self {
        Self::Write {
            file: file.to_path_buf(),
            detail: e.to_string(),
        }
    }
}
