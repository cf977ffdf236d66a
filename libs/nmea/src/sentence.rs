//! One NMEA 0183 AIS sentence: `[\tag block\]!ccVDM,count,number,seq,channel,payload,fill*hh[,trailer]`.
//!
//! The parser borrows from the line and allocates nothing. Trailing fields after the checksum
//! (the metadata some receivers and libais' logs append) are ignored; a tag block before the
//! `!` is skipped (its own checksum is not checked: only the sentence's is).

/// Why a line is not a well-formed AIS sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SentenceError {
    /// No `*hh` checksum, or its two characters are not hexadecimal.
    MissingChecksum,
    /// The XOR of the characters between `!` and `*` differs from `*hh`.
    Checksum {
        /// The checksum the line carries.
        given: u8,
        /// The checksum of its characters.
        computed: u8,
    },
    /// Fields missing, not numbers, or out of their ranges; or an empty payload.
    Syntax(&'static str),
}

impl std::fmt::Display for SentenceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SentenceError::MissingChecksum => write!(f, "no *hh checksum"),
            SentenceError::Checksum { given, computed } => {
                write!(f, "checksum {given:02X}, computed {computed:02X}")
            }
            SentenceError::Syntax(what) => write!(f, "{what}"),
        }
    }
}

impl std::error::Error for SentenceError {}

/// A parsed AIVDM/AIVDO sentence (one fragment of a message, or a whole single-part one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sentence<'a> {
    /// The two-character talker (`AI`, `AB`, `BS`, ...).
    pub talker: [u8; 2],
    /// `!..VDO`: the own ship's transponder, not a received message.
    pub own_ship: bool,
    /// Fragments in the message, 1..=9.
    pub fragment_count: u8,
    /// This fragment's number, 1..=`fragment_count`.
    pub fragment_number: u8,
    /// Sequential message id 0..=9 tying the fragments of one message (`None`: empty field).
    pub sequence_id: Option<u8>,
    /// Radio channel (`A`, `B`, `1`, `2`; 0 when the field is empty).
    pub channel: u8,
    /// The six-bit armoured payload of this fragment.
    pub payload: &'a [u8],
    /// Fill bits at the end of the payload, 0..=5.
    pub fill_bits: u8,
}

/// Whether `line` looks like an AIVDM/AIVDO sentence at all (any talker, after an optional tag
/// block); lines that are not are other NMEA sentences or text, not malformed AIS.
pub fn is_ais_sentence(line: &[u8]) -> bool {
    sentence_start(line).is_some_and(|s| {
        let h = &line[s..];
        h.len() >= 7 && (&h[3..7] == b"VDM," || &h[3..7] == b"VDO,")
    })
}

/// Index of the `!` that starts the sentence, after a tag block if there is one.
fn sentence_start(line: &[u8]) -> Option<usize> {
    let from = if line.first() == Some(&b'\\') {
        // A tag block: `\...*hh\` before the sentence.
        1 + line[1..].iter().position(|b| *b == b'\\')? + 1
    } else {
        0
    };
    (line.get(from) == Some(&b'!')).then_some(from)
}

fn hex(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'a'..=b'f' => Some(b - b'a' + 10),
        b'A'..=b'F' => Some(b - b'A' + 10),
        _ => None,
    }
}

fn digit(field: &[u8], min: u8, max: u8, what: &'static str) -> Result<u8, SentenceError> {
    match field {
        [d @ b'0'..=b'9'] if (min..=max).contains(&(d - b'0')) => Ok(d - b'0'),
        _ => Err(SentenceError::Syntax(what)),
    }
}

/// Parses one line (surrounding whitespace and `\r\n` allowed).
///
/// # Errors
/// [`SentenceError`] for anything that is not a well-formed AIVDM/AIVDO sentence with a valid
/// checksum.
pub fn parse(line: &[u8]) -> Result<Sentence<'_>, SentenceError> {
    let line = line.trim_ascii();
    let start = sentence_start(line).ok_or(SentenceError::Syntax("no '!' sentence start"))?;
    let body_and_rest = &line[start + 1..];
    let star = body_and_rest
        .iter()
        .position(|b| *b == b'*')
        .ok_or(SentenceError::MissingChecksum)?;
    let body = &body_and_rest[..star];
    let given = match body_and_rest.get(star + 1..star + 3) {
        Some([h, l]) => match (hex(*h), hex(*l)) {
            (Some(h), Some(l)) => (h << 4) | l,
            _ => return Err(SentenceError::MissingChecksum),
        },
        _ => return Err(SentenceError::MissingChecksum),
    };
    let computed = body.iter().fold(0u8, |acc, b| acc ^ b);
    if given != computed {
        return Err(SentenceError::Checksum { given, computed });
    }
    let mut fields = body.split(|b| *b == b',');
    let head = fields.next().unwrap_or_default();
    let (own_ship, talker) = match head {
        [t0, t1, b'V', b'D', b'M'] => (false, [*t0, *t1]),
        [t0, t1, b'V', b'D', b'O'] => (true, [*t0, *t1]),
        _ => return Err(SentenceError::Syntax("not a ..VDM or ..VDO sentence")),
    };
    let mut next = |what: &'static str| fields.next().ok_or(SentenceError::Syntax(what));
    let fragment_count = digit(next("no fragment count")?, 1, 9, "fragment count not 1..9")?;
    let fragment_number = digit(
        next("no fragment number")?,
        1,
        9,
        "fragment number not 1..9",
    )?;
    if fragment_number > fragment_count {
        return Err(SentenceError::Syntax("fragment number above the count"));
    }
    let sequence_id = match next("no sequence id")? {
        [] => None,
        f => Some(digit(f, 0, 9, "sequence id not 0..9")?),
    };
    let channel = match next("no channel")? {
        [] => 0,
        [c] if c.is_ascii_alphanumeric() => *c,
        _ => return Err(SentenceError::Syntax("channel not one character")),
    };
    let payload = next("no payload")?;
    if payload.is_empty() {
        return Err(SentenceError::Syntax("empty payload"));
    }
    let fill_bits = digit(next("no fill bits")?, 0, 5, "fill bits not 0..5")?;
    if fields.next().is_some() {
        return Err(SentenceError::Syntax("fields after the fill bits"));
    }
    Ok(Sentence {
        talker,
        own_ship,
        fragment_count,
        fragment_number,
        sequence_id,
        channel,
        payload,
        fill_bits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_of_a_fragment_with_trailer_and_tag_block() {
        let s = parse(b"!AIVDM,2,1,3,B,55NBjP01mtGIL@CW;SM<D60P5Ld000000000000P0`<3557l0<50@kk@,0*66,b003669976,1272672016").unwrap();
        assert_eq!(
            (
                s.fragment_count,
                s.fragment_number,
                s.sequence_id,
                s.channel
            ),
            (2, 1, Some(3), b'B')
        );
        assert!(!s.own_ship);
        assert_eq!(s.fill_bits, 0);
        let t = parse(
            b"\\s:2573135,c:1671620143*0B\\!AIVDO,1,1,,,15M67FC000G?ufbE`FepT@3n00Sa,0*1C\r\n",
        );
        let t = t.unwrap();
        assert!(t.own_ship);
        assert_eq!((t.sequence_id, t.channel), (None, 0));
        assert!(is_ais_sentence(b"\\s:x*00\\!BSVDM,1"));
        assert!(!is_ais_sentence(b"$GPGGA,1,2"));
    }

    #[test]
    fn bad_lines_say_why() {
        assert_eq!(
            parse(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0"),
            Err(SentenceError::MissingChecksum)
        );
        assert!(matches!(
            parse(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5D"),
            Err(SentenceError::Checksum {
                given: 0x5D,
                computed: 0x5C
            })
        ));
        assert_eq!(
            parse(b"!AIVDM,1,1,,B,,0*25"),
            Err(SentenceError::Syntax("empty payload"))
        );
    }
}
