//! End-of-run plots: `trajectory.png` (map view) and `states.png` (velocities and heading over time).
//!
//! Drawn with plotters' bitmap backend; the image format follows the file extension (`.png`).
//!
//! Text needs a TrueType font, registered once per process as plotters' `sans-serif`: the file named by
//! [`FONT_ENV`] if set, else the first existing of [`FONT_CANDIDATES`]. Without one the plots are still
//! drawn, with the same lines and markers but no title, tick labels, axis labels or legend, and a
//! warning is logged once; a missing font never fails a run. [`text_available`] tells which it was.
//!
//! An empty run (no samples, no waypoints) draws an empty, gridded frame and returns `Ok`.
//!
//! ```no_run
//! use fairway_recorder::{plots, run_data::RunData};
//! let run = RunData::default();
//! plots::plot_trajectory(&run, std::path::Path::new("/tmp/trajectory.png"))?;
//! plots::plot_states(&run, std::path::Path::new("/tmp/states.png"))?;
//! # Ok::<(), plots::PlotError>(())
//! ```

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::run_data::RunData;
use fairway_charts::{FeatureClass, Hazards};

/// Environment variable naming a TrueType font file to use instead of [`FONT_CANDIDATES`].
pub const FONT_ENV: &str = "FAIRWAY_PLOT_FONT";

/// Font files tried in order when [`FONT_ENV`] is unset or unusable (Debian, Arch, Fedora layouts).
pub const FONT_CANDIDATES: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Size of `trajectory.png` \[px\].
pub const TRAJECTORY_SIZE_PX: (u32, u32) = (1000, 1000);

/// Size of `states.png` \[px\].
pub const STATES_SIZE_PX: (u32, u32) = (1200, 1200);

/// Interval between own-ship heading markers on the trajectory plot \[s\].
pub const HULL_MARKER_INTERVAL_S: f64 = 30.0;

const FONT: &str = "sans-serif";
const OWN_COLOR: RGBColor = RGBColor(20, 60, 220);
const OWN_PATH_COLOR: RGBColor = RGBColor(70, 70, 90);
const REF_COLOR: RGBColor = RGBColor(220, 30, 30);
const GRID_COLOR: RGBColor = RGBColor(225, 225, 225);
const LAND_COLOR: RGBColor = RGBColor(165, 150, 120);
const SHALLOW_COLOR: RGBColor = RGBColor(190, 215, 235);
const HAZARD_MARK_COLOR: RGBColor = RGBColor(90, 75, 55);
const TARGET_COLORS: [RGBColor; 5] = [
    RGBColor(220, 20, 20),
    RGBColor(255, 140, 0),
    RGBColor(160, 0, 160),
    RGBColor(140, 70, 20),
    RGBColor(0, 150, 150),
];

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed to draw or to encode/write the image (e.g. missing directory, unknown
    /// extension).
    #[error("cannot write plot {path}: {message}")]
    Draw {
        /// The file that was to be written.
        path: PathBuf,
        /// plotters' error, as text.
        message: String,
    },
}

/// Whether a font was found, so plots carry text. Loads and registers the font on first call.
pub fn text_available() -> bool {
    static LOADED: OnceLock<bool> = OnceLock::new();
    *LOADED.get_or_init(|| {
        let from_env = std::env::var_os(FONT_ENV).map(PathBuf::from);
        let candidates = from_env
            .into_iter()
            .chain(FONT_CANDIDATES.iter().map(PathBuf::from));
        for path in candidates {
            let Ok(bytes) = std::fs::read(&path) else {
                continue;
            };
            // plotters keeps `&'static` font bytes; leaking once per process is the intended use.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if register_font(FONT, FontStyle::Normal, bytes).is_ok() {
                tracing::debug!(font = %path.display(), "plot font registered");
                return true;
            }
            tracing::warn!(font = %path.display(), "not a usable font file; trying the next");
        }
        tracing::warn!(
            "no plot font found (set {FONT_ENV} or install DejaVuSans.ttf); plots are drawn without text"
        );
        false
    })
}

/// Writes the map view of a run to `path` ([`TRAJECTORY_SIZE_PX`]).
///
/// East is horizontal, North vertical, both at the same metres per pixel. Coordinates are relative to
/// the own ship's start rounded to 100 m when they are large (UTM), which the axis labels state, e.g.
/// `East - 39500 \[m\]`. Own ship in blue with its planned path dashed, waypoints as crosses and a
/// heading triangle every [`HULL_MARKER_INTERVAL_S`]; targets in red/orange/..., labelled `TS <id>`;
/// every ship's start is a circle and its end a square.
///
/// ## Errors
/// [`PlotError::Draw`] if the image cannot be drawn or written.
pub fn plot_trajectory(run: &RunData, path: &Path) -> Result<(), PlotError> {
    plot_trajectory_on_chart(run, None, path)
}

/// As [`plot_trajectory`], over the grounding hazards of a chart when `hazards` is given: hazard
/// areas filled (even-odd, holes kept), land and shore darker, water shallower than the safety
/// depth lighter, hazard lines and points dark; clipped to the plotted window, which the
/// trajectories alone decide.
///
/// ## Errors
/// [`PlotError::Draw`] if the image cannot be drawn or written.
pub fn plot_trajectory_on_chart(
    run: &RunData,
    hazards: Option<&Hazards>,
    path: &Path,
) -> Result<(), PlotError> {
    let text = text_available();
    let root = BitMapBackend::new(path, TRAJECTORY_SIZE_PX).into_drawing_area();
    render_trajectory(&root, run, hazards, text)
        .and_then(|()| root.present())
        .map_err(|e| draw_error(path, e))
}

/// Writes four stacked time panels of a run to `path` ([`STATES_SIZE_PX`]).
///
/// Surge u with u_des, sway v, yaw rate r with r_des \[deg/s\], heading psi with psi_des \[deg\]. The
/// heading is wrapped to [-180, 180) and the reference is put on the same branch as the state (within
/// ±180 deg of it); lines are broken where a value wraps, so a ±180 crossing draws no vertical line.
///
/// ## Errors
/// [`PlotError::Draw`] if the image cannot be drawn or written.
pub fn plot_states(run: &RunData, path: &Path) -> Result<(), PlotError> {
    let text = text_available();
    let root = BitMapBackend::new(path, STATES_SIZE_PX).into_drawing_area();
    render_states(&root, run, text)
        .and_then(|()| root.present())
        .map_err(|e| draw_error(path, e))
}

fn draw_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn title_of(kind: &str, run: &RunData) -> String {
    let scenario = if run.scenario.is_empty() {
        "(unnamed scenario)"
    } else {
        &run.scenario
    };
    let controller = if run.controller.is_empty() {
        "?"
    } else {
        &run.controller
    };
    format!("{kind}: {scenario}, controller {controller}")
}

// ---------------------------------------------------------------------------------------------
// Trajectory

/// Offset subtracted from NED positions so that tick labels stay readable.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Origin {
    north_m: f64,
    east_m: f64,
}

impl Origin {
    /// Own start (else first waypoint, else first target sample), rounded to 100 m, per axis only
    /// when that axis' value is at least 1 km (UTM-sized).
    fn of(run: &RunData) -> Self {
        let first = run
            .own
            .iter()
            .map(|s| [s.north_m, s.east_m])
            .chain(run.own_waypoints.iter().copied())
            .chain(
                run.targets
                    .iter()
                    .flat_map(|t| t.samples.iter().map(|s| [s.north_m, s.east_m])),
            )
            .find(|p| p[0].is_finite() && p[1].is_finite())
            .unwrap_or([0.0, 0.0]);
        let offset = |v: f64| {
            if v.abs() >= 1000.0 {
                (v / 100.0).round() * 100.0
            } else {
                0.0
            }
        };
        Self {
            north_m: offset(first[0]),
            east_m: offset(first[1]),
        }
    }

    /// Chart coordinates (x = East, y = North) of a NED point.
    fn xy(&self, north_m: f64, east_m: f64) -> Option<(f64, f64)> {
        let p = (east_m - self.east_m, north_m - self.north_m);
        (p.0.is_finite() && p.1.is_finite()).then_some(p)
    }

    fn labels(&self) -> (String, String) {
        let label = |axis: &str, off: f64| {
            if off == 0.0 {
                format!("{axis} [m]")
            } else {
                format!("{axis} - {off:.0} [m]")
            }
        };
        (label("East", self.east_m), label("North", self.north_m))
    }
}

/// Ranges with the same metres per pixel on both axes for a `w_px` x `h_px` plotting area, covering
/// `bounds` (`[x_min, x_max, y_min, y_max]`) plus 5 % padding and at least 100 m, centred.
fn equal_aspect(bounds: Option<[f64; 4]>, w_px: u32, h_px: u32) -> (Range<f64>, Range<f64>) {
    const MIN_SPAN_M: f64 = 100.0;
    let [x0, x1, y0, y1] = bounds.unwrap_or([0.0, 0.0, 0.0, 0.0]);
    let span = (x1 - x0).max(y1 - y0).max(MIN_SPAN_M) * 1.1;
    let (w, h) = (f64::from(w_px.max(1)), f64::from(h_px.max(1)));
    let m_per_px = (span / w).max(span / h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hx, hy) = (m_per_px * w / 2.0, m_per_px * h / 2.0);
    (cx - hx..cx + hx, cy - hy..cy + hy)
}

fn bounds_of(points: impl Iterator<Item = (f64, f64)>) -> Option<[f64; 4]> {
    points.fold(None, |acc, (x, y)| {
        let [x0, x1, y0, y1] = acc.unwrap_or([x, x, y, y]);
        Some([x0.min(x), x1.max(x), y0.min(y), y1.max(y)])
    })
}

fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    text: bool,
    x_label_px: u32,
    y_label_px: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    // Extra room on the right so the last x tick label is not clipped.
    b.margin(15).margin_right(35);
    if text {
        b.x_label_area_size(x_label_px)
            .y_label_area_size(y_label_px);
    }
    b
}

/// A chart point, (East, North) relative to [`Origin`] \[m\].
type Xy = (f64, f64);

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn render_trajectory<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    run: &RunData,
    hazards: Option<&Hazards>,
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = if text {
        root.titled(&title_of("Trajectory", run), (FONT, 26))?
    } else {
        root.clone()
    };
    let origin = Origin::of(run);

    let own_track: Vec<(f64, f64)> = run
        .own
        .iter()
        .filter_map(|s| origin.xy(s.north_m, s.east_m))
        .collect();
    let own_path: Vec<(f64, f64)> = run
        .own_waypoints
        .iter()
        .filter_map(|w| origin.xy(w[0], w[1]))
        .collect();
    let targets: Vec<(u32, Vec<Xy>, Vec<Xy>)> = run
        .targets
        .iter()
        .map(|t| {
            let track = t
                .samples
                .iter()
                .filter_map(|s| origin.xy(s.north_m, s.east_m))
                .collect();
            let path = t
                .waypoints
                .iter()
                .filter_map(|w| origin.xy(w[0], w[1]))
                .collect();
            (t.id, track, path)
        })
        .collect();

    let all_points = own_track.iter().chain(&own_path).chain(
        targets
            .iter()
            .flat_map(|(_, track, path)| track.iter().chain(path)),
    );
    let bounds = bounds_of(all_points.copied());

    // Build once on a unit range to learn the plotting area's pixel size (nothing is drawn), then
    // again with ranges of equal metres per pixel.
    let (x_label_px, y_label_px) = (55, 80);
    let (w_px, h_px) = chart_builder(&area, text, x_label_px, y_label_px)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?
        .plotting_area()
        .dim_in_pixel();
    let (x_range, y_range) = equal_aspect(bounds, w_px, h_px);
    let mut chart = chart_builder(&area, text, x_label_px, y_label_px)
        .build_cartesian_2d(x_range.clone(), y_range.clone())?;

    if text {
        let (x_desc, y_desc) = origin.labels();
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_labels(12)
            .y_labels(12)
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .max_light_lines(4)
            .light_line_style(GRID_COLOR.mix(0.6))
            .bold_line_style(GRID_COLOR)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .draw()?;
    } else {
        draw_plain_grid(&mut chart, &x_range, &y_range)?;
    }

    let mut has_legend = false;
    if let Some(h) = hazards {
        let drawn = draw_hazards(&mut chart, h, &origin, &x_range, &y_range)?;
        for (present, label, color) in [
            (drawn.0, "land, shore".to_string(), LAND_COLOR),
            (
                drawn.1,
                format!("shallower than {:.1} m", h.safety_depth_m()),
                SHALLOW_COLOR,
            ),
        ] {
            if present {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                    .label(label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.filled())
                    });
                has_legend = true;
            }
        }
    }
    for (k, (id, track, path)) in targets.iter().enumerate() {
        let color = TARGET_COLORS[k % TARGET_COLORS.len()];
        if !path.is_empty() {
            let faint = color.mix(0.45).stroke_width(1);
            chart.draw_series(DashedLineSeries::new(path.iter().copied(), 8, 6, faint))?;
            chart.draw_series(path.iter().map(|&p| Cross::new(p, 5, faint)))?;
        }
        if track.is_empty() {
            continue;
        }
        let style = color.stroke_width(2);
        chart
            .draw_series(LineSeries::new(track.iter().copied(), style))?
            .label(format!("TS {id}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        has_legend = true;
        draw_start_end(&mut chart, track, color)?;
        if text {
            let label_style = (FONT, 16).into_font().color(&color);
            chart.draw_series(std::iter::once(
                EmptyElement::at(track[0]) + Text::new(format!("TS {id}"), (8, -20), label_style),
            ))?;
        }
    }

    // Own planned path after the targets, so it stays visible where a target runs along it.
    if !own_path.is_empty() {
        let style = OWN_PATH_COLOR.stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(own_path.iter().copied(), 8, 6, style))?
            .label("OS planned path")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart.draw_series(
            own_path
                .iter()
                .map(|&p| Cross::new(p, 6, OWN_PATH_COLOR.stroke_width(2))),
        )?;
        has_legend = true;
    }

    if !own_track.is_empty() {
        let style = OWN_COLOR.stroke_width(2);
        chart
            .draw_series(LineSeries::new(own_track.iter().copied(), style))?
            .label("OS track")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        let markers = hull_markers(run, &origin);
        chart
            .draw_series(markers.iter().map(|&(p, heading_rad)| {
                EmptyElement::at(p)
                    + Polygon::new(heading_triangle(heading_rad), OWN_COLOR.mix(0.6))
            }))?
            .label(format!("OS heading every {HULL_MARKER_INTERVAL_S:.0} s"))
            .legend(|(x, y)| {
                EmptyElement::at((x + 10, y))
                    + Polygon::new(heading_triangle(0.0), OWN_COLOR.mix(0.6))
            });
        draw_start_end(&mut chart, &own_track, OWN_COLOR)?;
        if text {
            let label_style = (FONT, 16).into_font().color(&OWN_COLOR);
            chart.draw_series(std::iter::once(
                EmptyElement::at(own_track[0]) + Text::new("OS", (8, 6), label_style),
            ))?;
        }
        has_legend = true;
    }

    if text && has_legend {
        // Marker keys: empty series that only contribute a legend entry.
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("end")
            .legend(|(x, y)| {
                EmptyElement::at((x + 10, y)) + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled())
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .draw()?;
    }
    Ok(())
}

/// Fills the hazard areas of `hazards` inside the window `x` x `y` (chart coordinates) row by
/// row of pixels (even-odd over each area's rings, so holes stay open), shallow water first and
/// land over it, then the hazard lines and points. Returns whether any land / any shallow water
/// was drawn.
fn draw_hazards<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    hazards: &Hazards,
    origin: &Origin,
    x: &Range<f64>,
    y: &Range<f64>,
) -> Result<(bool, bool), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w_px, h_px) = chart.plotting_area().dim_in_pixel();
    let (w, h) = (w_px.max(1) as usize, h_px.max(1) as usize);
    let pixels = chart.plotting_area().strip_coord_spec();
    let dx = (x.end - x.start) / w as f64;
    let dy = (y.end - y.start) / h as f64;
    // North of the centre of pixel row j, and the pixel column of an East.
    let row_north = |j: usize| y.end - (j as f64 + 0.5) * dy + origin.north_m;
    let col_of = |east_m: f64| (east_m - origin.east_m - x.start) / dx - 0.5;
    let window_n = (y.start + origin.north_m, y.end + origin.north_m);
    let window_e = (x.start + origin.east_m, x.end + origin.east_m);
    let is_land = |c: FeatureClass| matches!(c, FeatureClass::Land | FeatureClass::Shore);
    let mut rows: Vec<Vec<f64>> = vec![Vec::new(); h];
    let mut drawn = (false, false);
    for land in [false, true] {
        let color = if land { LAND_COLOR } else { SHALLOW_COLOR };
        for area in hazards.areas().iter().filter(|a| is_land(a.class) == land) {
            let points = area.rings.iter().flat_map(|r| r.points.iter());
            let Some([n0, n1, e0, e1]) = bounds_of(points.map(|p| (p[0], p[1]))) else {
                continue;
            };
            if n1 < window_n.0 || n0 > window_n.1 || e1 < window_e.0 || e0 > window_e.1 {
                continue;
            }
            rows.iter_mut().for_each(Vec::clear);
            for ring in &area.rings {
                let n = ring.points.len();
                for i in 0..n {
                    let (a, b) = (ring.points[i], ring.points[(i + 1) % n]);
                    if a[0] == b[0] || !(a[0].is_finite() && b[0].is_finite()) {
                        continue;
                    }
                    let (lo, hi) = (a[0].min(b[0]), a[0].max(b[0]));
                    // Rows whose centre lies in [lo, hi).
                    let j_first = ((y.end + origin.north_m - hi) / dy - 0.5).ceil().max(0.0);
                    let j_last = ((y.end + origin.north_m - lo) / dy - 0.5).floor();
                    if j_last < 0.0 || j_first >= h as f64 {
                        continue;
                    }
                    let (first, last) = (j_first as usize, (j_last as usize).min(h - 1));
                    for (j, row) in rows.iter_mut().enumerate().take(last + 1).skip(first) {
                        let north = row_north(j);
                        if (a[0] > north) != (b[0] > north) {
                            let east = a[1] + (north - a[0]) * (b[1] - a[1]) / (b[0] - a[0]);
                            row.push(col_of(east));
                        }
                    }
                }
            }
            for (j, xs) in rows.iter_mut().enumerate() {
                xs.sort_by(f64::total_cmp);
                for pair in xs.chunks_exact(2) {
                    let from = pair[0].ceil().max(0.0);
                    let to = pair[1].floor().min(w as f64 - 1.0);
                    if from > to {
                        continue;
                    }
                    let j = j as i32;
                    pixels.draw(&Rectangle::new(
                        [(from as i32, j), (to as i32 + 1, j + 1)],
                        color.filled(),
                    ))?;
                    if land {
                        drawn.0 = true;
                    } else {
                        drawn.1 = true;
                    }
                }
            }
        }
    }
    let inside = |p: &[f64; 2]| {
        (window_n.0..=window_n.1).contains(&p[0]) && (window_e.0..=window_e.1).contains(&p[1])
    };
    let mark = HAZARD_MARK_COLOR.stroke_width(2);
    for line in hazards.lines() {
        for seg in line.points.windows(2) {
            if inside(&seg[0]) || inside(&seg[1]) {
                let pts = seg.iter().filter_map(|p| origin.xy(p[0], p[1]));
                chart.draw_series(std::iter::once(PathElement::new(
                    pts.collect::<Vec<_>>(),
                    mark,
                )))?;
            }
        }
    }
    chart.draw_series(
        hazards
            .points()
            .iter()
            .filter(|p| inside(&p.point))
            .filter_map(|p| origin.xy(p.point[0], p.point[1]))
            .map(|p| Circle::new(p, 3, HAZARD_MARK_COLOR.filled())),
    )?;
    Ok(drawn)
}

fn draw_start_end<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    track: &[(f64, f64)],
    color: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (Some(&first), Some(&last)) = (track.first(), track.last()) else {
        return Ok(());
    };
    chart.draw_series(std::iter::once(Circle::new(first, 6, color.filled())))?;
    chart.draw_series(std::iter::once(
        EmptyElement::at(last) + Rectangle::new([(-5, -5), (5, 5)], color.filled()),
    ))?;
    Ok(())
}

/// Own positions and headings at the first sample and then every [`HULL_MARKER_INTERVAL_S`].
fn hull_markers(run: &RunData, origin: &Origin) -> Vec<((f64, f64), f64)> {
    let mut out = Vec::new();
    let mut next_t_s = f64::NEG_INFINITY;
    for s in &run.own {
        if !(s.t_s >= next_t_s && s.heading_rad.is_finite()) {
            continue;
        }
        if let Some(p) = origin.xy(s.north_m, s.east_m) {
            out.push((p, s.heading_rad));
            next_t_s = s.t_s + HULL_MARKER_INTERVAL_S;
        }
    }
    out
}

/// A triangle pointing along `heading_rad` (clockwise from North), in pixel offsets (y down).
fn heading_triangle(heading_rad: f64) -> Vec<(i32, i32)> {
    let (sin, cos) = heading_rad.sin_cos();
    let fwd = (sin, -cos);
    let stbd = (cos, sin);
    let at = |f: f64, s: f64| {
        (
            (f * fwd.0 + s * stbd.0).round() as i32,
            (f * fwd.1 + s * stbd.1).round() as i32,
        )
    };
    vec![at(11.0, 0.0), at(-6.0, 6.0), at(-6.0, -6.0)]
}

/// Tick label without trailing `.0` and without `-0` (plotters' default prints `200.0`).
fn tick_label(v: &f64) -> String {
    // Rounding to 1e-6 hides float noise such as 0.30000000000000004; `+ 0.0` turns -0 into 0.
    format!("{}", (v * 1e6).round() / 1e6 + 0.0)
}

/// Grid lines without any text, for when no font is available.
fn draw_plain_grid<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x: &Range<f64>,
    y: &Range<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = GRID_COLOR.stroke_width(1);
    for xv in grid_ticks(x) {
        chart.draw_series(LineSeries::new([(xv, y.start), (xv, y.end)], style))?;
    }
    for yv in grid_ticks(y) {
        chart.draw_series(LineSeries::new([(x.start, yv), (x.end, yv)], style))?;
    }
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x.start, y.start), (x.end, y.end)],
        BLACK.stroke_width(1),
    )))?;
    Ok(())
}

/// Round-numbered tick values (1, 2 or 5 times a power of ten apart, about ten of them) in `r`.
fn grid_ticks(r: &Range<f64>) -> Vec<f64> {
    let span = r.end - r.start;
    if !(span.is_finite() && span > 0.0) {
        return Vec::new();
    }
    let raw = span / 10.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (r.start / step).ceil() as i64;
    let last = (r.end / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

// ---------------------------------------------------------------------------------------------
// States

/// One line of a panel, already split where it must not be joined.
#[derive(Debug, Clone)]
struct Line {
    label: &'static str,
    color: RGBColor,
    dashed: bool,
    segments: Vec<Vec<(f64, f64)>>,
}

#[derive(Debug, Clone)]
struct Panel {
    y_desc: &'static str,
    /// Smallest half-height of the y range, so a constant signal is not blown up to full height.
    min_half_span: f64,
    lines: Vec<Line>,
}

fn wrap_deg(a_deg: f64) -> f64 {
    (a_deg + 180.0).rem_euclid(360.0) - 180.0
}

/// Splits `points` into runs without non-finite values and without steps larger than `max_jump`
/// (`None`: never split on steps).
fn segments(
    points: impl Iterator<Item = (f64, f64)>,
    max_jump: Option<f64>,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for (t, v) in points {
        if !(t.is_finite() && v.is_finite()) {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            continue;
        }
        let jump = match (current.last(), max_jump) {
            (Some(&(_, prev)), Some(max)) => (v - prev).abs() > max,
            _ => false,
        };
        if jump {
            out.push(std::mem::take(&mut current));
        }
        current.push((t, v));
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

fn state_panels(run: &RunData) -> [Panel; 4] {
    let line = |label, color, dashed, segments| Line {
        label,
        color,
        dashed,
        segments,
    };
    let own = |f: fn(&crate::run_data::OwnSample) -> f64| {
        segments(run.own.iter().map(move |s| (s.t_s, f(s))), None)
    };
    let refs = |f: fn(&crate::run_data::RefSample) -> f64| {
        segments(run.refs.iter().map(move |s| (s.t_s, f(s))), None)
    };

    // Heading: state wrapped to [-180, 180); reference moved to within ±180 of the state nearest in
    // time, so both sit on the same branch and a wrap shows as a break in both lines.
    let psi_deg: Vec<(f64, f64)> = run
        .own
        .iter()
        .map(|s| (s.t_s, wrap_deg(s.heading_rad.to_degrees())))
        .collect();
    let psi_des_deg = run.refs.iter().map(|r| {
        let des = r.heading_des_rad.to_degrees();
        let v = match nearest_in_time(&psi_deg, r.t_s) {
            Some(state) => state + wrap_deg(des - state),
            None => wrap_deg(des),
        };
        (r.t_s, v)
    });
    let psi_state = segments(psi_deg.iter().copied(), Some(180.0));
    let psi_ref = segments(psi_des_deg, Some(180.0));

    let has_refs = !run.refs.is_empty();
    let with_ref = |state: Line, reference: Line| {
        if has_refs {
            vec![state, reference]
        } else {
            vec![state]
        }
    };
    [
        Panel {
            y_desc: "u [m/s]",
            min_half_span: 0.5,
            lines: with_ref(
                line("u", OWN_COLOR, false, own(|s| s.surge_mps)),
                line("u_des", REF_COLOR, true, refs(|r| r.surge_des_mps)),
            ),
        },
        Panel {
            y_desc: "v [m/s]",
            min_half_span: 0.2,
            lines: vec![line("v", OWN_COLOR, false, own(|s| s.sway_mps))],
        },
        Panel {
            y_desc: "r [deg/s]",
            min_half_span: 1.0,
            lines: with_ref(
                line(
                    "r",
                    OWN_COLOR,
                    false,
                    own(|s| s.yaw_rate_radps.to_degrees()),
                ),
                line(
                    "r_des",
                    REF_COLOR,
                    true,
                    refs(|r| r.yaw_rate_des_radps.to_degrees()),
                ),
            ),
        },
        Panel {
            y_desc: "psi [deg]",
            min_half_span: 5.0,
            lines: with_ref(
                line("psi", OWN_COLOR, false, psi_state),
                line("psi_des", REF_COLOR, true, psi_ref),
            ),
        },
    ]
}

/// The value of the sample nearest to `t_s` in time-ordered `(t, v)` pairs.
fn nearest_in_time(samples: &[(f64, f64)], t_s: f64) -> Option<f64> {
    let i = samples.partition_point(|s| s.0 < t_s);
    let after = samples.get(i);
    let before = i.checked_sub(1).and_then(|j| samples.get(j));
    match (before, after) {
        (Some(b), Some(a)) => Some(if t_s - b.0 <= a.0 - t_s { b.1 } else { a.1 }),
        (Some(s), None) | (None, Some(s)) => Some(s.1),
        (None, None) => None,
    }
    .filter(|v| v.is_finite())
}

fn time_range(run: &RunData) -> Range<f64> {
    let times = run
        .own
        .iter()
        .map(|s| s.t_s)
        .chain(run.refs.iter().map(|r| r.t_s))
        .filter(|t| t.is_finite());
    let (lo, hi) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
        (lo.min(t), hi.max(t))
    });
    if lo.is_finite() && hi > lo {
        lo..hi
    } else if lo.is_finite() {
        lo..lo + 1.0
    } else {
        0.0..1.0
    }
}

fn value_range(panel: &Panel) -> Range<f64> {
    let values = panel
        .lines
        .iter()
        .flat_map(|l| l.segments.iter().flatten().map(|p| p.1));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let (mid, half) = if lo <= hi {
        (
            (lo + hi) / 2.0,
            ((hi - lo) / 2.0 * 1.1).max(panel.min_half_span),
        )
    } else {
        (0.0, panel.min_half_span)
    };
    mid - half..mid + half
}

fn render_states<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    run: &RunData,
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = if text {
        root.titled(&title_of("States", run), (FONT, 26))?
    } else {
        root.clone()
    };
    let t_range = time_range(run);
    let panels = state_panels(run);
    let areas = area.split_evenly((panels.len(), 1));
    let last = panels.len() - 1;
    for (k, (panel, panel_area)) in panels.iter().zip(&areas).enumerate() {
        let y_range = value_range(panel);
        let mut chart = chart_builder(panel_area, text, 45, 80)
            .build_cartesian_2d(t_range.clone(), y_range.clone())?;
        if text {
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_desc)
                .x_labels(15)
                .y_labels(6)
                .x_label_formatter(&tick_label)
                .y_label_formatter(&tick_label)
                .max_light_lines(4)
                .light_line_style(GRID_COLOR.mix(0.6))
                .bold_line_style(GRID_COLOR)
                .label_style((FONT, 15))
                .axis_desc_style((FONT, 17));
            if k == last {
                mesh.x_desc("time [s]");
            }
            mesh.draw()?;
        } else {
            draw_plain_grid(&mut chart, &t_range, &y_range)?;
        }
        let mut has_legend = false;
        for line in &panel.lines {
            let style = line.color.stroke_width(2);
            for (j, seg) in line.segments.iter().enumerate() {
                let anno = if line.dashed {
                    chart.draw_series(DashedLineSeries::new(seg.iter().copied(), 10, 5, style))?
                } else {
                    chart.draw_series(LineSeries::new(seg.iter().copied(), style))?
                };
                // One legend entry per line, not per segment.
                if j == 0 {
                    anno.label(line.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                    has_legend = true;
                }
            }
        }
        if text && has_legend {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 15))
                .draw()?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_data::{OwnSample, RefSample, TargetSample, TargetTrack};
    use std::f64::consts::PI;

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

    /// Scenario 1 (head-on) shaped run: OS NE-bound at 7 m/s with a starboard deviation, TS reciprocal.
    fn synthetic_run(with_target: bool, with_refs: bool) -> RunData {
        let (n0, e0): (f64, f64) = (6_957_500.0, 39_500.0);
        let dt_s = 0.5;
        let path_rad = PI / 4.0;
        let (mut n, mut e, mut psi) = (n0, e0, path_rad);
        let mut own = Vec::new();
        let mut refs = Vec::new();
        for k in 0..=600 {
            let t_s = k as f64 * dt_s;
            let psi_des = if (100.0..180.0).contains(&t_s) {
                path_rad + 35f64.to_radians()
            } else {
                path_rad - (0.004 * ((e - e0) - (n - n0))).atan()
            };
            let r = 0.1 * (psi_des - psi);
            own.push(OwnSample {
                t_s,
                north_m: n,
                east_m: e,
                heading_rad: psi,
                surge_mps: 7.0 - 0.3 * r.abs(),
                sway_mps: -0.5 * r,
                yaw_rate_radps: r,
            });
            refs.push(RefSample {
                t_s,
                heading_des_rad: psi_des,
                surge_des_mps: 7.0,
                yaw_rate_des_radps: 0.12 * (psi_des - psi),
            });
            psi += r * dt_s;
            n += 7.0 * psi.cos() * dt_s;
            e += 7.0 * psi.sin() * dt_s;
        }
        let targets = if with_target {
            let samples = (0..=600)
                .map(|k| {
                    let t_s = k as f64 * dt_s;
                    let d = 7.0 * t_s / 2f64.sqrt();
                    TargetSample {
                        t_s,
                        north_m: 6_959_500.0 - d,
                        east_m: 41_500.0 - d,
                        heading_rad: 1.25 * PI,
                        speed_mps: 7.0,
                    }
                })
                .collect();
            vec![TargetTrack {
                id: 1,
                length_m: 8.45,
                samples,
                waypoints: vec![[6_959_500.0, 41_500.0], [6_957_500.0, 39_500.0]],
            }]
        } else {
            Vec::new()
        };
        RunData {
            scenario: "head-on".into(),
            controller: "pid".into(),
            clock: "lockstep".into(),
            own,
            refs: if with_refs { refs } else { Vec::new() },
            targets,
            own_waypoints: vec![[n0, e0], [6_959_500.0, 41_500.0]],
            own_length_m: 8.45,
            wall_time_s: 3.0,
            completed: true,
            ..Default::default()
        }
    }

    fn test_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "fairway-recorder-plots-{name}-{}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn assert_png(path: &Path, (w, h): (u32, u32)) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.len() > 1000,
            "{} is only {} bytes",
            path.display(),
            bytes.len()
        );
        assert_eq!(bytes[..8], PNG_SIGNATURE);
        // IHDR width and height, big-endian, at bytes 16..24.
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), w);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), h);
    }

    fn write_both(run: &RunData, dir: &Path) {
        let (traj, states) = (dir.join("trajectory.png"), dir.join("states.png"));
        plot_trajectory(run, &traj).unwrap();
        plot_states(run, &states).unwrap();
        assert_png(&traj, TRAJECTORY_SIZE_PX);
        assert_png(&states, STATES_SIZE_PX);
    }

    #[test]
    fn writes_pngs_for_run_with_target() {
        let dir = test_dir("target");
        write_both(&synthetic_run(true, true), &dir);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn writes_pngs_without_targets_and_refs() {
        let dir = test_dir("bare");
        write_both(&synthetic_run(false, false), &dir);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn empty_run_draws_an_empty_frame() {
        let dir = test_dir("empty");
        write_both(&RunData::default(), &dir);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn renders_without_text_for_missing_font() {
        for run in [synthetic_run(true, true), RunData::default()] {
            let (w, h) = TRAJECTORY_SIZE_PX;
            let mut buf = vec![0u8; (w * h * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                render_trajectory(&root, &run, None, false).unwrap();
                root.present().unwrap();
            }
            // Something other than the white background was drawn (grid, frame).
            assert!(buf.iter().any(|&b| b != 255));
            let (w, h) = STATES_SIZE_PX;
            let mut buf = vec![0u8; (w * h * 3) as usize];
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            render_states(&root, &run, false).unwrap();
            root.present().unwrap();
        }
    }

    #[test]
    fn unwritable_path_is_an_error_not_a_panic() {
        let path = Path::new("/nonexistent-fairway-dir/trajectory.png");
        let err = plot_trajectory(&RunData::default(), path).unwrap_err();
        assert!(err.to_string().contains("trajectory.png"));
        assert!(plot_states(&RunData::default(), path).is_err());
    }

    #[test]
    fn equal_aspect_gives_same_metres_per_pixel() {
        let (x, y) = equal_aspect(Some([0.0, 2000.0, -100.0, 300.0]), 850, 780);
        let (mx, my) = ((x.end - x.start) / 850.0, (y.end - y.start) / 780.0);
        assert!((mx - my).abs() < 1e-9 * mx);
        assert!(x.start < 0.0 && x.end > 2000.0 && y.start < -100.0 && y.end > 300.0);
        // Degenerate input still gives a usable, finite range.
        let (x, y) = equal_aspect(None, 0, 0);
        assert!(x.end - x.start >= 100.0 && y.end > y.start);
    }

    #[test]
    fn origin_is_rounded_start_for_utm_sized_coordinates() {
        let run = synthetic_run(false, false);
        let o = Origin::of(&run);
        assert_eq!((o.north_m, o.east_m), (6_957_500.0, 39_500.0));
        let (x, y) = o.labels();
        assert_eq!(x, "East - 39500 [m]");
        assert_eq!(y, "North - 6957500 [m]");
        let small = Origin::of(&RunData::default());
        assert_eq!(small.labels().0, "East [m]");
    }

    #[test]
    fn heading_reference_follows_state_branch_across_180() {
        // Heading sweeps from 170 to 190 deg; the reference is 5 deg ahead of it.
        let own: Vec<_> = (0..=20)
            .map(|k| OwnSample {
                t_s: k as f64,
                heading_rad: (170.0 + k as f64).to_radians(),
                ..Default::default()
            })
            .collect();
        let refs = own
            .iter()
            .map(|s| RefSample {
                t_s: s.t_s,
                heading_des_rad: s.heading_rad + 5f64.to_radians(),
                ..Default::default()
            })
            .collect();
        let run = RunData {
            own,
            refs,
            ..Default::default()
        };
        let psi = &state_panels(&run)[3];
        let (state, reference) = (&psi.lines[0], &psi.lines[1]);
        // Both break once at the wrap, and never jump within a segment.
        assert_eq!(state.segments.len(), 2);
        assert_eq!(reference.segments.len(), 2);
        for line in [state, reference] {
            for seg in &line.segments {
                assert!(seg.windows(2).all(|w| (w[1].1 - w[0].1).abs() < 2.0));
            }
        }
        // Everywhere the reference is drawn 5 deg from the state, never 355.
        let s_pts: Vec<_> = state.segments.iter().flatten().collect();
        let r_pts: Vec<_> = reference.segments.iter().flatten().collect();
        for (s, r) in s_pts.iter().zip(&r_pts) {
            assert!(
                ((r.1 - s.1) - 5.0).abs() < 1e-6,
                "state {} ref {}",
                s.1,
                r.1
            );
        }
    }

    #[test]
    fn panels_omit_references_when_absent() {
        let panels = state_panels(&synthetic_run(false, false));
        assert!(panels.iter().all(|p| p.lines.len() == 1));
        let panels = state_panels(&synthetic_run(false, true));
        assert_eq!(panels.iter().map(|p| p.lines.len()).sum::<usize>(), 7);
    }

    #[test]
    fn segments_break_on_nan_and_jumps() {
        let pts = [
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, 300.0),
            (4.0, 301.0),
        ];
        let segs = segments(pts.into_iter(), Some(180.0));
        assert_eq!(segs.len(), 3);
        assert_eq!(segments(pts.into_iter(), None).len(), 2);
    }

    #[test]
    fn grid_ticks_are_round_and_inside() {
        assert_eq!(
            grid_ticks(&(0.0..10.0)),
            (0..=10).map(f64::from).collect::<Vec<_>>()
        );
        let t = grid_ticks(&(-130.0..870.0));
        assert!(t
            .iter()
            .all(|v| (-130.0..=870.0).contains(v) && v % 100.0 == 0.0));
        assert!(grid_ticks(&(1.0..1.0)).is_empty());
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(&200.0), "200");
        assert_eq!(tick_label(&6.800000000000001), "6.8");
        assert_eq!(tick_label(&-1e-12), "0");
        assert_eq!(tick_label(&-2.5), "-2.5");
    }

    #[test]
    fn heading_triangle_points_along_heading() {
        assert_eq!(heading_triangle(0.0)[0], (0, -11)); // North is up.
        assert_eq!(heading_triangle(PI / 2.0)[0], (11, 0)); // East is right.
    }

    #[test]
    fn the_chart_is_drawn_inside_the_window_only() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/charts/archipelago.geojson");
        let hazards = fairway_charts::Chart::load(&path, &Default::default())
            .unwrap()
            .hazards();
        // A straight run past Storholmen (land round N 1750, E 700, in its shallow rim) and the
        // shoal (N 1000, E 200).
        let run_past = |from: [f64; 2], to: [f64; 2]| RunData {
            own: (0..=100)
                .map(|k| {
                    let s = k as f64 / 100.0;
                    OwnSample {
                        t_s: k as f64,
                        north_m: from[0] + s * (to[0] - from[0]),
                        east_m: from[1] + s * (to[1] - from[1]),
                        ..Default::default()
                    }
                })
                .collect(),
            own_waypoints: vec![from, to],
            ..Default::default()
        };
        let count = |run: &RunData| {
            let (w, h) = TRAJECTORY_SIZE_PX;
            let mut buf = vec![0u8; (w * h * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                render_trajectory(&root, run, Some(&hazards), false).unwrap();
                root.present().unwrap();
            }
            let n = |c: RGBColor| {
                buf.chunks_exact(3)
                    .filter(|p| *p == [c.0, c.1, c.2])
                    .count()
            };
            (n(LAND_COLOR), n(SHALLOW_COLOR))
        };
        let (land, shallow) = count(&run_past([800.0, 100.0], [2400.0, 100.0]));
        assert!(
            land > 1000 && shallow > 1000,
            "land {land}, shallow {shallow}"
        );
        // Far out in open water in the south-west: nothing of the islets shows.
        assert_eq!(
            count(&run_past([-400.0, -1400.0], [-300.0, -1300.0])),
            (0, 0)
        );
    }

    /// Writes sample plots to /tmp/fairway-recorder-sample for a visual check:
    /// `cargo test --release -p fairway-recorder -- --ignored write_sample_plots`.
    #[test]
    #[ignore]
    fn write_sample_plots() {
        let dir = Path::new("/tmp/fairway-recorder-sample");
        std::fs::create_dir_all(dir).unwrap();
        write_both(&synthetic_run(true, true), dir);
        let no_text = dir.join("trajectory-no-text.png");
        let root = BitMapBackend::new(&no_text, TRAJECTORY_SIZE_PX).into_drawing_area();
        render_trajectory(&root, &synthetic_run(true, true), None, false).unwrap();
        root.present().unwrap();
    }
}
