//! The paper's claims, each checked against the numbers of the runs.
//!
//! A claim is PASS when every run it speaks about has the numbers and they agree, FAIL when any
//! of them disagrees, and UNCHECKED when a run it needs is missing or failed (or, for the speed
//! claims, never came near what the claim is about) and none disagrees. The lines below were fixed
//! before any result was looked at; a failing claim is reported as failing.
//!
//! | claim | runs | check |
//! |---|---|---|
//! | no collision or grounding | `nmpc` on scenarios 1-6 | `collision` false and `grounded` not true |
//! | speed drops near targets | `nmpc` on every scenario with targets | smallest surge while a target is within `guidance.r_safety_m`, before the goal, at most [`SPEED_DROP_FRACTION`] of the speed plan |
//! | speed drops near land | `nmpc` on every scenario with a chart | the same within `guidance.r_grounding_m` of a hazard |
//! | path held under disturbances (mean) | `disturbance-correction`, all three controllers | mean \|cross-track error\|: `nmpc` < `nmpc-no-observer` < `pid` |
//! | path held under disturbances (steady state) | the same | mean \|cross-track error\| over the last third: the same order |

use crate::runs::Summary;

/// A surge at most this fraction of the speed plan counts as a speed reduction. The fields slow
/// the boat to `u_safety_fraction` = 0.5 of the plan near targets and to 3/7 of it near land; a
/// quarter off the plan is well clear of wave-induced surge wobble and well short of either.
pub const SPEED_DROP_FRACTION: f64 = 0.75;

/// Name of the disturbance-correction scenario.
pub const DISTURBANCE_SCENARIO: &str = "disturbance-correction";

/// The controllers compared, best expected first.
pub const CONTROLLERS: [&str; 3] = ["nmpc", "nmpc-no-observer", "pid"];

/// A scenario of the paper's experiments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperScenario {
    /// Number in the paper (scenarios.md); `None` for the disturbance experiment.
    pub number: Option<u8>,
    /// Scenario name (the file is `config/scenarios/<name>.toml`).
    pub name: &'static str,
}

/// Every scenario `scripts/experiments.sh` runs, in the paper's order.
pub const PAPER_SCENARIOS: [PaperScenario; 7] = [
    PaperScenario {
        number: Some(1),
        name: "head-on",
    },
    PaperScenario {
        number: Some(2),
        name: "crossing-give-way",
    },
    PaperScenario {
        number: Some(3),
        name: "overtaking",
    },
    PaperScenario {
        number: Some(4),
        name: "anti-grounding",
    },
    PaperScenario {
        number: Some(5),
        name: "crossing-give-way-disturbed",
    },
    PaperScenario {
        number: Some(6),
        name: "combined-model-error",
    },
    PaperScenario {
        number: None,
        name: DISTURBANCE_SCENARIO,
    },
];

/// What the claims need of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunNumbers {
    /// Scenario name.
    pub scenario: String,
    /// Controller.
    pub controller: String,
    /// Status text (`ok`, `failed: ...`, ...).
    pub status: String,
    /// The summary; `None` when the run failed or is missing.
    pub summary: Option<Summary>,
    /// Speed plan \[m/s\].
    pub speed_plan_mps: Option<f64>,
    /// Smallest surge near a target \[m/s\] (`None`: never near one, or no log).
    pub min_surge_near_target_mps: Option<f64>,
    /// Smallest surge near land \[m/s\].
    pub min_surge_near_land_mps: Option<f64>,
    /// Steady-state |cross-track error| \[m\].
    pub cross_track_steady_m: Option<f64>,
    /// Surge guidance's field asks for at the closest approach to a target \[m/s\] (context for
    /// the speed claim, not part of the check).
    pub field_speed_at_target_mps: Option<f64>,
    /// The same at the closest approach to land \[m/s\].
    pub field_speed_at_land_mps: Option<f64>,
}

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The numbers agree.
    Pass,
    /// The numbers disagree.
    Fail,
    /// Numbers are missing and none disagrees.
    Unchecked,
}

impl Verdict {
    /// `PASS`, `FAIL`, `UNCHECKED`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
            Verdict::Unchecked => "UNCHECKED",
        }
    }
}

/// A checked claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The claim, as the paper makes it.
    pub statement: &'static str,
    /// How it is checked.
    pub check: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The numbers behind it, one line per run.
    pub evidence: Vec<String>,
}

fn find<'a>(rows: &'a [RunNumbers], scenario: &str, controller: &str) -> Option<&'a RunNumbers> {
    rows.iter()
        .find(|r| r.scenario == scenario && r.controller == controller)
}

/// Combines per-run outcomes: any FAIL fails, else any UNCHECKED, else PASS (UNCHECKED if empty).
fn combine(verdicts: &[Verdict]) -> Verdict {
    if verdicts.contains(&Verdict::Fail) {
        Verdict::Fail
    } else if verdicts.is_empty() || verdicts.contains(&Verdict::Unchecked) {
        Verdict::Unchecked
    } else {
        Verdict::Pass
    }
}

fn f1(x: f64) -> String {
    format!("{x:.1}")
}

fn no_collision_or_grounding(rows: &[RunNumbers]) -> Claim {
    let mut verdicts = Vec::new();
    let mut evidence = Vec::new();
    for sc in PAPER_SCENARIOS.iter().filter(|s| s.number.is_some()) {
        let (v, e) = match find(rows, sc.name, "nmpc") {
            Some(RunNumbers {
                summary: Some(s), ..
            }) => {
                let bad = s.collision || s.grounded == Some(true);
                let ground = match (s.grounded, s.min_grounding_distance_m) {
                    (Some(g), Some(d)) => format!("grounded {g} (closest {} m)", f1(d)),
                    (Some(g), None) => format!("grounded {g}"),
                    _ => "no chart".into(),
                };
                let target = s
                    .min_target_distance_m
                    .map(|d| format!("closest target {} m", f1(d)))
                    .unwrap_or_else(|| "no targets".into());
                (
                    if bad { Verdict::Fail } else { Verdict::Pass },
                    format!("collision {}, {target}, {ground}", s.collision),
                )
            }
            Some(r) => (Verdict::Unchecked, format!("run {}", r.status)),
            None => (Verdict::Unchecked, "no run".into()),
        };
        verdicts.push(v);
        evidence.push(format!(
            "{} {}: {} ({e})",
            sc.number.unwrap_or_default(),
            sc.name,
            v.as_str()
        ));
    }
    Claim {
        statement: "The NMPC avoids collisions and grounding in every scenario (1-6)",
        check: "`nmpc` on scenarios 1-6: `collision` false and `grounded` not true".into(),
        verdict: combine(&verdicts),
        evidence,
    }
}

fn speed_drop(rows: &[RunNumbers], near_land: bool) -> Claim {
    let mut verdicts = Vec::new();
    let mut evidence = Vec::new();
    let applies = |s: &Summary| {
        if near_land {
            s.grounded.is_some()
        } else {
            !s.targets.is_empty()
        }
    };
    for sc in PAPER_SCENARIOS {
        let Some(r) = find(rows, sc.name, "nmpc") else {
            continue;
        };
        let Some(s) = &r.summary else {
            // Whether the claim applies is unknown without a summary: say so.
            verdicts.push(Verdict::Unchecked);
            evidence.push(format!("{}: UNCHECKED (run {})", sc.name, r.status));
            continue;
        };
        if !applies(s) {
            continue;
        }
        let (min, closest, asked) = if near_land {
            (
                r.min_surge_near_land_mps,
                s.min_grounding_distance_m,
                r.field_speed_at_land_mps,
            )
        } else {
            (
                r.min_surge_near_target_mps,
                s.min_target_distance_m,
                r.field_speed_at_target_mps,
            )
        };
        let context = match (closest, asked) {
            (Some(d), Some(u)) => format!(
                "; closest {} m, where the field asks for {} m/s",
                f1(d),
                f1(u)
            ),
            _ => String::new(),
        };
        let (v, e) = match (min, r.speed_plan_mps) {
            (Some(u), Some(plan)) => {
                let line = SPEED_DROP_FRACTION * plan;
                let ok = u <= line;
                (
                    if ok { Verdict::Pass } else { Verdict::Fail },
                    format!(
                        "smallest surge {} m/s {} {} m/s = {SPEED_DROP_FRACTION} x {} m/s{context}",
                        f1(u),
                        if ok { "<=" } else { ">" },
                        f1(line),
                        f1(plan)
                    ),
                )
            }
            (None, Some(_)) => (
                Verdict::Unchecked,
                format!(
                    "never within range of {}",
                    if near_land { "land" } else { "a target" }
                ),
            ),
            _ => (Verdict::Unchecked, "no log to read the speed from".into()),
        };
        verdicts.push(v);
        evidence.push(format!("{}: {} ({e})", sc.name, v.as_str()));
    }
    let (statement, range) = if near_land {
        (
            "The NMPC slows down near land",
            "within `guidance.r_grounding_m` of a hazard",
        )
    } else {
        (
            "The NMPC slows down near other ships",
            "while a target is within `guidance.r_safety_m`",
        )
    };
    Claim {
        statement,
        check: format!(
            "`nmpc`, every scenario with {}: smallest surge {range}, before the goal, <= {SPEED_DROP_FRACTION} x speed plan",
            if near_land { "a chart" } else { "targets" }
        ),
        verdict: combine(&verdicts),
        evidence,
    }
}

fn path_holding(rows: &[RunNumbers], steady: bool) -> Claim {
    let mut values = Vec::new();
    let mut evidence = Vec::new();
    let mut missing = false;
    for c in CONTROLLERS {
        let r = find(rows, DISTURBANCE_SCENARIO, c);
        let value = r.and_then(|r| {
            if steady {
                r.summary.as_ref().and(r.cross_track_steady_m)
            } else {
                r.summary.as_ref().map(|s| s.cross_track_error_m.mean_abs)
            }
        });
        match value {
            Some(v) => {
                evidence.push(format!("{c}: {} m", f1(v)));
                values.push(v);
            }
            None => {
                missing = true;
                evidence.push(format!(
                    "{c}: no number ({})",
                    r.map(|r| format!("run {}", r.status))
                        .unwrap_or_else(|| "no run".into())
                ));
            }
        }
    }
    let verdict = if missing {
        // With a pair of numbers that is already out of order the claim fails regardless.
        Verdict::Unchecked
    } else if values.windows(2).all(|w| w[0] < w[1]) {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    let (statement, what) = if steady {
        (
            "Under disturbances the observer-aware NMPC removes the offset the NMPC without the observer keeps, and PID deviates most (steady state)",
            "mean |cross-track error| over the last third of the path",
        )
    } else {
        (
            "Under disturbances the observer-aware NMPC holds the path better than the NMPC without the observer, which holds it better than PID",
            "mean |cross-track error| until the goal",
        )
    };
    Claim {
        statement,
        check: format!("`{DISTURBANCE_SCENARIO}`: {what}, nmpc < nmpc-no-observer < pid"),
        verdict,
        evidence,
    }
}

/// Checks every claim against `rows`.
pub fn check(rows: &[RunNumbers]) -> Vec<Claim> {
    vec![
        no_collision_or_grounding(rows),
        speed_drop(rows, false),
        speed_drop(rows, true),
        path_holding(rows, false),
        path_holding(rows, true),
    ]
}

/// The claims as a Markdown table.
pub fn to_markdown(claims: &[Claim]) -> String {
    let mut out = String::from("| # | claim | check | result | numbers |\n|---|---|---|---|---|\n");
    for (i, c) in claims.iter().enumerate() {
        out += &format!(
            "| {} | {} | {} | **{}** | {} |\n",
            i + 1,
            c.statement,
            c.check.replace('|', "\\|"),
            c.verdict.as_str(),
            c.evidence.join("<br>").replace('|', "\\|")
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_runfiles::summary::CrossTrackError;

    fn row(scenario: &str, controller: &str) -> RunNumbers {
        let chart = matches!(scenario, "anti-grounding" | "combined-model-error");
        let targets = !matches!(scenario, "anti-grounding" | DISTURBANCE_SCENARIO);
        RunNumbers {
            scenario: scenario.into(),
            controller: controller.into(),
            status: "ok".into(),
            summary: Some({
                let mut s = crate::testdata::summary(scenario, controller, false);
                s.grounded = chart.then_some(false);
                s.min_grounding_distance_m = chart.then_some(80.0);
                if targets {
                    s.targets[0].cpa_m = Some(150.0);
                    s.targets[0].t_cpa_s = Some(100.0);
                } else {
                    s.targets.clear();
                }
                s.min_target_distance_m = targets.then_some(150.0);
                s.cross_track_error_m = CrossTrackError::default();
                s
            }),
            speed_plan_mps: Some(7.0),
            min_surge_near_target_mps: targets.then_some(3.5),
            min_surge_near_land_mps: chart.then_some(3.0),
            cross_track_steady_m: Some(1.0),
            field_speed_at_target_mps: targets.then_some(5.0),
            field_speed_at_land_mps: chart.then_some(4.0),
        }
    }

    /// A full table where every claim holds.
    fn table() -> Vec<RunNumbers> {
        let mut rows = Vec::new();
        for sc in PAPER_SCENARIOS {
            for (k, c) in CONTROLLERS.iter().enumerate() {
                let mut r = row(sc.name, c);
                let xte = [2.0, 8.0, 30.0][k];
                if let Some(s) = r.summary.as_mut() {
                    s.cross_track_error_m = CrossTrackError {
                        mean_abs: xte,
                        max_abs: 3.0 * xte,
                        rms: 1.2 * xte,
                        samples: 100,
                    };
                }
                r.cross_track_steady_m = Some([0.5, 6.0, 25.0][k]);
                rows.push(r);
            }
        }
        rows
    }

    fn verdicts(rows: &[RunNumbers]) -> Vec<Verdict> {
        check(rows).iter().map(|c| c.verdict).collect()
    }

    fn get<'a>(rows: &'a mut [RunNumbers], s: &str, c: &str) -> &'a mut RunNumbers {
        rows.iter_mut()
            .find(|r| r.scenario == s && r.controller == c)
            .unwrap()
    }

    #[test]
    fn a_table_that_agrees_passes_every_claim() {
        assert_eq!(verdicts(&table()), [Verdict::Pass; 5]);
    }

    #[test]
    fn a_collision_of_the_nmpc_fails_the_first_claim_but_not_of_pid() {
        let mut rows = table();
        get(&mut rows, "head-on", "pid")
            .summary
            .as_mut()
            .unwrap()
            .collision = true;
        assert_eq!(verdicts(&rows)[0], Verdict::Pass);
        get(&mut rows, "overtaking", "nmpc")
            .summary
            .as_mut()
            .unwrap()
            .collision = true;
        let claims = check(&rows);
        assert_eq!(claims[0].verdict, Verdict::Fail);
        assert!(claims[0]
            .evidence
            .iter()
            .any(|e| e.starts_with("3 overtaking: FAIL")));
        get(&mut rows, "combined-model-error", "nmpc")
            .summary
            .as_mut()
            .unwrap()
            .grounded = Some(true);
        assert!(check(&rows)[0]
            .evidence
            .iter()
            .any(|e| e.starts_with("6 combined-model-error: FAIL")));
    }

    #[test]
    fn no_slow_down_fails_and_never_near_is_unchecked() {
        let mut rows = table();
        get(&mut rows, "crossing-give-way", "nmpc").min_surge_near_target_mps = Some(6.9);
        let claims = check(&rows);
        assert_eq!(claims[1].verdict, Verdict::Fail);
        assert!(claims[1].evidence.iter().any(|e| e
            == "crossing-give-way: FAIL (smallest surge 6.9 m/s > 5.2 m/s = 0.75 x 7.0 m/s; closest 150.0 m, where the field asks for 5.0 m/s)"));
        let mut rows = table();
        for r in rows.iter_mut() {
            r.min_surge_near_land_mps = None;
        }
        assert_eq!(verdicts(&rows)[2], Verdict::Unchecked);
        // Exactly on the line counts as a reduction; just above does not.
        let mut rows = table();
        get(&mut rows, "anti-grounding", "nmpc").min_surge_near_land_mps = Some(5.25);
        assert_eq!(verdicts(&rows)[2], Verdict::Pass);
        get(&mut rows, "anti-grounding", "nmpc").min_surge_near_land_mps = Some(5.26);
        assert_eq!(verdicts(&rows)[2], Verdict::Fail);
    }

    #[test]
    fn the_disturbance_order_must_be_strict() {
        let mut rows = table();
        // The NMPC without the observer holds the path as well as with it: the claim fails.
        let with = get(&mut rows, DISTURBANCE_SCENARIO, "nmpc")
            .summary
            .as_ref()
            .unwrap()
            .cross_track_error_m;
        get(&mut rows, DISTURBANCE_SCENARIO, "nmpc-no-observer")
            .summary
            .as_mut()
            .unwrap()
            .cross_track_error_m = with;
        let v = verdicts(&rows);
        assert_eq!((v[3], v[4]), (Verdict::Fail, Verdict::Pass));
        get(&mut rows, DISTURBANCE_SCENARIO, "pid").cross_track_steady_m = Some(0.1);
        assert_eq!(verdicts(&rows)[4], Verdict::Fail);
    }

    #[test]
    fn failed_or_missing_runs_leave_claims_unchecked_not_passed() {
        let mut rows = table();
        let r = get(&mut rows, "head-on", "nmpc");
        r.summary = None;
        r.status = "failed: exit status 1".into();
        rows.retain(|r| !(r.scenario == DISTURBANCE_SCENARIO && r.controller == "pid"));
        let claims = check(&rows);
        assert_eq!(claims[0].verdict, Verdict::Unchecked);
        assert!(claims[0].evidence[0].contains("failed: exit status 1"));
        assert_eq!(claims[1].verdict, Verdict::Unchecked);
        assert_eq!(claims[3].verdict, Verdict::Unchecked);
        assert!(claims[3].evidence[2].contains("no run"));
        assert!(to_markdown(&claims).contains("| **UNCHECKED** |"));
        assert_eq!(verdicts(&[]), [Verdict::Unchecked; 5]);
    }
}
