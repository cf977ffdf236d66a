//! The bridge on a real (in-process) bus: a fresh command from the stack goes out as HTC
//! steering mode R + TRC with the mapped set-points, and the inputs come back as own-ship
//! states at the origin's local coordinates.

use fairway_bridge::bridge::{BridgeConfig, Input};
use fairway_bridge::geo::GeoOrigin;
use fairway_bridge::input::Event;
use fairway_bridge::nmea0183::{parse, Frame, Sentence, SteeringMode};
use fairway_bridge::ports::{run, BridgePorts, BridgeRun};
use fairway_transport::{cleanup, mono_now_ns, Bus, Stamp};
use fairway_types::{services, ControlCommand, ProcessRole, VesselStateSample};
use std::net::UdpSocket;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

#[test]
fn a_fresh_command_goes_out_as_rudder_and_lever() {
    let p = format!("fwb{}cmd_", std::process::id());
    let origin = GeoOrigin {
        lat_deg: 63.44,
        lon_deg: 10.40,
        north_m: 7000.0,
        east_m: 500.0,
    };
    let boat = UdpSocket::bind("127.0.0.1:0").unwrap();
    boat.set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    let cfg = BridgeRun {
        cfg: BridgeConfig::with_origin(origin),
        rate_hz: 20.0,
        duration_s: Some(1.5),
        command_to: boat.local_addr().unwrap(),
    };
    let ports = BridgePorts::open(&p).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let stop = AtomicBool::new(false);
    let stack_prefix = p.clone();
    let stack = std::thread::spawn(move || {
        let bus = Bus::new(ProcessRole::Nmpc, &stack_prefix).unwrap();
        let mut cmd = bus
            .publisher::<ControlCommand>(services::CONTROL_COMMAND)
            .unwrap();
        let mut states = bus
            .subscriber::<VesselStateSample>(services::OWNSHIP_STATE, 16)
            .unwrap();
        let mut got = Vec::new();
        for k in 0..14u64 {
            let now = mono_now_ns();
            let _ = tx.send(Event::Input(
                Input::Fix {
                    lat_deg: Some(63.44),
                    lon_deg: Some(10.40),
                    valid: true,
                },
                now,
            ));
            let _ = tx.send(Event::Input(Input::Heading(90.0), now));
            let c = ControlCommand {
                tau_surge_n: 6550.0,
                tau_yaw_nm: -1290.0,
                heading_ref_rad: 1.5,
                ..Default::default()
            };
            cmd.send(Stamp::at(k, k), &c).unwrap();
            std::thread::sleep(Duration::from_millis(100));
            states.drain(|_, s| got.push(*s)).unwrap();
        }
        got
    });
    let totals = run(cfg, ports, rx, |_, _| {}, &stop).unwrap();
    let states = stack.join().unwrap();
    assert!(totals.fresh >= 3, "{totals:?}");
    assert!(states.len() >= 10, "{} states", states.len());
    for s in &states {
        assert!((s.north_m - 7000.0).abs() < 1e-6 && (s.east_m - 500.0).abs() < 1e-6);
        assert!((s.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }
    let mut buf = [0u8; 256];
    let (mut rudder, mut lever) = (Vec::new(), Vec::new());
    while let Ok(n) = boat.recv(&mut buf) {
        match parse(&buf[..n]) {
            Ok(Frame::Sentence(_, Sentence::Htc(h))) if h.mode == SteeringMode::Rudder => {
                rudder.push((h.rudder_deg.unwrap(), h.heading_to_steer_deg.unwrap()));
            }
            Ok(Frame::Sentence(_, Sentence::Trc(t))) => lever.push(t.rpm_demand.unwrap()),
            other => assert!(other.is_ok(), "{other:?}"),
        }
    }
    assert!(!rudder.is_empty(), "no HTC in rudder mode");
    // -1290 N m = half the yaw moment to port: 17.5 deg L; 6550 N = half ahead.
    assert!(rudder.contains(&(-17.5, 85.9)), "{rudder:?}");
    assert!(lever.contains(&50.0), "{lever:?}");
    cleanup::remove_files(&cleanup::leftover_files(&p));
}
