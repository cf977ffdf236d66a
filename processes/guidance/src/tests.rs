use super::*;
use fairway_model::dynamics::{Tau, VesselState};
use fairway_model::geometry::distance_m;
use fairway_model::params::VesselParams;
use fairway_model::pid::{FlshController, FlshGains};

const NORTH: f64 = 0.0;

fn own_north(n: f64) -> OwnShip {
    OwnShip {
        position: [n, 0.0],
        velocity: [7.0, 0.0],
    }
}

#[test]
fn the_field_repels_and_vanishes_at_its_range() {
    let f = repulsive_force([0.0, 0.0], [100.0, 0.0], 1.0, 2000.0);
    assert!(
        f[0] < 0.0 && f[1] == 0.0,
        "points away from the obstacle: {f:?}"
    );
    let expected = (1.0 / 100.0 - 1.0 / 2000.0) / 100.0f64.powi(2);
    assert!((f[0].abs() - expected).abs() < 1e-15);
    assert_eq!(
        repulsive_force([0.0, 0.0], [2500.0, 0.0], 1.0, 2000.0),
        [0.0, 0.0]
    );
}

#[test]
fn open_water_is_plain_path_following() {
    let mut g = Guidance::new(GuidanceParams::default());
    let out = g.step(0.0, &own_north(0.0), 0.3, 7.0, &[], &[]);
    assert_eq!(out.mode, Mode::PathFollowing);
    assert_eq!(
        (out.heading_des_rad, out.surge_des_mps, out.weight_mu),
        (0.3, 7.0, 0.0)
    );
    assert!(out.d_min_m.is_infinite());
}

#[test]
fn every_track_is_reported_with_its_range_and_cpa() {
    // One far and opening, one head-on within reach; NaN tracks are ignored.
    let far = Track {
        id: 8,
        mmsi: 257_000_008,
        position: [-3000.0, 0.0],
        velocity: [-7.0, 0.0],
    };
    let near = Track {
        id: 9,
        mmsi: 0,
        position: [300.0, 5.0],
        velocity: [-7.0, 0.0],
    };
    let bad = Track {
        id: 10,
        position: [f64::NAN, 0.0],
        ..near
    };
    let mut g = Guidance::new(GuidanceParams::default());
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[far, near, bad], &[]);
    assert_eq!(out.encounters.len(), 2);
    let (f, n) = (&out.encounters[0], &out.encounters[1]);
    assert_eq!(
        (f.track_id, f.mmsi, f.situation, f.acting),
        (8, 257_000_008, None, false)
    );
    assert!((f.range_m - 3000.0).abs() < 1e-9 && f.tcpa_s < 0.0, "{f:?}");
    assert_eq!(
        (n.situation, n.acting),
        (Some(colreg::Situation::HeadOn), true)
    );
    assert!((n.tcpa_s - 300.0 / 14.0).abs() < 1e-9 && (n.dcpa_m - 5.0).abs() < 1e-9);
}

#[test]
fn head_on_turns_to_starboard_and_slows() {
    let mut g = Guidance::new(GuidanceParams::default());
    let ts = Track {
        id: 1,
        mmsi: 0,
        position: [300.0, 5.0],
        velocity: [-7.0, 0.0],
    };
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[ts], &[]);
    assert_eq!(out.mode, Mode::CollisionAvoidance);
    assert!(
        out.heading_des_rad > 0.2,
        "starboard: {}",
        out.heading_des_rad.to_degrees()
    );
    assert!(
        out.surge_des_mps < 7.0 && out.surge_des_mps >= 3.5,
        "{}",
        out.surge_des_mps
    );
    assert_eq!(out.weight_mu, 1.0, "inside r_safety the weight saturates");
    assert_eq!(out.encounters[0].situation, Some(colreg::Situation::HeadOn));
    assert!(out.encounters[0].acting);
}

#[test]
fn a_ship_crossing_from_starboard_is_given_way_to_starboard() {
    // Scenario 2 at 400 m: the target 45 deg on the starboard bow, crossing to port. The
    // field points away from it (South-West), alpha - gamma due South: opposite the LOS.
    let ts = Track {
        id: 5,
        mmsi: 0,
        position: [283.0, 283.0],
        velocity: [0.0, -7.0],
    };
    let mut g = Guidance::new(GuidanceParams::default());
    for k in 0..5 {
        // Nudge the geometry either side of the exact opposite: the turn stays to starboard.
        let own = OwnShip {
            position: [0.0, -2.0 + k as f64],
            velocity: [7.0, 0.0],
        };
        let out = g.step(k as f64, &own, NORTH, 7.0, &[ts], &[]);
        assert_eq!(out.mode, Mode::CollisionAvoidance);
        assert!(
            out.heading_des_rad > 0.2,
            "starboard: {}",
            out.heading_des_rad.to_degrees()
        );
    }
}

#[test]
fn overtaking_keeps_the_speed_plan() {
    // A 3 m/s target 300 m ahead on the same track: overtaking, give way, but no slowdown.
    let ts = Track {
        id: 6,
        mmsi: 0,
        position: [300.0, 10.0],
        velocity: [3.0, 0.0],
    };
    let mut g = Guidance::new(GuidanceParams::default());
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[ts], &[]);
    assert_eq!(
        out.encounters[0].situation,
        Some(colreg::Situation::Overtaking)
    );
    assert_eq!(out.mode, Mode::CollisionAvoidance);
    assert!(out.heading_des_rad.abs() > 0.1, "{out:?}");
    assert_eq!(out.surge_des_mps, 7.0);
}

#[test]
fn headings_blend_on_the_circle() {
    let mut g = Guidance::new(GuidanceParams {
        colregs: false,
        predict_targets: false,
        ..Default::default()
    });
    // Heading South (LOS 179 deg) with a target dead ahead: the result stays near South,
    // turned to starboard (towards West, i.e. more than 180 deg), never through North.
    let los = 179f64.to_radians();
    let own = OwnShip {
        position: [0.0, 0.0],
        velocity: [-7.0, 0.0],
    };
    let ts = Track {
        id: 2,
        mmsi: 0,
        position: [-300.0, 5.0],
        velocity: [7.0, 0.0],
    };
    let out = g.step(0.0, &own, los, 7.0, &[ts], &[]);
    let turn = wrap_pi(out.heading_des_rad - los);
    assert!(turn > 0.1 && turn < 2.5, "turn {}", turn.to_degrees());
}

#[test]
fn stand_on_keeps_course_until_the_give_way_ship_is_not_acting() {
    let crossing_from_port = |n: f64, e: f64| Track {
        id: 3,
        mmsi: 0,
        position: [n, e],
        velocity: [0.0, 7.0],
    };
    let mut g = Guidance::new(GuidanceParams::default());
    // 500 m ahead on the port side, collision course: stand on.
    let out = g.step(
        0.0,
        &own_north(0.0),
        NORTH,
        7.0,
        &[crossing_from_port(500.0, -500.0)],
        &[],
    );
    assert_eq!(out.mode, Mode::PathFollowing, "{out:?}");
    assert_eq!(out.encounters[0].role(), Some(colreg::Role::StandOn));
    assert!(!out.encounters[0].acting);
    // Close and still on a collision course: act (rule 17b).
    let out = g.step(
        1.0,
        &own_north(250.0),
        NORTH,
        7.0,
        &[crossing_from_port(450.0, -200.0)],
        &[],
    );
    assert_eq!(out.mode, Mode::CollisionAvoidance, "{out:?}");
    // The paper's literal behaviour (colregs off) manoeuvres at once.
    let mut literal = Guidance::new(GuidanceParams {
        colregs: false,
        predict_targets: false,
        ..Default::default()
    });
    let out = literal.step(
        0.0,
        &own_north(0.0),
        NORTH,
        7.0,
        &[crossing_from_port(250.0, -250.0)],
        &[],
    );
    assert_eq!(out.mode, Mode::CollisionAvoidance);
}

#[test]
fn a_hazard_ahead_turns_away_and_slows_to_u_grounding() {
    let mut g = Guidance::new(GuidanceParams::default());
    // Shore point ahead and slightly to port: turn to starboard, away from it.
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[], &[[60.0, -20.0]]);
    assert_eq!(out.mode, Mode::AntiGrounding);
    assert!(
        out.heading_des_rad > 0.3,
        "{}",
        out.heading_des_rad.to_degrees()
    );
    assert!(out.surge_des_mps < 7.0 && out.surge_des_mps > 3.0);
    assert!((out.d_min_m - 60f64.hypot(20.0)).abs() < 1e-9);
}

#[test]
fn prediction_drops_a_target_that_has_passed() {
    // Astern, within r_safety, opening: the paper's field still pushes; with predictions the
    // pair is known to be opening and the boat keeps to its path.
    let ts = Track {
        id: 4,
        mmsi: 0,
        position: [-300.0, 50.0],
        velocity: [-7.0, 0.0],
    };
    let params = GuidanceParams {
        colregs: false,
        ..Default::default()
    };
    let mut literal = Guidance::new(GuidanceParams {
        predict_targets: false,
        ..params
    });
    let mut predicted = Guidance::new(params);
    let own = own_north(0.0);
    assert_eq!(
        literal.step(0.0, &own, NORTH, 7.0, &[ts], &[]).mode,
        Mode::CollisionAvoidance
    );
    assert_eq!(
        predicted.step(0.0, &own, NORTH, 7.0, &[ts], &[]).mode,
        Mode::PathFollowing
    );
}

#[test]
fn near_a_hazard_the_path_leads_into_the_boat_slides_along_it() {
    let tilt = std::f64::consts::FRAC_PI_4;
    // Field points South (hazard dead ahead of a northbound path), slightly to one side.
    let alpha = std::f64::consts::PI - 0.01;
    let (h0, side) = slide_heading(alpha, NORTH, tilt, 0.0, None);
    assert!(
        wrap_pi(h0 - NORTH).abs() < 1e-12,
        "w = 0 is the LOS heading"
    );
    let side = side.expect("the path leads into the hazard: a side is chosen");
    let (h1, _) = slide_heading(alpha, NORTH, tilt, 1.0, Some(side));
    assert!(
        (wrap_pi(h1 - alpha).abs() - tilt).abs() < 1e-12,
        "w = 1 is alpha turned by the tilt: {}",
        h1.to_degrees()
    );
    // A path already leading away keeps the paper's blend towards alpha, and no side.
    let (h, side) = slide_heading(0.2, 0.0, tilt, 0.5, Some(1.0));
    assert!((h - 0.1).abs() < 1e-12 && side.is_none());
}

#[test]
fn the_side_is_latched_while_rounding_a_hazard() {
    // The latch itself, one second apart: without the reference's rate limit.
    let mut g = Guidance::new(GuidanceParams {
        heading_rate_max_radps: 10.0,
        ..Default::default()
    });
    // A shore point ahead and to port: the boat turns to starboard.
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[], &[[60.0, -20.0]]);
    assert_eq!(out.mode, Mode::AntiGrounding);
    assert!(
        out.heading_des_rad > 0.3,
        "{}",
        out.heading_des_rad.to_degrees()
    );
    // Later, beside the hazard (it lies West), the LOS points back across it to the path, just
    // past the opposite of the field: the nearer side has flipped. The latched boat carries on
    // northwards; a fresh one would turn back south.
    let beside = OwnShip {
        position: [60.0, 60.0],
        velocity: [7.0, 0.0],
    };
    let los = (-100f64).to_radians();
    let latched = g.step(1.0, &beside, los, 7.0, &[], &[[60.0, 0.0]]);
    let fresh =
        Guidance::new(GuidanceParams::default()).step(1.0, &beside, los, 7.0, &[], &[[60.0, 0.0]]);
    assert!(
        latched.heading_des_rad.cos() > 0.5,
        "{}",
        latched.heading_des_rad.to_degrees()
    );
    assert!(
        fresh.heading_des_rad.cos() < 0.0,
        "{}",
        fresh.heading_des_rad.to_degrees()
    );
}

/// Closest point of a circular islet of `radius_m` round `centre` to `p`.
fn closest_on_circle(p: [f64; 2], centre: [f64; 2], radius_m: f64) -> [f64; 2] {
    let d = [p[0] - centre[0], p[1] - centre[1]];
    let n = d[0].hypot(d[1]).max(1e-9);
    [
        centre[0] + radius_m * d[0] / n,
        centre[1] + radius_m * d[1] / n,
    ]
}

#[test]
fn a_round_islet_on_the_path_is_passed_at_a_margin() {
    // The path runs North along east = 0 straight across an islet of radius 150 m at N 1000:
    // the boat must round it, keep off it, and get back to the path beyond it.
    let p = VesselParams::telemetron();
    let mut g = Guidance::new(GuidanceParams::default());
    let mut pid = FlshController::new(FlshGains::default());
    let mut os = VesselState {
        surge_mps: 7.0,
        ..Default::default()
    };
    let (centre, radius) = ([1000.0, 0.0], 150.0);
    let dt = 0.1;
    let mut min_d = f64::INFINITY;
    for k in 0..(600.0 / dt) as usize {
        let own = OwnShip {
            position: os.position(),
            velocity: fairway_model::geometry::rotate_body_to_ned(
                os.heading_rad,
                [os.surge_mps, os.sway_mps],
            ),
        };
        let psi_los = (-os.east_m / 66.7).atan();
        let point = closest_on_circle(os.position(), centre, radius);
        let out = g.step(k as f64 * dt, &own, psi_los, 7.0, &[], &[point]);
        let tau: Tau = pid.compute(&p, &os, out.heading_des_rad, out.surge_des_mps, 0.0, dt);
        os = os.rk4_step(&p, tau, Tau::default(), [0.0; 2], dt);
        min_d = min_d.min(distance_m(os.position(), centre) - radius);
    }
    assert!(min_d > 30.0, "closest approach to the shore {min_d:.1} m");
    assert!(os.north_m > 1500.0, "past the islet: N {:.0}", os.north_m);
    assert!(
        os.east_m.abs() < 50.0,
        "back on the path: E {:.0}",
        os.east_m
    );
}

/// Closed loop in-process: the own ship (PID on the guidance reference) against a head-on target
/// that never manoeuvres. Returns the closest approach and the largest starboard heading change.
fn head_on_closed_loop(params: GuidanceParams) -> (f64, f64) {
    let p = VesselParams::telemetron();
    let mut g = Guidance::new(params);
    let mut pid = FlshController::new(FlshGains::default());
    let mut os = VesselState {
        surge_mps: 7.0,
        ..Default::default()
    };
    let mut ts = [2000.0, 0.0];
    let dt = 0.1;
    let (mut cpa_m, mut max_turn) = (f64::INFINITY, 0.0f64);
    for k in 0..(300.0 / dt) as usize {
        let own = OwnShip {
            position: os.position(),
            velocity: fairway_model::geometry::rotate_body_to_ned(
                os.heading_rad,
                [os.surge_mps, os.sway_mps],
            ),
        };
        // Straight-line LOS back to the track North along east = 0.
        let psi_los = (-os.east_m / 66.7).atan();
        let track = Track {
            id: 1,
            mmsi: 0,
            position: ts,
            velocity: [-7.0, 0.0],
        };
        let out = g.step(k as f64 * dt, &own, psi_los, 7.0, &[track], &[]);
        let tau: Tau = pid.compute(&p, &os, out.heading_des_rad, out.surge_des_mps, 0.0, dt);
        os = os.rk4_step(&p, tau, Tau::default(), [0.0; 2], dt);
        ts[0] -= 7.0 * dt;
        cpa_m = cpa_m.min(distance_m(os.position(), ts));
        max_turn = max_turn.max(os.heading_rad);
    }
    (cpa_m, max_turn.to_degrees())
}

#[test]
fn head_on_closed_loop_passes_port_to_port() {
    let (cpa_m, max_turn_deg) = head_on_closed_loop(GuidanceParams::default());
    assert!(cpa_m > 100.0, "CPA {cpa_m:.1} m");
    assert!(
        max_turn_deg > 30.0,
        "a readily apparent starboard turn: {max_turn_deg:.1} deg"
    );
}

/// Closed loop in-process against a target that never manoeuvres, starting at `ts0` with
/// velocity `v_ts`, the own ship on a path North along east = 0 at `u_sp`. Returns the closest
/// approach and the largest heading change to port and to starboard \[deg\].
fn stand_on_closed_loop(ts0: [f64; 2], v_ts: [f64; 2], u_sp: f64, t_end: f64) -> (f64, f64, f64) {
    let p = VesselParams::telemetron();
    let mut g = Guidance::new(GuidanceParams::default());
    let mut pid = FlshController::new(FlshGains::default());
    let mut os = VesselState {
        surge_mps: u_sp,
        ..Default::default()
    };
    let mut ts = ts0;
    let dt = 0.1;
    let (mut cpa_m, mut port, mut starboard) = (f64::INFINITY, 0.0f64, 0.0f64);
    for k in 0..(t_end / dt) as usize {
        let own = OwnShip {
            position: os.position(),
            velocity: fairway_model::geometry::rotate_body_to_ned(
                os.heading_rad,
                [os.surge_mps, os.sway_mps],
            ),
        };
        let psi_los = (-os.east_m / 66.7).atan();
        let track = Track {
            id: 1,
            mmsi: 0,
            position: ts,
            velocity: v_ts,
        };
        let out = g.step(k as f64 * dt, &own, psi_los, u_sp, &[track], &[]);
        let tau: Tau = pid.compute(&p, &os, out.heading_des_rad, out.surge_des_mps, 0.0, dt);
        os = os.rk4_step(&p, tau, Tau::default(), [0.0; 2], dt);
        ts = [ts[0] + v_ts[0] * dt, ts[1] + v_ts[1] * dt];
        cpa_m = cpa_m.min(distance_m(os.position(), ts));
        let h = wrap_pi(os.heading_rad).to_degrees();
        port = port.max(-h);
        starboard = starboard.max(h);
    }
    (cpa_m, port, starboard)
}

#[test]
fn a_stand_on_ship_that_must_act_passes_a_ship_crossing_from_port_at_a_margin() {
    // crossing-stand-on.toml: the target crosses from port on a collision course and never
    // gives way. The own ship stands on, then acts (rule 17(b)) without turning to port
    // towards it (rule 17(c)), and passes it beyond the minimum CPA of 100 m. The paper's
    // field, tilted by gamma, ran the boat beside the target (64 m in the scenario).
    let (cpa_m, port_deg, _) = stand_on_closed_loop([1000.0, -1000.0], [0.0, 7.0], 7.0, 300.0);
    assert!(cpa_m > 100.0, "CPA {cpa_m:.1} m");
    assert!(port_deg < 5.0, "turned {port_deg:.1} deg to port");
}

#[test]
fn a_stand_on_ship_being_overtaken_that_must_act_opens_the_range() {
    // being-overtaken.toml turned North: a 7 m/s target 500 m astern on the same track
    // overtakes the 3 m/s own ship and never gives way. The paper's field passed it at 56 m.
    let (cpa_m, _, starboard_deg) = stand_on_closed_loop([-500.0, 0.0], [7.0, 0.0], 3.0, 400.0);
    assert!(cpa_m > 100.0, "CPA {cpa_m:.1} m");
    assert!(
        starboard_deg > 30.0,
        "a readily apparent turn: {starboard_deg:.1} deg"
    );
}
