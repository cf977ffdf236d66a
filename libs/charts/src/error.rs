//! Typed errors of chart loading.

use std::path::PathBuf;

/// Why [`crate::Chart::load`] failed. Every variant names the file (and the layer where there is
/// one); a single malformed feature is not an error (it is counted in
/// [`crate::LayerStats::skipped`] and skipped).
#[derive(Debug, thiserror::Error)]
pub enum ChartLoadError {
    /// The options are out of range.
    #[error(transparent)]
    Options(#[from] ChartOptionsError),
    /// Nothing at the path.
    #[error("{}: no such chart file or folder", path.display())]
    NotFound {
        /// The path given.
        path: PathBuf,
    },
    /// The path is not a chart format this crate reads.
    #[error(
        "{}: not a chart this crate reads (expected a seacharts folder with land/shore/seabedNm \
         shapefiles, a .geojson/.json file, an S-57 .000 cell or a .gdb folder)",
        path.display()
    )]
    UnknownFormat {
        /// The path given.
        path: PathBuf,
    },
    /// The format needs a cargo feature this build does not have.
    #[error("{}: reading {format} needs fairway-charts built with the cargo feature `{feature}`: {}", path.display(), crate::GDAL_HOW_TO)]
    FeatureDisabled {
        /// The chart.
        path: PathBuf,
        /// The format, e.g. "S-57".
        format: &'static str,
        /// The cargo feature, e.g. "gdal".
        feature: &'static str,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A shapefile is not readable as a whole (a bad record is skipped instead).
    #[error("{}: layer `{layer}`: {message}", path.display())]
    Shapefile {
        /// The `.shp` file.
        path: PathBuf,
        /// The layer (file stem).
        layer: String,
        /// What the shapefile reader said.
        message: String,
    },
    /// A GeoJSON file is not JSON, or not a FeatureCollection.
    #[error("{}: {message}", path.display())]
    GeoJson {
        /// The file.
        path: PathBuf,
        /// What is wrong, e.g. "expected a FeatureCollection".
        message: String,
    },
    /// GDAL could not open the dataset or a layer.
    #[error("{}{}: GDAL: {message}", path.display(), layer.as_ref().map(|l| format!(": layer `{l}`")).unwrap_or_default())]
    Gdal {
        /// The dataset.
        path: PathBuf,
        /// The layer, when the error is about one.
        layer: Option<String>,
        /// GDAL's message.
        message: String,
    },
    /// A layer the format requires is not there.
    #[error("{}: missing layer `{layer}`", path.display())]
    MissingLayer {
        /// The chart.
        path: PathBuf,
        /// The layer expected.
        layer: String,
    },
    /// A layer's coordinate system is not one this crate can place in a metric frame.
    #[error("{}: layer `{layer}`: unsupported coordinate system: {crs}", path.display())]
    UnsupportedCrs {
        /// The chart.
        path: PathBuf,
        /// The layer.
        layer: String,
        /// The CRS as declared (or "none").
        crs: String,
    },
    /// Layers of one chart are in different coordinate systems.
    #[error("{}: layer `{layer}` is in {found}, the chart's other layers in {expected}", path.display())]
    CrsMismatch {
        /// The chart.
        path: PathBuf,
        /// The odd layer out.
        layer: String,
        /// The first layers' CRS.
        expected: String,
        /// This layer's CRS.
        found: String,
    },
    /// An S-57 cell's depths are not in metres (DSPM DUNI != 1).
    #[error("{}: depth unit DUNI {duni} is not metres", path.display())]
    UnsupportedDepthUnits {
        /// The cell.
        path: PathBuf,
        /// The DUNI code.
        duni: i64,
    },
    /// The chart holds no usable area or point at all.
    #[error("{}: no usable features (skipped {skipped} malformed)", path.display())]
    Empty {
        /// The chart.
        path: PathBuf,
        /// Malformed features skipped.
        skipped: usize,
    },
}

/// Why [`crate::ChartOptions::validate`] refused the options.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChartOptionsError {
    /// A value is out of its range.
    #[error("chart option `{key}`: expected {expected}, found {found}")]
    OutOfRange {
        /// The option's name.
        key: &'static str,
        /// What is allowed.
        expected: &'static str,
        /// What was given.
        found: String,
    },
}
