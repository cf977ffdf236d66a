//! The boat emulator against real gpsd: `gpsd -N -n udp://127.0.0.1:PORT` reads the emulator's
//! NMEA stream and `gpspipe -w` reports 3D fixes, course, speed and heading that match the
//! emulator's truth (matched by the fix's UTC time) within its noise.
//!
//! Needs Debian's `gpsd` and `gpsd-clients`; without them the test fails and says how to
//! install them (CI installs them).

use fairway_bridge::nmea0183::{encode, Htc, Sentence, SteeringMode, Trc};
use fairway_e2e::{bin_dir, out_dir};
use std::io::{BufRead, BufReader};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn require(tool: &str, arg: &str) {
    let ok = Command::new(tool)
        .arg(arg)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok();
    assert!(
        ok,
        "`{tool}` is not installed: this test checks the emulator against gpsd. Install it with \
         `sudo apt-get install gpsd gpsd-clients` (Debian/Ubuntu; the system service need not run)"
    );
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Kills and reaps a child this test started.
struct Reaped(Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Seconds since midnight of an ISO 8601 `...THH:MM:SS.sssZ`.
fn seconds_of_day(iso: &str) -> f64 {
    let t = iso.split('T').nth(1).unwrap().trim_end_matches('Z');
    let p: Vec<f64> = t.split(':').map(|x| x.parse().unwrap()).collect();
    p[0] * 3600.0 + p[1] * 60.0 + p[2]
}

/// A private gpsd (its own control port and socket, never the system's 2947) reading NMEA
/// datagrams on `nmea_port`, once it listens on `ctl_port`.
fn start_gpsd(dir: &std::path::Path, nmea_port: u16, ctl_port: u16) -> Reaped {
    let gpsd = Reaped(
        Command::new("gpsd")
            .args(["-N", "-n", "-S", &ctl_port.to_string(), "-F"])
            .arg(dir.join("gpsd.sock"))
            .arg(format!("udp://127.0.0.1:{nmea_port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("cannot start gpsd"),
    );
    let up = Instant::now();
    while TcpStream::connect(("127.0.0.1", ctl_port)).is_err() {
        assert!(
            up.elapsed() < Duration::from_secs(10),
            "gpsd never listened"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    gpsd
}

fn angle_diff_deg(a: f64, b: f64) -> f64 {
    ((a - b + 540.0).rem_euclid(360.0) - 180.0).abs()
}

#[test]
fn gpsd_reads_the_emulator_and_matches_its_truth() {
    require("gpsd", "-V");
    require("gpspipe", "-V");
    let dir = out_dir("gpsd");
    let (nmea_port, cmd_port, ctl_port) = (free_udp_port(), free_udp_port(), free_tcp_port());
    let _gpsd = start_gpsd(&dir, nmea_port, ctl_port);
    let mut pipe = Reaped(
        Command::new("gpspipe")
            .args(["-w", &format!("127.0.0.1:{ctl_port}")])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("cannot start gpspipe"),
    );
    let stdout = pipe.0.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
            .collect::<Vec<_>>()
    });
    let truth_path = dir.join("truth.jsonl");
    // Heading 60 deg at 4 m/s, noise as configured below: 0.5 m, 0.2 deg, 0.05 m/s.
    let mut emulator = Reaped(
        Command::new(bin_dir().join("fairway-boat-emulator"))
            .args(["--nmea-to", &format!("127.0.0.1:{nmea_port}")])
            .args(["--command-port", &cmd_port.to_string()])
            .args([
                "--heading-deg",
                "60",
                "--surge-mps",
                "4",
                "--gnss-rate-hz",
                "5",
            ])
            .args(["--position-std-m", "0.5", "--heading-std-deg", "0.2"])
            .args(["--velocity-std-mps", "0.05", "--duration-s", "6"])
            .arg("--truth-out")
            .arg(&truth_path)
            .stderr(Stdio::null())
            .spawn()
            .expect("cannot start fairway-boat-emulator"),
    );
    // Commands as the bridge sends them: rudder amidships, 40 % ahead, 5 Hz.
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let htc = encode(
        *b"II",
        &Sentence::Htc(Htc {
            override_on: false,
            rudder_deg: Some(0.0),
            mode: SteeringMode::Rudder,
            rudder_limit_deg: Some(35.0),
            heading_to_steer_deg: Some(60.0),
            command: true,
        }),
    );
    let trc = encode(
        *b"II",
        &Sentence::Trc(Trc {
            thruster: 1,
            rpm_demand: Some(40.0),
            percent: true,
            location: 'B',
            command: true,
        }),
    );
    while emulator.0.try_wait().unwrap().is_none() {
        let _ = tx.send_to(htc.as_bytes(), ("127.0.0.1", cmd_port));
        let _ = tx.send_to(trc.as_bytes(), ("127.0.0.1", cmd_port));
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_millis(300));
    drop(pipe);
    let lines = reader.join().unwrap();
    let truth: Vec<serde_json::Value> = std::fs::read_to_string(&truth_path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(truth.len() >= 25, "{} truth records", truth.len());
    let start_unix = truth[0]["unix_s"].as_f64().unwrap();
    let day0 = (start_unix / 86_400.0).floor() * 86_400.0;
    let (mut fixes, mut headings) = (0, 0);
    let (mut worst_pos_m, mut worst_speed, mut worst_track, mut worst_hdg) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for l in &lines {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        match v["class"].as_str() {
            Some("TPV") if v["mode"] == 3 => {
                // gpsd reports a TPV per sentence: the first of a cycle may lack track/speed.
                let f = |k: &str| v[k].as_f64();
                let (Some(time), Some(lat), Some(lon), Some(speed), Some(track)) = (
                    v["time"].as_str(),
                    f("lat"),
                    f("lon"),
                    f("speed"),
                    f("track"),
                ) else {
                    continue;
                };
                let unix = day0 + seconds_of_day(time);
                let t = truth
                    .iter()
                    .find(|t| (t["unix_s"].as_f64().unwrap() - unix).abs() < 1e-3)
                    .unwrap_or_else(|| panic!("no truth at {unix}: {l}"));
                let g = |k: &str| t[k].as_f64().unwrap();
                let dn = (lat - g("lat_deg")) * 111_400.0;
                let de = (lon - g("lon_deg")) * 111_400.0 * g("lat_deg").to_radians().cos();
                worst_pos_m = worst_pos_m.max(dn.hypot(de));
                worst_speed = worst_speed.max((speed - g("sog_mps")).abs());
                worst_track = worst_track.max(angle_diff_deg(track, g("cog_deg")));
                fixes += 1;
            }
            Some("ATT") => {
                // ATT has no time: the heading is constant on this straight run.
                let Some(h) = v["heading"].as_f64() else {
                    continue;
                };
                worst_hdg = worst_hdg.max(angle_diff_deg(h, 60.0));
                headings += 1;
            }
            _ => {}
        }
    }
    println!(
        "gpsd: {fixes} 3D fixes, {headings} headings; worst position {worst_pos_m:.2} m, speed \
         {worst_speed:.3} m/s, track {worst_track:.2} deg, heading {worst_hdg:.2} deg"
    );
    // 6 s at 5 Hz and 10 Hz, less gpsd's start-up.
    assert!(fixes >= 20, "{fixes} mode-3 fixes in {} lines", lines.len());
    assert!(headings >= 40, "{headings} ATT headings");
    // 5 sigma of the configured noise, plus the printed precision.
    assert!(
        worst_pos_m < 5.0 * 0.5 * std::f64::consts::SQRT_2,
        "{worst_pos_m} m"
    );
    assert!(worst_speed < 5.0 * 0.05 + 0.01, "{worst_speed} m/s");
    assert!(
        worst_track < (5.0 * 0.05 / 3.5_f64).to_degrees() + 0.1,
        "{worst_track} deg"
    );
    assert!(worst_hdg < 5.0 * 0.2 + 0.01, "{worst_hdg} deg");
}

/// The number after `key` in `text` (`"published":51` or `52 commands taken`).
fn number_after(text: &str, key: &str) -> Option<u64> {
    let i = text.rfind(key)? + key.len();
    text[i..]
        .trim_start_matches([':', ' '])
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

#[test]
fn bridge_reads_gpsd_json_and_commands_the_emulator() {
    require("gpsd", "-V");
    let dir = out_dir("bridge-gpsd");
    let (nmea_port, cmd_port, ctl_port) = (free_udp_port(), free_udp_port(), free_tcp_port());
    let _gpsd = start_gpsd(&dir, nmea_port, ctl_port);
    let emulator = Command::new(bin_dir().join("fairway-boat-emulator"))
        .args(["--nmea-to", &format!("127.0.0.1:{nmea_port}")])
        .args(["--command-port", &cmd_port.to_string()])
        .args([
            "--heading-deg",
            "45",
            "--surge-mps",
            "3",
            "--duration-s",
            "6",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot start fairway-boat-emulator");
    let bridge = Command::new(bin_dir().join("fairway-bridge"))
        .args(["--prefix", &format!("e2e_bridge_{}", std::process::id())])
        .args(["--input", &format!("gpsd://127.0.0.1:{ctl_port}")])
        .args(["--command-to", &format!("127.0.0.1:{cmd_port}")])
        .args(["--duration-s", "5"])
        .output()
        .expect("cannot run fairway-bridge");
    let emulator = emulator.wait_with_output().unwrap();
    let b = String::from_utf8_lossy(&bridge.stderr);
    let e = String::from_utf8_lossy(&emulator.stderr);
    assert!(bridge.status.success(), "bridge: {b}");
    // 5 s at 10 Hz: every tick after gpsd's first fix has a good state; nothing else.
    let published = number_after(&b, "\"published\"").unwrap_or_else(|| panic!("{b}"));
    assert!(published >= 35, "{published} states published\n{b}");
    // No stack publishes a command: the bridge sends the minimum-risk set-points, 5 Hz.
    assert_eq!(number_after(&b, "\"fresh\""), Some(0), "{b}");
    assert!(number_after(&b, "\"mrc\"").unwrap() >= 20, "{b}");
    let taken = number_after(&e, "sentences sent, ").unwrap_or_else(|| panic!("{e}"));
    assert!(
        taken >= 40,
        "the emulator took {taken} command sentences\n{e}"
    );
    assert!(e.contains(" 0 command lines rejected"), "{e}");
}
