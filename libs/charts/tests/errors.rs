//! Typed load errors, and malformed features counted and skipped, on charts written here.

use std::fs;
use std::path::{Path, PathBuf};

use fairway_charts::{Chart, ChartLoadError, ChartOptions, FeatureClass};
use shapefile::{Point, Polygon, PolygonRing, ShapeWriter};

const UTM33_PRJ: &str = r#"PROJCS["ETRS_1989_UTM_Zone_33N",GEOGCS["GCS_ETRS_1989",DATUM["D_ETRS_1989",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fairway-charts-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A square as a shapefile polygon (outer ring clockwise, as the format wants), x = E, y = N.
fn square(e0: f64, n0: f64, size: f64) -> Polygon {
    Polygon::new(PolygonRing::Outer(vec![
        Point::new(e0, n0),
        Point::new(e0, n0 + size),
        Point::new(e0 + size, n0 + size),
        Point::new(e0 + size, n0),
        Point::new(e0, n0),
    ]))
}

fn write_layer(dir: &Path, name: &str, shapes: &[Polygon], prj: Option<&str>) -> PathBuf {
    let sub = dir.join(name);
    fs::create_dir_all(&sub).unwrap();
    let shp = sub.join(format!("{name}.shp"));
    // write_shapes finalises the file (header and .shx) itself
    ShapeWriter::from_path(&shp)
        .unwrap()
        .write_shapes(shapes)
        .unwrap();
    if let Some(prj) = prj {
        fs::write(shp.with_extension("prj"), prj).unwrap();
    }
    shp
}

#[test]
fn a_corrupt_record_is_counted_and_skipped() {
    // a 1 km seacharts chart: two land squares, seabed0m everywhere but land, seabed5m a strip
    let dir = scratch("corrupt");
    let land = write_layer(
        &dir,
        "land",
        &[square(100.0, 100.0, 100.0), square(600.0, 600.0, 100.0)],
        Some(UTM33_PRJ),
    );
    let frame = Polygon::with_rings(vec![
        PolygonRing::Outer(vec![
            Point::new(0.0, 0.0),
            Point::new(0.0, 1000.0),
            Point::new(1000.0, 1000.0),
            Point::new(1000.0, 0.0),
            Point::new(0.0, 0.0),
        ]),
        PolygonRing::Inner(vec![
            Point::new(100.0, 100.0),
            Point::new(200.0, 100.0),
            Point::new(200.0, 200.0),
            Point::new(100.0, 200.0),
            Point::new(100.0, 100.0),
        ]),
    ]);
    write_layer(&dir, "seabed0m", &[frame], Some(UTM33_PRJ));
    let strip = Polygon::new(PolygonRing::Outer(vec![
        Point::new(400.0, 0.0),
        Point::new(400.0, 1000.0),
        Point::new(500.0, 1000.0),
        Point::new(500.0, 0.0),
        Point::new(400.0, 0.0),
    ]));
    write_layer(&dir, "seabed5m", &[strip], Some(UTM33_PRJ));

    let ok = Chart::load(&dir, &ChartOptions::default()).unwrap();
    assert_eq!(ok.layer("land").unwrap().features, 2);
    assert_eq!(ok.skipped_features(), 0);
    assert!((ok.area_m2(FeatureClass::Land) - 20_000.0).abs() < 1e-6);
    let h = ok.hazards(); // safe water: the seabed5m strip E 400-500
    assert!(h.contains([50.0, 50.0]) && !h.contains([50.0, 450.0]));
    let (d, _) = h.closest([500.0, 450.0]).unwrap();
    assert!((d - 50.0).abs() < 1e-9, "{d}"); // the strip's sides, not the frame
    assert!(!ok.hazards_at(0.0).contains([500.0, 450.0]));

    // corrupt the second land record's shape type: the .shx gives its offset (16-bit words)
    let shx = fs::read(land.with_extension("shx")).unwrap();
    let off = 2 * u32::from_be_bytes(shx[108..112].try_into().unwrap()) as usize;
    let mut shp = fs::read(&land).unwrap();
    shp[off + 8..off + 12].copy_from_slice(&77u32.to_le_bytes());
    fs::write(&land, shp).unwrap();
    let c = Chart::load(&dir, &ChartOptions::default()).unwrap();
    let l = c.layer("land").unwrap();
    assert_eq!((l.features, l.skipped), (1, 1));
    assert_eq!(c.skipped_features(), 1);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn errors_name_the_file_and_layer() {
    let opts = ChartOptions::default();
    let e = Chart::load("/nonexistent/chart", &opts).unwrap_err();
    assert!(matches!(e, ChartLoadError::NotFound { .. }));
    assert!(e.to_string().starts_with("/nonexistent/chart: "), "{e}");

    let dir = scratch("errors");
    let txt = dir.join("notes.txt");
    fs::write(&txt, "hello").unwrap();
    assert!(matches!(
        Chart::load(&txt, &opts).unwrap_err(),
        ChartLoadError::UnknownFormat { .. }
    ));
    assert!(matches!(
        Chart::load(&dir, &opts).unwrap_err(),
        ChartLoadError::UnknownFormat { .. }
    ));

    // a seacharts folder without .prj, and one with a layer in another zone
    let no_prj = dir.join("no-prj");
    write_layer(&no_prj, "seabed0m", &[square(0.0, 0.0, 10.0)], None);
    let e = Chart::load(&no_prj, &opts).unwrap_err();
    assert!(
        matches!(&e, ChartLoadError::UnsupportedCrs { layer, .. } if layer == "seabed0m"),
        "{e}"
    );
    let mixed = dir.join("mixed");
    write_layer(&mixed, "land", &[square(0.0, 0.0, 10.0)], Some(UTM33_PRJ));
    write_layer(
        &mixed,
        "seabed0m",
        &[square(0.0, 0.0, 10.0)],
        Some(&UTM33_PRJ.replace("Zone_33N", "Zone_32N")),
    );
    let e = Chart::load(&mixed, &opts).unwrap_err();
    assert!(matches!(e, ChartLoadError::CrsMismatch { .. }), "{e}");
    assert!(e.to_string().contains("seabed0m"), "{e}");
    // no depth layer at all
    let only_land = dir.join("only-land");
    write_layer(
        &only_land,
        "land",
        &[square(0.0, 0.0, 10.0)],
        Some(UTM33_PRJ),
    );
    let e = Chart::load(&only_land, &opts).unwrap_err();
    assert!(matches!(e, ChartLoadError::MissingLayer { .. }), "{e}");

    // a GeoJSON with nothing usable
    let empty = dir.join("empty.geojson");
    fs::write(
        &empty,
        r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": null}]}"#,
    )
    .unwrap();
    let e = Chart::load(&empty, &opts).unwrap_err();
    assert!(matches!(e, ChartLoadError::Empty { skipped: 1, .. }), "{e}");

    let bad = ChartOptions {
        under_keel_clearance_m: f64::NAN,
        ..opts
    };
    let e = Chart::load(&empty, &bad).unwrap_err();
    assert!(e.to_string().contains("under_keel_clearance_m"), "{e}");
    let _ = fs::remove_dir_all(&dir);
}

#[cfg(not(feature = "gdal"))]
#[test]
fn gdal_formats_say_which_feature_they_need() {
    let dir = scratch("nogdal");
    let cell = dir.join("X.000");
    fs::write(&cell, b"").unwrap();
    let e = Chart::load(&cell, &ChartOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            ChartLoadError::FeatureDisabled {
                feature: "gdal",
                ..
            }
        ),
        "{e}"
    );
    let gdb = dir.join("X.gdb");
    fs::create_dir_all(&gdb).unwrap();
    let e = Chart::load(&gdb, &ChartOptions::default()).unwrap_err();
    assert!(e.to_string().contains("`gdal`"), "{e}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn wgs84_geojson_is_projected_to_the_utm_zone_of_its_centre() {
    // a 0.01 degree land square at Ålesund in longitude/latitude (RFC 7946, no crs)
    let text = r#"{"type": "FeatureCollection", "features": [
      {"type": "Feature", "properties": {"class": "land"}, "geometry": {"type": "Polygon",
       "coordinates": [[[6.15, 62.47], [6.16, 62.47], [6.16, 62.48], [6.15, 62.48], [6.15, 62.47]]]}}]}"#;
    let c = Chart::from_geojson_str(text, "lonlat.geojson", &ChartOptions::default()).unwrap();
    assert_eq!(c.frame().to_string(), "UTM 32N");
    // forced into zone 33 like Kartverket's data: the south-west corner lands where PROJ puts it
    let o = ChartOptions {
        utm_zone: Some(fairway_charts::UtmZone {
            zone: 33,
            north: true,
        }),
        ..ChartOptions::default()
    };
    let c = Chart::from_geojson_str(text, "lonlat.geojson", &o).unwrap();
    let fairway_charts::Geometry::Area(rings) = &c.features()[0].geometry else {
        panic!("an area");
    };
    let sw = rings[0].points[0];
    assert!(
        (sw[0] - 6_957_813.540).abs() < 0.01 && (sw[1] - 44_661.007).abs() < 0.01,
        "{sw:?}"
    );
    assert!(c.hazards().contains(c.bounds().centre()));
}
