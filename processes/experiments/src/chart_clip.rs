//! Clipping a chart in seacharts' layout (a folder of `land`, `shore` and `seabedNm` shapefiles)
//! to a box, as `fairway-chart-clip` does to ship the part of a real chart the scenarios use.
//!
//! Every ring of every layer is clipped to the box (Sutherland-Hodgman against each of its four
//! sides: for rings filled even-odd, clipping each ring on its own clips the filled area), rings
//! left without area are dropped, and each layer is written back in the source's layout
//! (`NAME/NAME.{shp,shx,dbf}` with the source's `.prj` and `.cpg`), one polygon per layer with
//! seacharts' `depth` attribute. The box becomes the clipped chart's frame, and `fairway_charts`
//! never counts frame edges as hazard boundary (the source export is itself clipped to a
//! rectangle), so a query inside the box whose answer lies inside the box answers as on the full
//! chart: the closest grounding point wherever it is nearer than the box edge, the k closest
//! within a radius that stays inside the box, and "aground" everywhere inside.
//!
//! The box is the bounding box of the scenarios' starts and waypoints (own ship and targets)
//! plus a margin, rounded out to whole [`ROUND_M`] and cut to the chart's own frame. Output is
//! byte-for-byte reproducible: `clip.json` records the source, the box, the margin and the
//! scenarios, and the test `tests/chart_clip.rs` clips again and compares.

use std::path::{Path, PathBuf};

use fairway_charts::{Bounds, Chart, ChartFormat, ChartOptions, FeatureClass, Geometry, PointNe};
use fairway_scenario::Scenario;
use serde::Serialize;
use shapefile::dbase::{FieldName, FieldValue, Record, TableWriterBuilder};
use shapefile::{Point, Polygon, PolygonRing};

/// The margin of the shipped chart around its scenarios' paths \[m\]: twice the default
/// `[tracking] grounding_radius_m` (1000 m), so the boat can leave its path's box by 1 km
/// before a lookup reaches the box edge.
pub const DEFAULT_MARGIN_M: f64 = 2000.0;

/// The box is rounded out to multiples of this \[m\] (the source export's own grid is 50 m).
pub const ROUND_M: f64 = 100.0;

/// Clipping failed.
#[derive(Debug, thiserror::Error)]
pub enum ClipError {
    /// The source chart could not be read.
    #[error(transparent)]
    Chart(#[from] fairway_charts::ChartLoadError),
    /// A scenario file could not be read or parsed.
    #[error(transparent)]
    Scenario(#[from] fairway_scenario::ScenarioError),
    /// The source is not in seacharts' layout.
    #[error("{}: a chart in seacharts' layout (land, shore, seabedNm shapefiles) is needed, found {format:?}", path.display())]
    NotSeacharts {
        /// The source.
        path: PathBuf,
        /// What it is.
        format: ChartFormat,
    },
    /// A feature that is not an area (seacharts' layers are all areas).
    #[error("{}: layer {layer}: only areas can be clipped", path.display())]
    NotAnArea {
        /// The source.
        path: PathBuf,
        /// The layer.
        layer: String,
    },
    /// Bad arguments: no scenario, a margin below a scenario's lookup radius, a box outside the
    /// chart.
    #[error("{0}")]
    Invalid(String),
    /// Reading or writing a file failed.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> ClipError {
    ClipError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The bounding box of `scenarios`' starts and waypoints (own ship and targets) grown by
/// `margin_m` and rounded out to multiples of [`ROUND_M`].
///
/// # Errors
/// A scenario that cannot be read or parsed, no scenario, or a margin not above a scenario's
/// `[tracking] grounding_radius_m`.
pub fn scenario_box(scenarios: &[PathBuf], margin_m: f64) -> Result<Bounds, ClipError> {
    if scenarios.is_empty() {
        return Err(ClipError::Invalid("no scenario given".into()));
    }
    let mut b = Bounds::EMPTY;
    for file in scenarios {
        let text = std::fs::read_to_string(file).map_err(|e| io_err(file, e))?;
        let s = Scenario::parse(&text, file)?;
        if margin_m.is_nan() || margin_m <= s.tracking.grounding_radius_m {
            return Err(ClipError::Invalid(format!(
                "margin {margin_m} m: must exceed {}'s grounding lookup radius ({} m)",
                file.display(),
                s.tracking.grounding_radius_m
            )));
        }
        b.extend([s.own_ship.start.north_m, s.own_ship.start.east_m]);
        for t in &s.targets {
            if let Some(st) = &t.start {
                b.extend([st.north_m, st.east_m]);
            }
            t.waypoints
                .iter()
                .for_each(|w| b.extend([w.north_m, w.east_m]));
        }
        s.own_ship
            .waypoints
            .iter()
            .for_each(|w| b.extend([w.north_m, w.east_m]));
    }
    let down = |v: f64| ((v - margin_m) / ROUND_M).floor() * ROUND_M;
    let up = |v: f64| ((v + margin_m) / ROUND_M).ceil() * ROUND_M;
    Ok(Bounds {
        min_north_m: down(b.min_north_m),
        max_north_m: up(b.max_north_m),
        min_east_m: down(b.min_east_m),
        max_east_m: up(b.max_east_m),
    })
}

/// What one layer kept.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayerClip {
    /// The layer's name (`land`, `seabed5m`, ...).
    pub name: String,
    /// Rings in the source.
    pub rings_in: usize,
    /// Rings kept.
    pub rings_out: usize,
    /// Vertices kept.
    pub vertices_out: usize,
}

/// What [`clip_seacharts`] did; written as `clip.json` beside the layers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClipReport {
    /// The source folder's name.
    pub source: String,
    /// The box asked for \[m, the source's metric frame\].
    pub requested: Bounds,
    /// The box written: the requested one cut to the source's frame.
    pub clipped: Bounds,
    /// The margin used \[m\] (when the box came from scenarios).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_m: Option<f64>,
    /// The scenarios' file names (when the box came from scenarios).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<String>,
    /// Per layer, sorted by name.
    pub layers: Vec<LayerClip>,
}

/// The overlap of two boxes, `None` when it has no area.
pub fn intersection(a: &Bounds, b: &Bounds) -> Option<Bounds> {
    let o = Bounds {
        min_north_m: a.min_north_m.max(b.min_north_m),
        max_north_m: a.max_north_m.min(b.max_north_m),
        min_east_m: a.min_east_m.max(b.min_east_m),
        max_east_m: a.max_east_m.min(b.max_east_m),
    };
    (o.min_north_m < o.max_north_m && o.min_east_m < o.max_east_m).then_some(o)
}

/// One side of the box: the half plane `sign * (p[axis] - value) >= 0`.
#[derive(Clone, Copy)]
struct Side {
    axis: usize,
    value: f64,
    sign: f64,
}

impl Side {
    fn inside(&self, p: PointNe) -> bool {
        self.sign * (p[self.axis] - self.value) >= 0.0
    }

    /// Where `a -> b` crosses the side; the same point whichever way the edge runs (rings that
    /// share an edge must get the same vertex, or the shared edge would no longer match).
    fn crossing(&self, a: PointNe, b: PointNe) -> PointNe {
        let (a, b) = if (a[0], a[1]) <= (b[0], b[1]) {
            (a, b)
        } else {
            (b, a)
        };
        let t = (self.value - a[self.axis]) / (b[self.axis] - a[self.axis]);
        let other = 1 - self.axis;
        let mut p = [0.0; 2];
        p[self.axis] = self.value;
        p[other] = a[other] + t * (b[other] - a[other]);
        p
    }
}

/// `ring` (closing point not repeated) clipped to `bounds`; empty when nothing with area is left.
pub fn clip_ring(ring: &[PointNe], bounds: &Bounds) -> Vec<PointNe> {
    let sides = [
        Side {
            axis: 0,
            value: bounds.min_north_m,
            sign: 1.0,
        },
        Side {
            axis: 0,
            value: bounds.max_north_m,
            sign: -1.0,
        },
        Side {
            axis: 1,
            value: bounds.min_east_m,
            sign: 1.0,
        },
        Side {
            axis: 1,
            value: bounds.max_east_m,
            sign: -1.0,
        },
    ];
    let mut pts = ring.to_vec();
    for side in sides {
        let Some(&last) = pts.last() else { break };
        let mut out = Vec::with_capacity(pts.len() + 4);
        let mut prev = last;
        for &p in &pts {
            match (side.inside(prev), side.inside(p)) {
                (true, true) => out.push(p),
                (true, false) => out.push(side.crossing(prev, p)),
                (false, true) => {
                    out.push(side.crossing(prev, p));
                    out.push(p);
                }
                (false, false) => {}
            }
            prev = p;
        }
        out.dedup();
        while out.len() > 1 && out.first() == out.last() {
            out.pop();
        }
        pts = out;
    }
    if pts.len() < 3 || fairway_charts::geom::signed_area_m2(&pts) == 0.0 {
        return Vec::new();
    }
    pts
}

/// One layer clipped: its rings as `(outer, points)`.
struct ClippedLayer {
    name: String,
    /// seacharts' `depth` attribute (0 for land and shore).
    depth_m: f64,
    rings: Vec<(bool, Vec<PointNe>)>,
    rings_in: usize,
}

/// Where the source keeps layer `name`: `NAME/NAME.shp` or `NAME.shp`.
fn source_shp(src: &Path, name: &str) -> PathBuf {
    let nested = src.join(name).join(format!("{name}.shp"));
    if nested.is_file() {
        nested
    } else {
        src.join(format!("{name}.shp"))
    }
}

/// Writes one layer as `out/NAME/NAME.{shp,shx,dbf}` plus the source's `.prj` and `.cpg`.
fn write_layer(
    src: &Path,
    out: &Path,
    name: &str,
    depth_m: f64,
    rings: &[(bool, Vec<PointNe>)],
) -> Result<(), ClipError> {
    let dir = out.join(name);
    std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
    let shp = dir.join(format!("{name}.shp"));
    let source = source_shp(src, name);
    for ext in ["prj", "cpg"] {
        let from = source.with_extension(ext);
        if from.is_file() {
            let to = shp.with_extension(ext);
            std::fs::copy(&from, &to).map_err(|e| io_err(&to, e))?;
        }
    }
    let field = FieldName::try_from("depth").map_err(|e| io_err(&shp, format!("{e:?}")))?;
    let table = TableWriterBuilder::new().add_numeric_field(field, 18, 0);
    let mut writer = shapefile::Writer::from_path(&shp, table).map_err(|e| io_err(&shp, e))?;
    let mut record = Record::default();
    record.insert("depth".to_string(), FieldValue::Numeric(Some(depth_m)));
    let to_ring = |(outer, pts): &(bool, Vec<PointNe>)| {
        // shapefile points are [x = east, y = north]
        let pts: Vec<Point> = pts.iter().map(|p| Point::new(p[1], p[0])).collect();
        if *outer {
            PolygonRing::Outer(pts)
        } else {
            PolygonRing::Inner(pts)
        }
    };
    let polygon = Polygon::with_rings(rings.iter().map(to_ring).collect());
    writer
        .write_shape_and_record(&polygon, &record)
        .map_err(|e| io_err(&shp, e))?;
    drop(writer);
    stamp_source_date(&source.with_extension("dbf"), &shp.with_extension("dbf"))
}

/// A dBase header holds the date of its last update (bytes 1-3: years since 1900, month, day),
/// which the writer sets to today. The clip takes the source's date instead (1980-01-01 when the
/// source has no table), so the same source and box give the same bytes on any day.
fn stamp_source_date(source_dbf: &Path, out_dbf: &Path) -> Result<(), ClipError> {
    use std::io::{Read, Seek, SeekFrom, Write};
    let mut date = [80u8, 1, 1];
    if let Ok(mut f) = std::fs::File::open(source_dbf) {
        let mut head = [0u8; 4];
        if f.read_exact(&mut head).is_ok() {
            date.copy_from_slice(&head[1..4]);
        }
    }
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(out_dbf)
        .map_err(|e| io_err(out_dbf, e))?;
    f.seek(SeekFrom::Start(1))
        .and_then(|_| f.write_all(&date))
        .map_err(|e| io_err(out_dbf, e))
}

/// Clips the seacharts chart at `src` to `bounds` (in the chart's own metric frame) and writes
/// it to `out` in the same layout.
///
/// # Errors
/// [`ClipError`]: a source that is not a readable seacharts chart, a box that misses it, or a
/// file that cannot be written.
pub fn clip_seacharts(src: &Path, out: &Path, bounds: Bounds) -> Result<ClipReport, ClipError> {
    let chart = Chart::load(src, &ChartOptions::default())?;
    if chart.format() != ChartFormat::Seacharts {
        return Err(ClipError::NotSeacharts {
            path: src.to_path_buf(),
            format: chart.format(),
        });
    }
    let frame = chart.bounds();
    let clipped = intersection(&bounds, &frame).ok_or_else(|| {
        ClipError::Invalid(format!(
            "the box {bounds:?} misses the chart's frame {frame:?}"
        ))
    })?;
    let mut layers: Vec<ClippedLayer> = Vec::new();
    for (class, name) in [(FeatureClass::Land, "land"), (FeatureClass::Shore, "shore")] {
        if chart.layer(name).is_none() {
            continue;
        }
        let mut rings = Vec::new();
        let mut rings_in = 0;
        for f in chart.features().iter().filter(|f| f.class == class) {
            let Geometry::Area(area) = &f.geometry else {
                return Err(ClipError::NotAnArea {
                    path: src.to_path_buf(),
                    layer: name.into(),
                });
            };
            rings_in += area.len();
            for r in area {
                let pts = clip_ring(&r.points, &clipped);
                if !pts.is_empty() {
                    rings.push((r.outer, pts));
                }
            }
        }
        layers.push(ClippedLayer {
            name: name.to_string(),
            depth_m: 0.0,
            rings,
            rings_in,
        });
    }
    for l in chart.depth_layers() {
        let rings = l
            .rings
            .iter()
            .filter_map(|r| {
                let pts = clip_ring(&r.points, &clipped);
                (!pts.is_empty()).then_some((r.outer, pts))
            })
            .collect();
        layers.push(ClippedLayer {
            name: l.name.clone(),
            depth_m: l.depth_m,
            rings,
            rings_in: l.rings.len(),
        });
    }
    layers.sort_by(|a, b| a.name.cmp(&b.name));
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let mut report = Vec::new();
    for l in &layers {
        // A layer with nothing in the box is left out: for the depths it would be the safe
        // water of, no layer at all means the same (all of the frame is hazard).
        if !l.rings.is_empty() {
            write_layer(src, out, &l.name, l.depth_m, &l.rings)?;
        }
        report.push(LayerClip {
            name: l.name.clone(),
            rings_in: l.rings_in,
            rings_out: l.rings.len(),
            vertices_out: l.rings.iter().map(|r| r.1.len()).sum(),
        });
    }
    Ok(ClipReport {
        source: src
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        requested: bounds,
        clipped,
        margin_m: None,
        scenarios: Vec::new(),
        layers: report,
    })
}

/// The file names of `paths`, sorted (as `clip.json` records the scenarios).
pub fn file_names(paths: &[PathBuf]) -> Vec<String> {
    let mut names: Vec<String> = paths
        .iter()
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    names.sort();
    names
}

/// Writes `report` as `out/clip.json`.
///
/// # Errors
/// [`ClipError::Io`].
pub fn write_report(out: &Path, report: &ClipReport) -> Result<(), ClipError> {
    let path = out.join("clip.json");
    let text = serde_json::to_string_pretty(report).map_err(|e| io_err(&path, e))? + "\n";
    std::fs::write(&path, text).map_err(|e| io_err(&path, e))
}
