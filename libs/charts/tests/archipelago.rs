//! The chart the repository ships for its default scenario: config/charts/archipelago.geojson,
//! a made-up archipelago in a local metric frame (positions [east_m, north_m] in the file,
//! [north_m, east_m] here).

mod common;

use std::path::PathBuf;

use fairway_charts::{Chart, ChartFormat, ChartFrame, ChartOptions, FeatureClass};

fn chart() -> Chart {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../config/charts/archipelago.geojson");
    Chart::load(&path, &ChartOptions::default()).expect("the shipped chart loads")
}

#[test]
fn loads_with_every_feature() {
    let c = chart();
    assert_eq!(c.format(), ChartFormat::GeoJson);
    assert_eq!(c.frame(), ChartFrame::Local);
    assert_eq!(c.skipped_features(), 0);
    let n = |layer: &str| c.layer(layer).map_or(0, |l| l.features);
    assert_eq!(
        (
            n("land"),
            n("depth_area"),
            n("rock"),
            n("sounding"),
            n("wreck")
        ),
        (4, 11, 1, 1, 1)
    );
    let b = c.bounds();
    assert_eq!(
        [b.min_north_m, b.max_north_m, b.min_east_m, b.max_east_m],
        [-500.0, 3500.0, -1500.0, 1500.0]
    );
    let land_m2 = c.area_m2(FeatureClass::Land);
    assert!(land_m2 > 300_000.0 && land_m2 < 500_000.0, "{land_m2}");
}

#[test]
fn hazards_by_draft() {
    let c = chart();
    let storholmen = [1800.0, 700.0];
    let shoal = [1000.0, 200.0];
    let shoal_ring = [1000.0, 320.0]; // in the 3 m ring around the shoal
    let band_2m = [1800.0, 700.0 + 330.0 + 80.0]; // east of Storholmen, in the 2-5 m band
    let open = [300.0, -300.0];
    let d05 = c.hazards_at(0.5);
    let d1 = c.hazards(); // Telemetron: 0.5 + 0.5
    let d25 = c.hazards_at(2.5);
    let d35 = c.hazards_at(3.5);
    for h in [&d05, &d1, &d25, &d35] {
        assert!(h.contains(storholmen) && !h.contains(open));
    }
    assert!(
        !d05.contains(shoal) && d1.contains(shoal),
        "the 0.8 m shoal"
    );
    assert!(
        !d1.contains(band_2m) && d25.contains(band_2m),
        "the 2-5 m band"
    );
    assert!(
        !d25.contains(shoal_ring) && d35.contains(shoal_ring),
        "the 3 m ring"
    );
    // the 0.4 m rock is a hazard point for the Telemetron, 50 m from this one
    let (d, q) = d1.closest([2050.0, -600.0]).unwrap();
    assert!(
        (d - 50.0).abs() < 1e-9 && q == [2000.0, -600.0],
        "{d} {q:?}"
    );
    // the 4.2 m sounding only for the deepest
    assert!(d35.closest([300.0, -900.0]).unwrap().0 > 10.0);
    assert!(c.hazards_at(5.0).closest([300.0, -900.0]).unwrap().0 < 1e-9);

    // a map, for the eye: '#' land-ish at 1 m, '+' hazard only at 3.5 m
    let b = c.bounds();
    let mut map = String::new();
    for row in 0..32 {
        let n = b.max_north_m - (row as f64 + 0.5) * b.height_m() / 32.0;
        for col in 0..48 {
            let e = b.min_east_m + (col as f64 + 0.5) * b.width_m() / 48.0;
            map.push(if d1.contains([n, e]) {
                '#'
            } else if d35.contains([n, e]) {
                '+'
            } else {
                '.'
            });
        }
        map.push('\n');
    }
    println!("{map}");
    // monotone in the draft
    let pts = common::cloud(
        5000,
        [b.min_north_m, b.min_east_m],
        [b.max_north_m, b.max_east_m],
        5,
    );
    let sets: Vec<Vec<bool>> = [0.0, 0.5, 1.0, 2.5, 3.5, 5.0, 12.0]
        .iter()
        .map(|d| {
            let h = c.hazards_at(*d);
            pts.iter().map(|p| h.contains(*p)).collect()
        })
        .collect();
    for w in sets.windows(2) {
        assert!(w[0].iter().zip(&w[1]).all(|(a, b)| !a || *b));
    }
    // past the deepest area everything is hazard
    assert!(sets[6].iter().all(|x| *x));
}

#[test]
fn mutated_files_never_panic() {
    // property: whatever the bytes, parsing returns (a chart or an error), never panics
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../config/charts/archipelago.geojson");
    let text = std::fs::read(&path).unwrap();
    let mut s = 99u64;
    let mut next = move |n: usize| {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 33) as usize % n
    };
    let (mut ok, mut err) = (0, 0);
    for _ in 0..300 {
        let mut t = text.clone();
        for _ in 0..1 + next(8) {
            let i = next(t.len());
            t[i] = b"0123456789-.,:[]{}\"e "[next(21)];
        }
        match Chart::from_geojson_str(
            &String::from_utf8_lossy(&t),
            "mutated.geojson",
            &ChartOptions::default(),
        ) {
            Ok(c) => {
                ok += 1;
                let h = c.hazards();
                let _ = (h.contains([0.0, 0.0]), h.closest([0.0, 0.0]));
            }
            Err(_) => err += 1,
        }
    }
    println!("mutated archipelago: {ok} parsed (malformed features skipped), {err} refused");
    assert!(ok > 0 && err > 0);
}
