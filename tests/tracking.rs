//! End-to-end: the tracking process in the NMPC pipeline, from the plant's radar and AIS to
//! `/fairway/tracks`, and from the scenario's chart to `/fairway/hazards`.

use fairway_e2e::{json, out_dir, repo_root, scenario, supervisor};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// The JSON messages of one topic, by log time \[ns\].
fn messages(mcap_path: &Path, topic: &str) -> BTreeMap<u64, Value> {
    let bytes = std::fs::read(mcap_path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect()
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

fn run(name: &str, scenario_file: &str) -> std::path::PathBuf {
    let out = out_dir(name);
    let o = out.display().to_string();
    let r = supervisor(&["--scenario", scenario_file, "--out", &o]);
    assert!(
        r.status.success(),
        "exit {:?}\n{}\nlogs: {}",
        r.status.code(),
        String::from_utf8_lossy(&r.stderr),
        out.join("logs").display()
    );
    out
}

/// Position error bound for a confirmed track against the true target \[m\]: the plots have
/// 5 m per axis, the filter must stay well inside a few of those.
const MAX_TRACK_ERROR_M: f64 = 15.0;

#[test]
fn the_target_of_the_nmpc_smoke_run_is_tracked_by_radar_and_ais() {
    let out = run("tracking-smoke", &scenario("smoke-nmpc.toml"));
    let log = out.join("run.mcap");
    let tracks = messages(&log, "/fairway/tracks");
    let truth = messages(&log, "/fairway/truth/targets");
    let radar = messages(&log, "/fairway/sensors/radar");
    let ais = messages(&log, "/fairway/sensors/ais");
    // 40 s: tracks at 5 Hz from t = 0, none on the final tick; a scan a second, final tick
    // included (the plant publishes every tick); AIS every 10 s from the target's phase.
    assert_eq!(tracks.len(), 200, "tracks at 5 Hz");
    assert_eq!(radar.len(), 41, "one scan per second");
    assert_eq!(ais.len(), 4, "class A at 3 m/s: every 10 s");
    assert!(
        messages(&log, "/fairway/hazards").is_empty(),
        "no chart, no hazards"
    );
    let mut worst = 0.0f64;
    let mut confirmed_from = None;
    for (t, list) in &tracks {
        let target = &truth[t]["ships"][0];
        assert_eq!(target["id"], 3);
        let valid = &list["tracks"].as_array().unwrap()[..list["count"].as_u64().unwrap() as usize];
        let confirmed: Vec<&Value> = valid.iter().filter(|x| x["status"] == 1).collect();
        assert!(
            confirmed.len() <= 1,
            "one target, one track at {t}: {valid:?}"
        );
        if let Some(c) = confirmed.first() {
            confirmed_from.get_or_insert(*t);
            let d = (f(c, "north_m") - f(target, "north_m"))
                .hypot(f(c, "east_m") - f(target, "east_m"));
            worst = worst.max(d);
        } else {
            assert!(
                confirmed_from.is_none(),
                "the track was lost at {t}: {valid:?}"
            );
        }
    }
    let from = confirmed_from.expect("a confirmed track");
    println!("confirmed at {from} ns, worst position error {worst:.2} m");
    assert!(
        from <= 3_000_000_000,
        "confirmed by the third scan or the first AIS report: {from}"
    );
    assert!(worst < MAX_TRACK_ERROR_M, "worst position error {worst} m");
    let (_, last) = tracks.iter().next_back().unwrap();
    let track = &last["tracks"][0];
    assert_eq!(track["mmsi"], 3, "AIS named the radar track: {track}");
    assert_eq!(track["sources"], 3, "radar and AIS: {track}");
    let target = &truth[tracks.keys().next_back().unwrap()]["ships"][0];
    let v_true = [
        f(target, "speed_mps") * f(target, "course_rad").cos(),
        f(target, "speed_mps") * f(target, "course_rad").sin(),
    ];
    let dv = (f(track, "vel_north_mps") - v_true[0]).hypot(f(track, "vel_east_mps") - v_true[1]);
    assert!(dv < 1.0, "velocity error {dv} m/s: {track}");
    let s = json(&out.join("summary.json"));
    assert!(
        s["processes"]["tracking"]["heartbeats"].as_u64().unwrap() >= 1,
        "{s}"
    );
    assert_eq!(s["processes"]["tracking"]["samples_skipped"], 0, "{s}");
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
    let out = run("tracking-chart", &file.display().to_string());
    let log = out.join("run.mcap");
    let hazards = messages(&log, "/fairway/hazards");
    assert_eq!(hazards.len(), 100, "5 Hz for 20 s");
    let mut points = 0;
    for g in hazards.values() {
        assert_eq!(f(g, "radius_m"), 1000.0);
        assert_eq!(g["inside_hazard"], 0, "the boat stays afloat: {g}");
        let n = g["count"].as_u64().unwrap() as usize;
        assert!(n <= 4, "{g}");
        let own = [f(g, "own_north_m"), f(g, "own_east_m")];
        let mut previous = 0.0;
        for p in &g["points"].as_array().unwrap()[..n] {
            let d = f(p, "distance_m");
            let direct = (f(p, "north_m") - own[0]).hypot(f(p, "east_m") - own[1]);
            assert!(
                (d - direct).abs() < 1e-6 && d <= 1000.0 && d >= previous,
                "{g}"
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
