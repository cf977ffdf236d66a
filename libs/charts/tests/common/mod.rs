//! Shared helpers of the real-data tests.
#![allow(dead_code)] // each test file uses some of these

use std::path::PathBuf;

/// `shared/data/charts/<name>` beside the checkout, under the one missing-data rule
/// (`fairway_testdata::shared_data`). A chart that is there must load.
pub fn chart_path(name: &str) -> Option<PathBuf> {
    fairway_testdata::shared_data(&format!("charts/{name}"))
}

/// A deterministic cloud of `n` points in a box, `[north_m, east_m]`.
pub fn cloud(n: usize, min: [f64; 2], max: [f64; 2], seed: u64) -> Vec<[f64; 2]> {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            [
                min[0] + next() * (max[0] - min[0]),
                min[1] + next() * (max[1] - min[1]),
            ]
        })
        .collect()
}

/// A point inside rings filled even-odd: the middle of the widest inside stretch of the
/// horizontal line through the middle of their box (several heights tried).
#[allow(dead_code)]
pub fn interior_point(rings: &[fairway_charts::Ring]) -> Option<[f64; 2]> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in rings {
        for p in &r.points {
            lo = lo.min(p[0]);
            hi = hi.max(p[0]);
        }
    }
    let mut best: Option<(f64, [f64; 2])> = None;
    for frac in [0.5, 0.3, 0.7, 0.2, 0.8, 0.4, 0.6] {
        let n = lo + frac * (hi - lo);
        let mut xs = Vec::new();
        for r in rings {
            let k = r.points.len();
            for i in 0..k {
                let (a, b) = (r.points[i], r.points[(i + 1) % k]);
                if (a[0] > n) != (b[0] > n) {
                    xs.push(a[1] + (n - a[0]) * (b[1] - a[1]) / (b[0] - a[0]));
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        for w in xs.chunks_exact(2) {
            let width = w[1] - w[0];
            if best.is_none_or(|(bw, _)| width > bw) {
                best = Some((width, [n, 0.5 * (w[0] + w[1])]));
            }
        }
    }
    best.map(|(_, p)| p)
}
