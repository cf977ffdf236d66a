//! S-57 ENC cells and Kartverket file geodatabases through GDAL (cargo feature `gdal`).
//!
//! S-57: GDAL's S57 driver, opened with `UPDATES=APPLY` (the update files `.001`, `.002`, ...
//! beside the base cell are applied in order; DSID UPDN then names the last one), soundings as
//! 3D multipoints (depth in z). Classes and attributes per method.md section 8.
//!
//! FGDB: GDAL's OpenFileGDB driver on Kartverket's "Dybdedata" layers.

use std::path::Path;

use gdal::vector::{
    geometry_type_flatten, Feature, Geometry as GdalGeometry, LayerAccess, OGRwkbGeometryType,
};
use gdal::{Dataset, DatasetOptions, GdalOpenFlags};

use crate::chart::{
    clean_area, clean_line, ChartBuilder, ChartFeature, ChartFormat, Depth, FeatureClass, Geometry,
    LayerStats,
};
use crate::error::ChartLoadError;
use crate::geom::PointNe;
use crate::projection::SourceCrs;

/// How a layer's features get their depth.
#[derive(Debug, Clone, Copy)]
enum DepthRule {
    /// Always a hazard.
    Dry,
    /// A real attribute: the shallowest depth (missing: dry).
    Field(&'static str),
    /// S-57 VALSOU, else WATLEV: 3 (always under water) and 7 (floating) are not hazards.
    ValsouWatlev,
    /// S-57 SOUNDG: each point's z.
    PointZ,
}

struct LayerSpec {
    name: &'static str,
    class: FeatureClass,
    depth: DepthRule,
    required: bool,
}

const S57_LAYERS: &[LayerSpec] = &[
    LayerSpec {
        name: "LNDARE",
        class: FeatureClass::Land,
        depth: DepthRule::Dry,
        required: false,
    },
    LayerSpec {
        name: "UNSARE",
        class: FeatureClass::Unsurveyed,
        depth: DepthRule::Dry,
        required: false,
    },
    LayerSpec {
        name: "DEPARE",
        class: FeatureClass::DepthArea,
        depth: DepthRule::Field("DRVAL1"),
        required: false,
    },
    LayerSpec {
        name: "DRGARE",
        class: FeatureClass::DredgedArea,
        depth: DepthRule::Field("DRVAL1"),
        required: false,
    },
    LayerSpec {
        name: "SOUNDG",
        class: FeatureClass::Sounding,
        depth: DepthRule::PointZ,
        required: false,
    },
    LayerSpec {
        name: "OBSTRN",
        class: FeatureClass::Obstruction,
        depth: DepthRule::ValsouWatlev,
        required: false,
    },
    LayerSpec {
        name: "WRECKS",
        class: FeatureClass::Wreck,
        depth: DepthRule::ValsouWatlev,
        required: false,
    },
    LayerSpec {
        name: "UWTROC",
        class: FeatureClass::Rock,
        depth: DepthRule::ValsouWatlev,
        required: false,
    },
];

const FGDB_LAYERS: &[LayerSpec] = &[
    LayerSpec {
        name: "landareal",
        class: FeatureClass::Land,
        depth: DepthRule::Dry,
        required: true,
    },
    LayerSpec {
        name: "torrfall",
        class: FeatureClass::Shore,
        depth: DepthRule::Dry,
        required: false,
    },
    LayerSpec {
        name: "skjer",
        class: FeatureClass::Rock,
        depth: DepthRule::Dry,
        required: false,
    },
    LayerSpec {
        name: "ikkekartlagtsjomaltomr",
        class: FeatureClass::Unsurveyed,
        depth: DepthRule::Dry,
        required: false,
    },
    LayerSpec {
        name: "dybdeareal",
        class: FeatureClass::DepthArea,
        depth: DepthRule::Field("minimumsdybde"),
        required: true,
    },
    LayerSpec {
        name: "grunne",
        class: FeatureClass::Shoal,
        depth: DepthRule::Field("dybde"),
        required: false,
    },
    LayerSpec {
        name: "dybdepunkt",
        class: FeatureClass::Sounding,
        depth: DepthRule::Field("dybde"),
        required: false,
    },
];

fn gdal_err(path: &Path, layer: Option<&str>, e: gdal::errors::GdalError) -> ChartLoadError {
    ChartLoadError::Gdal {
        path: path.to_path_buf(),
        layer: layer.map(str::to_string),
        message: e.to_string(),
    }
}

/// Reads an S-57 base cell, with its updates when `apply_updates`.
pub(crate) fn load_s57(path: &Path, apply_updates: bool) -> Result<ChartBuilder, ChartLoadError> {
    let updates = if apply_updates {
        "UPDATES=APPLY"
    } else {
        "UPDATES=IGNORE"
    };
    let open_options = [
        updates,
        "SPLIT_MULTIPOINT=OFF",
        "ADD_SOUNDG_DEPTH=OFF",
        "RETURN_PRIMITIVES=OFF",
        "RETURN_LINKAGES=OFF",
    ];
    let ds = Dataset::open_ex(
        path,
        DatasetOptions {
            open_flags: GdalOpenFlags::GDAL_OF_VECTOR,
            allowed_drivers: Some(&["S57"]),
            open_options: Some(&open_options),
            sibling_files: None,
        },
    )
    .map_err(|e| gdal_err(path, None, e))?;
    let mut b = ChartBuilder::new(path, ChartFormat::S57);
    if let Ok(mut dsid) = ds.layer_by_name("DSID") {
        if let Some(f) = dsid.features().next() {
            let text = |name: &str| {
                f.field_index(name)
                    .ok()
                    .and_then(|i| f.field_as_string(i).ok().flatten())
            };
            b.metadata.edition = text("DSID_EDTN");
            b.metadata.update = text("DSID_UPDN");
            let duni = field_f64(&f, "DSPM_DUNI").ok().flatten().map(|d| d as i64);
            // ENCs give depths in metres (DUNI 1); a cell without the field is taken as metres
            if let Some(d) = duni.filter(|d| *d != 1) {
                return Err(ChartLoadError::UnsupportedDepthUnits {
                    path: path.to_path_buf(),
                    duni: d,
                });
            }
        }
    }
    read_layers(&ds, path, S57_LAYERS, &mut b, SourceCrs::Geographic)?;
    Ok(b)
}

/// Reads a Kartverket "Dybdedata" file geodatabase.
pub(crate) fn load_fgdb(path: &Path) -> Result<ChartBuilder, ChartLoadError> {
    let ds = Dataset::open_ex(
        path,
        DatasetOptions {
            open_flags: GdalOpenFlags::GDAL_OF_VECTOR,
            allowed_drivers: Some(&["OpenFileGDB"]),
            open_options: None,
            sibling_files: None,
        },
    )
    .map_err(|e| gdal_err(path, None, e))?;
    let mut b = ChartBuilder::new(path, ChartFormat::FileGdb);
    read_layers(&ds, path, FGDB_LAYERS, &mut b, SourceCrs::Geographic)?;
    Ok(b)
}

fn layer_crs(
    layer: &gdal::vector::Layer<'_>,
    path: &Path,
    name: &str,
    default: SourceCrs,
) -> Result<SourceCrs, ChartLoadError> {
    let Some(srs) = layer.spatial_ref() else {
        return Ok(default);
    };
    if srs.is_geographic() {
        return Ok(SourceCrs::Geographic);
    }
    let code = srs.auth_code().ok().and_then(|c| u32::try_from(c).ok());
    code.and_then(SourceCrs::from_epsg)
        .or_else(|| srs.to_wkt().ok().and_then(|w| SourceCrs::from_wkt(&w)))
        .ok_or_else(|| ChartLoadError::UnsupportedCrs {
            path: path.to_path_buf(),
            layer: name.to_string(),
            crs: srs
                .to_wkt()
                .map(|w| w.chars().take(120).collect())
                .unwrap_or_else(|_| "unknown".into()),
        })
}

fn read_layers(
    ds: &Dataset,
    path: &Path,
    specs: &[LayerSpec],
    b: &mut ChartBuilder,
    default_crs: SourceCrs,
) -> Result<(), ChartLoadError> {
    for spec in specs {
        let mut layer = match ds.layer_by_name(spec.name) {
            Ok(l) => l,
            Err(_) if !spec.required => continue,
            Err(_) => {
                return Err(ChartLoadError::MissingLayer {
                    path: path.to_path_buf(),
                    layer: spec.name.to_string(),
                })
            }
        };
        let crs = layer_crs(&layer, path, spec.name, default_crs)?;
        b.set_crs(spec.name, crs)?;
        let mut stats = LayerStats::new(spec.name);
        let mut parts = Parts::default();
        for f in layer.features() {
            let before = b.features.len();
            if read_feature(&f, spec, &mut parts, &mut b.features) {
                stats.features += 1;
                stats.parts += b.features[before..]
                    .iter()
                    .map(|f| match &f.geometry {
                        Geometry::Area(r) => r.iter().filter(|r| r.outer).count(),
                        Geometry::Lines(l) => l.len(),
                        Geometry::Points(p) => p.len(),
                    })
                    .sum::<usize>();
            } else {
                b.features.truncate(before);
                stats.skipped += 1;
            }
        }
        b.layers.push(stats);
    }
    Ok(())
}

/// A GDAL geometry taken apart, reused across features.
#[derive(Default)]
struct Parts {
    rings: Vec<(bool, Vec<PointNe>)>,
    lines: Vec<Vec<PointNe>>,
    points: Vec<(PointNe, f64)>,
    scratch: Vec<(f64, f64, f64)>,
}

impl Parts {
    fn clear(&mut self) {
        self.rings.clear();
        self.lines.clear();
        self.points.clear();
    }

    /// False for a geometry type this crate does not read (curves, surfaces, ...).
    fn collect(&mut self, g: &GdalGeometry) -> bool {
        let t = geometry_type_flatten(g.geometry_type());
        match t {
            OGRwkbGeometryType::wkbPoint => {
                if g.point_count() == 0 {
                    return true; // an empty point: nothing
                }
                let (x, y, z) = g.get_point(0);
                self.points.push(([x, y], z));
            }
            OGRwkbGeometryType::wkbLineString | OGRwkbGeometryType::wkbLinearRing => {
                let line = self.coords(g);
                self.lines.push(line);
            }
            OGRwkbGeometryType::wkbPolygon => {
                for i in 0..g.geometry_count() {
                    let ring = self.coords(&g.get_geometry(i));
                    self.rings.push((i == 0, ring));
                }
            }
            OGRwkbGeometryType::wkbMultiPoint
            | OGRwkbGeometryType::wkbMultiLineString
            | OGRwkbGeometryType::wkbMultiPolygon
            | OGRwkbGeometryType::wkbGeometryCollection => {
                for i in 0..g.geometry_count() {
                    if !self.collect(&g.get_geometry(i)) {
                        return false;
                    }
                }
            }
            _ => return false,
        }
        true
    }

    fn coords(&mut self, g: &GdalGeometry) -> Vec<PointNe> {
        self.scratch.clear();
        g.get_points(&mut self.scratch);
        self.scratch.iter().map(|&(x, y, _)| [x, y]).collect()
    }
}

/// A numeric attribute: `Ok(None)` when the layer lacks it or the feature leaves it unset,
/// `Err` when it does not parse. Read as text on purpose: GDAL's numeric getters give 0 for an
/// unset field (the S-57 driver leaves absent attributes unset, not null), and 0 m would turn
/// every obstruction without VALSOU into a drying one.
fn field_f64(f: &Feature<'_>, name: &str) -> Result<Option<f64>, ()> {
    let Ok(i) = f.field_index(name) else {
        return Ok(None);
    };
    match f.field_as_string(i) {
        Ok(Some(s)) if !s.trim().is_empty() => s.trim().parse().map(Some).map_err(|_| ()),
        Ok(_) => Ok(None),
        Err(_) => Err(()),
    }
}

/// Reads one feature into `out`; false when it is malformed (nothing usable, a bad value).
fn read_feature(
    f: &Feature<'_>,
    spec: &LayerSpec,
    parts: &mut Parts,
    out: &mut Vec<ChartFeature>,
) -> bool {
    let Some(g) = f.geometry() else {
        return false;
    };
    parts.clear();
    if !parts.collect(g) {
        return false;
    }
    let depth = match spec.depth {
        DepthRule::Dry | DepthRule::PointZ => Depth::Dry,
        DepthRule::Field(name) => match field_f64(f, name) {
            Ok(Some(d)) if d.is_finite() => Depth::Metres(d),
            Ok(Some(_)) | Err(()) => return false,
            Ok(None) => Depth::Dry, // no depth where one belongs: assume the worst
        },
        DepthRule::ValsouWatlev => match field_f64(f, "VALSOU") {
            Ok(Some(d)) if d.is_finite() => Depth::Metres(d),
            Ok(Some(_)) | Err(()) => return false,
            Ok(None) => {
                // WATLEV 3: always under water, 7: floating; 1, 2, 4, 5, 6 or unknown: dry
                match field_f64(f, "WATLEV") {
                    Ok(Some(w)) if w == 3.0 || w == 7.0 => Depth::Submerged,
                    _ => Depth::Dry,
                }
            }
        },
    };
    let mut any = false;
    if !parts.rings.is_empty() {
        let Some(rings) = clean_area(parts.rings.drain(..)) else {
            return false;
        };
        out.push(ChartFeature {
            class: spec.class,
            geometry: Geometry::Area(rings),
            depth,
        });
        any = true;
    }
    if !parts.lines.is_empty() {
        let Some(lines) = parts
            .lines
            .drain(..)
            .map(clean_line)
            .collect::<Option<Vec<_>>>()
        else {
            return false;
        };
        out.push(ChartFeature {
            class: spec.class,
            geometry: Geometry::Lines(lines),
            depth,
        });
        any = true;
    }
    if !parts.points.is_empty() {
        if parts
            .points
            .iter()
            .any(|(p, z)| !(p[0].is_finite() && p[1].is_finite() && z.is_finite()))
        {
            return false;
        }
        if matches!(spec.depth, DepthRule::PointZ) {
            // each sounding has its own depth
            out.extend(parts.points.iter().map(|&(p, z)| ChartFeature {
                class: spec.class,
                geometry: Geometry::Points(vec![p]),
                depth: Depth::Metres(z),
            }));
        } else {
            out.push(ChartFeature {
                class: spec.class,
                geometry: Geometry::Points(parts.points.iter().map(|(p, _)| *p).collect()),
                depth,
            });
        }
        any = true;
    }
    any
}
