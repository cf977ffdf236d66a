//! The plant's target sensors: a radar and an AIS receiver on the own ship (method.md section 7,
//! colav-simulator's values).
//!
//! - **Radar** ([`RadarModel`]): one scan every `1 / rate_hz` (scan k at exactly
//!   `k / rate_hz`, on the first plant tick at or after it). Every target within `range_m` of
//!   the own ship gives a plot with probability `detection_probability`; a plot is the target's
//!   true position relative to the own ship, added to the own ship's *measured* position (the
//!   radar sees relative positions; the boat places them with its own navigation), plus white
//!   noise of `position_std_m` per axis. No clutter, no merged plots.
//! - **AIS** ([`AisModel`]): every target is a class A transponder whose report interval
//!   follows its speed over ground: 10 s at up to 14 kn, 6 s up to 23 kn, 2 s above. Each
//!   target's first report comes at a fraction of its interval fixed by its id (the golden-ratio
//!   sequence of the id), so targets report on staggered, reproducible phases. A report from
//!   within `range_m` is received with noise `noise = [var_n, var_e, var_vn, var_ve]` added to
//!   the true position and velocity over ground; SOG and COG are those of the noisy velocity,
//!   the heading is the true one, the MMSI is the target's scenario id.
//!
//! Both draw from their own seeded generators and read no clock: the same scenario gives the
//! same scans and reports in every run. A sample is produced only on a tick where a scan or at
//! least one report happens.

use crate::TargetSim;
use fairway_scenario::convert;
use fairway_scenario::sensors::{AisConfig, RadarConfig};
use fairway_types::{
    AisClass, AisReport, AisReports, RadarDetection, RadarScan, MAX_AIS_REPORTS,
    MAX_RADAR_DETECTIONS,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// One knot \[m/s\].
const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// The class A reporting interval for a ship under way at `sog_mps` \[s\] (ITU-R M.1371,
/// without the faster rates while turning).
pub fn class_a_interval_s(sog_mps: f64) -> f64 {
    let kn = sog_mps / KNOT_MPS;
    if kn <= 14.0 {
        10.0
    } else if kn <= 23.0 {
        6.0
    } else {
        2.0
    }
}

/// A normal distribution of standard deviation `sd` (validation keeps `sd` finite and >= 0).
fn normal(sd: f64) -> Normal<f64> {
    Normal::new(0.0, sd).unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("sd 0 is valid"))
}

/// The radar model.
#[derive(Debug, Clone)]
pub struct RadarModel {
    cfg: RadarConfig,
    rng: StdRng,
    noise: Normal<f64>,
    scans: u64,
}

impl RadarModel {
    /// A radar with the settings of `[radar]`.
    pub fn new(cfg: &RadarConfig) -> Self {
        Self {
            cfg: *cfg,
            rng: StdRng::seed_from_u64(cfg.seed),
            noise: normal(cfg.position_std_m),
            scans: 0,
        }
    }

    fn next_scan_ns(&self) -> u64 {
        (self.scans as f64 / self.cfg.rate_hz * 1e9).round() as u64
    }

    /// The scan of the tick at `t_ns`, if one is due. `own_true` and `own_measured` are the own
    /// ship's true and measured positions `[north_m, east_m]`.
    pub fn sense(
        &mut self,
        t_ns: u64,
        own_true: [f64; 2],
        own_measured: [f64; 2],
        targets: &[TargetSim],
    ) -> Option<RadarScan> {
        if t_ns < self.next_scan_ns() {
            return None;
        }
        while self.next_scan_ns() <= t_ns {
            self.scans += 1;
        }
        let mut scan = RadarScan {
            own_north_m: own_measured[0],
            own_east_m: own_measured[1],
            range_max_m: self.cfg.range_m,
            position_var_m2: self.cfg.position_std_m * self.cfg.position_std_m,
            ..Default::default()
        };
        for t in targets {
            let rel = [t.state.north_m - own_true[0], t.state.east_m - own_true[1]];
            if rel[0].hypot(rel[1]) > self.cfg.range_m {
                continue;
            }
            // Always draw, so a change of the probability does not shift the noise stream.
            let detected = self.rng.gen::<f64>() < self.cfg.detection_probability;
            let dn = self.noise.sample(&mut self.rng);
            let de = self.noise.sample(&mut self.rng);
            if !detected || scan.count as usize >= MAX_RADAR_DETECTIONS {
                continue;
            }
            scan.detections[scan.count as usize] = RadarDetection {
                north_m: own_measured[0] + rel[0] + dn,
                east_m: own_measured[1] + rel[1] + de,
            };
            scan.count += 1;
        }
        Some(scan)
    }
}

/// The AIS model.
#[derive(Debug, Clone)]
pub struct AisModel {
    cfg: AisConfig,
    rng: StdRng,
    noise: [Normal<f64>; 4],
    /// Next report time of each target \[ns\], in the order of the targets.
    next_ns: Vec<u64>,
}

impl AisModel {
    /// An AIS receiver with the settings of `[ais]` for `targets` (their order is kept).
    pub fn new(cfg: &AisConfig, targets: &[TargetSim]) -> Self {
        let next_ns = targets
            .iter()
            .map(|t| {
                // Golden-ratio sequence of the id: well spread phases in [0, 1).
                let phase = (f64::from(t.id) * 0.618_033_988_749_895).fract();
                let sog = convert::sample_from_state(&t.state).speed_over_ground_mps;
                (phase * class_a_interval_s(sog) * 1e9).round() as u64
            })
            .collect();
        Self {
            cfg: *cfg,
            rng: StdRng::seed_from_u64(cfg.seed),
            noise: cfg.noise.map(|v| normal(v.max(0.0).sqrt())),
            next_ns,
        }
    }

    /// The reports received at the tick at `t_ns`, if any. `own_true` is the own ship's true
    /// position.
    pub fn sense(
        &mut self,
        t_ns: u64,
        own_true: [f64; 2],
        targets: &[TargetSim],
    ) -> Option<AisReports> {
        let mut out = AisReports::default();
        for (t, next) in targets.iter().zip(self.next_ns.iter_mut()) {
            if t_ns < *next {
                continue;
            }
            let s = convert::sample_from_state(&t.state);
            *next = t_ns + (class_a_interval_s(s.speed_over_ground_mps) * 1e9).round() as u64;
            let range = (s.north_m - own_true[0]).hypot(s.east_m - own_true[1]);
            if range > self.cfg.range_m || out.count as usize >= MAX_AIS_REPORTS {
                continue;
            }
            let d: [f64; 4] = std::array::from_fn(|i| self.noise[i].sample(&mut self.rng));
            let vn = s.speed_over_ground_mps * s.course_rad.cos() + d[2];
            let ve = s.speed_over_ground_mps * s.course_rad.sin() + d[3];
            out.reports[out.count as usize] = AisReport {
                mmsi: t.id,
                class: AisClass::A as u32,
                position_time_ns: t_ns,
                north_m: s.north_m + d[0],
                east_m: s.east_m + d[1],
                sog_mps: vn.hypot(ve),
                cog_rad: ve.atan2(vn),
                heading_rad: s.heading_rad,
                length_m: t.length_m,
            };
            out.count += 1;
        }
        (out.count > 0).then_some(out)
    }
}

/// Radar and AIS, each present when enabled.
#[derive(Debug, Clone)]
pub struct TargetSensors {
    /// The radar, when `[radar] enabled`.
    pub radar: Option<RadarModel>,
    /// The AIS receiver, when `[ais] enabled`.
    pub ais: Option<AisModel>,
}

/// What the sensors produced at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SensorOutputs {
    /// A radar scan, on scan ticks.
    pub radar: Option<RadarScan>,
    /// AIS reports, on ticks where at least one was received.
    pub ais: Option<AisReports>,
}

impl TargetSensors {
    /// The sensors of `radar` and `ais` for `targets`.
    pub fn new(radar: &RadarConfig, ais: &AisConfig, targets: &[TargetSim]) -> Self {
        Self {
            radar: radar.enabled.then(|| RadarModel::new(radar)),
            ais: ais.enabled.then(|| AisModel::new(ais, targets)),
        }
    }

    /// Everything sensed at the tick at `t_ns`.
    pub fn sense(
        &mut self,
        t_ns: u64,
        own_true: [f64; 2],
        own_measured: [f64; 2],
        targets: &[TargetSim],
    ) -> SensorOutputs {
        SensorOutputs {
            radar: self
                .radar
                .as_mut()
                .and_then(|r| r.sense(t_ns, own_true, own_measured, targets)),
            ais: self
                .ais
                .as_mut()
                .and_then(|a| a.sense(t_ns, own_true, targets)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_model::dynamics::VesselState;

    fn target(id: u32, north_m: f64, east_m: f64, speed: f64) -> TargetSim {
        let s: fairway_scenario::Scenario = fairway_scenario::Scenario::parse(
            &format!("name='t'\nduration_s=1.0\n[own_ship]\nstart={{north_m=0.0,east_m=0.0}}\nwaypoints=[{{north_m=10.0,east_m=0.0}}]\nspeed_mps=1.0\n[[targets]]\nid={id}\nstart={{north_m={north_m},east_m={east_m},heading_deg=90.0,surge_mps={speed}}}\nspeed_mps={speed}\n"),
            std::path::Path::new("t.toml"),
        )
        .unwrap();
        let (state, los) = convert::target(&s, &s.targets[0]).unwrap();
        TargetSim {
            id,
            length_m: 8.45,
            state: VesselState { ..state },
            los,
            pid: fairway_model::pid::FlshController::new(convert::flsh_gains(&s.controller.pid)),
        }
    }

    #[test]
    fn class_a_intervals_follow_speed() {
        assert_eq!(class_a_interval_s(7.0), 10.0); // 13.6 kn
        assert_eq!(class_a_interval_s(10.0), 6.0); // 19.4 kn
        assert_eq!(class_a_interval_s(13.0), 2.0); // 25.3 kn
    }

    #[test]
    fn radar_scans_at_its_rate_sees_only_within_range_with_the_configured_noise() {
        let cfg = RadarConfig::default();
        let near = target(1, 1000.0, 0.0, 0.0);
        let far = target(2, 2500.0, 0.0, 0.0);
        let mut radar = RadarModel::new(&cfg);
        let mut scans = Vec::new();
        let dt_ns = 20_000_000; // 50 Hz
        for k in 0..(2000 * 50) as u64 {
            if let Some(s) =
                radar.sense(k * dt_ns, [0.0; 2], [0.0; 2], &[near.clone(), far.clone()])
            {
                scans.push((k * dt_ns, s));
            }
        }
        assert_eq!(scans.len(), 2000, "one scan per second");
        assert_eq!(scans[1].0, 1_000_000_000);
        assert!(
            scans.iter().all(|(_, s)| s.count == 1),
            "the far target is out of range"
        );
        let errs: Vec<[f64; 2]> = scans
            .iter()
            .map(|(_, s)| [s.detections[0].north_m - 1000.0, s.detections[0].east_m])
            .collect();
        let var = |i: usize| errs.iter().map(|e| e[i] * e[i]).sum::<f64>() / errs.len() as f64;
        // 2000 samples: the sample variance is within about 3 % (1 sigma) of 25.
        for i in 0..2 {
            assert!((var(i) - 25.0).abs() < 3.0, "axis {i}: {}", var(i));
        }
    }

    #[test]
    fn missed_detections_happen_at_the_configured_rate() {
        let cfg = RadarConfig {
            detection_probability: 0.7,
            ..Default::default()
        };
        let t = target(1, 500.0, 0.0, 0.0);
        let mut radar = RadarModel::new(&cfg);
        let hits: u32 = (0..1000u64)
            .filter_map(|k| {
                radar.sense(
                    k * 1_000_000_000,
                    [0.0; 2],
                    [0.0; 2],
                    std::slice::from_ref(&t),
                )
            })
            .map(|s| s.count)
            .sum();
        assert!((640..=760).contains(&hits), "{hits} of 1000");
    }

    #[test]
    fn ais_reports_every_ten_seconds_on_staggered_phases_within_range() {
        let cfg = AisConfig::default();
        let ts = [
            target(1, 1000.0, 0.0, 7.0),
            target(2, 1000.0, 500.0, 7.0),
            target(3, 9000.0, 0.0, 7.0),
        ];
        let mut ais = AisModel::new(&cfg, &ts);
        let mut times: Vec<Vec<u64>> = vec![Vec::new(); 3];
        for k in 0..(60 * 50) as u64 {
            let t_ns = k * 20_000_000;
            if let Some(r) = ais.sense(t_ns, [0.0; 2], &ts) {
                for rep in r.valid() {
                    times[rep.mmsi as usize - 1].push(t_ns);
                    assert!((rep.sog_mps - 7.0).abs() < 1.5, "{rep:?}");
                    assert_eq!(rep.class, AisClass::A as u32);
                }
            }
        }
        assert_eq!(times[0].len(), 6, "{times:?}");
        assert!(times[0].windows(2).all(|w| w[1] - w[0] == 10_000_000_000));
        assert_ne!(times[0][0], times[1][0], "phases are staggered");
        assert!(times[2].is_empty(), "out of range");
    }

    #[test]
    fn same_seed_same_reports() {
        let ts = [target(1, 1000.0, 0.0, 7.0)];
        let run = || {
            let mut s = TargetSensors::new(&RadarConfig::default(), &AisConfig::default(), &ts);
            (0..600u64)
                .map(|k| s.sense(k * 100_000_000, [0.0; 2], [0.0; 2], &ts))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(), run());
    }
}
