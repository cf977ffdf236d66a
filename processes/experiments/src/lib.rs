//! Offline tools: the paper's experiment report, the merged table of a batch, random scenarios
//! for Monte Carlo, the tracker's evaluation against the truth, and chart clipping.
//!
//! These run after (or before) the pipeline, never inside it: they read what the recorder wrote
//! (`summary.json`, `run.mcap`, the resolved `scenario.toml`) or write scenario files the
//! supervisor runs. The binaries:
//!
//! - `fairway-report --runs DIR [--plan FILE] --out DIR`: `report.md` and `figures/` (metrics
//!   table, the paper's figures, the paper's claims checked), behind `scripts/experiments.sh`;
//! - `fairway-batch select DIR [--shard I/N]` lists a shard's scenario files and
//!   `fairway-batch merge ROOT... --out DIR` merges run summaries into `summary.csv` and
//!   `summary.md`, behind `scripts/batch.sh`;
//! - `fairway-scenario-gen --count N --seed S --out DIR [--config FILE]`: Monte Carlo encounters;
//! - `tracking-eval [--json] [--scenario FILE]...`: the tracker against the truth, offline
//!   (the plant's sensor models and the tracker in one process, no IPC);
//! - `fairway-chart-clip --chart SRC --out DIR --scenario FILE...`: a chart in seacharts' layout
//!   clipped to what the scenarios need ([`chart_clip`]), how `config/charts/alesund-kartverket`
//!   was made.
//!
//! ```
//! use fairway_experiments::shard::Shard;
//! let shard: Shard = "1/3".parse()?;
//! let files = ["a.toml", "b.toml", "c.toml", "d.toml", "e.toml"];
//! assert_eq!(shard.select(&files), [&"b.toml", &"e.toml"]);
//! # Ok::<(), fairway_experiments::shard::ShardParseError>(())
//! ```

pub mod chart_clip;
pub mod claims;
pub mod figures;
pub mod generate;
pub mod report;
pub mod runs;
pub mod series;
pub mod shard;
pub mod table;

#[cfg(test)]
pub(crate) mod testdata {
    /// A summary as the recorder writes it (trimmed to what matters), with the values given.
    pub(crate) fn sample_summary(scenario: &str, controller: &str, collision: bool) -> String {
        serde_json::json!({
            "scenario": scenario, "controller": controller, "clock": "lockstep",
            "sim_time_s": 100.0, "wall_time_s": 1.5, "completed": true,
            "collision": collision, "grounded": null, "min_grounding_distance_m": null,
            "goal_reached": true, "time_to_goal_s": 90.5, "min_target_distance_m": 120.0,
            "cross_track_error_m": {"mean_abs": 3.0, "max_abs": 9.0, "rms": 4.0, "samples": 10},
            "targets": [{"id": 1, "cpa_m": 120.0, "t_cpa_s": 50.0, "near_miss": false, "cpa_below_min": false}],
            "nmpc": {"solve_ms": {"p50": 0.7, "p99": 1.3, "max": 2.0}, "solves": 200, "failures": 1, "fallback_steps": 0},
            "a_key_from_the_future": [1, 2, 3]
        })
        .to_string()
    }
}
