//! `fairway-ais decode` as a user runs it.

use std::path::PathBuf;
use std::process::Command;

fn fairway_ais(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fairway-ais"))
        .args(args)
        .output()
        .expect("fairway-ais runs")
}

#[test]
fn decode_prints_messages_and_a_summary_and_json_parses() {
    let dir = std::env::temp_dir().join(format!("fairway-ais-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("two.nmea");
    std::fs::write(
        &log,
        "$GPGGA,,,,,,0,,,,,,,,*66\n\
         !AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C\n\
         !AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\n\
         !AIVDM,2,2,1,A,88888888880,2*25\n\
         !AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5D\n",
    )
    .unwrap();
    let path = log.to_str().unwrap();
    let text = fairway_ais(&["decode", path]);
    assert!(text.status.success(), "{text:?}");
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(out.contains("MMSI 366053209"), "{out}");
    assert!(out.contains("\"EVER DIADEM\""), "{out}");
    assert!(out.contains("checksum 1"), "{out}");

    let json = fairway_ais(&["decode", path, "--json"]);
    assert!(json.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&json.stdout).expect("one JSON document");
    let messages = doc["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 2);
    assert_eq!(messages[0]["line"], 3);
    assert_eq!(messages[0]["kind"], "position");
    assert_eq!(messages[1]["message_type"], 5);
    assert_eq!(messages[1]["fragments"], 2);
    assert_eq!(messages[1]["name"], "EVER DIADEM");
    let summary = &doc["summary"];
    assert_eq!(summary["distinct_mmsi"], 2);
    assert_eq!(summary["stats"]["lines"], 5);
    assert_eq!(summary["stats"]["not_ais"], 1);
    assert_eq!(summary["stats"]["malformed"]["checksum"], 1);
    assert_eq!(summary["utm_zone"], "10N");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_file_is_bad_input() {
    let missing = PathBuf::from("/nonexistent/fairway.nmea");
    let o = fairway_ais(&["decode", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/fairway.nmea"));
    let o = fairway_ais(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
}
