//! `fairway-charts`: real electronic charts read into draft-dependent grounding hazards in a
//! local metric frame, with the two queries anti-grounding needs: the closest grounding point
//! and "aground". No IPC, no clock: plain data and queries.
//!
//! ```
//! use fairway_charts::{Chart, ChartOptions};
//!
//! // a 100 m islet in a local metric frame; positions are [easting, northing]
//! let geojson = r#"{
//!   "type": "FeatureCollection",
//!   "crs": {"type": "name", "properties": {"name": "local"}},
//!   "features": [
//!     {"type": "Feature", "properties": {"class": "land"},
//!      "geometry": {"type": "Polygon",
//!                   "coordinates": [[[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]]]}},
//!     {"type": "Feature", "properties": {"class": "depth_area", "depth_m": 3.0},
//!      "geometry": {"type": "Polygon",
//!                   "coordinates": [[[100, 0], [150, 0], [150, 100], [100, 100], [100, 0]]]}}
//!   ]
//! }"#;
//! let shallow_boat = ChartOptions { draft_m: 1.0, under_keel_clearance_m: 0.5, ..Default::default() };
//! let chart = Chart::from_geojson_str(geojson, "islet.geojson", &shallow_boat).unwrap();
//! let hazards = chart.hazards(); // safety depth 1.5 m: the 3 m area is water
//! let (distance_m, point_ne) = hazards.closest([50.0, 200.0]).unwrap(); // [north, east]
//! assert!((distance_m - 100.0).abs() < 1e-9 && point_ne == [50.0, 100.0]);
//! assert!(hazards.contains([50.0, 50.0])); // on the islet: aground
//!
//! let deep_boat = chart.hazards_at(4.0); // now the 3 m area is a hazard too
//! assert!((deep_boat.closest([50.0, 200.0]).unwrap().0 - 50.0).abs() < 1e-9);
//! ```
//!
//! # Frame and units
//! Everything is NED: x = North, y = East, metres; a point is `[north_m, east_m]`. Metric charts
//! keep their own plane (UTM from the `.prj` / declared CRS, e.g. EPSG:25833 = UTM 33N for
//! Kartverket data, so the scenarios' UTM positions are used as they are). Charts in WGS84
//! longitude/latitude (S-57, RFC 7946 GeoJSON) are projected to UTM, the zone of the chart's
//! centre unless [`ChartOptions::utm_zone`] says otherwise, by a pure-Rust transverse Mercator
//! ([`projection`], no PROJ). UTM rather than a tangent plane: positions in a scenario file can
//! be copied from any GIS, and a harbour-sized chart sees at most 0.04 % scale error.
//!
//! # Sources ([`Chart::load`] detects the format)
//! - **seacharts layout** (a folder with `land`, `shore`, `seabedNm` shapefile layers, as
//!   `NAME/NAME.shp` or `NAME.shp`): pure Rust, no GDAL. `seabedNm` is the area where the water
//!   is at least N m deep. For a safety depth d_s the *safe water* is the shallowest layer with
//!   N >= d_s (rounding the safety depth up to the next layer: conservative, since the export
//!   has no depths in between); everything else inside the chart frame is hazard
//!   ([`FeatureClass::ShallowWater`]), together with `land` and `shore`. For the Telemetron
//!   (draft 0.5 m) that is land, shore and seabed0m minus seabed5m. Deeper than the deepest
//!   layer, the whole chart is hazard. The frame's own edges are not hazard boundary (the
//!   export clips to a rectangle), and outside the frame nothing is known or reported.
//! - **GeoJSON**: see below.
//! - **S-57 ENC cells** (`.000`, feature `gdal`): GDAL's S57 driver with `UPDATES=APPLY`, which
//!   applies `.001`, `.002`, ... found beside the base cell ([`ChartMetadata::update`] tells the
//!   last one applied). LNDARE and UNSARE are hazards; DEPARE/DRGARE when DRVAL1 < d_s; SOUNDG
//!   soundings (depth in z) < d_s; OBSTRN, WRECKS, UWTROC when VALSOU < d_s, or without VALSOU
//!   when not always under water (WATLEV other than 3 and 7). Depths must be metres (DUNI 1).
//! - **Kartverket "Dybdedata" file geodatabase** (`.gdb` folder, feature `gdal`): GDAL's
//!   OpenFileGDB driver. Hazards: `landareal`, `skjer`, `torrfall`, `ikkekartlagtsjomaltomr`;
//!   `dybdeareal` with `minimumsdybde` < d_s; `grunne` and `dybdepunkt` with `dybde` < d_s.
//!
//! A missing depth where one belongs counts as dry (a hazard). A malformed feature (no
//! geometry, non-finite coordinates, only degenerate rings, a bad attribute) is counted in
//! [`LayerStats::skipped`] and left out; it never fails the chart.
//!
//! # GeoJSON schema
//! A `FeatureCollection`. Optional top-level `"crs": {"type": "name", "properties": {"name":
//! N}}` (the GeoJSON 2008 form) with N one of `EPSG:4326` / `urn:ogc:def:crs:OGC:1.3:CRS84`
//! (longitude, latitude: the default when `crs` is absent, as RFC 7946 says), a UTM code
//! (`EPSG:326zz`, `EPSG:327zz`, ETRS89 `EPSG:258zz`, also as `urn:ogc:def:crs:EPSG::25833`),
//! or `local` (metres in a local plane around an arbitrary origin). Positions are `[x, y]` =
//! `[longitude, latitude]` or `[easting_m, northing_m]`, as in any GIS. Each feature has
//! `properties.class` and, for depth classes, `properties.depth_m` (metres below the datum,
//! the *shallowest* depth in the feature, negative when it dries):
//!
//! | `class` | geometry | hazard when |
//! |---|---|---|
//! | `land`, `shore`, `unsurveyed` | Polygon, MultiPolygon (also lines, points) | always |
//! | `depth_area`, `dredged_area` | Polygon, MultiPolygon | `depth_m` < d_s |
//! | `sounding`, `shoal` | Point, MultiPoint | `depth_m` < d_s |
//! | `obstruction`, `wreck`, `rock` | any | `depth_m` < d_s, or always without `depth_m` |
//!
//! Polygons follow GeoJSON: the first ring is the outer boundary, the others holes. Other
//! properties (`name`, ...) are ignored. The repository's `config/charts/archipelago.geojson`
//! is an example.
//!
//! # Hazards and queries
//! See [`Hazards`]: an R-tree of hazard boundary segments answers [`Hazards::closest`] and
//! [`Hazards::k_closest_within`]; a uniform grid over the area edges answers
//! [`Hazards::contains`] (inside a hazard = aground).

mod chart;
mod error;
#[cfg(feature = "gdal")]
mod gdal_source;
mod geojson;
pub mod geom;
mod hazards;
mod options;
pub mod projection;
mod seacharts;

pub use chart::{
    Chart, ChartFeature, ChartFormat, ChartMetadata, Depth, DepthLayer, FeatureClass, Geometry,
    LayerStats,
};
pub use error::{ChartLoadError, ChartOptionsError};
pub use geom::{Bounds, PointNe, Ring};
pub use hazards::{HazardArea, HazardLine, HazardPoint, HazardStats, Hazards};
pub use options::ChartOptions;

/// How to get a build that reads S-57 and file geodatabases, for messages.
pub const GDAL_HOW_TO: &str = "install GDAL (apt-get install -y libgdal-dev) and run the scripts \
    again, which build with it whenever pkg-config finds it (by hand: cargo build --release \
    --features fairway-charts/gdal)";
pub use projection::{ChartFrame, UtmZone};
