//! The `seamanship` block of `summary.json` ([`SeamanshipSummary`]): how the manoeuvres
//! looked to someone on the bridge, from the logged guidance references, the own ship's and
//! the targets' true states and the `colregs` entries. A pure function of the run; no IPC.
//!
//! - `heading_ref_jumps`: pairs of consecutive guidance references (one per guidance cycle)
//!   whose desired headings differ by more than [`HEADING_JUMP_DEG`], on the circle;
//!   `max_heading_ref_rate_dps` the largest of those differences over the time between them.
//!   Every reference counts, also after the goal.
//! - `yaw_rate_rms_dps`: the root mean square of the true yaw rate over the own samples up to
//!   the first one inside the goal radius (the whole run when it never got there).
//! - `port_turns_in_give_way` / `port_turns_in_stand_on`: `colregs` entries of that role
//!   whose `turn` is `port` (the side of the first course change of at least 5 deg from the
//!   course held at the first action, or at the detection when the boat never acted).
//! - Per target: `encounters` (its `colregs` entries), `reclassifications` (entries beyond the
//!   first that began before the realised closest approach), `action_range_m` and
//!   `action_tcpa_s` (true range and constant-velocity TCPA at the earliest `first_action_s`
//!   of its entries) and `passing_side` (at the realised closest approach: `ahead` when the
//!   own ship is within 67.5 deg of the target's bow, `astern` when it is more than 112.5 deg
//!   off it (the stern light's arc), else `<side of the own ship facing the target>-to-<side
//!   of the target facing the own ship>`).

use fairway_runfiles::summary::{
    ColregSummary, SeamanshipSummary, TargetSeamanship, TargetSummary,
};

use crate::metrics::target_position_at;
use crate::run_data::{OwnSample, RunData, TargetSample};

/// A step of the desired heading larger than this between two guidance cycles is a jump
/// \[deg\].
pub const HEADING_JUMP_DEG: f64 = 10.0;

/// The block, or `None` without guidance references. `time_to_goal_s` ends the yaw-rate
/// statistics; `colregs` and `targets` are the summary's entries.
pub fn seamanship(
    run: &RunData,
    time_to_goal_s: Option<f64>,
    colregs: &[ColregSummary],
    targets: &[TargetSummary],
) -> Option<SeamanshipSummary> {
    if run.guidance.is_empty() {
        return None;
    }
    let (mut jumps, mut max_rate) = (0, 0.0_f64);
    let refs: Vec<_> = run
        .guidance
        .iter()
        .filter(|g| g.t_s.is_finite() && g.heading_des_rad.is_finite())
        .collect();
    for w in refs.windows(2) {
        let step = wrap_deg((w[1].heading_des_rad - w[0].heading_des_rad).to_degrees()).abs();
        if step > HEADING_JUMP_DEG {
            jumps += 1;
        }
        let dt = w[1].t_s - w[0].t_s;
        if dt > 0.0 {
            max_rate = max_rate.max(step / dt);
        }
    }
    let yaw: Vec<f64> = run
        .own
        .iter()
        .filter(|s| time_to_goal_s.is_none_or(|t| s.t_s <= t))
        .map(|s| s.yaw_rate_radps.to_degrees())
        .filter(|r| r.is_finite())
        .collect();
    let yaw_rate_rms_dps = if yaw.is_empty() {
        0.0
    } else {
        (yaw.iter().map(|r| r * r).sum::<f64>() / yaw.len() as f64).sqrt()
    };
    let port_turns = |role: &str| {
        colregs
            .iter()
            .filter(|e| e.role == role && e.turn == "port")
            .count()
    };
    Some(SeamanshipSummary {
        guidance_cycles: run.guidance.len(),
        heading_ref_jumps: jumps,
        max_heading_ref_rate_dps: max_rate,
        yaw_rate_rms_dps,
        port_turns_in_give_way: port_turns("give-way"),
        port_turns_in_stand_on: port_turns("stand-on"),
        targets: targets
            .iter()
            .map(|t| target_seamanship(run, t, colregs))
            .collect(),
    })
}

fn target_seamanship(
    run: &RunData,
    target: &TargetSummary,
    colregs: &[ColregSummary],
) -> TargetSeamanship {
    let entries: Vec<_> = colregs.iter().filter(|e| e.id == Some(target.id)).collect();
    let reclassifications = entries
        .iter()
        .skip(1)
        .filter(|e| target.t_cpa_s.is_some_and(|t| e.detected_s < t))
        .count();
    let samples = run
        .targets
        .iter()
        .find(|t| t.id == target.id)
        .map_or(&[][..], |t| &t.samples[..]);
    let first_action = entries
        .iter()
        .filter_map(|e| e.first_action_s)
        .reduce(f64::min);
    let action = first_action.and_then(|t| relative_at(run, samples, t));
    let passing_side = target
        .t_cpa_s
        .and_then(|t| relative_at(run, samples, t))
        .map(|r| passing_side(&r).to_string());
    TargetSeamanship {
        id: target.id,
        encounters: entries.len(),
        reclassifications,
        action_range_m: action.map(|r| r.range_m),
        action_tcpa_s: action.and_then(|r| r.tcpa_s),
        passing_side,
    }
}

/// The pair at one time, from the true states.
#[derive(Debug, Clone, Copy)]
struct Relative {
    range_m: f64,
    /// Constant-velocity time to the closest approach, negative once past.
    tcpa_s: Option<f64>,
    /// Bearing of the target from the own ship's bow, clockwise \[deg\] in \[-180, 180).
    bearing_from_own_deg: f64,
    /// Bearing of the own ship from the target's bow \[deg\].
    bearing_from_target_deg: f64,
}

fn relative_at(run: &RunData, target: &[TargetSample], t_s: f64) -> Option<Relative> {
    let own = own_at(&run.own, t_s)?;
    let p = target_position_at(target, t_s)?;
    let ts = target.get(
        target
            .partition_point(|s| s.t_s < t_s)
            .min(target.len().checked_sub(1)?),
    )?;
    let rel = [p[0] - own.north_m, p[1] - own.east_m];
    let (c, s) = (own.heading_rad.cos(), own.heading_rad.sin());
    let v_own = [
        own.surge_mps * c - own.sway_mps * s,
        own.surge_mps * s + own.sway_mps * c,
    ];
    let v_t = [
        ts.speed_mps * ts.heading_rad.cos(),
        ts.speed_mps * ts.heading_rad.sin(),
    ];
    let v_rel = [v_t[0] - v_own[0], v_t[1] - v_own[1]];
    let v2 = v_rel[0] * v_rel[0] + v_rel[1] * v_rel[1];
    let tcpa_s = (v2 > 1e-12).then(|| -(rel[0] * v_rel[0] + rel[1] * v_rel[1]) / v2);
    let bearing = rel[1].atan2(rel[0]).to_degrees();
    let r = Relative {
        range_m: rel[0].hypot(rel[1]),
        tcpa_s,
        bearing_from_own_deg: wrap_deg(bearing - own.heading_rad.to_degrees()),
        bearing_from_target_deg: wrap_deg(bearing + 180.0 - ts.heading_rad.to_degrees()),
    };
    (r.range_m.is_finite()
        && r.bearing_from_own_deg.is_finite()
        && r.bearing_from_target_deg.is_finite())
    .then_some(r)
}

fn passing_side(r: &Relative) -> &'static str {
    let b = r.bearing_from_target_deg;
    if b.abs() < 67.5 {
        "ahead"
    } else if b.abs() > 112.5 {
        "astern"
    } else {
        match (r.bearing_from_own_deg >= 0.0, b >= 0.0) {
            (false, false) => "port-to-port",
            (true, true) => "starboard-to-starboard",
            (false, true) => "port-to-starboard",
            (true, false) => "starboard-to-port",
        }
    }
}

/// The own sample at or just before `t_s` (the first one before the run's start).
fn own_at(own: &[OwnSample], t_s: f64) -> Option<&OwnSample> {
    let i = own.partition_point(|s| s.t_s <= t_s);
    own.get(i.saturating_sub(1))
}

/// An angle difference wrapped to \[-180, 180) \[deg\].
fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_data::{GuidanceSample, TargetTrack};

    fn own_north(t_end: usize, yaw_dps: f64) -> Vec<OwnSample> {
        (0..=t_end)
            .map(|k| OwnSample {
                t_s: k as f64,
                north_m: 5.0 * k as f64,
                surge_mps: 5.0,
                yaw_rate_radps: yaw_dps.to_radians(),
                ..Default::default()
            })
            .collect()
    }

    fn target(id: u32, start: [f64; 2], heading_deg: f64, speed: f64) -> TargetTrack {
        let h = heading_deg.to_radians();
        TargetTrack {
            id,
            samples: (0..=200)
                .map(|k| {
                    let t = k as f64;
                    TargetSample {
                        t_s: t,
                        north_m: start[0] + speed * h.cos() * t,
                        east_m: start[1] + speed * h.sin() * t,
                        heading_rad: h,
                        speed_mps: speed,
                    }
                })
                .collect(),
            ..Default::default()
        }
    }

    fn entry(
        id: u32,
        role: &str,
        turn: &str,
        detected_s: f64,
        action: Option<f64>,
    ) -> ColregSummary {
        ColregSummary {
            id: Some(id),
            track_id: id,
            situation: "head-on".into(),
            role: role.into(),
            detected_s,
            first_action_s: action,
            max_course_change_deg: 0.0,
            turn: turn.into(),
            cpa_m: None,
        }
    }

    fn cpa(id: u32, t: f64) -> TargetSummary {
        TargetSummary {
            id,
            cpa_m: Some(100.0),
            t_cpa_s: Some(t),
            near_miss: false,
            cpa_below_min: false,
            collision: false,
        }
    }

    #[test]
    fn heading_jumps_and_rates_are_counted_on_the_circle() {
        let headings = [0.0, 5.0, 16.0, 16.0, 179.0, -178.0, -160.0];
        let run = RunData {
            guidance: headings
                .iter()
                .enumerate()
                .map(|(k, h)| GuidanceSample {
                    t_s: 0.1 * k as f64,
                    heading_des_rad: f64::to_radians(*h),
                    ..Default::default()
                })
                .collect(),
            own: own_north(10, 2.0),
            ..Default::default()
        };
        let s = seamanship(&run, None, &[], &[]).unwrap();
        // 5 -> 16 (11 deg), 16 -> 179 (163 deg), -178 -> -160 (18 deg); 179 -> -178 is 3 deg.
        assert_eq!(s.heading_ref_jumps, 3);
        assert!((s.max_heading_ref_rate_dps - 1630.0).abs() < 1e-6, "{s:?}");
        assert!((s.yaw_rate_rms_dps - 2.0).abs() < 1e-9);
        assert_eq!(s.guidance_cycles, 7);
        assert!(seamanship(&RunData::default(), None, &[], &[]).is_none());
    }

    #[test]
    fn action_figures_and_the_passing_side_come_from_the_truth() {
        // Own ship North at 5 m/s; target 1 head-on 10 m to port (reciprocal at 5 m/s), target
        // 2 crossing ahead from starboard to port.
        let run = RunData {
            guidance: vec![GuidanceSample::default()],
            own: own_north(200, 0.0),
            targets: vec![
                target(1, [1000.0, -10.0], 180.0, 5.0),
                target(2, [500.0, 400.0], 270.0, 5.0),
            ],
            ..Default::default()
        };
        let colregs = [
            entry(1, "give-way", "starboard", 10.0, Some(40.0)),
            entry(1, "stand-on", "port", 60.0, None),
            entry(1, "give-way", "none", 150.0, None),
            entry(2, "stand-on", "port", 5.0, None),
        ];
        let s = seamanship(&run, None, &colregs, &[cpa(1, 100.0), cpa(2, 100.0)]).unwrap();
        assert_eq!((s.port_turns_in_give_way, s.port_turns_in_stand_on), (0, 2));
        let t1 = &s.targets[0];
        assert_eq!((t1.encounters, t1.reclassifications), (3, 1));
        // At 40 s: own at N 200, target at N 800: 600 m apart closing at 10 m/s.
        assert!((t1.action_range_m.unwrap() - 600.08).abs() < 0.01, "{t1:?}");
        assert!((t1.action_tcpa_s.unwrap() - 60.0).abs() < 1e-9, "{t1:?}");
        assert_eq!(t1.passing_side.as_deref(), Some("port-to-port"));
        // Target 2 at 100 s: 100 m West of the own ship, which is right astern of it.
        let t2 = &s.targets[1];
        assert_eq!(t2.passing_side.as_deref(), Some("astern"), "{t2:?}");
        assert_eq!((t2.action_range_m, t2.action_tcpa_s), (None, None));
    }
}
