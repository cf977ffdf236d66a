//! Writing the MCAP logs (`run.mcap`, `timing.mcap`) that Foxglove Studio and the `mcap` CLI
//! open directly; the format is the run files' ([`fairway_runfiles::log`], which reads them).
//!
//! In lockstep, messages are written in a canonical order — by tick, then topic, publisher and
//! sequence number ([`TickOrderer`]) — and carry nothing from the wall clock, so two runs of the
//! same scenario write byte-identical `run.mcap` files (the determinism test compares them).
//! Wall-clock timestamps of the headers stay out for that reason, and wall-clock measurements
//! in samples go to `timing.mcap` instead.

use fairway_runfiles::records::{LogHeader, Logged};
use serde::Serialize;
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Errors writing the log.
#[derive(Debug, thiserror::Error)]
pub enum LogWriteError {
    /// File creation or writing.
    #[error("cannot write {path}: {detail}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        detail: String,
    },
}

/// One topic of the log.
#[derive(Debug, Clone)]
pub struct TopicDef {
    /// Topic name (`/fairway/...`).
    pub topic: String,
    /// Schema name (the wire type name).
    pub schema_name: String,
    /// A JSON schema of the messages.
    pub schema: Value,
}

impl TopicDef {
    /// A topic (`/fairway/...`) carrying `T`, its schema derived from `T::default()`.
    pub fn new<T: Serialize + Default>(topic: String, schema_name: &str) -> Self {
        let example = serde_json::to_value(Logged {
            header: LogHeader::default(),
            data: &T::default(),
        })
        .unwrap_or(Value::Null);
        Self {
            topic,
            schema_name: schema_name.to_string(),
            schema: schema_of(&example),
        }
    }
}

/// A JSON schema for values shaped like `v` (numbers, booleans, strings, arrays, objects).
pub fn schema_of(v: &Value) -> Value {
    match v {
        Value::Null => json!({}),
        Value::Bool(_) => json!({"type": "boolean"}),
        Value::Number(n) if n.is_f64() => json!({"type": "number"}),
        Value::Number(_) => json!({"type": "integer"}),
        Value::String(_) => json!({"type": "string"}),
        Value::Array(items) => match items.first() {
            Some(first) => json!({"type": "array", "items": schema_of(first)}),
            None => json!({"type": "array"}),
        },
        Value::Object(fields) => {
            let props: Map<String, Value> = fields
                .iter()
                .map(|(k, v)| (k.clone(), schema_of(v)))
                .collect();
            json!({"type": "object", "properties": props})
        }
    }
}

/// A message waiting to be written.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingMessage {
    /// Tick it belongs to.
    pub tick: u64,
    /// Index into the log's topics.
    pub topic: usize,
    /// Publisher role (orders several publishers of one topic).
    pub publisher_role: u32,
    /// Publisher sequence number.
    pub seq: u64,
    /// Simulated time \[ns\].
    pub sim_time_ns: u64,
    /// Encoded JSON.
    pub json: Vec<u8>,
}

impl PendingMessage {
    /// Encodes `data` with its logged header.
    pub fn encode<T: Serialize>(
        topic: usize,
        header: LogHeader,
        role: u32,
        sim_time_ns: u64,
        data: &T,
    ) -> Self {
        let (tick, seq) = (header.tick, header.seq);
        let json = serde_json::to_vec(&Logged { header, data }).unwrap_or_default();
        Self {
            tick,
            topic,
            publisher_role: role,
            seq,
            sim_time_ns,
            json,
        }
    }

    fn order_key(&self) -> (u64, usize, u32, u64) {
        (self.tick, self.topic, self.publisher_role, self.seq)
    }
}

/// Holds messages until their tick is complete, then releases them in canonical order.
#[derive(Debug, Default)]
pub struct TickOrderer {
    pending: Vec<PendingMessage>,
}

impl TickOrderer {
    /// Queues a message.
    pub fn push(&mut self, m: PendingMessage) {
        self.pending.push(m);
    }

    /// Removes and returns, sorted, every message with `tick <= through`.
    pub fn release_through(&mut self, through: u64) -> Vec<PendingMessage> {
        let (mut ready, rest): (Vec<_>, Vec<_>) =
            self.pending.drain(..).partition(|m| m.tick <= through);
        self.pending = rest;
        ready.sort_by_key(PendingMessage::order_key);
        ready
    }

    /// Removes and returns everything, sorted.
    pub fn release_all(&mut self) -> Vec<PendingMessage> {
        self.release_through(u64::MAX)
    }
}

/// The MCAP writer with one channel per topic.
pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    channels: Vec<u16>,
    path: String,
    written: u64,
}

impl McapLog {
    /// Creates `path` with the given topics.
    ///
    /// # Errors
    /// [`LogWriteError::Io`].
    pub fn create(path: &Path, topics: &[TopicDef]) -> Result<Self, LogWriteError> {
        let name = path.display().to_string();
        let io = |e: &dyn std::fmt::Display| LogWriteError::Io {
            path: name.clone(),
            detail: e.to_string(),
        };
        let file = File::create(path).map_err(|e| io(&e))?;
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .profile("")
            .library("fairway-recorder")
            .create(BufWriter::new(file))
            .map_err(|e| io(&e))?;
        let mut channels = Vec::with_capacity(topics.len());
        for t in topics {
            let schema = serde_json::to_vec(&t.schema).unwrap_or_default();
            let schema_id = writer
                .add_schema(&t.schema_name, "jsonschema", &schema)
                .map_err(|e| io(&e))?;
            let channel = writer
                .add_channel(schema_id, &t.topic, "json", &BTreeMap::new())
                .map_err(|e| io(&e))?;
            channels.push(channel);
        }
        Ok(Self {
            writer,
            channels,
            path: name,
            written: 0,
        })
    }

    /// Writes one message.
    ///
    /// # Errors
    /// [`LogWriteError::Io`].
    pub fn write(&mut self, m: &PendingMessage) -> Result<(), LogWriteError> {
        let Some(&channel_id) = self.channels.get(m.topic) else {
            return Ok(());
        };
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id,
                    sequence: m.seq as u32,
                    log_time: m.sim_time_ns,
                    publish_time: m.sim_time_ns,
                },
                &m.json,
            )
            .map_err(|e| LogWriteError::Io {
                path: self.path.clone(),
                detail: e.to_string(),
            })?;
        self.written += 1;
        Ok(())
    }

    /// Ends the current chunk and writes it to the file: a recorder killed later leaves a log
    /// readable up to here ([`fairway_runfiles::log::RunLog::recovered_messages`]).
    ///
    /// # Errors
    /// [`LogWriteError::Io`].
    pub fn flush(&mut self) -> Result<(), LogWriteError> {
        self.writer.flush().map_err(|e| LogWriteError::Io {
            path: self.path.clone(),
            detail: e.to_string(),
        })
    }

    /// Messages written so far.
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Writes the summary section and closes the file.
    ///
    /// # Errors
    /// [`LogWriteError::Io`].
    pub fn finish(mut self) -> Result<u64, LogWriteError> {
        self.writer.finish().map_err(|e| LogWriteError::Io {
            path: self.path.clone(),
            detail: e.to_string(),
        })?;
        Ok(self.written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Default)]
    struct Demo {
        surge_mps: f64,
        count: u32,
        ships: [u8; 2],
    }

    #[test]
    fn schema_describes_header_and_fields() {
        let t = TopicDef::new::<Demo>("/fairway/demo".into(), "fairway::Demo/v1");
        assert_eq!(t.topic, "/fairway/demo");
        let props = &t.schema["properties"];
        assert_eq!(props["surge_mps"]["type"], "number");
        assert_eq!(props["count"]["type"], "integer");
        assert_eq!(props["ships"]["type"], "array");
        assert_eq!(props["header"]["properties"]["tick"]["type"], "integer");
    }

    #[test]
    fn orderer_releases_complete_ticks_in_canonical_order() {
        let mut o = TickOrderer::default();
        let m = |tick, topic, seq| PendingMessage {
            tick,
            topic,
            publisher_role: 1,
            seq,
            sim_time_ns: tick * 10,
            json: vec![],
        };
        o.push(m(2, 0, 5));
        o.push(m(1, 3, 1));
        o.push(m(1, 0, 2));
        o.push(m(1, 0, 1));
        let out: Vec<_> = o
            .release_through(1)
            .iter()
            .map(|m| (m.tick, m.topic, m.seq))
            .collect();
        assert_eq!(out, vec![(1, 0, 1), (1, 0, 2), (1, 3, 1)]);
        assert_eq!(o.release_all().len(), 1);
    }

    #[test]
    fn log_round_trips_through_an_mcap_reader() {
        let dir = std::env::temp_dir().join(format!("fw-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.mcap");
        let mut log = McapLog::create(
            &path,
            &[TopicDef::new::<Demo>("/fairway/demo".into(), "Demo")],
        )
        .unwrap();
        let h = LogHeader {
            seq: 0,
            tick: 3,
            sim_time_s: 0.06,
            publisher: "plant".into(),
        };
        log.write(&PendingMessage::encode(
            0,
            h,
            1,
            60_000_000,
            &Demo {
                surge_mps: 7.0,
                count: 2,
                ships: [1, 2],
            },
        ))
        .unwrap();
        assert_eq!(log.finish().unwrap(), 1);
        let log = fairway_runfiles::log::RunLog::open(&path).unwrap();
        assert_eq!(log.topics().unwrap(), ["/fairway/demo"]);
        let messages: Vec<_> = log.messages().unwrap().collect::<Result<_, _>>().unwrap();
        assert_eq!(messages.len(), 1);
        assert_eq!(messages[0].topic(), "/fairway/demo");
        assert_eq!(messages[0].schema_name(), Some("Demo"));
        assert_eq!(messages[0].log_time_ns, 60_000_000);
        let v: Value = messages[0].json().unwrap();
        assert_eq!(v["surge_mps"], 7.0);
        assert_eq!(v["header"]["tick"], 3);
        let _ = std::fs::remove_dir_all(dir);
    }
}
