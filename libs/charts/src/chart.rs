//! A chart as read: features with their depths in a local metric NED frame.

use std::path::{Path, PathBuf};

use crate::error::ChartLoadError;
use crate::geom::{rings_area_m2, Bounds, PointNe, Ring};
use crate::hazards::Hazards;
use crate::options::ChartOptions;
use crate::projection::{ChartFrame, SourceCrs, UtmZone};

/// What a feature is, whatever the source called it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureClass {
    /// Land (S-57 LNDARE, Kartverket `landareal`, seacharts `land`).
    Land,
    /// Shore: land plus the drying foreshore (seacharts `shore`, Kartverket `torrfall`).
    Shore,
    /// Unsurveyed water (S-57 UNSARE, Kartverket `ikkekartlagtsjomaltomr`).
    Unsurveyed,
    /// A depth area; its depth is the shallowest depth in it (S-57 DEPARE DRVAL1, Kartverket
    /// `dybdeareal` `minimumsdybde`).
    DepthArea,
    /// A dredged area (S-57 DRGARE DRVAL1).
    DredgedArea,
    /// A sounding (S-57 SOUNDG, Kartverket `dybdepunkt`).
    Sounding,
    /// A shoal's least depth (Kartverket `grunne`).
    Shoal,
    /// An obstruction (S-57 OBSTRN).
    Obstruction,
    /// A wreck (S-57 WRECKS).
    Wreck,
    /// A rock (S-57 UWTROC, Kartverket `skjer`).
    Rock,
    /// Water shallower than the safety depth, made when hazards are built from depth layers
    /// (seacharts `seabedNm`): the chart frame minus the chosen layer.
    ShallowWater,
}

/// A feature's depth below the sounding datum, as far as grounding goes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Depth {
    /// Always a hazard: land, drying, unsurveyed, or a depth that is not known for something
    /// that may be above water.
    Dry,
    /// Metres below the datum (negative: dries by that much). A hazard when shallower than the
    /// safety depth.
    Metres(f64),
    /// Always under water at an unknown depth (S-57 WATLEV 3 or 7 without VALSOU): not a hazard
    /// by method.md section 8.
    Submerged,
}

impl Depth {
    /// Whether a vessel needing `safety_depth_m` of water grounds here.
    pub fn is_hazard(&self, safety_depth_m: f64) -> bool {
        match *self {
            Depth::Dry => true,
            Depth::Metres(d) => d < safety_depth_m,
            Depth::Submerged => false,
        }
    }
}

/// A feature's shape, in the chart's NED frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// An area: rings filled even-odd (outer boundaries and holes).
    Area(Vec<Ring>),
    /// One or more lines (e.g. a line obstruction), each at least two points.
    Lines(Vec<Vec<PointNe>>),
    /// One or more points with the same depth.
    Points(Vec<PointNe>),
}

/// One chart feature.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartFeature {
    /// What it is.
    pub class: FeatureClass,
    /// Its shape.
    pub geometry: Geometry,
    /// Its depth for grounding.
    pub depth: Depth,
}

/// A depth layer of the seacharts layout: the area where the water is at least `depth_m` deep.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthLayer {
    /// The layer's name, e.g. `seabed5m`.
    pub name: String,
    /// Minimum depth of the water inside \[m\].
    pub depth_m: f64,
    /// The area, rings filled even-odd.
    pub rings: Vec<Ring>,
}

/// What one source layer gave.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct LayerStats {
    /// The layer's name in the source (`land`, `DEPARE`, `dybdeareal`, ...).
    pub name: String,
    /// Features read and kept.
    pub features: usize,
    /// Parts in them: polygons (outer rings) of areas, lines, points.
    pub parts: usize,
    /// Malformed features skipped (no geometry, non-finite coordinates, degenerate rings only,
    /// an unusable attribute).
    pub skipped: usize,
}

impl LayerStats {
    pub(crate) fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            features: 0,
            parts: 0,
            skipped: 0,
        }
    }
}

/// The format a chart was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ChartFormat {
    /// seacharts' export: a folder of `land`, `shore`, `seabedNm` shapefiles.
    Seacharts,
    /// GeoJSON FeatureCollection (schema in the crate docs).
    GeoJson,
    /// An IHO S-57 ENC cell (`.000` plus updates), through GDAL.
    S57,
    /// A Kartverket "Dybdedata" file geodatabase (`.gdb`), through GDAL.
    FileGdb,
}

impl ChartFormat {
    /// The format [`Chart::load`] reads `path` as: a `.gdb` folder, a folder with seacharts
    /// layers, a `.geojson`/`.json` file or a `.000` file; `None` for anything else (or nothing
    /// at `path`). Looks at names only, reads no data.
    pub fn detect(path: &Path) -> Option<ChartFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        if path.is_dir() {
            if ext == "gdb" {
                Some(ChartFormat::FileGdb)
            } else {
                crate::seacharts::is_seacharts_dir(path).then_some(ChartFormat::Seacharts)
            }
        } else if !path.is_file() {
            None
        } else if ext == "geojson" || ext == "json" {
            Some(ChartFormat::GeoJson)
        } else if ext == "000" {
            Some(ChartFormat::S57)
        } else {
            None
        }
    }

    /// Whether this build reads the format: S-57 and file geodatabases need the `gdal` feature
    /// (which the scripts turn on when they find GDAL).
    pub fn readable(self) -> bool {
        match self {
            ChartFormat::Seacharts | ChartFormat::GeoJson => true,
            ChartFormat::S57 | ChartFormat::FileGdb => cfg!(feature = "gdal"),
        }
    }

    /// A name for messages: `seacharts shapefiles`, `GeoJSON`, `S-57`, `file geodatabase`.
    pub fn name(self) -> &'static str {
        match self {
            ChartFormat::Seacharts => "seacharts shapefiles",
            ChartFormat::GeoJson => "GeoJSON",
            ChartFormat::S57 => "S-57",
            ChartFormat::FileGdb => "file geodatabase",
        }
    }
}

/// Source facts that are not features: edition and update of an S-57 cell.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct ChartMetadata {
    /// S-57 DSID EDTN (edition number).
    pub edition: Option<String>,
    /// S-57 DSID UPDN: the last update applied ("0" for a base cell read without updates).
    pub update: Option<String>,
}

/// A chart: its features in a local metric NED frame (x = North, y = East, metres), ready to
/// give grounding hazards for a safety depth.
#[derive(Debug, Clone)]
pub struct Chart {
    pub(crate) path: PathBuf,
    pub(crate) format: ChartFormat,
    pub(crate) frame: ChartFrame,
    pub(crate) bounds: Bounds,
    pub(crate) options: ChartOptions,
    pub(crate) features: Vec<ChartFeature>,
    pub(crate) depth_layers: Vec<DepthLayer>,
    pub(crate) layers: Vec<LayerStats>,
    pub(crate) metadata: ChartMetadata,
}

impl Chart {
    /// Reads the chart at `path`, detecting the format: a folder with `land`/`shore`/`seabedNm`
    /// shapefiles (seacharts), a `.geojson`/`.json` file, an S-57 `.000` cell or a `.gdb`
    /// folder (the last two need the `gdal` feature). WGS84 charts are projected to UTM
    /// ([`ChartOptions::utm_zone`], default the zone of the chart's centre).
    ///
    /// ## Errors
    /// [`ChartLoadError`]: options out of range, nothing at `path`, an unknown format, a file or
    /// layer that cannot be read (named), an unsupported coordinate system, or no usable
    /// feature at all. A malformed feature is no error: it is counted in
    /// [`LayerStats::skipped`] and left out.
    pub fn load(path: impl AsRef<Path>, options: &ChartOptions) -> Result<Chart, ChartLoadError> {
        options.validate()?;
        let path = path.as_ref();
        if !path.exists() {
            return Err(ChartLoadError::NotFound {
                path: path.to_path_buf(),
            });
        }
        let builder = match ChartFormat::detect(path) {
            Some(ChartFormat::FileGdb) => load_fgdb(path, options)?,
            Some(ChartFormat::Seacharts) => crate::seacharts::load(path)?,
            Some(ChartFormat::GeoJson) => {
                let text = std::fs::read_to_string(path).map_err(|source| ChartLoadError::Io {
                    path: path.to_path_buf(),
                    source,
                })?;
                crate::geojson::parse(path, &text)?
            }
            Some(ChartFormat::S57) => load_s57(path, options)?,
            None => {
                return Err(ChartLoadError::UnknownFormat {
                    path: path.to_path_buf(),
                })
            }
        };
        builder.finish(options)
    }

    /// Reads a GeoJSON chart from text; `name` stands for the file in errors.
    ///
    /// ## Errors
    /// As [`Chart::load`].
    pub fn from_geojson_str(
        text: &str,
        name: impl AsRef<Path>,
        options: &ChartOptions,
    ) -> Result<Chart, ChartLoadError> {
        options.validate()?;
        crate::geojson::parse(name.as_ref(), text)?.finish(options)
    }

    /// Where the chart was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The format it was read in.
    pub fn format(&self) -> ChartFormat {
        self.format
    }

    /// The plane its NED coordinates are in.
    pub fn frame(&self) -> ChartFrame {
        self.frame
    }

    /// The box holding every feature, NED metres.
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// The options it was read with.
    pub fn options(&self) -> &ChartOptions {
        &self.options
    }

    /// Per source layer: features kept, parts, malformed features skipped.
    pub fn layers(&self) -> &[LayerStats] {
        &self.layers
    }

    /// One layer's stats by its source name.
    pub fn layer(&self, name: &str) -> Option<&LayerStats> {
        self.layers.iter().find(|l| l.name == name)
    }

    /// Malformed features skipped over all layers.
    pub fn skipped_features(&self) -> usize {
        self.layers.iter().map(|l| l.skipped).sum()
    }

    /// The features (everything but seacharts depth layers).
    pub fn features(&self) -> &[ChartFeature] {
        &self.features
    }

    /// The seacharts depth layers, shallowest first (empty for other formats).
    pub fn depth_layers(&self) -> &[DepthLayer] {
        &self.depth_layers
    }

    /// Edition and update of an S-57 cell.
    pub fn metadata(&self) -> &ChartMetadata {
        &self.metadata
    }

    /// Summed area of the features of one class \[m^2\] (overlaps count twice).
    pub fn area_m2(&self, class: FeatureClass) -> f64 {
        self.features
            .iter()
            .filter(|f| f.class == class)
            .map(|f| match &f.geometry {
                Geometry::Area(rings) => rings_area_m2(rings),
                _ => 0.0,
            })
            .sum()
    }

    /// The grounding hazards at the options' safety depth (draft + under-keel clearance).
    pub fn hazards(&self) -> Hazards {
        self.hazards_at(self.options.safety_depth_m())
    }

    /// The grounding hazards for a vessel needing `safety_depth_m` of water (method.md
    /// section 8): land, shore, unsurveyed areas; depth and dredged areas, soundings, shoals,
    /// obstructions, wrecks and rocks shallower than `safety_depth_m` (or of unknown depth and
    /// not always under water). With seacharts depth layers, the shallowest layer at least
    /// `safety_depth_m` deep is the safe water, and everything else inside the chart frame is
    /// hazard ([`FeatureClass::ShallowWater`]); deeper than the deepest layer, all of it is.
    /// A NaN safety depth counts as infinitely deep.
    pub fn hazards_at(&self, safety_depth_m: f64) -> Hazards {
        // an unusable depth errs on the side of more hazard
        let safety_depth_m = if safety_depth_m.is_nan() {
            f64::INFINITY
        } else {
            safety_depth_m
        };
        let mut areas: Vec<(FeatureClass, Vec<Ring>)> = Vec::new();
        let mut lines = Vec::new();
        let mut points = Vec::new();
        let frame = (!self.depth_layers.is_empty()).then_some(self.bounds);
        if let Some(frame) = frame {
            let mut rings = vec![Ring {
                points: frame.ring(),
                outer: true,
            }];
            if let Some(safe) = self
                .depth_layers
                .iter()
                .find(|l| l.depth_m >= safety_depth_m)
            {
                // frame minus safe water: the safe area's outer rings become holes, and its
                // holes (islands) become outer rings; even-odd filling does the rest
                rings.extend(safe.rings.iter().map(|r| Ring {
                    points: r.points.clone(),
                    outer: !r.outer,
                }));
            }
            areas.push((FeatureClass::ShallowWater, rings));
        }
        for f in &self.features {
            if !f.depth.is_hazard(safety_depth_m) {
                continue;
            }
            match &f.geometry {
                Geometry::Area(rings) => areas.push((f.class, rings.clone())),
                Geometry::Lines(ls) => lines.extend(ls.iter().map(|l| (f.class, l.clone()))),
                Geometry::Points(pts) => points.extend(pts.iter().map(|&p| (f.class, p))),
            }
        }
        Hazards::build(safety_depth_m, areas, lines, points, frame)
    }
}

#[cfg(feature = "gdal")]
fn load_fgdb(path: &Path, _options: &ChartOptions) -> Result<ChartBuilder, ChartLoadError> {
    crate::gdal_source::load_fgdb(path)
}

#[cfg(not(feature = "gdal"))]
fn load_fgdb(path: &Path, _options: &ChartOptions) -> Result<ChartBuilder, ChartLoadError> {
    Err(ChartLoadError::FeatureDisabled {
        path: path.to_path_buf(),
        format: "a file geodatabase",
        feature: "gdal",
    })
}

#[cfg(feature = "gdal")]
fn load_s57(path: &Path, options: &ChartOptions) -> Result<ChartBuilder, ChartLoadError> {
    crate::gdal_source::load_s57(path, options.apply_updates)
}

#[cfg(not(feature = "gdal"))]
fn load_s57(path: &Path, _options: &ChartOptions) -> Result<ChartBuilder, ChartLoadError> {
    Err(ChartLoadError::FeatureDisabled {
        path: path.to_path_buf(),
        format: "S-57",
        feature: "gdal",
    })
}

/// A chart being read: coordinates are the source's `[x, y]` (longitude/latitude or
/// easting/northing) until [`ChartBuilder::finish`] places them in the NED frame.
#[derive(Debug)]
pub(crate) struct ChartBuilder {
    pub path: PathBuf,
    pub format: ChartFormat,
    pub crs: Option<(SourceCrs, String)>,
    pub features: Vec<ChartFeature>,
    pub depth_layers: Vec<DepthLayer>,
    pub layers: Vec<LayerStats>,
    pub metadata: ChartMetadata,
}

impl ChartBuilder {
    pub fn new(path: &Path, format: ChartFormat) -> Self {
        Self {
            path: path.to_path_buf(),
            format,
            crs: None,
            features: Vec::new(),
            depth_layers: Vec::new(),
            layers: Vec::new(),
            metadata: ChartMetadata::default(),
        }
    }

    /// Declares `layer`'s CRS; all layers must agree.
    pub fn set_crs(&mut self, layer: &str, crs: SourceCrs) -> Result<(), ChartLoadError> {
        match &self.crs {
            None => {
                self.crs = Some((crs, layer.to_string()));
                Ok(())
            }
            Some((c, _)) if *c == crs => Ok(()),
            Some((c, first)) => Err(ChartLoadError::CrsMismatch {
                path: self.path.clone(),
                layer: layer.to_string(),
                expected: format!("{c:?} (layer `{first}`)"),
                found: format!("{crs:?}"),
            }),
        }
    }

    fn for_each_point(&mut self, mut f: impl FnMut(&mut PointNe)) {
        for feat in &mut self.features {
            match &mut feat.geometry {
                Geometry::Area(rings) => rings
                    .iter_mut()
                    .flat_map(|r| &mut r.points)
                    .for_each(&mut f),
                Geometry::Lines(ls) => ls.iter_mut().flatten().for_each(&mut f),
                Geometry::Points(pts) => pts.iter_mut().for_each(&mut f),
            }
        }
        for l in &mut self.depth_layers {
            l.rings
                .iter_mut()
                .flat_map(|r| &mut r.points)
                .for_each(&mut f);
        }
    }

    /// Projects to the NED frame, sorts depth layers, computes the bounds.
    pub fn finish(mut self, options: &ChartOptions) -> Result<Chart, ChartLoadError> {
        let skipped: usize = self.layers.iter().map(|l| l.skipped).sum();
        if self.features.is_empty() && self.depth_layers.is_empty() {
            return Err(ChartLoadError::Empty {
                path: self.path,
                skipped,
            });
        }
        let crs = self
            .crs
            .as_ref()
            .map(|c| c.0)
            .unwrap_or(SourceCrs::Geographic);
        let frame = match crs {
            SourceCrs::Utm(z) => {
                self.for_each_point(|p| *p = [p[1], p[0]]);
                ChartFrame::Utm(z)
            }
            SourceCrs::Local => {
                self.for_each_point(|p| *p = [p[1], p[0]]);
                ChartFrame::Local
            }
            SourceCrs::Geographic => {
                let zone = match options.utm_zone {
                    Some(z) => z,
                    None => {
                        // centre of the lon/lat box (points are still [lon, lat])
                        let mut b = Bounds::EMPTY;
                        self.for_each_point(|p| b.extend(*p));
                        let c = b.centre();
                        UtmZone::containing(c[0], c[1])
                    }
                };
                self.for_each_point(|p| *p = zone.project(p[0], p[1]));
                ChartFrame::Utm(zone)
            }
        };
        let mut bounds = Bounds::EMPTY;
        self.for_each_point(|p| bounds.extend(*p));
        self.depth_layers
            .sort_by(|a, b| a.depth_m.total_cmp(&b.depth_m));
        Ok(Chart {
            path: self.path,
            format: self.format,
            frame,
            bounds,
            options: *options,
            features: self.features,
            depth_layers: self.depth_layers,
            layers: self.layers,
            metadata: self.metadata,
        })
    }
}

/// Cleans `rings` (each `(outer, points)`) into [`Ring`]s; `None` when a coordinate is not
/// finite or no ring has 3 distinct vertices (a malformed feature).
pub(crate) fn clean_area(
    rings: impl IntoIterator<Item = (bool, Vec<PointNe>)>,
) -> Option<Vec<Ring>> {
    let mut out = Vec::new();
    for (outer, pts) in rings {
        let pts = crate::geom::clean_ring(pts)?;
        if pts.len() >= 3 {
            out.push(Ring { points: pts, outer });
        }
    }
    (!out.is_empty() && out.iter().any(|r| r.outer)).then_some(out)
}

/// `None` when a coordinate is not finite or fewer than 2 distinct points remain.
pub(crate) fn clean_line(points: Vec<PointNe>) -> Option<Vec<PointNe>> {
    if points
        .iter()
        .any(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return None;
    }
    let mut out: Vec<PointNe> = Vec::with_capacity(points.len());
    for p in points {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    (out.len() >= 2).then_some(out)
}
