use super::*;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const S: u64 = 1_000_000_000;

/// A target on a straight line at constant velocity.
#[derive(Clone, Copy)]
struct Truth {
    p0: [f64; 2],
    v: [f64; 2],
}

impl Truth {
    fn at(&self, t_s: f64) -> [f64; 2] {
        [self.p0[0] + self.v[0] * t_s, self.p0[1] + self.v[1] * t_s]
    }
}

fn scan_of(truths: &[Truth], t_s: f64, rng: &mut StdRng, sd: f64) -> RadarScan {
    let n = Normal::new(0.0, sd).unwrap();
    let mut s = RadarScan::default();
    for tr in truths {
        let p = tr.at(t_s);
        s.detections[s.count as usize] = fairway_types::RadarDetection {
            north_m: p[0] + n.sample(rng),
            east_m: p[1] + n.sample(rng),
        };
        s.count += 1;
    }
    s
}

fn ais_of(mmsi: u32, tr: &Truth, t_s: f64) -> AisReport {
    let p = tr.at(t_s);
    AisReport {
        mmsi,
        class: fairway_types::AisClass::A as u32,
        position_time_ns: (t_s * 1e9) as u64,
        north_m: p[0],
        east_m: p[1],
        sog_mps: tr.v[0].hypot(tr.v[1]),
        cog_rad: tr.v[1].atan2(tr.v[0]),
        heading_rad: f64::NAN,
        length_m: 20.0,
    }
}

#[test]
fn radar_only_target_is_confirmed_after_three_scans_and_converges() {
    let truth = Truth {
        p0: [1000.0, -500.0],
        v: [3.0, 5.0],
    };
    let mut rng = StdRng::seed_from_u64(1);
    let mut t = Tracker::new(TrackerParams::default());
    let mut status = Vec::new();
    let mut err2 = Vec::new();
    for k in 0..120u64 {
        t.radar_scan(k * S, &scan_of(&[truth], k as f64, &mut rng, 5.0));
        t.maintain(k * S);
        let list = t.track_list(k * S);
        assert_eq!(list.count, 1, "one target, one track at scan {k}");
        let tr = list.tracks[0];
        status.push(tr.status);
        if k >= 30 {
            let p = truth.at(k as f64);
            err2.push(((tr.north_m - p[0]).powi(2) + (tr.east_m - p[1]).powi(2), tr));
        }
    }
    assert_eq!(status[0], TrackStatus::Tentative as u32);
    assert_eq!(status[1], TrackStatus::Tentative as u32);
    assert_eq!(status[2], TrackStatus::Confirmed as u32);
    let rmse = (err2.iter().map(|e| e.0).sum::<f64>() / err2.len() as f64).sqrt();
    // Plots are 5 m per axis (7.1 m radial); the filter must do clearly better.
    assert!(rmse < 5.0, "position RMSE {rmse}");
    let last = err2.last().unwrap().1;
    assert!(
        (last.vel_north_mps - 3.0).abs() < 0.5 && (last.vel_east_mps - 5.0).abs() < 0.5,
        "{last:?}"
    );
    assert_eq!(last.sources, TRACK_SOURCE_RADAR);
    assert_eq!(t.stats().initiated, 1);
}

#[test]
fn radar_and_ais_of_one_target_make_one_track_with_its_mmsi() {
    let truth = Truth {
        p0: [0.0, 1500.0],
        v: [0.0, -7.0],
    };
    let other = Truth {
        p0: [800.0, 0.0],
        v: [-4.0, 0.0],
    };
    let mut rng = StdRng::seed_from_u64(2);
    let mut t = Tracker::new(TrackerParams::default());
    for k in 0..100u64 {
        let ts = k as f64;
        t.radar_scan(k * S, &scan_of(&[truth, other], ts, &mut rng, 5.0));
        // AIS from the first target only, every 10 s from t = 4 s (after the radar track).
        if k % 10 == 4 {
            assert!(t.ais_report(&ais_of(257_000_001, &truth, ts)));
        }
        t.maintain(k * S);
    }
    let list = t.track_list(99 * S);
    assert_eq!(list.count, 2, "{:?}", list.valid());
    let ais = list.valid().iter().find(|x| x.mmsi == 257_000_001).unwrap();
    assert_eq!(ais.sources, TRACK_SOURCE_RADAR | TRACK_SOURCE_AIS);
    assert_eq!(ais.length_m, 20.0);
    let p = truth.at(99.0);
    assert!(
        (ais.north_m - p[0]).hypot(ais.east_m - p[1]) < 10.0,
        "{ais:?}"
    );
    let radar_only = list.valid().iter().find(|x| x.mmsi == 0).unwrap();
    assert_eq!(radar_only.sources, TRACK_SOURCE_RADAR);
    assert_eq!(t.stats().ais_takeovers, 1, "{:?}", t.stats());
}

#[test]
fn an_ais_track_that_radar_picks_up_later_is_merged_not_duplicated() {
    let truth = Truth {
        p0: [500.0, 500.0],
        v: [2.0, -2.0],
    };
    let mut rng = StdRng::seed_from_u64(3);
    let mut t = Tracker::new(TrackerParams::default());
    assert!(t.ais_report(&ais_of(9, &truth, 0.0)));
    for k in 1..60u64 {
        t.radar_scan(k * S, &scan_of(&[truth], k as f64, &mut rng, 5.0));
        if k % 10 == 0 {
            t.ais_report(&ais_of(9, &truth, k as f64));
        }
        t.maintain(k * S);
        assert_eq!(t.len(), 1, "scan {k}: {:?}", t.track_list(k * S).valid());
    }
}

#[test]
fn silent_tracks_coast_then_drop_and_tentative_ones_drop_early() {
    let p = TrackerParams::default();
    let mut t = Tracker::new(p);
    let truth = Truth {
        p0: [0.0, 0.0],
        v: [1.0, 0.0],
    };
    assert!(t.ais_report(&ais_of(5, &truth, 0.0)));
    let mut single = RadarScan::default();
    single.detections[0] = fairway_types::RadarDetection {
        north_m: 5000.0,
        east_m: 5000.0,
    };
    single.count = 1;
    t.radar_scan(0, &single);
    assert_eq!(t.len(), 2);
    let at = |s: f64| (s * 1e9) as u64;
    t.maintain(at(p.tentative_drop_after_s + 0.1));
    assert_eq!(t.len(), 1, "the one-plot track is gone");
    let coasting = t.track_list(at(p.coast_after_s + 0.1)).tracks[0];
    assert_eq!(coasting.status, TrackStatus::Coasting as u32);
    assert!(
        (coasting.north_m - (p.coast_after_s + 0.1)).abs() < 1e-6,
        "predicted"
    );
    t.maintain(at(p.drop_after_s - 0.1));
    assert_eq!(t.len(), 1);
    t.maintain(at(p.drop_after_s + 0.1));
    assert!(t.is_empty());
    assert_eq!(t.stats().dropped, 2);

    // A confirmed radar-only track coasts after the tentative limit and goes at the coast limit.
    let mut t = Tracker::new(p);
    let mut rng = StdRng::seed_from_u64(4);
    for k in 0..5u64 {
        t.radar_scan(k * S, &scan_of(&[truth], k as f64, &mut rng, 5.0));
    }
    let status_at = |t: &Tracker, s: f64| t.track_list(at(4.0 + s)).tracks[0].status;
    assert_eq!(status_at(&t, 1.0), TrackStatus::Confirmed as u32);
    assert_eq!(
        status_at(&t, p.tentative_drop_after_s + 0.1),
        TrackStatus::Coasting as u32
    );
    t.maintain(at(4.0 + p.coast_after_s - 0.1));
    assert_eq!(t.len(), 1);
    t.maintain(at(4.0 + p.coast_after_s + 0.1));
    assert!(t.is_empty());
}

#[test]
fn the_list_is_bounded_and_overflow_counted() {
    let mut t = Tracker::new(TrackerParams::default());
    for i in 0..(MAX_TRACKS as u32 + 8) {
        let tr = Truth {
            p0: [f64::from(i) * 1000.0, 0.0],
            v: [0.0, 1.0],
        };
        assert!(t.ais_report(&ais_of(100 + i, &tr, 0.0)));
    }
    t.maintain(0);
    let list = t.track_list(0);
    assert_eq!(list.count as usize, MAX_TRACKS);
    assert_eq!(list.overflow_total, 8);
    let mut mmsis: Vec<u32> = list.valid().iter().map(|x| x.mmsi).collect();
    mmsis.dedup();
    assert_eq!(mmsis.len(), MAX_TRACKS);
}

#[test]
fn malformed_input_is_counted_and_skipped() {
    let mut t = Tracker::new(TrackerParams::default());
    let mut scan = RadarScan::default();
    scan.detections[0].north_m = f64::NAN;
    scan.detections[1] = fairway_types::RadarDetection {
        north_m: 10.0,
        east_m: 10.0,
    };
    scan.count = 2;
    assert_eq!(t.radar_scan(0, &scan), 1);
    assert_eq!(t.len(), 1, "the good plot still starts a track");
    scan.count = 1000;
    assert_eq!(t.radar_scan(S, &scan), 1);
    let bad = AisReport {
        mmsi: 3,
        north_m: f64::INFINITY,
        ..Default::default()
    };
    assert!(!t.ais_report(&bad));
    let no_mmsi = AisReport {
        mmsi: 0,
        ..Default::default()
    };
    assert!(!t.ais_report(&no_mmsi));
    let reports = AisReports {
        count: 99,
        ..Default::default()
    };
    assert_eq!(t.ais_reports(&reports), 1);
    assert_eq!(t.stats().malformed, 5);
    // An AIS report without SOG/COG still updates the position.
    let no_velocity = AisReport {
        mmsi: 4,
        north_m: 100.0,
        east_m: 100.0,
        sog_mps: f64::NAN,
        cog_rad: f64::NAN,
        position_time_ns: 2 * S,
        ..Default::default()
    };
    assert!(t.ais_report(&no_velocity));
    assert!(t
        .track_list(3 * S)
        .valid()
        .iter()
        .all(|x| x.north_m.is_finite() && x.cov_velocity_m2ps2[0].is_finite()));
}

#[test]
fn ais_velocity_covariance_is_the_jacobian_of_sog_and_cog() {
    let t = Tracker::new(TrackerParams::default());
    let (v, r) = t.ais_velocity(7.0, 0.0).unwrap();
    assert!((v[0] - 7.0).abs() < 1e-12 && v[1].abs() < 1e-12);
    // Heading North: along-track variance = sog variance, cross-track = sog^2 * course variance.
    assert!((r[0] - 0.1).abs() < 1e-12, "{r:?}");
    assert!(r[1].abs() < 1e-12);
    assert!((r[2] - 0.1).abs() < 1e-12, "{r:?}");
    let (_, r) = t.ais_velocity(7.0, std::f64::consts::FRAC_PI_4).unwrap();
    assert!((r[0] - r[2]).abs() < 1e-12);
    assert!(t.ais_velocity(f64::NAN, 0.0).is_none());
}
