//! End-to-end: the tracking process in the NMPC pipeline, from the plant's radar and AIS to
//! `/fairway/tracks`, and from the scenario's chart to `/fairway/hazards`.

use fairway_e2e::{out_dir, repo_root, run_log, run_ok, scenario, summary};
use fairway_types::{GroundingPoints, TargetShips, TrackList, TrackStatus};
use std::collections::BTreeMap;

/// Position error bound for a confirmed track against the true target \[m\]: the plots have
/// 5 m per axis, the filter must stay well inside a few of those.
const MAX_TRACK_ERROR_M: f64 = 15.0;

#[test]
fn the_target_of_the_nmpc_smoke_run_is_tracked_by_radar_and_ais() {
    let out = run_ok("tracking-smoke", &scenario("smoke-nmpc.toml"), &[]);
    let log = run_log(&out);
    // By tick: a track list and the truth of its tick.
    let tracks: BTreeMap<u64, _> = log
        .records::<TrackList>("/fairway/tracks")
        .unwrap()
        .into_iter()
        .map(|r| (r.header.tick, r))
        .collect();
    let truth: BTreeMap<u64, _> = log
        .records::<TargetShips>("/fairway/truth/targets")
        .unwrap()
        .into_iter()
        .map(|r| (r.header.tick, r.data))
        .collect();
    let counts = log.topic_counts().unwrap();
    let count = |topic: &str| counts.get(topic).copied().unwrap_or(0);
    // 40 s: tracks at 5 Hz from t = 0, none on the final tick; a scan a second, final tick
    // included (the plant publishes every tick); AIS every 10 s from the target's phase.
    assert_eq!(tracks.len(), 200, "tracks at 5 Hz");
    assert_eq!(count("/fairway/sensors/radar"), 41, "one scan per second");
    assert_eq!(
        count("/fairway/sensors/ais"),
        4,
        "class A at 3 m/s: every 10 s"
    );
    assert_eq!(count("/fairway/hazards"), 0, "no chart, no hazards");
    let mut worst = 0.0f64;
    let mut confirmed_from = None;
    for (tick, list) in &tracks {
        let target = &truth[tick].valid()[0];
        assert_eq!(target.id, 3);
        let t = list.header.sim_time_s;
        let valid = list.data.valid();
        let confirmed: Vec<_> = valid
            .iter()
            .filter(|x| x.status == TrackStatus::Confirmed as u32)
            .collect();
        assert!(
            confirmed.len() <= 1,
            "one target, one track at {t}: {valid:?}"
        );
        if let Some(c) = confirmed.first() {
            confirmed_from.get_or_insert(t);
            let d = (c.north_m - target.north_m).hypot(c.east_m - target.east_m);
            worst = worst.max(d);
        } else {
            assert!(
                confirmed_from.is_none(),
                "the track was lost at {t}: {valid:?}"
            );
        }
    }
    let from = confirmed_from.expect("a confirmed track");
    println!("confirmed at {from} s, worst position error {worst:.2} m");
    assert!(
        from <= 3.0 + 1e-9,
        "confirmed by the third scan or the first AIS report: {from}"
    );
    assert!(worst < MAX_TRACK_ERROR_M, "worst position error {worst} m");
    let (last_tick, last) = tracks.iter().next_back().unwrap();
    let track = &last.data.tracks[0];
    assert_eq!(track.mmsi, 3, "AIS named the radar track: {track:?}");
    assert_eq!(track.sources, 3, "radar and AIS: {track:?}");
    let target = &truth[last_tick].valid()[0];
    let v_true = [
        target.speed_mps * target.course_rad.cos(),
        target.speed_mps * target.course_rad.sin(),
    ];
    let dv = (track.vel_north_mps - v_true[0]).hypot(track.vel_east_mps - v_true[1]);
    assert!(dv < 1.0, "velocity error {dv} m/s: {track:?}");
    let s = summary(&out);
    let h = s.processes["tracking"];
    assert!(h.heartbeats >= 1, "{s:?}");
    assert_eq!(h.samples_skipped, 0, "{s:?}");
}

#[test]
fn grounding_points_of_the_real_chart_are_published() {
    // The anti-grounding scenario cut to 20 s, its chart path made absolute.
    let dir = out_dir("tracking-chart-scenario");
    let text = std::fs::read_to_string(scenario("anti-grounding.toml")).unwrap();
    let chart = repo_root().join("config/charts/alesund-kartverket");
    let text = text
        .replace("duration_s = 600.0", "duration_s = 20.0")
        .replace(
            "path = \"../charts/alesund-kartverket\"",
            &format!("path = {:?}", chart.display().to_string()),
        );
    assert!(text.contains("duration_s = 20.0") && text.contains(&chart.display().to_string()));
    let file = dir.join("chart-short.toml");
    std::fs::write(&file, text).unwrap();
    let out = run_ok("tracking-chart", &file.display().to_string(), &[]);
    let hazards = run_log(&out)
        .records::<GroundingPoints>("/fairway/hazards")
        .unwrap();
    assert_eq!(hazards.len(), 100, "5 Hz for 20 s");
    let mut points = 0;
    for g in hazards.iter().map(|r| &r.data) {
        assert_eq!(g.radius_m, 1000.0);
        assert_eq!(g.inside_hazard, 0, "the boat stays afloat: {g:?}");
        let n = g.count as usize;
        assert!(n <= 4, "{g:?}");
        let mut previous = 0.0;
        for p in g.valid() {
            let d = p.distance_m;
            let direct = (p.north_m - g.own_north_m).hypot(p.east_m - g.own_east_m);
            assert!(
                (d - direct).abs() < 1e-6 && d <= 1000.0 && d >= previous,
                "{g:?}"
            );
            previous = d;
        }
        points += n;
    }
    assert!(
        points > 0,
        "the islet and the shore are within 1 km of the route"
    );
}
