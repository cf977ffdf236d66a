//! The `tracking` block of `summary.json`: the tracker's output against the true targets.
//!
//! Every confirmed or coasting track of every published list is paired with a true target: the
//! one whose scenario id is the track's MMSI when AIS identified it, else the nearest one at the
//! list's time. A pair farther apart than [`FALSE_TRACK_M`] counts as a false track and stays out
//! of the error statistics. Truth velocities are finite differences of the true positions
//! (the plant's targets report heading, not course). The p95 is nearest rank
//! ([`fairway_runfiles::stats`]).

use crate::run_data::{TargetSample, TargetTrack};
use fairway_runfiles::stats::{nearest_rank, sorted_finite};
use fairway_runfiles::summary::{TargetTracking, TrackingSummary};
use fairway_types::{TrackList, TrackStatus};

/// A track farther than this from every true target is a false track \[m\].
pub const FALSE_TRACK_M: f64 = 100.0;

/// True position and velocity of `target` at `t_s`, interpolated between samples.
fn truth_at(target: &TargetTrack, t_s: f64) -> Option<([f64; 2], [f64; 2])> {
    let s: &[TargetSample] = &target.samples;
    if s.len() < 2 || t_s < s[0].t_s || t_s > s[s.len() - 1].t_s {
        return None;
    }
    let i = s.partition_point(|x| x.t_s <= t_s).clamp(1, s.len() - 1);
    let (a, b) = (&s[i - 1], &s[i]);
    let dt = b.t_s - a.t_s;
    if dt <= 0.0 {
        return None;
    }
    let w = (t_s - a.t_s) / dt;
    let position = [
        a.north_m + w * (b.north_m - a.north_m),
        a.east_m + w * (b.east_m - a.east_m),
    ];
    let velocity = [(b.north_m - a.north_m) / dt, (b.east_m - a.east_m) / dt];
    Some((position, velocity))
}

fn rms(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
}

/// The `tracking` block, or `None` when no track list was received.
pub fn tracking_summary(
    lists: &[(u64, TrackList)],
    targets: &[TargetTrack],
) -> Option<TrackingSummary> {
    if lists.is_empty() {
        return None;
    }
    let mut position_errors = Vec::new();
    let mut velocity_errors = Vec::new();
    let mut per_target: Vec<(Option<f64>, Vec<f64>)> = vec![(None, Vec::new()); targets.len()];
    let mut false_track_samples = 0;
    let mut max_tracks = 0;
    for (t_ns, list) in lists {
        let t_s = *t_ns as f64 * 1e-9;
        let usable: Vec<_> = list
            .valid()
            .iter()
            .filter(|k| {
                k.status == TrackStatus::Confirmed as u32
                    || k.status == TrackStatus::Coasting as u32
            })
            .collect();
        max_tracks = max_tracks.max(usable.len());
        for k in usable {
            let truths: Vec<(usize, [f64; 2], [f64; 2])> = targets
                .iter()
                .enumerate()
                .filter_map(|(i, t)| truth_at(t, t_s).map(|(p, v)| (i, p, v)))
                .collect();
            let dist = |p: &[f64; 2]| (k.north_m - p[0]).hypot(k.east_m - p[1]);
            let by_mmsi = (k.mmsi != 0)
                .then(|| truths.iter().find(|(i, _, _)| targets[*i].id == k.mmsi))
                .flatten();
            let paired = by_mmsi.or_else(|| {
                truths
                    .iter()
                    .min_by(|a, b| dist(&a.1).total_cmp(&dist(&b.1)))
            });
            let Some(&(i, p, v)) = paired else {
                false_track_samples += 1;
                continue;
            };
            let e = dist(&p);
            if e > FALSE_TRACK_M {
                false_track_samples += 1;
                continue;
            }
            position_errors.push(e);
            velocity_errors.push((k.vel_north_mps - v[0]).hypot(k.vel_east_mps - v[1]));
            per_target[i].0.get_or_insert(t_s);
            per_target[i].1.push(e);
        }
    }
    let p95 = nearest_rank(&sorted_finite(position_errors.iter().copied()), 0.95);
    Some(TrackingSummary {
        lists: lists.len(),
        max_tracks,
        position_rmse_m: rms(&position_errors),
        position_p95_m: p95,
        velocity_rmse_mps: rms(&velocity_errors),
        false_track_samples,
        overflow_total: lists.last().map_or(0, |(_, l)| l.overflow_total),
        targets: targets
            .iter()
            .zip(per_target)
            .map(|(t, (first, errors))| TargetTracking {
                id: t.id,
                first_confirmed_s: first,
                position_rmse_m: rms(&errors),
                samples: errors.len(),
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_types::Track;

    fn target(id: u32, east_speed_mps: f64) -> TargetTrack {
        TargetTrack {
            id,
            length_m: 10.0,
            samples: (0..=100)
                .map(|i| TargetSample {
                    t_s: i as f64,
                    north_m: 1000.0 * id as f64,
                    east_m: east_speed_mps * i as f64,
                    heading_rad: std::f64::consts::FRAC_PI_2,
                    speed_mps: east_speed_mps,
                })
                .collect(),
            waypoints: Vec::new(),
        }
    }

    fn list(tracks: &[Track]) -> TrackList {
        let mut l = TrackList::default();
        for (i, t) in tracks.iter().enumerate() {
            l.tracks[i] = *t;
        }
        l.count = tracks.len() as u32;
        l
    }

    fn track(mmsi: u32, north_m: f64, east_m: f64, status: TrackStatus) -> Track {
        Track {
            mmsi,
            north_m,
            east_m,
            vel_east_mps: 5.0,
            status: status as u32,
            ..Default::default()
        }
    }

    #[test]
    fn errors_pair_tracks_with_their_targets_and_count_false_tracks() {
        let targets = [target(1, 5.0), target(2, 5.0)];
        // At 10 s the targets are at (1000, 50) and (2000, 50).
        let lists = [(
            10_000_000_000,
            list(&[
                track(0, 1003.0, 54.0, TrackStatus::Confirmed), // 5 m off target 1
                track(2, 2000.0, 50.0, TrackStatus::Coasting),  // exact, by MMSI
                track(0, 5000.0, 50.0, TrackStatus::Confirmed), // nowhere near: false
                track(0, 1000.0, 50.0, TrackStatus::Tentative), // ignored
            ]),
        )];
        let s = tracking_summary(&lists, &targets).unwrap();
        assert_eq!(s.max_tracks, 3);
        assert_eq!(s.false_track_samples, 1);
        assert!((s.position_rmse_m.unwrap() - (12.5f64).sqrt()).abs() < 1e-9);
        assert!(s.velocity_rmse_mps.unwrap() < 1e-9);
        assert_eq!(s.targets[0].first_confirmed_s, Some(10.0));
        assert_eq!(s.targets[1].samples, 1);
        assert!(tracking_summary(&[], &targets).is_none());
    }

    #[test]
    fn an_mmsi_pairs_with_its_own_target_even_when_another_is_nearer() {
        let targets = [target(1, 5.0), target(2, 5.0)];
        // Nearest to target 1, but AIS says it is target 2: a 1000 m error, a false track.
        let lists = [(
            10_000_000_000,
            list(&[track(2, 1000.0, 50.0, TrackStatus::Confirmed)]),
        )];
        let s = tracking_summary(&lists, &targets).unwrap();
        assert_eq!(s.false_track_samples, 1);
        assert_eq!(s.targets[0].samples + s.targets[1].samples, 0);
    }
}
