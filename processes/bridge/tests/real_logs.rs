//! The codec on real receivers' logs (`../shared/data/ais`): every line is classified (accepted,
//! AIS, or rejected with a reason), none panics, and the own-ship sentences a B&G chart plotter
//! sent decode to positions on the IJsselmeer, where the log was recorded.

use fairway_bridge::bridge::{inputs_of, Input};
use fairway_bridge::nmea0183::{parse, Frame, NmeaCounters, Sentence};

fn lines(rel: &str) -> Option<Vec<Vec<u8>>> {
    let bytes = fairway_testdata::shared_bytes(rel)?;
    Some(
        bytes
            .split(|&b| b == b'\n')
            .filter(|l| !l.is_empty() && !l.starts_with(b"#"))
            .map(<[u8]>::to_vec)
            .collect(),
    )
}

#[test]
fn bg_zeus_log_decodes_on_the_ijsselmeer() {
    let Some(lines) = lines("ais/gpsd_bundg_zeus_9.log") else {
        return;
    };
    let mut c = NmeaCounters::default();
    let (mut gga, mut rmc, mut vtg, mut fixes) = (0, 0, 0, Vec::new());
    for l in &lines {
        let r = parse(l);
        c.record(&r);
        if let Ok(f) = &r {
            match f {
                Frame::Sentence(_, Sentence::Gga(_)) => gga += 1,
                Frame::Sentence(_, Sentence::Rmc(_)) => rmc += 1,
                Frame::Sentence(_, Sentence::Vtg(_)) => vtg += 1,
                _ => {}
            }
            for i in inputs_of(f) {
                if let Input::Fix {
                    lat_deg: Some(lat),
                    lon_deg: Some(lon),
                    valid: true,
                } = i
                {
                    fixes.push((lat, lon));
                }
            }
        }
    }
    let classified = c.sentences + c.ais + c.rejected() + c.unsupported;
    assert_eq!(classified, lines.len() as u64, "{c:?}");
    println!(
        "{} lines: GGA {gga}, RMC {rmc}, VTG {vtg}; {c:?}",
        lines.len()
    );
    // Every GGA, RMC and VTG line of the log (138, 146, 148) decodes.
    let n = |p: &[u8]| lines.iter().filter(|l| l.starts_with(p)).count();
    assert_eq!((gga, rmc, vtg), (n(b"$GPGGA"), n(b"$GPRMC"), n(b"$GPVTG")));
    assert_eq!((gga, rmc, vtg), (138, 146, 148));
    assert!(fixes.len() > 250);
    // "Location: IJsselmeer, NL 52,51N / 005,18E"
    for (lat, lon) in fixes {
        assert!(
            (52.3..53.0).contains(&lat) && (5.0..5.6).contains(&lon),
            "{lat} {lon}"
        );
    }
}

#[test]
fn ais_logs_are_counted_as_ais() {
    let Some(lines) = lines("ais/gpsd_ais-nmea.log") else {
        return;
    };
    let mut c = NmeaCounters::default();
    for l in &lines {
        c.record(&parse(l));
    }
    let aivdm = lines.iter().filter(|l| l.starts_with(b"!AIVD")).count() as u64;
    println!("{} lines, {aivdm} AIVDM/AIVDO; {c:?}", lines.len());
    assert!(aivdm > 0);
    assert_eq!(c.ais, aivdm, "{c:?}");
}
