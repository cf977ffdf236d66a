//! `report.md` of the paper's experiments: the metrics table, the claims checked against it, and
//! the figures, from a folder of finished runs.
//!
//! Each run folder needs `summary.json` (the metrics), `scenario.toml` (the scenario as run: path,
//! speed plan, guidance ranges, chart) and `run.mcap` (the series). Whatever is missing or broken
//! is named in the report's "Problems" section and the numbers that depended on it stay empty; the
//! report is still written.

use crate::claims::{self, RunNumbers, CONTROLLERS, DISTURBANCE_SCENARIO, PAPER_SCENARIOS};
use crate::figures::{self, Line, Panel, Track, PALETTE};
use crate::runs::RunRecord;
use crate::series::{derive, Derived, RunSeries, ScenarioFacts};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A run with what the report derived from it.
pub struct AnalysedRun {
    /// The run.
    pub record: RunRecord,
    /// Facts of its scenario (from `scenario.toml`).
    pub facts: Option<ScenarioFacts>,
    /// Its series.
    pub series: Option<RunSeries>,
    /// Derived series and numbers.
    pub derived: Option<Derived>,
    /// Problems met reading it.
    pub problems: Vec<String>,
}

impl AnalysedRun {
    fn numbers(&self) -> RunNumbers {
        let d = self.derived.as_ref();
        RunNumbers {
            scenario: self.record.scenario.clone(),
            controller: self.record.controller.clone(),
            status: self.record.status_text(),
            summary: self.record.summary().cloned(),
            speed_plan_mps: self.facts.as_ref().map(|f| f.speed_plan_mps),
            min_surge_near_target_mps: d.and_then(|d| d.min_surge_near_target_mps),
            min_surge_near_land_mps: d.and_then(|d| d.min_surge_near_land_mps),
            cross_track_steady_m: d.and_then(|d| d.cross_track_steady_m),
            field_speed_at_target_mps: self.field_speed(|s| s.min_target_distance_m, false),
            field_speed_at_land_mps: self.field_speed(|s| s.min_grounding_distance_m, true),
        }
    }

    fn field_speed(
        &self,
        closest: fn(&crate::runs::Summary) -> Option<f64>,
        land: bool,
    ) -> Option<f64> {
        let d = closest(self.record.summary()?)?;
        Some(self.facts.as_ref()?.field_speed_mps(d, land))
    }
}

/// Charts loaded once per path.
#[derive(Default)]
struct ChartCache {
    hazards: BTreeMap<PathBuf, Result<fairway_charts::Hazards, String>>,
}

impl ChartCache {
    fn get(
        &mut self,
        scenario: &fairway_scenario::Scenario,
    ) -> Result<Option<&fairway_charts::Hazards>, String> {
        let Some(chart) = &scenario.chart else {
            return Ok(None);
        };
        let entry = self.hazards.entry(chart.path.clone()).or_insert_with(|| {
            match fairway_scenario::convert::chart_hazards(scenario) {
                Ok(Some(h)) => Ok(h),
                Ok(None) => Err("no chart".into()),
                Err(e) => Err(e.to_string()),
            }
        });
        entry.as_ref().map(Some).map_err(Clone::clone)
    }
}

/// Reads the scenario, log and derived numbers of every run.
fn analyse(records: Vec<RunRecord>, charts: &mut ChartCache) -> Vec<AnalysedRun> {
    records
        .into_iter()
        .map(|record| {
            let mut a = AnalysedRun {
                record,
                facts: None,
                series: None,
                derived: None,
                problems: Vec::new(),
            };
            let Some(summary) = a.record.summary().cloned() else {
                return a;
            };
            let dir = a.record.dir.clone();
            let scenario = match fairway_scenario::Scenario::load(&dir.join("scenario.toml")) {
                Ok(s) => s,
                Err(e) => {
                    a.problems.push(e.to_string());
                    return a;
                }
            };
            let facts = ScenarioFacts::of(&scenario);
            let hazards = match charts.get(&scenario) {
                Ok(h) => h,
                Err(e) => {
                    a.problems.push(format!("chart: {e}"));
                    None
                }
            };
            match RunSeries::read(&dir.join("run.mcap")) {
                Ok(series) => {
                    a.derived = Some(derive(&series, &facts, summary.time_to_goal_s, hazards));
                    a.series = Some(series);
                }
                Err(e) => a.problems.push(e.to_string()),
            }
            a.facts = Some(facts);
            a
        })
        .collect()
}

fn f1(x: f64) -> String {
    format!("{x:.1}")
}

fn opt1(x: Option<f64>) -> String {
    x.map(f1).unwrap_or_else(|| "-".into())
}

fn opt2(x: Option<f64>) -> String {
    x.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into())
}

fn yes_no(b: Option<bool>) -> &'static str {
    match b {
        Some(true) => "**yes**",
        Some(false) => "no",
        None => "-",
    }
}

fn scenario_label(name: &str) -> String {
    match PAPER_SCENARIOS.iter().find(|s| s.name == name) {
        Some(s) => match s.number {
            Some(n) => format!("{n} {name}"),
            None => format!("D {name}"),
        },
        None => name.to_string(),
    }
}

/// The metrics table, scenario x controller.
pub fn metrics_table(runs: &[AnalysedRun]) -> String {
    let mut out = String::from(
        "| scenario | controller | status | collision | grounded | min dist target \\[m\\] | CPA per target | min dist land \\[m\\] | XTE mean / max / steady \\[m\\] | time to goal \\[s\\] | solve p50 / p99 \\[ms\\] | NMPC failures | min u near target / land \\[m/s\\] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for a in runs {
        let r = &a.record;
        let d = a.derived.as_ref();
        let cells: Vec<String> = match r.summary() {
            Some(s) => {
                let cpa = if s.targets.is_empty() {
                    "-".into()
                } else {
                    s.targets
                        .iter()
                        .map(|t| format!("TS{} {} m @ {} s", t.id, opt1(t.cpa_m), opt1(t.t_cpa_s)))
                        .collect::<Vec<_>>()
                        .join("<br>")
                };
                let x = &s.cross_track_error_m;
                let xte = format!(
                    "{} / {} / {}",
                    f1(x.mean_abs),
                    f1(x.max_abs),
                    opt1(d.and_then(|d| d.cross_track_steady_m))
                );
                let solve = s
                    .nmpc
                    .map(|n| {
                        format!(
                            "{} / {}",
                            opt2(Some(n.solve_ms.p50)),
                            opt2(Some(n.solve_ms.p99))
                        )
                    })
                    .unwrap_or_else(|| "-".into());
                let failures = s
                    .nmpc
                    .map(|n| format!("{} of {}", n.failures, n.solves))
                    .unwrap_or_else(|| "-".into());
                vec![
                    yes_no(Some(s.collision)).into(),
                    yes_no(s.grounded).into(),
                    opt1(s.min_target_distance_m),
                    cpa,
                    opt1(s.min_grounding_distance_m),
                    xte,
                    if s.goal_reached {
                        opt1(s.time_to_goal_s)
                    } else {
                        "not reached".into()
                    },
                    solve,
                    failures,
                    format!(
                        "{} / {}",
                        opt1(d.and_then(|d| d.min_surge_near_target_mps)),
                        opt1(d.and_then(|d| d.min_surge_near_land_mps))
                    ),
                ]
            }
            None => vec!["-".into(); 10],
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            scenario_label(&r.scenario),
            r.controller,
            r.status_text().replace('|', "\\|"),
            cells.join(" | ")
        );
    }
    out
}

fn find<'a>(runs: &'a [AnalysedRun], scenario: &str, controller: &str) -> Option<&'a AnalysedRun> {
    runs.iter()
        .find(|a| a.record.scenario == scenario && a.record.controller == controller)
}

fn disturbance_table(runs: &[AnalysedRun]) -> String {
    let mut out = String::from(
        "| controller | mean \\|XTE\\| \\[m\\] | max \\|XTE\\| \\[m\\] | steady state \\[m\\] | RMS \\[m\\] | status |\n|---|---|---|---|---|---|\n",
    );
    for c in CONTROLLERS {
        let a = find(runs, DISTURBANCE_SCENARIO, c);
        let x = a
            .and_then(|a| a.record.summary())
            .map(|s| s.cross_track_error_m);
        let _ = writeln!(
            out,
            "| {c} | {} | {} | {} | {} | {} |",
            opt1(x.map(|x| x.mean_abs)),
            opt1(x.map(|x| x.max_abs)),
            opt1(
                a.and_then(|a| a.derived.as_ref())
                    .and_then(|d| d.cross_track_steady_m)
            ),
            opt1(x.map(|x| x.rms)),
            a.map(|a| a.record.status_text())
                .unwrap_or_else(|| "no run".into())
        );
    }
    out
}

/// Figures written, `(file name, caption)`, and problems met.
#[derive(Default)]
struct Figures {
    written: Vec<(String, String)>,
    problems: Vec<String>,
}

impl Figures {
    fn add(
        &mut self,
        dir: &Path,
        name: String,
        caption: String,
        r: Result<(), figures::FigureError>,
    ) {
        match r {
            Ok(()) => self
                .written
                .push((format!("{}/{name}", dir_name(dir)), caption)),
            Err(e) => self.problems.push(e.to_string()),
        }
    }
}

fn dir_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn controller_color(c: &str) -> RGBColorOf {
    PALETTE[CONTROLLERS.iter().position(|x| *x == c).unwrap_or(3)]
}

type RGBColorOf = plotters::style::RGBColor;

fn observer_figure(runs: &[AnalysedRun], dir: &Path, figs: &mut Figures) {
    let Some(a) = find(runs, "combined-model-error", "nmpc") else {
        figs.problems
            .push("observer figure: no `combined-model-error` run with `nmpc`".into());
        return;
    };
    let Some(s) = &a.series else {
        figs.problems
            .push("observer figure: the combined run has no readable log".into());
        return;
    };
    let axes = ["surge [N]", "sway [N]", "yaw [N m]"];
    let panels: Vec<Panel> = (0..3)
        .map(|k| Panel {
            y_label: axes[k].into(),
            lines: vec![
                Line {
                    label: "true tau_d".into(),
                    color: PALETTE[3],
                    dashed: true,
                    points: s
                        .disturbance_true
                        .iter()
                        .map(|f| (f.t_s, f.force[k]))
                        .collect(),
                },
                Line {
                    label: "observed tau_hat".into(),
                    color: PALETTE[0],
                    dashed: false,
                    points: s
                        .disturbance_hat
                        .iter()
                        .map(|f| (f.t_s, if f.healthy { f.force[k] } else { f64::NAN }))
                        .collect(),
                },
            ],
            ..Default::default()
        })
        .collect();
    let name = "observer-disturbance.png".to_string();
    let r = figures::panels(
        &dir.join(&name),
        "Observed vs true disturbance (scenario 6, nmpc, 5 % model error)",
        "time [s]",
        &panels,
        (1200, 900),
    );
    figs.add(dir, name, "Observed disturbance tau_hat (solid) against the plant's true disturbance (dashed), combined scenario with the 5 % model error.".into(), r);
}

fn spans_of(d: &Derived) -> Vec<(f64, f64, RGBColorOf)> {
    d.near_target_spans
        .iter()
        .map(|&(a, b)| (a, b, PALETTE[3]))
        .chain(
            d.near_land_spans
                .iter()
                .map(|&(a, b)| (a, b, plotters::style::RGBColor(150, 90, 40))),
        )
        .collect()
}

fn states_figure(a: &AnalysedRun, dir: &Path, figs: &mut Figures) {
    let (Some(s), Some(d), Some(f)) = (&a.series, &a.derived, &a.facts) else {
        return;
    };
    let spans = spans_of(d);
    let series = |label: &str, g: fn(&crate::series::OwnSample) -> f64| Line {
        label: label.into(),
        color: PALETTE[0],
        dashed: false,
        points: s.own.iter().map(|o| (o.t_s, g(o))).collect(),
    };
    let mut u = Panel {
        y_label: "surge u [m/s]".into(),
        lines: vec![series("u", |o| o.surge_mps)],
        levels: vec![(
            f.speed_plan_mps,
            format!("speed plan {} m/s", f.speed_plan_mps),
        )],
        spans: spans.clone(),
    };
    if !s.surge_des.is_empty() {
        u.lines.push(Line {
            label: "u asked by guidance".into(),
            color: PALETTE[3],
            dashed: true,
            points: s.surge_des.clone(),
        });
    }
    let panels = [
        u,
        Panel {
            y_label: "sway v [m/s]".into(),
            lines: vec![series("v", |o| o.sway_mps)],
            spans: spans.clone(),
            ..Default::default()
        },
        Panel {
            y_label: "yaw rate r [deg/s]".into(),
            lines: vec![series("r", |o| o.yaw_rate_radps.to_degrees())],
            spans,
            ..Default::default()
        },
    ];
    let sc = &a.record.scenario;
    let name = format!("states-{sc}-{}.png", a.record.controller);
    let r = figures::panels(
        &dir.join(&name),
        &format!("u, v, r: {} ({})", scenario_label(sc), a.record.controller),
        "time [s]",
        &panels,
        (1200, 900),
    );
    figs.add(dir, name, format!("Surge, sway and yaw rate, {} with {}; shaded red: a target within {} m, brown: land within {} m.", scenario_label(sc), a.record.controller, f.r_safety_m, f.r_grounding_m), r);
}

fn distances_figure(runs: &[AnalysedRun], scenario: &str, dir: &Path, figs: &mut Figures) {
    let mut target = Panel {
        y_label: "nearest target [m]".into(),
        ..Default::default()
    };
    let mut land = Panel {
        y_label: "nearest hazard [m]".into(),
        ..Default::default()
    };
    let mut facts = None;
    let mut collision = None;
    for c in CONTROLLERS {
        let Some(a) = find(runs, scenario, c) else {
            continue;
        };
        let Some(d) = &a.derived else { continue };
        facts = facts.or(a.facts.clone());
        collision = collision.or(a.record.summary().map(|_| 30.0));
        let color = controller_color(c);
        if !d.target_distance.is_empty() {
            target.lines.push(Line {
                label: c.into(),
                color,
                dashed: false,
                points: d.target_distance.clone(),
            });
        }
        if !d.land_distance.is_empty() {
            land.lines.push(Line {
                label: c.into(),
                color,
                dashed: false,
                points: d.land_distance.clone(),
            });
        }
    }
    let Some(f) = facts else { return };
    let mut panels = Vec::new();
    if !target.lines.is_empty() {
        target.levels = vec![
            (f.r_safety_m, format!("r_safety {} m", f.r_safety_m)),
            (collision.unwrap_or(30.0), "collision 30 m".into()),
        ];
        panels.push(target);
    }
    if !land.lines.is_empty() {
        land.levels = vec![
            (
                f.r_grounding_m,
                format!("r_grounding {} m", f.r_grounding_m),
            ),
            (8.45 / 2.0, "grounding L/2".into()),
        ];
        panels.push(land);
    }
    if panels.is_empty() {
        return;
    }
    let name = format!("distances-{scenario}.png");
    let r = figures::panels(
        &dir.join(&name),
        &format!("Distances: {}", scenario_label(scenario)),
        "time [s]",
        &panels,
        (1200, 300 * panels.len() as u32 + 100),
    );
    figs.add(dir, name, format!("Distance to the nearest target and to the nearest grounding hazard over time, {}, every controller.", scenario_label(scenario)), r);
}

fn snapshot_figure(a: &AnalysedRun, charts: &mut ChartCache, dir: &Path, figs: &mut Figures) {
    let (Some(s), Some(f), Some(sum)) = (&a.series, &a.facts, a.record.summary()) else {
        return;
    };
    let Some((first_id, _, t_cpa_s)) = sum
        .targets
        .iter()
        .filter_map(|t| Some((t.id, t.cpa_m?, t.t_cpa_s?)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
    else {
        return;
    };
    let t_end = s.own.last().map_or(0.0, |o| o.t_s);
    let times: Vec<f64> = [t_cpa_s - 60.0, t_cpa_s, t_cpa_s + 60.0]
        .iter()
        .map(|t| t.clamp(0.0, t_end))
        .collect();
    let mut tracks = vec![Track {
        label: "OS".into(),
        color: PALETTE[0],
        points: s.own.iter().map(|o| (o.t_s, o.north_m, o.east_m)).collect(),
    }];
    for (k, (id, ts)) in s.targets.iter().enumerate() {
        tracks.push(Track {
            label: format!("TS {id}"),
            color: PALETTE[3 + k % 3],
            points: ts.iter().map(|t| (t.t_s, t.north_m, t.east_m)).collect(),
        });
    }
    let origin = f.path.first().map_or([0.0, 0.0], |p| {
        [
            (p[0] / 100.0).round() * 100.0,
            (p[1] / 100.0).round() * 100.0,
        ]
    });
    let (xr, yr) = figures::snapshot_view(&tracks, &f.path, origin);
    let mut land = Vec::new();
    let cells = 120;
    let cell_m = (xr.end - xr.start) / cells as f64;
    if let Ok(scenario) = fairway_scenario::Scenario::load(&a.record.dir.join("scenario.toml")) {
        if let Ok(Some(h)) = charts.get(&scenario) {
            for i in 0..cells {
                for j in 0..cells {
                    let e = origin[1] + xr.start + (i as f64 + 0.5) * cell_m;
                    let n = origin[0] + yr.start + (j as f64 + 0.5) * cell_m;
                    if h.contains([n, e]) {
                        land.push([n, e]);
                    }
                }
            }
        }
    }
    let sc = &a.record.scenario;
    let name = format!("snapshots-{sc}-{}.png", a.record.controller);
    let r = figures::snapshots(
        &dir.join(&name),
        &format!(
            "{} ({}): before, at and after the closest approach",
            scenario_label(sc),
            a.record.controller
        ),
        &tracks,
        &f.path,
        (&land, cell_m),
        &times,
        origin,
        (1500, 560),
    );
    figs.add(dir, name, format!("Three snapshots of {} with {}: 60 s before the closest approach to TS {}, at it ({:.0} s) and 60 s after; dashed: the planned path, brown: land.", scenario_label(sc), a.record.controller, first_id, t_cpa_s), r);
}

fn disturbance_figure(runs: &[AnalysedRun], dir: &Path, figs: &mut Figures) {
    let lines: Vec<Line> = CONTROLLERS
        .iter()
        .filter_map(|c| {
            let d = find(runs, DISTURBANCE_SCENARIO, c)?.derived.as_ref()?;
            Some(Line {
                label: (*c).into(),
                color: controller_color(c),
                dashed: false,
                points: d.cross_track.clone(),
            })
        })
        .collect();
    if lines.is_empty() {
        figs.problems
            .push("disturbance-correction figure: no run of the scenario has a log".into());
        return;
    }
    let panel = Panel {
        y_label: "cross-track error [m] (+ starboard)".into(),
        lines,
        levels: vec![(0.0, "path".into())],
        ..Default::default()
    };
    let name = "disturbance-correction.png".to_string();
    let r = figures::panels(
        &dir.join(&name),
        "Disturbance correction: port-side wind, current and waves",
        "time [s]",
        &[panel],
        (1200, 500),
    );
    figs.add(dir, name, "Signed cross-track error (positive: starboard of the path, the side the disturbances push to) of the three controllers on the disturbance-correction scenario.".into(), r);
}

/// What [`write()`] produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOutcome {
    /// The report file.
    pub report: PathBuf,
    /// Runs read, runs with a summary.
    pub runs: (usize, usize),
    /// Claims failed, unchecked.
    pub claims: (usize, usize),
}

/// The report could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {detail}")]
pub struct ReportWriteError {
    /// The file or folder.
    pub path: PathBuf,
    /// The cause.
    pub detail: String,
}

/// Writes `out_dir/report.md` and its figures (in `out_dir/figures/`) from `records`.
///
/// # Errors
/// [`ReportWriteError`] when the output folder or the report cannot be written; a figure that
/// cannot be written is listed in the report instead.
pub fn write(records: Vec<RunRecord>, out_dir: &Path) -> Result<ReportOutcome, ReportWriteError> {
    let fig_dir = out_dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| ReportWriteError {
        path: fig_dir.clone(),
        detail: e.to_string(),
    })?;
    let mut charts = ChartCache::default();
    let runs = analyse(records, &mut charts);
    let numbers: Vec<RunNumbers> = runs.iter().map(AnalysedRun::numbers).collect();
    let checked = claims::check(&numbers);

    let mut figs = Figures::default();
    observer_figure(&runs, &fig_dir, &mut figs);
    for sc in PAPER_SCENARIOS {
        if let Some(a) = find(&runs, sc.name, "nmpc") {
            states_figure(a, &fig_dir, &mut figs);
        }
        distances_figure(&runs, sc.name, &fig_dir, &mut figs);
    }
    for sc in PAPER_SCENARIOS {
        if let Some(a) = find(&runs, sc.name, "nmpc") {
            if a.record.summary().is_some_and(|s| !s.targets.is_empty()) {
                snapshot_figure(a, &mut charts, &fig_dir, &mut figs);
            }
        }
    }
    disturbance_figure(&runs, &fig_dir, &mut figs);

    let with_summary = runs.iter().filter(|a| a.record.summary().is_some()).count();
    let failed = checked
        .iter()
        .filter(|c| c.verdict == claims::Verdict::Fail)
        .count();
    let unchecked = checked
        .iter()
        .filter(|c| c.verdict == claims::Verdict::Unchecked)
        .count();

    let mut md = String::new();
    let _ = writeln!(md, "# Fairway: the paper's experiments\n");
    let _ = writeln!(
        md,
        "Menges, Tengesdal and Rasheed (IFAC 2024), scenarios 1-6 and the disturbance-correction experiment, each run with `nmpc` (the paper's NMPC with the disturbance observer), `nmpc-no-observer` (d = 0) and `pid` (LOS + PID, no collision avoidance) through the multi-process pipeline in lockstep.\n"
    );
    let _ = writeln!(
        md,
        "{} runs, {with_summary} with a summary, {} failed or missing. Claims: {} checked, {} PASS, {failed} FAIL, {unchecked} UNCHECKED.\n",
        runs.len(),
        runs.len() - with_summary,
        checked.len(),
        checked.len() - failed - unchecked
    );
    let _ = writeln!(md, "## The paper's claims\n");
    md += &claims::to_markdown(&checked);
    let _ = writeln!(
        md,
        "\nPASS: the numbers agree; FAIL: they do not; UNCHECKED: a run the claim needs failed, is missing or never came near what the claim is about. The lines were fixed before the results were seen (`processes/experiments/src/claims.rs`); `pid` has no collision avoidance, so claim 1 is about `nmpc` alone.\n"
    );
    let _ = writeln!(md, "## Metrics\n");
    md += &metrics_table(&runs);
    let _ = writeln!(
        md,
        "\nCollision: a target centre within 30 m; grounded: the centre within L/2 = 4.2 m of a hazard (`-`: no chart). XTE: cross-track error to the planned path until the goal; steady: mean |XTE| over the last third of that time. Solve: NMPC solve time percentiles. Min u near target / land: smallest surge while a target is within `guidance.r_safety_m` / land within `guidance.r_grounding_m`, before the goal (`-`: never that close).\n"
    );
    let _ = writeln!(md, "## Disturbance correction\n");
    let _ = writeln!(
        md,
        "Straight 2500 m leg due North, wind 10 m/s, current 0.5 m/s and waves setting East (port side), no targets (`config/scenarios/disturbance-correction.toml`).\n"
    );
    md += &disturbance_table(&runs);
    if let Some(o) = find(&runs, "combined-model-error", "nmpc")
        .and_then(|a| a.record.summary())
        .and_then(|s| s.observer)
    {
        let _ = writeln!(
            md,
            "\nObserver on the combined run (5 % model error): RMS error {} N surge, {} N sway, {} N m yaw; largest {} N, {} N, {} N m.",
            f1(o.rmse_n[0]), f1(o.rmse_n[1]), f1(o.rmse_n[2]),
            f1(o.max_abs_n[0]), f1(o.max_abs_n[1]), f1(o.max_abs_n[2])
        );
    }
    let _ = writeln!(md, "\n## Figures\n");
    for (file, caption) in &figs.written {
        let _ = writeln!(md, "![{caption}]({file})\n\n*{caption}*\n");
    }
    let mut problems: Vec<String> = runs
        .iter()
        .filter(|a| a.record.summary().is_none())
        .map(|a| {
            format!(
                "run `{}` ({} with {}): {}",
                a.record.name,
                a.record.scenario,
                a.record.controller,
                a.record.status_text()
            )
        })
        .collect();
    for a in &runs {
        problems.extend(
            a.problems
                .iter()
                .map(|p| format!("run `{}`: {p}", a.record.name)),
        );
    }
    problems.extend(figs.problems.iter().cloned());
    let _ = writeln!(md, "## Problems\n");
    if problems.is_empty() {
        let _ = writeln!(md, "None: every run completed and was read.");
    } else {
        for p in &problems {
            let _ = writeln!(md, "- {}", p.replace('\n', " "));
        }
    }
    let report = out_dir.join("report.md");
    std::fs::write(&report, md).map_err(|e| ReportWriteError {
        path: report.clone(),
        detail: e.to_string(),
    })?;
    Ok(ReportOutcome {
        report,
        runs: (runs.len(), with_summary),
        claims: (failed, unchecked),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::{parse_plan, read_planned};
    use crate::testdata::sample_summary;

    #[test]
    fn broken_and_missing_runs_are_listed_and_the_report_is_still_written() {
        let root = std::env::temp_dir().join(format!("fw-exp-report-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let runs = root.join("runs");
        // A summary but no scenario.toml and a log that is not MCAP.
        let a = runs.join("head-on-nmpc");
        std::fs::create_dir_all(&a).unwrap();
        std::fs::write(
            a.join("summary.json"),
            sample_summary("head-on", "nmpc", false),
        )
        .unwrap();
        std::fs::write(a.join("run.mcap"), "garbage").unwrap();
        // A run that failed.
        let b = runs.join("head-on-pid");
        std::fs::create_dir_all(&b).unwrap();
        std::fs::write(b.join("exit_code"), "1").unwrap();
        let plan = parse_plan(
            "head-on-nmpc\thead-on\tnmpc\nhead-on-pid\thead-on\tpid\novertaking-nmpc\tovertaking\tnmpc\n",
            Path::new("plan.tsv"),
        )
        .unwrap();
        let outcome = write(read_planned(&runs, &plan), &root).unwrap();
        assert_eq!(outcome.runs, (3, 1));
        let md = std::fs::read_to_string(&outcome.report).unwrap();
        assert!(md.contains("3 runs, 1 with a summary, 2 failed or missing"));
        assert!(
            md.contains("head-on-nmpc/scenario.toml: cannot read"),
            "{md}"
        );
        assert!(md.contains("run `head-on-pid` (head-on with pid): failed: exit status 1"));
        assert!(md.contains("run `overtaking-nmpc` (overtaking with nmpc): missing"));
        // Claim 1 cannot pass with runs missing, and it says which.
        assert!(md.contains("| 1 | The NMPC avoids collisions"));
        assert!(md.contains("**UNCHECKED** | 1 head-on: PASS"), "{md}");
        assert!(
            md.contains("| 1 head-on | pid | failed: exit status 1; "),
            "{md}"
        );
        let _ = std::fs::remove_dir_all(root);
    }
}
