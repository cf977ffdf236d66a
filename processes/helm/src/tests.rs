//! The helm's rule with time passed in: takeover, recovery, rejection and the minimum-risk
//! condition, each at the simulated time the figures require.

use super::*;
use fairway_model::mrc::MrcParams;
use fairway_model::pid::FlshGains;

const MS: u64 = 1_000_000;
const S: u64 = 1_000 * MS;

fn policy(nmpc_configured: bool) -> HelmPolicy {
    HelmPolicy {
        nmpc_configured,
        nmpc_deadline_ns: S,
        baseline_deadline_ns: S / 2,
        failures_to_fallback: 3,
        successes_to_recover: 2,
        decision_period_ns: 100 * MS,
    }
}

fn helm(nmpc_configured: bool) -> Helm {
    Helm::new(
        policy(nmpc_configured),
        MinimumRisk::new(MrcParams::default(), FlshGains::default()),
    )
}

fn header(epoch: u64, seq: u64, t_ns: u64) -> SampleHeader {
    SampleHeader {
        seq,
        epoch,
        sim_time_ns: t_ns,
        ..Default::default()
    }
}

fn cmd(source: ControllerKind, status: u32, heading: f64) -> ControlCommand {
    ControlCommand {
        tau_surge_n: 1000.0,
        tau_yaw_nm: 10.0,
        heading_ref_rad: heading,
        surge_ref_mps: 7.0,
        source: source as u32,
        status,
        ..Default::default()
    }
}

/// A closed world: the NMPC proposes every 0.5 s (solution or failure as `nmpc` says), the
/// baseline every 0.1 s, the helm runs every 20 ms. Returns (time, source, forwarded source).
struct World {
    helm: Helm,
    nmpc_seq: u64,
    nmpc_epoch: u64,
    base_seq: u64,
    log: Vec<(u64, HelmSource, Option<u32>)>,
}

impl World {
    fn new(nmpc_configured: bool) -> Self {
        Self {
            helm: helm(nmpc_configured),
            nmpc_seq: 0,
            nmpc_epoch: 1,
            base_seq: 0,
            log: Vec::new(),
        }
    }

    /// Runs from `from_ns` to `to_ns`; `nmpc(t)` gives `None` (silent), or `Some(status)`.
    fn run(&mut self, from_ns: u64, to_ns: u64, nmpc: impl Fn(u64) -> Option<u32>) {
        let state = VesselStateSample {
            surge_mps: 7.0,
            ..Default::default()
        };
        let mut t = from_ns;
        while t < to_ns {
            if t % (500 * MS) == 20 * MS {
                if let Some(status) = nmpc(t) {
                    let h = header(self.nmpc_epoch, self.nmpc_seq, t);
                    self.nmpc_seq += 1;
                    let _ = self
                        .helm
                        .offer_nmpc(&h, &cmd(ControllerKind::Nmpc, status, 0.1));
                }
            }
            if t.is_multiple_of(100 * MS) {
                let h = header(7, self.base_seq, t);
                self.base_seq += 1;
                let _ = self
                    .helm
                    .offer_baseline(&h, &cmd(ControllerKind::Pid, 0, 0.2));
            }
            let out = self.helm.step(t, Some(&state));
            self.log
                .push((t, self.helm.source(), out.command.map(|(c, _)| c.source)));
            t += 20 * MS;
        }
    }

    fn first_time_of(&self, after_ns: u64, source: HelmSource) -> Option<u64> {
        self.log
            .iter()
            .find(|(t, s, _)| *t >= after_ns && *s == source)
            .map(|(t, _, _)| *t)
    }
}

#[test]
fn a_healthy_nmpc_is_in_charge_and_each_proposal_is_forwarded_once() {
    let mut w = World::new(true);
    w.run(0, 10 * S, |_| Some(NMPC_STATUS_SOLUTION));
    // In charge from its first proposal on.
    assert_eq!(w.first_time_of(0, HelmSource::Nmpc), Some(20 * MS));
    assert!(w.log[1..].iter().all(|(_, s, _)| *s == HelmSource::Nmpc));
    // At t = 0 only the baseline has spoken: it drives until the NMPC's first proposal.
    let forwarded: Vec<_> = w.log.iter().filter_map(|(_, _, c)| *c).collect();
    assert_eq!(forwarded[0], ControllerKind::Pid as u32);
    assert_eq!(forwarded.len(), 21, "then one command per NMPC proposal");
    assert!(forwarded[1..]
        .iter()
        .all(|s| *s == ControllerKind::Nmpc as u32));
    assert_eq!(w.helm.reason(), HelmReason::NmpcHealthy);
}

#[test]
fn a_silent_nmpc_hands_over_within_1_5_s_and_takes_back_after_two_valid_solves() {
    let mut w = World::new(true);
    // Proposals at 0.02, 0.52, ..., the last one at 5.02 s; killed at 5.1 s, back at 8.0 s.
    let fault_ns = 5_100 * MS;
    let resume_ns = 8 * S;
    w.run(0, 15 * S, |t| {
        (t < fault_ns || t >= resume_ns).then_some(NMPC_STATUS_SOLUTION)
    });
    let takeover = w.first_time_of(fault_ns, HelmSource::Baseline).unwrap();
    assert!(
        takeover - fault_ns <= 1_500 * MS,
        "baseline after {} ms",
        (takeover - fault_ns) / MS
    );
    // The baseline's newest proposal is forwarded at once on the switch.
    let (_, _, c) = w.log.iter().find(|(t, _, _)| *t == takeover).unwrap();
    assert_eq!(*c, Some(ControllerKind::Pid as u32));
    // Back after two valid solves: the first at 8.02 s is not enough, the second at 8.52 s is.
    let back = w.first_time_of(resume_ns, HelmSource::Nmpc).unwrap();
    assert_eq!(back, 8_520 * MS);
    assert!(w
        .log
        .iter()
        .filter(|(t, _, _)| *t > back)
        .all(|(_, s, _)| *s == HelmSource::Nmpc));
}

#[test]
fn three_failed_solves_hand_over_and_two_valid_ones_take_back() {
    let mut w = World::new(true);
    // Solves at 0.02 + 0.5 k; those at 2.02, 2.52 and 3.02 s fail.
    let fails = |t: u64| (2 * S..3_100 * MS).contains(&t);
    w.run(0, 8 * S, |t| {
        Some(if fails(t) { 1 } else { NMPC_STATUS_SOLUTION })
    });
    // Two failures are not enough: the NMPC's shifted plan is still forwarded.
    assert_eq!(
        w.first_time_of(20 * MS, HelmSource::Baseline),
        Some(3_020 * MS)
    );
    assert_eq!(
        w.first_time_of(3_020 * MS, HelmSource::Nmpc),
        Some(4_020 * MS)
    );
}

#[test]
fn invalid_proposals_are_refused_counted_and_never_forwarded() {
    let mut h = helm(true);
    let bad = ControlCommand {
        tau_yaw_nm: f64::NAN,
        ..cmd(ControllerKind::Nmpc, 0, 0.0)
    };
    assert_eq!(
        h.offer_nmpc(&header(1, 0, 0), &bad),
        Err(Refused::Invalid("tau_yaw_nm"))
    );
    let huge = ControlCommand {
        heading_ref_rad: 1e300,
        ..cmd(ControllerKind::Pid, 0, 0.0)
    };
    assert!(h.offer_baseline(&header(2, 0, 0), &huge).is_err());
    assert_eq!(h.rejected_total(), 2);
    let out = h.step(0, None);
    assert_eq!(out.command, None);
    assert_eq!(h.source(), HelmSource::Mrc);
    // A duplicate is refused without being counted.
    let ok = cmd(ControllerKind::Pid, 0, 0.0);
    assert!(h.offer_baseline(&header(2, 1, 0), &ok).is_ok());
    assert_eq!(
        h.offer_baseline(&header(2, 1, 0), &ok),
        Err(Refused::Duplicate)
    );
    assert_eq!(h.rejected_total(), 2);
}

#[test]
fn with_nothing_valid_the_minimum_risk_command_holds_the_last_good_heading() {
    let mut h = helm(true);
    let state = VesselStateSample {
        surge_mps: 7.0,
        heading_rad: 0.5,
        ..Default::default()
    };
    h.offer_baseline(&header(2, 0, 0), &cmd(ControllerKind::Pid, 0, 0.3))
        .unwrap();
    let out = h.step(0, Some(&state));
    assert_eq!(
        out.command.map(|(c, _)| c.source),
        Some(ControllerKind::Pid as u32)
    );
    // The baseline goes silent: stale after 0.5 s, but the plant holds its command until the
    // minimum-risk condition begins, after 1.0 s without a valid command.
    let mut mrc_at = None;
    for k in 1..100 {
        let t = k * 20 * MS;
        let out = h.step(t, Some(&state));
        if let Some((c, from)) = out.command {
            assert_eq!(c.source, ControllerKind::Mrc as u32);
            assert_eq!((c.heading_ref_rad, c.surge_ref_mps), (0.3, 2.0));
            assert!(from.is_none(), "stamped with the state");
            mrc_at.get_or_insert(t);
        }
        if t > 500 * MS {
            assert_eq!(h.source(), HelmSource::Mrc);
        }
    }
    assert_eq!(mrc_at, Some(1_020 * MS));
    let d = h.step(2 * S, Some(&state)).decision;
    assert!(d.is_none_or(|d| d.source == HelmSource::Mrc as u32 && d.since_valid_ns == 2 * S));
}

#[test]
fn without_an_nmpc_the_baseline_is_the_controller() {
    let mut w = World::new(false);
    w.run(0, 3 * S, |_| Some(NMPC_STATUS_SOLUTION));
    assert!(w.log.iter().all(|(_, s, _)| *s == HelmSource::Baseline));
    assert_eq!(w.helm.reason(), HelmReason::BaselineConfigured);
}

#[test]
fn decisions_come_at_the_configured_rate_and_on_every_change() {
    let mut h = helm(true);
    let times: Vec<u64> = (0..50u64)
        .map(|k| k * 20 * MS)
        .filter(|t| h.step(*t, None).decision.is_some())
        .collect();
    assert_eq!(times, (0..10u64).map(|k| k * 100 * MS).collect::<Vec<_>>());
}
