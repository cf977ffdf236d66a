use super::*;
use std::path::Path;

fn scenario(extra: &str) -> Scenario {
    let text = format!(
        "name='t'\nduration_s=60.0\n[own_ship]\nstart={{north_m=0.0,east_m=0.0,heading_deg=0.0,surge_mps=0.0}}\nwaypoints=[{{north_m=2000.0,east_m=0.0}}]\nspeed_mps=7.0\n{extra}"
    );
    let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
    s.validate(Path::new("t.toml")).unwrap();
    s
}

fn command(surge: f64, yaw: f64) -> ControlCommand {
    ControlCommand {
        tau_surge_n: surge,
        tau_yaw_nm: yaw,
        source: ControllerKind::Pid as u32,
        ..Default::default()
    }
}

#[test]
fn zero_order_hold_applies_the_latest_command_until_the_minimum_risk_condition() {
    let mut sim = PlantSim::new(&scenario(
        "[helm]\nsafe_speed_mps = 3.0\nsafe_speed_hold_s = 20.0\n",
    ))
    .unwrap();
    let mut c = command(20_000.0, 100.0);
    c.heading_ref_rad = 0.2;
    assert!(sim.set_command(&c, 0));
    for _ in 0..50 {
        sim.step();
    }
    let out = sim.outputs();
    // Saturated to the actuator limit, and flagged.
    assert_eq!(out.applied.applied.surge_n, 13_100.0);
    assert_eq!(out.applied.commanded.surge_n, 20_000.0);
    assert_eq!(out.applied.saturated_mask & 1, 1);
    assert_eq!(out.applied.command_source, ControllerKind::Pid as u32);
    assert!(out.truth.surge_mps > 1.0);
    assert!(!sim.in_mrc(), "1.0 s is not more than the timeout");
    // Silence: the plant holds the command's heading, slows to the safe speed, then stops.
    sim.step();
    assert!(sim.in_mrc());
    for _ in 0..(15.0 / sim.dt_s) as usize {
        sim.step();
    }
    let out = sim.outputs();
    assert_eq!(out.applied.command_source, ControllerKind::Mrc as u32);
    assert!(out.applied.applied.surge_n < 13_100.0);
    assert!(
        (out.truth.heading_rad - 0.2).abs() < 0.05,
        "{:?}",
        out.truth
    );
    assert!(out.truth.surge_mps <= 3.3, "{:?}", out.truth);
    for _ in 0..(40.0 / sim.dt_s) as usize {
        sim.step();
    }
    let out = sim.outputs();
    assert!(out.truth.surge_mps.abs() < 0.3, "stopped: {:?}", out.truth);
    // A valid command ends it; corrupt ones are refused.
    assert!(sim.set_command(&command(1000.0, 0.0), sim.sim_time_ns()));
    assert!(!sim.in_mrc());
    assert!(
        !sim.set_command(&command(f64::NAN, 0.0), 0),
        "non-finite commands are refused"
    );
    assert!(
        !sim.set_command(&command(1e300, 0.0), 0),
        "so are absurd ones"
    );
}

#[test]
fn targets_follow_their_waypoints() {
    let sim_text = "[[targets]]\nid=7\nspeed_mps=5.0\nwaypoints=[{north_m=1000.0,east_m=500.0},{north_m=1000.0,east_m=-1500.0}]\n";
    let mut sim = PlantSim::new(&scenario(sim_text)).unwrap();
    for _ in 0..(60.0 / sim.dt_s) as usize {
        sim.step();
    }
    let t = sim.outputs().targets;
    assert_eq!(t.count, 1);
    let ship = t.ships[0];
    assert_eq!(ship.id, 7);
    // Heading West along north = 1000 at about 5 m/s.
    assert!((ship.north_m - 1000.0).abs() < 5.0, "{ship:?}");
    assert!(ship.east_m < 500.0 - 200.0, "{ship:?}");
    assert!((ship.speed_mps - 5.0).abs() < 0.5, "{ship:?}");
}

#[test]
fn side_current_and_wind_are_felt_and_reported() {
    let extra = "[disturbances.current]\nspeed_mps=0.5\ndirection_deg=90.0\n[disturbances.wind]\nspeed_mps=10.0\ndirection_deg=90.0\n";
    let mut sim = PlantSim::new(&scenario(extra)).unwrap();
    for _ in 0..(30.0 / sim.dt_s) as usize {
        sim.step();
    }
    let out = sim.outputs();
    // Pushed East with no control at all.
    assert!(out.truth.east_m > 10.0, "{:?}", out.truth);
    assert!(out.disturbance.wind.sway_n > 100.0, "{:?}", out.disturbance);
    assert_eq!(out.disturbance.current_speed_mps, 0.5);
    let d = out.disturbance;
    for (sum, parts) in [
        (
            d.total_equivalent.surge_n,
            d.wind.surge_n + d.waves.surge_n + d.current_equivalent.surge_n,
        ),
        (
            d.total_equivalent.sway_n,
            d.wind.sway_n + d.waves.sway_n + d.current_equivalent.sway_n,
        ),
    ] {
        assert!((sum - parts).abs() < 1e-9);
    }
}

#[test]
fn same_seeds_same_world() {
    let extra = "[sensors]\nposition_std_m=1.0\n[disturbances.waves]\nsignificant_height_m=0.5\npeak_period_s=4.0\ndirection_deg=45.0\n";
    let run = || {
        let mut sim = PlantSim::new(&scenario(extra)).unwrap();
        sim.set_command(&command(7000.0, 50.0), 0);
        (0..200)
            .map(|_| {
                sim.step();
                sim.outputs()
            })
            .last()
            .unwrap()
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    assert_ne!(a.measured.north_m, a.truth.north_m, "noise is applied");
}
