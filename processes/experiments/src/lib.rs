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
    use fairway_runfiles::summary::Summary;

    /// The run files' example summary (an NMPC run without a chart, one target at 120 m) with
    /// the values given.
    pub(crate) fn summary(scenario: &str, controller: &str, collision: bool) -> Summary {
        let mut s = Summary::example();
        s.scenario = scenario.into();
        s.controller = controller.into();
        s.collision = collision;
        s.targets[0].collision = collision;
        s
    }

    /// [`summary`] as the recorder writes it.
    pub(crate) fn sample_summary(scenario: &str, controller: &str, collision: bool) -> String {
        summary(scenario, controller, collision)
            .to_json_pretty()
            .unwrap()
    }
}
