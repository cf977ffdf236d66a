//! The messages of the logs as typed records: the header every message carries beside the
//! wire sample ([`Logged`], decoded into the wire types of `fairway-types` themselves), the
//! logged form of the NMPC status, the solve-time record of `timing.mcap`, and the plain
//! samples the recorder and the offline tools derive from the messages.
//!
//! A logged message is the wire sample's fields at the top level plus `header`:
//!
//! ```
//! use fairway_runfiles::records::Logged;
//! use fairway_types::TrackList;
//! let text = serde_json::to_string(&Logged {
//!     header: Default::default(),
//!     data: TrackList::default(),
//! })?;
//! assert!(text.starts_with(r#"{"header":{"seq":0,"tick":0,"sim_time_s":0.0,"publisher":""},"count":0,"#));
//! let back: Logged<TrackList> = serde_json::from_str(&text)?;
//! assert_eq!(back.data, TrackList::default());
//! # Ok::<(), serde_json::Error>(())
//! ```

use fairway_types::services::ServiceSpec;
use fairway_types::{
    DisturbanceEstimate, NmpcStatus, TargetShip, TrueDisturbance, VesselStateSample,
};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The topic of a service in the logs: `/` + the service name (`/fairway/truth/ownship`).
pub fn topic(service: &ServiceSpec) -> String {
    format!("/{}", service.name)
}

/// Topic of the NMPC's solve times in `timing.mcap`.
pub const SOLVE_TIME_TOPIC: &str = "/fairway/nmpc/solve_time";

/// Schema name of [`SolveTimeRecord`].
pub const SOLVE_TIME_SCHEMA: &str = "fairway::SolveTime/v1";

/// The deterministic part of a sample header, as every logged message carries it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LogHeader {
    /// Publisher sequence number.
    pub seq: u64,
    /// Tick.
    pub tick: u64,
    /// Simulated time \[s\].
    pub sim_time_s: f64,
    /// Publisher role name (`plant`, `nmpc`, ...).
    pub publisher: Cow<'static, str>,
}

/// One logged message: `header` beside the fields of `data`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Logged<T> {
    /// The header.
    pub header: LogHeader,
    /// The sample.
    #[serde(flatten)]
    pub data: T,
}

/// `fairway/nmpc/status` as `run.mcap` holds it: the wire status with `solve_time_ns` set to
/// 0. The solve time is a wall-clock measurement that would make the log differ between two
/// lockstep runs; it goes to `timing.mcap` instead ([`SolveTimeRecord`]). Every other field,
/// and the schema, stay the wire type's.
pub fn logged_nmpc_status(status: &NmpcStatus) -> NmpcStatus {
    NmpcStatus {
        solve_time_ns: 0,
        ..*status
    }
}

/// One NMPC solve's wall time, in `timing.mcap` on [`SOLVE_TIME_TOPIC`]; its header is the
/// header of the status it was measured for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolveTimeRecord {
    /// Wall time of the solve \[ns\].
    pub solve_time_ns: u64,
}

impl SolveTimeRecord {
    /// The wall-clock part of a wire status.
    pub fn of(status: &NmpcStatus) -> Self {
        Self {
            solve_time_ns: status.solve_time_ns,
        }
    }
}

/// One own-ship state sample, NED position and body velocities.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OwnSample {
    /// Simulated time \[s\].
    pub t_s: f64,
    /// North \[m\].
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Heading, clockwise from North \[rad\].
    pub heading_rad: f64,
    /// Surge u \[m/s\].
    pub surge_mps: f64,
    /// Sway v, positive to starboard \[m/s\].
    pub sway_mps: f64,
    /// Yaw rate r, positive turning to starboard \[rad/s\].
    pub yaw_rate_radps: f64,
}

impl OwnSample {
    /// A wire state at `t_s`.
    pub fn of(t_s: f64, s: &VesselStateSample) -> Self {
        Self {
            t_s,
            north_m: s.north_m,
            east_m: s.east_m,
            heading_rad: s.heading_rad,
            surge_mps: s.surge_mps,
            sway_mps: s.sway_mps,
            yaw_rate_radps: s.yaw_rate_radps,
        }
    }
}

/// One target-ship sample, NED position, heading and speed over ground.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TargetSample {
    /// Simulated time \[s\].
    pub t_s: f64,
    /// North \[m\].
    pub north_m: f64,
    /// East \[m\].
    pub east_m: f64,
    /// Heading, clockwise from North \[rad\].
    pub heading_rad: f64,
    /// Speed over ground \[m/s\].
    pub speed_mps: f64,
}

impl TargetSample {
    /// A ship of a target list at `t_s`.
    pub fn of(t_s: f64, ship: &TargetShip) -> Self {
        Self {
            t_s,
            north_m: ship.north_m,
            east_m: ship.east_m,
            heading_rad: ship.heading_rad,
            speed_mps: ship.speed_mps,
        }
    }
}

/// A body-frame force at one time: surge \[N\], sway \[N\], yaw \[N m\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceSample {
    /// Simulated time \[s\].
    pub t_s: f64,
    /// Surge \[N\], sway \[N\], yaw \[N m\].
    pub force: [f64; 3],
    /// Whether the estimate was healthy (always true for the truth).
    pub healthy: bool,
}

impl ForceSample {
    /// The true total disturbance (as an equivalent body force) at `t_s`.
    pub fn truth(t_s: f64, d: &TrueDisturbance) -> Self {
        Self {
            t_s,
            force: d.total_equivalent.to_array(),
            healthy: true,
        }
    }

    /// The observer's estimate at `t_s`.
    pub fn estimate(t_s: f64, e: &DisturbanceEstimate) -> Self {
        Self {
            t_s,
            force: e.tau_hat.to_array(),
            healthy: e.healthy != 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::TargetShips;

    #[test]
    fn the_logged_status_keeps_everything_but_the_solve_time() {
        let status = NmpcStatus {
            solve_time_ns: 1_234_567,
            iterations: 6,
            horizon: 60,
            ..Default::default()
        };
        let logged = logged_nmpc_status(&status);
        assert_eq!(logged.solve_time_ns, 0);
        assert_eq!(
            NmpcStatus {
                solve_time_ns: status.solve_time_ns,
                ..logged
            },
            status
        );
        assert_eq!(SolveTimeRecord::of(&status).solve_time_ns, 1_234_567);
    }

    #[test]
    fn a_logged_message_is_the_header_beside_the_fields() {
        let mut ships = TargetShips {
            count: 1,
            ..Default::default()
        };
        ships.ships[0] = TargetShip {
            id: 3,
            north_m: 1.0,
            speed_mps: 3.0,
            ..Default::default()
        };
        let m = Logged {
            header: LogHeader {
                seq: 3,
                tick: 75,
                sim_time_s: 1.5,
                publisher: "plant".into(),
            },
            data: ships,
        };
        let text = serde_json::to_string(&m).unwrap();
        assert!(
            text.starts_with(
                r#"{"header":{"seq":3,"tick":75,"sim_time_s":1.5,"publisher":"plant"},"count":1,"#
            ),
            "{text}"
        );
        let back: Logged<TargetShips> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, m);
        let s = TargetSample::of(back.header.sim_time_s, &back.data.valid()[0]);
        assert_eq!((s.t_s, s.north_m, s.speed_mps), (1.5, 1.0, 3.0));
    }
}
