//! Grounding hazards for one safety depth, with the two queries guidance needs: the closest
//! grounding point (an R-tree of hazard boundary segments) and "aground" (point in polygon on
//! a uniform grid).
//!
//! The hazard set H is the union of hazard areas (rings filled even-odd), lines and points.
//! Its boundary is what the distance queries search: every ring edge, cut where it crosses
//! the edges of other areas, less
//! - edges shared by two hazard areas that lie on opposite sides of them (adjacent depth areas,
//!   land against a shallow depth area): interior to H;
//! - pieces of edges, lines and points lying inside another hazard area (land inside the
//!   shallow-water area, a sounding inside a shallow depth area): interior to H. A piece that
//!   runs within 5 cm of another area's edge is kept: layers cut from one source repeat a
//!   coast a millimetre apart, and dropping both copies would leave a gap in the boundary;
//! - edges on the chart frame of a seacharts chart: the export clips every layer to a
//!   rectangle, and the rectangle is where the chart ends, not where the seabed rises.
//!
//! For a point outside H, [`Hazards::closest`] is then exactly the distance to H (the tests
//! check it against brute force on real charts). Inside H it is the distance to the way out,
//! never more than the true one and at most a few metres less where two layers run side by side.

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::chart::FeatureClass;
use crate::geom::{
    closest_on_segment, dist2, orient, segment_crossing, signed_area_m2, Bounds, PointNe, Ring,
};

/// A hazard area: rings filled even-odd, NED metres.
#[derive(Debug, Clone, PartialEq)]
pub struct HazardArea {
    /// Where it came from.
    pub class: FeatureClass,
    /// Outer boundaries and holes.
    pub rings: Vec<Ring>,
}

/// A hazard line (e.g. a line obstruction shallower than the safety depth).
#[derive(Debug, Clone, PartialEq)]
pub struct HazardLine {
    /// Where it came from.
    pub class: FeatureClass,
    /// The vertices, `[north_m, east_m]`.
    pub points: Vec<PointNe>,
}

/// A hazard point (a sounding, rock, wreck or obstruction shallower than the safety depth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HazardPoint {
    /// Where it came from.
    pub class: FeatureClass,
    /// The position, `[north_m, east_m]`.
    pub point: PointNe,
}

/// Sizes of a hazard set and its indexes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct HazardStats {
    /// Hazard areas.
    pub areas: usize,
    /// Hazard lines.
    pub lines: usize,
    /// Hazard points.
    pub points: usize,
    /// Ring edges of all areas (the point-in-polygon grid holds them all).
    pub area_edges: usize,
    /// Segments in the boundary R-tree (points count as zero-length segments).
    pub boundary_segments: usize,
    /// Edges, line segments and points left out as interior to the hazard set.
    pub interior_dropped: usize,
    /// Edges left out for lying on the chart frame.
    pub frame_dropped: usize,
    /// Grid cells of the point-in-polygon index.
    pub grid_cells: usize,
}

/// Boundary segment in the R-tree (a point hazard is one of zero length).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    a: PointNe,
    b: PointNe,
}

impl RTreeObject for Segment {
    type Envelope = AABB<[f64; 2]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a, self.b)
    }
}

impl PointDistance for Segment {
    fn distance_2(&self, p: &[f64; 2]) -> f64 {
        dist2(*p, closest_on_segment(*p, self.a, self.b))
    }
}

/// The grounding hazards of a chart for one safety depth (from [`crate::Chart::hazards_at`]).
/// Points are `[north_m, east_m]` in the chart's frame.
#[derive(Debug, Clone)]
pub struct Hazards {
    safety_depth_m: f64,
    areas: Vec<HazardArea>,
    lines: Vec<HazardLine>,
    points: Vec<HazardPoint>,
    frame: Option<Bounds>,
    tree: RTree<Segment>,
    grid: RegionGrid,
    stats: HazardStats,
}

/// A ring edge, directed so that its area lies on its left.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: PointNe,
    b: PointNe,
    area: u32,
}

/// Millimetre key of a directed edge, to find edges two rings share.
fn edge_key(a: PointNe, b: PointNe) -> [i64; 4] {
    // 1 mm: data cut from one source repeats vertices exactly or not at all
    let q = |v: f64| (v * 1000.0).round() as i64;
    [q(a[0]), q(a[1]), q(b[0]), q(b[1])]
}

impl Hazards {
    pub(crate) fn build(
        safety_depth_m: f64,
        areas: Vec<(FeatureClass, Vec<Ring>)>,
        lines: Vec<(FeatureClass, Vec<PointNe>)>,
        points: Vec<(FeatureClass, PointNe)>,
        frame: Option<Bounds>,
    ) -> Hazards {
        let areas: Vec<HazardArea> = areas
            .into_iter()
            .map(|(class, rings)| HazardArea { class, rings })
            .collect();
        let mut edges = Vec::new();
        for (i, area) in areas.iter().enumerate() {
            for ring in &area.rings {
                let n = ring.points.len();
                if n < 2 {
                    continue;
                }
                // outer boundaries counter-clockwise, holes clockwise: the area on the left
                let reverse = (signed_area_m2(&ring.points) > 0.0) != ring.outer;
                for k in 0..n {
                    let (p, q) = (ring.points[k], ring.points[(k + 1) % n]);
                    let (a, b) = if reverse { (q, p) } else { (p, q) };
                    edges.push(Edge {
                        a,
                        b,
                        area: i as u32,
                    });
                }
            }
        }
        let grid = RegionGrid::new(edges);
        let mut stats = HazardStats {
            areas: areas.len(),
            lines: lines.len(),
            points: points.len(),
            area_edges: grid.edges.len(),
            grid_cells: grid.rows * grid.cols,
            ..HazardStats::default()
        };

        // Edges two areas share: opposite directions mean the areas lie on either side (interior
        // to H, all go); only one direction means they overlap there (keep one). Found by
        // sorting millimetre keys of the undirected edges.
        let mut keep = vec![true; grid.edges.len()];
        let mut keys: Vec<([i64; 4], bool, u32)> = grid
            .edges
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let k = edge_key(e.a, e.b);
                let forward = k[0..2] <= k[2..4];
                let undirected = if forward { k } else { [k[2], k[3], k[0], k[1]] };
                (undirected, forward, i as u32)
            })
            .collect();
        keys.sort_unstable_by_key(|x| x.0);
        for group in keys.chunk_by(|x, y| x.0 == y.0) {
            let k = group[0].0;
            if k[0..2] == k[2..4] {
                // shorter than a millimetre: nothing to measure a distance to
                group.iter().for_each(|g| keep[g.2 as usize] = false);
                continue;
            }
            let both = group.iter().any(|g| g.1) && group.iter().any(|g| !g.1);
            let drop_from = if both { 0 } else { 1 };
            for g in &group[drop_from..] {
                keep[g.2 as usize] = false;
                stats.interior_dropped += 1;
            }
        }

        let on_frame = |a: PointNe, b: PointNe| {
            frame.is_some_and(|f| {
                const TOL_M: f64 = 1e-3;
                let same = |u: f64, v: f64, w: f64| (u - w).abs() < TOL_M && (v - w).abs() < TOL_M;
                same(a[0], b[0], f.min_north_m)
                    || same(a[0], b[0], f.max_north_m)
                    || same(a[1], b[1], f.min_east_m)
                    || same(a[1], b[1], f.max_east_m)
            })
        };
        let mut set = ParitySet::default();
        let mut ts = Vec::new();
        let mut segments = Vec::with_capacity(keep.iter().filter(|k| **k).count());
        for (i, e) in grid.edges.iter().enumerate() {
            if !keep[i] {
                continue;
            }
            if on_frame(e.a, e.b) {
                stats.frame_dropped += 1;
                continue;
            }
            if !grid.outside_parts(e.a, e.b, Some(e.area), &mut ts, &mut set, &mut segments) {
                stats.interior_dropped += 1;
            }
        }
        for (_, line) in &lines {
            for w in line.windows(2) {
                if !grid.outside_parts(w[0], w[1], None, &mut ts, &mut set, &mut segments) {
                    stats.interior_dropped += 1;
                }
            }
        }
        for &(_, p) in &points {
            grid.areas_at(p, &mut set);
            if set.is_empty() {
                segments.push(Segment { a: p, b: p });
            } else {
                stats.interior_dropped += 1;
            }
        }
        stats.boundary_segments = segments.len();
        let tree = RTree::bulk_load(segments);
        Hazards {
            safety_depth_m,
            areas,
            lines: lines
                .into_iter()
                .map(|(class, points)| HazardLine { class, points })
                .collect(),
            points: points
                .into_iter()
                .map(|(class, point)| HazardPoint { class, point })
                .collect(),
            frame,
            tree,
            grid,
            stats,
        }
    }

    /// The safety depth these hazards are for \[m\].
    pub fn safety_depth_m(&self) -> f64 {
        self.safety_depth_m
    }

    /// The hazard areas.
    pub fn areas(&self) -> &[HazardArea] {
        &self.areas
    }

    /// The hazard lines.
    pub fn lines(&self) -> &[HazardLine] {
        &self.lines
    }

    /// The hazard points.
    pub fn points(&self) -> &[HazardPoint] {
        &self.points
    }

    /// Sizes of the set and its indexes.
    pub fn stats(&self) -> HazardStats {
        self.stats
    }

    /// Whether there is no hazard at all.
    pub fn is_empty(&self) -> bool {
        self.tree.size() == 0 && self.areas.is_empty()
    }

    /// The closest grounding point to `p_ne`: `(distance_m, [north_m, east_m])` on the hazard
    /// boundary; `None` when there is no boundary (no hazards, or a seacharts chart that is
    /// hazard all over). Inside a hazard it is the nearest way out.
    pub fn closest(&self, p_ne: PointNe) -> Option<(f64, PointNe)> {
        let s = self.tree.nearest_neighbor(&p_ne)?;
        let q = closest_on_segment(p_ne, s.a, s.b);
        Some((dist2(p_ne, q).sqrt(), q))
    }

    /// Up to `k` grounding points within `radius_m` of `p_ne`, nearest first: the closest point
    /// of each nearby boundary segment, `(distance_m, [north_m, east_m])`; a point that the
    /// previous segment already gave (a shared vertex) is not repeated.
    pub fn k_closest_within(&self, p_ne: PointNe, k: usize, radius_m: f64) -> Vec<(f64, PointNe)> {
        let mut out = Vec::with_capacity(k);
        self.k_closest_within_into(p_ne, k, radius_m, &mut out);
        out
    }

    /// As [`Hazards::k_closest_within`], into a caller-owned buffer (cleared first).
    pub fn k_closest_within_into(
        &self,
        p_ne: PointNe,
        k: usize,
        radius_m: f64,
        out: &mut Vec<(f64, PointNe)>,
    ) {
        out.clear();
        if k == 0 || radius_m.is_nan() || radius_m < 0.0 {
            return;
        }
        let r2 = radius_m * radius_m;
        for (s, d2) in self.tree.nearest_neighbor_iter_with_distance_2(&p_ne) {
            if d2 > r2 {
                break;
            }
            let q = closest_on_segment(p_ne, s.a, s.b);
            // 1 mm: the same vertex reached through both of its edges
            if out.iter().any(|(_, o)| dist2(*o, q) < 1e-6) {
                continue;
            }
            out.push((d2.sqrt(), q));
            if out.len() == k {
                break;
            }
        }
    }

    /// Whether `p_ne` lies inside a hazard area: aground. Lines and points have no inside (a
    /// caller counts a hull within L/2 of [`Hazards::closest`] as grounded).
    pub fn contains(&self, p_ne: PointNe) -> bool {
        let mut set = ParitySet::default();
        self.grid.areas_at(p_ne, &mut set);
        !set.is_empty()
    }

    /// The stretches of the straight leg `from -> to` that lie inside hazard areas, as
    /// `(start_m, end_m)` distances from `from`, in order.
    pub fn intervals_along(&self, from: PointNe, to: PointNe) -> Vec<(f64, f64)> {
        let len_m = dist2(from, to).sqrt();
        let mut ts = vec![0.0, 1.0];
        let env = AABB::from_corners(from, to);
        for s in self.tree.locate_in_envelope_intersecting(&env) {
            if let Some(t) = segment_crossing(from, to, s.a, s.b) {
                ts.push(t);
            }
        }
        if let Some(f) = self.frame {
            let c = f.ring();
            for i in 0..4 {
                if let Some(t) = segment_crossing(from, to, c[i], c[(i + 1) % 4]) {
                    ts.push(t);
                }
            }
        }
        ts.sort_by(f64::total_cmp);
        let mut out: Vec<(f64, f64)> = Vec::new();
        for w in ts.windows(2) {
            if w[1] - w[0] <= 0.0 {
                continue;
            }
            let tm = 0.5 * (w[0] + w[1]);
            let mid = [
                from[0] + tm * (to[0] - from[0]),
                from[1] + tm * (to[1] - from[1]),
            ];
            if self.contains(mid) {
                let (s, e) = (w[0] * len_m, w[1] * len_m);
                match out.last_mut() {
                    Some(last) if (last.1 - s).abs() < 1e-9 => last.1 = e,
                    _ => out.push((s, e)),
                }
            }
        }
        out
    }
}

/// Whether the segment `centre -> p` crosses edge `e`: the edge's ends on either side of the
/// line centre-p (a vertex on that line counts as one side, consistently, so a path through a
/// vertex is counted once), and centre and p on either side of the edge's line.
#[inline]
fn crosses(centre: PointNe, p: PointNe, e: &Edge) -> bool {
    (orient(centre, p, e.a) > 0.0) != (orient(centre, p, e.b) > 0.0)
        && (orient(e.a, e.b, centre) > 0.0) != (orient(e.a, e.b, p) > 0.0)
}

/// Whether segments `a-b` and `c-d` come within `tol_m` of each other (bounding boxes first).
fn segments_within(a: PointNe, b: PointNe, c: PointNe, d: PointNe, tol_m: f64) -> bool {
    if a[0].min(b[0]) - tol_m > c[0].max(d[0])
        || c[0].min(d[0]) - tol_m > a[0].max(b[0])
        || a[1].min(b[1]) - tol_m > c[1].max(d[1])
        || c[1].min(d[1]) - tol_m > a[1].max(b[1])
    {
        return false;
    }
    if segment_crossing(a, b, c, d).is_some() {
        return true;
    }
    let t2 = tol_m * tol_m;
    dist2(a, closest_on_segment(a, c, d)) <= t2
        || dist2(b, closest_on_segment(b, c, d)) <= t2
        || dist2(c, closest_on_segment(c, a, b)) <= t2
        || dist2(d, closest_on_segment(d, a, b)) <= t2
}

/// The set of areas with odd crossing parity: a few inline, more spill to the heap.
#[derive(Debug, Default)]
struct ParitySet {
    inline: [u32; 8],
    len: usize,
    spill: Vec<u32>,
}

impl ParitySet {
    fn clear(&mut self) {
        self.len = 0;
        self.spill.clear();
    }

    fn toggle(&mut self, a: u32) {
        if let Some(i) = self.inline[..self.len].iter().position(|&x| x == a) {
            self.len -= 1;
            self.inline[i] = self.inline[self.len];
        } else if let Some(i) = self.spill.iter().position(|&x| x == a) {
            self.spill.swap_remove(i);
        } else if self.len < self.inline.len() {
            self.inline[self.len] = a;
            self.len += 1;
        } else {
            self.spill.push(a);
        }
    }

    fn is_empty(&self) -> bool {
        self.len == 0 && self.spill.is_empty()
    }

    fn iter(&self) -> impl Iterator<Item = u32> + '_ {
        self.inline[..self.len]
            .iter()
            .chain(self.spill.iter())
            .copied()
    }
}

/// Uniform grid over all area edges. Each cell keeps the edges whose bounding box touches it
/// and the areas that hold its centre; a point's areas are the centre's, flipped by every edge
/// the segment centre -> point crosses (even-odd, per area).
#[derive(Debug, Clone)]
struct RegionGrid {
    origin: PointNe,
    cell_m: f64,
    rows: usize,
    cols: usize,
    edges: Vec<Edge>,
    edge_start: Vec<u32>,
    cell_edges: Vec<u32>,
    area_start: Vec<u32>,
    cell_areas: Vec<u32>,
}

impl RegionGrid {
    fn new(edges: Vec<Edge>) -> RegionGrid {
        let mut b = Bounds::EMPTY;
        for e in &edges {
            b.extend(e.a);
            b.extend(e.b);
        }
        if edges.is_empty() || b.is_empty() {
            return RegionGrid {
                origin: [0.0, 0.0],
                cell_m: 1.0,
                rows: 0,
                cols: 0,
                edges,
                edge_start: vec![0],
                cell_edges: Vec::new(),
                area_start: vec![0],
                cell_areas: Vec::new(),
            };
        }
        // about one cell per edge: a coastal cell then holds a few tens of edges
        let target_cells = (4.0 * edges.len() as f64).clamp(16.0, 4.0e6);
        let (h, w) = (b.height_m(), b.width_m());
        let cell_m = (h * w / target_cells)
            .sqrt()
            .max(h.max(w) / 2048.0)
            .max(1e-3);
        let rows = (h / cell_m).floor() as usize + 1;
        let cols = (w / cell_m).floor() as usize + 1;
        let origin = [b.min_north_m, b.min_east_m];
        let mut g = RegionGrid {
            origin,
            cell_m,
            rows,
            cols,
            edges,
            edge_start: Vec::new(),
            cell_edges: Vec::new(),
            area_start: Vec::new(),
            cell_areas: Vec::new(),
        };
        g.fill_edges();
        g.fill_centres();
        g
    }

    fn row(&self, n: f64) -> usize {
        (((n - self.origin[0]) / self.cell_m).floor().max(0.0) as usize).min(self.rows - 1)
    }

    fn col(&self, e: f64) -> usize {
        (((e - self.origin[1]) / self.cell_m).floor().max(0.0) as usize).min(self.cols - 1)
    }

    /// Cell lists by counting sort: count per cell, prefix sums, fill.
    fn fill_edges(&mut self) {
        let ncell = self.rows * self.cols;
        let mut count = vec![0u32; ncell + 1];
        let ranges: Vec<(usize, usize, usize, usize)> = self
            .edges
            .iter()
            .map(|e| {
                let (r0, r1) = (self.row(e.a[0].min(e.b[0])), self.row(e.a[0].max(e.b[0])));
                let (c0, c1) = (self.col(e.a[1].min(e.b[1])), self.col(e.a[1].max(e.b[1])));
                (r0, r1, c0, c1)
            })
            .collect();
        for &(r0, r1, c0, c1) in &ranges {
            for r in r0..=r1 {
                for c in c0..=c1 {
                    count[r * self.cols + c + 1] += 1;
                }
            }
        }
        for i in 0..ncell {
            count[i + 1] += count[i];
        }
        let mut next = count.clone();
        let mut cell_edges = vec![0u32; count[ncell] as usize];
        for (i, &(r0, r1, c0, c1)) in ranges.iter().enumerate() {
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let cell = r * self.cols + c;
                    cell_edges[next[cell] as usize] = i as u32;
                    next[cell] += 1;
                }
            }
        }
        self.edge_start = count;
        self.cell_edges = cell_edges;
    }

    /// Which areas hold each cell centre: one horizontal scanline per row of centres, its
    /// crossings with every edge sorted by East, parity swept across the row.
    fn fill_centres(&mut self) {
        let centre_n = |r: usize| self.origin[0] + (r as f64 + 0.5) * self.cell_m;
        let mut per_row: Vec<Vec<(f64, u32)>> = vec![Vec::new(); self.rows];
        for e in &self.edges {
            let (lo, hi) = (e.a[0].min(e.b[0]), e.a[0].max(e.b[0]));
            if lo == hi {
                continue;
            }
            let r0 = ((lo - self.origin[0]) / self.cell_m - 0.5).floor().max(0.0) as usize;
            let r1 = (((hi - self.origin[0]) / self.cell_m - 0.5).ceil().max(0.0) as usize)
                .min(self.rows - 1);
            for (r, row) in per_row.iter_mut().enumerate().take(r1 + 1).skip(r0) {
                let n = centre_n(r);
                // half-open: a vertex on the scanline counts for one of its two edges only
                if (e.a[0] > n) != (e.b[0] > n) {
                    let x = e.a[1] + (n - e.a[0]) * (e.b[1] - e.a[1]) / (e.b[0] - e.a[0]);
                    row.push((x, e.area));
                }
            }
        }
        let mut area_start = Vec::with_capacity(self.rows * self.cols + 1);
        let mut cell_areas = Vec::new();
        area_start.push(0u32);
        let mut set = ParitySet::default();
        for row in &mut per_row {
            row.sort_by(|a, b| a.0.total_cmp(&b.0));
            set.clear();
            let mut k = 0;
            for c in 0..self.cols {
                let e = self.origin[1] + (c as f64 + 0.5) * self.cell_m;
                while k < row.len() && row[k].0 < e {
                    set.toggle(row[k].1);
                    k += 1;
                }
                cell_areas.extend(set.iter());
                area_start.push(cell_areas.len() as u32);
            }
        }
        self.area_start = area_start;
        self.cell_areas = cell_areas;
    }

    /// Pushes the parts of segment `a-b` that lie outside every area but `own` (cut where it
    /// crosses their edges) to `out`; false when nothing of it is outside.
    #[allow(clippy::too_many_arguments)]
    fn outside_parts(
        &self,
        a: PointNe,
        b: PointNe,
        own: Option<u32>,
        ts: &mut Vec<f64>,
        set: &mut ParitySet,
        out: &mut Vec<Segment>,
    ) -> bool {
        // Layers cut from one source repeat a coast with vertices a millimetre apart: an edge
        // that runs that close to another area's edge is boundary, not interior, so a piece
        // also counts as outside when a point just beside it is (checked only when another
        // area's edge comes that close).
        const BESIDE_M: f64 = 0.05;
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let mut near = false;
        ts.clear();
        ts.extend([0.0, 1.0]);
        // areas at the midpoint, found in the same pass when the edge stays in one cell
        let mut mid_known = false;
        set.clear();
        if self.rows > 0 {
            let (r0, r1) = (
                self.row(a[0].min(b[0]) - BESIDE_M),
                self.row(a[0].max(b[0]) + BESIDE_M),
            );
            let (c0, c1) = (
                self.col(a[1].min(b[1]) - BESIDE_M),
                self.col(a[1].max(b[1]) + BESIDE_M),
            );
            // the box within which another edge can cross or come near
            let (n_min, n_max) = (a[0].min(b[0]) - BESIDE_M, a[0].max(b[0]) + BESIDE_M);
            let (e_min, e_max) = (a[1].min(b[1]) - BESIDE_M, a[1].max(b[1]) + BESIDE_M);
            // the midpoint's cell is among them: its areas come from the same pass
            let (mr, mc) = (self.row(mid[0]), self.col(mid[1]));
            let mid_cell = mr * self.cols + mc;
            let centre = [
                self.origin[0] + (mr as f64 + 0.5) * self.cell_m,
                self.origin[1] + (mc as f64 + 0.5) * self.cell_m,
            ];
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let cell = r * self.cols + c;
                    let in_mid_cell = cell == mid_cell;
                    if in_mid_cell {
                        for &x in &self.cell_areas
                            [self.area_start[cell] as usize..self.area_start[cell + 1] as usize]
                        {
                            set.toggle(x);
                        }
                        mid_known = true;
                    }
                    let list = &self.cell_edges
                        [self.edge_start[cell] as usize..self.edge_start[cell + 1] as usize];
                    for &k in list {
                        let e = &self.edges[k as usize];
                        if in_mid_cell && crosses(centre, mid, e) {
                            set.toggle(e.area);
                        }
                        if Some(e.area) == own
                            || e.a[0].min(e.b[0]) > n_max
                            || e.a[0].max(e.b[0]) < n_min
                            || e.a[1].min(e.b[1]) > e_max
                            || e.a[1].max(e.b[1]) < e_min
                        {
                            continue;
                        }
                        if let Some(t) = segment_crossing(a, b, e.a, e.b) {
                            if t > 0.0 && t < 1.0 {
                                ts.push(t);
                            }
                        }
                        if !near && segments_within(a, b, e.a, e.b, BESIDE_M) {
                            near = true;
                        }
                    }
                }
            }
        }
        let len = dist2(a, b).sqrt();
        let beside = if len > 0.0 {
            [
                -(b[1] - a[1]) / len * BESIDE_M,
                (b[0] - a[0]) / len * BESIDE_M,
            ]
        } else {
            [0.0, 0.0]
        };
        let outside_at = |p: PointNe, set: &mut ParitySet| {
            self.areas_at(p, set);
            set.iter().all(|x| Some(x) == own)
        };
        let piece_outside = |m: PointNe, set: &mut ParitySet| {
            outside_at(m, set)
                || (near
                    && (outside_at([m[0] + beside[0], m[1] + beside[1]], set)
                        || outside_at([m[0] - beside[0], m[1] - beside[1]], set)))
        };
        if ts.len() == 2 {
            // no crossing: one piece, the whole edge
            let outside = if mid_known {
                set.iter().all(|x| Some(x) == own)
                    || (near
                        && (outside_at([mid[0] + beside[0], mid[1] + beside[1]], set)
                            || outside_at([mid[0] - beside[0], mid[1] - beside[1]], set)))
            } else {
                piece_outside(mid, set)
            };
            if outside {
                out.push(Segment { a, b });
            }
            return outside;
        }
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let mut any = false;
        let mut open: Option<f64> = None; // start of the outside run being collected
        for w in ts.windows(2) {
            let outside = piece_outside(at(0.5 * (w[0] + w[1])), set);
            match (outside, open) {
                (true, None) => open = Some(w[0]),
                (false, Some(t0)) => {
                    out.push(Segment {
                        a: if t0 == 0.0 { a } else { at(t0) },
                        b: at(w[0]),
                    });
                    open = None;
                    any = true;
                }
                _ => {}
            }
        }
        if let Some(t0) = open {
            out.push(Segment {
                a: if t0 == 0.0 { a } else { at(t0) },
                b,
            });
            any = true;
        }
        any
    }

    /// The areas holding `p` (into `set`, cleared first).
    fn areas_at(&self, p: PointNe, set: &mut ParitySet) {
        set.clear();
        if self.rows == 0 || !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        let fr = (p[0] - self.origin[0]) / self.cell_m;
        let fc = (p[1] - self.origin[1]) / self.cell_m;
        if fr < 0.0 || fc < 0.0 || fr >= self.rows as f64 || fc >= self.cols as f64 {
            return;
        }
        let (r, c) = (fr as usize, fc as usize);
        let cell = r * self.cols + c;
        let centre = [
            self.origin[0] + (r as f64 + 0.5) * self.cell_m,
            self.origin[1] + (c as f64 + 0.5) * self.cell_m,
        ];
        for &a in
            &self.cell_areas[self.area_start[cell] as usize..self.area_start[cell + 1] as usize]
        {
            set.toggle(a);
        }
        for &i in
            &self.cell_edges[self.edge_start[cell] as usize..self.edge_start[cell + 1] as usize]
        {
            let e = &self.edges[i as usize];
            if crosses(centre, p, e) {
                set.toggle(e.area);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n0: f64, e0: f64, size: f64, outer: bool) -> Ring {
        Ring {
            points: vec![
                [n0, e0],
                [n0, e0 + size],
                [n0 + size, e0 + size],
                [n0 + size, e0],
            ],
            outer,
        }
    }

    /// A naive even-odd point-in-rings for reference.
    fn naive_inside(rings: &[Ring], p: PointNe) -> bool {
        let mut inside = false;
        for r in rings {
            let n = r.points.len();
            for i in 0..n {
                let (a, b) = (r.points[i], r.points[(i + 1) % n]);
                if (a[0] > p[0]) != (b[0] > p[0]) {
                    let x = a[1] + (p[0] - a[0]) * (b[1] - a[1]) / (b[0] - a[0]);
                    if x > p[1] {
                        inside = !inside;
                    }
                }
            }
        }
        inside
    }

    #[test]
    fn island_with_a_lagoon() {
        // a 100 m island with a 40 m lagoon (hole) holding a 10 m islet
        let island = vec![
            square(0.0, 0.0, 100.0, true),
            square(30.0, 30.0, 40.0, false),
            square(45.0, 45.0, 10.0, true),
        ];
        let h = Hazards::build(
            1.0,
            vec![(FeatureClass::Land, island.clone())],
            vec![],
            vec![],
            None,
        );
        assert!(h.contains([10.0, 10.0]));
        assert!(!h.contains([35.0, 35.0]));
        assert!(h.contains([50.0, 50.0]));
        assert!(!h.contains([-1.0, 50.0]));
        assert!(!h.contains([150.0, 50.0]));
        // from the lagoon: the islet (5 m) is nearer than the lagoon's shore (5 m) ... pick a
        // point 2 m from the islet
        let (d, q) = h.closest([50.0, 43.0]).unwrap();
        assert!((d - 2.0).abs() < 1e-9, "{d} {q:?}");
        let (d, _) = h.closest([-20.0, 50.0]).unwrap();
        assert!((d - 20.0).abs() < 1e-9);
        // a pseudo-random cloud against the naive test
        let mut s = 12345u64;
        for _ in 0..20_000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let n = (s >> 11) as f64 / (1u64 << 53) as f64 * 140.0 - 20.0;
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let e = (s >> 11) as f64 / (1u64 << 53) as f64 * 140.0 - 20.0;
            assert_eq!(h.contains([n, e]), naive_inside(&island, [n, e]), "{n} {e}");
        }
    }

    #[test]
    fn shared_and_interior_edges_leave_the_boundary() {
        // two adjacent shallow squares (shared edge at E 10) and a point inside one of them
        let h = Hazards::build(
            1.0,
            vec![
                (FeatureClass::DepthArea, vec![square(0.0, 0.0, 10.0, true)]),
                (FeatureClass::DepthArea, vec![square(0.0, 10.0, 10.0, true)]),
            ],
            vec![],
            vec![(FeatureClass::Sounding, [5.0, 5.0])],
            None,
        );
        let st = h.stats();
        assert_eq!(st.area_edges, 8);
        assert_eq!(st.boundary_segments, 6);
        assert_eq!(st.interior_dropped, 3);
        // inside, the way out is the outer edge, not the shared one at E 10
        let (d, q) = h.closest([5.0, 9.0]).unwrap();
        assert!((d - 5.0).abs() < 1e-9, "{d} {q:?}");
        assert!(h.contains([5.0, 10.5]));
    }

    #[test]
    fn frame_edges_are_not_hazard_boundary() {
        // shallow water along the west frame edge of a 100 m frame
        let frame = Bounds {
            min_north_m: 0.0,
            min_east_m: 0.0,
            max_north_m: 100.0,
            max_east_m: 100.0,
        };
        let shallow = Ring {
            points: vec![[0.0, 0.0], [0.0, 20.0], [100.0, 20.0], [100.0, 0.0]],
            outer: true,
        };
        let h = Hazards::build(
            1.0,
            vec![(FeatureClass::ShallowWater, vec![shallow])],
            vec![],
            vec![],
            Some(frame),
        );
        assert_eq!(h.stats().frame_dropped, 3);
        let (d, q) = h.closest([50.0, 10.0]).unwrap();
        assert!((d - 10.0).abs() < 1e-9 && (q[1] - 20.0).abs() < 1e-9);
        let iv = h.intervals_along([50.0, -10.0], [50.0, 50.0]);
        assert_eq!(iv.len(), 1);
        assert!(
            (iv[0].0 - 10.0).abs() < 1e-9 && (iv[0].1 - 30.0).abs() < 1e-9,
            "{iv:?}"
        );
    }

    #[test]
    fn k_closest_dedups_shared_vertices_and_respects_the_radius() {
        let h = Hazards::build(
            1.0,
            vec![(FeatureClass::Land, vec![square(0.0, 0.0, 10.0, true)])],
            vec![],
            vec![(FeatureClass::Rock, [30.0, 5.0])],
            None,
        );
        // from the north-east diagonal, the corner is nearest, through two edges
        let v = h.k_closest_within([20.0, 20.0], 10, 100.0);
        assert_eq!(v[0].1, [10.0, 10.0]);
        assert!(v.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(v.iter().filter(|(_, p)| *p == [10.0, 10.0]).count(), 1);
        assert!(v.iter().any(|(_, p)| *p == [30.0, 5.0]));
        assert!(h.k_closest_within([20.0, 20.0], 10, 5.0).is_empty());
        assert_eq!(h.k_closest_within([20.0, 20.0], 1, 100.0).len(), 1);
        let empty = Hazards::build(1.0, vec![], vec![], vec![], None);
        assert!(empty.is_empty() && empty.closest([0.0, 0.0]).is_none());
        assert!(!empty.contains([0.0, 0.0]));
    }
}
