//! GeoJSON charts: a FeatureCollection whose features carry a `class` and, where it matters, a
//! `depth_m` (schema in the crate docs). Parsed with `serde_json` directly: the schema is small
//! and a feature that does not fit it must be counted and skipped, not fail the file.

use std::path::Path;

use serde_json::Value;

use crate::chart::{
    clean_area, clean_line, ChartBuilder, ChartFeature, ChartFormat, Depth, FeatureClass, Geometry,
    LayerStats,
};
use crate::error::ChartLoadError;
use crate::geom::{PointNe, Ring};
use crate::projection::SourceCrs;

/// Parses `text` (from `path`, named in errors).
pub(crate) fn parse(path: &Path, text: &str) -> Result<ChartBuilder, ChartLoadError> {
    let err = |message: String| ChartLoadError::GeoJson {
        path: path.to_path_buf(),
        message,
    };
    let root: Value = serde_json::from_str(text).map_err(|e| err(format!("not JSON: {e}")))?;
    if root.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err(err("expected a GeoJSON FeatureCollection".into()));
    }
    let features = root
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| err("`features` is not an array".into()))?;
    let mut b = ChartBuilder::new(path, ChartFormat::GeoJson);
    let crs = match root.pointer("/crs/properties/name") {
        None => SourceCrs::Geographic, // RFC 7946: WGS84 longitude, latitude
        Some(v) => {
            let name = v.as_str().unwrap_or_default();
            SourceCrs::from_name(name).ok_or_else(|| ChartLoadError::UnsupportedCrs {
                path: path.to_path_buf(),
                layer: "crs".into(),
                crs: v.to_string(),
            })?
        }
    };
    b.set_crs("crs", crs)?;
    for f in features {
        let class_name = f
            .pointer("/properties/class")
            .and_then(Value::as_str)
            .unwrap_or("(no class)");
        let idx = match b.layers.iter().position(|l| l.name == class_name) {
            Some(i) => i,
            None => {
                b.layers.push(LayerStats::new(class_name));
                b.layers.len() - 1
            }
        };
        match feature(f) {
            Some(feat) => {
                let stats = &mut b.layers[idx];
                stats.features += 1;
                stats.parts += match &feat.geometry {
                    Geometry::Area(r) => r.iter().filter(|r| r.outer).count(),
                    Geometry::Lines(l) => l.len(),
                    Geometry::Points(p) => p.len(),
                };
                b.features.push(feat);
            }
            None => b.layers[idx].skipped += 1,
        }
    }
    Ok(b)
}

fn class_of(name: &str) -> Option<FeatureClass> {
    Some(match name {
        "land" => FeatureClass::Land,
        "shore" => FeatureClass::Shore,
        "unsurveyed" => FeatureClass::Unsurveyed,
        "depth_area" => FeatureClass::DepthArea,
        "dredged_area" => FeatureClass::DredgedArea,
        "sounding" => FeatureClass::Sounding,
        "shoal" => FeatureClass::Shoal,
        "obstruction" => FeatureClass::Obstruction,
        "wreck" => FeatureClass::Wreck,
        "rock" => FeatureClass::Rock,
        _ => return None,
    })
}

/// One feature; `None` when it does not fit the schema.
fn feature(f: &Value) -> Option<ChartFeature> {
    if f.get("type")?.as_str()? != "Feature" {
        return None;
    }
    let props = f.get("properties")?;
    let class = class_of(props.get("class")?.as_str()?)?;
    let depth = match props.get("depth_m") {
        None | Some(Value::Null) => None,
        Some(v) => Some(v.as_f64().filter(|d| d.is_finite())?),
    };
    let depth = match class {
        FeatureClass::Land | FeatureClass::Shore | FeatureClass::Unsurveyed => Depth::Dry,
        // no depth where one belongs: assume the worst
        _ => depth.map_or(Depth::Dry, Depth::Metres),
    };
    let geometry = geometry(f.get("geometry")?)?;
    Some(ChartFeature {
        class,
        geometry,
        depth,
    })
}

fn position(v: &Value) -> Option<PointNe> {
    let a = v.as_array()?;
    if a.len() < 2 {
        return None;
    }
    Some([a[0].as_f64()?, a[1].as_f64()?])
}

fn positions(v: &Value) -> Option<Vec<PointNe>> {
    v.as_array()?.iter().map(position).collect()
}

fn polygon_rings(v: &Value) -> Option<Vec<(bool, Vec<PointNe>)>> {
    v.as_array()?
        .iter()
        .enumerate()
        .map(|(i, r)| Some((i == 0, positions(r)?)))
        .collect()
}

fn geometry(g: &Value) -> Option<Geometry> {
    let coords = g.get("coordinates")?;
    match g.get("type")?.as_str()? {
        "Polygon" => clean_area(polygon_rings(coords)?).map(Geometry::Area),
        "MultiPolygon" => {
            let mut rings: Vec<Ring> = Vec::new();
            for p in coords.as_array()? {
                rings.extend(clean_area(polygon_rings(p)?)?);
            }
            Some(Geometry::Area(rings))
        }
        "LineString" => clean_line(positions(coords)?).map(|l| Geometry::Lines(vec![l])),
        "MultiLineString" => coords
            .as_array()?
            .iter()
            .map(|l| clean_line(positions(l)?))
            .collect::<Option<Vec<_>>>()
            .filter(|v| !v.is_empty())
            .map(Geometry::Lines),
        "Point" => Some(Geometry::Points(vec![position(coords)?])),
        "MultiPoint" => positions(coords)
            .filter(|v| !v.is_empty())
            .map(Geometry::Points),
        _ => None,
    }
    .filter(|g| match g {
        Geometry::Points(p) => p.iter().all(|p| p[0].is_finite() && p[1].is_finite()),
        _ => true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CHART: &str = r#"{
      "type": "FeatureCollection",
      "crs": {"type": "name", "properties": {"name": "local"}},
      "features": [
        {"type": "Feature", "properties": {"class": "land"},
         "geometry": {"type": "Polygon", "coordinates": [[[0,0],[10,0],[10,10],[0,10],[0,0]]]}},
        {"type": "Feature", "properties": {"class": "depth_area", "depth_m": 2.0},
         "geometry": {"type": "MultiPolygon", "coordinates": [[[[20,0],[30,0],[30,10],[20,0]]]]}},
        {"type": "Feature", "properties": {"class": "sounding", "depth_m": 1.5},
         "geometry": {"type": "Point", "coordinates": [50, 50]}},
        {"type": "Feature", "properties": {"class": "rock"},
         "geometry": {"type": "MultiPoint", "coordinates": [[60, 60], [61, 61]]}},
        {"type": "Feature", "properties": {"class": "land"}, "geometry": null},
        {"type": "Feature", "properties": {"class": "land"},
         "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,1],[0,0]]]}},
        {"type": "Feature", "properties": {"class": "volcano"},
         "geometry": {"type": "Point", "coordinates": [1, 1]}},
        {"type": "Feature", "properties": {"class": "depth_area", "depth_m": "deep"},
         "geometry": {"type": "Point", "coordinates": [1, 1]}},
        "not a feature"
      ]
    }"#;

    #[test]
    fn schema_and_skips() {
        let b = parse(Path::new("t.geojson"), CHART).unwrap();
        assert_eq!(b.features.len(), 4);
        assert_eq!(b.crs.as_ref().unwrap().0, SourceCrs::Local);
        let skipped: usize = b.layers.iter().map(|l| l.skipped).sum();
        assert_eq!(skipped, 5);
        assert_eq!(b.features[1].depth, Depth::Metres(2.0));
        assert_eq!(b.features[3].depth, Depth::Dry);
        // x = easting stays x until the builder swaps to [north, east]
        let Geometry::Points(p) = &b.features[2].geometry else {
            panic!()
        };
        assert_eq!(p[0], [50.0, 50.0]);
    }

    #[test]
    fn file_level_errors_name_the_file() {
        for (text, want) in [
            ("{", "not JSON"),
            (r#"{"type": "Feature"}"#, "FeatureCollection"),
            (r#"{"type": "FeatureCollection"}"#, "not an array"),
        ] {
            let e = parse(Path::new("x.geojson"), text).unwrap_err().to_string();
            assert!(e.starts_with("x.geojson: ") && e.contains(want), "{e}");
        }
        let e = parse(
            Path::new("x.geojson"),
            r#"{"type": "FeatureCollection", "features": [],
                "crs": {"type": "name", "properties": {"name": "EPSG:3857"}}}"#,
        )
        .unwrap_err();
        assert!(matches!(e, ChartLoadError::UnsupportedCrs { .. }), "{e}");
    }
}
