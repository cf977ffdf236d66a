//! NMEA 0183 for the tracker and the hardware bridge: AIS `!AIVDM` (received) and `!AIVDO` (own
//! ship) sentences to messages and to position reports in a UTM frame, and the own ship's
//! navigation and command sentences ([`nmea0183`]).
//!
//! - [`sentence`]: one sentence (checksum, fields, tag block, trailing metadata);
//! - [`assemble`]: multi-part messages, keyed by talker, channel and sequence id, so that
//!   interleaved fragments of several messages all complete;
//! - [`message`]: the six-bit payloads: position reports 1, 2, 3, 18, 19 and 27 (long range),
//!   static messages 5 and 24, the header (type, MMSI) of every other type;
//! - [`AisDecoder`]: all of it line by line, with counters of everything and of every
//!   malformed line by reason, and position reports projected to UTM ([`UtmZone::project`],
//!   the charts' own transverse Mercator) as `[north_m, east_m]`, SOG in m/s, COG and heading
//!   in radians (NaN when not available), with the lengths learnt from static messages.
//!
//! [`nmea0183`] is the own ship's side for a hardware bridge: GGA, RMC, HDT, THS, VTG and ROT
//! in, the HTC and TRC command sentences out.
//!
//! Nothing here panics on any input (a property test feeds arbitrary bytes): a malformed line
//! is counted and skipped. `fairway-ais decode FILE [--json]` prints what a log holds.
//!
//! ```
//! use fairway_nmea::AisDecoder;
//! use fairway_charts::UtmZone;
//! let mut dec = AisDecoder::new(UtmZone { zone: 10, north: true });
//! let line = b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C";
//! let report = dec.decode_line(line, 0).expect("a class A position report");
//! assert_eq!(report.report.mmsi, 366053209);
//! assert!(!report.own_ship);
//! assert_eq!(dec.stats().positions, 1);
//! ```

pub mod assemble;
pub mod message;
pub mod nmea0183;
pub mod sentence;

use assemble::{Assembled, Assembler};
pub use fairway_charts::UtmZone;
use fairway_types::{AisClass, AisReport};
use message::{Body, Message, PayloadError, Position, Static};
use sentence::SentenceError;
use serde::Serialize;
use std::collections::BTreeMap;

/// One knot \[m/s\].
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// Why a line was skipped as malformed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct MalformedCounts {
    /// The checksum does not match.
    pub checksum: u64,
    /// Not a well-formed AIVDM/AIVDO sentence (fields, missing checksum, empty payload).
    pub syntax: u64,
    /// A fragment that fits no message being assembled (out of order, predecessors lost).
    pub fragment_sequence: u64,
    /// The six-bit payload does not decode (bad characters, too short for its type).
    pub payload: u64,
    /// Latitude or longitude outside their ranges (other than "not available").
    pub position_out_of_range: u64,
}

impl MalformedCounts {
    /// All malformed lines and messages.
    pub fn total(&self) -> u64 {
        self.checksum
            + self.syntax
            + self.fragment_sequence
            + self.payload
            + self.position_out_of_range
    }
}

/// What the decoder has seen.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct DecodeStats {
    /// Lines given to the decoder.
    pub lines: u64,
    /// Empty lines and `#` comments.
    pub blank_or_comment: u64,
    /// Lines that are not AIVDM/AIVDO (other NMEA sentences, other text).
    pub not_ais: u64,
    /// AIVDM/AIVDO sentences (fragments included).
    pub ais_sentences: u64,
    /// Complete messages (one per single-part sentence, one per assembled multi-part set).
    pub messages: u64,
    /// Complete messages by type (those whose payload decodes).
    pub messages_by_type: BTreeMap<u8, u64>,
    /// Complete messages that came in more than one fragment.
    pub multipart_messages: u64,
    /// Sentences accepted as fragments of a multi-part message (complete or not).
    pub fragments: u64,
    /// Fragments of multi-part messages given up (never completed; see [`assemble`]).
    pub abandoned_fragments: u64,
    /// Position reports produced (messages 1, 2, 3, 18, 19, 27 with a position).
    pub positions: u64,
    /// Of those, from `!AIVDO` (own ship).
    pub own_ship_positions: u64,
    /// Of those, long-range reports (type 27).
    pub long_range_positions: u64,
    /// Position reports without a position ("not available"): skipped.
    pub no_position: u64,
    /// Position reports too far from the zone's meridian to project: skipped.
    pub outside_zone: u64,
    /// Static messages 5 and 24 read (19 counts as a position report).
    pub static_reports: u64,
    /// Messages of other types (base stations, binary, safety, ...): well formed, not needed.
    pub other_messages: u64,
    /// Malformed lines and messages, by reason.
    pub malformed: MalformedCounts,
}

impl DecodeStats {
    /// The counters' bookkeeping: every line lands in exactly one of them. `Err` names the
    /// identity that does not hold (a decoder bug), with the counters.
    ///
    /// # Errors
    /// The first identity that fails.
    pub fn check_bookkeeping(&self) -> Result<(), String> {
        let m = &self.malformed;
        let identities = [
            (
                "lines = blank or comment + not AIS + AIS sentences",
                self.lines,
                self.blank_or_comment + self.not_ais + self.ais_sentences,
            ),
            (
                "AIS sentences = single-part messages + fragments + checksum, syntax and sequence errors",
                self.ais_sentences,
                (self.messages - self.multipart_messages)
                    + self.fragments
                    + m.checksum
                    + m.syntax
                    + m.fragment_sequence,
            ),
            (
                "messages = positions + no position + outside the zone + static + other + payload and range errors",
                self.messages,
                self.positions
                    + self.no_position
                    + self.outside_zone
                    + self.static_reports
                    + self.other_messages
                    + m.payload
                    + m.position_out_of_range,
            ),
        ];
        match identities.iter().find(|(_, left, right)| left != right) {
            Some((what, left, right)) => Err(format!("{what}: {left} != {right} in {self:?}")),
            None => Ok(()),
        }
    }
}

/// One decoded position report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodedPosition {
    /// The report in the wire's form, projected (`position_time_ns` as given to the decoder).
    pub report: AisReport,
    /// From `!AIVDO`: the own ship's transponder.
    pub own_ship: bool,
    /// AIS message type (1, 2, 3, 18, 19 or 27).
    pub message_type: u8,
}

/// A complete message as [`AisDecoder::decode_message`] gives it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decoded {
    /// From `!AIVDO`: the own ship's transponder.
    pub own_ship: bool,
    /// Radio channel (`A`, `B`, ...; empty when not given).
    pub channel: String,
    /// Fragments it came in.
    pub fragments: u8,
    /// The message.
    #[serde(flatten)]
    pub message: Message,
}

/// NMEA lines to AIS messages and position reports; see the crate docs.
#[derive(Debug)]
pub struct AisDecoder {
    assembler: Assembler,
    /// `None`: the zone of the first valid position, once there is one.
    zone: Option<UtmZone>,
    lengths: BTreeMap<u32, f64>,
    stats: DecodeStats,
}

fn angle_or_nan(deg: Option<f64>) -> f64 {
    match deg {
        Some(d) if d.is_finite() && (0.0..360.0).contains(&d) => d.to_radians(),
        _ => f64::NAN,
    }
}

impl AisDecoder {
    /// A decoder projecting to `zone`.
    pub fn new(zone: UtmZone) -> Self {
        Self {
            zone: Some(zone),
            ..Self::auto_zone()
        }
    }

    /// A decoder projecting to the UTM zone of the first valid position it sees (for looking
    /// at a log; a tracker needs the scenario's zone, [`AisDecoder::new`]).
    pub fn auto_zone() -> Self {
        Self {
            assembler: Assembler::new(),
            zone: None,
            lengths: BTreeMap::new(),
            stats: DecodeStats::default(),
        }
    }

    /// The zone positions are projected to (`None` before the first position of
    /// [`AisDecoder::auto_zone`]).
    pub fn zone(&self) -> Option<UtmZone> {
        self.zone
    }

    /// Counters so far.
    pub fn stats(&self) -> DecodeStats {
        let mut s = self.stats.clone();
        s.abandoned_fragments = self.assembler.abandoned_fragments();
        s
    }

    /// Fragments of multi-part messages still waiting for the rest.
    pub fn pending_fragments(&self) -> u64 {
        self.assembler.pending_fragments()
    }

    /// Length overall learnt from static messages for `mmsi` \[m\].
    pub fn length_of(&self, mmsi: u32) -> Option<f64> {
        self.lengths.get(&mmsi).copied()
    }

    /// Distinct MMSIs with a known length.
    pub fn lengths(&self) -> &BTreeMap<u32, f64> {
        &self.lengths
    }

    /// Decodes one line (trailing `\r\n` allowed) received at `t_ns`; returns the message when
    /// the line completes one whose payload decodes. Everything else is counted in
    /// [`AisDecoder::stats`], and lengths from static messages are remembered, as for
    /// [`AisDecoder::decode_line`].
    pub fn decode_message(&mut self, line: &[u8], t_ns: u64) -> Option<Decoded> {
        self.decode(line, t_ns).map(|(d, _)| d)
    }

    /// Decodes one line received at `t_ns`; returns a position report when the line completes
    /// one with a valid position. Everything else is counted in [`AisDecoder::stats`].
    pub fn decode_line(&mut self, line: &[u8], t_ns: u64) -> Option<DecodedPosition> {
        self.decode(line, t_ns).and_then(|(_, p)| p)
    }

    fn decode(&mut self, line: &[u8], t_ns: u64) -> Option<(Decoded, Option<DecodedPosition>)> {
        self.stats.lines += 1;
        let line = line.trim_ascii();
        if line.is_empty() || line[0] == b'#' {
            self.stats.blank_or_comment += 1;
            return None;
        }
        if !sentence::is_ais_sentence(line) {
            self.stats.not_ais += 1;
            return None;
        }
        self.stats.ais_sentences += 1;
        let s = match sentence::parse(line) {
            Ok(s) => s,
            Err(SentenceError::Checksum { .. }) => {
                self.stats.malformed.checksum += 1;
                return None;
            }
            Err(SentenceError::MissingChecksum | SentenceError::Syntax(_)) => {
                self.stats.malformed.syntax += 1;
                return None;
            }
        };
        let raw = match self.assembler.push(&s, t_ns) {
            Assembled::Complete(m) => m,
            Assembled::Pending => {
                self.stats.fragments += 1;
                return None;
            }
            Assembled::OutOfSequence => {
                self.stats.malformed.fragment_sequence += 1;
                return None;
            }
        };
        self.stats.messages += 1;
        if raw.fragments > 1 {
            self.stats.fragments += 1;
            self.stats.multipart_messages += 1;
        }
        let message = match message::decode(&raw.payload, raw.fill_bits) {
            Ok(m) => m,
            Err(PayloadError::BadCharacter(_) | PayloadError::TooShort { .. }) => {
                self.stats.malformed.payload += 1;
                return None;
            }
        };
        *self
            .stats
            .messages_by_type
            .entry(message.message_type)
            .or_default() += 1;
        let position = match &message.body {
            Body::Static(st) => {
                self.stats.static_reports += 1;
                self.learn_length(message.mmsi, st);
                None
            }
            Body::PositionAndStatic {
                position,
                static_data,
            } => {
                self.learn_length(message.mmsi, static_data);
                self.position(&message, position, raw.own_ship, t_ns)
            }
            Body::Position(p) => self.position(&message, p, raw.own_ship, t_ns),
            Body::NotDecoded => {
                self.stats.other_messages += 1;
                None
            }
        };
        let decoded = Decoded {
            own_ship: raw.own_ship,
            channel: if raw.channel == 0 {
                String::new()
            } else {
                char::from(raw.channel).to_string()
            },
            fragments: raw.fragments,
            message,
        };
        Some((decoded, position))
    }

    /// The report of a position message, counted as a position, "no position" or out of range.
    fn position(
        &mut self,
        m: &Message,
        p: &Position,
        own_ship: bool,
        t_ns: u64,
    ) -> Option<DecodedPosition> {
        let (Some(lon), Some(lat)) = (p.lon_deg, p.lat_deg) else {
            self.stats.no_position += 1;
            return None;
        };
        if !(lon.abs() <= 180.0 && lat.abs() <= 90.0) {
            self.stats.malformed.position_out_of_range += 1;
            return None;
        }
        let zone = *self
            .zone
            .get_or_insert_with(|| UtmZone::containing(lon, lat));
        let [north_m, east_m] = zone.project(lon, lat);
        if !(north_m.is_finite() && east_m.is_finite()) {
            // Near 90 degrees of longitude from the zone's meridian the projection diverges.
            self.stats.outside_zone += 1;
            return None;
        }
        self.stats.positions += 1;
        if own_ship {
            self.stats.own_ship_positions += 1;
        }
        if m.message_type == 27 {
            self.stats.long_range_positions += 1;
        }
        let class = match m.message_type {
            18 | 19 => AisClass::B,
            _ => AisClass::A,
        };
        let sog_mps = match p.sog_kn {
            Some(kn) if kn >= 0.0 => kn * KNOT_MPS,
            _ => f64::NAN,
        };
        Some(DecodedPosition {
            report: AisReport {
                mmsi: m.mmsi,
                class: class as u32,
                position_time_ns: t_ns,
                north_m,
                east_m,
                sog_mps,
                cog_rad: angle_or_nan(p.cog_deg),
                heading_rad: angle_or_nan(p.heading_deg),
                length_m: self.lengths.get(&m.mmsi).copied().unwrap_or(0.0),
            },
            own_ship,
            message_type: m.message_type,
        })
    }

    fn learn_length(&mut self, mmsi: u32, s: &Static) {
        if let Some(l) = s.length_m() {
            self.lengths.insert(mmsi, l);
        }
    }
}

#[cfg(test)]
mod tests;
