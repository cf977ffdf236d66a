//! Reading the run's MCAP logs (`run.mcap`, `timing.mcap`).
//!
//! The format, as the recorder writes it: one channel per service, topic `/` + the service
//! name ([`crate::records::topic`]); message encoding `json`, schema encoding `jsonschema`, the
//! schema named after the wire type (`fairway::VesselStateSample/v1`); each message is the
//! sample's fields plus `header` ([`crate::records::Logged`]); log and publish time are the
//! simulated time in ns. In lockstep `run.mcap` is byte-for-byte reproducible: messages come
//! in a canonical order (tick, topic, publisher, sequence) and nothing from the wall clock is
//! in it. Wall-clock measurements (the NMPC's solve times) are in `timing.mcap`, in the same
//! format.
//!
//! ```no_run
//! use fairway_runfiles::log::RunLog;
//! use fairway_runfiles::records::{topic, OwnSample};
//! use fairway_types::{services, VesselStateSample};
//! let log = RunLog::open("out/head-on/run.mcap".as_ref())?;
//! let own: Vec<OwnSample> = log
//!     .records::<VesselStateSample>(&topic(&services::TRUTH_OWNSHIP))?
//!     .iter()
//!     .map(|m| OwnSample::of(m.header.sim_time_s, &m.data))
//!     .collect();
//! # Ok::<(), fairway_runfiles::RunFileError>(())
//! ```

use crate::records::Logged;
use crate::RunFileError;
use serde::de::DeserializeOwned;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An MCAP log held in memory.
#[derive(Debug, Clone)]
pub struct RunLog {
    path: PathBuf,
    bytes: Vec<u8>,
}

/// One message of a log.
#[derive(Debug, Clone)]
pub struct LogMessage<'a> {
    channel: Arc<mcap::Channel<'a>>,
    /// Log time: the simulated time \[ns\].
    pub log_time_ns: u64,
    /// The publisher's sequence number (low 32 bits).
    pub sequence: u32,
    data: Cow<'a, [u8]>,
    path: &'a Path,
}

impl<'a> LogMessage<'a> {
    /// The topic (`/fairway/...`).
    pub fn topic(&self) -> &str {
        &self.channel.topic
    }

    /// The schema name (the wire type's versioned name), if the channel has a schema.
    pub fn schema_name(&self) -> Option<&str> {
        self.channel.schema.as_ref().map(|s| s.name.as_str())
    }

    /// The raw JSON bytes.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// Decodes the message as `T`.
    ///
    /// # Errors
    /// [`RunFileError::Format`] naming the file, the topic and the log time.
    pub fn decode<T: DeserializeOwned>(&self) -> Result<T, RunFileError> {
        serde_json::from_slice(&self.data).map_err(|e| RunFileError::Format {
            file: self.path.to_path_buf(),
            detail: format!(
                "{} message at {} s: {e}",
                self.topic(),
                self.log_time_ns as f64 * 1e-9
            ),
        })
    }

    /// Decodes the message as a [`Logged`] record: its header and the fields of `T`.
    ///
    /// # Errors
    /// As [`LogMessage::decode`].
    pub fn record<T: DeserializeOwned>(&self) -> Result<Logged<T>, RunFileError> {
        self.decode()
    }

    /// Decodes the message as untyped JSON.
    ///
    /// # Errors
    /// As [`LogMessage::decode`].
    pub fn json(&self) -> Result<serde_json::Value, RunFileError> {
        self.decode()
    }
}

impl RunLog {
    /// Reads the file at `path`.
    ///
    /// # Errors
    /// [`RunFileError::Read`] naming the file.
    pub fn open(path: &Path) -> Result<Self, RunFileError> {
        let bytes = std::fs::read(path).map_err(|e| RunFileError::read(path, &e))?;
        Ok(Self::from_bytes(bytes, path))
    }

    /// A log held in memory; `path` names it in errors.
    pub fn from_bytes(bytes: Vec<u8>, path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            bytes,
        }
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every message in file order (which is the canonical order in lockstep).
    ///
    /// # Errors
    /// [`RunFileError::Format`] when the file is not MCAP, and for each damaged record.
    pub fn messages(
        &self,
    ) -> Result<impl Iterator<Item = Result<LogMessage<'_>, RunFileError>>, RunFileError> {
        let stream = mcap::MessageStream::new(&self.bytes)
            .map_err(|e| self.format_error(format!("not MCAP: {e}")))?;
        Ok(stream.map(move |m| {
            let m = m.map_err(|e| self.format_error(format!("bad MCAP record: {e}")))?;
            Ok(LogMessage {
                channel: m.channel,
                log_time_ns: m.log_time,
                sequence: m.sequence,
                data: m.data,
                path: &self.path,
            })
        }))
    }

    /// Whether the file was closed properly: it ends with a readable summary section. A log
    /// whose recorder was killed is not, and is read with [`RunLog::recovered_messages`].
    pub fn is_complete(&self) -> bool {
        matches!(mcap::Summary::read(&self.bytes), Ok(Some(_)))
    }

    /// The messages up to the first damaged or missing record: all of them in a complete file,
    /// those of every chunk the recorder flushed before it died otherwise. The flag says
    /// whether the file ended early.
    ///
    /// # Errors
    /// [`RunFileError::Format`] when the file does not even start as MCAP.
    pub fn recovered_messages(&self) -> Result<(Vec<LogMessage<'_>>, bool), RunFileError> {
        // The stream reader only notices garbage at its first record: check the magic first.
        if !self.bytes.starts_with(b"\x89MCAP0\r\n") {
            return Err(self.format_error("not MCAP: no MCAP magic".into()));
        }
        let mut out = Vec::new();
        for m in self.messages()? {
            match m {
                Ok(m) => out.push(m),
                Err(_) => return Ok((out, true)),
            }
        }
        Ok((out, !self.is_complete()))
    }

    /// The channels' topics in channel order, with or without messages.
    ///
    /// # Errors
    /// [`RunFileError::Format`] when the file has no readable summary section.
    pub fn topics(&self) -> Result<Vec<String>, RunFileError> {
        let summary = mcap::Summary::read(&self.bytes)
            .map_err(|e| self.format_error(format!("bad MCAP summary: {e}")))?
            .ok_or_else(|| self.format_error("no MCAP summary section".into()))?;
        let mut channels: Vec<_> = summary.channels.values().collect();
        channels.sort_by_key(|c| c.id);
        Ok(channels.iter().map(|c| c.topic.clone()).collect())
    }

    /// Messages per topic (topics without messages are not listed).
    ///
    /// # Errors
    /// As [`RunLog::messages`].
    pub fn topic_counts(&self) -> Result<BTreeMap<String, usize>, RunFileError> {
        let mut counts = BTreeMap::new();
        for m in self.messages()? {
            *counts.entry(m?.topic().to_string()).or_insert(0) += 1;
        }
        Ok(counts)
    }

    /// The messages of `topic` decoded as [`Logged`] `T`, in file order.
    ///
    /// # Errors
    /// As [`RunLog::messages`] and [`LogMessage::decode`].
    pub fn records<T: DeserializeOwned>(
        &self,
        topic: &str,
    ) -> Result<Vec<Logged<T>>, RunFileError> {
        let mut out = Vec::new();
        for m in self.messages()? {
            let m = m?;
            if m.topic() == topic {
                out.push(m.record()?);
            }
        }
        Ok(out)
    }

    fn format_error(&self, detail: String) -> RunFileError {
        RunFileError::Format {
            file: self.path.clone(),
            detail,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_is_an_error_naming_the_file() {
        let log = RunLog::from_bytes(b"not an mcap file".to_vec(), Path::new("x/run.mcap"));
        let e = log.topic_counts().unwrap_err();
        assert!(e.to_string().starts_with("x/run.mcap: "), "{e}");
        assert!(log.topics().is_err());
        assert!(!log.is_complete());
        assert!(log.recovered_messages().is_err(), "not MCAP at all");
        let e = RunLog::open(Path::new("/nonexistent/run.mcap")).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("/nonexistent/run.mcap: cannot read"));
    }
}
