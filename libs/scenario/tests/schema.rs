//! The committed JSON Schema is the one the config types give, and every shipped scenario
//! validates against it and names it for editors.
//!
//! After changing a config type: `FAIRWAY_UPDATE_SCHEMA=1 cargo test --release -p
//! fairway-scenario --test schema` rewrites `config/scenario.schema.json`.

use fairway_scenario::{json_schema, json_schema_text, Scenario, SCHEMA_FILE};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn validator() -> jsonschema::Validator {
    jsonschema::draft7::new(&json_schema()).expect("the schema is a valid draft-07 schema")
}

/// A TOML file as the JSON value a schema validator sees.
fn as_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap();
    let value: toml::Value =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::to_value(value).unwrap()
}

fn shipped_scenarios() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("config/scenarios"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    files
}

#[test]
fn the_committed_schema_is_the_generated_one() {
    let path = root().join(SCHEMA_FILE);
    let generated = json_schema_text();
    if std::env::var("FAIRWAY_UPDATE_SCHEMA").is_ok_and(|v| v == "1") {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} differs from the config types' schema: run FAIRWAY_UPDATE_SCHEMA=1 cargo test --release -p fairway-scenario --test schema",
        path.display()
    );
}

#[test]
fn every_shipped_scenario_validates_and_names_the_schema() {
    let v = validator();
    for f in shipped_scenarios() {
        let errors: Vec<String> = v
            .iter_errors(&as_json(&f))
            .map(|e| format!("{}: {e}", e.instance_path()))
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", f.display());
        let first = std::fs::read_to_string(&f).unwrap();
        assert_eq!(
            first.lines().next(),
            Some("#:schema ../scenario.schema.json"),
            "{}: the first line names the schema for taplo",
            f.display()
        );
        // And the schema's directory reference resolves to the committed file.
        assert!(f
            .parent()
            .unwrap()
            .join("../scenario.schema.json")
            .is_file());
        // The loader agrees that the file is well formed.
        Scenario::load(&f).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn the_schema_refuses_what_the_loader_refuses_by_type_or_key() {
    let v = validator();
    let base = as_json(&root().join("config/scenarios/head-on.toml"));
    let mut unknown = base.clone();
    unknown["own_ship"]["colour"] = "red".into();
    assert!(!v.is_valid(&unknown), "an unknown key");
    let mut wrong_type = base.clone();
    wrong_type["duration_s"] = "long".into();
    assert!(!v.is_valid(&wrong_type), "a string for a number");
    let mut bad_enum = base.clone();
    bad_enum["controller"] = serde_json::json!({ "kind": "autopilot" });
    assert!(!v.is_valid(&bad_enum), "a controller that does not exist");
    let mut missing = base;
    missing.as_object_mut().unwrap().remove("own_ship");
    assert!(!v.is_valid(&missing), "a required section");
}
