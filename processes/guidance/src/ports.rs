//! The guidance process's adapter to the bus.
//!
//! Until the tracking process exists, guidance takes the target list the plant publishes
//! (`fairway/truth/targets`) as the output of a perfect tracker; this function is the one place
//! to change when tracks arrive.

use crate::{Guidance, GuidanceParams, Mode, OwnShip, Track};
use fairway_model::geometry::rotate_body_to_ned;
use fairway_model::los::LosGuidance;
use fairway_scenario::{convert, ClockMode, GuidanceConfig, Scenario};
use fairway_transport::driver::{Pace, PeriodicDriver};
use fairway_transport::health::HealthReporter;
use fairway_transport::{Bus, BusError, Pub, Stamp, Sub};
use fairway_types::{
    services, GuidanceMode, GuidanceReference, ProcessRole, SampleHeader, TargetShips,
    VesselStateSample,
};
use std::sync::atomic::AtomicBool;

/// Guidance parameters of a scenario's `[guidance]`.
pub fn params(c: &GuidanceConfig) -> GuidanceParams {
    GuidanceParams {
        eta: c.eta,
        d_safe_m: c.d_safe_m,
        r_safety_m: c.r_safety_m,
        gamma_rad: c.gamma_deg.to_radians(),
        u_safety_fraction: c.u_safety_fraction,
        r_grounding_m: c.r_grounding_m,
        u_grounding_mps: c.u_grounding_mps,
        colregs: c.colregs,
        give_way_range_m: c.give_way_range_m,
        stand_on_act_range_m: c.stand_on_act_range_m,
        min_cpa_m: c.min_cpa_m,
        colreg_range_m: c.colreg_range_m,
        predict_targets: c.predict_targets,
        prediction_horizon_s: c.prediction_horizon_s,
        slide_along_hazards: c.slide_along_hazards,
    }
}

fn tracks_of(targets: &TargetShips) -> Vec<Track> {
    targets
        .valid()
        .iter()
        .map(|t| Track {
            id: t.id,
            position: [t.north_m, t.east_m],
            velocity: [
                t.speed_mps * t.course_rad.cos(),
                t.speed_mps * t.course_rad.sin(),
            ],
        })
        .collect()
}

/// Building the guidance of a scenario failed.
#[derive(Debug, thiserror::Error)]
pub enum GuidanceBuildError {
    /// The own ship's path is degenerate.
    #[error("own_ship: {0}")]
    Path(#[from] fairway_model::los::LosNewError),
    /// The chart cannot be read.
    #[error(transparent)]
    Chart(#[from] fairway_charts::ChartLoadError),
}

/// Guidance with its LOS path, chart and rate.
pub struct GuidanceNode {
    guidance: Guidance,
    hazards: Option<fairway_charts::Hazards>,
    los: LosGuidance,
    period_ns: u64,
    next_due_ns: u64,
    last_ns: Option<u64>,
}

impl GuidanceNode {
    /// The guidance of `scenario`'s own ship, with its chart's hazards if it names one.
    ///
    /// # Errors
    /// A degenerate path or an unreadable chart.
    pub fn new(scenario: &Scenario) -> Result<Self, GuidanceBuildError> {
        let (_, los) = convert::own_ship(scenario)?;
        let hazards = convert::chart_hazards(scenario)?;
        Ok(Self {
            guidance: Guidance::new(params(&scenario.guidance)),
            hazards,
            los,
            period_ns: (1e9 / scenario.guidance.rate_hz).round() as u64,
            next_due_ns: 0,
            last_ns: None,
        })
    }

    /// One step on the measured state at `sim_time_ns` with the current targets.
    pub fn step(
        &mut self,
        sim_time_ns: u64,
        s: &VesselStateSample,
        targets: &TargetShips,
    ) -> GuidanceReference {
        let dt_s = self
            .last_ns
            .map_or(0.0, |t| sim_time_ns.saturating_sub(t) as f64 * 1e-9);
        self.last_ns = Some(sim_time_ns);
        while self.next_due_ns <= sim_time_ns {
            self.next_due_ns += self.period_ns;
        }
        let los = self.los.update([s.north_m, s.east_m], dt_s);
        let u_sp = if los.finished { 0.0 } else { los.speed_des_mps };
        let own = OwnShip {
            position: [s.north_m, s.east_m],
            velocity: rotate_body_to_ned(s.heading_rad, [s.surge_mps, s.sway_mps]),
        };
        let out = self.guidance.step(
            sim_time_ns as f64 * 1e-9,
            &own,
            los.course_des_rad,
            u_sp,
            &tracks_of(targets),
            self.hazards
                .as_ref()
                .and_then(|h| h.closest([s.north_m, s.east_m]))
                .map(|(_, point)| point),
        );
        let mode = match out.mode {
            _ if los.finished => GuidanceMode::Finished,
            Mode::PathFollowing => GuidanceMode::PathFollowing,
            Mode::CollisionAvoidance => GuidanceMode::CollisionAvoidance,
            Mode::AntiGrounding => GuidanceMode::AntiGrounding,
        };
        GuidanceReference {
            heading_des_rad: out.heading_des_rad,
            surge_des_mps: out.surge_des_mps,
            yaw_rate_des_radps: 0.0,
            weight_mu: out.weight_mu,
            d_min_m: if out.d_min_m.is_finite() {
                out.d_min_m
            } else {
                f64::MAX
            },
            cross_track_m: los.cross_track_m,
            course_los_rad: los.course_des_rad,
            active_leg: los.active_leg as u32,
            mode: mode as u32,
        }
    }

    fn due(&self, sim_time_ns: u64) -> bool {
        sim_time_ns >= self.next_due_ns
    }
}

/// The guidance process's ports.
pub struct GuidancePorts {
    bus: Bus,
    state: Sub<VesselStateSample>,
    targets: Sub<TargetShips>,
    reference: Pub<GuidanceReference>,
}

impl GuidancePorts {
    /// Opens the ports.
    ///
    /// # Errors
    /// [`BusError`].
    pub fn open(prefix: &str) -> Result<Self, BusError> {
        let bus = Bus::new(ProcessRole::Guidance, prefix)?;
        Ok(Self {
            state: bus.subscriber(services::OWNSHIP_STATE, 1)?,
            targets: bus.subscriber(services::TRUTH_TARGETS, 1)?,
            reference: bus.publisher(services::GUIDANCE)?,
            bus,
        })
    }

    fn step(
        &mut self,
        node: &mut GuidanceNode,
        health: &mut HealthReporter,
    ) -> Result<Option<SampleHeader>, BusError> {
        let Some((h, s)) = self.state.latest()? else {
            return Ok(None);
        };
        if !node.due(h.sim_time_ns) {
            return Ok(Some(h));
        }
        let targets = self.targets.latest()?.map(|(_, t)| t).unwrap_or_default();
        if !s.is_finite() {
            health.counters().samples_skipped += 1;
            return Ok(Some(h));
        }
        let reference = node.step(h.sim_time_ns, &s, &targets);
        self.reference.send(Stamp::derived_from(&h), &reference)?;
        Ok(Some(h))
    }
}

/// Runs until the final tick or a stop request.
///
/// # Errors
/// [`BusError`].
pub fn run(
    scenario: &Scenario,
    mut node: GuidanceNode,
    mut ports: GuidancePorts,
    stop: &AtomicBool,
) -> Result<(), BusError> {
    let pace = Pace::for_rate(
        scenario.clock.mode == ClockMode::Lockstep,
        scenario.guidance.rate_hz,
        scenario.clock.time_scale,
    );
    PeriodicDriver::new(&ports.bus, pace)?.run(stop, |_, health| {
        Ok(ports.step(&mut node, health)?.map(|h| h.sim_time_ns))
    })
}
