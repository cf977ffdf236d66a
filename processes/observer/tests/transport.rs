//! The observer's `run` over the real transport, in one process: this test plays the plant
//! (lockstep coordinator or realtime publisher) and a consumer of `fairway/disturbance`.
//! Each test has its own iceoryx2 prefix, so parallel tests never see each other.

mod common;

use common::*;
use fairway_model::params::VesselParams;
use fairway_observer::ports::{run, ObserverPorts};
use fairway_scenario::Scenario;
use fairway_transport::lockstep::LockstepCoordinator;
use fairway_transport::{Bus, Stamp};
use fairway_types::{
    services, AppliedForces, BodyForce, ClockTick, DisturbanceEstimate, ProcessRole,
    VesselStateSample, TICK_FLAG_FINAL,
};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{mpsc, Arc};
use std::time::Duration;

const TAU: [f64; 3] = [7000.0, 0.0, 800.0];
const D: [f64; 3] = [600.0, -900.0, 400.0];

fn scenario(mode: &str) -> Scenario {
    let text = format!(
        "name = 't'\nduration_s = 8.0\n[clock]\nmode = '{mode}'\ntime_scale = 4.0\n\
         [own_ship]\nstart = {{ north_m = 0.0, east_m = 0.0 }}\n\
         waypoints = [{{ north_m = 1000.0, east_m = 0.0 }}]\nspeed_mps = 7.0\n"
    );
    let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
    s.validate(Path::new("t.toml")).unwrap();
    s
}

fn prefix(test: &str) -> String {
    format!("fwobs{}{test}_", std::process::id())
}

/// Starts the observer's `run` in a thread; returns once its ports are open.
fn start_observer(s: &Scenario, prefix: &str) -> (std::thread::JoinHandle<()>, Arc<AtomicBool>) {
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = mpsc::channel();
    let (s, p, st) = (s.clone(), prefix.to_string(), stop.clone());
    let handle = std::thread::spawn(move || {
        let obs = fairway_observer::from_scenario(&s).unwrap();
        let ports = ObserverPorts::open(&p).unwrap();
        ready_tx.send(()).unwrap();
        run(&s, obs, ports, &st).unwrap();
    });
    ready_rx.recv_timeout(Duration::from_secs(30)).unwrap();
    (handle, stop)
}

struct Plant {
    x: [f64; 6],
    applied: [f64; 3],
}

impl Plant {
    fn outputs(&self) -> (VesselStateSample, AppliedForces) {
        let state = VesselStateSample {
            surge_mps: self.x[3],
            sway_mps: self.x[4],
            yaw_rate_radps: self.x[5],
            ..Default::default()
        };
        let applied = AppliedForces {
            applied: BodyForce::from_array(self.applied),
            ..Default::default()
        };
        (state, applied)
    }

    fn step(&mut self) {
        self.applied = TAU;
        self.x = fairway_model::dynamics::rk4_step(
            &VesselParams::telemetron(),
            &self.x,
            TAU,
            D,
            [0.0; 2],
            DT_S,
        );
    }
}

/// Checks that the run left only iceoryx2's per-prefix management segment, and removes it.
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

#[test]
fn lockstep_publishes_one_estimate_per_tick_stamped_from_the_state() {
    let prefix = prefix("ls");
    lockstep_run(&prefix);
    clean_up(&prefix);
}

#[test]
fn realtime_wakes_on_state_events_and_stops_at_the_final_tick() {
    let prefix = prefix("rt");
    realtime_run(&prefix);
    clean_up(&prefix);
}

fn lockstep_run(prefix: &str) {
    let s = scenario("lockstep");
    let (handle, _stop) = start_observer(&s, prefix);

    let bus = Bus::new(ProcessRole::Plant, prefix).unwrap();
    let mut clock = bus.publisher::<ClockTick>(services::CLOCK).unwrap();
    let mut state_pub = bus
        .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
        .unwrap();
    let mut applied_pub = bus
        .publisher::<AppliedForces>(services::OWNSHIP_APPLIED)
        .unwrap();
    let consumer = Bus::new(ProcessRole::Recorder, prefix).unwrap();
    let mut estimates = consumer
        .subscriber::<DisturbanceEstimate>(services::DISTURBANCE, services::RECORDER_BUFFER)
        .unwrap();
    let mut coordinator =
        LockstepCoordinator::new(&bus, vec![ProcessRole::Observer], Duration::from_secs(30))
            .unwrap();
    let never = AtomicBool::new(false);
    coordinator.wait_ready(&never).unwrap();

    let last_tick = (s.duration_s / DT_S).round() as u64;
    let mut plant = Plant {
        x: [0.0, 0.0, 0.0, 5.0, 0.0, 0.0],
        applied: [0.0; 3],
    };
    let mut received = Vec::new();
    for k in 0..=last_tick {
        let stamp = Stamp::at(t_ns(k), k);
        let (state, applied) = plant.outputs();
        applied_pub.send(stamp, &applied).unwrap();
        state_pub.send(stamp, &state).unwrap();
        let flags = if k == last_tick { TICK_FLAG_FINAL } else { 0 };
        let tick = ClockTick {
            tick: k,
            sim_time_ns: t_ns(k),
            dt_ns: t_ns(1),
            flags,
            ..Default::default()
        };
        clock.send(stamp, &tick).unwrap();
        coordinator.wait_done(k, &never).unwrap();
        // Acknowledged: the estimate of tick k is there already (none on the final tick, which
        // participants acknowledge without publishing).
        let before = received.len();
        estimates.drain(|h, e| received.push((*h, *e))).unwrap();
        let expected = usize::from(k != last_tick);
        assert_eq!(received.len(), before + expected, "tick {k}");
        if expected == 1 {
            assert_eq!(received.last().unwrap().0.tick, k);
        }
        plant.step();
    }
    handle.join().unwrap();

    assert_eq!(received.len() as u64, last_tick);
    for (k, (h, _)) in received.iter().enumerate() {
        assert_eq!((h.tick, h.sim_time_ns), (k as u64, t_ns(k as u64)));
        assert_eq!(h.publisher_role, ProcessRole::Observer as u32);
    }
    let (_, last) = received.last().unwrap();
    let e = [0, 1, 2].map(|i| last.tau_hat.to_array()[i] - D[i]);
    println!(
        "lockstep over the bus: final error {e:.2?}, healthy {}",
        last.healthy
    );
    assert_eq!(last.healthy, 1);
    assert_eq!(last.resets, 0);
    for i in 0..3 {
        assert!(e[i].abs() < 0.02 * D[i].abs(), "{e:?}");
    }
    // Settling: unhealthy for the first 5 s.
    assert_eq!(received[249].1.healthy, 0);
    assert_eq!(received[250].1.healthy, 1);
}

fn realtime_run(prefix: &str) {
    let s = scenario("realtime");
    let (handle, _stop) = start_observer(&s, prefix);

    let bus = Bus::new(ProcessRole::Plant, prefix).unwrap();
    let mut clock = bus.publisher::<ClockTick>(services::CLOCK).unwrap();
    let mut state_pub = bus
        .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
        .unwrap();
    let mut applied_pub = bus
        .publisher::<AppliedForces>(services::OWNSHIP_APPLIED)
        .unwrap();
    let consumer = Bus::new(ProcessRole::Recorder, prefix).unwrap();
    let mut estimates = consumer
        .subscriber::<DisturbanceEstimate>(services::DISTURBANCE, services::RECORDER_BUFFER)
        .unwrap();
    let last_tick = (s.duration_s / DT_S).round() as u64;
    let mut plant = Plant {
        x: [0.0, 0.0, 0.0, 5.0, 0.0, 0.0],
        applied: [0.0; 3],
    };
    let mut received = Vec::new();
    for k in 0..=last_tick {
        let stamp = Stamp::at(t_ns(k), k);
        let (state, applied) = plant.outputs();
        applied_pub.send(stamp, &applied).unwrap();
        state_pub.send(stamp, &state).unwrap();
        let flags = if k == last_tick { TICK_FLAG_FINAL } else { 0 };
        let tick = ClockTick {
            tick: k,
            sim_time_ns: t_ns(k),
            flags,
            mode: 1,
            ..Default::default()
        };
        clock.send(stamp, &tick).unwrap();
        // Nobody waits in realtime; a short pause stands in for the plant's period.
        std::thread::sleep(Duration::from_millis(2));
        estimates.drain(|h, e| received.push((*h, *e))).unwrap();
        plant.step();
    }
    // The observer ends by itself on the final tick.
    handle.join().unwrap();
    estimates.drain(|h, e| received.push((*h, *e))).unwrap();
    println!(
        "realtime over the bus: {} estimates for {} ticks",
        received.len(),
        last_tick + 1
    );
    // Every tick handled in order (the input buffers hold 64 ticks of slack).
    assert_eq!(received.len() as u64, last_tick + 1);
    assert!(received.windows(2).all(|w| w[1].0.tick == w[0].0.tick + 1));
    let (_, last) = received.last().unwrap();
    assert_eq!(last.healthy, 1);
    for (est, d) in last.tau_hat.to_array().into_iter().zip(D) {
        assert!((est - d).abs() < 0.02 * d.abs(), "{est} vs {d}");
    }
}
