//! The plant: the simulated world of a run.
//!
//! [`PlantSim`] integrates the own ship's truth (Telemetron model, RK4, wind, waves, current,
//! input saturation) and the target ships (same model, each following its own waypoints with
//! LOS + the feedback-linearising PID, undisturbed and never manoeuvring for the own ship). The
//! command is a zero-order hold: the latest one applies until a newer one arrives. When none
//! has arrived for longer than `[helm] mrc_timeout_s` (1.0 s: the helm fell silent) the plant
//! applies the minimum-risk condition itself ([`fairway_model::mrc`], the rule the helm and a
//! hardware bridge apply): hold the last good heading on the measured state, slow to the safe
//! speed, then stop. Measured state is truth plus seeded white noise. The target
//! sensors ([`sensors`]: radar and AIS) see the targets from the own ship.
//!
//! No IPC and no clock here: [`ports`] ties it to the bus and chooses lockstep or realtime.
//!
//! Timing convention of the outputs at tick k (time t_k): states are at t_k, `applied` is the
//! force held over [t_{k-1}, t_k), the disturbance is evaluated at t_k.

pub mod ports;
pub mod sensors;

use fairway_model::dynamics::{equivalent_disturbance, saturate, Tau, VesselState};
use fairway_model::environment::{current_body, EnvSample, Environment};
use fairway_model::geometry::wrap_pi;
use fairway_model::los::LosGuidance;
use fairway_model::mrc::MinimumRisk;
use fairway_model::params::VesselParams;
use fairway_model::pid::FlshController;
use fairway_scenario::{convert, Scenario};
use fairway_types::validate::Validate;
use fairway_types::{
    AisReports, AppliedForces, BodyForce, ControlCommand, ControllerKind, RadarScan, TargetShip,
    TargetShips, TrueDisturbance, VesselStateSample, MAX_TARGETS,
};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Building the plant failed.
#[derive(Debug, thiserror::Error)]
pub enum PlantBuildError {
    /// The environment parameters are invalid.
    #[error("disturbances: {0}")]
    Environment(String),
    /// A ship's path is degenerate.
    #[error("{ship}: {detail}")]
    Path {
        /// Which ship.
        ship: String,
        /// Why.
        detail: String,
    },
}

/// A target ship: the same hull, following its own waypoints.
#[derive(Debug, Clone)]
pub struct TargetSim {
    /// Scenario id.
    pub id: u32,
    /// Length overall \[m\].
    pub length_m: f64,
    /// True state.
    pub state: VesselState,
    los: LosGuidance,
    pid: FlshController,
}

/// Own-ship measurement noise.
#[derive(Debug, Clone)]
struct SensorNoise {
    rng: StdRng,
    position: Normal<f64>,
    heading: Normal<f64>,
    velocity: Normal<f64>,
    yaw_rate: Normal<f64>,
}

impl SensorNoise {
    fn new(s: &fairway_scenario::SensorConfig) -> Self {
        // Validation guarantees non-negative finite deviations, so Normal::new cannot fail.
        let n = |sd: f64| Normal::new(0.0, sd.max(0.0)).unwrap_or(Normal::new(0.0, 0.0).unwrap());
        Self {
            rng: StdRng::seed_from_u64(s.seed),
            position: n(s.position_std_m),
            heading: n(s.heading_std_deg.to_radians()),
            velocity: n(s.velocity_std_mps),
            yaw_rate: n(s.yaw_rate_std_degps.to_radians()),
        }
    }

    fn measure(&mut self, x: &VesselState) -> VesselState {
        VesselState {
            north_m: x.north_m + self.position.sample(&mut self.rng),
            east_m: x.east_m + self.position.sample(&mut self.rng),
            heading_rad: wrap_pi(x.heading_rad + self.heading.sample(&mut self.rng)),
            surge_mps: x.surge_mps + self.velocity.sample(&mut self.rng),
            sway_mps: x.sway_mps + self.velocity.sample(&mut self.rng),
            yaw_rate_radps: x.yaw_rate_radps + self.yaw_rate.sample(&mut self.rng),
        }
    }
}

/// Everything the plant publishes at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutputs {
    /// Measured own-ship state.
    pub measured: VesselStateSample,
    /// True own-ship state.
    pub truth: VesselStateSample,
    /// Forces held over the last step.
    pub applied: AppliedForces,
    /// True disturbance at this tick.
    pub disturbance: TrueDisturbance,
    /// True target states.
    pub targets: TargetShips,
    /// The radar scan of this tick, on scan ticks only.
    pub radar: Option<RadarScan>,
    /// The AIS reports received at this tick, if any.
    pub ais: Option<AisReports>,
}

/// The simulated world.
#[derive(Debug, Clone)]
pub struct PlantSim {
    params: VesselParams,
    own: VesselState,
    env: Environment,
    env_now: EnvSample,
    targets: Vec<TargetSim>,
    noise: SensorNoise,
    measured: VesselState,
    dt_s: f64,
    tick: u64,
    applied: AppliedForces,
    command: Option<(ControlCommand, u64)>,
    mrc: MinimumRisk,
    target_sensors: sensors::TargetSensors,
    sensed: sensors::SensorOutputs,
}

impl PlantSim {
    /// Builds the world of `scenario` at tick 0.
    ///
    /// # Errors
    /// [`PlantBuildError`] for invalid disturbance parameters or degenerate paths.
    pub fn new(scenario: &Scenario) -> Result<Self, PlantBuildError> {
        let params = VesselParams::telemetron();
        let (own, _) = convert::own_ship(scenario).map_err(|e| PlantBuildError::Path {
            ship: "own_ship".into(),
            detail: e.to_string(),
        })?;
        let mut env = Environment::new(
            convert::environment_params(scenario),
            params,
            scenario.disturbances.seed,
        )
        .map_err(|e| PlantBuildError::Environment(e.to_string()))?;
        let env_now = env.step(0.0, 0.0, &own);
        let mut targets = Vec::with_capacity(scenario.targets.len());
        for (i, t) in scenario.targets.iter().enumerate().take(MAX_TARGETS) {
            let (state, los) = convert::target(scenario, t).map_err(|e| PlantBuildError::Path {
                ship: format!("targets[{i}]"),
                detail: e.to_string(),
            })?;
            targets.push(TargetSim {
                id: t.id,
                length_m: t.length_m,
                state,
                los,
                pid: FlshController::new(convert::flsh_gains(&scenario.controller.pid)),
            });
        }
        let mut noise = SensorNoise::new(&scenario.sensors);
        let measured = noise.measure(&own);
        let mut target_sensors =
            sensors::TargetSensors::new(&scenario.radar, &scenario.ais, &targets);
        let sensed = target_sensors.sense(0, own.position(), measured.position(), &targets);
        Ok(Self {
            params,
            own,
            env,
            env_now,
            targets,
            noise,
            measured,
            dt_s: scenario.plant_dt_s(),
            tick: 0,
            applied: AppliedForces::default(),
            command: None,
            mrc: {
                let mut mrc = MinimumRisk::new(
                    scenario.helm.mrc(),
                    convert::flsh_gains(&scenario.controller.pid),
                );
                mrc.start(0);
                mrc
            },
            target_sensors,
            sensed,
        })
    }

    /// Current tick.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time of the current tick \[ns\].
    pub fn sim_time_ns(&self) -> u64 {
        (self.tick as f64 * self.dt_s * 1e9).round() as u64
    }

    /// True own-ship state.
    pub fn own(&self) -> &VesselState {
        &self.own
    }

    /// The targets.
    pub fn targets(&self) -> &[TargetSim] {
        &self.targets
    }

    /// Takes a new command (zero-order hold from now on, ending a minimum-risk condition);
    /// `sim_time_ns` is the time of the state it was computed from. A command with a non-finite
    /// or out-of-range field is refused (returns false).
    pub fn set_command(&mut self, command: &ControlCommand, sim_time_ns: u64) -> bool {
        if !command.is_valid() {
            return false;
        }
        self.command = Some((*command, sim_time_ns));
        self.mrc
            .valid_command(self.sim_time_ns(), command.heading_ref_rad);
        true
    }

    /// Whether the plant applies the minimum-risk condition now (no command for too long).
    pub fn in_mrc(&self) -> bool {
        self.mrc.due(self.sim_time_ns())
    }

    /// Advances the world by one step.
    pub fn step(&mut self) {
        let now_ns = self.sim_time_ns();
        let t_s = now_ns as f64 * 1e-9;
        let age_ns = self.command.map_or(0, |(_, at)| now_ns.saturating_sub(at));
        let (commanded, source) = match self.mrc.command(now_ns, &self.measured, &self.params) {
            Some(m) => (m.tau, ControllerKind::Mrc as u32),
            None => match self.command {
                Some((c, _)) => (Tau::control(c.tau_surge_n, c.tau_yaw_nm), c.source),
                // Before the first command, within the timeout: no force.
                None => (Tau::control(0.0, 0.0), ControllerKind::None as u32),
            },
        };
        let applied = saturate(&self.params, commanded);
        let env = self.env_now;
        self.own = self.own.rk4_step(
            &self.params,
            applied,
            Tau::from_array(env.tau_env_body()),
            env.current_ned_mps,
            self.dt_s,
        );
        for t in &mut self.targets {
            let out = t.los.update(t.state.position(), self.dt_s);
            let u_des = if out.finished { 0.0 } else { out.speed_des_mps };
            let tau = t.pid.compute(
                &self.params,
                &t.state,
                out.course_des_rad,
                u_des,
                0.0,
                self.dt_s,
            );
            t.state = t
                .state
                .rk4_step(&self.params, tau, Tau::default(), [0.0; 2], self.dt_s);
        }
        self.tick += 1;
        self.env_now = self.env.step(t_s + self.dt_s, self.dt_s, &self.own);
        self.measured = self.noise.measure(&self.own);
        self.sensed = self.target_sensors.sense(
            self.sim_time_ns(),
            self.own.position(),
            self.measured.position(),
            &self.targets,
        );
        let mask = u32::from(applied.surge_n != commanded.surge_n)
            | (u32::from(applied.yaw_nm != commanded.yaw_nm) << 1);
        self.applied = AppliedForces {
            applied: BodyForce::from_array(applied.to_array()),
            commanded: BodyForce::from_array(commanded.to_array()),
            saturated_mask: mask,
            command_source: source,
            command_age_ns: age_ns,
        };
    }

    /// The samples of the current tick.
    pub fn outputs(&self) -> PlantOutputs {
        let env = &self.env_now;
        let nu = self.own.nu();
        let nu_c = current_body(
            self.own.heading_rad,
            env.current_speed_mps,
            env.current_dir_rad,
        );
        let total = equivalent_disturbance(&self.params, nu, nu_c, env.tau_env_body());
        let env_total = env.tau_env_body();
        let current_eq = [
            total[0] - env_total[0],
            total[1] - env_total[1],
            total[2] - env_total[2],
        ];
        let mut targets = TargetShips {
            count: self.targets.len() as u32,
            ..Default::default()
        };
        for (slot, t) in targets.ships.iter_mut().zip(&self.targets) {
            let s = convert::sample_from_state(&t.state);
            *slot = TargetShip {
                id: t.id,
                reserved: 0,
                north_m: s.north_m,
                east_m: s.east_m,
                heading_rad: s.heading_rad,
                course_rad: s.course_rad,
                speed_mps: s.speed_over_ground_mps,
                length_m: t.length_m,
            };
        }
        PlantOutputs {
            measured: convert::sample_from_state(&self.measured),
            truth: convert::sample_from_state(&self.own),
            applied: self.applied,
            disturbance: TrueDisturbance {
                wind: BodyForce::from_array(env.wind_body),
                waves: BodyForce::from_array(env.wave_body),
                current_equivalent: BodyForce::from_array(current_eq),
                total_equivalent: BodyForce::from_array(total),
                wind_speed_mps: env.wind_speed_mps,
                wind_direction_rad: env.wind_dir_rad,
                current_speed_mps: env.current_speed_mps,
                current_direction_rad: env.current_dir_rad,
            },
            targets,
            radar: self.sensed.radar,
            ais: self.sensed.ais,
        }
    }
}

#[cfg(test)]
mod tests;
