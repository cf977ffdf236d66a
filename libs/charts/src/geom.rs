//! Plane geometry in the chart's local NED frame: points are `[north_m, east_m]`.
//!
//! Orientation words ("counter-clockwise", "left") are meant as on a north-up map, where east is
//! to the right: a ring's [`signed_area_m2`] is positive when it runs counter-clockwise there.

/// A point in the chart's local metric NED frame: `[north_m, east_m]`.
pub type PointNe = [f64; 2];

/// An axis-aligned box in the NED frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Bounds {
    /// Southern edge, metres North.
    pub min_north_m: f64,
    /// Western edge, metres East.
    pub min_east_m: f64,
    /// Northern edge, metres North.
    pub max_north_m: f64,
    /// Eastern edge, metres East.
    pub max_east_m: f64,
}

impl Bounds {
    /// The empty box: extending it by a point gives that point.
    pub const EMPTY: Bounds = Bounds {
        min_north_m: f64::INFINITY,
        min_east_m: f64::INFINITY,
        max_north_m: f64::NEG_INFINITY,
        max_east_m: f64::NEG_INFINITY,
    };

    /// Whether no point has been added.
    pub fn is_empty(&self) -> bool {
        self.min_north_m > self.max_north_m || self.min_east_m > self.max_east_m
    }

    /// Grows the box to hold `p`.
    pub fn extend(&mut self, p: PointNe) {
        self.min_north_m = self.min_north_m.min(p[0]);
        self.max_north_m = self.max_north_m.max(p[0]);
        self.min_east_m = self.min_east_m.min(p[1]);
        self.max_east_m = self.max_east_m.max(p[1]);
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min_north_m: self.min_north_m.min(other.min_north_m),
            min_east_m: self.min_east_m.min(other.min_east_m),
            max_north_m: self.max_north_m.max(other.max_north_m),
            max_east_m: self.max_east_m.max(other.max_east_m),
        }
    }

    /// Whether `p` lies inside or on the box.
    pub fn contains(&self, p: PointNe) -> bool {
        p[0] >= self.min_north_m
            && p[0] <= self.max_north_m
            && p[1] >= self.min_east_m
            && p[1] <= self.max_east_m
    }

    /// North-South extent \[m\].
    pub fn height_m(&self) -> f64 {
        (self.max_north_m - self.min_north_m).max(0.0)
    }

    /// East-West extent \[m\].
    pub fn width_m(&self) -> f64 {
        (self.max_east_m - self.min_east_m).max(0.0)
    }

    /// The centre point.
    pub fn centre(&self) -> PointNe {
        [
            0.5 * (self.min_north_m + self.max_north_m),
            0.5 * (self.min_east_m + self.max_east_m),
        ]
    }

    /// The box as a closed ring (four corners, counter-clockwise on the map).
    pub fn ring(&self) -> Vec<PointNe> {
        vec![
            [self.min_north_m, self.min_east_m],
            [self.min_north_m, self.max_east_m],
            [self.max_north_m, self.max_east_m],
            [self.max_north_m, self.min_east_m],
        ]
    }
}

/// One ring of an area: a closed loop of points (the closing point is not repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    /// The vertices, `[north_m, east_m]`.
    pub points: Vec<PointNe>,
    /// True for an outer boundary, false for a hole.
    pub outer: bool,
}

impl Ring {
    /// Absolute enclosed area \[m^2\].
    pub fn area_m2(&self) -> f64 {
        signed_area_m2(&self.points).abs()
    }
}

/// The area of a set of rings filled even-odd (outer rings add, holes subtract) \[m^2\].
pub fn rings_area_m2(rings: &[Ring]) -> f64 {
    rings
        .iter()
        .map(|r| if r.outer { r.area_m2() } else { -r.area_m2() })
        .sum()
}

/// Signed area of a closed ring \[m^2\]: positive when it runs counter-clockwise on a north-up map.
pub fn signed_area_m2(ring: &[PointNe]) -> f64 {
    let n = ring.len();
    if n < 3 {
        return 0.0;
    }
    // Relative to the first vertex: UTM northings are ~7e6 m, products of those lose precision.
    let o = ring[0];
    let mut twice = 0.0;
    for i in 0..n {
        let p = ring[i];
        let q = ring[(i + 1) % n];
        // map x = east, map y = north
        twice += (p[1] - o[1]) * (q[0] - o[0]) - (q[1] - o[1]) * (p[0] - o[0]);
    }
    0.5 * twice
}

/// Removes non-finite input by refusing it, drops repeated consecutive vertices and the repeated
/// closing vertex. `None` when a coordinate is not finite; a ring with fewer than 3 distinct
/// vertices comes back shorter than 3 (the caller drops it).
pub(crate) fn clean_ring(points: impl IntoIterator<Item = PointNe>) -> Option<Vec<PointNe>> {
    let mut out: Vec<PointNe> = Vec::new();
    for p in points {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    Some(out)
}

/// Cross product `(b - a) x (c - a)` in map orientation: positive when `c` is left of `a -> b`.
#[inline]
pub(crate) fn orient(a: PointNe, b: PointNe, c: PointNe) -> f64 {
    (b[1] - a[1]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[1] - a[1])
}

/// Squared distance \[m^2\].
#[inline]
pub(crate) fn dist2(a: PointNe, b: PointNe) -> f64 {
    let dn = a[0] - b[0];
    let de = a[1] - b[1];
    dn * dn + de * de
}

/// The point of segment `a-b` nearest to `p` (a zero-length segment gives `a`).
#[inline]
pub(crate) fn closest_on_segment(p: PointNe, a: PointNe, b: PointNe) -> PointNe {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 <= 0.0 {
        return a;
    }
    let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2;
    let t = t.clamp(0.0, 1.0);
    [a[0] + t * d[0], a[1] + t * d[1]]
}

/// Parameter `t` along `p0 -> p1` where it properly crosses segment `a-b`, if it does.
pub(crate) fn segment_crossing(p0: PointNe, p1: PointNe, a: PointNe, b: PointNe) -> Option<f64> {
    let r = [p1[0] - p0[0], p1[1] - p0[1]];
    let s = [b[0] - a[0], b[1] - a[1]];
    let denom = r[0] * s[1] - r[1] * s[0];
    if denom == 0.0 {
        return None; // parallel: touching, not crossing
    }
    let q = [a[0] - p0[0], a[1] - p0[1]];
    let t = (q[0] * s[1] - q[1] * s[0]) / denom;
    let u = (q[0] * r[1] - q[1] * r[0]) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_sign_follows_the_map() {
        // square 0..10 N, 0..10 E, counter-clockwise on the map: east first, then north
        let ccw = [[0.0, 0.0], [0.0, 10.0], [10.0, 10.0], [10.0, 0.0]];
        assert!((signed_area_m2(&ccw) - 100.0).abs() < 1e-9);
        let mut cw = ccw;
        cw.reverse();
        assert!((signed_area_m2(&cw) + 100.0).abs() < 1e-9);
        // a point left of an eastward edge lies north of it
        assert!(orient([0.0, 0.0], [0.0, 1.0], [1.0, 0.5]) > 0.0);
    }

    #[test]
    fn ring_cleaning() {
        let r = clean_ring([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]).unwrap();
        assert_eq!(r, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        assert!(clean_ring([[0.0, f64::NAN]]).is_none());
    }

    #[test]
    fn segment_helpers() {
        assert_eq!(
            closest_on_segment([5.0, 5.0], [0.0, 0.0], [0.0, 10.0]),
            [0.0, 5.0]
        );
        assert_eq!(
            closest_on_segment([5.0, -5.0], [0.0, 0.0], [0.0, 10.0]),
            [0.0, 0.0]
        );
        assert_eq!(
            closest_on_segment([5.0, 5.0], [1.0, 1.0], [1.0, 1.0]),
            [1.0, 1.0]
        );
        let t = segment_crossing([0.0, 0.0], [10.0, 0.0], [4.0, -1.0], [4.0, 1.0]).unwrap();
        assert!((t - 0.4).abs() < 1e-12);
        assert!(segment_crossing([0.0, 0.0], [10.0, 0.0], [11.0, -1.0], [11.0, 1.0]).is_none());
    }
}
