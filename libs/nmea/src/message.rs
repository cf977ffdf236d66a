//! AIS messages from their six-bit payloads (ITU-R M.1371 bit layouts).
//!
//! Decoded in full: the position reports 1, 2, 3 (class A), 18, 19 (class B) and 27 (long
//! range), and the static messages 5 and 24. Every other type is read as far as its header
//! (type, repeat, MMSI), which is the same for all. Values a message marks "not available" are
//! `None`, and so are fields a short payload does not reach (as pyais and gpsd read them: a
//! long-range report cut after its longitude still names its sender); values out of their
//! ranges are kept as sent (the consumer decides: see [`crate::AisDecoder`]). Only a payload
//! shorter than the header (38 bits) or with a character outside the alphabet is an error.

use serde::Serialize;

/// The unarmoured bits of a payload.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bits {
    bytes: Vec<u8>,
    len: usize,
}

/// Why a payload does not decode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PayloadError {
    /// A character outside the six-bit alphabet (`0`-`W`, `` ` ``-`w`).
    BadCharacter(u8),
    /// Fewer bits than the header (type, repeat, MMSI) needs.
    TooShort {
        /// The message type.
        message_type: u8,
        /// Bits in the payload.
        bits: usize,
        /// Bits the header needs (38).
        needed: usize,
    },
}

impl std::fmt::Display for PayloadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PayloadError::BadCharacter(c) => write!(f, "character 0x{c:02X} not six-bit ASCII"),
            PayloadError::TooShort {
                message_type,
                bits,
                needed,
            } => write!(
                f,
                "type {message_type} needs {needed} bits, the payload has {bits}"
            ),
        }
    }
}

impl std::error::Error for PayloadError {}

impl Bits {
    /// Unarmours `payload` (six bits a character) less `fill_bits` at the end.
    ///
    /// # Errors
    /// [`PayloadError::BadCharacter`] for a character outside the alphabet.
    pub fn unarmor(payload: &[u8], fill_bits: u8) -> Result<Bits, PayloadError> {
        let mut bytes = vec![0u8; (payload.len() * 6).div_ceil(8)];
        for (i, c) in payload.iter().enumerate() {
            let v = match c {
                48..=87 => c - 48,
                96..=119 => c - 56,
                _ => return Err(PayloadError::BadCharacter(*c)),
            };
            for b in 0..6 {
                if v & (0x20 >> b) != 0 {
                    let bit = i * 6 + b;
                    bytes[bit / 8] |= 0x80 >> (bit % 8);
                }
            }
        }
        let len = (payload.len() * 6).saturating_sub(usize::from(fill_bits));
        Ok(Bits { bytes, len })
    }

    /// Number of bits.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No bits at all.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `width` (at most 32) bits from `start` as an unsigned number, `None` past the end.
    pub fn uint(&self, start: usize, width: usize) -> Option<u32> {
        if width > 32 || start + width > self.len {
            return None;
        }
        let mut v = 0u32;
        for bit in start..start + width {
            v = (v << 1) | u32::from((self.bytes[bit / 8] >> (7 - bit % 8)) & 1);
        }
        Some(v)
    }

    /// `width` (2..=32) bits from `start` as a two's complement number.
    pub fn int(&self, start: usize, width: usize) -> Option<i32> {
        let u = self.uint(start, width)?;
        let shift = 32 - width as u32;
        Some(((u << shift) as i32) >> shift)
    }

    /// `chars` six-bit characters from `start`; trailing `@` (the padding) and spaces cut.
    pub fn text(&self, start: usize, chars: usize) -> Option<String> {
        let mut s = String::with_capacity(chars);
        for i in 0..chars {
            let v = self.uint(start + 6 * i, 6)? as u8;
            s.push(char::from(if v < 32 { v + 64 } else { v }));
        }
        let trimmed = s.trim_end_matches(['@', ' ']).to_string();
        Some(trimmed)
    }
}

/// A position report's fields (types 1, 2, 3, 18, 19, 27).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Position {
    /// Latitude \[deg\], `None` when not available.
    pub lat_deg: Option<f64>,
    /// Longitude \[deg\], `None` when not available.
    pub lon_deg: Option<f64>,
    /// Speed over ground \[kn\].
    pub sog_kn: Option<f64>,
    /// Course over ground \[deg\].
    pub cog_deg: Option<f64>,
    /// True heading \[deg\] (type 27 has none).
    pub heading_deg: Option<f64>,
    /// Navigational status 0..=15 (class A and long range only; 15 "not defined").
    pub nav_status: Option<u8>,
}

/// A static message's fields (type 5, type 24 part A or B, and the static part of 19).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Static {
    /// Type 24's part: `A` (name) or `B` (type, call sign, dimensions); `None` for types 5, 19.
    pub part: Option<char>,
    /// Vessel name.
    pub name: Option<String>,
    /// Call sign.
    pub call_sign: Option<String>,
    /// Ship and cargo type (ITU-R M.1371 table 53; 0 "not available").
    pub ship_type: Option<u8>,
    /// Distance from the reference point to the bow \[m\].
    pub to_bow_m: Option<u16>,
    /// Distance from the reference point to the stern \[m\].
    pub to_stern_m: Option<u16>,
}

impl Static {
    /// Length overall \[m\] when the message gives it (bow plus stern, non-zero).
    pub fn length_m(&self) -> Option<f64> {
        let l = f64::from(self.to_bow_m?) + f64::from(self.to_stern_m?);
        (l > 0.0).then_some(l)
    }
}

/// What a message says, beyond its header.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Body {
    /// A position report.
    Position(Position),
    /// Static and voyage data.
    Static(Static),
    /// Type 19: a class B position report with the static data in it.
    PositionAndStatic {
        /// The position part.
        position: Position,
        /// The static part.
        #[serde(rename = "static")]
        static_data: Static,
    },
    /// A type read no further than its header (base stations, binary, safety, ...).
    NotDecoded,
}

/// A decoded message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Message {
    /// Message type 1..=27 (0 and 28..=63 are not assigned, but read as far as the header).
    pub message_type: u8,
    /// Repeat indicator 0..=3.
    pub repeat: u8,
    /// MMSI of the sender.
    pub mmsi: u32,
    /// The fields of the types decoded in full.
    #[serde(flatten)]
    pub body: Body,
}

/// The common name of a message type.
pub fn type_name(message_type: u8) -> &'static str {
    match message_type {
        1..=3 => "position report class A",
        4 => "base station report",
        5 => "static and voyage data",
        6 => "binary addressed",
        7 => "binary acknowledge",
        8 => "binary broadcast",
        9 => "SAR aircraft position",
        10 => "UTC/date inquiry",
        11 => "UTC/date response",
        12 => "addressed safety",
        13 => "safety acknowledge",
        14 => "safety broadcast",
        15 => "interrogation",
        16 => "assignment mode command",
        17 => "DGNSS broadcast",
        18 => "position report class B",
        19 => "extended position report class B",
        20 => "data link management",
        21 => "aid to navigation",
        22 => "channel management",
        23 => "group assignment",
        24 => "static data report",
        25 => "single slot binary",
        26 => "multiple slot binary",
        27 => "long range position report",
        _ => "not assigned",
    }
}

fn not(v: Option<u32>, na: u32) -> Option<u32> {
    v.filter(|x| *x != na)
}

/// Longitude and latitude in `unit` of a minute, with the "not available" values 181 / 91 deg.
fn lon_lat(
    bits: &Bits,
    lon_at: (usize, usize),
    lat_at: (usize, usize),
    per_minute: f64,
) -> (Option<f64>, Option<f64>) {
    let deg = |raw: i32| f64::from(raw) / (60.0 * per_minute);
    let lon = bits
        .int(lon_at.0, lon_at.1)
        .filter(|r| f64::from(*r) != 181.0 * 60.0 * per_minute)
        .map(deg);
    let lat = bits
        .int(lat_at.0, lat_at.1)
        .filter(|r| f64::from(*r) != 91.0 * 60.0 * per_minute)
        .map(deg);
    (lon, lat)
}

fn need(bits: &Bits, message_type: u8, needed: usize) -> Result<(), PayloadError> {
    if bits.len() < needed {
        Err(PayloadError::TooShort {
            message_type,
            bits: bits.len(),
            needed,
        })
    } else {
        Ok(())
    }
}

fn tenths(v: Option<u32>) -> Option<f64> {
    v.map(|x| f64::from(x) / 10.0)
}

/// Class B position fields (18, 19: the same layout up to the heading).
fn class_b_position(bits: &Bits) -> Position {
    let (lon_deg, lat_deg) = lon_lat(bits, (57, 28), (85, 27), 10_000.0);
    Position {
        lat_deg,
        lon_deg,
        sog_kn: tenths(not(bits.uint(46, 10), 1023)),
        cog_deg: tenths(not(bits.uint(112, 12), 3600)),
        heading_deg: not(bits.uint(124, 9), 511).map(f64::from),
        nav_status: None,
    }
}

fn dimensions(bits: &Bits, at: usize) -> (Option<u16>, Option<u16>) {
    (
        bits.uint(at, 9).map(|v| v as u16),
        bits.uint(at + 9, 9).map(|v| v as u16),
    )
}

/// Decodes a complete payload.
///
/// # Errors
/// [`PayloadError`] for a character outside the alphabet, or a payload too short for the
/// header (38 bits).
pub fn decode(payload: &[u8], fill_bits: u8) -> Result<Message, PayloadError> {
    let bits = Bits::unarmor(payload, fill_bits)?;
    let message_type = bits.uint(0, 6).unwrap_or(0) as u8;
    need(&bits, message_type, 38)?;
    let repeat = bits.uint(6, 2).unwrap_or(0) as u8;
    let mmsi = bits.uint(8, 30).unwrap_or(0);
    let body = match message_type {
        1..=3 => {
            let (lon_deg, lat_deg) = lon_lat(&bits, (61, 28), (89, 27), 10_000.0);
            Body::Position(Position {
                lat_deg,
                lon_deg,
                sog_kn: tenths(not(bits.uint(50, 10), 1023)),
                cog_deg: tenths(not(bits.uint(116, 12), 3600)),
                heading_deg: not(bits.uint(128, 9), 511).map(f64::from),
                nav_status: bits.uint(38, 4).map(|v| v as u8),
            })
        }
        18 => Body::Position(class_b_position(&bits)),
        19 => {
            let (to_bow_m, to_stern_m) = dimensions(&bits, 271);
            Body::PositionAndStatic {
                position: class_b_position(&bits),
                static_data: Static {
                    part: None,
                    name: bits.text(143, 20),
                    call_sign: None,
                    ship_type: bits.uint(263, 8).map(|v| v as u8),
                    to_bow_m,
                    to_stern_m,
                },
            }
        }
        27 => {
            // Lon 18 and lat 17 bits in tenths of a minute; SOG in knots, COG in degrees.
            let (lon_deg, lat_deg) = lon_lat(&bits, (44, 18), (62, 17), 10.0);
            Body::Position(Position {
                lat_deg,
                lon_deg,
                sog_kn: not(bits.uint(79, 6), 63).map(f64::from),
                cog_deg: not(bits.uint(85, 9), 511).map(f64::from),
                heading_deg: None,
                nav_status: bits.uint(40, 4).map(|v| v as u8),
            })
        }
        5 => {
            let (to_bow_m, to_stern_m) = dimensions(&bits, 240);
            Body::Static(Static {
                part: None,
                name: bits.text(112, 20),
                call_sign: bits.text(70, 7),
                ship_type: bits.uint(232, 8).map(|v| v as u8),
                to_bow_m,
                to_stern_m,
            })
        }
        24 => match bits.uint(38, 2) {
            Some(0) => Body::Static(Static {
                part: Some('A'),
                name: bits.text(40, 20),
                call_sign: None,
                ship_type: None,
                to_bow_m: None,
                to_stern_m: None,
            }),
            Some(1) => {
                let (to_bow_m, to_stern_m) = dimensions(&bits, 132);
                Body::Static(Static {
                    part: Some('B'),
                    name: None,
                    call_sign: bits.text(90, 7),
                    ship_type: bits.uint(40, 8).map(|v| v as u8),
                    to_bow_m,
                    to_stern_m,
                })
            }
            // Parts 2 and 3 are not defined; or the part number is cut off.
            _ => Body::NotDecoded,
        },
        _ => Body::NotDecoded,
    };
    Ok(Message {
        message_type,
        repeat,
        mmsi,
        body,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_a_reference_message() {
        // gpsd's AIVDM reference sentence: type 1, MMSI 366053209.
        let m = decode(b"15M67FC000G?ufbE`FepT@3n00Sa", 0).unwrap();
        assert_eq!((m.message_type, m.mmsi), (1, 366053209));
        let Body::Position(p) = m.body else {
            panic!("{m:?}")
        };
        assert!((p.lat_deg.unwrap() - 37.802_118).abs() < 1e-5, "{p:?}");
        assert!((p.lon_deg.unwrap() + 122.341_618).abs() < 1e-5, "{p:?}");
        assert_eq!(p.sog_kn, Some(0.0));
        assert_eq!(p.nav_status, Some(3));
        assert_eq!((p.cog_deg, p.heading_deg), (Some(219.3), Some(1.0)));
    }

    #[test]
    fn long_range_report_in_tenths_of_a_minute() {
        // Built from the layout: MMSI 257000001, 62.5 N, 6.25 E, 12 kn, COG 270.
        let mut bits = [0u8; 96];
        let mut put = |at: usize, width: usize, v: i64| {
            for i in 0..width {
                bits[at + i] = ((v >> (width - 1 - i)) & 1) as u8;
            }
        };
        put(0, 6, 27);
        put(8, 30, 257_000_001);
        put(40, 4, 0);
        put(44, 18, (6.25 * 600.0) as i64);
        put(62, 17, (62.5 * 600.0) as i64);
        put(79, 6, 12);
        put(85, 9, 270);
        let armoured: Vec<u8> = bits
            .chunks(6)
            .map(|c| {
                let v = c.iter().fold(0u8, |a, b| (a << 1) | b);
                if v < 40 {
                    v + 48
                } else {
                    v + 56
                }
            })
            .collect();
        let m = decode(&armoured, 0).unwrap();
        assert_eq!((m.message_type, m.mmsi), (27, 257_000_001));
        assert_eq!(
            m.body,
            Body::Position(Position {
                lat_deg: Some(62.5),
                lon_deg: Some(6.25),
                sog_kn: Some(12.0),
                cog_deg: Some(270.0),
                heading_deg: None,
                nav_status: Some(0),
            })
        );
    }

    #[test]
    fn short_payloads_and_bad_characters_are_errors() {
        assert_eq!(
            decode(b"15M67F", 0),
            Err(PayloadError::TooShort {
                message_type: 1,
                bits: 36,
                needed: 38
            })
        );
        // Cut after the longitude: the fields it does not reach are not available.
        let m = decode(b"15M67FC000G?ufbE", 0).unwrap();
        let Body::Position(p) = m.body else {
            panic!("{m:?}")
        };
        assert_eq!((p.lat_deg, p.cog_deg, p.heading_deg), (None, None, None));
        assert!((p.lon_deg.unwrap() + 122.341_618).abs() < 1e-5, "{p:?}");
        assert_eq!(decode(b"1!", 0), Err(PayloadError::BadCharacter(b'!')));
        assert_eq!(Bits::unarmor(b"w", 0).unwrap().uint(0, 6), Some(63));
        assert_eq!(Bits::unarmor(b"w", 2).unwrap().len(), 4);
    }
}
