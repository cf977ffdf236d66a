//! From file units (degrees, config structs) and wire samples to the model's types.

use crate::{
    FlowConfig, GaussMarkovConfig, LosConfig, PidGains, Scenario, StartState, TargetConfig,
    Waypoint,
};
use fairway_model::dynamics::VesselState;
use fairway_model::environment::{EnvironmentParams, GaussMarkovParams, WaveParams};
use fairway_model::geometry::wrap_pi;
use fairway_model::los::{LosGuidance, LosNewError, LosParams};
use fairway_model::pid::FlshGains;
use fairway_types::VesselStateSample;

/// Distance of the synthetic waypoint for a ship that only holds its heading \[m\].
const HOLD_COURSE_DISTANCE_M: f64 = 1.0e6;

/// LOS parameters of `[los]`.
pub fn los_params(c: &LosConfig) -> LosParams {
    LosParams {
        lookahead_m: c.lookahead_m,
        k_i: c.integral_gain,
        acceptance_radius_m: c.acceptance_radius_m,
        pass_angle_rad: c.pass_angle_deg.to_radians(),
        ..LosParams::default()
    }
}

/// PID gains of `[controller.pid]` (bands and clamps at colav-simulator's values).
pub fn flsh_gains(g: &PidGains) -> FlshGains {
    FlshGains {
        kp_u: g.kp_surge,
        ki_u: g.ki_surge,
        kp_psi: g.kp_heading,
        kd_psi: g.kd_heading,
        ki_psi: g.ki_heading,
        ..FlshGains::default()
    }
}

fn gauss_markov(g: &GaussMarkovConfig, flow: &FlowConfig) -> GaussMarkovParams {
    GaussMarkovParams {
        mu_speed_per_s: g.speed_mu,
        mu_dir_per_s: g.direction_mu,
        sigma_speed: g.speed_sigma,
        sigma_dir: g.direction_sigma,
        speed_min_mps: g.speed_min_mps,
        speed_max_mps: g.speed_max_mps,
        speed_mean_mps: flow.speed_mps,
        dir_mean_rad: flow.direction_deg.to_radians(),
    }
}

/// The environment of `[disturbances]`.
pub fn environment_params(s: &Scenario) -> EnvironmentParams {
    let d = &s.disturbances;
    let mut p = EnvironmentParams::default();
    if let Some(w) = &d.wind {
        p.wind_speed_mps = w.speed_mps;
        p.wind_dir_rad = w.direction_deg.to_radians();
        p.wind_gm = w.gauss_markov.as_ref().map(|g| gauss_markov(g, w));
    }
    if let Some(c) = &d.current {
        p.current_speed_mps = c.speed_mps;
        p.current_dir_rad = c.direction_deg.to_radians();
        p.current_gm = c.gauss_markov.as_ref().map(|g| gauss_markov(g, c));
    }
    if let Some(w) = &d.waves {
        p.waves = Some(WaveParams {
            hs_m: w.significant_height_m,
            tp_s: w.peak_period_s,
            gamma: w.peak_enhancement,
            n_components: w.components,
            mean_dir_rad: w.direction_deg.to_radians(),
            ..WaveParams::default()
        });
    }
    p
}

fn bearing(from: [f64; 2], to: [f64; 2]) -> f64 {
    (to[1] - from[1]).atan2(to[0] - from[0])
}

/// A ship's path (start first) and the speed of the leg ending at each point.
fn path_of(
    start: [f64; 2],
    start_heading: Option<f64>,
    waypoints: &[Waypoint],
    speed: f64,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut path = vec![start];
    let mut speeds = vec![speed];
    for w in waypoints {
        let p = [w.north_m, w.east_m];
        // A waypoint on top of the previous point would make a zero-length leg.
        if fairway_model::geometry::distance_m(*path.last().unwrap_or(&p), p) > 1e-3 {
            path.push(p);
            speeds.push(w.speed_mps.unwrap_or(speed));
        }
    }
    if path.len() < 2 {
        let h = start_heading.unwrap_or(0.0);
        path.push([
            start[0] + HOLD_COURSE_DISTANCE_M * h.cos(),
            start[1] + HOLD_COURSE_DISTANCE_M * h.sin(),
        ]);
        speeds.push(speed);
    }
    (path, speeds)
}

fn start_state(
    start: [f64; 2],
    heading_deg: Option<f64>,
    surge: Option<f64>,
    path: &[[f64; 2]],
    speeds: &[f64],
) -> VesselState {
    let heading = heading_deg.map_or_else(|| bearing(path[0], path[1]), f64::to_radians);
    VesselState {
        north_m: start[0],
        east_m: start[1],
        heading_rad: wrap_pi(heading),
        surge_mps: surge.unwrap_or(speeds.get(1).copied().unwrap_or(0.0)),
        sway_mps: 0.0,
        yaw_rate_radps: 0.0,
    }
}

/// The own ship's start state and LOS guidance.
///
/// # Errors
/// [`LosNewError`] for a degenerate path (validation normally catches it first).
pub fn own_ship(s: &Scenario) -> Result<(VesselState, LosGuidance), LosNewError> {
    let st: &StartState = &s.own_ship.start;
    let start = [st.north_m, st.east_m];
    let (path, speeds) = path_of(
        start,
        st.heading_deg.map(f64::to_radians),
        &s.own_ship.waypoints,
        s.own_ship.speed_mps,
    );
    let state = start_state(start, st.heading_deg, st.surge_mps, &path, &speeds);
    Ok((state, LosGuidance::new(path, speeds, los_params(&s.los))?))
}

/// A target's start state and LOS guidance (targets use the scenario's `[los]` settings).
///
/// # Errors
/// As [`own_ship`].
pub fn target(s: &Scenario, t: &TargetConfig) -> Result<(VesselState, LosGuidance), LosNewError> {
    let (start, heading, surge, rest) = match &t.start {
        Some(st) => (
            [st.north_m, st.east_m],
            st.heading_deg,
            st.surge_mps,
            &t.waypoints[..],
        ),
        None => {
            let w = &t.waypoints[0];
            ([w.north_m, w.east_m], None, None, &t.waypoints[1..])
        }
    };
    let (path, speeds) = path_of(start, heading.map(f64::to_radians), rest, t.speed_mps);
    let state = start_state(start, heading, surge, &path, &speeds);
    Ok((state, LosGuidance::new(path, speeds, los_params(&s.los))?))
}

/// The model state of a wire sample (course and speed over ground are derived, so dropped).
pub fn state_from_sample(s: &VesselStateSample) -> VesselState {
    VesselState {
        north_m: s.north_m,
        east_m: s.east_m,
        heading_rad: s.heading_rad,
        surge_mps: s.surge_mps,
        sway_mps: s.sway_mps,
        yaw_rate_radps: s.yaw_rate_radps,
    }
}

/// The wire sample of a model state, with course and speed over ground (the kinematics carry
/// the velocity over ground, so they follow from the body velocity and the heading).
pub fn sample_from_state(x: &VesselState) -> VesselStateSample {
    let (s, c) = x.heading_rad.sin_cos();
    let vn = x.surge_mps * c - x.sway_mps * s;
    let ve = x.surge_mps * s + x.sway_mps * c;
    VesselStateSample {
        north_m: x.north_m,
        east_m: x.east_m,
        heading_rad: wrap_pi(x.heading_rad),
        surge_mps: x.surge_mps,
        sway_mps: x.sway_mps,
        yaw_rate_radps: x.yaw_rate_radps,
        course_rad: ve.atan2(vn),
        speed_over_ground_mps: vn.hypot(ve),
    }
}

/// The grounding hazards of the scenario's chart for the own ship's draft, or `None` without a
/// chart.
///
/// # Errors
/// [`fairway_charts::ChartLoadError`] naming the file and layer.
pub fn chart_hazards(
    s: &Scenario,
) -> Result<Option<fairway_charts::Hazards>, fairway_charts::ChartLoadError> {
    let Some(c) = &s.chart else { return Ok(None) };
    let options = fairway_charts::ChartOptions {
        draft_m: fairway_model::params::VesselParams::telemetron().draft_m,
        under_keel_clearance_m: c.under_keel_clearance_m,
        ..Default::default()
    };
    Ok(Some(
        fairway_charts::Chart::load(&c.path, &options)?.hazards(),
    ))
}
