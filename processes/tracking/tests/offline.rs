//! The plant's radar and AIS models feeding the tracking node offline (no IPC): the same
//! pipeline as the processes, tick by tick, and deterministic.

use fairway_plant::PlantSim;
use fairway_scenario::Scenario;
use fairway_tracking::TrackingNode;
use fairway_types::{TrackList, TrackStatus, TRACK_SOURCE_AIS, TRACK_SOURCE_RADAR};
use std::path::Path;

/// Two targets: one crossing 1 km ahead, one far beyond radar range but within AIS range.
const SCENARIO: &str = r#"
name = "t"
duration_s = 60.0
[own_ship]
start = { north_m = 0.0, east_m = 0.0, heading_deg = 0.0, surge_mps = 0.0 }
waypoints = [{ north_m = 2000.0, east_m = 0.0 }]
speed_mps = 5.0
[[targets]]
id = 21
start = { north_m = 1000.0, east_m = 600.0, heading_deg = 270.0 }
speed_mps = 6.0
[[targets]]
id = 22
start = { north_m = -3000.0, east_m = 0.0, heading_deg = 90.0 }
speed_mps = 4.0
"#;

/// (time, tracks, true targets) at every publication.
fn run(text: &str) -> Vec<(u64, TrackList, fairway_types::TargetShips)> {
    let s = Scenario::parse(text, Path::new("t.toml")).unwrap();
    s.validate(Path::new("t.toml")).unwrap();
    let mut sim = PlantSim::new(&s).unwrap();
    let mut node = TrackingNode::new(&s).unwrap();
    let mut out = Vec::new();
    for _ in 0..(s.duration_s * s.clock.plant_rate_hz) as usize {
        let o = sim.outputs();
        let t = sim.sim_time_ns();
        if let Some(scan) = &o.radar {
            assert_eq!(node.radar(t, scan), 0);
        }
        if let Some(r) = &o.ais {
            assert_eq!(node.ais(r), 0);
        }
        if node.due(t) {
            let (tracks, hazards) = node.publish(t, [o.measured.north_m, o.measured.east_m]);
            assert!(hazards.is_none(), "no chart");
            out.push((t, tracks, o.targets));
        }
        sim.step();
    }
    out
}

#[test]
fn both_targets_are_tracked_one_track_each_by_the_sensors_that_see_them() {
    let a = run(SCENARIO);
    assert_eq!(a.len(), 300, "5 Hz for 60 s");
    let (_, tracks, truth) = a.last().unwrap();
    assert_eq!(tracks.count, 2, "{:?}", tracks.valid());
    for (id, sources) in [
        (21, TRACK_SOURCE_RADAR | TRACK_SOURCE_AIS),
        (22, TRACK_SOURCE_AIS),
    ] {
        let tr = tracks.valid().iter().find(|t| t.mmsi == id).unwrap();
        let ship = truth.valid().iter().find(|s| s.id == id).unwrap();
        assert_eq!(tr.sources, sources, "{tr:?}");
        assert_eq!(tr.status, TrackStatus::Confirmed as u32);
        let d = (tr.north_m - ship.north_m).hypot(tr.east_m - ship.east_m);
        assert!(d < 15.0, "target {id}: {d} m off");
    }
    // Lockstep needs it: the same scenario gives the same tracks, bit for bit.
    assert!(a == run(SCENARIO));
    // Other seeds, other noise.
    let other = SCENARIO.replace("speed_mps = 5.0", "speed_mps = 5.0\n[radar]\nseed = 99");
    assert!(a != run(&other));
}

#[test]
fn without_ais_the_radar_track_has_no_mmsi_and_the_far_target_none() {
    let text = format!("{SCENARIO}\n[ais]\nenabled = false\n");
    let a = run(&text);
    let (_, tracks, _) = a.last().unwrap();
    assert_eq!(tracks.count, 1, "{:?}", tracks.valid());
    assert_eq!(tracks.tracks[0].mmsi, 0);
    assert_eq!(tracks.tracks[0].sources, TRACK_SOURCE_RADAR);
}
