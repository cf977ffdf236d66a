use super::*;

const MINIMAL: &str = r#"
name = "t"
duration_s = 10.0
[own_ship]
start = { north_m = 0.0, east_m = 0.0 }
waypoints = [{ north_m = 1000.0, east_m = 0.0 }]
speed_mps = 7.0
"#;

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let file = Path::new("x.toml");
    let s = Scenario::parse(text, file)?;
    s.validate(file)?;
    Ok(s)
}

#[test]
fn minimal_file_gets_documented_defaults() {
    let s = parse(MINIMAL).unwrap();
    assert_eq!(s.clock.mode, ClockMode::Lockstep);
    assert_eq!(s.clock.plant_rate_hz, 50.0);
    assert_eq!(s.controller.kind, ControllerName::Nmpc);
    assert_eq!(s.los.lookahead_m, 66.7);
    assert!(s.targets.is_empty());
    assert_eq!(s.own_ship.path(), vec![[0.0, 0.0], [1000.0, 0.0]]);
    assert_eq!(s.own_ship.leg_speeds(), vec![7.0]);
}

#[test]
fn unknown_key_names_file_key_and_line() {
    let text = MINIMAL.replace("speed_mps = 7.0", "speed_mps = 7.0\nturbo = true");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.starts_with("x.toml: key `own_ship"), "{e}");
    assert!(e.contains("unknown field `turbo`"), "{e}");
    assert!(e.contains("line "), "{e}");
}

#[test]
fn wrong_type_names_the_full_key() {
    let text = MINIMAL.replace(
        "east_m = 0.0 }\nwaypoints",
        "east_m = \"west\" }\nwaypoints",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("key `own_ship.start.east_m`"), "{e}");
    assert!(e.contains("expected f64"), "{e}");
}

#[test]
fn out_of_range_values_say_what_was_expected() {
    let text = MINIMAL.replace("duration_s = 10.0", "duration_s = -1.0");
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("key `duration_s`: expected a number with 0 < x"),
        "{e}"
    );
    assert!(e.contains("found -1"), "{e}");

    let text = format!("{MINIMAL}\n[clock]\nmode = \"sometimes\"\n");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("key `clock.mode`"), "{e}");
    assert!(e.contains("lockstep") && e.contains("realtime"), "{e}");
}

#[test]
fn too_many_targets_is_refused_with_the_capacity() {
    let mut text = MINIMAL.to_string();
    for i in 0..=MAX_TARGETS {
        text.push_str(&format!(
            "[[targets]]\nid = {i}\nspeed_mps = 3.0\nstart = {{ north_m = 0.0, east_m = 500.0, heading_deg = 0.0 }}\n"
        ));
    }
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains(&format!("at most {MAX_TARGETS} targets")), "{e}");
}

#[test]
fn duplicate_target_ids_and_missing_paths_are_refused() {
    let t = "[[targets]]\nid = 1\nspeed_mps = 3.0\nstart = { north_m = 0.0, east_m = 500.0 }\n";
    let e = parse(&format!("{MINIMAL}{t}{t}")).unwrap_err().to_string();
    assert!(
        e.contains("key `targets[1].id`: expected a unique id"),
        "{e}"
    );
    let e = parse(&format!("{MINIMAL}[[targets]]\nid = 1\nspeed_mps = 3.0\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("key `targets[0]`: expected a start state or waypoints"),
        "{e}"
    );
}

#[test]
fn empty_waypoints_and_missing_chart_are_refused() {
    let text = MINIMAL.replace(
        "waypoints = [{ north_m = 1000.0, east_m = 0.0 }]",
        "waypoints = []",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("key `own_ship.waypoints`: expected at least one waypoint"),
        "{e}"
    );
    let e = parse(&format!(
        "{MINIMAL}[chart]\npath = \"/nonexistent/chart\"\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("key `chart.path`"), "{e}");
}

#[test]
fn resolved_scenario_round_trips_through_toml() {
    let mut s = parse(&format!(
        "{MINIMAL}[[targets]]\nid = 4\nspeed_mps = 3.0\nwaypoints = [{{ north_m = 500.0, east_m = 6.0 }}, {{ north_m = 700.0, east_m = 8.0, speed_mps = 2.0 }}]\n[disturbances.wind]\nspeed_mps = 10.0\ndirection_deg = 90.0\ngauss_markov = {{}}\n"
    ))
    .unwrap();
    s.apply(&Overrides {
        controller: Some(ControllerName::Pid),
        clock: Some(ClockMode::Realtime),
        time_scale: Some(10.0),
        faults: vec![faults::FaultConfig::parse_spec("guidance:stop:1:2").unwrap()],
    });
    let back = parse(&s.to_toml()).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.clock.mode, ClockMode::Realtime);
    assert_eq!(
        back.disturbances
            .wind
            .unwrap()
            .gauss_markov
            .unwrap()
            .speed_sigma,
        0.005
    );
}

#[test]
fn garbage_never_panics() {
    for text in [
        "",
        "=",
        "name = 3",
        "[[[",
        "duration_s = nan\nname='a'",
        "\u{0}",
    ] {
        assert!(parse(text).is_err());
    }
}

/// The key and what was expected when `extra` is appended to the minimal file.
fn refusal(extra: &str) -> (String, String) {
    match parse(&format!("{MINIMAL}{extra}")) {
        Err(ScenarioError::Invalid { key, expected, .. }) => (key, expected),
        other => panic!("{extra:?}: expected a refusal, got {other:?}"),
    }
}

#[test]
fn values_that_would_break_a_process_are_refused_with_their_key() {
    for (extra, key, expected) in [
        // Realtime guidance would sleep Duration::from_secs_f64(inf).
        (
            "[guidance]\nrate_hz = 0.0\n",
            "guidance.rate_hz",
            "plant_rate_hz",
        ),
        // The blend divides by the radius.
        (
            "[guidance]\nr_safety_m = 0.0\n",
            "guidance.r_safety_m",
            "0 < x",
        ),
        (
            "[guidance]\nr_safety_m = 2500.0\n",
            "guidance.r_safety_m",
            "below d_safe_m",
        ),
        (
            "[guidance]\ngive_way_range_m = 100.0\n",
            "guidance.give_way_range_m",
            "r_safety_m",
        ),
        // 1 / (rate * time_scale) overflows a Duration.
        (
            "[clock]\ntime_scale = 1e-300\n",
            "clock.time_scale",
            "0.001 <= x",
        ),
        (
            "[clock]\nstall_timeout_s = 1e-9\n",
            "clock.stall_timeout_s",
            "1 <= x",
        ),
        // A period of 0 ns never advances the NMPC's schedule.
        ("[nmpc]\ndt_s = 1e-12\n", "nmpc.dt_s", "plant step"),
        // LOS refuses a pass angle of 0 rad (5e-324 deg is 0 rad) when the controllers are built.
        (
            "[los]\npass_angle_deg = 5e-324\n",
            "los.pass_angle_deg",
            "1 <= x",
        ),
        // The default settle time 5 / gamma would be infinite.
        (
            "[observer]\ngamma_sway_per_s = 5e-324\n",
            "observer.gamma_sway_per_s",
            "0.001 <= x",
        ),
        ("[radar]\nrate_hz = 1e-300\n", "radar.rate_hz", "0.01 <= x"),
        // Unstable at the observer's update interval: the observer would refuse to start.
        (
            "[observer]\ngamma_yaw_per_s = 5.0\nrate_hz = 2.0\n",
            "observer.gamma_yaw_per_s",
            "gamma * h < 2",
        ),
        (
            "[evaluation]\nnear_miss_m = 10.0\n",
            "evaluation.near_miss_m",
            "collision_m",
        ),
        (
            "[tracking]\ncoast_after_s = 1.0\n",
            "tracking.coast_after_s",
            "tentative",
        ),
        ("[chart]\npath = \"\"\n", "chart.path", "existing"),
        (
            "[[targets]]\nid = 1\nspeed_mps = 3.0\nstart = { north_m = 1e300, east_m = 0.0 }\n",
            "targets[0].start.north_m",
            "-2e7 <= x <= 2e7",
        ),
        (
            "[[targets]]\nid = 1\nspeed_mps = 3.0\nstart = { north_m = 10.0, east_m = 0.0 }\n",
            "targets[0].start",
            "collision_m",
        ),
        (
            "[[targets]]\nid = 0\nspeed_mps = 3.0\nstart = { north_m = 900.0, east_m = 0.0 }\n",
            "targets[0].id",
            "MMSI",
        ),
        (
            "[disturbances.wind]\nspeed_mps = 5.0\ndirection_deg = 1e300\n",
            "disturbances.wind.direction_deg",
            "-360 <= x <= 360",
        ),
    ] {
        let (k, e) = refusal(extra);
        assert_eq!(k, key, "{extra:?}: {e}");
        assert!(e.contains(expected), "{extra:?}: {e}");
    }
}

#[test]
fn every_shipped_scenario_and_the_readme_example_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 3, "found {n} scenarios in {}", dir.display());
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let example = readme
        .split("```toml\n")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    parse(example).unwrap_or_else(|e| panic!("README example: {e}"));
}

#[test]
fn a_chart_format_this_build_cannot_read_is_refused_with_how_to_get_it() {
    let dir = std::env::temp_dir().join(format!("fairway-scenario-s57-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cell = dir.join("CELL.000");
    std::fs::write(&cell, b"not read at validation").unwrap();
    let unknown = dir.join("chart.txt");
    std::fs::write(&unknown, b"").unwrap();
    let with = |p: &Path| format!("{MINIMAL}[chart]\npath = {:?}\n", p.display().to_string());
    let s57 = parse(&with(&cell));
    if fairway_charts::ChartFormat::S57.readable() {
        assert!(s57.is_ok(), "{s57:?}");
    } else {
        let e = s57.unwrap_err().to_string();
        assert!(
            e.contains("key `chart.path`") && e.contains("S-57 needs GDAL"),
            "{e}"
        );
        assert!(e.contains("apt-get install -y libgdal-dev"), "{e}");
    }
    let e = parse(&with(&unknown)).unwrap_err().to_string();
    assert!(e.contains("key `chart.path`: expected a chart"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
