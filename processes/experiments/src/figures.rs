//! The report's figures: time-series panels and map snapshots, drawn with plotters into PNG.
//!
//! Text needs a TrueType font, registered once per process as plotters' `sans-serif`, found as the
//! recorder finds it: the file named by `FAIRWAY_PLOT_FONT`, else DejaVu Sans at its usual
//! places. Without one the figures are drawn without text (a missing font never fails a report).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const FONT: &str = "sans-serif";
const FONT_CANDIDATES: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Colours of the controllers (`nmpc`, `nmpc-no-observer`, `pid`) and of further lines.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(20, 60, 220),
    RGBColor(240, 130, 0),
    RGBColor(110, 110, 110),
    RGBColor(200, 20, 20),
    RGBColor(0, 150, 120),
    RGBColor(150, 0, 160),
];

/// A figure could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write figure {path}: {message}")]
pub struct FigureError {
    /// The file.
    pub path: PathBuf,
    /// plotters' error, as text.
    pub message: String,
}

/// Registers the font on first call; whether text can be drawn.
pub fn text_available() -> bool {
    static LOADED: OnceLock<bool> = OnceLock::new();
    *LOADED.get_or_init(|| {
        let env = std::env::var_os("FAIRWAY_PLOT_FONT").map(PathBuf::from);
        for path in env
            .into_iter()
            .chain(FONT_CANDIDATES.iter().map(PathBuf::from))
        {
            if let Ok(bytes) = std::fs::read(&path) {
                // plotters keeps `&'static` font bytes: leaked once per process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if register_font(FONT, FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (references, the truth).
    pub dashed: bool,
    /// `(x, y)` points.
    pub points: Vec<(f64, f64)>,
}

/// One panel of a time-series figure.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Y axis label (with unit).
    pub y_label: String,
    /// Lines.
    pub lines: Vec<Line>,
    /// Horizontal reference lines `(y, label)`, drawn thin and dashed black.
    pub levels: Vec<(f64, String)>,
    /// Shaded x spans `(from, to, colour)`.
    pub spans: Vec<(f64, f64, RGBColor)>,
}

fn err(path: &Path, e: impl std::fmt::Display) -> FigureError {
    FigureError {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn range_of(values: impl Iterator<Item = f64>, pad: f64) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-9);
    let p = span * pad;
    if span < 1e-6 {
        lo - 1.0..hi + 1.0
    } else {
        lo - p..hi + p
    }
}

/// Writes panels stacked vertically over a shared x axis (`x_label`) to `path`.
///
/// # Errors
/// [`FigureError`] when the image cannot be drawn or written.
pub fn panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    size_px: (u32, u32),
) -> Result<(), FigureError> {
    let text = text_available();
    let root = BitMapBackend::new(path, size_px).into_drawing_area();
    draw_panels(&root, title, x_label, panels, text)
        .and_then(|()| root.present())
        .map_err(|e| err(path, e))
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = if text {
        root.titled(title, (FONT, 24))?
    } else {
        root.clone()
    };
    let x_range = range_of(
        panels
            .iter()
            .flat_map(|p| p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.0))),
        0.0,
    );
    let areas = area.split_evenly((panels.len().max(1), 1));
    for (k, (panel, a)) in panels.iter().zip(&areas).enumerate() {
        let y_range = range_of(
            panel
                .lines
                .iter()
                .flat_map(|l| l.points.iter().map(|q| q.1))
                .chain(panel.levels.iter().map(|l| l.0)),
            0.08,
        );
        let mut builder = ChartBuilder::on(a);
        builder.margin(8);
        if text {
            builder.x_label_area_size(40).y_label_area_size(80);
        }
        let mut chart = builder.build_cartesian_2d(x_range.clone(), y_range.clone())?;
        if text {
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_label.as_str())
                .x_labels(12)
                .y_labels(6)
                .max_light_lines(2)
                .light_line_style(RGBColor(240, 240, 240))
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16));
            if k + 1 == panels.len() {
                mesh.x_desc(x_label);
            }
            mesh.draw()?;
        }
        for &(a, b, c) in &panel.spans {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, y_range.start), (b, y_range.end)],
                c.mix(0.15).filled(),
            )))?;
        }
        for (y, label) in &panel.levels {
            let style = BLACK.mix(0.6).stroke_width(1);
            let anno = chart.draw_series(DashedLineSeries::new(
                [(x_range.start, *y), (x_range.end, *y)],
                6,
                6,
                style,
            ))?;
            anno.label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        for line in &panel.lines {
            let style = line.color.stroke_width(2);
            let pts = line.points.iter().copied().filter(|p| p.1.is_finite());
            let anno = if line.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            anno.label(line.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        if text && (!panel.lines.is_empty() || !panel.levels.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 14))
                .draw()?;
        }
    }
    Ok(())
}

/// One ship's track on a map snapshot.
#[derive(Debug, Clone)]
pub struct Track {
    /// Label (`OS`, `TS 1`).
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// `(t_s, north_m, east_m)` over the whole run.
    pub points: Vec<(f64, f64, f64)>,
}

/// The square map view of snapshots: `(east range, north range)` relative to `origin` \[m\],
/// covering every track point and the planned path with a margin, equal scale.
pub fn snapshot_view(
    tracks: &[Track],
    planned: &[[f64; 2]],
    origin: [f64; 2],
) -> (Range<f64>, Range<f64>) {
    let all: Vec<(f64, f64)> = tracks
        .iter()
        .flat_map(|t| t.points.iter().map(|p| (p.2, p.1)))
        .chain(planned.iter().map(|p| (p[1], p[0])))
        .map(|(e, n)| (e - origin[1], n - origin[0]))
        .collect();
    let xr = range_of(all.iter().map(|p| p.0), 0.08);
    let yr = range_of(all.iter().map(|p| p.1), 0.08);
    let half = ((xr.end - xr.start).max(yr.end - yr.start)) / 2.0;
    let (cx, cy) = ((xr.start + xr.end) / 2.0, (yr.start + yr.end) / 2.0);
    (cx - half..cx + half, cy - half..cy + half)
}

/// Writes `times.len()` map panels side by side: each shows every track up to that time, the
/// ships' positions then (filled circles), the planned path dashed and land in brown: `land` holds
/// the centres `[north_m, east_m]` of square cells of side `cell_m` inside a hazard. East right,
/// North up, equal scale ([`snapshot_view`]), relative to `origin` (north, east).
///
/// # Errors
/// [`FigureError`] when the image cannot be drawn or written.
#[allow(clippy::too_many_arguments)]
pub fn snapshots(
    path: &Path,
    title: &str,
    tracks: &[Track],
    planned: &[[f64; 2]],
    land: (&[[f64; 2]], f64),
    times: &[f64],
    origin: [f64; 2],
    size_px: (u32, u32),
) -> Result<(), FigureError> {
    let text = text_available();
    let root = BitMapBackend::new(path, size_px).into_drawing_area();
    draw_snapshots(&root, title, tracks, planned, land, times, origin, text)
        .and_then(|()| root.present())
        .map_err(|e| err(path, e))
}

#[allow(clippy::too_many_arguments)]
fn draw_snapshots<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    tracks: &[Track],
    planned: &[[f64; 2]],
    (land, cell_m): (&[[f64; 2]], f64),
    times: &[f64],
    origin: [f64; 2],
    text: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = if text {
        root.titled(title, (FONT, 24))?
    } else {
        root.clone()
    };
    let xy = |n: f64, e: f64| (e - origin[1], n - origin[0]);
    let (xr, yr) = snapshot_view(tracks, planned, origin);
    let areas = area.split_evenly((1, times.len().max(1)));
    for (&t, a) in times.iter().zip(&areas) {
        let mut builder = ChartBuilder::on(a);
        builder.margin(10);
        if text {
            builder
                .caption(format!("t = {t:.0} s"), (FONT, 18))
                .x_label_area_size(35)
                .y_label_area_size(55);
        }
        let mut chart = builder.build_cartesian_2d(xr.clone(), yr.clone())?;
        if text {
            chart
                .configure_mesh()
                .x_desc(format!("East - {:.0} [m]", origin[1]))
                .y_desc(format!("North - {:.0} [m]", origin[0]))
                .x_labels(5)
                .y_labels(5)
                .max_light_lines(1)
                .light_line_style(RGBColor(240, 240, 240))
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 13))
                .draw()?;
        }
        let brown = RGBColor(150, 90, 40);
        let h = cell_m / 2.0;
        chart.draw_series(land.iter().map(|p| {
            let (x, y) = xy(p[0], p[1]);
            Rectangle::new([(x - h, y - h), (x + h, y + h)], brown.mix(0.45).filled())
        }))?;
        chart.draw_series(DashedLineSeries::new(
            planned.iter().map(|p| xy(p[0], p[1])),
            8,
            6,
            BLACK.mix(0.5).stroke_width(1),
        ))?;
        for tr in tracks {
            let upto: Vec<(f64, f64)> = tr
                .points
                .iter()
                .filter(|p| p.0 <= t)
                .map(|p| xy(p.1, p.2))
                .collect();
            let style = tr.color.stroke_width(2);
            let anno = chart.draw_series(LineSeries::new(upto.iter().copied(), style))?;
            anno.label(tr.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, style.filled()));
            if let Some(&p) = upto.last() {
                chart.draw_series(std::iter::once(Circle::new(p, 6, tr.color.filled())))?;
            }
        }
        if text {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 13))
                .draw()?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_png(path: &Path) -> bool {
        std::fs::read(path).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n"))
    }

    #[test]
    fn panels_and_snapshots_write_pngs_and_a_bad_path_is_an_error() {
        let dir = std::env::temp_dir().join(format!("fw-exp-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let line = Line {
            label: "u".into(),
            color: PALETTE[0],
            dashed: false,
            points: (0..100)
                .map(|i| (i as f64, (i as f64 * 0.1).sin()))
                .collect(),
        };
        let panel = Panel {
            y_label: "u [m/s]".into(),
            lines: vec![line],
            levels: vec![(0.5, "plan".into())],
            spans: vec![(10.0, 20.0, PALETTE[3])],
        };
        let p = dir.join("p.png");
        panels(
            &p,
            "t",
            "time [s]",
            &[panel.clone(), Panel::default()],
            (600, 400),
        )
        .unwrap();
        assert!(is_png(&p));
        let track = Track {
            label: "OS".into(),
            color: PALETTE[0],
            points: (0..50).map(|i| (i as f64, i as f64 * 7.0, 0.0)).collect(),
        };
        let s = dir.join("s.png");
        let land = [[100.0, 20.0], [105.0, 20.0]];
        let planned = [[0.0, 0.0], [350.0, 0.0]];
        let (xr, yr) = snapshot_view(std::slice::from_ref(&track), &planned, [0.0, 0.0]);
        assert!(((xr.end - xr.start) - (yr.end - yr.start)).abs() < 1e-9);
        assert!(yr.start < 0.0 && yr.end > 350.0);
        snapshots(
            &s,
            "t",
            &[track],
            &planned,
            (&land, 5.0),
            &[10.0, 30.0, 49.0],
            [0.0, 0.0],
            (900, 350),
        )
        .unwrap();
        assert!(is_png(&s));
        let e = panels(
            Path::new("/nonexistent/dir/p.png"),
            "t",
            "x",
            &[panel],
            (100, 100),
        );
        assert!(e
            .unwrap_err()
            .to_string()
            .contains("/nonexistent/dir/p.png"));
        let _ = std::fs::remove_dir_all(dir);
    }
}
