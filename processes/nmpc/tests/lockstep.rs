//! The NMPC's `run` over the real transport in lockstep, in one process: the test plays the
//! plant (clock, state, applying the proposal as the helm would while the NMPC is in charge) and
//! guidance. Each test has its own iceoryx2 prefix.

use fairway_model::geometry::wrap_pi;
use fairway_nmpc::controller::{NmpcController, COMMAND_PREVIOUS_PLAN};
use fairway_nmpc::ports::{run, NmpcPorts};
use fairway_nmpc::sim::Plant;
use fairway_scenario::Scenario;
use fairway_transport::lockstep::LockstepCoordinator;
use fairway_transport::{Bus, Stamp};
use fairway_types::{
    services, ClockTick, ControlCommand, ControllerKind, GuidanceReference, NmpcPlan, NmpcStatus,
    ProcessRole, SolverOutcome, VesselStateSample, TICK_FLAG_FINAL,
};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{mpsc, Arc};
use std::time::Duration;

const TICK_NS: u64 = 20_000_000;

fn scenario(duration_s: f64, nmpc: &str) -> Scenario {
    let text = format!(
        "name = 't'\nduration_s = {duration_s}\n\
         [own_ship]\nstart = {{ north_m = 0.0, east_m = 0.0 }}\n\
         waypoints = [{{ north_m = 1000.0, east_m = 0.0 }}]\nspeed_mps = 7.0\n[nmpc]\n{nmpc}\n"
    );
    let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
    s.validate(Path::new("t.toml")).unwrap();
    s
}

fn prefix(test: &str) -> String {
    format!("fwnmpc{}{test}_", std::process::id())
}

fn clean_up(prefix: &str) {
    fairway_transport::cleanup::remove_dead_nodes(prefix).unwrap();
    let left = fairway_transport::cleanup::leftover_files(prefix);
    let leaks: Vec<_> = left
        .iter()
        .filter(|p| !p.to_string_lossy().ends_with(".global_mgmt"))
        .collect();
    assert!(leaks.is_empty(), "left behind: {leaks:?}");
    assert!(fairway_transport::cleanup::remove_files(&left).is_empty());
}

/// What the run published, per plant tick.
struct Run {
    commands: Vec<(u64, ControlCommand)>,
    statuses: Vec<(u64, NmpcStatus)>,
    plans: usize,
    plant: Plant,
}

/// Plays plant and guidance (psi_des, u_des) for `s.duration_s`.
fn lockstep(s: &Scenario, prefix: &str, psi_des: f64, u_des: f64) -> Run {
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = mpsc::channel();
    let (sc, p, st) = (s.clone(), prefix.to_string(), stop.clone());
    let handle = std::thread::spawn(move || {
        let ctl = NmpcController::from_scenario(&sc, true).unwrap();
        let ports = NmpcPorts::open(&p, &sc).unwrap();
        ready_tx.send(()).unwrap();
        run(&sc, ctl, ports, &st).unwrap();
    });
    ready_rx.recv_timeout(Duration::from_secs(30)).unwrap();

    let bus = Bus::new(ProcessRole::Plant, prefix).unwrap();
    let mut clock = bus.publisher::<ClockTick>(services::CLOCK).unwrap();
    let mut state_pub = bus
        .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
        .unwrap();
    let mut commands = bus
        .subscriber::<ControlCommand>(services::CONTROL_NMPC, 4)
        .unwrap();
    let peers = Bus::new(ProcessRole::Baseline, prefix).unwrap();
    let mut guidance = peers
        .publisher::<GuidanceReference>(services::GUIDANCE)
        .unwrap();
    let rec = Bus::new(ProcessRole::Recorder, prefix).unwrap();
    let mut statuses = rec
        .subscriber::<NmpcStatus>(services::NMPC_STATUS, services::RECORDER_BUFFER)
        .unwrap();
    let mut plans = rec
        .subscriber::<NmpcPlan>(services::NMPC_PLAN, services::RECORDER_BUFFER)
        .unwrap();
    let mut coordinator =
        LockstepCoordinator::new(&bus, vec![ProcessRole::Nmpc], Duration::from_secs(30)).unwrap();
    let never = AtomicBool::new(false);
    coordinator.wait_ready(&never).unwrap();

    let mut plant = Plant::calm();
    let mut out = Run {
        commands: Vec::new(),
        statuses: Vec::new(),
        plans: 0,
        plant,
    };
    let last_tick = (s.duration_s * 50.0).round() as u64;
    let mut applied = ControlCommand::default();
    for k in 0..=last_tick {
        let t = k * TICK_NS;
        let stamp = Stamp::at(t, k);
        let x = plant.x;
        let state = VesselStateSample {
            north_m: x[0],
            east_m: x[1],
            heading_rad: x[2],
            surge_mps: x[3],
            sway_mps: x[4],
            yaw_rate_radps: x[5],
            ..Default::default()
        };
        state_pub.send(stamp, &state).unwrap();
        // Guidance as a peer at 10 Hz (the NMPC reads it from earlier ticks).
        if k % 5 == 0 {
            let g = GuidanceReference {
                heading_des_rad: psi_des,
                surge_des_mps: u_des,
                ..Default::default()
            };
            guidance.send(stamp, &g).unwrap();
        }
        let flags = if k == last_tick { TICK_FLAG_FINAL } else { 0 };
        let tick = ClockTick {
            tick: k,
            sim_time_ns: t,
            dt_ns: TICK_NS,
            flags,
            ..Default::default()
        };
        clock.send(stamp, &tick).unwrap();
        coordinator.wait_done(k, &never).unwrap();
        commands
            .drain(|h, c| {
                assert_eq!(
                    h.tick, k,
                    "a command belongs to the tick it was computed at"
                );
                out.commands.push((k, *c));
                applied = *c;
            })
            .unwrap();
        statuses
            .drain(|h, st| out.statuses.push((h.tick, *st)))
            .unwrap();
        out.plans += plans.drain(|_, _| {}).unwrap();
        plant.advance([applied.tau_surge_n, applied.tau_yaw_nm], 0.02, |_| {});
    }
    handle.join().unwrap();
    out.plant = plant;
    out
}

#[test]
fn lockstep_heading_and_speed_step_over_the_bus() {
    let prefix = prefix("ok");
    let s = scenario(30.0, "");
    let r = lockstep(&s, &prefix, 45f64.to_radians(), 8.0);
    clean_up(&prefix);

    // Guidance of tick 0 is readable from tick 1 on: samples at ticks 1, 26, 51, ...
    assert_eq!(r.statuses.len(), 60);
    for (i, (tick, st)) in r.statuses.iter().enumerate() {
        assert_eq!(*tick, 1 + 25 * i as u64);
        assert_eq!(st.solver_status, SolverOutcome::Solved as u32, "{st:?}");
        assert_eq!(st.in_charge, ControllerKind::Nmpc as u32);
        assert_eq!(st.horizon, 60);
    }
    assert_eq!(r.plans, 60);
    // One command per sample, nothing in between (the plant holds it).
    assert_eq!(r.commands.len(), 60);
    assert!(r
        .commands
        .iter()
        .all(|(_, c)| c.source == ControllerKind::Nmpc as u32));
    let x = r.plant.x;
    assert!(
        wrap_pi(45f64.to_radians() - x[2]).abs() < 0.5f64.to_radians(),
        "{x:?}"
    );
    assert!((x[3] - 8.0).abs() < 0.05, "{x:?}");
}

#[test]
fn lockstep_failures_are_proposed_as_failures_over_the_bus() {
    let prefix = prefix("fb");
    // One interior-point iteration never solves: every sample fails with Limit.
    let s = scenario(5.0, "max_iter = 1");
    let r = lockstep(&s, &prefix, 0.0, 7.0);
    clean_up(&prefix);

    assert_eq!(r.statuses.len(), 10);
    for (i, (_, st)) in r.statuses.iter().enumerate() {
        assert_eq!(st.solver_status, SolverOutcome::Limit as u32);
        let expect = if i < 2 {
            ControllerKind::Nmpc
        } else {
            ControllerKind::Pid
        };
        assert_eq!(st.in_charge, expect as u32, "sample {i}");
    }
    // One proposal per sample, each the shifted plan marked as a failed solve: the NMPC never
    // forwards the baseline (the helm decides).
    assert_eq!(r.commands.len(), 10);
    for (_, c) in &r.commands {
        assert_eq!(
            (c.source, c.status),
            (ControllerKind::Nmpc as u32, COMMAND_PREVIOUS_PLAN)
        );
    }
}
