//! End-to-end: a scenario on NOAA's S-57 cell US5WA22M (Tacoma, `../shared/data`), which needs
//! the GDAL build. With GDAL (the scripts build with it whenever pkg-config finds it) the run
//! reads the cell and reports its grounding distances; without, the supervisor refuses the
//! scenario with exit 2 before starting anything, and says how to get GDAL.

use fairway_e2e::{build_has_gdal, json, out_dir, shared_data, supervisor};

/// 40 s east along N 5236200 in Commencement Bay, in the cell's frame: UTM zone 10N, the zone
/// of the cell's centre (libs/charts/README.md, "Frame"); the leg keeps 150 m off every hazard.
const TACOMA: &str = r#"name = "tacoma-s57"
description = "A short leg on NOAA's S-57 cell US5WA22M"
duration_s = 40.0

[own_ship]
start = { north_m = 5236200.0, east_m = 541200.0, heading_deg = 90.0, surge_mps = 6.0 }
waypoints = [{ north_m = 5236200.0, east_m = 542700.0 }]
speed_mps = 6.0

[chart]
path = "CHART"
"#;

#[test]
fn a_scenario_on_an_s57_cell_runs_with_gdal_and_is_refused_clearly_without() {
    let Some(cell) = shared_data("charts/noaa-US5WA22M/US5WA22M.000") else {
        return;
    };
    let dir = out_dir("s57");
    let file = dir.join("tacoma.toml");
    std::fs::write(&file, TACOMA.replace("CHART", &cell.display().to_string())).unwrap();
    let out = dir.join("run");
    let r = supervisor(&[
        "--scenario",
        &file.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    if build_has_gdal() {
        assert!(r.status.success(), "exit {:?}\n{stderr}", r.status.code());
        let s = json(&out.join("summary.json"));
        assert_eq!(s["completed"], true, "{s}");
        assert_eq!(s["grounded"], false, "{s}");
        let d = s["min_grounding_distance_m"]
            .as_f64()
            .unwrap_or_else(|| panic!("the chart was read: {s}"));
        assert!(d > 100.0 && d < 1000.0, "{d} m: {s}");
    } else {
        assert_eq!(r.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("chart.path") && stderr.contains("libgdal-dev"),
            "names the key and how to get GDAL: {stderr}"
        );
        assert!(!out.join("logs").exists(), "nothing was started");
    }
}
