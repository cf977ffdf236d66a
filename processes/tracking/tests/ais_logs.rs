//! The AIS decoder and the tracker on real NMEA logs (`../shared/data/ais`, beside the
//! checkout; never copied into the repository). Missing logs fail the tests unless
//! `FAIRWAY_ALLOW_MISSING_DATA=1` allows the skip.

use fairway_charts::UtmZone;
use fairway_tracking::nmea::{AisDecoder, DecodeStats};
use fairway_tracking::tracker::{Tracker, TrackerParams};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Set to 1 to let a test whose real data is missing pass as skipped instead of failing.
const ALLOW_MISSING: &str = "FAIRWAY_ALLOW_MISSING_DATA";

/// The log `name`; missing, the test fails, unless `FAIRWAY_ALLOW_MISSING_DATA=1` allows the
/// skip (then `None`, with the reason printed).
fn log(name: &str) -> Option<Vec<u8>> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/ais")
        .join(name);
    match std::fs::read(&p) {
        Ok(bytes) => Some(bytes),
        Err(e) => {
            let why = format!(
                "{}: {e} (the real AIS logs live in ../shared/data beside the checkout)",
                p.display()
            );
            if std::env::var(ALLOW_MISSING).is_ok_and(|v| v == "1") {
                println!("SKIPPED: {why}; {ALLOW_MISSING}=1 allows it");
                None
            } else {
                panic!("{why}; set {ALLOW_MISSING}=1 to skip the tests that need it")
            }
        }
    }
}

struct Decoded {
    stats: DecodeStats,
    /// Every position report, in order.
    positions: Vec<fairway_tracking::nmea::DecodedPosition>,
}

/// Decodes a log line by line, one line per 100 ms of made-up time (the logs carry no time of
/// reception the decoder could use).
fn decode(name: &str) -> Option<Decoded> {
    let bytes = log(name)?;
    let mut dec = AisDecoder::new(UtmZone {
        zone: 33,
        north: true,
    });
    let mut positions = Vec::new();
    for (i, line) in bytes.split(|b| *b == b'\n').enumerate() {
        if let Some(p) = dec.decode_line(line, i as u64 * 100_000_000) {
            positions.push(p);
        }
    }
    Some(Decoded {
        stats: dec.stats(),
        positions,
    })
}

fn distinct_mmsi(d: &Decoded) -> BTreeSet<u32> {
    d.positions
        .iter()
        .filter(|p| !p.own_ship && p.report.mmsi != 0)
        .map(|p| p.report.mmsi)
        .collect()
}

/// Counts taken from the text alone, without the decoder: AIVDM/AIVDO sentences, last
/// fragments of multi-part sets, and single-part sentences with an empty payload.
fn text_counts(name: &str) -> (u64, u64, u64) {
    let bytes = log(name).unwrap_or_default();
    let text = String::from_utf8_lossy(&bytes);
    let (mut sentences, mut last_fragments, mut empty) = (0, 0, 0);
    for line in text.lines() {
        let Some(start) = line.find("!AIVD") else {
            continue;
        };
        sentences += 1;
        let f: Vec<&str> = line[start..].split(',').collect();
        if f.len() > 5 && f[1] != "1" && f[1] == f[2] {
            last_fragments += 1;
        }
        if f.len() > 5 && f[1] == "1" && f[5].is_empty() {
            empty += 1;
        }
    }
    (sentences, last_fragments, empty)
}

/// The bookkeeping identities every log must satisfy.
fn assert_consistent(name: &str, d: &Decoded) {
    let s = &d.stats;
    let m = &s.malformed;
    assert_eq!(m.decoder_panic, 0, "{name}: {s:?}");
    assert_eq!(
        s.lines,
        s.blank_or_comment + s.not_ais + s.ais_sentences,
        "{name}: {s:?}"
    );
    assert_eq!(
        s.ais_sentences,
        (s.messages - s.multipart_messages)
            + s.fragments
            + m.checksum
            + m.syntax
            + m.fragment_sequence,
        "{name}: {s:?}"
    );
    assert_eq!(
        s.messages,
        s.positions
            + s.no_position
            + s.static_reports
            + s.other_messages
            + m.payload
            + m.position_out_of_range,
        "{name}: {s:?}"
    );
    assert_eq!(s.positions as usize, d.positions.len());
    let (sentences, last_fragments, _) = text_counts(name);
    assert_eq!(s.ais_sentences, sentences, "{name}");
    assert_eq!(s.multipart_messages, last_fragments, "{name}");
    for p in &d.positions {
        let r = &p.report;
        assert!(
            r.north_m.is_finite() && r.east_m.is_finite(),
            "{name}: {r:?}"
        );
        assert!(
            r.sog_mps.is_nan() || (0.0..=60.0).contains(&r.sog_mps),
            "{r:?}"
        );
        assert!(r.cog_rad.is_nan() || (0.0..std::f64::consts::TAU).contains(&r.cog_rad));
    }
}

/// Feeds every received (not own-ship) report to a tracker that never drops (the made-up
/// time of a log says nothing about real silences) and checks one track per MMSI.
fn assert_one_track_per_mmsi(name: &str, d: &Decoded) {
    let params = TrackerParams {
        drop_after_s: 1e9,
        coast_after_s: 1e9,
        ..TrackerParams::default()
    };
    let mut t = Tracker::new(params);
    let mut last_ns = 0;
    for p in d.positions.iter().filter(|p| !p.own_ship) {
        assert!(t.ais_report(&p.report), "{name}: {:?}", p.report);
        last_ns = p.report.position_time_ns;
    }
    t.maintain(last_ns);
    let list = t.track_list(last_ns);
    let ids: BTreeSet<u32> = list.valid().iter().map(|x| x.mmsi).collect();
    assert_eq!(
        ids.len(),
        list.count as usize,
        "{name}: an MMSI with two tracks"
    );
    let distinct = distinct_mmsi(d);
    let expected = distinct.len().min(fairway_types::MAX_TRACKS);
    assert_eq!(list.count as usize, expected, "{name}");
    // Every report of an MMSI that found the list full is a refused track start.
    assert_eq!(list.overflow_total > 0, distinct.len() > expected, "{name}");
    assert!(ids.is_subset(&distinct));
    assert_eq!(
        t.stats().merged,
        0,
        "{name}: AIS tracks of two MMSIs never merge"
    );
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
    assert_eq!((s.positions, s.no_position, s.static_reports), (141, 3, 21));
    assert_eq!(s.malformed.total(), 0);
    assert_eq!(distinct_mmsi(&d).len(), 30);
    assert!(!d.positions.is_empty() && d.positions.iter().all(|p| !p.own_ship));
    assert_one_track_per_mmsi(name, &d);
}

#[test]
fn libais_log_with_every_message_type() {
    let name = "libais_test.aivdm";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    let s = &d.stats;
    assert_eq!(s.ais_sentences, 263);
    assert_eq!((s.messages, s.multipart_messages), (261, 2));
    assert_eq!(
        (s.positions, s.static_reports, s.other_messages),
        (22, 12, 218)
    );
    assert_eq!(s.malformed.payload, 9, "{s:?}");
    assert_eq!(s.malformed.total(), 9);
    assert_eq!(distinct_mmsi(&d).len(), 19);
    assert_one_track_per_mmsi(name, &d);
}

#[test]
fn pyais_log_with_empty_payloads_and_lone_first_fragments() {
    let name = "pyais_nmea_data_sample.txt";
    let Some(d) = decode(name) else { return };
    assert_consistent(name, &d);
    let s = &d.stats;
    let (_, _, empty) = text_counts(name);
    assert_eq!(s.ais_sentences, 898);
    assert_eq!(
        s.malformed.syntax, empty,
        "the empty payloads are the syntax errors"
    );
    assert_eq!(empty, 100);
    assert_eq!((s.messages, s.multipart_messages), (778, 0));
    assert_eq!(s.abandoned_fragments, 20, "{s:?}");
    assert_eq!((s.positions, s.no_position), (758, 4));
    assert_eq!(distinct_mmsi(&d).len(), 163);
    // More MMSIs than the list holds: the first 32 keep their tracks, the rest are counted.
    assert_one_track_per_mmsi(name, &d);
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
