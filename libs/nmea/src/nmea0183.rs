//! NMEA 0183 (IEC 61162-1) own-ship sentences: a parser that never panics and an encoder whose
//! output parses back to the same values. The hardware bridge reads and writes its sentences
//! here; AIS lines are only framed here and decoded by [`crate::AisDecoder`].
//!
//! # Framing
//! A sentence is `$TTSSS,f1,f2,...*HH` with an optional `\r\n`: `TT` the talker, `SSS` the
//! sentence type, `HH` the XOR of every byte between `$` and `*` in upper-case hex. The checksum
//! is required (IEC 61162-1 makes it mandatory). Lines are printable ASCII of at most
//! [`MAX_LINE_LEN`] bytes (the standard says 82; real receivers exceed it, so the limit is
//! lenient). `!` lines (AIVDM / AIVDO encapsulation) are checked the same way and handed back
//! whole as [`Frame::Ais`] for an AIS decoder.
//!
//! # Talkers
//! Parsing is talker-agnostic for the sentence types it knows, but the talker must be one of
//! the standard ids in [`KNOWN_TALKERS`] (GNSS `GP GL GA GB BD GQ GI GN`, heading `HE HC HN`,
//! `TI` rate of turn, `II IN` integrated systems, `AG AP` autopilots); anything else is
//! [`NmeaError::UnknownTalker`], counted like any other malformed line.
//!
//! # Sentences, fields and printed precision
//! | type | fields (as encoded) |
//! |---|---|
//! | GGA | UTC `hhmmss.ss`, lat `ddmm.mmmmmm`,N/S, lon `dddmm.mmmmmm`,E/W, quality 0-8, satellites `00`, HDOP `0.0`, altitude `0.0`,M, geoid separation `0.0`,M, age of DGPS (empty), station (empty) |
//! | RMC | UTC, status A/V, lat,N/S, lon,E/W, SOG knots `0.00`, COG deg true `0.00`, date `ddmmyy`, variation (empty),(empty), mode A/D/E/M/S/N |
//! | HDT | heading deg true `0.00`, `T` |
//! | THS | heading deg true `0.00`, mode A/E/M/S/V |
//! | VTG | COG true `0.00`,T, COG magnetic (empty),M, SOG knots `0.00`,N, SOG km/h `0.00`,K, mode |
//! | ROT | rate of turn deg/min `0.00` (negative: bow to port), status A/V |
//! | HTC | override A/V, rudder angle deg `0.0`, rudder direction L/R, steering mode M/S/H/T/R, turn mode R/T/N, rudder limit deg `0.0`, off-heading limit (empty), radius (empty), rate of turn (empty), heading to steer deg `0.0`, off-track limit (empty), track (empty), heading reference T, sentence status C/R |
//! | TRC | thruster number, RPM demand `0.0`, RPM mode P/R/V, pitch demand (empty), pitch mode V, azimuth (empty), operating location B/P/S/C/E/W, sentence status C/R |
//!
//! An empty numeric field parses as `None`. Ranges enforced on input: latitude <= 90 deg,
//! longitude <= 180 deg, minutes < 60, UTC hours < 24, minutes < 60, seconds < 61, headings and
//! courses in [0, 360], speeds >= 0, GGA quality <= 8, rudder angle <= 90 deg, a percent demand
//! within +-100 %. Out-of-range is [`NmeaError::OutOfRange`].
//!
//! ```
//! use fairway_nmea::nmea0183::{parse, encode, Frame, Sentence, Hdt};
//! let line = encode(*b"HE", &Sentence::Hdt(Hdt { heading_deg: 274.5 }));
//! assert_eq!(line, "$HEHDT,274.50,T*1B\r\n");
//! let Ok(Frame::Sentence(t, Sentence::Hdt(h))) = parse(line.as_bytes()) else { panic!() };
//! assert_eq!((&t, h.heading_deg), (b"HE", 274.5));
//! assert!(parse(b"$HEHDT,274.50,T*1C").is_err()); // bad checksum
//! ```

use std::fmt::Write as _;

/// Longest line accepted, without the line end.
pub const MAX_LINE_LEN: usize = 160;

/// Talker ids accepted.
pub const KNOWN_TALKERS: [&[u8; 2]; 16] = [
    b"GP", b"GL", b"GA", b"GB", b"BD", b"GQ", b"GI", b"GN", b"HE", b"HC", b"HN", b"TI", b"II",
    b"IN", b"AG", b"AP",
];

/// Why a line was rejected. Every variant is counted by [`NmeaCounters`] and the line skipped.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NmeaError {
    /// Empty, too long, not printable ASCII, or not starting with `$` / `!`.
    #[error("not an NMEA line (junk)")]
    Junk,
    /// No `*HH` at the end (truncated line).
    #[error("no checksum (truncated line)")]
    NoChecksum,
    /// The checksum does not match.
    #[error("checksum {got:02X}, computed {computed:02X}")]
    BadChecksum {
        /// The one in the line.
        got: u8,
        /// The XOR of the body.
        computed: u8,
    },
    /// The address field is not `TTSSS`.
    #[error("bad address field")]
    BadAddress,
    /// The talker is not a known one.
    #[error("unknown talker {0:?}")]
    UnknownTalker(String),
    /// A sentence type this codec does not know (not an error of the line, but skipped).
    #[error("unsupported sentence {0}")]
    Unsupported(String),
    /// Fewer fields than the sentence needs.
    #[error("{sentence}: {got} fields, need {need}")]
    Truncated {
        /// Sentence type.
        sentence: &'static str,
        /// Fields present.
        got: usize,
        /// Fields needed.
        need: usize,
    },
    /// A field is not the expected number or letter.
    #[error("{sentence} field {field}: not a valid value")]
    BadField {
        /// Sentence type.
        sentence: &'static str,
        /// 1-based field index.
        field: usize,
    },
    /// A field is a number outside its range.
    #[error("{sentence} field {field}: out of range")]
    OutOfRange {
        /// Sentence type.
        sentence: &'static str,
        /// 1-based field index.
        field: usize,
    },
}

/// GGA: GNSS fix data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gga {
    /// UTC time of day \[s\].
    pub utc_s: Option<f64>,
    /// Latitude, north positive \[deg\] (None when the receiver has no fix).
    pub lat_deg: Option<f64>,
    /// Longitude, east positive \[deg\].
    pub lon_deg: Option<f64>,
    /// Fix quality: 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6 estimated, ...
    pub quality: u8,
    /// Satellites in use.
    pub satellites: Option<u8>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Antenna altitude above mean sea level \[m\].
    pub altitude_m: Option<f64>,
    /// Geoid separation \[m\].
    pub geoid_separation_m: Option<f64>,
}

/// RMC: recommended minimum GNSS data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rmc {
    /// UTC time of day \[s\].
    pub utc_s: Option<f64>,
    /// Status A (valid) is true, V (warning) false.
    pub valid: bool,
    /// Latitude \[deg\].
    pub lat_deg: Option<f64>,
    /// Longitude \[deg\].
    pub lon_deg: Option<f64>,
    /// Speed over ground \[kn\].
    pub sog_kn: Option<f64>,
    /// Course over ground, true \[deg\].
    pub cog_deg: Option<f64>,
    /// Date (day 1-31, month 1-12, year 2000-2099... as two digits + 2000).
    pub date: Option<(u8, u8, u16)>,
    /// Mode indicator (NMEA 2.3+), e.g. `A` autonomous, `N` not valid.
    pub mode: Option<char>,
}

/// HDT: true heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hdt {
    /// Heading, true \[deg\].
    pub heading_deg: f64,
}

/// THS: true heading and status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ths {
    /// Heading, true \[deg\] (None when empty).
    pub heading_deg: Option<f64>,
    /// Mode: A autonomous, E estimated, M manual, S simulator, V not valid.
    pub mode: char,
}

/// VTG: course and speed over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vtg {
    /// Course over ground, true \[deg\].
    pub cog_deg: Option<f64>,
    /// Speed over ground \[kn\].
    pub sog_kn: Option<f64>,
    /// Speed over ground \[km/h\].
    pub sog_kmh: Option<f64>,
    /// Mode indicator (A, D, E, M, S, N), when present.
    pub mode: Option<char>,
}

/// ROT: rate of turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rot {
    /// Rate of turn \[deg/min\], negative: bow turns to port.
    pub rate_degpmin: Option<f64>,
    /// Status A (valid) is true.
    pub valid: bool,
}

/// Selected steering mode of HTC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SteeringMode {
    /// M: manual steering.
    Manual,
    /// S: stand-alone heading control.
    StandAlone,
    /// H: heading control with an external heading reference.
    Heading,
    /// T: track control.
    Track,
    /// R: direct rudder control.
    Rudder,
}

impl SteeringMode {
    fn letter(self) -> char {
        match self {
            Self::Manual => 'M',
            Self::StandAlone => 'S',
            Self::Heading => 'H',
            Self::Track => 'T',
            Self::Rudder => 'R',
        }
    }

    fn from_letter(c: char) -> Option<Self> {
        Some(match c {
            'M' => Self::Manual,
            'S' => Self::StandAlone,
            'H' => Self::Heading,
            'T' => Self::Track,
            'R' => Self::Rudder,
            _ => return None,
        })
    }
}

/// HTC: heading / track control command (the fields Fairway uses; the others are empty).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Htc {
    /// Override in use (A) is true.
    pub override_on: bool,
    /// Commanded rudder angle, positive to starboard \[deg\] (encoded as magnitude + L/R).
    pub rudder_deg: Option<f64>,
    /// Selected steering mode.
    pub mode: SteeringMode,
    /// Commanded rudder limit \[deg\].
    pub rudder_limit_deg: Option<f64>,
    /// Commanded heading to steer, true \[deg\].
    pub heading_to_steer_deg: Option<f64>,
    /// Sentence status: true for a command (C), false for a status report (R).
    pub command: bool,
}

/// TRC: thruster control; Fairway uses thruster 1 as the main propulsion, RPM demand in percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trc {
    /// Thruster number (1-based).
    pub thruster: u8,
    /// RPM demand: percent of maximum when `percent`, else rev/min; negative astern.
    pub rpm_demand: Option<f64>,
    /// RPM mode P (percent) is true, R (rev/min) false; V (invalid) parses with `rpm_demand` None.
    pub percent: bool,
    /// Operating location: B bridge, P port wing, S starboard wing, C control room, E engine, W wing.
    pub location: char,
    /// Sentence status: true for a command (C).
    pub command: bool,
}

/// A sentence this codec knows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sentence {
    /// GNSS fix.
    Gga(Gga),
    /// Recommended minimum.
    Rmc(Rmc),
    /// True heading.
    Hdt(Hdt),
    /// True heading with status.
    Ths(Ths),
    /// Course and speed over ground.
    Vtg(Vtg),
    /// Rate of turn.
    Rot(Rot),
    /// Heading / track control command.
    Htc(Htc),
    /// Thruster control.
    Trc(Trc),
}

impl Sentence {
    /// The three-letter type.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Gga(_) => "GGA",
            Self::Rmc(_) => "RMC",
            Self::Hdt(_) => "HDT",
            Self::Ths(_) => "THS",
            Self::Vtg(_) => "VTG",
            Self::Rot(_) => "ROT",
            Self::Htc(_) => "HTC",
            Self::Trc(_) => "TRC",
        }
    }
}

/// A line that passed framing and checksum.
#[derive(Debug, Clone, PartialEq)]
pub enum Frame<'a> {
    /// A known sentence with its talker.
    Sentence([u8; 2], Sentence),
    /// An encapsulated (`!`) AIS line, checksum checked, without line end.
    Ais(&'a str),
}

/// The XOR checksum of `body` (the bytes between `$` / `!` and `*`).
pub fn checksum(body: &[u8]) -> u8 {
    body.iter().fold(0, |a, b| a ^ b)
}

fn hex(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'A'..=b'F' => Some(b - b'A' + 10),
        b'a'..=b'f' => Some(b - b'a' + 10),
        _ => None,
    }
}

/// Parses one line (with or without `\r\n`).
///
/// # Errors
/// [`NmeaError`] for anything malformed; never panics on any input.
pub fn parse(line: &[u8]) -> Result<Frame<'_>, NmeaError> {
    let mut end = line.len();
    while end > 0 && matches!(line[end - 1], b'\r' | b'\n') {
        end -= 1;
    }
    let line = &line[..end];
    if line.is_empty()
        || line.len() > MAX_LINE_LEN
        || !line.iter().all(|b| (0x20..0x7f).contains(b))
        || !matches!(line[0], b'$' | b'!')
    {
        return Err(NmeaError::Junk);
    }
    // Printable ASCII checked above, so this is valid UTF-8.
    let text = std::str::from_utf8(line).map_err(|_| NmeaError::Junk)?;
    let star = text.rfind('*').ok_or(NmeaError::NoChecksum)?;
    let tail = &line[star + 1..];
    if tail.len() != 2 {
        return Err(NmeaError::NoChecksum);
    }
    let (Some(hi), Some(lo)) = (hex(tail[0]), hex(tail[1])) else {
        return Err(NmeaError::NoChecksum);
    };
    let got = hi << 4 | lo;
    let body = &text[1..star];
    let computed = checksum(body.as_bytes());
    if got != computed {
        return Err(NmeaError::BadChecksum { got, computed });
    }
    if line[0] == b'!' {
        return Ok(Frame::Ais(text));
    }
    let mut fields = body.split(',');
    let address = fields.next().unwrap_or("").as_bytes();
    if address.len() != 5 || !address.iter().all(|b| b.is_ascii_uppercase()) {
        return Err(NmeaError::BadAddress);
    }
    let talker = [address[0], address[1]];
    // The type first: a sentence nobody here decodes is "unsupported" whoever sent it.
    if !matches!(
        &address[2..],
        b"GGA" | b"RMC" | b"HDT" | b"THS" | b"VTG" | b"ROT" | b"HTC" | b"TRC"
    ) {
        return Err(NmeaError::Unsupported(
            String::from_utf8_lossy(&address[2..]).into(),
        ));
    }
    if !KNOWN_TALKERS.contains(&&talker) {
        return Err(NmeaError::UnknownTalker(
            String::from_utf8_lossy(&talker).into(),
        ));
    }
    let f: Vec<&str> = fields.collect();
    let sentence = match &address[2..] {
        b"GGA" => Sentence::Gga(parse_gga(&f)?),
        b"RMC" => Sentence::Rmc(parse_rmc(&f)?),
        b"HDT" => Sentence::Hdt(parse_hdt(&f)?),
        b"THS" => Sentence::Ths(parse_ths(&f)?),
        b"VTG" => Sentence::Vtg(parse_vtg(&f)?),
        b"ROT" => Sentence::Rot(parse_rot(&f)?),
        b"HTC" => Sentence::Htc(parse_htc(&f)?),
        b"TRC" => Sentence::Trc(parse_trc(&f)?),
        other => {
            return Err(NmeaError::Unsupported(
                String::from_utf8_lossy(other).into(),
            ))
        }
    };
    Ok(Frame::Sentence(talker, sentence))
}

/// Field access with the sentence name for errors.
struct Fields<'a, 'b> {
    name: &'static str,
    f: &'b [&'a str],
}

impl<'a> Fields<'a, '_> {
    fn need(name: &'static str, f: &[&'a str], need: usize) -> Result<(), NmeaError> {
        if f.len() < need {
            Err(NmeaError::Truncated {
                sentence: name,
                got: f.len(),
                need,
            })
        } else {
            Ok(())
        }
    }

    fn raw(&self, i: usize) -> &'a str {
        self.f.get(i - 1).copied().unwrap_or("")
    }

    fn bad(&self, i: usize) -> NmeaError {
        NmeaError::BadField {
            sentence: self.name,
            field: i,
        }
    }

    fn range(&self, i: usize) -> NmeaError {
        NmeaError::OutOfRange {
            sentence: self.name,
            field: i,
        }
    }

    /// A decimal number (digits, one optional sign, one optional point) or None when empty.
    fn num(&self, i: usize) -> Result<Option<f64>, NmeaError> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        let digits = s.strip_prefix(['-', '+']).unwrap_or(s);
        let ok = !digits.is_empty()
            && digits.bytes().all(|b| b.is_ascii_digit() || b == b'.')
            && digits.bytes().filter(|&b| b == b'.').count() <= 1
            && digits.bytes().any(|b| b.is_ascii_digit());
        if !ok {
            return Err(self.bad(i));
        }
        let v: f64 = s.parse().map_err(|_| self.bad(i))?;
        if v.is_finite() {
            Ok(Some(v))
        } else {
            Err(self.bad(i))
        }
    }

    fn num_in(&self, i: usize, lo: f64, hi: f64) -> Result<Option<f64>, NmeaError> {
        match self.num(i)? {
            Some(v) if !(lo..=hi).contains(&v) => Err(self.range(i)),
            v => Ok(v),
        }
    }

    fn letter(&self, i: usize, allowed: &str) -> Result<Option<char>, NmeaError> {
        let s = self.raw(i);
        let mut chars = s.chars();
        match (chars.next(), chars.next()) {
            (None, _) => Ok(None),
            (Some(c), None) if allowed.contains(c) => Ok(Some(c)),
            _ => Err(self.bad(i)),
        }
    }

    fn letter_req(&self, i: usize, allowed: &str) -> Result<char, NmeaError> {
        self.letter(i, allowed)?.ok_or_else(|| self.bad(i))
    }

    /// `hhmmss.ss` to seconds of day.
    fn utc(&self, i: usize) -> Result<Option<f64>, NmeaError> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        let b = s.as_bytes();
        if b.len() < 6 || !b[..6].iter().all(u8::is_ascii_digit) {
            return Err(self.bad(i));
        }
        let h = f64::from((b[0] - b'0') * 10 + (b[1] - b'0'));
        let m = f64::from((b[2] - b'0') * 10 + (b[3] - b'0'));
        let sec = Fields {
            name: self.name,
            f: &[&s[4..]],
        }
        .num(1)
        .map_err(|_| self.bad(i))?
        .unwrap_or(0.0);
        if h >= 24.0 || m >= 60.0 || !(0.0..61.0).contains(&sec) {
            return Err(self.range(i));
        }
        Ok(Some(h * 3600.0 + m * 60.0 + sec))
    }

    /// `(d)ddmm.mmmm` + hemisphere to signed degrees.
    fn angle(&self, i: usize, deg_digits: usize, max: f64, pos: char, neg: char) -> AngleResult {
        let s = self.raw(i);
        let hemi = self.letter(i + 1, &format!("{pos}{neg}"))?;
        if s.is_empty() {
            return if hemi.is_none() {
                Ok(None)
            } else {
                Err(self.bad(i))
            };
        }
        let hemi = hemi.ok_or_else(|| self.bad(i + 1))?;
        if s.len() < deg_digits + 2 || !s.as_bytes()[..deg_digits].iter().all(u8::is_ascii_digit) {
            return Err(self.bad(i));
        }
        let deg: f64 = s[..deg_digits].parse().map_err(|_| self.bad(i))?;
        let min = Fields {
            name: self.name,
            f: &[&s[deg_digits..]],
        }
        .num(1)
        .map_err(|_| self.bad(i))?
        .ok_or_else(|| self.bad(i))?;
        if s[deg_digits..].starts_with(['-', '+']) {
            return Err(self.bad(i));
        }
        if min >= 60.0 {
            return Err(self.range(i));
        }
        let v = deg + min / 60.0;
        if v > max {
            return Err(self.range(i));
        }
        Ok(Some(if hemi == neg { -v } else { v }))
    }
}

type AngleResult = Result<Option<f64>, NmeaError>;

fn parse_gga(f: &[&str]) -> Result<Gga, NmeaError> {
    Fields::need("GGA", f, 14)?;
    let x = Fields { name: "GGA", f };
    let quality = x.num_in(6, 0.0, 8.0)?.ok_or_else(|| x.bad(6))?;
    if quality.fract() != 0.0 {
        return Err(x.bad(6));
    }
    let sats = x.num_in(7, 0.0, 99.0)?;
    if sats.is_some_and(|s| s.fract() != 0.0) {
        return Err(x.bad(7));
    }
    Ok(Gga {
        utc_s: x.utc(1)?,
        lat_deg: x.angle(2, 2, 90.0, 'N', 'S')?,
        lon_deg: x.angle(4, 3, 180.0, 'E', 'W')?,
        quality: quality as u8,
        satellites: sats.map(|s| s as u8),
        hdop: x.num_in(8, 0.0, 100.0)?,
        altitude_m: x.num_in(9, -10_000.0, 100_000.0)?,
        geoid_separation_m: x.num_in(11, -1000.0, 1000.0)?,
    })
}

fn parse_rmc(f: &[&str]) -> Result<Rmc, NmeaError> {
    Fields::need("RMC", f, 11)?;
    let x = Fields { name: "RMC", f };
    let date = match x.raw(9) {
        "" => None,
        s if s.len() == 6 && s.bytes().all(|b| b.is_ascii_digit()) => {
            let n = |k: usize| (s.as_bytes()[k] - b'0') * 10 + (s.as_bytes()[k + 1] - b'0');
            let (d, m, y) = (n(0), n(2), n(4));
            if !(1..=31).contains(&d) || !(1..=12).contains(&m) {
                return Err(x.range(9));
            }
            Some((d, m, 2000 + u16::from(y)))
        }
        _ => return Err(x.bad(9)),
    };
    Ok(Rmc {
        utc_s: x.utc(1)?,
        valid: x.letter_req(2, "AV")? == 'A',
        lat_deg: x.angle(3, 2, 90.0, 'N', 'S')?,
        lon_deg: x.angle(5, 3, 180.0, 'E', 'W')?,
        sog_kn: x.num_in(7, 0.0, 10_000.0)?,
        cog_deg: x.num_in(8, 0.0, 360.0)?,
        date,
        mode: x.letter(12, "ADEFMNPRSV")?,
    })
}

fn parse_hdt(f: &[&str]) -> Result<Hdt, NmeaError> {
    Fields::need("HDT", f, 2)?;
    let x = Fields { name: "HDT", f };
    x.letter_req(2, "T")?;
    Ok(Hdt {
        heading_deg: x.num_in(1, 0.0, 360.0)?.ok_or_else(|| x.bad(1))?,
    })
}

fn parse_ths(f: &[&str]) -> Result<Ths, NmeaError> {
    Fields::need("THS", f, 2)?;
    let x = Fields { name: "THS", f };
    Ok(Ths {
        heading_deg: x.num_in(1, 0.0, 360.0)?,
        mode: x.letter_req(2, "AEMSV")?,
    })
}

fn parse_vtg(f: &[&str]) -> Result<Vtg, NmeaError> {
    Fields::need("VTG", f, 8)?;
    let x = Fields { name: "VTG", f };
    // Unit letters (NMEA 2.x and later); empty is tolerated for receivers that omit them.
    for (i, c) in [(2, "T"), (4, "M"), (6, "N"), (8, "K")] {
        x.letter(i, c)?;
    }
    Ok(Vtg {
        cog_deg: x.num_in(1, 0.0, 360.0)?,
        sog_kn: x.num_in(5, 0.0, 10_000.0)?,
        sog_kmh: x.num_in(7, 0.0, 20_000.0)?,
        mode: x.letter(9, "ADEFMNPRSV")?,
    })
}

fn parse_rot(f: &[&str]) -> Result<Rot, NmeaError> {
    Fields::need("ROT", f, 2)?;
    let x = Fields { name: "ROT", f };
    Ok(Rot {
        rate_degpmin: x.num_in(1, -100_000.0, 100_000.0)?,
        valid: x.letter_req(2, "AV")? == 'A',
    })
}

fn parse_htc(f: &[&str]) -> Result<Htc, NmeaError> {
    Fields::need("HTC", f, 13)?;
    let x = Fields { name: "HTC", f };
    let magnitude = x.num_in(2, 0.0, 90.0)?;
    let side = x.letter(3, "LR")?;
    let rudder_deg = match (magnitude, side) {
        (Some(m), Some('L')) => Some(-m),
        (Some(m), _) => Some(m),
        (None, _) => None,
    };
    let mode = SteeringMode::from_letter(x.letter_req(4, "MSHTR")?).ok_or_else(|| x.bad(4))?;
    x.letter(5, "RTN")?;
    x.letter(13, "TM")?;
    Ok(Htc {
        override_on: x.letter(1, "AV")? == Some('A'),
        rudder_deg,
        mode,
        rudder_limit_deg: x.num_in(6, 0.0, 90.0)?,
        heading_to_steer_deg: x.num_in(10, 0.0, 360.0)?,
        command: x.letter(14, "CR")? == Some('C'),
    })
}

fn parse_trc(f: &[&str]) -> Result<Trc, NmeaError> {
    Fields::need("TRC", f, 7)?;
    let x = Fields { name: "TRC", f };
    let thruster = x.num_in(1, 1.0, 99.0)?.ok_or_else(|| x.bad(1))?;
    if thruster.fract() != 0.0 {
        return Err(x.bad(1));
    }
    let mode = x.letter_req(3, "PRV")?;
    let rpm_demand = match (mode, x.num(2)?) {
        ('V', _) => None,
        ('P', Some(v)) if v.abs() > 100.0 => return Err(x.range(2)),
        (_, v) => v,
    };
    x.letter(5, "PDV")?;
    Ok(Trc {
        thruster: thruster as u8,
        rpm_demand,
        percent: mode == 'P',
        location: x.letter_req(7, "BPSCEW")?,
        command: x.letter(8, "CR")? == Some('C'),
    })
}

// ---------------------------------------------------------------------------------------------
// Encoding

fn opt(out: &mut String, v: Option<f64>, decimals: usize) {
    out.push(',');
    if let Some(v) = v {
        let _ = write!(out, "{v:.decimals$}");
    }
}

fn utc(out: &mut String, t: Option<f64>) {
    out.push(',');
    if let Some(t) = t {
        // Round to the printed hundredths first so 59.999 s never prints as "60.00".
        let cs = (t.rem_euclid(86_400.0) * 100.0).round() as u64 % 8_640_000;
        let (h, m, s) = (cs / 360_000, cs / 6000 % 60, cs % 6000);
        let _ = write!(out, "{h:02}{m:02}{:02}.{:02}", s / 100, s % 100);
    }
}

fn angle(out: &mut String, v: Option<f64>, deg_digits: usize, pos: char, neg: char) {
    match v {
        None => out.push_str(",,"),
        Some(v) => {
            // Whole micro-minutes, so the minutes never print as 60.
            let um = (v.abs() * 60e6).round() as u64;
            let (deg, um) = (um / 60_000_000, um % 60_000_000);
            let _ = write!(
                out,
                ",{deg:0deg_digits$}{:02}.{:06},{}",
                um / 1_000_000,
                um % 1_000_000,
                if v < 0.0 { neg } else { pos }
            );
        }
    }
}

fn letter(out: &mut String, c: Option<char>) {
    out.push(',');
    if let Some(c) = c {
        out.push(c);
    }
}

/// Encodes `sentence` with `talker` as a complete line: `$`, fields, `*HH\r\n`.
pub fn encode(talker: [u8; 2], sentence: &Sentence) -> String {
    let mut s = String::with_capacity(96);
    s.push('$');
    s.push(char::from(talker[0]));
    s.push(char::from(talker[1]));
    s.push_str(sentence.kind());
    match sentence {
        Sentence::Gga(g) => {
            utc(&mut s, g.utc_s);
            angle(&mut s, g.lat_deg, 2, 'N', 'S');
            angle(&mut s, g.lon_deg, 3, 'E', 'W');
            let _ = write!(s, ",{}", g.quality);
            s.push(',');
            if let Some(n) = g.satellites {
                let _ = write!(s, "{n:02}");
            }
            opt(&mut s, g.hdop, 1);
            opt(&mut s, g.altitude_m, 1);
            s.push_str(",M");
            opt(&mut s, g.geoid_separation_m, 1);
            s.push_str(",M,,");
        }
        Sentence::Rmc(r) => {
            utc(&mut s, r.utc_s);
            s.push_str(if r.valid { ",A" } else { ",V" });
            angle(&mut s, r.lat_deg, 2, 'N', 'S');
            angle(&mut s, r.lon_deg, 3, 'E', 'W');
            opt(&mut s, r.sog_kn, 2);
            opt(&mut s, r.cog_deg, 2);
            s.push(',');
            if let Some((d, m, y)) = r.date {
                let _ = write!(s, "{d:02}{m:02}{:02}", y % 100);
            }
            s.push_str(",,");
            letter(&mut s, r.mode);
        }
        Sentence::Hdt(h) => {
            opt(&mut s, Some(h.heading_deg), 2);
            s.push_str(",T");
        }
        Sentence::Ths(t) => {
            opt(&mut s, t.heading_deg, 2);
            letter(&mut s, Some(t.mode));
        }
        Sentence::Vtg(v) => {
            opt(&mut s, v.cog_deg, 2);
            s.push_str(",T,,M");
            opt(&mut s, v.sog_kn, 2);
            s.push_str(",N");
            opt(&mut s, v.sog_kmh, 2);
            s.push_str(",K");
            letter(&mut s, v.mode);
        }
        Sentence::Rot(r) => {
            opt(&mut s, r.rate_degpmin, 2);
            s.push_str(if r.valid { ",A" } else { ",V" });
        }
        Sentence::Htc(h) => {
            s.push_str(if h.override_on { ",A" } else { ",V" });
            opt(&mut s, h.rudder_deg.map(f64::abs), 1);
            letter(
                &mut s,
                h.rudder_deg
                    .map(|r| if r.is_sign_negative() { 'L' } else { 'R' }),
            );
            letter(&mut s, Some(h.mode.letter()));
            s.push_str(",N");
            opt(&mut s, h.rudder_limit_deg, 1);
            s.push_str(",,,");
            opt(&mut s, h.heading_to_steer_deg, 1);
            s.push_str(",,,T");
            s.push_str(if h.command { ",C" } else { ",R" });
        }
        Sentence::Trc(t) => {
            let _ = write!(s, ",{}", t.thruster);
            opt(&mut s, t.rpm_demand, 1);
            letter(
                &mut s,
                Some(match (t.rpm_demand, t.percent) {
                    (None, _) => 'V',
                    (Some(_), true) => 'P',
                    (Some(_), false) => 'R',
                }),
            );
            s.push_str(",,V,");
            letter(&mut s, Some(t.location));
            s.push_str(if t.command { ",C" } else { ",R" });
        }
    }
    let sum = checksum(&s.as_bytes()[1..]);
    let _ = write!(s, "*{sum:02X}\r\n");
    s
}

/// What a stream of lines held: accepted sentences by kind and rejected lines by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct NmeaCounters {
    /// Known sentences accepted.
    pub sentences: u64,
    /// Encapsulated AIS lines (AIVDM / AIVDO).
    pub ais: u64,
    /// Junk: not an NMEA line, binary, too long.
    pub junk: u64,
    /// No or malformed checksum (truncated lines).
    pub truncated: u64,
    /// Checksum mismatch.
    pub bad_checksum: u64,
    /// Unknown talker or malformed address.
    pub bad_talker: u64,
    /// Sentence types this codec does not decode.
    pub unsupported: u64,
    /// Missing fields, bad or out-of-range values.
    pub bad_field: u64,
}

impl NmeaCounters {
    /// Counts the outcome of one [`parse`].
    pub fn record(&mut self, r: &Result<Frame<'_>, NmeaError>) {
        let c = match r {
            Ok(Frame::Sentence(..)) => &mut self.sentences,
            Ok(Frame::Ais(_)) => &mut self.ais,
            Err(NmeaError::Junk) => &mut self.junk,
            Err(NmeaError::NoChecksum) => &mut self.truncated,
            Err(NmeaError::BadChecksum { .. }) => &mut self.bad_checksum,
            Err(NmeaError::BadAddress | NmeaError::UnknownTalker(_)) => &mut self.bad_talker,
            Err(NmeaError::Unsupported(_)) => &mut self.unsupported,
            Err(
                NmeaError::Truncated { .. }
                | NmeaError::BadField { .. }
                | NmeaError::OutOfRange { .. },
            ) => &mut self.bad_field,
        };
        *c += 1;
    }

    /// Every line rejected, whatever the reason (unsupported types excluded).
    pub fn rejected(&self) -> u64 {
        self.junk + self.truncated + self.bad_checksum + self.bad_talker + self.bad_field
    }
}

/// Knots to metres per second.
pub const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sentence(line: &str) -> Sentence {
        match parse(line.as_bytes()) {
            Ok(Frame::Sentence(_, s)) => s,
            other => panic!("{line}: {other:?}"),
        }
    }

    #[test]
    fn parses_real_receiver_lines() {
        // Checksums of real-world lines (u-blox, gpsd test logs).
        let Sentence::Gga(g) =
            sentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47")
        else {
            panic!()
        };
        assert_eq!(g.quality, 1);
        assert!((g.lat_deg.unwrap() - (48.0 + 7.038 / 60.0)).abs() < 1e-12);
        assert!((g.lon_deg.unwrap() - (11.0 + 31.0 / 60.0)).abs() < 1e-12);
        assert_eq!(g.utc_s, Some(12.0 * 3600.0 + 35.0 * 60.0 + 19.0));
        let Sentence::Rmc(r) =
            sentence("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")
        else {
            panic!()
        };
        assert!(r.valid);
        assert_eq!(r.date, Some((23, 3, 2094)));
        assert_eq!(
            (r.sog_kn, r.cog_deg, r.mode),
            (Some(22.4), Some(84.4), None)
        );
        let Sentence::Vtg(v) = sentence("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48") else {
            panic!()
        };
        assert_eq!((v.cog_deg, v.sog_kn, v.mode), (Some(54.7), Some(5.5), None));
    }

    #[test]
    fn rejects_each_kind_of_bad_line_with_its_reason() {
        let ok = encode(*b"GP", &Sentence::Hdt(Hdt { heading_deg: 10.0 }));
        let ok = ok.trim_end();
        assert!(parse(ok.as_bytes()).is_ok());
        assert_eq!(parse(b""), Err(NmeaError::Junk));
        assert_eq!(parse(b"\x00\xff$GPHDT"), Err(NmeaError::Junk));
        assert_eq!(
            parse(&ok.as_bytes()[..ok.len() - 3]),
            Err(NmeaError::NoChecksum)
        );
        let mut flipped = ok.to_string().into_bytes();
        flipped[8] = b'9';
        assert!(matches!(
            parse(&flipped),
            Err(NmeaError::BadChecksum { .. })
        ));
        let zz = "ZZHDT,10.00,T";
        let line = format!("${zz}*{:02X}", checksum(zz.as_bytes()));
        assert_eq!(
            parse(line.as_bytes()),
            Err(NmeaError::UnknownTalker("ZZ".into()))
        );
        for (body, want) in [
            (
                "HEHDT,400.0,T",
                NmeaError::OutOfRange {
                    sentence: "HDT",
                    field: 1,
                },
            ),
            (
                "HEHDT,nan,T",
                NmeaError::BadField {
                    sentence: "HDT",
                    field: 1,
                },
            ),
            (
                "HEHDT",
                NmeaError::Truncated {
                    sentence: "HDT",
                    got: 0,
                    need: 2,
                },
            ),
            (
                "GPGGA,123519,4867.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
                NmeaError::OutOfRange {
                    sentence: "GGA",
                    field: 2,
                },
            ),
            ("GPGSV,1,1,00", NmeaError::Unsupported("GSV".into())),
        ] {
            let line = format!("${body}*{:02X}", checksum(body.as_bytes()));
            assert_eq!(parse(line.as_bytes()), Err(want), "{line}");
        }
        let mut c = NmeaCounters::default();
        for l in [
            &b"junk"[..],
            ok.as_bytes(),
            b"!AIVDM,2,2,9,B,`88888888888880,2*76",
        ] {
            c.record(&parse(l));
        }
        assert_eq!((c.junk, c.sentences, c.ais), (1, 1, 1));
    }

    #[test]
    fn no_fix_gga_and_void_rmc_parse_as_invalid() {
        let Sentence::Gga(g) = sentence("$GPGGA,,,,,,0,00,99.99,,,,,,*48") else {
            panic!()
        };
        assert_eq!((g.quality, g.lat_deg, g.utc_s), (0, None, None));
        let Sentence::Rmc(r) = sentence("$GPRMC,,V,,,,,,,,,,N*53") else {
            panic!()
        };
        assert!(!r.valid && r.lat_deg.is_none());
    }

    #[test]
    fn commands_encode_as_documented() {
        let htc = Htc {
            override_on: false,
            rudder_deg: Some(-12.3),
            mode: SteeringMode::Rudder,
            rudder_limit_deg: Some(35.0),
            heading_to_steer_deg: Some(90.0),
            command: true,
        };
        let line = encode(*b"II", &Sentence::Htc(htc));
        assert!(
            line.starts_with("$IIHTC,V,12.3,L,R,N,35.0,,,,90.0,,,T,C*"),
            "{line}"
        );
        assert_eq!(sentence(&line), Sentence::Htc(htc));
        let trc = Trc {
            thruster: 1,
            rpm_demand: Some(-40.0),
            percent: true,
            location: 'B',
            command: true,
        };
        let line = encode(*b"II", &Sentence::Trc(trc));
        assert!(line.starts_with("$IITRC,1,-40.0,P,,V,,B,C*"), "{line}");
        assert_eq!(sentence(&line), Sentence::Trc(trc));
    }

    fn close(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
        match (a, b) {
            (Some(a), Some(b)) => (a - b).abs() <= tol,
            (None, None) => true,
            _ => false,
        }
    }

    fn o(s: impl Strategy<Value = f64>) -> impl Strategy<Value = Option<f64>> {
        proptest::option::of(s)
    }

    // A micro-minute of angle, plus float noise.
    const ANGLE_TOL: f64 = 0.6e-6 / 60.0 + 1e-12;

    proptest! {
        #[test]
        fn never_panics_on_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = parse(&bytes);
        }

        #[test]
        fn never_panics_on_near_valid_lines(
            body in "[A-Z]{5}(,[-+0-9.A-Z]{0,8}){0,16}",
        ) {
            // Valid framing and checksum, arbitrary fields: reaches every field parser.
            let line = format!("${body}*{:02X}", checksum(body.as_bytes()));
            let _ = parse(line.as_bytes());
            for talker in ["GP", "HE", "II"] {
                let b = format!("{talker}{}", &body[2..]);
                let _ = parse(format!("${b}*{:02X}", checksum(b.as_bytes())).as_bytes());
            }
        }

        #[test]
        fn gga_round_trips(
            utc in o(0.0..86_399.99f64), lat in o(-90.0..=90.0f64), lon in o(-180.0..=180.0f64),
            quality in 0u8..=8, sats in proptest::option::of(0u8..=99),
            hdop in o(0.0..99.0f64), alt in o(-100.0..5000.0f64), sep in o(-100.0..100.0f64),
        ) {
            let g = Gga { utc_s: utc, lat_deg: lat, lon_deg: lon, quality, satellites: sats,
                          hdop, altitude_m: alt, geoid_separation_m: sep };
            let line = encode(*b"GP", &Sentence::Gga(g));
            let Sentence::Gga(p) = sentence(&line) else { panic!() };
            prop_assert!(close(p.utc_s, utc, 0.0051), "{line}");
            prop_assert!(close(p.lat_deg, lat, ANGLE_TOL), "{line}");
            prop_assert!(close(p.lon_deg, lon, ANGLE_TOL), "{line}");
            prop_assert_eq!((p.quality, p.satellites), (quality, sats));
            prop_assert!(close(p.hdop, hdop, 0.051) && close(p.altitude_m, alt, 0.051));
            prop_assert!(close(p.geoid_separation_m, sep, 0.051));
        }

        #[test]
        fn rmc_round_trips(
            utc in o(0.0..86_399.99f64), valid in any::<bool>(), lat in o(-90.0..=90.0f64),
            lon in o(-180.0..=180.0f64), sog in o(0.0..100.0f64), cog in o(0.0..360.0f64),
            date in proptest::option::of((1u8..=31, 1u8..=12, 2000u16..2100)),
            mode in proptest::option::of(proptest::sample::select(vec!['A', 'D', 'E', 'N', 'S'])),
        ) {
            let r = Rmc { utc_s: utc, valid, lat_deg: lat, lon_deg: lon, sog_kn: sog,
                          cog_deg: cog, date, mode };
            let line = encode(*b"GN", &Sentence::Rmc(r));
            let Sentence::Rmc(p) = sentence(&line) else { panic!() };
            prop_assert!(close(p.utc_s, utc, 0.0051) && p.valid == valid, "{line}");
            prop_assert!(close(p.lat_deg, lat, ANGLE_TOL) && close(p.lon_deg, lon, ANGLE_TOL));
            prop_assert!(close(p.sog_kn, sog, 0.0051) && close(p.cog_deg, cog, 0.0051));
            prop_assert_eq!((p.date, p.mode), (date, mode));
        }

        #[test]
        fn heading_speed_and_turn_round_trip(
            hdg in 0.0..360.0f64, ths in o(0.0..360.0f64),
            mode in proptest::sample::select(vec!['A', 'E', 'M', 'S', 'V']),
            cog in o(0.0..360.0f64), kn in o(0.0..100.0f64), kmh in o(0.0..180.0f64),
            rot in o(-3000.0..3000.0f64), valid in any::<bool>(),
        ) {
            let Sentence::Hdt(p) = sentence(&encode(*b"HE", &Sentence::Hdt(Hdt { heading_deg: hdg })))
            else { panic!() };
            prop_assert!((p.heading_deg - hdg).abs() <= 0.0051);
            let t = Ths { heading_deg: ths, mode };
            let Sentence::Ths(p) = sentence(&encode(*b"HE", &Sentence::Ths(t))) else { panic!() };
            prop_assert!(close(p.heading_deg, ths, 0.0051) && p.mode == mode);
            let v = Vtg { cog_deg: cog, sog_kn: kn, sog_kmh: kmh, mode: Some('A') };
            let Sentence::Vtg(p) = sentence(&encode(*b"GP", &Sentence::Vtg(v))) else { panic!() };
            prop_assert!(close(p.cog_deg, cog, 0.0051) && close(p.sog_kn, kn, 0.0051));
            prop_assert!(close(p.sog_kmh, kmh, 0.0051) && p.mode == Some('A'));
            let r = Rot { rate_degpmin: rot, valid };
            let Sentence::Rot(p) = sentence(&encode(*b"TI", &Sentence::Rot(r))) else { panic!() };
            prop_assert!(close(p.rate_degpmin, rot, 0.0051) && p.valid == valid);
        }

        #[test]
        fn commands_round_trip(
            rudder in o(-90.0..=90.0f64), limit in o(0.0..=90.0f64), hts in o(0.0..360.0f64),
            mode in proptest::sample::select(vec![SteeringMode::Manual, SteeringMode::StandAlone,
                SteeringMode::Heading, SteeringMode::Track, SteeringMode::Rudder]),
            over in any::<bool>(), cmd in any::<bool>(), pct in o(-100.0..=100.0f64),
            thruster in 1u8..=9,
            loc in proptest::sample::select(vec!['B', 'P', 'S', 'C', 'E', 'W']),
        ) {
            let h = Htc { override_on: over, rudder_deg: rudder, mode, rudder_limit_deg: limit,
                          heading_to_steer_deg: hts, command: cmd };
            let line = encode(*b"II", &Sentence::Htc(h));
            let Sentence::Htc(p) = sentence(&line) else { panic!() };
            prop_assert!(close(p.rudder_deg, rudder, 0.051), "{line}");
            prop_assert!(close(p.rudder_limit_deg, limit, 0.051));
            prop_assert!(close(p.heading_to_steer_deg, hts, 0.051));
            prop_assert_eq!((p.mode, p.override_on, p.command), (mode, over, cmd));
            let t = Trc { thruster, rpm_demand: pct, percent: true, location: loc, command: cmd };
            let line = encode(*b"II", &Sentence::Trc(t));
            let Sentence::Trc(p) = sentence(&line) else { panic!() };
            prop_assert!(close(p.rpm_demand, pct, 0.051), "{line}");
            prop_assert_eq!((p.thruster, p.location, p.command), (thruster, loc, cmd));
        }
    }
}
