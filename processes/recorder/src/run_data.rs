//! Plain data the recorder collects during a run, and nothing else.
//!
//! Positions are NED (North, East) in metres in the scenario's frame (UTM 33N for the chart scenarios);
//! headings are clockwise from North in radians; velocities are body-frame (surge forward, sway starboard).
//! Samples are expected in non-decreasing time order; [`crate::metrics`] and [`crate::plots`] rely on it.
//! The own-ship and target samples are the run files' ([`fairway_runfiles::records`]), the
//! same the offline tools read back from the log.

pub use fairway_runfiles::records::{OwnSample, TargetSample};

/// One reference sample from guidance / the controller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RefSample {
    /// Simulation time \[s\].
    pub t_s: f64,
    /// Desired heading, clockwise from North \[rad\].
    pub heading_des_rad: f64,
    /// Desired surge velocity \[m/s\].
    pub surge_des_mps: f64,
    /// Desired yaw rate \[rad/s\].
    pub yaw_rate_des_radps: f64,
}

/// One guidance reference (from `fairway/guidance`, one per guidance cycle).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GuidanceSample {
    /// Simulation time \[s\].
    pub t_s: f64,
    /// Desired heading, clockwise from North \[rad\].
    pub heading_des_rad: f64,
    /// Desired surge \[m/s\].
    pub surge_des_mps: f64,
    /// `fairway_types::GuidanceMode` as `u32`.
    pub mode: u32,
}

/// Everything recorded about one target ship.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TargetTrack {
    /// Target id as given by the scenario.
    pub id: u32,
    /// Hull length \[m\].
    pub length_m: f64,
    /// Truth samples in time order.
    pub samples: Vec<TargetSample>,
    /// The target's planned path, `[north_m, east_m]`, including its start point.
    pub waypoints: Vec<[f64; 2]>,
}

/// One track's COLREG classification by guidance at one time (from `fairway/guidance/colregs`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EncounterSample {
    /// Simulation time \[s\].
    pub t_s: f64,
    /// Track id (the tracker's; the scenario id on the truth path).
    pub track_id: u32,
    /// MMSI of the track, 0 when unknown.
    pub mmsi: u32,
    /// `fairway_types::ColregSituation` as `u32` (0: none).
    pub situation: u32,
    /// `fairway_types::ColregRole` as `u32` (0: none).
    pub role: u32,
    /// The track's field acted on the reference.
    pub acting: bool,
    /// Range guidance saw \[m\].
    pub range_m: f64,
    /// Time to the predicted closest approach guidance saw, negative once past \[s\].
    pub tcpa_s: f64,
}

/// One track position reported by the tracker (from `fairway/tracks`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrackFix {
    /// Simulation time \[s\].
    pub t_s: f64,
    /// Track id.
    pub track_id: u32,
    /// North position \[m\].
    pub north_m: f64,
    /// East position \[m\].
    pub east_m: f64,
}

/// One finished (or aborted) simulation run, as the recorder collected it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunData {
    /// Scenario name.
    pub scenario: String,
    /// Controller name (e.g. `pid`, `nmpc`).
    pub controller: String,
    /// Clock mode (e.g. `lockstep`, `realtime`).
    pub clock: String,
    /// Own-ship truth samples in time order.
    pub own: Vec<OwnSample>,
    /// Guidance / controller references in time order; may be empty.
    pub refs: Vec<RefSample>,
    /// Guidance's references in time order; may be empty.
    pub guidance: Vec<GuidanceSample>,
    /// Target ships; may be empty.
    pub targets: Vec<TargetTrack>,
    /// Own path, `[north_m, east_m]`, including the start point; the last entry is the goal.
    pub own_waypoints: Vec<[f64; 2]>,
    /// Own hull length \[m\].
    pub own_length_m: f64,
    /// Wall-clock duration of the run \[s\].
    pub wall_time_s: f64,
    /// Whether the run ran to its planned end (false if aborted).
    pub completed: bool,
    /// Whether the own ship ran aground; `None` while no chart check was made.
    pub grounded: Option<bool>,
    /// Smallest distance from the own hull to a grounding hazard \[m\]; `None` while no chart check was made.
    pub min_grounding_distance_m: Option<f64>,
    /// Guidance's COLREG classifications, in time order; may be empty.
    pub encounters: Vec<EncounterSample>,
    /// The tracker's track positions, in time order; may be empty.
    pub track_fixes: Vec<TrackFix>,
}

impl RunData {
    /// Time of the last own sample \[s\], or `None` for a run without own samples.
    pub fn last_own_time_s(&self) -> Option<f64> {
        self.own.last().map(|s| s.t_s)
    }

    /// The goal (last own waypoint) as `[north_m, east_m]`, if any waypoint was given.
    pub fn goal(&self) -> Option<[f64; 2]> {
        self.own_waypoints.last().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_on_empty_and_filled_run() {
        let mut run = RunData::default();
        assert_eq!(run.last_own_time_s(), None);
        assert_eq!(run.goal(), None);
        run.own.push(OwnSample {
            t_s: 2.5,
            ..Default::default()
        });
        run.own_waypoints = vec![[0.0, 0.0], [100.0, 50.0]];
        assert_eq!(run.last_own_time_s(), Some(2.5));
        assert_eq!(run.goal(), Some([100.0, 50.0]));
    }
}
