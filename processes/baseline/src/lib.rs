//! The baseline controller: LOS guidance + colav-simulator's feedback-linearising surge-heading
//! PID (method.md sections 2 and 5). It is the paper's comparison controller and the NMPC's
//! fallback: it always runs, in its own process, and proposes its command to the helm.
//!
//! [`Baseline`] is plain logic fed with states and their simulated time; [`ports`] ties it to
//! the bus.

pub mod ports;

use fairway_model::dynamics::VesselState;
use fairway_model::los::{LosGuidance, LosNewError};
use fairway_model::params::VesselParams;
use fairway_model::pid::FlshController;
use fairway_model::schedule::RateGrid;
use fairway_scenario::{convert, Scenario};
use fairway_types::{
    ControlCommand, ControllerKind, GuidanceMode, GuidanceReference, VesselStateSample,
};

/// LOS + PID.
#[derive(Debug, Clone)]
pub struct Baseline {
    params: VesselParams,
    los: LosGuidance,
    pid: FlshController,
    schedule: RateGrid,
}

/// One control step's outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineOutput {
    /// The command.
    pub command: ControlCommand,
    /// The LOS reference it tracks.
    pub reference: GuidanceReference,
}

impl Baseline {
    /// The controller of `scenario`'s own ship.
    ///
    /// # Errors
    /// [`LosNewError`] for a degenerate path.
    pub fn new(scenario: &Scenario) -> Result<Self, LosNewError> {
        let (_, los) = convert::own_ship(scenario)?;
        Ok(Self {
            params: VesselParams::telemetron(),
            los,
            pid: FlshController::new(convert::flsh_gains(&scenario.controller.pid)),
            schedule: RateGrid::from_rate_hz(scenario.controller.rate_hz),
        })
    }

    /// Whether a control step is due at `sim_time_ns` (the controller runs at its own rate).
    pub fn due(&self, sim_time_ns: u64) -> bool {
        self.schedule.due(sim_time_ns)
    }

    fn command(
        &mut self,
        x: &VesselState,
        psi_des_rad: f64,
        u_des_mps: f64,
        dt_s: f64,
    ) -> ControlCommand {
        let tau = self
            .pid
            .compute(&self.params, x, psi_des_rad, u_des_mps, 0.0, dt_s);
        ControlCommand {
            tau_surge_n: tau.surge_n,
            tau_yaw_nm: tau.yaw_nm,
            heading_ref_rad: psi_des_rad,
            surge_ref_mps: u_des_mps,
            yaw_rate_ref_radps: 0.0,
            source: ControllerKind::Pid as u32,
            status: 0,
        }
    }

    /// One control step following a guidance reference instead of the own LOS (the NMPC's
    /// fallback follows the same potential-field reference the NMPC does).
    pub fn step_reference(
        &mut self,
        sim_time_ns: u64,
        state: &VesselStateSample,
        r: &GuidanceReference,
    ) -> ControlCommand {
        let dt_s = self.schedule.step(sim_time_ns);
        let x = convert::state_from_sample(state);
        self.command(&x, r.heading_des_rad, r.surge_des_mps, dt_s)
    }

    /// One control step on the own LOS for the measured `state` at `sim_time_ns`.
    pub fn step(&mut self, sim_time_ns: u64, state: &VesselStateSample) -> BaselineOutput {
        self.step_capped(sim_time_ns, state, f64::INFINITY)
    }

    /// As [`Baseline::step`] with the speed held to at most `max_surge_mps`: what the baseline
    /// does when the guidance it follows has gone stale (its own LOS, at the safe speed).
    pub fn step_capped(
        &mut self,
        sim_time_ns: u64,
        state: &VesselStateSample,
        max_surge_mps: f64,
    ) -> BaselineOutput {
        let dt_s = self.schedule.step(sim_time_ns);
        let x = convert::state_from_sample(state);
        let los = self.los.update(x.position(), dt_s);
        // At the end of the path: stop on the last leg's heading.
        let u_des = if los.finished {
            0.0
        } else {
            los.speed_des_mps.min(max_surge_mps)
        };
        BaselineOutput {
            command: self.command(&x, los.course_des_rad, u_des, dt_s),
            reference: GuidanceReference {
                heading_des_rad: los.course_des_rad,
                surge_des_mps: u_des,
                yaw_rate_des_radps: 0.0,
                weight_mu: 0.0,
                d_min_m: f64::MAX,
                cross_track_m: los.cross_track_m,
                course_los_rad: los.course_des_rad,
                active_leg: los.active_leg as u32,
                mode: if los.finished {
                    GuidanceMode::Finished
                } else {
                    GuidanceMode::PathFollowing
                } as u32,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_model::dynamics::Tau;
    use std::path::Path;

    #[test]
    fn closes_the_loop_on_a_dogleg_path() {
        let s = Scenario::parse(
            "name='t'\nduration_s=1.0\n[own_ship]\nstart={north_m=0.0,east_m=0.0,heading_deg=0.0}\nwaypoints=[{north_m=800.0,east_m=0.0},{north_m=800.0,east_m=800.0,speed_mps=4.0}]\nspeed_mps=7.0\n",
            Path::new("t.toml"),
        )
        .unwrap();
        let p = VesselParams::telemetron();
        let mut c = Baseline::new(&s).unwrap();
        let mut x = VesselState {
            surge_mps: 7.0,
            ..Default::default()
        };
        let dt = 0.02;
        let mut cmd = Tau::default();
        let mut max_xte_second_leg: f64 = 0.0;
        for k in 0..(400.0 / dt) as u64 {
            let t_ns = (k as f64 * dt * 1e9).round() as u64;
            if c.due(t_ns) {
                let sample = VesselStateSample {
                    north_m: x.north_m,
                    east_m: x.east_m,
                    heading_rad: x.heading_rad,
                    surge_mps: x.surge_mps,
                    sway_mps: x.sway_mps,
                    yaw_rate_radps: x.yaw_rate_radps,
                    ..Default::default()
                };
                let out = c.step(t_ns, &sample);
                cmd = Tau::control(out.command.tau_surge_n, out.command.tau_yaw_nm);
                if out.reference.active_leg == 1 && x.east_m > 300.0 && x.east_m < 700.0 {
                    max_xte_second_leg = max_xte_second_leg.max(out.reference.cross_track_m.abs());
                }
            }
            x = x.rk4_step(&p, cmd, Tau::default(), [0.0; 2], dt);
        }
        // It turned onto the second leg, held it, and stopped near its end.
        assert!(max_xte_second_leg < 5.0, "cross-track {max_xte_second_leg}");
        assert!(
            (x.north_m - 800.0).abs() < 30.0 && x.east_m > 700.0,
            "{x:?}"
        );
        assert!(x.surge_mps.abs() < 0.5, "stopped at the end: {x:?}");
    }

    #[test]
    fn runs_at_its_own_rate() {
        let s = Scenario::parse(
            "name='t'\nduration_s=1.0\n[own_ship]\nstart={north_m=0.0,east_m=0.0}\nwaypoints=[{north_m=800.0,east_m=0.0}]\nspeed_mps=7.0\n",
            Path::new("t.toml"),
        )
        .unwrap();
        let mut c = Baseline::new(&s).unwrap();
        let steps = (0..50u64)
            .filter(|k| {
                let t = k * 20_000_000;
                let due = c.due(t);
                if due {
                    c.step(t, &VesselStateSample::default());
                }
                due
            })
            .count();
        assert_eq!(steps, 10, "10 Hz over 1 s of 50 Hz ticks");
    }
}
