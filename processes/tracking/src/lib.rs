//! Tracking: target tracks from radar plots and AIS reports, and the closest grounding points
//! from the scenario's chart.
//!
//! - [`kf`]: the constant-velocity Kalman filter on `[N, E, V_N, V_E]`;
//! - [`tracker`]: association (AIS by MMSI, radar by gated global nearest neighbour), one
//!   track per target across both sensors, track status and management, fixed capacity;
//! - [`nmea`]: `!AIVDM` / `!AIVDO` sentences to position reports, the `fairway-nmea` library
//!   re-exported (for real receivers and logs; the plant's AIS model publishes reports
//!   already in the metric frame);
//! - [`grounding`]: the k closest points of distinct hazards within a radius;
//! - [`TrackingNode`]: all of it on one schedule, as the process runs it, with no IPC;
//! - [`ports`]: the adapter to the bus (`fairway/tracks`, `fairway/hazards`).
//!
//! ```
//! use fairway_tracking::tracker::{Tracker, TrackerParams};
//! use fairway_types::{AisReport, TrackStatus};
//! let mut t = Tracker::new(TrackerParams::default());
//! let report = AisReport { mmsi: 7, north_m: 100.0, east_m: 50.0, sog_mps: 5.0, cog_rad: 0.0,
//!     position_time_ns: 0, ..Default::default() };
//! assert!(t.ais_report(&report));
//! let list = t.track_list(2_000_000_000); // predicted 2 s ahead
//! let track = list.valid()[0];
//! assert_eq!((track.mmsi, track.status), (7, TrackStatus::Confirmed as u32));
//! assert!((track.north_m - 110.0).abs() < 1e-9);
//! ```

pub mod grounding;
pub mod kf;
pub mod ports;
pub mod tracker;

pub use fairway_nmea as nmea;

use fairway_model::schedule::RateGrid;
use fairway_scenario::Scenario;
use fairway_types::{AisReports, GroundingPoints, RadarScan, TrackList};
use grounding::GroundingLookup;
use tracker::{Tracker, TrackerParams};

/// Building the tracking of a scenario failed.
#[derive(Debug, thiserror::Error)]
pub enum TrackingBuildError {
    /// The chart cannot be read.
    #[error(transparent)]
    Chart(#[from] fairway_charts::ChartLoadError),
}

/// The tracker and the chart lookup on the publication schedule of `[tracking] rate_hz`.
#[derive(Debug)]
pub struct TrackingNode {
    tracker: Tracker,
    grounding: Option<GroundingLookup>,
    schedule: RateGrid,
}

impl TrackingNode {
    /// The tracking of `scenario`, with its chart's hazards if it names one.
    ///
    /// # Errors
    /// [`TrackingBuildError`] for an unreadable chart.
    pub fn new(scenario: &Scenario) -> Result<Self, TrackingBuildError> {
        let t = &scenario.tracking;
        let grounding = fairway_scenario::convert::chart_hazards(scenario)?
            .map(|h| GroundingLookup::new(h, t.grounding_radius_m, t.grounding_points));
        Ok(Self::with_parts(
            Tracker::new(TrackerParams::from(t)),
            grounding,
            t.rate_hz,
        ))
    }

    /// A node from its parts (tests, benchmarks).
    pub fn with_parts(tracker: Tracker, grounding: Option<GroundingLookup>, rate_hz: f64) -> Self {
        Self {
            tracker,
            grounding,
            schedule: RateGrid::from_rate_hz(rate_hz),
        }
    }

    /// The tracker.
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// Whether the scenario has a chart (and so grounding points are published).
    pub fn has_chart(&self) -> bool {
        self.grounding.is_some()
    }

    /// A radar scan taken at `t_ns`; returns the malformed entries skipped.
    pub fn radar(&mut self, t_ns: u64, scan: &RadarScan) -> u64 {
        self.tracker.radar_scan(t_ns, scan)
    }

    /// AIS reports; returns the malformed entries skipped.
    pub fn ais(&mut self, reports: &AisReports) -> u64 {
        self.tracker.ais_reports(reports)
    }

    /// Whether a publication is due at `t_ns`.
    pub fn due(&self, t_ns: u64) -> bool {
        self.schedule.due(t_ns)
    }

    /// The publication at `t_ns` for the own ship at `own_ne` (`[north_m, east_m]`): tracks
    /// predicted to `t_ns`, and the grounding points when there is a chart. Advances the
    /// schedule past `t_ns`.
    pub fn publish(&mut self, t_ns: u64, own_ne: [f64; 2]) -> (TrackList, Option<GroundingPoints>) {
        self.schedule.step(t_ns);
        self.tracker.maintain(t_ns);
        let tracks = self.tracker.track_list(t_ns);
        let hazards = self.grounding.as_mut().map(|g| g.query(own_ne));
        (tracks, hazards)
    }
}
