//! The tracker on the position reports of real NMEA logs (`../shared/data/ais`, beside the
//! checkout; never copied into the repository), decoded by `fairway-nmea` (whose own tests
//! check the decoding). Missing logs fail the tests unless `FAIRWAY_ALLOW_MISSING_DATA=1`
//! allows the skip.

use fairway_charts::UtmZone;
use fairway_tracking::nmea::AisDecoder;
use fairway_tracking::tracker::{Tracker, TrackerParams};
use std::collections::BTreeSet;

/// The real log `name`, under the one missing-data rule of `fairway_testdata`.
fn log(name: &str) -> Option<Vec<u8>> {
    fairway_testdata::shared_bytes(&format!("ais/{name}"))
}

struct Decoded {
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
    Some(Decoded { positions })
}

fn distinct_mmsi(d: &Decoded) -> BTreeSet<u32> {
    d.positions
        .iter()
        .filter(|p| !p.own_ship && p.report.mmsi != 0)
        .map(|p| p.report.mmsi)
        .collect()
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
fn gpsd_log_one_track_per_mmsi() {
    let name = "gpsd_ais-nmea.log";
    let Some(d) = decode(name) else { return };
    assert_eq!(distinct_mmsi(&d).len(), 30);
    assert!(!d.positions.is_empty() && d.positions.iter().all(|p| !p.own_ship));
    assert_one_track_per_mmsi(name, &d);
}

#[test]
fn libais_log_one_track_per_mmsi() {
    let name = "libais_test.aivdm";
    let Some(d) = decode(name) else { return };
    assert_eq!(distinct_mmsi(&d).len(), 27);
    assert_one_track_per_mmsi(name, &d);
}

#[test]
fn pyais_log_more_mmsis_than_the_list_holds() {
    let name = "pyais_nmea_data_sample.txt";
    let Some(d) = decode(name) else { return };
    assert_eq!(distinct_mmsi(&d).len(), 163);
    // More MMSIs than the list holds: the first 32 keep their tracks, the rest are counted.
    assert_one_track_per_mmsi(name, &d);
}
