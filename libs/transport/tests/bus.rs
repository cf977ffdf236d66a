//! Transport behaviour over real iceoryx2 shared memory, each test in its own prefix.

use fairway_transport::{cleanup, Bus, BusError, Stamp};
use fairway_types::{services, ClockTick, ProcessRole, VesselStateSample};
use std::time::Duration;

fn prefix(test: &str) -> String {
    format!("fwt{}{}_", std::process::id(), test)
}

#[test]
fn headers_carry_sequence_epoch_and_times() {
    let p = prefix("hdr");
    {
        let plant = Bus::new(ProcessRole::Plant, &p).unwrap();
        let consumer = Bus::new(ProcessRole::Baseline, &p).unwrap();
        let mut sub = consumer
            .subscriber::<VesselStateSample>(services::OWNSHIP_STATE, 8)
            .unwrap();
        let mut publisher = plant
            .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
            .unwrap();
        for k in 0..3u64 {
            let v = VesselStateSample {
                surge_mps: k as f64,
                ..Default::default()
            };
            publisher.send(Stamp::at(k * 20_000_000, k), &v).unwrap();
        }
        assert!(sub.wait(Duration::from_secs(1)), "woken by the event");
        let mut got = Vec::new();
        sub.drain(|h, v| got.push((*h, *v))).unwrap();
        assert_eq!(got.len(), 3);
        for (k, (h, v)) in got.iter().enumerate() {
            assert_eq!(h.seq, k as u64);
            assert_eq!(h.tick, k as u64);
            assert_eq!(h.sim_time_ns, k as u64 * 20_000_000);
            assert_eq!(h.epoch, publisher.epoch());
            assert_eq!(h.publisher_role, ProcessRole::Plant as u32);
            assert!(h.publish_mono_ns >= h.origin_mono_ns && h.origin_mono_ns > 0);
            assert_eq!(v.surge_mps, k as f64);
        }
        // A restarted publisher starts a new epoch and counts from 0 again.
        drop(publisher);
        let mut again = plant
            .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
            .unwrap();
        let h = again
            .send(Stamp::at(0, 9), &VesselStateSample::default())
            .unwrap();
        assert_eq!(h.seq, 0);
        assert_ne!(h.epoch, got[0].0.epoch);
    }
    assert!(cleanup::leftover_files(&p)
        .iter()
        .all(|f| f.to_string_lossy().ends_with(".global_mgmt")));
    cleanup::remove_files(&cleanup::leftover_files(&p));
}

#[test]
fn a_second_plant_side_publisher_is_refused() {
    let p = prefix("two");
    let plant = Bus::new(ProcessRole::Plant, &p).unwrap();
    let bridge = Bus::new(ProcessRole::Bridge, &p).unwrap();
    let _first = plant
        .publisher::<VesselStateSample>(services::OWNSHIP_STATE)
        .unwrap();
    match bridge.publisher::<VesselStateSample>(services::OWNSHIP_STATE) {
        Err(BusError::Port { service, .. }) => assert_eq!(service, services::OWNSHIP_STATE.name),
        other => panic!("expected a refused port, got {:?}", other.map(|_| ())),
    }
    drop((_first, plant, bridge));
    cleanup::remove_files(&cleanup::leftover_files(&p));
}

#[test]
fn a_service_opened_with_another_type_is_refused() {
    let p = prefix("ty");
    let a = Bus::new(ProcessRole::Plant, &p).unwrap();
    let _clock = a.publisher::<ClockTick>(services::CLOCK).unwrap();
    let b = Bus::new(ProcessRole::Recorder, &p).unwrap();
    assert!(matches!(
        b.subscriber::<VesselStateSample>(services::CLOCK, 1),
        Err(BusError::Open { .. })
    ));
    drop((_clock, a, b));
    cleanup::remove_files(&cleanup::leftover_files(&p));
}

#[test]
fn latest_before_ignores_the_current_tick() {
    let p = prefix("lb");
    let spec = services::ServiceSpec {
        name: "fairway/test/latest-before",
        max_publishers: 1,
        max_buffer: 8,
        history: 0,
    };
    let a = Bus::new(ProcessRole::Guidance, &p).unwrap();
    let b = Bus::new(ProcessRole::Nmpc, &p).unwrap();
    let mut sub = b.subscriber::<ClockTick>(spec, 2).unwrap();
    let mut publisher = a.publisher::<ClockTick>(spec).unwrap();
    for tick in [20u64, 25] {
        publisher
            .send(
                Stamp::at(0, tick),
                &ClockTick {
                    tick,
                    ..Default::default()
                },
            )
            .unwrap();
    }
    // At tick 25 the tick-25 sample may or may not have arrived: only the one of tick 20 counts.
    assert_eq!(
        sub.latest_before(25).unwrap().map(|(_, t)| t.tick),
        Some(20)
    );
    assert_eq!(
        sub.latest_before(26).unwrap().map(|(_, t)| t.tick),
        Some(25)
    );
    assert_eq!(sub.latest_before(20).unwrap(), None);
    drop((publisher, sub, a, b));
    cleanup::remove_files(&cleanup::leftover_files(&p));
}

#[test]
fn invalid_prefixes_are_refused() {
    for bad in ["", "a/b", "with space", &"x".repeat(80)] {
        assert!(matches!(
            Bus::new(ProcessRole::Plant, bad),
            Err(BusError::InvalidPrefix(_))
        ));
    }
}
