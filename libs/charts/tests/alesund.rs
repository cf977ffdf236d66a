//! The Ålesund Kartverket layers as seacharts exports them (shared/data/charts/alesund-kartverket),
//! read in pure Rust. Facts from shared/data/ATTRIBUTION.md and shared/reference/scenarios.md.

mod common;

use fairway_charts::{Chart, ChartFormat, ChartFrame, ChartOptions, FeatureClass, UtmZone};

fn load(options: &ChartOptions) -> Option<Chart> {
    let path = common::chart_path("alesund-kartverket")?;
    Some(Chart::load(&path, options).expect("the Ålesund chart loads"))
}

#[test]
fn layers_bbox_and_land_area() {
    let Some(chart) = load(&ChartOptions::default()) else {
        return;
    };
    assert_eq!(chart.format(), ChartFormat::Seacharts);
    assert_eq!(
        chart.frame(),
        ChartFrame::Utm(UtmZone {
            zone: 33,
            north: true
        })
    );
    let names: Vec<&str> = chart.layers().iter().map(|l| l.name.as_str()).collect();
    for want in [
        "land",
        "shore",
        "seabed0m",
        "seabed5m",
        "seabed10m",
        "seabed20m",
        "seabed50m",
        "seabed100m",
        "seabed200m",
        "seabed350m",
    ] {
        assert!(names.contains(&want), "layer {want} in {names:?}");
    }
    assert_eq!(chart.skipped_features(), 0);
    let land = chart.layer("land").unwrap();
    assert_eq!(land.parts, 405, "land polygons");
    let land_km2 = chart.area_m2(FeatureClass::Land) / 1e6;
    println!(
        "land: {} features, {} parts, {land_km2:.3} km^2",
        land.features, land.parts
    );
    assert!(
        (land_km2 - 93.4).abs() < 0.02 * 93.4,
        "land {land_km2} km^2"
    );
    // bbox E 35300-53300, N 6950450-6962450 (x = North, y = East)
    let b = chart.bounds();
    for (got, want) in [
        (b.min_east_m, 35_300.0),
        (b.max_east_m, 53_300.0),
        (b.min_north_m, 6_950_450.0),
        (b.max_north_m, 6_962_450.0),
    ] {
        assert!((got - want).abs() < 1.0, "bbox {b:?}");
    }
    let depths: Vec<f64> = chart.depth_layers().iter().map(|l| l.depth_m).collect();
    assert_eq!(depths, [0.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 350.0]);
}

#[test]
fn water_is_not_aground_and_land_is() {
    let Some(chart) = load(&ChartOptions::default()) else {
        return;
    };
    let h = chart.hazards();
    assert_eq!(h.safety_depth_m(), 1.0);
    // scenario 4's end point: open water
    let water = [6_961_400.0, 40_650.0];
    assert!(!h.contains(water));
    // the middle of the islet scenario 4's straight leg crosses: land (aground even at 0 m)
    let islet = [6_960_456.0, 40_528.2];
    assert!(h.contains(islet));
    assert!(chart.hazards_at(0.0).contains(islet));
    // points far inside land and far out in the open sea
    let (d, q) = h.closest(water).unwrap();
    assert!(
        d > 0.0
            && !h.contains([
                water[0] + 0.5 * (q[0] - water[0]),
                water[1] + 0.5 * (q[1] - water[1])
            ])
    );
}

#[test]
fn scenario_4_islet_crossing_and_end_point_clearance() {
    let Some(chart) = load(&ChartOptions::default()) else {
        return;
    };
    let (from, to): ([f64; 2], [f64; 2]) = ([6_958_300.0, 40_250.0], [6_961_400.0, 40_650.0]);
    let leg_m = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2)).sqrt();
    let north_at = |s_m: f64| from[0] + s_m / leg_m * (to[0] - from[0]);
    for d_s in [0.0, 1.0, 5.0] {
        let h = chart.hazards_at(d_s);
        let iv = h.intervals_along(from, to);
        let total: f64 = iv.iter().map(|(s, e)| e - s).sum();
        let end = h.closest(to).unwrap();
        println!(
            "d_s {d_s} m: leg crosses hazards {:?} (N {:?}), total {total:.1} m; end point {:.1} m from hazards at {:?}",
            iv,
            iv.iter().map(|(s, e)| (north_at(*s).round(), north_at(*e).round())).collect::<Vec<_>>(),
            end.0,
            end.1
        );
    }
    // the Telemetron: draft 0.5 m + 0.5 m clearance
    let h = chart.hazards();
    let iv = h.intervals_along(from, to);
    assert_eq!(iv.len(), 1, "{iv:?}");
    let (s, e) = iv[0];
    assert!(((e - s) - 418.0).abs() < 10.0, "crossing {} m", e - s);
    assert!(
        (north_at(s) - 6_960_249.0).abs() < 10.0,
        "enters at N {}",
        north_at(s)
    );
    assert!(
        (north_at(e) - 6_960_664.0).abs() < 10.0,
        "leaves at N {}",
        north_at(e)
    );
    let (d, _) = h.closest(to).unwrap();
    assert!((d - 259.0).abs() < 10.0, "end point {d} m from hazards");
}

#[test]
fn hazards_grow_with_the_draft() {
    let Some(chart) = load(&ChartOptions::default()) else {
        return;
    };
    let b = chart.bounds();
    let pts = common::cloud(
        20_000,
        [b.min_north_m, b.min_east_m],
        [b.max_north_m, b.max_east_m],
        7,
    );
    let depths = [
        0.0, 0.5, 1.0, 5.0, 7.5, 10.0, 20.0, 50.0, 100.0, 200.0, 350.0, 400.0,
    ];
    let mut prev: Option<Vec<bool>> = None;
    let mut counts = Vec::new();
    for d in depths {
        let h = chart.hazards_at(d);
        let inside: Vec<bool> = pts.iter().map(|p| h.contains(*p)).collect();
        if let Some(prev) = &prev {
            for (i, (a, b)) in prev.iter().zip(&inside).enumerate() {
                assert!(
                    !a || *b,
                    "point {:?} hazard at a shallower draft, not at {d} m",
                    pts[i]
                );
            }
        }
        counts.push(inside.iter().filter(|x| **x).count());
        prev = Some(inside);
    }
    println!("aground points of 20000 by safety depth {depths:?}: {counts:?}");
    // 0.5 and 1.0 m both round up to seabed5m (there is no 1 m or 2 m layer)
    assert_eq!(counts[1], counts[2]);
    assert_eq!(counts[2], counts[3]);
    // each deeper layer takes more water away; below 350 m everything is hazard
    for w in [
        (0, 1),
        (3, 4),
        (5, 6),
        (6, 7),
        (7, 8),
        (8, 9),
        (9, 10),
        (10, 11),
    ] {
        assert!(counts[w.0] < counts[w.1], "{counts:?} at {w:?}");
    }
    assert_eq!(counts[11], pts.len());
    // hazard areas cover the layers' own areas: seabed0m's complement is land and shore
    let area_km2 = |d: f64| {
        let h = chart.hazards_at(d);
        let n = pts.iter().filter(|p| h.contains(**p)).count();
        n as f64 / pts.len() as f64 * b.width_m() * b.height_m() / 1e6
    };
    let shore_km2 = chart.area_m2(FeatureClass::Shore) / 1e6;
    assert!((area_km2(0.0) - shore_km2).abs() < 0.03 * shore_km2);
}

#[test]
fn closest_agrees_with_brute_force_and_k_closest_is_sorted() {
    let Some(chart) = load(&ChartOptions::default()) else {
        return;
    };
    let h = chart.hazards();
    assert_eq!(h.areas()[0].class, FeatureClass::ShallowWater);
    // brute force: every ring edge of every hazard area (ShallowWater, land, shore), less the
    // chart frame; for a point in water the nearest of them is the nearest hazard point
    let b = chart.bounds();
    let mut segs = Vec::new();
    for area in h.areas() {
        for r in &area.rings {
            let n = r.points.len();
            for i in 0..n {
                let (a, c) = (r.points[i], r.points[(i + 1) % n]);
                let on = |k: usize, v: f64| (a[k] - v).abs() < 1e-3 && (c[k] - v).abs() < 1e-3;
                if !(on(0, b.min_north_m)
                    || on(0, b.max_north_m)
                    || on(1, b.min_east_m)
                    || on(1, b.max_east_m))
                {
                    segs.push((a, c));
                }
            }
        }
    }
    let dist_to = |p: [f64; 2], a: [f64; 2], c: [f64; 2]| {
        let d = [c[0] - a[0], c[1] - a[1]];
        let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]))
            .clamp(0.0, 1.0);
        (p[0] - a[0] - t * d[0]).hypot(p[1] - a[1] - t * d[1])
    };
    let pts = common::cloud(
        400,
        [b.min_north_m, b.min_east_m],
        [b.max_north_m, b.max_east_m],
        3,
    );
    let (mut water, mut aground) = (0, 0);
    for p in pts {
        let brute = segs
            .iter()
            .map(|(a, c)| dist_to(p, *a, *c))
            .fold(f64::INFINITY, f64::min);
        let (d, _) = h.closest(p).unwrap();
        if h.contains(p) {
            // aground: the index leaves interior edges out, so the way out is never nearer
            // than the nearest edge of any area
            assert!(d >= brute - 1e-6, "{p:?}: {d} vs brute force {brute}");
            aground += 1;
        } else {
            assert!(
                (d - brute).abs() < 1e-6,
                "{p:?}: {d} vs brute force {brute}"
            );
            water += 1;
        }
        let k = h.k_closest_within(p, 8, d + 300.0);
        assert!(!k.is_empty() && (k[0].0 - d).abs() < 1e-9);
        assert!(k.windows(2).all(|w| w[0].0 <= w[1].0) && k.len() <= 8);
        assert!(k.iter().all(|(dk, _)| *dk <= d + 300.0));
    }
    println!("closest vs brute force: {water} water points exact, {aground} aground");
    assert!(water > 100 && aground > 100);
}
