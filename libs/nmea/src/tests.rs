use super::*;

const ZONE: UtmZone = UtmZone {
    zone: 33,
    north: true,
};

#[test]
fn class_a_report_is_projected_and_in_si_units() {
    let mut d = AisDecoder::new(ZONE);
    let r = d
        .decode_line(b"!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\r\n", 7)
        .unwrap();
    assert_eq!(r.message_type, 1);
    assert_eq!(r.report.class, AisClass::A as u32);
    assert_eq!(r.report.position_time_ns, 7);
    // The same position through the projection directly.
    let p = ZONE.project(-122.341_618_333_333_33, 37.802_118_333_333_33);
    assert!((r.report.north_m - p[0]).abs() < 5.0, "{r:?} vs {p:?}");
    assert!((r.report.east_m - p[1]).abs() < 5.0, "{r:?} vs {p:?}");
    assert_eq!(r.report.sog_mps, 0.0);
    assert!((r.report.cog_rad - 219.3f64.to_radians()).abs() < 1e-12);
    assert!((r.report.heading_rad - 1f64.to_radians()).abs() < 1e-12);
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
    let m = d.decode_message(b, 0).expect("the static message");
    let Body::Static(st) = &m.message.body else {
        panic!("{m:?}")
    };
    assert_eq!(st.name.as_deref(), Some("EVER DIADEM"));
    assert_eq!(st.call_sign.as_deref(), Some("3FOF8"));
    assert_eq!((st.to_bow_m, st.to_stern_m), (Some(225), Some(70)));
    let s = d.stats();
    assert_eq!(
        (s.messages, s.multipart_messages, s.static_reports),
        (1, 1, 1)
    );
    assert_eq!(s.malformed.total(), 0, "{s:?}");
    assert_eq!(d.length_of(351759000), Some(295.0));
}

/// Fragments of two static messages, one on each channel, written interleaved as a
/// two-radio receiver does: both complete (a decoder holding one message at a time loses one).
#[test]
fn interleaved_multipart_messages_both_complete() {
    let mut d = AisDecoder::new(ZONE);
    let lines: [&[u8]; 4] = [
        b"!AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C",
        b"!AIVDM,2,1,9,B,55R3Vn82=ILTQ3KKS>1<D60Dq@E918U<F222221J1`?164vc03S1CCAD,0*2A",
        b"!AIVDM,2,2,1,A,88888888880,2*25",
        b"!AIVDM,2,2,9,B,`88888888888880,2*76",
    ];
    let done: Vec<u32> = lines
        .iter()
        .filter_map(|l| d.decode_message(l, 0))
        .map(|m| m.message.mmsi)
        .collect();
    assert_eq!(done.len(), 2, "{:?}", d.stats());
    assert_eq!(done[0], 351759000);
    assert_eq!(d.lengths().len(), 2);
    assert_eq!(d.stats().abandoned_fragments, 0);
}

#[test]
fn malformed_lines_are_counted_by_reason() {
    let mut d = AisDecoder::new(ZONE);
    let good = "!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C";
    // Checksum cut to one digit, wrong checksum, no checksum, a lone second fragment,
    // a GPS sentence, a comment, a bad six-bit character.
    assert!(d
        .decode_line(&good.as_bytes()[..good.len() - 1], 0)
        .is_none());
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
    assert!(d.decode_line(b"!AIVDM,1,1,,B,1!,0*35", 0).is_none());
    let s = d.stats();
    assert_eq!(s.malformed.checksum, 1, "{s:?}");
    assert_eq!(s.malformed.syntax, 2, "{s:?}");
    assert_eq!(s.malformed.fragment_sequence, 1, "{s:?}");
    assert_eq!(s.malformed.payload, 1, "{s:?}");
    assert_eq!((s.not_ais, s.blank_or_comment), (1, 1));
}
