//! Chart lookup: the closest grounding points of distinct hazards around the own ship.
//!
//! [`Hazards::k_closest_within`] returns the closest point of each nearby boundary *segment*;
//! a coastline gives many of those, a few metres apart, all of one hazard. The wire promises
//! points of distinct hazards ([`GroundingPoints`]), so [`GroundingLookup`] indexes which
//! hazard every boundary piece belongs to, takes the candidates nearest first, and keeps the
//! first point of each hazard: the closest point of each of the `k` closest hazards within the
//! radius. A hazard is one *ring* of a hazard area (an islet, a shoal, a stretch of coast), one
//! hazard line or one hazard point: not a whole area, since a chart's shallow water is often
//! one area whose rings are every shore in sight (seacharts' `seabed0m` minus `seabed5m`).
//! `inside_hazard` is [`Hazards::contains`] at the own ship's position.
//!
//! The candidate search is bounded ([`CANDIDATES`] nearest segments): when one long hazard owns
//! every one of them, fewer than `k` points are reported, never a wrong one.

use fairway_charts::Hazards;
use fairway_types::{GroundingPoint, GroundingPoints, MAX_GROUNDING_POINTS};
use rstar::{PointDistance, RTree, RTreeObject, AABB};

/// Nearest boundary segments examined per query.
pub const CANDIDATES: usize = 64;

/// A hazard element with the index of its hazard: the rings of all areas, then the lines,
/// then the points.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Owned {
    a: [f64; 2],
    b: [f64; 2],
    hazard: u32,
}

impl RTreeObject for Owned {
    type Envelope = AABB<[f64; 2]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a, self.b)
    }
}

fn closest_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 <= 0.0 {
        return a;
    }
    let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0);
    [a[0] + t * d[0], a[1] + t * d[1]]
}

impl PointDistance for Owned {
    fn distance_2(&self, p: &[f64; 2]) -> f64 {
        let q = closest_on_segment(*p, self.a, self.b);
        (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)
    }
}

/// Grounding points of one chart's hazards; see the module docs.
pub struct GroundingLookup {
    hazards: Hazards,
    owners: RTree<Owned>,
    radius_m: f64,
    k: usize,
    candidates: Vec<(f64, [f64; 2])>,
    seen: Vec<u32>,
}

impl std::fmt::Debug for GroundingLookup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GroundingLookup")
            .field("hazards", &self.hazards.stats())
            .field("radius_m", &self.radius_m)
            .field("k", &self.k)
            .finish()
    }
}

impl GroundingLookup {
    /// Indexes `hazards` for queries of up to `k` points (at most [`MAX_GROUNDING_POINTS`])
    /// within `radius_m`.
    pub fn new(hazards: Hazards, radius_m: f64, k: usize) -> Self {
        let mut owned = Vec::new();
        let mut id = 0u32;
        for area in hazards.areas() {
            for ring in &area.rings {
                let n = ring.points.len();
                for i in 0..n {
                    owned.push(Owned {
                        a: ring.points[i],
                        b: ring.points[(i + 1) % n],
                        hazard: id,
                    });
                }
                id += 1;
            }
        }
        for line in hazards.lines() {
            for w in line.points.windows(2) {
                owned.push(Owned {
                    a: w[0],
                    b: w[1],
                    hazard: id,
                });
            }
            id += 1;
        }
        for p in hazards.points() {
            owned.push(Owned {
                a: p.point,
                b: p.point,
                hazard: id,
            });
            id += 1;
        }
        Self {
            hazards,
            owners: RTree::bulk_load(owned),
            radius_m,
            k: k.min(MAX_GROUNDING_POINTS),
            candidates: Vec::with_capacity(CANDIDATES),
            seen: Vec::with_capacity(MAX_GROUNDING_POINTS),
        }
    }

    /// The hazards queried.
    pub fn hazards(&self) -> &Hazards {
        &self.hazards
    }

    /// The grounding points around `own_ne` (`[north_m, east_m]`), nearest first. A non-finite
    /// position gives an empty sample (`count` 0).
    pub fn query(&mut self, own_ne: [f64; 2]) -> GroundingPoints {
        let mut out = GroundingPoints {
            own_north_m: own_ne[0],
            own_east_m: own_ne[1],
            safety_depth_m: self.hazards.safety_depth_m(),
            radius_m: self.radius_m,
            ..Default::default()
        };
        if !(own_ne[0].is_finite() && own_ne[1].is_finite()) {
            return out;
        }
        out.inside_hazard = u32::from(self.hazards.contains(own_ne));
        self.hazards
            .k_closest_within_into(own_ne, CANDIDATES, self.radius_m, &mut self.candidates);
        self.seen.clear();
        for &(d, q) in &self.candidates {
            if self.seen.len() >= self.k {
                break;
            }
            // The element the boundary piece was cut from lies at (numerically) zero distance.
            let Some(owner) = self.owners.nearest_neighbor(&q) else {
                continue;
            };
            if self.seen.contains(&owner.hazard) {
                continue;
            }
            self.seen.push(owner.hazard);
            out.points[out.count as usize] = GroundingPoint {
                north_m: q[0],
                east_m: q[1],
                distance_m: d,
            };
            out.count += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fairway_charts::{Chart, ChartOptions};

    /// Two square islets 100 m wide, 200 m apart, and a rock, in a local frame ([east, north]).
    const CHART: &str = r#"{
      "type": "FeatureCollection",
      "crs": {"type": "name", "properties": {"name": "local"}},
      "features": [
        {"type": "Feature", "properties": {"class": "land"},
         "geometry": {"type": "Polygon", "coordinates": [[[0,0],[100,0],[100,100],[0,100],[0,0]]]}},
        {"type": "Feature", "properties": {"class": "land"},
         "geometry": {"type": "Polygon", "coordinates": [[[300,0],[400,0],[400,100],[300,100],[300,0]]]}},
        {"type": "Feature", "properties": {"class": "rock"},
         "geometry": {"type": "Point", "coordinates": [200, 300]}}
      ]
    }"#;

    fn lookup(radius_m: f64, k: usize) -> GroundingLookup {
        let chart = Chart::from_geojson_str(CHART, "t.geojson", &ChartOptions::default()).unwrap();
        GroundingLookup::new(chart.hazards(), radius_m, k)
    }

    #[test]
    fn one_point_per_hazard_nearest_first_within_the_radius() {
        let mut l = lookup(1000.0, 8);
        // Between the islets, 50 m north of their southern edge: [north, east].
        let g = l.query([50.0, 150.0]);
        assert_eq!(g.count, 3, "{g:?}");
        assert_eq!(g.inside_hazard, 0);
        let p = g.valid();
        assert!(
            (p[0].distance_m - 50.0).abs() < 1e-9 && (p[1].distance_m - 150.0).abs() < 1e-9,
            "{p:?}"
        );
        // Islet one's east edge, islet two's west edge, then the rock.
        assert_eq!([p[0].north_m, p[0].east_m], [50.0, 100.0]);
        assert_eq!([p[1].north_m, p[1].east_m], [50.0, 300.0]);
        assert_eq!([p[2].north_m, p[2].east_m], [300.0, 200.0]);
        assert!(p.windows(2).all(|w| w[0].distance_m <= w[1].distance_m));
        // A smaller radius or k cuts the list.
        assert_eq!(lookup(200.0, 8).query([50.0, 150.0]).count, 2);
        assert_eq!(lookup(1000.0, 1).query([50.0, 150.0]).count, 1);
    }

    #[test]
    fn aground_is_flagged_and_bad_positions_give_nothing() {
        let mut l = lookup(1000.0, 4);
        let g = l.query([50.0, 50.0]);
        assert_eq!(g.inside_hazard, 1);
        assert!((g.points[0].distance_m - 50.0).abs() < 1e-9);
        let g = l.query([f64::NAN, 0.0]);
        assert_eq!((g.count, g.inside_hazard), (0, 0));
    }
}
