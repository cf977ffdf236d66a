//! Tables of runs: the merged summary table of a batch (CSV and Markdown) and the report's
//! metrics table.
//!
//! Every run is a row, failed and missing ones too: their `status` says what happened and the
//! metric cells stay empty.

use crate::runs::{RunRecord, Summary};

/// One column of the merged table: header and how to fill a cell from a summary.
struct Column {
    name: &'static str,
    cell: fn(&Summary) -> String,
}

fn num(x: f64) -> String {
    if x.is_finite() {
        // Three decimals are well below anything the metrics resolve.
        let s = format!("{x:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.into()
        }
    } else {
        String::new()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

fn opt_bool(x: Option<bool>) -> String {
    x.map(|b| b.to_string()).unwrap_or_default()
}

const COLUMNS: [Column; 19] = [
    Column {
        name: "completed",
        cell: |s| s.completed.to_string(),
    },
    Column {
        name: "collision",
        cell: |s| s.collision.to_string(),
    },
    Column {
        name: "grounded",
        cell: |s| opt_bool(s.grounded),
    },
    Column {
        name: "min_target_distance_m",
        cell: |s| opt(s.min_target_distance_m),
    },
    Column {
        name: "min_cpa_m",
        cell: |s| opt(s.min_cpa_m()),
    },
    Column {
        name: "targets",
        cell: |s| s.targets.len().to_string(),
    },
    Column {
        name: "min_grounding_distance_m",
        cell: |s| opt(s.min_grounding_distance_m),
    },
    Column {
        name: "goal_reached",
        cell: |s| s.goal_reached.to_string(),
    },
    Column {
        name: "time_to_goal_s",
        cell: |s| opt(s.time_to_goal_s),
    },
    Column {
        name: "xte_mean_abs_m",
        cell: |s| num(s.cross_track_error_m.mean_abs),
    },
    Column {
        name: "xte_max_abs_m",
        cell: |s| num(s.cross_track_error_m.max_abs),
    },
    Column {
        name: "xte_rms_m",
        cell: |s| num(s.cross_track_error_m.rms),
    },
    Column {
        name: "nmpc_solve_p50_ms",
        cell: |s| opt(s.nmpc.map(|n| n.solve_ms.p50)),
    },
    Column {
        name: "nmpc_solve_p99_ms",
        cell: |s| opt(s.nmpc.map(|n| n.solve_ms.p99)),
    },
    Column {
        name: "nmpc_failures",
        cell: |s| s.nmpc.map(|n| n.failures.to_string()).unwrap_or_default(),
    },
    Column {
        name: "nmpc_fallback_steps",
        cell: |s| {
            s.nmpc
                .map(|n| n.fallback_steps.to_string())
                .unwrap_or_default()
        },
    },
    Column {
        name: "observer_rmse_surge_n",
        cell: |s| opt(s.observer.map(|o| o.rmse_n[0])),
    },
    Column {
        name: "sim_time_s",
        cell: |s| num(s.sim_time_s),
    },
    Column {
        name: "wall_time_s",
        cell: |s| num(s.wall_time_s),
    },
];

/// Header of the merged table.
pub fn merged_header() -> Vec<String> {
    ["run", "scenario", "controller", "status"]
        .into_iter()
        .chain(COLUMNS.iter().map(|c| c.name))
        .map(String::from)
        .collect()
}

/// One row of the merged table per run, in the order given.
pub fn merged_rows(runs: &[RunRecord]) -> Vec<Vec<String>> {
    runs.iter()
        .map(|r| {
            let mut row = vec![
                r.name.clone(),
                r.scenario.clone(),
                r.controller.clone(),
                r.status_text(),
            ];
            row.extend(
                COLUMNS
                    .iter()
                    .map(|c| r.summary().map(c.cell).unwrap_or_default()),
            );
            row
        })
        .collect()
}

/// CSV (RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled).
pub fn to_csv(header: &[String], rows: &[Vec<String>]) -> String {
    let field = |f: &String| {
        if f.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", f.replace('"', "\"\""))
        } else {
            f.clone()
        }
    };
    let mut out = String::new();
    for row in std::iter::once(header).chain(rows.iter().map(Vec::as_slice)) {
        out += &row.iter().map(field).collect::<Vec<_>>().join(",");
        out.push('\n');
    }
    out
}

/// A Markdown table (`|` and line breaks in cells escaped).
pub fn to_markdown(header: &[String], rows: &[Vec<String>]) -> String {
    let cell = |c: &String| c.replace('|', "\\|").replace(['\n', '\r'], " ");
    let line = |r: &[String]| {
        format!(
            "| {} |\n",
            r.iter().map(cell).collect::<Vec<_>>().join(" | ")
        )
    };
    let mut out = line(header);
    out += &format!("|{}\n", "---|".repeat(header.len()));
    for r in rows {
        out += &line(r);
    }
    out
}

/// A count of outcomes over merged runs, for the line under a merged table.
pub fn outcome_counts(runs: &[RunRecord]) -> String {
    let total = runs.len();
    let ok = runs.iter().filter(|r| r.summary().is_some()).count();
    let collisions = runs
        .iter()
        .filter(|r| r.summary().is_some_and(|s| s.collision))
        .count();
    let groundings = runs
        .iter()
        .filter(|r| r.summary().is_some_and(|s| s.grounded == Some(true)))
        .count();
    format!(
        "{total} runs: {ok} with a summary, {} failed or missing; {collisions} with a collision, {groundings} grounded",
        total - ok
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::{read_run, RunStatus};
    use crate::testdata::sample_summary;

    #[test]
    fn merge_has_a_row_per_run_with_the_summary_values() {
        let root = std::env::temp_dir().join(format!("fw-exp-table-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for (name, collision) in [("a", true), ("b", false)] {
            let d = root.join(name);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(
                d.join("summary.json"),
                sample_summary(name, "nmpc", collision),
            )
            .unwrap();
        }
        let mut runs = crate::runs::discover(std::slice::from_ref(&root)).unwrap();
        runs.push(read_run(&root.join("never-ran"), "x, \"quoted\"", "pid"));
        assert_eq!(runs[2].status, RunStatus::Missing);
        let header = merged_header();
        let rows = merged_rows(&runs);
        let col = |n: &str| header.iter().position(|h| h == n).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0][col("collision")], "true");
        assert_eq!(rows[1][col("collision")], "false");
        assert_eq!(rows[1][col("min_cpa_m")], "120");
        assert_eq!(rows[1][col("nmpc_solve_p99_ms")], "1.3");
        assert_eq!(rows[1][col("time_to_goal_s")], "90.5");
        assert_eq!(rows[2][col("status")], "missing");
        assert_eq!(rows[2][col("collision")], "");

        let csv = to_csv(&header, &rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[0].starts_with("run,scenario,controller,status,completed,collision"));
        assert!(lines[3].starts_with("never-ran,\"x, \"\"quoted\"\"\",pid,missing,"));
        for l in &lines[..3] {
            assert_eq!(l.split(',').count(), header.len(), "{l}");
        }
        let md = to_markdown(&header, &rows);
        assert_eq!(md.lines().count(), 5);
        assert!(md.lines().nth(1).unwrap().starts_with("|---|"));
        assert_eq!(
            outcome_counts(&runs),
            "3 runs: 2 with a summary, 1 failed or missing; 1 with a collision, 0 grounded"
        );
        let _ = std::fs::remove_dir_all(root);
    }

    #[test]
    fn numbers_are_short_and_non_finite_is_empty() {
        assert_eq!(num(1.23456), "1.235");
        assert_eq!(num(120.0), "120");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(f64::NAN), "");
    }
}
