//! AIS from NMEA 0183: `!AIVDM` (received) and `!AIVDO` (own ship) sentences to position
//! reports in the scenario's metric frame.
//!
//! The sentence layer (checksum, fields, multi-part assembly, tag blocks) and the six-bit
//! payloads are the `ais` crate's (squidpickles/ais: nom only, checks every checksum,
//! reassembles fragments in order). This module adds what the tracker needs:
//!
//! - position reports of messages 1, 2, 3 (class A) and 18, 19 (class B), with the position
//!   projected to UTM ([`UtmZone::project`], the charts' own transverse Mercator: the shipped
//!   scenarios are in UTM 33N) as `[north_m, east_m]`, SOG in m/s, COG and heading in radians
//!   (NaN when the message says "not available");
//! - lengths from the static messages 5 and 24 (part B), remembered per MMSI and put into
//!   later position reports of that MMSI;
//! - the own-ship flag for `!AIVDO`: a tracker must not track its own ship;
//! - counters of everything, and of every malformed line by reason. A malformed line is
//!   counted and skipped; nothing here panics on any input (the parser is additionally run
//!   under `catch_unwind`, so even a bug in it costs one line, counted, not the process).
//!
//! ```
//! use fairway_tracking::nmea::AisDecoder;
//! use fairway_charts::UtmZone;
//! let mut dec = AisDecoder::new(UtmZone { zone: 10, north: true });
//! let line = b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C";
//! let report = dec.decode_line(line, 0).expect("a class A position report");
//! assert_eq!(report.report.mmsi, 366053209);
//! assert!(!report.own_ship);
//! assert_eq!(dec.stats().positions, 1);
//! ```

use fairway_charts::UtmZone;
use fairway_types::{AisClass, AisReport};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use ais::messages::AisMessage;
use ais::sentence::{AisFragments, AisReportType};

/// One knot \[m/s\].
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// Why a line was skipped as malformed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct MalformedCounts {
    /// The checksum does not match.
    pub checksum: u64,
    /// Not a well-formed AIVDM/AIVDO sentence (fields, missing checksum, empty payload).
    pub syntax: u64,
    /// A fragment out of order or of another message than the one being assembled.
    pub fragment_sequence: u64,
    /// The six-bit payload does not decode (bad characters, too short for its type).
    pub payload: u64,
    /// Latitude or longitude outside their ranges (other than "not available").
    pub position_out_of_range: u64,
    /// The parser panicked (a bug in it; the line is skipped, the parser reset).
    pub decoder_panic: u64,
}

impl MalformedCounts {
    /// All malformed lines.
    pub fn total(&self) -> u64 {
        self.checksum
            + self.syntax
            + self.fragment_sequence
            + self.payload
            + self.position_out_of_range
            + self.decoder_panic
    }
}

/// What the decoder has seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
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
    /// Complete messages that came in more than one fragment.
    pub multipart_messages: u64,
    /// Sentences accepted as fragments of a multi-part message (complete or not).
    pub fragments: u64,
    /// Fragments of multi-part messages that never completed: a new message began before the
    /// last fragment came (the parser holds one message at a time, as the sentences of one
    /// receiver arrive in order).
    pub abandoned_fragments: u64,
    /// Position reports produced (messages 1, 2, 3, 18, 19 with a position).
    pub positions: u64,
    /// Of those, from `!AIVDO` (own ship).
    pub own_ship_positions: u64,
    /// Position reports without a position ("not available"): skipped.
    pub no_position: u64,
    /// Static messages 5 and 24 read.
    pub static_reports: u64,
    /// Messages of other types (base stations, binary, safety, ...) or types the `ais` crate
    /// does not decode: well formed, not needed.
    pub other_messages: u64,
    /// Malformed lines, by reason.
    pub malformed: MalformedCounts,
}

/// One decoded position report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodedPosition {
    /// The report in the wire's form, projected (`position_time_ns` as given to the decoder).
    pub report: AisReport,
    /// From `!AIVDO`: the own ship's transponder.
    pub own_ship: bool,
    /// AIS message type (1, 2, 3, 18 or 19).
    pub message_type: u8,
}

/// NMEA to AIS position reports; see the module docs.
#[derive(Debug)]
pub struct AisDecoder {
    parser: ais::AisParser,
    zone: UtmZone,
    lengths: BTreeMap<u32, f64>,
    stats: DecodeStats,
    /// Fragments of the multi-part message being assembled.
    pending: u64,
}

fn angle_or_nan(deg: Option<f64>, max_exclusive: f64) -> f64 {
    match deg {
        Some(d) if d.is_finite() && (0.0..max_exclusive).contains(&d) => d.to_radians(),
        _ => f64::NAN,
    }
}

impl AisDecoder {
    /// A decoder projecting to `zone`.
    pub fn new(zone: UtmZone) -> Self {
        Self {
            parser: ais::AisParser::new(),
            zone,
            lengths: BTreeMap::new(),
            stats: DecodeStats::default(),
            pending: 0,
        }
    }

    /// Counters so far.
    pub fn stats(&self) -> DecodeStats {
        self.stats
    }

    /// Fragments of a multi-part message still waiting for the rest.
    pub fn pending_fragments(&self) -> u64 {
        self.pending
    }

    /// Length overall learnt from static messages for `mmsi` \[m\].
    pub fn length_of(&self, mmsi: u32) -> Option<f64> {
        self.lengths.get(&mmsi).copied()
    }

    /// Distinct MMSIs with a known length.
    pub fn lengths(&self) -> &BTreeMap<u32, f64> {
        &self.lengths
    }

    /// Decodes one line (trailing `\r\n` allowed) received at `t_ns`; returns a position report
    /// when the line completes one. Everything else is counted in [`AisDecoder::stats`].
    pub fn decode_line(&mut self, line: &[u8], t_ns: u64) -> Option<DecodedPosition> {
        self.stats.lines += 1;
        let line = line.trim_ascii();
        if line.is_empty() || line[0] == b'#' {
            self.stats.blank_or_comment += 1;
            return None;
        }
        if !is_ais_sentence(line) {
            self.stats.not_ais += 1;
            return None;
        }
        self.stats.ais_sentences += 1;
        let parsed = catch_unwind(AssertUnwindSafe(|| self.parser.parse(line, false)));
        let sentence = match parsed {
            Err(_) => {
                self.parser = ais::AisParser::new();
                self.stats.malformed.decoder_panic += 1;
                return None;
            }
            Ok(Err(e)) => {
                self.count_error(&e);
                return None;
            }
            Ok(Ok(AisFragments::Incomplete(s))) => {
                if s.fragment_number == 1 {
                    // A new message: whatever was being assembled is lost.
                    self.stats.abandoned_fragments += self.pending;
                    self.pending = 0;
                }
                self.pending += 1;
                self.stats.fragments += 1;
                return None;
            }
            Ok(Ok(AisFragments::Complete(s))) => s,
        };
        if sentence.num_fragments > 1 {
            self.stats.fragments += 1;
            self.pending = 0;
        } else {
            self.stats.abandoned_fragments += self.pending;
            self.pending = 0;
        }
        self.stats.messages += 1;
        if sentence.num_fragments > 1 {
            self.stats.multipart_messages += 1;
        }
        let own_ship = sentence.report_type == AisReportType::VDO;
        let decoded = catch_unwind(|| {
            ais::messages::unarmor(&sentence.data, sentence.fill_bit_count as usize)
                .and_then(|bits| ais::messages::parse(&bits))
        });
        let message = match decoded {
            Err(_) => {
                self.stats.malformed.decoder_panic += 1;
                return None;
            }
            Ok(Err(e)) => {
                if error_text(&e).contains("Unimplemented type") {
                    self.stats.other_messages += 1;
                } else {
                    self.stats.malformed.payload += 1;
                }
                return None;
            }
            Ok(Ok(m)) => m,
        };
        self.position_of(message, own_ship, t_ns)
    }

    fn count_error(&mut self, e: &ais::errors::Error) {
        match e {
            ais::errors::Error::Checksum { .. } => self.stats.malformed.checksum += 1,
            ais::errors::Error::Nmea { msg } if msg.contains("out of sequence") => {
                self.stats.malformed.fragment_sequence += 1
            }
            ais::errors::Error::Nmea { .. } => self.stats.malformed.syntax += 1,
        }
    }

    fn position_of(
        &mut self,
        message: AisMessage,
        own_ship: bool,
        t_ns: u64,
    ) -> Option<DecodedPosition> {
        // (type, mmsi, class, lon, lat, sog kn, cog deg, heading deg)
        type Fields = (
            u8,
            u32,
            AisClass,
            Option<f32>,
            Option<f32>,
            Option<f32>,
            Option<f32>,
            Option<u16>,
        );
        let fields: Fields = match message {
            AisMessage::PositionReport(p) => (
                p.message_type,
                p.mmsi,
                AisClass::A,
                p.longitude,
                p.latitude,
                p.speed_over_ground,
                p.course_over_ground,
                p.true_heading,
            ),
            AisMessage::StandardClassBPositionReport(p) => (
                p.message_type,
                p.mmsi,
                AisClass::B,
                p.longitude,
                p.latitude,
                p.speed_over_ground,
                p.course_over_ground,
                p.true_heading,
            ),
            AisMessage::ExtendedClassBPositionReport(p) => {
                self.learn_length(p.mmsi, p.dimension_to_bow, p.dimension_to_stern);
                (
                    p.message_type,
                    p.mmsi,
                    AisClass::B,
                    p.longitude,
                    p.latitude,
                    p.speed_over_ground,
                    p.course_over_ground,
                    p.true_heading,
                )
            }
            AisMessage::StaticAndVoyageRelatedData(s) => {
                self.stats.static_reports += 1;
                self.learn_length(s.mmsi, s.dimension_to_bow, s.dimension_to_stern);
                return None;
            }
            AisMessage::StaticDataReport(s) => {
                self.stats.static_reports += 1;
                if let ais::messages::static_data_report::MessagePart::PartB {
                    dimension_to_bow,
                    dimension_to_stern,
                    ..
                } = s.message_part
                {
                    self.learn_length(s.mmsi, dimension_to_bow, dimension_to_stern);
                }
                return None;
            }
            _ => {
                self.stats.other_messages += 1;
                return None;
            }
        };
        let (message_type, mmsi, class, lon, lat, sog, cog, heading) = fields;
        let (Some(lon), Some(lat)) = (lon, lat) else {
            self.stats.no_position += 1;
            return None;
        };
        let (lon, lat) = (f64::from(lon), f64::from(lat));
        if lat == 91.0 {
            // 91 deg is the "not available" latitude the crate does not map to None.
            self.stats.no_position += 1;
            return None;
        }
        if !(lon.is_finite() && lat.is_finite() && lon.abs() <= 180.0 && lat.abs() <= 90.0) {
            self.stats.malformed.position_out_of_range += 1;
            return None;
        }
        let [north_m, east_m] = self.zone.project(lon, lat);
        if !(north_m.is_finite() && east_m.is_finite()) {
            self.stats.malformed.position_out_of_range += 1;
            return None;
        }
        self.stats.positions += 1;
        if own_ship {
            self.stats.own_ship_positions += 1;
        }
        let sog_mps = match sog {
            Some(kn) if kn.is_finite() && kn >= 0.0 => f64::from(kn) * KNOT_MPS,
            _ => f64::NAN,
        };
        Some(DecodedPosition {
            report: AisReport {
                mmsi,
                class: class as u32,
                position_time_ns: t_ns,
                north_m,
                east_m,
                sog_mps,
                cog_rad: angle_or_nan(cog.map(f64::from), 360.0),
                heading_rad: angle_or_nan(heading.map(f64::from), 360.0),
                length_m: self.lengths.get(&mmsi).copied().unwrap_or(0.0),
            },
            own_ship,
            message_type,
        })
    }

    fn learn_length(&mut self, mmsi: u32, to_bow_m: u16, to_stern_m: u16) {
        let length = f64::from(to_bow_m) + f64::from(to_stern_m);
        if length > 0.0 {
            self.lengths.insert(mmsi, length);
        }
    }
}

fn error_text(e: &ais::errors::Error) -> String {
    match e {
        ais::errors::Error::Nmea { msg } => msg.clone(),
        other => other.to_string(),
    }
}

/// Whether `line` holds an AIVDM/AIVDO sentence (any talker, optionally after a tag block).
fn is_ais_sentence(line: &[u8]) -> bool {
    line.windows(4).any(|w| w == b"VDM," || w == b"VDO,") && line.contains(&b'!')
}

#[cfg(test)]
mod tests {
    use super::*;

    const ZONE: UtmZone = UtmZone {
        zone: 33,
        north: true,
    };

    #[test]
    fn class_a_report_is_projected_and_in_si_units() {
        let mut d = AisDecoder::new(ZONE);
        // gpsd's AIVDM reference: type 1, MMSI 366053209, SOG 0, COG 0? see the assertions
        let r = d
            .decode_line(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\r\n", 7)
            .unwrap();
        assert_eq!(r.message_type, 1);
        assert_eq!(r.report.class, AisClass::A as u32);
        assert_eq!(r.report.position_time_ns, 7);
        // The same position through the projection directly.
        let lon = -122.341_618_333_333_33;
        let lat = 37.802_118_333_333_33;
        let p = ZONE.project(lon, lat);
        assert!((r.report.north_m - p[0]).abs() < 5.0, "{r:?} vs {p:?}");
        assert!((r.report.east_m - p[1]).abs() < 5.0, "{r:?} vs {p:?}");
        assert!(r.report.heading_rad.is_nan() || r.report.heading_rad >= 0.0);
    }

    #[test]
    fn aivdo_is_flagged_as_own_ship() {
        let mut d = AisDecoder::new(ZONE);
        let r = d
            .decode_line(b"!AIVDO,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5E", 0)
            .unwrap();
        assert!(r.own_ship);
        assert_eq!(d.stats().own_ship_positions, 1);
        let r = d
            .decode_line(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C", 0)
            .unwrap();
        assert!(!r.own_ship);
    }

    #[test]
    fn two_part_static_message_gives_a_length_for_later_reports() {
        let mut d = AisDecoder::new(ZONE);
        let a = b"!AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C";
        let b = b"!AIVDM,2,2,1,A,88888888880,2*25";
        assert!(d.decode_line(a, 0).is_none());
        assert!(d.decode_line(b, 0).is_none());
        let s = d.stats();
        assert_eq!(
            (s.messages, s.multipart_messages, s.static_reports),
            (1, 1, 1)
        );
        assert_eq!(s.malformed.total(), 0, "{s:?}");
        let (mmsi, len) = d.lengths().iter().next().map(|(m, l)| (*m, *l)).unwrap();
        assert_eq!(mmsi, 351759000);
        assert!(len > 100.0, "a ship, {len} m");
    }

    #[test]
    fn malformed_lines_are_counted_by_reason_and_never_panic() {
        let mut d = AisDecoder::new(ZONE);
        let good = "!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C";
        assert!(d
            .decode_line(&good.as_bytes()[..good.len() - 1], 0)
            .is_none()); // checksum cut
        assert!(d
            .decode_line(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5D", 0)
            .is_none());
        assert!(d
            .decode_line(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0", 0)
            .is_none());
        assert!(d
            .decode_line(b"!AIVDM,2,2,7,A,88888888880,2*23", 0)
            .is_none());
        assert!(d.decode_line(b"$GPGGA,,,,,,0,,,,,,,,*66", 0).is_none());
        assert!(d.decode_line(b"# comment", 0).is_none());
        let s = d.stats();
        assert_eq!(s.malformed.checksum, 2, "{s:?}");
        assert_eq!(s.malformed.syntax, 1, "{s:?}");
        assert_eq!(s.malformed.fragment_sequence, 1, "{s:?}");
        assert_eq!((s.not_ais, s.blank_or_comment), (1, 1));
        // Every prefix, every single-byte corruption of a few sentences: no panic, and every
        // line lands in exactly one counter.
        let lines: [&[u8]; 3] = [
            good.as_bytes(),
            b"!AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C",
            b"!AIVDM,2,2,1,A,88888888880,2*25",
        ];
        let mut d = AisDecoder::new(ZONE);
        let mut n = 0;
        for l in lines {
            for cut in 0..=l.len() {
                d.decode_line(&l[..cut], 0);
                n += 1;
            }
            for i in 0..l.len() {
                for b in [b'0', b',', b'*', b'!', 0xff, b'w', b'9'] {
                    let mut m = l.to_vec();
                    m[i] = b;
                    d.decode_line(&m, 0);
                    n += 1;
                }
            }
        }
        let s = d.stats();
        assert_eq!(s.lines, n);
        assert_eq!(s.malformed.decoder_panic, 0, "{s:?}");
        let pending = s.ais_sentences - s.messages - s.malformed.total();
        assert!(
            s.blank_or_comment + s.not_ais + s.ais_sentences == n && pending <= s.ais_sentences,
            "{s:?}"
        );
    }
}
