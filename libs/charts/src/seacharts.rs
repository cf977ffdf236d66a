//! The layout seacharts exports from Kartverket data: a folder of shapefile layers `land`,
//! `shore` and `seabedNm` (the area where the water is at least N m deep), each as
//! `NAME/NAME.shp` (or `NAME.shp` directly in the folder), in a UTM projection (.prj).
//! Read in pure Rust with the `shapefile` crate: no GDAL needed.

use std::path::{Path, PathBuf};

use shapefile::record::traits::HasXY;
use shapefile::{PolygonRing, Shape, ShapeReader};

use crate::chart::{
    clean_area, clean_line, ChartBuilder, ChartFeature, ChartFormat, Depth, DepthLayer,
    FeatureClass, Geometry, LayerStats,
};
use crate::error::ChartLoadError;
use crate::geom::PointNe;
use crate::projection::SourceCrs;

/// What a layer name means.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LayerKind {
    Land,
    Shore,
    Seabed(f64),
}

fn layer_kind(name: &str) -> Option<LayerKind> {
    match name {
        "land" => Some(LayerKind::Land),
        "shore" => Some(LayerKind::Shore),
        _ => {
            let depth = name.strip_prefix("seabed")?.strip_suffix('m')?;
            let d: f64 = depth.parse().ok()?;
            (d.is_finite() && d >= 0.0).then_some(LayerKind::Seabed(d))
        }
    }
}

/// The layers in `dir`: `(name, kind, .shp path)`, sorted by name.
fn find_layers(dir: &Path) -> Vec<(String, LayerKind, PathBuf)> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        let (name, shp) = if p.is_dir() {
            let Some(name) = p.file_name().and_then(|n| n.to_str()).map(str::to_string) else {
                continue;
            };
            let shp = p.join(format!("{name}.shp"));
            (name, shp)
        } else if p.extension().and_then(|x| x.to_str()) == Some("shp") {
            let Some(name) = p.file_stem().and_then(|n| n.to_str()).map(str::to_string) else {
                continue;
            };
            (name, p.clone())
        } else {
            continue;
        };
        if let Some(kind) = layer_kind(&name) {
            if shp.is_file() {
                out.push((name, kind, shp));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// Whether `dir` holds at least one seacharts layer.
pub(crate) fn is_seacharts_dir(dir: &Path) -> bool {
    !find_layers(dir).is_empty()
}

/// Reads every layer of a seacharts folder.
pub(crate) fn load(dir: &Path) -> Result<ChartBuilder, ChartLoadError> {
    let mut b = ChartBuilder::new(dir, ChartFormat::Seacharts);
    let layers = find_layers(dir);
    if !layers.iter().any(|l| matches!(l.1, LayerKind::Seabed(_))) {
        return Err(ChartLoadError::MissingLayer {
            path: dir.to_path_buf(),
            layer: "seabedNm (at least one depth layer)".into(),
        });
    }
    for (name, kind, shp) in layers {
        let crs = read_prj(dir, &name, &shp)?;
        b.set_crs(&name, crs)?;
        let mut stats = LayerStats::new(&name);
        let shapes = read_shapes(&name, &shp, &mut stats)?;
        let mut seabed_rings = Vec::new();
        for shape in shapes {
            let geometry = match shape_geometry(shape) {
                Some(g) => g,
                None => {
                    stats.skipped += 1;
                    continue;
                }
            };
            stats.features += 1;
            stats.parts += match &geometry {
                Geometry::Area(r) => r.iter().filter(|r| r.outer).count(),
                Geometry::Lines(l) => l.len(),
                Geometry::Points(p) => p.len(),
            };
            match (kind, geometry) {
                (LayerKind::Seabed(_), Geometry::Area(rings)) => seabed_rings.extend(rings),
                (LayerKind::Seabed(_), _) => {
                    // a depth layer is an area; anything else in it is malformed
                    stats.features -= 1;
                    stats.skipped += 1;
                }
                (LayerKind::Land | LayerKind::Shore, geometry) => {
                    b.features.push(ChartFeature {
                        class: if kind == LayerKind::Land {
                            FeatureClass::Land
                        } else {
                            FeatureClass::Shore
                        },
                        geometry,
                        depth: Depth::Dry,
                    });
                }
            }
        }
        if let LayerKind::Seabed(depth_m) = kind {
            b.depth_layers.push(DepthLayer {
                name: name.clone(),
                depth_m,
                rings: seabed_rings,
            });
        }
        b.layers.push(stats);
    }
    Ok(b)
}

fn read_prj(dir: &Path, layer: &str, shp: &Path) -> Result<SourceCrs, ChartLoadError> {
    let prj = shp.with_extension("prj");
    let wkt = std::fs::read_to_string(&prj).map_err(|_| ChartLoadError::UnsupportedCrs {
        path: dir.to_path_buf(),
        layer: layer.to_string(),
        crs: format!("none ({} not readable)", prj.display()),
    })?;
    SourceCrs::from_wkt(&wkt).ok_or_else(|| ChartLoadError::UnsupportedCrs {
        path: dir.to_path_buf(),
        layer: layer.to_string(),
        crs: wkt.chars().take(120).collect(),
    })
}

/// All records of a `.shp`; a record that does not parse is counted as skipped. Only a file
/// that cannot be opened at all is an error.
fn read_shapes(
    layer: &str,
    shp: &Path,
    stats: &mut LayerStats,
) -> Result<Vec<Shape>, ChartLoadError> {
    let err = |e: shapefile::Error| ChartLoadError::Shapefile {
        path: shp.to_path_buf(),
        layer: layer.to_string(),
        message: e.to_string(),
    };
    let mut reader = ShapeReader::from_path(shp).map_err(err)?;
    let mut shapes = Vec::new();
    match reader.shape_count() {
        // with an index, each record is found by its offset: one bad record costs only itself
        Ok(n) => {
            for i in 0..n {
                match reader.read_nth_shape(i) {
                    Some(Ok(s)) => shapes.push(s),
                    _ => stats.skipped += 1,
                }
            }
        }
        // without one, reading is sequential: stop at the first bad record
        Err(_) => {
            for s in reader.iter_shapes() {
                match s {
                    Ok(s) => shapes.push(s),
                    Err(_) => {
                        stats.skipped += 1;
                        break;
                    }
                }
            }
        }
    }
    Ok(shapes)
}

fn xy<P: HasXY>(p: &P) -> PointNe {
    [p.x(), p.y()]
}

fn rings_of<P: HasXY>(rings: &[PolygonRing<P>]) -> Option<Vec<crate::geom::Ring>> {
    clean_area(rings.iter().map(|r| {
        let outer = matches!(r, PolygonRing::Outer(_));
        (outer, r.points().iter().map(xy).collect())
    }))
}

fn lines_of<P: HasXY>(parts: &[Vec<P>]) -> Option<Geometry> {
    let lines = parts
        .iter()
        .map(|part| clean_line(part.iter().map(xy).collect()))
        .collect::<Option<Vec<_>>>()?;
    (!lines.is_empty()).then_some(Geometry::Lines(lines))
}

fn points_of<P: HasXY>(points: &[P]) -> Option<Geometry> {
    let pts: Vec<PointNe> = points.iter().map(xy).collect();
    (!pts.is_empty() && pts.iter().all(|p| p[0].is_finite() && p[1].is_finite()))
        .then_some(Geometry::Points(pts))
}

/// A shape as geometry in source `[x, y]`; `None` for a null or malformed shape.
fn shape_geometry(shape: Shape) -> Option<Geometry> {
    match shape {
        Shape::Polygon(p) => rings_of(p.rings()).map(Geometry::Area),
        Shape::PolygonM(p) => rings_of(p.rings()).map(Geometry::Area),
        Shape::PolygonZ(p) => rings_of(p.rings()).map(Geometry::Area),
        Shape::Polyline(l) => lines_of(l.parts()),
        Shape::PolylineM(l) => lines_of(l.parts()),
        Shape::PolylineZ(l) => lines_of(l.parts()),
        Shape::Point(p) => points_of(&[p]),
        Shape::PointM(p) => points_of(&[p]),
        Shape::PointZ(p) => points_of(&[p]),
        Shape::Multipoint(m) => points_of(m.points()),
        Shape::MultipointM(m) => points_of(m.points()),
        Shape::MultipointZ(m) => points_of(m.points()),
        Shape::NullShape | Shape::Multipatch(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_names() {
        assert_eq!(layer_kind("land"), Some(LayerKind::Land));
        assert_eq!(layer_kind("seabed5m"), Some(LayerKind::Seabed(5.0)));
        assert_eq!(layer_kind("seabed2.5m"), Some(LayerKind::Seabed(2.5)));
        assert_eq!(layer_kind("seabed"), None);
        assert_eq!(layer_kind("seabedxm"), None);
        assert_eq!(layer_kind("roads"), None);
    }
}
