//! Scenario files as a user might get them wrong: every TOML the parser accepts either validates,
//! or is refused naming the file and the key; and a scenario that validates builds and steps in
//! every process, as each process's `main` builds it, without a panic and with finite outputs.
//!
//! The cases mutate the shipped scenarios, every key written out (defaults included, and the
//! optional parts added in a second copy of each): a value set to 0, negative, tiny, huge, NaN,
//! infinity, a multiple of itself or a value of the wrong type; a key, a list element or a whole
//! section removed; an unknown key added; a target moved onto the own ship; a list grown. Then a
//! few of the refused ones go through the real `fairway-supervisor`, which must exit 2 naming the
//! key.
//!
//! `PROPTEST_CASES` sets the number of cases (default 256), `FAIRWAY_PROPTEST_SEED` the seed of
//! the generator (default fixed, so a failure reproduces).

use fairway_baseline::Baseline;
use fairway_guidance::ports::{points_of, tracks_of_list, GuidanceNode};
use fairway_nmpc::controller::{Inputs, NmpcController};
use fairway_plant::ports::PlantPacing;
use fairway_plant::PlantSim;
use fairway_recorder::collect::Collector;
use fairway_recorder::metrics::{summarize, thresholds, Blocks};
use fairway_scenario::{ClockMode, ControllerName, Scenario, ScenarioError};
use fairway_tracking::TrackingNode;
use fairway_transport::driver::Pace;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// A shipped scenario with every key written out.
struct Base {
    /// Where it came from (errors name this file).
    file: PathBuf,
    table: Table,
}

/// Each shipped scenario as loaded (chart path made absolute, so a copy works anywhere) and
/// written back with every default; and a second copy with the optional parts added.
fn bases() -> Vec<Base> {
    let dir = fairway_e2e::repo_root().join("config/scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let s = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
        let table: Table = toml::from_str(&s.to_toml()).unwrap();
        let mut full = table.clone();
        add_optional_parts(&mut full);
        out.push(Base {
            file: file.clone(),
            table,
        });
        out.push(Base { file, table: full });
    }
    out
}

/// The keys a file may leave out entirely (options without a default value), so that the
/// mutations reach them too.
fn add_optional_parts(t: &mut Table) {
    let parse = |s: &str| -> Table { toml::from_str(s).unwrap() };
    let observer = t
        .entry("observer")
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(o) = observer {
        o.insert("rate_hz".into(), Value::Float(10.0));
        o.insert("settle_time_s".into(), Value::Float(5.0));
    }
    let d = t
        .entry("disturbances")
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(d) = d {
        for (name, flow) in [
            (
                "wind",
                "speed_mps = 6.0\ndirection_deg = 45.0\n[gauss_markov]\n",
            ),
            (
                "current",
                "speed_mps = 0.4\ndirection_deg = 200.0\n[gauss_markov]\n",
            ),
            (
                "waves",
                "significant_height_m = 0.4\npeak_period_s = 4.0\ndirection_deg = 90.0\n",
            ),
        ] {
            d.entry(name).or_insert_with(|| Value::Table(parse(flow)));
            if let Some(Value::Table(f)) = d.get_mut(name) {
                if let Some(Value::Table(g)) = f.get_mut("gauss_markov") {
                    for (k, v) in [
                        ("speed_mu", 1e-5),
                        ("speed_sigma", 0.005),
                        ("direction_mu", 1e-5),
                        ("direction_sigma", 0.005),
                        ("speed_min_mps", 0.0),
                        ("speed_max_mps", 3.0),
                    ] {
                        g.entry(k).or_insert(Value::Float(v));
                    }
                }
            }
        }
    }
    if let Some(Value::Table(own)) = t.get_mut("own_ship") {
        if let Some(Value::Table(start)) = own.get_mut("start") {
            start.entry("heading_deg").or_insert(Value::Float(10.0));
            start.entry("surge_mps").or_insert(Value::Float(5.0));
        }
    }
}

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every node of the document (tables, lists, values), depth first.
fn nodes(v: &Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, child) in t {
                path.push(Seg::Key(k.clone()));
                out.push(path.clone());
                nodes(child, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                out.push(path.clone());
                nodes(child, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(root: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    path.iter().try_fold(root, |v, seg| match (seg, v) {
        (Seg::Key(k), Value::Table(t)) => t.get_mut(k),
        (Seg::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

fn get<'a>(root: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    path.iter().try_fold(root, |v, seg| match (seg, v) {
        (Seg::Key(k), Value::Table(t)) => t.get(k),
        (Seg::Index(i), Value::Array(a)) => a.get(*i),
        _ => None,
    })
}

/// A dotted key of an error (`targets[1].start.north_m`) as a path.
fn parse_key(key: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Seg::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(close) = rest.find(']') {
                if let Ok(n) = rest[1..close].parse() {
                    out.push(Seg::Index(n));
                }
                rest = &rest[close + 1..];
            }
        } else {
            out.push(Seg::Key(rest.to_string()));
        }
    }
    out
}

/// What a mutation puts in place of a value.
#[derive(Debug, Clone)]
enum Replacement {
    /// A float from the list of troublemakers.
    Float(f64),
    /// The present number times this (a float when the node is not a number).
    Scaled(f64),
    Int(i64),
    Text(&'static str),
    Bool(bool),
    EmptyList,
    EmptyTable,
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the node picked by `at`: a number, string or flag when `leaf`, else any key or
    /// list element.
    Set {
        at: usize,
        leaf: bool,
        to: Replacement,
    },
    /// Remove the key or list element picked by `at`.
    Remove { at: usize },
    /// Add an unknown key to the table picked by `at`.
    Unknown { at: usize },
    /// Put target `at` this far north of the own ship's start.
    TargetOnOwnShip { at: usize, offset_m: f64 },
    /// Append `n` copies of the first element to the list picked by `at`.
    Grow { at: usize, n: usize },
}

/// Numbers that break arithmetic, and multiples of the value in place.
fn number() -> impl Strategy<Value = Replacement> {
    let floats = vec![
        0.0,
        -0.0,
        -1.0,
        1.0,
        1e-300,
        5e-324,
        1e-9,
        0.01,
        0.5,
        2.0,
        100.0,
        1e6,
        1e9,
        1e300,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let scales = vec![0.0, -1.0, 1e-3, 0.1, 0.5, 0.9, 1.1, 2.0, 10.0, 1e3];
    let ints = vec![0, -1, 1, 2, 3, 129, 1000, i64::MAX, i64::MIN];
    prop_oneof![
        4 => prop::sample::select(floats).prop_map(Replacement::Float),
        5 => prop::sample::select(scales).prop_map(Replacement::Scaled),
        2 => prop::sample::select(ints).prop_map(Replacement::Int),
    ]
}

/// Values of another type than the key's (or of the same, for strings and flags).
fn other_type() -> impl Strategy<Value = Replacement> {
    prop_oneof![
        prop::sample::select(vec!["fast", "", "lockstep", "../nonexistent"])
            .prop_map(Replacement::Text),
        any::<bool>().prop_map(Replacement::Bool),
        Just(Replacement::EmptyList),
        Just(Replacement::EmptyTable),
        Just(Replacement::Float(1.0)),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        12 => (any::<usize>(), number()).prop_map(|(at, to)| Mutation::Set { at, leaf: true, to }),
        2 => (any::<usize>(), other_type()).prop_map(|(at, to)| Mutation::Set { at, leaf: false, to }),
        2 => any::<usize>().prop_map(|at| Mutation::Remove { at }),
        1 => any::<usize>().prop_map(|at| Mutation::Unknown { at }),
        1 => (any::<usize>(), prop::sample::select(vec![0.0, 5.0, 29.0, 30.0, 31.0, 200.0]))
            .prop_map(|(at, offset_m)| Mutation::TargetOnOwnShip { at, offset_m }),
        1 => (any::<usize>(), 1..20_usize).prop_map(|(at, n)| Mutation::Grow { at, n }),
    ]
}

fn apply(table: &mut Table, m: &Mutation) {
    let mut root = Value::Table(std::mem::take(table));
    let picked = |at: usize, keep: &dyn Fn(&Value) -> bool| {
        let mut all = Vec::new();
        nodes(&root, &mut Vec::new(), &mut all);
        let all: Vec<_> = all
            .into_iter()
            .filter(|p| get(&root, p).is_some_and(keep))
            .collect();
        (!all.is_empty()).then(|| all[at % all.len()].clone())
    };
    match m {
        Mutation::Set { at, leaf, to } => {
            let keep = |v: &Value| !*leaf || !(v.is_table() || v.is_array());
            if let Some(path) = picked(*at, &keep) {
                let node = get_mut(&mut root, &path).unwrap();
                *node = match to {
                    Replacement::Float(x) => Value::Float(*x),
                    Replacement::Scaled(k) => match node {
                        Value::Float(x) => Value::Float(*x * k),
                        Value::Integer(i) => Value::Integer((*i as f64 * k) as i64),
                        _ => Value::Float(*k),
                    },
                    Replacement::Int(i) => Value::Integer(*i),
                    Replacement::Text(s) => Value::String(s.to_string()),
                    Replacement::Bool(b) => Value::Boolean(*b),
                    Replacement::EmptyList => Value::Array(Vec::new()),
                    Replacement::EmptyTable => Value::Table(Table::new()),
                };
            }
        }
        Mutation::Remove { at } => {
            if let Some(mut path) = picked(*at, &|_| true) {
                let last = path.pop().unwrap();
                match (get_mut(&mut root, &path), last) {
                    (Some(Value::Table(t)), Seg::Key(k)) => {
                        t.remove(&k);
                    }
                    (Some(Value::Array(a)), Seg::Index(i)) => {
                        a.remove(i);
                    }
                    _ => {}
                }
            }
        }
        Mutation::Unknown { at } => {
            let path = picked(*at, &|v| v.is_table()).unwrap_or_default();
            if let Some(Value::Table(t)) = get_mut(&mut root, &path) {
                t.insert("warp_factor".into(), Value::Integer(9));
            }
        }
        Mutation::TargetOnOwnShip { at, offset_m } => {
            let own = get(&root, &parse_key("own_ship.start")).cloned();
            if let (Some(Value::Table(own)), Some(Value::Array(targets))) =
                (own, get_mut(&mut root, &[Seg::Key("targets".into())]))
            {
                let n = targets.len();
                if let Some(Value::Table(t)) = targets.get_mut(at % n.max(1)) {
                    let mut start = Table::new();
                    let north = own.get("north_m").and_then(Value::as_float).unwrap_or(0.0);
                    start.insert("north_m".into(), Value::Float(north + offset_m));
                    start.insert(
                        "east_m".into(),
                        own.get("east_m").cloned().unwrap_or(Value::Float(0.0)),
                    );
                    t.insert("start".into(), Value::Table(start));
                }
            }
        }
        Mutation::Grow { at, n } => {
            if let Some(path) = picked(*at, &|v| v.as_array().is_some_and(|a| !a.is_empty())) {
                if let Some(Value::Array(a)) = get_mut(&mut root, &path) {
                    let first = a[0].clone();
                    a.extend(std::iter::repeat_n(first, *n));
                }
            }
        }
    }
    if let Value::Table(t) = root {
        *table = t;
    }
}

/// How a case ended.
#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    /// Refused by the parser (type, unknown key, missing key), by kind of message.
    parse_refused: usize,
    /// Refused by validation.
    invalid_refused: usize,
    /// Validated, then built and stepped in every process.
    ran: usize,
    /// The mutation left no TOML the serialiser can write (not a parser input).
    unwritable: usize,
    /// A refusal of each kind.
    examples: BTreeMap<String, Example>,
}

/// A refused case.
#[derive(Debug, Clone)]
struct Example {
    /// The error in full.
    message: String,
    /// What names the key in it: "key `a.b`", or the parser's "missing field `x`".
    names_key: String,
    /// The scenario text.
    text: String,
}

/// The kind of a refusal, for the examples: the parser's message class or the section.
fn kind_of(e: &ScenarioError) -> String {
    match e {
        ScenarioError::Parse { message, .. } => {
            let class = [
                "unknown field",
                "missing field",
                "invalid type",
                "invalid value",
            ]
            .into_iter()
            .find(|c| message.contains(c))
            .unwrap_or("other");
            format!("parse: {class}")
        }
        ScenarioError::Invalid { key, .. } => {
            let section = key.split(['.', '[']).next().unwrap_or_default();
            format!("invalid: {section}")
        }
        ScenarioError::Read { .. } => "read".into(),
    }
}

fn finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(format!("{what}: value {i} is {}", values[i])),
    }
}

fn state_values(s: &fairway_types::VesselStateSample) -> [f64; 8] {
    [
        s.north_m,
        s.east_m,
        s.heading_rad,
        s.surge_mps,
        s.sway_mps,
        s.yaw_rate_radps,
        s.course_rad,
        s.speed_over_ground_mps,
    ]
}

/// Plant ticks each case steps (2 s at 50 Hz): every process has run at least once by then.
const TICKS: u64 = 100;

/// Builds what every process builds from `s` at start-up and steps them together for
/// [`TICKS`] plant ticks (or the whole scenario if shorter), checking every output is finite.
fn exercise(s: &Scenario) -> Result<(), String> {
    let mut plant = PlantSim::new(s).map_err(|e| format!("plant: {e}"))?;
    let mut tracking = TrackingNode::new(s).map_err(|e| format!("tracking: {e}"))?;
    let mut guidance = GuidanceNode::new(s).map_err(|e| format!("guidance: {e}"))?;
    let mut observer = fairway_observer::from_scenario(s).map_err(|e| format!("observer: {e}"))?;
    let with_nmpc = s.controller.kind != ControllerName::Pid;
    let use_observer = s.controller.kind == ControllerName::Nmpc;
    let mut nmpc =
        NmpcController::from_scenario(s, use_observer).map_err(|e| format!("nmpc: {e}"))?;
    let mut baseline = Baseline::new(s).map_err(|e| format!("baseline: {e}"))?;
    let mut helm = fairway_helm::Helm::from_scenario(s, with_nmpc);
    let mut collector = Collector::new(s);
    let lines = thresholds(&s.evaluation);
    let plan = fairway_supervisor::plan(s, Path::new("/tmp/fairway-prop"), "fwprop_");
    if plan.processes.is_empty() {
        return Err("supervisor: empty plan".into());
    }
    fairway_supervisor::progress::render(s.duration_s / 2.0, s.duration_s, 1.0, 30);

    // The schedules, in realtime whatever the file says (`--clock realtime` may override it).
    let mut rt = s.clone();
    rt.clock.mode = ClockMode::Realtime;
    let pacing = PlantPacing::of(&rt);
    // The realtime plant's deadline of its last tick.
    let _ = pacing.wall_period.mul_f64(pacing.last_tick as f64 + 1.0);
    let wall_s = s.duration_s / s.clock.time_scale;
    for (who, pace) in [
        ("baseline", fairway_baseline::ports::pace(&rt)),
        ("guidance", fairway_guidance::ports::pace(&rt)),
        ("tracking", fairway_tracking::ports::pace(&rt)),
        ("nmpc", fairway_nmpc::ports::pace(&rt)),
    ] {
        let Pace::Realtime(period) = pace else {
            return Err(format!("{who}: not paced in realtime"));
        };
        // The driver sleeps to `start + period * k`, k counting wakes.
        let wakes = (wall_s / period.as_secs_f64()).ceil() + 1.0;
        if period.is_zero()
            || wakes > f64::from(u32::MAX)
            || period.checked_mul(wakes as u32).is_none()
        {
            return Err(format!(
                "{who}: realtime period {period:?} for {wall_s} s of wall time"
            ));
        }
    }

    let ticks = pacing.last_tick.min(TICKS);
    let (mut tracks, mut points) = (Vec::new(), Vec::new());
    let mut reference = None;
    for k in 0..=ticks {
        let t = plant.sim_time_ns();
        let header = fairway_types::SampleHeader {
            sim_time_ns: t,
            tick: k,
            ..Default::default()
        };
        let proposal_header = |epoch: u64, seq: u64| fairway_types::SampleHeader {
            epoch,
            seq,
            ..header
        };
        let out = plant.outputs();
        finite("plant measured state", &state_values(&out.measured))?;
        finite("plant true state", &state_values(&out.truth))?;
        finite("plant applied force", &out.applied.applied.to_array())?;
        let d = &out.disturbance;
        let mut dv = d.total_equivalent.to_array().to_vec();
        dv.extend(d.wind.to_array());
        dv.extend(d.waves.to_array());
        dv.extend([d.wind_speed_mps, d.current_speed_mps]);
        finite("plant true disturbance", &dv)?;
        for ship in out.targets.valid() {
            finite(
                "plant target",
                &[ship.north_m, ship.east_m, ship.course_rad, ship.speed_mps],
            )?;
        }
        collector.own_truth(&header, &out.truth);
        collector.targets(&header, &out.targets);
        collector.true_disturbance(&header, &out.disturbance);

        if let Some(scan) = &out.radar {
            for p in scan.valid() {
                finite("radar plot", &[p.north_m, p.east_m])?;
            }
            tracking.radar(t, scan);
        }
        if let Some(reports) = &out.ais {
            for r in reports.valid() {
                finite("AIS report", &[r.north_m, r.east_m, r.sog_mps, r.cog_rad])?;
            }
            tracking.ais(reports);
        }
        if tracking.due(t) {
            let (list, hazards) = tracking.publish(t, [out.measured.north_m, out.measured.east_m]);
            for tr in list.valid() {
                finite(
                    "track",
                    &[tr.north_m, tr.east_m, tr.vel_north_mps, tr.vel_east_mps],
                )?;
            }
            collector.tracks(&header, &list);
            tracks = tracks_of_list(&list).0;
            points = hazards.map_or_else(Vec::new, |h| points_of(&h).0);
        }
        if guidance.due(t) {
            let (r, colregs) = guidance.step(t, &out.measured, &tracks, &points);
            finite(
                "guidance reference",
                &[
                    r.heading_des_rad,
                    r.surge_des_mps,
                    r.weight_mu,
                    r.d_min_m,
                    r.cross_track_m,
                ],
            )?;
            collector.colregs(&header, &colregs);
            reference = Some(r);
        }
        let nu = [
            out.measured.surge_mps,
            out.measured.sway_mps,
            out.measured.yaw_rate_radps,
        ];
        let e = observer
            .update(t, nu, out.applied.applied.to_array())
            .estimate;
        finite("observer estimate", &e.tau_hat)?;
        collector.estimate(&header, &e.to_wire());
        let estimate = Some(e.to_wire());

        // Both controllers propose; the helm decides, as over the bus. Each proposal carries
        // the tick as its sequence number.
        if baseline.due(t) {
            let proposal = if with_nmpc {
                reference.map(|r| baseline.step_reference(t, &out.measured, &r))
            } else {
                Some(baseline.step(t, &out.measured).command)
            };
            if let Some(b) = &proposal {
                let _ = helm.offer_baseline(&proposal_header(1, k), b);
            }
        }
        if with_nmpc && nmpc.due(t) {
            let inputs = Inputs {
                state: Some(&out.measured),
                guidance: reference.as_ref(),
                disturbance: estimate.as_ref(),
            };
            if let Some(c) = nmpc.step(t, &inputs).and_then(|o| o.command) {
                let _ = helm.offer_nmpc(&proposal_header(2, k), &c);
            }
        }
        let command = helm.step(t, Some(&out.measured)).command.map(|(c, _)| c);
        if let Some(c) = command {
            finite(
                "command",
                &[
                    c.tau_surge_n,
                    c.tau_yaw_nm,
                    c.heading_ref_rad,
                    c.surge_ref_mps,
                ],
            )?;
            plant.set_command(&c, t);
            collector.command(&header, &c);
        }
        if k < ticks {
            plant.step();
        }
    }
    let (run, _) = collector.finish(0.0, true);
    let summary = summarize(&run, &lines, Blocks::empty());
    finite("summary", &[summary.sim_time_s])?;
    summary
        .to_json_pretty()
        .map_err(|e| format!("summary: {e}"))?;
    Ok(())
}

/// One case: mutate, write, parse and validate as the supervisor does, then run what validated.
fn check_case(
    base: &Base,
    mutations: &[Mutation],
    tally: &RefCell<Tally>,
) -> Result<(), TestCaseError> {
    let mut table = base.table.clone();
    for m in mutations {
        apply(&mut table, m);
    }
    let Ok(text) = toml::to_string(&table) else {
        tally.borrow_mut().unwritable += 1;
        return Ok(());
    };
    tally.borrow_mut().cases += 1;
    let file = &base.file;
    let loaded = Scenario::parse(&text, file).and_then(|s| s.validate(file).map(|()| s));
    let fail = |why: String| TestCaseError::fail(format!("{why}\n--- scenario ---\n{text}"));
    match loaded {
        Ok(s) => {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| exercise(&s)))
                .map_err(|p| {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                fail(format!("validated, then a process panicked: {msg}"))
            })?;
            outcome.map_err(|e| fail(format!("validated, then a process refused it: {e}")))?;
            tally.borrow_mut().ran += 1;
        }
        Err(e) => {
            let message = e.to_string();
            if !message.starts_with(&file.display().to_string()) {
                return Err(fail(format!("the error does not name the file: {message}")));
            }
            match &e {
                ScenarioError::Parse { key, message, .. } => {
                    // A missing key is named in the message, at its table's path.
                    if key.is_empty() && !message.contains("missing field") {
                        return Err(fail(format!("a parse error without a key: {e}")));
                    }
                    tally.borrow_mut().parse_refused += 1;
                }
                ScenarioError::Invalid { key, .. } => {
                    let path = parse_key(key);
                    let in_file = get(&Value::Table(table.clone()), &path).is_some();
                    let in_schema = get(&Value::Table(base.table.clone()), &path).is_some();
                    if key.is_empty() || !(in_file || in_schema) {
                        return Err(fail(format!(
                            "the key of the error is no key of the file: {e}"
                        )));
                    }
                    tally.borrow_mut().invalid_refused += 1;
                }
                ScenarioError::Read { .. } => return Err(fail(format!("read error: {e}"))),
            }
            let names_key = match &e {
                ScenarioError::Parse { key, message, .. } if key.is_empty() => message.clone(),
                ScenarioError::Parse { key, .. } | ScenarioError::Invalid { key, .. } => {
                    format!("key `{key}`")
                }
                ScenarioError::Read { .. } => String::new(),
            };
            tally
                .borrow_mut()
                .examples
                .entry(kind_of(&e))
                .or_insert(Example {
                    message,
                    names_key,
                    text,
                });
        }
    }
    Ok(())
}

fn runner() -> TestRunner {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    let seed: u64 = std::env::var("FAIRWAY_PROPTEST_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(9);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    )
}

#[test]
fn any_parsed_scenario_validates_and_runs_or_is_refused_with_its_key() {
    let bases = bases();
    let tally = RefCell::new(Tally::default());
    let strategy = (0..bases.len(), prop::collection::vec(mutation(), 1..=3));
    let result = runner().run(&strategy, |(b, mutations)| {
        check_case(&bases[b], &mutations, &tally)
    });
    let tally = tally.into_inner();
    eprintln!(
        "{} cases: {} ran in every process, {} refused by the parser, {} by validation ({} unwritable mutations)",
        tally.cases, tally.ran, tally.parse_refused, tally.invalid_refused, tally.unwritable
    );
    for (kind, example) in &tally.examples {
        eprintln!("  {kind}: {}", example.message);
    }
    if let Err(e) = result {
        panic!("{e}");
    }
    // The generator must reach all three outcomes, or the property says little.
    let some = tally.cases / 20;
    assert!(tally.ran > some, "{tally:?}");
    assert!(tally.parse_refused > some, "{tally:?}");
    assert!(tally.invalid_refused > some, "{tally:?}");
}

#[test]
fn the_supervisor_exits_2_naming_the_key_of_generated_bad_scenarios() {
    let bases = bases();
    let tally = RefCell::new(Tally::default());
    let strategy = (0..bases.len(), prop::collection::vec(mutation(), 1..=2));
    let mut runner = runner();
    // Collect refused cases of different kinds; the ones that validate are the other test's.
    for _ in 0..200 {
        let (b, mutations) = strategy.new_tree(&mut runner).unwrap().current();
        let _ = check_case(&bases[b], &mutations, &tally);
        if tally.borrow().examples.len() >= 6 {
            break;
        }
    }
    let examples = tally.into_inner().examples;
    assert!(examples.len() >= 4, "{:?}", examples.keys());
    let dir = fairway_e2e::out_dir("generated-bad-input");
    for (i, (kind, example)) in examples.iter().enumerate() {
        let file = dir.join(format!("case-{i}.toml"));
        std::fs::write(&file, &example.text).unwrap();
        let out = dir.join(format!("out-{i}"));
        let r = fairway_e2e::supervisor(&[
            "--scenario",
            &file.display().to_string(),
            "--out",
            &out.display().to_string(),
        ]);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{kind}: {stderr}");
        assert!(
            stderr.contains(&file.display().to_string()) && stderr.contains(&example.names_key),
            "{kind}: expected the file and {:?} in\n{stderr}",
            example.names_key
        );
        assert!(!out.join("run.json").exists(), "{kind}: nothing may start");
    }
}
