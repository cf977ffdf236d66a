//! The decoder on real NMEA logs (`../shared/data/ais`, beside the checkout; never copied into
//! the repository). The expected counts per message type and of distinct MMSIs are pyais'
//! (3.3.1, an independent decoder) on the same files, where they agree; the differences are
//! explained where they are asserted. Missing logs fail the tests unless
//! `FAIRWAY_ALLOW_MISSING_DATA=1` allows the skip.

use fairway_nmea::{AisDecoder, DecodeStats, DecodedPosition, UtmZone};
use std::collections::{BTreeMap, BTreeSet};

/// The real log `name`, under the one missing-data rule of `fairway_testdata`.
fn log(name: &str) -> Option<Vec<u8>> {
    fairway_testdata::shared_bytes(&format!("ais/{name}"))
}

struct Decoded {
    stats: DecodeStats,
    pending: u64,
    positions: Vec<DecodedPosition>,
    /// Distinct MMSIs of every decoded message.
    mmsi: BTreeSet<u32>,
    /// Distinct MMSIs of type 27 messages.
    long_range_mmsi: BTreeSet<u32>,
}

/// Decodes a log line by line, one line per 100 ms of made-up time (the logs carry no time of
/// reception the decoder could use).
fn decode(name: &str) -> Option<Decoded> {
    let bytes = log(name)?;
    let mut dec = AisDecoder::new(UtmZone {
        zone: 33,
        north: true,
    });
    let (mut positions, mut mmsi, mut long_range_mmsi) =
        (Vec::new(), BTreeSet::new(), BTreeSet::new());
    for (i, line) in bytes.split(|b| *b == b'\n').enumerate() {
        let before = dec.stats().positions;
        if let Some(m) = dec.decode_message(line, i as u64 * 100_000_000) {
            mmsi.insert(m.message.mmsi);
            if m.message.message_type == 27 {
                long_range_mmsi.insert(m.message.mmsi);
            }
            if dec.stats().positions > before {
                positions.push(m);
            }
        }
    }
    // The positions again through decode_line, which the tracker uses: the same reports.
    let mut again = AisDecoder::new(UtmZone {
        zone: 33,
        north: true,
    });
    let reports: Vec<DecodedPosition> = bytes
        .split(|b| *b == b'\n')
        .enumerate()
        .filter_map(|(i, l)| again.decode_line(l, i as u64 * 100_000_000))
        .collect();
    assert_eq!(reports.len(), positions.len(), "{name}");
    assert_eq!(again.stats(), dec.stats(), "{name}");
    for (r, m) in reports.iter().zip(&positions) {
        assert_eq!(
            (r.report.mmsi, r.message_type),
            (m.message.mmsi, m.message.message_type)
        );
    }
    Some(Decoded {
        stats: dec.stats(),
        pending: dec.pending_fragments(),
        positions: reports,
        mmsi,
        long_range_mmsi,
    })
}

/// Counts from the text alone: AIVDM/AIVDO sentences, and last fragments of multi-part sets.
fn text_counts(bytes: &[u8]) -> (u64, u64) {
    let text = String::from_utf8_lossy(bytes);
    let (mut sentences, mut last_fragments) = (0, 0);
    for line in text.lines() {
        let Some(start) = line.find("!AIVD") else {
            continue;
        };
        sentences += 1;
        let f: Vec<&str> = line[start..].split(',').collect();
        if f.len() > 5 && f[1] != "1" && f[1] == f[2] {
            last_fragments += 1;
        }
    }
    (sentences, last_fragments)
}

/// The bookkeeping identities every log must satisfy.
fn assert_consistent(name: &str, d: &Decoded) {
    let s = &d.stats;
    let m = &s.malformed;
    s.check_bookkeeping()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(
        s.messages - m.payload,
        s.messages_by_type.values().sum::<u64>()
    );
    assert_eq!(s.positions as usize, d.positions.len());
    let (sentences, last_fragments) = text_counts(&log(name).unwrap_or_default());
    assert_eq!(s.ais_sentences, sentences, "{name}");
    assert_eq!(s.multipart_messages, last_fragments, "{name}");
    for p in &d.positions {
        let r = &p.report;
        assert!(
            r.north_m.is_finite() && r.east_m.is_finite(),
            "{name}: {r:?}"
        );
        assert!(
            r.sog_mps.is_nan() || (0.0..=105.0).contains(&r.sog_mps),
            "{r:?}"
        );
        assert!(r.cog_rad.is_nan() || (0.0..std::f64::consts::TAU).contains(&r.cog_rad));
    }
}

fn by_type(pairs: &[(u8, u64)]) -> BTreeMap<u8, u64> {
    pairs.iter().copied().collect()
}

#[test]
fn gpsd_log_with_gps_sentences_between() {
    let name = "gpsd_ais-nmea.log";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    let s = &d.stats;
    assert_eq!(s.ais_sentences, 183);
    assert_eq!(s.not_ais, 1313, "GPGSV, GPGSA, GPRMC, ... skipped");
    assert_eq!(
        (s.messages, s.multipart_messages, s.fragments),
        (171, 12, 24)
    );
    // pyais: the same 171 messages, of these types, from 33 MMSIs.
    assert_eq!(
        s.messages_by_type,
        by_type(&[(1, 116), (3, 21), (5, 12), (8, 6), (18, 7), (24, 9)])
    );
    assert_eq!(d.mmsi.len(), 33);
    assert_eq!((s.positions, s.no_position, s.static_reports), (141, 3, 21));
    assert_eq!(s.malformed.total(), 0);
    assert_eq!((s.abandoned_fragments, d.pending), (0, 0));
    assert!(d.positions.iter().all(|p| !p.own_ship));
}

#[test]
fn libais_log_with_every_message_type_and_long_range_reports() {
    let name = "libais_test.aivdm";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    let s = &d.stats;
    assert_eq!(s.ais_sentences, 263);
    assert_eq!((s.messages, s.multipart_messages), (261, 2));
    // pyais reads 261 messages from 202 MMSIs, with 13 of type 23: one of them is 33 bits
    // long, too short for its MMSI (pyais pads it with zeros), the one malformed payload here.
    let mut pyais = by_type(&[
        (1, 4),
        (2, 1),
        (3, 3),
        (4, 3),
        (5, 2),
        (6, 10),
        (7, 6),
        (8, 13),
        (9, 6),
        (10, 7),
        (11, 7),
        (12, 10),
        (13, 6),
        (14, 12),
        (15, 18),
        (16, 9),
        (17, 7),
        (18, 11),
        (19, 3),
        (20, 13),
        (21, 9),
        (22, 9),
        (23, 13),
        (24, 10),
        (25, 16),
        (26, 17),
        (27, 19),
        (28, 17),
    ]);
    *pyais.entry(23).or_default() -= 1;
    assert_eq!(s.messages_by_type, pyais);
    assert_eq!(s.malformed.payload, 1, "{s:?}");
    assert_eq!(d.mmsi.len(), 202 - 1);
    // Every long-range report names its sender, as in pyais; 8 of the 19 (a fuzzed set)
    // carry a position in range, 4 are cut before theirs, 7 are beyond 90 / 180 degrees.
    assert_eq!(d.long_range_mmsi.len(), 19);
    assert_eq!(s.long_range_positions, 8);
    assert_eq!((s.no_position, s.malformed.position_out_of_range), (4, 7));
    assert_eq!(s.positions, 30);
    assert!(d
        .positions
        .iter()
        .filter(|p| p.message_type == 27)
        .all(|p| p.report.heading_rad.is_nan()));
    assert_eq!(s.malformed.total(), 1 + 7);
}

#[test]
fn pyais_log_with_empty_payloads_and_lone_first_fragments() {
    let name = "pyais_nmea_data_sample.txt";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    let s = &d.stats;
    assert_eq!(s.ais_sentences, 898);
    // pyais: 778 messages of these types from 167 MMSIs, and 100 errors (the empty payloads).
    assert_eq!(
        s.messages_by_type,
        by_type(&[
            (1, 667),
            (3, 76),
            (4, 6),
            (15, 7),
            (18, 19),
            (20, 1),
            (24, 2)
        ])
    );
    assert_eq!(d.mmsi.len(), 167);
    assert_eq!(s.malformed.syntax, 100, "the empty payloads");
    assert_eq!(s.malformed.total(), 100);
    assert_eq!((s.messages, s.multipart_messages), (778, 0));
    // 20 first fragments whose second never comes: 18 given up when their channel and id come
    // again (or time out), 2 still waiting at the end of the log.
    assert_eq!(s.fragments, 20);
    assert_eq!((s.abandoned_fragments, d.pending), (18, 2));
    assert_eq!((s.positions, s.no_position), (758, 4));
}

#[test]
fn a_log_without_ais_gives_nothing_and_no_error() {
    let name = "gpsd_bundg_zeus_9.log";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    assert_eq!(d.stats.ais_sentences, 0);
    assert_eq!(d.stats.not_ais, 4999);
    assert!(d.positions.is_empty());
}
