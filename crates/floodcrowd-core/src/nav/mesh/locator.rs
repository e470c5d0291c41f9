//! The uniform grids a mesh finds its triangles and walls by.

use crate::geom::plane::segment_distance;
use glam::DVec2;

/// A uniform grid over the mesh's bounding box listing the triangles that overlap each cell.
#[derive(Debug, Clone)]
pub(super) struct Locator {
    origin: DVec2,
    cell: DVec2,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Locator {
    pub(super) fn build(vertices: &[DVec2], boxes: &[(DVec2, DVec2)]) -> Locator {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for v in vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        let size = (hi - lo).max(DVec2::splat(1e-9));
        // about two polygons per cell
        let cell = (size.x * size.y / (boxes.len() as f64 / 2.0).max(1.0)).sqrt().max(1e-9);
        let nx = ((size.x / cell).ceil() as usize).clamp(1, 4096);
        let ny = ((size.y / cell).ceil() as usize).clamp(1, 4096);
        let cellv = DVec2::new(size.x / nx as f64, size.y / ny as f64);
        let idx = |p: DVec2| {
            let q = (p - lo) / cellv;
            ((q.x.floor().max(0.0) as usize).min(nx - 1), (q.y.floor().max(0.0) as usize).min(ny - 1))
        };
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (t, &(bl, bh)) in boxes.iter().enumerate() {
            let (a, b) = (idx(bl), idx(bh));
            for y in a.1..=b.1 {
                for x in a.0..=b.0 {
                    per_cell[y * nx + x].push(t as u32);
                }
            }
        }
        let mut start = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        for c in per_cell {
            start.push(items.len() as u32);
            items.extend(c);
        }
        start.push(items.len() as u32);
        Locator { origin: lo, cell: cellv, nx, ny, start, items }
    }

    pub(super) fn candidates(&self, p: DVec2) -> &[u32] {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 || !q.is_finite() {
            return &[];
        }
        let (x, y) = (q.x as usize, q.y as usize);
        // points on the far border belong to the last cell
        let (x, y) = (
            if x == self.nx && q.x <= self.nx as f64 + 1e-9 { x - 1 } else { x },
            if y == self.ny && q.y <= self.ny as f64 + 1e-9 { y - 1 } else { y },
        );
        if x >= self.nx || y >= self.ny {
            return &[];
        }
        let c = y * self.nx + x;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

/// The wall segments in a uniform grid, for distance queries near them.
pub(super) struct SegmentGrid {
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    items: Vec<Vec<u32>>,
}

impl SegmentGrid {
    pub(super) fn new(segs: &[(DVec2, DVec2)], cell: f64) -> SegmentGrid {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &(a, b) in segs {
            lo = lo.min(a).min(b);
            hi = hi.max(a).max(b);
        }
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).clamp(1, 4096);
        let ny = (((hi.y - lo.y) / cell).ceil() as usize).clamp(1, 4096);
        let mut g = SegmentGrid { lo, cell, nx, ny, items: vec![Vec::new(); nx * ny] };
        for (k, &(a, b)) in segs.iter().enumerate() {
            let ((i0, j0), (i1, j1)) = g.span(a.min(b), a.max(b));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    g.items[j * nx + i].push(k as u32);
                }
            }
        }
        g
    }

    pub(super) fn span(&self, lo: DVec2, hi: DVec2) -> ((usize, usize), (usize, usize)) {
        let c = |x: f64, o: f64, n: usize| (((x - o) / self.cell).floor().max(0.0) as usize).min(n - 1);
        ((c(lo.x, self.lo.x, self.nx), c(lo.y, self.lo.y, self.ny)), (c(hi.x, self.lo.x, self.nx), c(hi.y, self.lo.y, self.ny)))
    }

    /// The segments of `segs` within `range` [m] of point `p` (each once, in index order).
    pub(super) fn within(&self, segs: &[(DVec2, DVec2)], p: DVec2, range: f64) -> Vec<(DVec2, DVec2)> {
        let ((i0, j0), (i1, j1)) = self.span(p - DVec2::splat(range), p + DVec2::splat(range));
        let mut ks: Vec<u32> = (j0..=j1).flat_map(|j| (i0..=i1).flat_map(move |i| self.items[j * self.nx + i].iter().copied())).collect();
        ks.sort_unstable();
        ks.dedup();
        ks.into_iter().map(|k| segs[k as usize]).filter(|&(a, b)| segment_distance(a, b, p, p) <= range).collect()
    }

    /// Distance from segment `a-b` to the closest of `segs` within `reach` [m]
    /// (infinity when none is that close).
    pub(super) fn distance(&self, segs: &[(DVec2, DVec2)], a: DVec2, b: DVec2, reach: f64) -> f64 {
        let ((i0, j0), (i1, j1)) = self.span(a.min(b) - DVec2::splat(reach), a.max(b) + DVec2::splat(reach));
        let mut best = f64::INFINITY;
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &k in &self.items[j * self.nx + i] {
                    let (c, d) = segs[k as usize];
                    best = best.min(segment_distance(a, b, c, d));
                }
            }
        }
        best
    }
}
