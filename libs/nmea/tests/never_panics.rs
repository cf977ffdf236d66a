//! The decoder on arbitrary input: it never panics, and every line lands in exactly one
//! counter (the bookkeeping the real-log tests rely on).

use fairway_nmea::{AisDecoder, DecodeStats, UtmZone};
use proptest::prelude::*;

fn consistent(s: &DecodeStats, pending: u64) {
    s.check_bookkeeping().unwrap_or_else(|e| panic!("{e}"));
    // Every stored fragment completed a message, was given up, or still waits.
    let stored = s.fragments - s.multipart_messages;
    assert!(
        s.abandoned_fragments + pending <= stored,
        "{s:?} pending {pending}"
    );
}

/// Sentences that get past the checksum, so the fuzzing reaches the fields and the payload.
fn with_checksum(body: &[u8]) -> Vec<u8> {
    let sum = body.iter().fold(0u8, |a, b| a ^ b);
    let mut l = b"!".to_vec();
    l.extend_from_slice(body);
    l.extend_from_slice(format!("*{sum:02X}").as_bytes());
    l
}

fn body() -> impl Strategy<Value = Vec<u8>> {
    (
        1u8..=4,
        1u8..=4,
        proptest::option::of(0u8..=9),
        prop::sample::select(vec!["A", "B", "", "1"]),
        proptest::collection::vec(
            prop::sample::select(
                b"0123456789:;<=>?@ABCDEFGHIJKLMNOPQRSTUVW`abcdefghijklmnopqrstuvw!".to_vec(),
            ),
            0..90,
        ),
        0u8..=6,
    )
        .prop_map(|(count, number, seq, ch, payload, fill)| {
            let seq = seq.map(|s| s.to_string()).unwrap_or_default();
            let mut b = format!("AIVDM,{count},{number},{seq},{ch},").into_bytes();
            b.extend_from_slice(&payload);
            b.extend_from_slice(format!(",{fill}").as_bytes());
            b
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn any_bytes_never_panic(lines in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..120), 1..20)) {
        let mut d = AisDecoder::auto_zone();
        for (i, l) in lines.iter().enumerate() {
            let _ = d.decode_line(l, i as u64 * 1_000_000_000);
        }
        consistent(&d.stats(), d.pending_fragments());
    }

    #[test]
    fn well_checksummed_sentences_never_panic(bodies in proptest::collection::vec(body(), 1..30)) {
        let mut d = AisDecoder::new(UtmZone { zone: 33, north: true });
        for b in &bodies {
            let _ = d.decode_line(&with_checksum(b), 0);
        }
        let s = d.stats();
        consistent(&s, d.pending_fragments());
        prop_assert_eq!(s.malformed.checksum, 0);
    }
}
