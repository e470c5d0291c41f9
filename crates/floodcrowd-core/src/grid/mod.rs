//! The one uniform cell grid of SPEC §S2.
//!
//! Space is cut into cubic cells of edge `h` (the SPH support radius). Each step
//! the particles are sorted by the key of their cell (a parallel sort of
//! `(key, index)` pairs, which is deterministic because the pairs are unique),
//! and the caller reorders its particle arrays by the returned permutation, so
//! that the particles of one cell, and of one row of cells along x, are
//! contiguous in memory. A neighbour query then visits 9 contiguous ranges (the
//! rows `x-1..=x+1` for each of the 9 `(y, z)` offsets) instead of 27 cells.
//!
//! Only occupied cells are stored (sorted keys plus start offsets), so memory is
//! O(particles) whatever the size of the domain. That is why the sort is a
//! comparison sort of packed keys rather than SPEC §S2's counting sort: a
//! counting sort needs a counter per cell of the whole domain (a 400 m × 400 m
//! flood plain at h = 0.2 m has 10⁹ cells of which a few percent hold water),
//! while the particles move little between steps, so the pairs arrive nearly
//! sorted and the parallel pattern-defeating sort costs ~7% of a step. The same structure serves
//! water–water, water–boundary, and (later) water–agent and agent–agent
//! neighbourhoods and the per-cell hazard statistics.
//!
//! [`naive_neighbors`] is the O(n²) reference the tests compare against.

use glam::{IVec3, Vec3};
use rayon::prelude::*;

/// Bits per axis in a packed cell key.
const BITS: u32 = 21;
/// Offset that maps signed cell coordinates to unsigned key fields.
const OFFSET: i32 = 1 << (BITS - 1);
/// Coordinates are clamped into `[-LIMIT, LIMIT]` so that `x ± 1` never wraps.
const LIMIT: i32 = OFFSET - 2;

/// A contiguous range of sorted particle indices `[start, end)`.
pub type Range = (u32, u32);
/// The 9 row ranges that cover the 27 cells around one cell.
pub type Rows = [Range; 9];

/// Uniform cell grid over a set of points, rebuilt by [`CellGrid::build`].
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    h: f32,
    inv_h: f32,
    /// Sorted, unique keys of the occupied cells.
    cell_keys: Vec<u64>,
    /// `cell_start[c]..cell_start[c + 1]` are the sorted particles of cell `c`.
    cell_start: Vec<u32>,
    /// Cell index of each sorted particle.
    particle_cell: Vec<u32>,
    /// `perm[k]` is the index, before sorting, of the particle now at `k`.
    perm: Vec<u32>,
    scratch: Vec<(u64, u32)>,
    /// Lowest and highest occupied z cell coordinate (empty grid: lo > hi): the
    /// rows of layers outside it are empty and need no search (a 2D index of
    /// people has one layer).
    z_range: (i32, i32),
    /// A dense table over the occupied cells' bounding box, cell (x, y, z) →
    /// index in `cell_keys` (`u32::MAX` when empty), when the box holds at most
    /// `DENSE_CELLS_PER_POINT` cells per point: then a cell is found in O(1)
    /// instead of by binary search. Empty otherwise.
    dense: Vec<u32>,
    dense_lo: IVec3,
    dense_dim: IVec3,
}

/// The dense cell table is built when the occupied bounding box has at most this
/// many cells per point (plus a constant): 8 keeps it under 32 bytes a point.
const DENSE_CELLS_PER_POINT: usize = 8;

/// Integer cell coordinates of `p` for cells of edge `1 / inv_h`.
#[inline]
pub fn cell_coord(p: Vec3, inv_h: f32) -> IVec3 {
    let c = (p * inv_h).floor();
    // `as i32` saturates (and maps NaN to 0), then the clamp keeps keys packable
    IVec3::new(c.x as i32, c.y as i32, c.z as i32).clamp(IVec3::splat(-LIMIT), IVec3::splat(LIMIT))
}

/// Packed key of a cell: z in the high bits, x in the low bits, so that the
/// cells `x-1, x, x+1` of one row have consecutive keys.
#[inline]
pub fn cell_key(c: IVec3) -> u64 {
    let f = |v: i32| (v + OFFSET) as u64;
    (f(c.z) << (2 * BITS)) | (f(c.y) << BITS) | f(c.x)
}

impl CellGrid {
    /// An empty grid with cells of edge `h` [m]. [Limit: > 0]
    pub fn new(h: f32) -> Self {
        assert!(h > 0.0 && h.is_finite(), "cell edge must be positive");
        CellGrid { h, inv_h: 1.0 / h, ..Default::default() }
    }

    /// Cell edge [m].
    pub fn cell_size(&self) -> f32 {
        self.h
    }

    /// Sort `pos` by cell and index the cells. Returns the permutation
    /// `perm` such that the new particle `k` is the old particle `perm[k]`; the
    /// caller must reorder every per-particle array with it (see [`permute`]).
    pub fn build(&mut self, pos: &[Vec3]) -> &[u32] {
        let inv_h = self.inv_h;
        self.scratch.clear();
        self.scratch.par_extend(pos.par_iter().enumerate().map(|(i, &p)| (cell_key(cell_coord(p, inv_h)), i as u32)));
        // Particles move little between steps, so the pairs are nearly sorted;
        // (key, index) pairs are unique, hence the result is deterministic.
        // Below some 65k pairs one thread sorts them faster than the pool (measured,
        // the crowd step of 10,000 agents: 4 % of it in the parallel sort).
        if self.scratch.len() < 1 << 16 {
            self.scratch.sort_unstable();
        } else {
            self.scratch.par_sort_unstable();
        }
        self.perm.clear();
        self.perm.par_extend(self.scratch.par_iter().map(|&(_, i)| i));
        self.index_sorted_keys();
        &self.perm
    }

    fn index_sorted_keys(&mut self) {
        self.cell_keys.clear();
        self.cell_start.clear();
        self.particle_cell.clear();
        self.particle_cell.reserve(self.scratch.len());
        let mut last = u64::MAX;
        for (k, &(key, _)) in self.scratch.iter().enumerate() {
            if key != last {
                self.cell_keys.push(key);
                self.cell_start.push(k as u32);
                last = key;
            }
            self.particle_cell.push((self.cell_keys.len() - 1) as u32);
        }
        self.cell_start.push(self.scratch.len() as u32);
        self.z_range = match (self.cell_keys.first(), self.cell_keys.last()) {
            (Some(&a), Some(&b)) => (key_coord(a).z, key_coord(b).z),
            _ => (1, 0),
        };
        self.build_dense();
    }

    fn build_dense(&mut self) {
        self.dense.clear();
        if self.cell_keys.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (IVec3::splat(i32::MAX), IVec3::splat(i32::MIN));
        for &k in &self.cell_keys {
            let c = key_coord(k);
            lo = lo.min(c);
            hi = hi.max(c);
        }
        let dim = hi - lo + IVec3::ONE;
        let cells = dim.x as usize * dim.y as usize * dim.z as usize;
        if cells > DENSE_CELLS_PER_POINT * self.scratch.len() + 4096 {
            return;
        }
        self.dense.resize(cells, u32::MAX);
        for (i, &k) in self.cell_keys.iter().enumerate() {
            let c = key_coord(k) - lo;
            self.dense[((c.z * dim.y + c.y) * dim.x + c.x) as usize] = i as u32;
        }
        self.dense_lo = lo;
        self.dense_dim = dim;
    }

    /// The index in `cell_keys` of cell `c` via the dense table (None: empty or outside).
    #[inline]
    fn dense_cell(&self, c: IVec3) -> Option<usize> {
        let d = c - self.dense_lo;
        if d.x < 0 || d.y < 0 || d.z < 0 || d.x >= self.dense_dim.x || d.y >= self.dense_dim.y || d.z >= self.dense_dim.z {
            return None;
        }
        let i = self.dense[((d.z * self.dense_dim.y + d.y) * self.dense_dim.x + d.x) as usize];
        (i != u32::MAX).then_some(i as usize)
    }

    /// The permutation of the last build.
    pub fn permutation(&self) -> &[u32] {
        &self.perm
    }

    /// Number of occupied cells.
    pub fn num_cells(&self) -> usize {
        self.cell_keys.len()
    }

    /// Number of particles indexed.
    pub fn num_particles(&self) -> usize {
        self.particle_cell.len()
    }

    /// Cell index of the sorted particle `k`.
    #[inline]
    pub fn particle_cell(&self, k: usize) -> usize {
        self.particle_cell[k] as usize
    }

    /// Key of occupied cell `c`.
    pub fn key(&self, c: usize) -> u64 {
        self.cell_keys[c]
    }

    /// Sorted particle range of occupied cell `c`.
    pub fn cell_range(&self, c: usize) -> Range {
        (self.cell_start[c], self.cell_start[c + 1])
    }

    /// The 9 row ranges of *this* grid's particles around the cell at integer
    /// coordinates `c` (any cell, occupied or not).
    #[inline]
    pub fn rows_around(&self, c: IVec3) -> Rows {
        let mut rows = [(0u32, 0u32); 9];
        let mut r = 0;
        for dz in -1..=1 {
            if c.z + dz < self.z_range.0 || c.z + dz > self.z_range.1 {
                r += 3; // no occupied cell in that layer: its three rows stay empty
                continue;
            }
            if !self.dense.is_empty() {
                // the occupied cells among x-1, x, x+1 of a row are consecutive in key order
                for dy in -1..=1 {
                    let row = |dx: i32| self.dense_cell(IVec3::new(c.x + dx, c.y + dy, c.z + dz));
                    let first = row(-1).or_else(|| row(0)).or_else(|| row(1));
                    let last = row(1).or_else(|| row(0)).or_else(|| row(-1));
                    if let (Some(a), Some(b)) = (first, last) {
                        rows[r] = (self.cell_start[a], self.cell_start[b + 1]);
                    }
                    r += 1;
                }
                continue;
            }
            for dy in -1..=1 {
                let lo = cell_key(IVec3::new(c.x - 1, c.y + dy, c.z + dz));
                let hi = lo + 2;
                let a = self.cell_keys.partition_point(|&k| k < lo);
                // at most three cells of a row follow
                let mut b = a;
                while b < self.cell_keys.len() && self.cell_keys[b] <= hi {
                    b += 1;
                }
                rows[r] = (self.cell_start.get(a).copied().unwrap_or(0), self.cell_start.get(b).copied().unwrap_or(0));
                r += 1;
            }
        }
        rows
    }

    /// The 9 row ranges of this grid's particles around its occupied cell `c`
    /// (those [`Self::for_each_within`] scans for a point in that cell).
    #[inline]
    pub fn rows_around_cell(&self, c: usize) -> Rows {
        self.rows_around(key_coord(self.cell_keys[c]))
    }

    /// Rows of `other`'s particles around every occupied cell of `self`
    /// (both grids must use the same cell size).
    pub fn rows_for_cells(&self, other: &CellGrid, out: &mut Vec<Rows>) {
        debug_assert_eq!(self.h, other.h);
        out.clear();
        out.par_extend(self.cell_keys.par_iter().map(|&key| other.rows_around(key_coord(key))));
    }

    /// Visit every particle of this grid in the cells overlapping the box
    /// `[lo, hi]` (a superset of the particles inside it), row by row; `f` gets
    /// the sorted index.
    pub fn for_each_in_box(&self, lo: Vec3, hi: Vec3, mut f: impl FnMut(usize)) {
        let (a, b) = (cell_coord(lo, self.inv_h), cell_coord(hi, self.inv_h));
        for z in a.z..=b.z {
            for y in a.y..=b.y {
                let k0 = cell_key(IVec3::new(a.x, y, z));
                let k1 = cell_key(IVec3::new(b.x, y, z));
                let s = self.cell_keys.partition_point(|&k| k < k0);
                let e = self.cell_keys.partition_point(|&k| k <= k1);
                if s < e {
                    for j in self.cell_start[s] as usize..self.cell_start[e] as usize {
                        f(j);
                    }
                }
            }
        }
    }

    /// Visit every particle of this grid within `radius <= h` of `q` (strictly
    /// closer than `radius`); `sorted_pos` are the positions in sorted order.
    pub fn for_each_within(&self, sorted_pos: &[Vec3], q: Vec3, radius: f32, mut f: impl FnMut(usize, f32)) {
        debug_assert!(radius <= self.h * (1.0 + 1e-6));
        let r2 = radius * radius;
        for (a, b) in self.rows_around(cell_coord(q, self.inv_h)) {
            for j in a as usize..b as usize {
                let d2 = (sorted_pos[j] - q).length_squared();
                if d2 < r2 {
                    f(j, d2);
                }
            }
        }
    }
}

/// Inverse of [`cell_key`].
#[inline]
pub fn key_coord(key: u64) -> IVec3 {
    let mask = (1u64 << BITS) - 1;
    let f = |v: u64| (v & mask) as i32 - OFFSET;
    IVec3::new(f(key), f(key >> BITS), f(key >> (2 * BITS)))
}

/// Reorder `src` by `perm` into `dst` (`dst[k] = src[perm[k]]`), in parallel.
pub fn permute<T: Copy + Send + Sync>(perm: &[u32], src: &[T], dst: &mut Vec<T>) {
    dst.clear();
    dst.par_extend(perm.par_iter().map(|&i| src[i as usize]));
}

/// Reorder `v` in place by `perm`, using `tmp` as scratch.
pub fn permute_in_place<T: Copy + Send + Sync>(perm: &[u32], v: &mut Vec<T>, tmp: &mut Vec<T>) {
    permute(perm, v, tmp);
    std::mem::swap(v, tmp);
}

/// Naive O(n) reference: indices of all points strictly closer than `radius` to `q`.
pub fn naive_neighbors(pos: &[Vec3], q: Vec3, radius: f32) -> Vec<usize> {
    let r2 = radius * radius;
    pos.iter().enumerate().filter(|(_, &p)| (p - q).length_squared() < r2).map(|(i, _)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn sorted_neighbors(grid: &CellGrid, sorted: &[Vec3], q: Vec3, h: f32) -> Vec<usize> {
        let perm = grid.permutation();
        let mut v = Vec::new();
        grid.for_each_within(sorted, q, h, |j, _| v.push(perm[j] as usize));
        v.sort_unstable();
        v
    }

    #[test]
    fn box_query_covers_every_point_in_the_box() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let pos: Vec<Vec3> =
            (0..2000).map(|_| Vec3::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0))).collect();
        let mut grid = CellGrid::new(0.17);
        grid.build(&pos);
        let perm = grid.permutation().to_vec();
        for _ in 0..50 {
            let c = Vec3::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0));
            let e = Vec3::new(rng.random_range(0.0..0.6), rng.random_range(0.0..0.6), rng.random_range(0.0..0.6));
            let (lo, hi) = (c - e, c + e);
            let mut got = Vec::new();
            grid.for_each_in_box(lo, hi, |j| got.push(perm[j] as usize));
            let mut uniq = got.clone();
            uniq.sort_unstable();
            uniq.dedup();
            assert_eq!(uniq.len(), got.len(), "a particle visited twice");
            for (i, p) in pos.iter().enumerate() {
                if p.cmpge(lo).all() && p.cmple(hi).all() {
                    assert!(uniq.binary_search(&i).is_ok(), "missed {i}");
                }
            }
        }
    }

    #[test]
    fn key_roundtrip_and_row_contiguity() {
        for c in [IVec3::new(0, 0, 0), IVec3::new(-5, 7, -3), IVec3::new(1000, -2000, 30)] {
            assert_eq!(key_coord(cell_key(c)), c);
            assert_eq!(cell_key(c + IVec3::X), cell_key(c) + 1);
        }
    }

    #[test]
    fn queries_equal_naive_on_random_sets() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        for &(n, h) in &[(10usize, 0.3f32), (500, 0.1), (3000, 0.05)] {
            let pos: Vec<Vec3> =
                (0..n).map(|_| Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-0.5..0.5), rng.random_range(0.0..0.3))).collect();
            let mut grid = CellGrid::new(h);
            grid.build(&pos);
            let mut sorted = Vec::new();
            permute(grid.permutation(), &pos, &mut sorted);
            for q in pos.iter().take(200) {
                assert_eq!(sorted_neighbors(&grid, &sorted, *q, h), naive_neighbors(&pos, *q, h));
            }
        }
    }

    #[test]
    fn boundary_distances_at_h() {
        // points placed at 0.9999 h, h and 1.0001 h in many directions, across cell faces
        let h = 0.1f32;
        let q = Vec3::new(0.0501, -0.0303, 0.2);
        let mut pos = vec![q];
        for k in 0..26 {
            let dir = Vec3::new((k % 3) as f32 - 1.0, ((k / 3) % 3) as f32 - 1.0, (k / 9) as f32 - 1.0 + 0.3).normalize();
            for f in [0.9999f32, 1.0, 1.0001] {
                pos.push(q + dir * (h * f));
            }
        }
        let mut grid = CellGrid::new(h);
        grid.build(&pos);
        let mut sorted = Vec::new();
        permute(grid.permutation(), &pos, &mut sorted);
        let got = sorted_neighbors(&grid, &sorted, q, h);
        let want = naive_neighbors(&pos, q, h);
        assert_eq!(got, want);
        // every 0.9999 h point is in, every 1.0001 h point is out
        for k in 0..26 {
            assert!(want.contains(&(1 + 3 * k)));
            assert!(!want.contains(&(3 + 3 * k)));
        }
    }

    #[test]
    fn rows_for_cells_cover_all_neighbours() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let pos: Vec<Vec3> =
            (0..2000).map(|_| Vec3::new(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0), rng.random_range(0.0..0.2))).collect();
        let other: Vec<Vec3> = (0..800).map(|_| Vec3::new(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0), 0.0)).collect();
        let h = 0.07;
        let (mut g, mut go) = (CellGrid::new(h), CellGrid::new(h));
        g.build(&pos);
        go.build(&other);
        let (mut sp, mut so) = (Vec::new(), Vec::new());
        permute(g.permutation(), &pos, &mut sp);
        permute(go.permutation(), &other, &mut so);
        let mut rows = Vec::new();
        g.rows_for_cells(&go, &mut rows);
        for (k, &p) in sp.iter().enumerate() {
            let mut got: Vec<usize> = Vec::new();
            for (a, b) in rows[g.particle_cell(k)] {
                for j in a as usize..b as usize {
                    if (so[j] - p).length_squared() < h * h {
                        got.push(go.permutation()[j] as usize);
                    }
                }
            }
            got.sort_unstable();
            assert_eq!(got, naive_neighbors(&other, p, h));
        }
    }
}
