//! The shipped Ålesund chart (`config/charts/alesund-kartverket`) is the clip of Kartverket's
//! chart in `../shared/data` that `fairway-chart-clip` makes for the shipped scenarios, byte for
//! byte, and it answers every grounding query inside its box as the full chart does.

mod common;

use fairway_charts::{Bounds, Chart, ChartOptions, Hazards, PointNe};
use fairway_experiments::chart_clip::{self, DEFAULT_MARGIN_M};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped() -> PathBuf {
    repo().join("config/charts/alesund-kartverket")
}

/// The shipped scenarios whose chart is the shipped Ålesund clip, sorted.
fn scenarios_on_the_clip() -> Vec<PathBuf> {
    let shipped = std::fs::canonicalize(shipped()).unwrap();
    let mut out: Vec<PathBuf> = std::fs::read_dir(repo().join("config/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let s = fairway_scenario::Scenario::parse(&text, p).unwrap();
            s.chart.is_some_and(|c| {
                std::fs::canonicalize(p.parent().unwrap().join(&c.path)).ok()
                    == Some(shipped.clone())
            })
        })
        .collect();
    out.sort();
    out
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_shipped_chart_is_the_reproducible_clip_for_the_shipped_scenarios() {
    let Some(full) = common::shared_data("charts/alesund-kartverket") else {
        return;
    };
    let scenarios = scenarios_on_the_clip();
    assert!(
        scenarios.len() >= 8,
        "scenarios 1-6 and the stand-on ones run on the shipped chart: {scenarios:?}"
    );
    let bounds = chart_clip::scenario_box(&scenarios, DEFAULT_MARGIN_M).unwrap();
    let out = std::env::temp_dir().join(format!("fairway-chart-clip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut report = chart_clip::clip_seacharts(&full, &out, bounds).unwrap();
    report.margin_m = Some(DEFAULT_MARGIN_M);
    report.scenarios = chart_clip::file_names(&scenarios);
    chart_clip::write_report(&out, &report).unwrap();

    let made = files(&out);
    let mut ship = files(&shipped());
    ship.retain(|f| f != Path::new("ATTRIBUTION.md"));
    assert_eq!(made, ship, "the same files");
    for f in &made {
        assert!(
            std::fs::read(out.join(f)).unwrap() == std::fs::read(shipped().join(f)).unwrap(),
            "{} differs from a fresh clip: rerun fairway-chart-clip (see its docs)",
            f.display()
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// Distance from `p` to the nearest side of `b` (positive inside).
fn inside_by(b: &Bounds, p: PointNe) -> f64 {
    (p[0] - b.min_north_m)
        .min(b.max_north_m - p[0])
        .min(p[1] - b.min_east_m)
        .min(b.max_east_m - p[1])
}

/// Checks the three queries at `points` where the clip can know the answer; returns how many
/// points each check covered.
fn same_answers(full: &Hazards, clip: &Hazards, b: &Bounds, points: &[PointNe]) -> [usize; 3] {
    const TOL_M: f64 = 1e-6;
    // Where two layers repeat a coast with vertices micrometres apart, which copy of a vertex
    // the boundary keeps depends on the index grid, whose cells follow the frame: the k closest
    // then differ by that much.
    const K_TOL_M: f64 = 1e-3;
    let mut checked = [0; 3];
    for &p in points {
        let room = inside_by(b, p);
        if room < 1.0 {
            continue;
        }
        assert_eq!(full.contains(p), clip.contains(p), "aground at {p:?}");
        checked[0] += 1;
        match (full.closest(p), clip.closest(p)) {
            // nothing to find (all of the frame is hazard): nothing in the clip either
            (None, c) => assert_eq!(c, None, "closest at {p:?}"),
            (Some(f), c) if f.0 < room - TOL_M => {
                let c = c.unwrap_or_else(|| panic!("closest at {p:?}: full {f:?}, clip none"));
                assert!(
                    (f.0 - c.0).abs() < TOL_M
                        && (f.1[0] - c.1[0]).abs() < TOL_M
                        && (f.1[1] - c.1[1]).abs() < TOL_M,
                    "closest at {p:?}: full {f:?}, clip {c:?}"
                );
                checked[1] += 1;
            }
            // the answer lies beyond the box edge: the clip cannot know it
            (Some(_), _) => {}
        }
        if room > 1000.0 + TOL_M {
            let f = full.k_closest_within(p, 8, 1000.0);
            let c = clip.k_closest_within(p, 8, 1000.0);
            let same = f.len() == c.len()
                && f.iter().zip(&c).all(|(a, b)| {
                    (a.0 - b.0).abs() < K_TOL_M
                        && (a.1[0] - b.1[0]).abs() < K_TOL_M
                        && (a.1[1] - b.1[1]).abs() < K_TOL_M
                });
            assert!(same, "k closest at {p:?}:\n  full {f:?}\n  clip {c:?}");
            checked[2] += 1;
        }
    }
    checked
}

#[test]
fn the_clip_answers_grounding_queries_as_the_full_chart_inside_its_box() {
    let Some(full_path) = common::shared_data("charts/alesund-kartverket") else {
        return;
    };
    let options = ChartOptions::default();
    let full = Chart::load(&full_path, &options).unwrap();
    let clip = Chart::load(shipped(), &options).unwrap();
    let b = clip.bounds();
    let scenarios = scenarios_on_the_clip();
    let wanted = chart_clip::scenario_box(&scenarios, DEFAULT_MARGIN_M).unwrap();
    let expected = chart_clip::intersection(&wanted, &full.bounds());
    assert_eq!(Some(b), expected, "the frame of the clip is the box");
    let mut rng = StdRng::seed_from_u64(9);
    let points: Vec<PointNe> = (0..20_000)
        .map(|_| {
            [
                rng.gen_range(b.min_north_m..b.max_north_m),
                rng.gen_range(b.min_east_m..b.max_east_m),
            ]
        })
        .collect();
    // The Telemetron's 1 m first, then depths that make every other layer the safe water, and
    // one deeper than the deepest (all of the frame is hazard).
    for depth in [1.0, 0.0, 3.0, 7.5, 15.0, 40.0, 80.0, 150.0, 300.0, 400.0] {
        let (f, c) = (full.hazards_at(depth), clip.hazards_at(depth));
        let [aground, closest, k_closest] = same_answers(&f, &c, &b, &points);
        assert!(
            aground > 19_000,
            "safety depth {depth}: {aground} points inside"
        );
        if depth <= 40.0 {
            assert!(
                closest > 10_000 && k_closest > 5_000,
                "safety depth {depth}: too few answers checked ({closest} closest, {k_closest} k closest)"
            );
        }
    }
}
