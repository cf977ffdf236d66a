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
    let out = g.step(0.0, &own_north(0.0), 0.3, 7.0, &[], None);
    assert_eq!(out.mode, Mode::PathFollowing);
    assert_eq!(
        (out.heading_des_rad, out.surge_des_mps, out.weight_mu),
        (0.3, 7.0, 0.0)
    );
    assert!(out.d_min_m.is_infinite());
}

#[test]
fn head_on_turns_to_starboard_and_slows() {
    let mut g = Guidance::new(GuidanceParams::default());
    let ts = Track {
        id: 1,
        position: [300.0, 5.0],
        velocity: [-7.0, 0.0],
    };
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[ts], None);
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
    assert_eq!(out.encounters[0].1.situation, colreg::Situation::HeadOn);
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
        position: [-300.0, 5.0],
        velocity: [7.0, 0.0],
    };
    let out = g.step(0.0, &own, los, 7.0, &[ts], None);
    let turn = wrap_pi(out.heading_des_rad - los);
    assert!(turn > 0.1 && turn < 2.5, "turn {}", turn.to_degrees());
}

#[test]
fn stand_on_keeps_course_until_the_give_way_ship_is_not_acting() {
    let crossing_from_port = |n: f64, e: f64| Track {
        id: 3,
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
        None,
    );
    assert_eq!(out.mode, Mode::PathFollowing, "{out:?}");
    assert_eq!(out.encounters[0].1.situation.role(), colreg::Role::StandOn);
    assert!(!out.encounters[0].2);
    // Close and still on a collision course: act (rule 17b).
    let out = g.step(
        1.0,
        &own_north(250.0),
        NORTH,
        7.0,
        &[crossing_from_port(450.0, -200.0)],
        None,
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
        None,
    );
    assert_eq!(out.mode, Mode::CollisionAvoidance);
}

#[test]
fn a_hazard_ahead_turns_away_and_slows_to_u_grounding() {
    let mut g = Guidance::new(GuidanceParams::default());
    // Shore point ahead and slightly to port: turn to starboard, away from it.
    let out = g.step(0.0, &own_north(0.0), NORTH, 7.0, &[], Some([60.0, -20.0]));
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
        literal.step(0.0, &own, NORTH, 7.0, &[ts], None).mode,
        Mode::CollisionAvoidance
    );
    assert_eq!(
        predicted.step(0.0, &own, NORTH, 7.0, &[ts], None).mode,
        Mode::PathFollowing
    );
}

#[test]
fn near_a_hazard_the_path_leads_into_the_boat_slides_along_it() {
    // Shore dead ahead: the paper's heading goes straight back; sliding turns it by gamma to
    // the side nearer the path instead.
    let alpha = std::f64::consts::PI; // field points South, the path North
    let slid = slide_direction(alpha, NORTH, std::f64::consts::FRAC_PI_4);
    assert!((wrap_pi(slid - alpha).abs() - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    // A path already leading away keeps the paper's direction.
    assert_eq!(slide_direction(0.2, 0.0, std::f64::consts::FRAC_PI_4), 0.2);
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
            position: ts,
            velocity: [-7.0, 0.0],
        };
        let out = g.step(k as f64 * dt, &own, psi_los, 7.0, &[track], None);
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
