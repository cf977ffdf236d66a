//! Charts through GDAL (feature `gdal`): NOAA's US5WA22M with its updates, the IHO S-64 test
//! cells and Kartverket's Trondheim file geodatabase. Counts from shared/data/ATTRIBUTION.md
//! (ogrinfo 3.6.2 on the base cells).
#![cfg(feature = "gdal")]

mod common;

use fairway_charts::{
    Bounds, Chart, ChartFormat, ChartFrame, ChartOptions, Depth, FeatureClass, Geometry, UtmZone,
};

/// (features, parts) of a source layer.
fn counts(chart: &Chart, layer: &str) -> (usize, usize) {
    let l = chart
        .layer(layer)
        .unwrap_or_else(|| panic!("layer {layer} in {:?}", chart.layers()));
    (l.features, l.parts)
}

fn with_updates(apply_updates: bool) -> ChartOptions {
    ChartOptions {
        apply_updates,
        ..ChartOptions::default()
    }
}

fn tacoma(apply_updates: bool) -> Option<Chart> {
    let dir = common::chart_path("noaa-US5WA22M")?;
    Some(Chart::load(dir.join("US5WA22M.000"), &with_updates(apply_updates)).expect("US5WA22M"))
}

/// The bounds of the features of one class.
fn class_bounds(chart: &Chart, class: FeatureClass) -> Bounds {
    let mut b = Bounds::EMPTY;
    for f in chart.features().iter().filter(|f| f.class == class) {
        match &f.geometry {
            Geometry::Area(rings) => rings
                .iter()
                .flat_map(|r| &r.points)
                .for_each(|p| b.extend(*p)),
            Geometry::Lines(ls) => ls.iter().flatten().for_each(|p| b.extend(*p)),
            Geometry::Points(ps) => ps.iter().for_each(|p| b.extend(*p)),
        }
    }
    b
}

/// Checks that the chart's bounds are the projected lon/lat box (to 1 km: the box of a
/// projected box is a little wider than the projected corners).
fn assert_lonlat_box(chart: &Chart, zone: UtmZone, lon: [f64; 2], lat: [f64; 2]) {
    let b = chart.bounds();
    let sw = zone.project(lon[0], lat[0]);
    let ne = zone.project(lon[1], lat[1]);
    for (got, want) in [
        (b.min_north_m, sw[0]),
        (b.max_north_m, ne[0]),
        (b.min_east_m, sw[1].min(zone.project(lon[0], lat[1])[1])),
        (b.max_east_m, ne[1].max(zone.project(lon[1], lat[0])[1])),
    ] {
        assert!((got - want).abs() < 1000.0, "bounds {b:?} vs {want}");
    }
}

#[test]
fn us5wa22m_base_cell_counts() {
    let Some(c) = tacoma(false) else {
        return;
    };
    assert_eq!(c.format(), ChartFormat::S57);
    assert_eq!(c.metadata().edition.as_deref(), Some("40"));
    assert_eq!(c.metadata().update.as_deref(), Some("0"));
    let zone = UtmZone {
        zone: 10,
        north: true,
    };
    assert_eq!(c.frame(), ChartFrame::Utm(zone));
    assert_eq!(counts(&c, "DEPARE").0, 365);
    assert_eq!(counts(&c, "LNDARE").0, 67);
    assert_eq!(counts(&c, "SOUNDG"), (22, 978));
    assert_eq!(counts(&c, "OBSTRN").0, 123);
    assert_eq!(counts(&c, "WRECKS").0, 20);
    assert_eq!(counts(&c, "UWTROC").0, 9);
    assert_eq!(c.skipped_features(), 0);
    assert_lonlat_box(&c, zone, [-122.552, -122.354], [47.231, 47.325]);
}

#[test]
fn us5wa22m_updates_are_applied() {
    let (Some(base), Some(upd)) = (tacoma(false), tacoma(true)) else {
        return;
    };
    // updates .001-.004: DSID UPDN 0 -> 4, one DEPARE deleted, two SOUNDG added (977 soundings
    // in all: one cluster lost more than it gained), dredged depths re-surveyed
    assert_eq!(upd.metadata().update.as_deref(), Some("4"));
    assert_eq!(counts(&upd, "DEPARE").0, 364);
    assert_eq!(counts(&upd, "SOUNDG"), (24, 977));
    assert_eq!(counts(&upd, "LNDARE").0, 67);
    let drval = |c: &Chart| {
        let mut v: Vec<f64> = c
            .features()
            .iter()
            .filter(|f| f.class == FeatureClass::DredgedArea)
            .map(|f| match f.depth {
                Depth::Metres(d) => d,
                other => panic!("{other:?}"),
            })
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let (b, u) = (drval(&base), drval(&upd));
    println!("DRGARE DRVAL1 base {b:?}\nDRGARE DRVAL1 updated {u:?}");
    assert_eq!((b[0], u[0]), (6.4, 5.9));
    // so for a 6 m safety depth a dredged area becomes a hazard only with the updates
    let dredged = |c: &Chart| {
        c.hazards_at(6.0)
            .areas()
            .iter()
            .filter(|a| a.class == FeatureClass::DredgedArea)
            .count()
    };
    assert_eq!((dredged(&base), dredged(&upd)), (0, 1));
}

#[test]
fn us5wa22m_hazards_follow_the_depth_areas() {
    let Some(c) = tacoma(true) else {
        return;
    };
    // a point well inside each depth area is aground exactly when DRVAL1 < d_s, unless it is
    // inside some other hazard (land, an obstruction area, a dredged area) as well
    for d_s in [1.0, 2.0, 4.0, 6.0, 10.0] {
        let h = c.hazards_at(d_s);
        let (mut shallow, mut deep, mut deep_but_aground) = (0, 0, 0);
        for f in c
            .features()
            .iter()
            .filter(|f| f.class == FeatureClass::DepthArea)
        {
            let (Geometry::Area(rings), Depth::Metres(drval1)) = (&f.geometry, f.depth) else {
                continue;
            };
            let Some(p) = common::interior_point(rings) else {
                continue;
            };
            if drval1 < d_s {
                assert!(h.contains(p), "DEPARE DRVAL1 {drval1} at {p:?}, d_s {d_s}");
                shallow += 1;
            } else {
                deep += 1;
                deep_but_aground += usize::from(h.contains(p));
            }
        }
        println!("d_s {d_s}: {shallow} shallow DEPARE aground, {deep_but_aground} of {deep} deep ones inside other hazards");
        assert!(
            shallow > 0 && deep_but_aground * 10 <= deep.max(1),
            "{deep_but_aground}/{deep}"
        );
    }
    // and the hazard set only grows with the draft
    let b = c.bounds();
    let pts = common::cloud(
        20_000,
        [b.min_north_m, b.min_east_m],
        [b.max_north_m, b.max_east_m],
        11,
    );
    let mut prev: Option<Vec<bool>> = None;
    let mut fractions = Vec::new();
    for d_s in [0.0, 1.0, 2.0, 4.0, 6.0, 10.0, 20.0, 200.0] {
        let h = c.hazards_at(d_s);
        let now: Vec<bool> = pts.iter().map(|p| h.contains(*p)).collect();
        if let Some(prev) = &prev {
            assert!(
                prev.iter().zip(&now).all(|(a, b)| !a || *b),
                "shrank at {d_s}"
            );
        }
        fractions.push(now.iter().filter(|x| **x).count() as f64 / pts.len() as f64);
        prev = Some(now);
    }
    println!("US5WA22M aground fraction by safety depth [0,1,2,4,6,10,20,200]: {fractions:.3?}");
    assert!(fractions.windows(2).all(|w| w[0] <= w[1]) && fractions[0] < fractions[7]);
}

#[test]
fn us5wa22m_point_hazards() {
    let Some(c) = tacoma(true) else {
        return;
    };
    // soundings < d_s that are not inside a hazard area are boundary points of their own
    let h = c.hazards_at(5.0);
    let soundings = c
        .features()
        .iter()
        .filter(|f| f.class == FeatureClass::Sounding && f.depth.is_hazard(5.0))
        .count();
    println!(
        "soundings < 5 m: {soundings}; hazard points {}, stats {:?}",
        h.points().len(),
        h.stats()
    );
    assert!(soundings > 0);
    // a hazard point is on the hazard boundary itself, or inside a hazard area
    for p in h.points() {
        assert!(
            h.closest(p.point).unwrap().0 < 1e-6 || h.contains(p.point),
            "{p:?}"
        );
    }
    // obstructions without VALSOU that are always under water (WATLEV 3) or floating (7) are
    // not hazards; those that are have a depth or may dry
    let submerged = c
        .features()
        .iter()
        .filter(|f| f.class == FeatureClass::Obstruction && f.depth == Depth::Submerged)
        .count();
    assert!(submerged > 0);
}

#[test]
fn iho_s64_cells() {
    let Some(dir) = common::chart_path("iho-s64") else {
        return;
    };
    let c = Chart::load(dir.join("GB5X01NE.000"), &ChartOptions::default()).expect("GB5X01NE");
    assert_eq!(counts(&c, "DEPARE").0, 50);
    assert_eq!(counts(&c, "LNDARE").0, 5);
    assert_eq!(counts(&c, "SOUNDG"), (1, 157));
    assert_eq!(counts(&c, "OBSTRN").0, 5);
    assert_eq!(counts(&c, "WRECKS").0, 3);
    assert_eq!(counts(&c, "UWTROC").0, 21);
    // southern hemisphere: UTM 41S
    let zone = UtmZone {
        zone: 41,
        north: false,
    };
    assert_eq!(c.frame(), ChartFrame::Utm(zone));
    assert_lonlat_box(&c, zone, [60.967, 61.0], [-32.533, -32.45]);
    let deeper = c.hazards_at(20.0);
    let shallower = c.hazards_at(2.0);
    assert!(deeper.areas().len() > shallower.areas().len());
    let c2 = Chart::load(dir.join("GB5X02SE.000"), &ChartOptions::default()).expect("GB5X02SE");
    assert_eq!(counts(&c2, "DEPARE").0, 4);
    assert!(c2.layer("LNDARE").is_none());
}

#[test]
fn trondheim_file_geodatabase() {
    let Some(dir) = common::chart_path("kartverket-trondheim-fgdb") else {
        return;
    };
    let c =
        Chart::load(dir.join("Trondheim.gdb"), &ChartOptions::default()).expect("Trondheim.gdb");
    assert_eq!(c.format(), ChartFormat::FileGdb);
    assert_eq!(
        c.frame(),
        ChartFrame::Utm(UtmZone {
            zone: 33,
            north: true
        })
    );
    for (layer, n) in [
        ("dybdeareal", 695),
        ("landareal", 98),
        ("grunne", 615),
        ("skjer", 12),
        ("torrfall", 126),
        ("dybdepunkt", 5263),
    ] {
        assert_eq!(counts(&c, layer).0, n, "{layer}");
    }
    println!(
        "Trondheim layers {:?}, skipped {}",
        c.layers(),
        c.skipped_features()
    );
    // the depth areas' extent: E 250340-279734, N 7029648-7051059
    let b = class_bounds(&c, FeatureClass::DepthArea);
    for (got, want) in [
        (b.min_east_m, 250_340.0),
        (b.max_east_m, 279_734.0),
        (b.min_north_m, 7_029_648.0),
        (b.max_north_m, 7_051_059.0),
    ] {
        assert!((got - want).abs() < 1.0, "{b:?}");
    }
    // dybdeareal with minimumsdybde < d_s are hazards, deeper ones are not
    for d_s in [1.0, 3.0, 6.0, 12.0] {
        let h = c.hazards_at(d_s);
        let (mut checked, mut deep_aground, mut deep) = (0, 0, 0);
        for f in c
            .features()
            .iter()
            .filter(|f| f.class == FeatureClass::DepthArea)
        {
            let (Geometry::Area(rings), Depth::Metres(min_depth)) = (&f.geometry, f.depth) else {
                continue;
            };
            let Some(p) = common::interior_point(rings) else {
                continue;
            };
            if min_depth < d_s {
                assert!(
                    h.contains(p),
                    "dybdeareal {min_depth} m at {p:?}, d_s {d_s}"
                );
                checked += 1;
            } else {
                deep += 1;
                deep_aground += usize::from(h.contains(p));
            }
        }
        println!("Trondheim d_s {d_s}: {checked} shallow areas aground, {deep_aground}/{deep} deep ones inside other hazards");
        assert!(checked > 0 && deep_aground * 10 <= deep.max(1));
    }
    // shoals shallower than the safety depth are hazard points where no hazard area holds them
    let h = c.hazards_at(3.0);
    assert!(h.points().iter().any(|p| p.class == FeatureClass::Shoal));
}
