//! The fused stage kernel (issue 16): reconstruction, face fluxes and the
//! cell update row by row in blocks of rows, so that no face array of the
//! whole grid is ever written to memory. Each block sweeps its rows upward,
//! computing the face states of one row ahead and carrying the flux through
//! the face between two rows from one row to the next; only the first row of
//! a block computes its south face again (the same inputs, so the same bits,
//! as the block below).
//!
//! Rows are held as arrays of each quantity (structure of arrays) and every
//! inner loop is written with selects, no branch, so that it vectorises: the
//! interior of a row in one pass, then the faces next to a building or on
//! the domain's edge again through the scalar [`ShallowWater::face`]. The
//! block is compiled twice, for the baseline x86-64 and for AVX2, chosen at
//! run time; both do the same IEEE operations in the same order (no fused
//! multiply-add), so they give the same bits.

use super::boundary::{self, SideBc};
use super::reconstruct::minmod;
use super::riemann::{face_flux, face_flux4, FaceFlux, Side};
use super::ShallowWater;
use rayon::prelude::*;
use std::cell::RefCell;

/// A face state [h, z, u, v] in the frame of an x face (normal u) and of a y face (normal v).
#[inline(always)]
fn x_side(s: [f64; 4]) -> Side {
    Side { h: s[0], z: s[1], un: s[2], ut: s[3] }
}
#[inline(always)]
fn y_side(s: [f64; 4]) -> Side {
    Side { h: s[0], z: s[1], un: s[3], ut: s[2] }
}

const NONE: FaceFlux = FaceFlux { left: [0.0; 3], right: [0.0; 3] };
/// Rows per task.
const BLOCK: usize = 16;
/// The faces of a cell, in [`RowFaces`].
const W: usize = 0;
const E: usize = 1;
const S: usize = 2;
const N: usize = 3;

/// Face states of one row: `f[face][q][i]`, face W/E/S/N, q = h, z, u, v [m, m, m/s, m/s].
#[derive(Debug, Clone, Default)]
struct RowFaces {
    f: [[Vec<f64>; 4]; 4],
}

impl RowFaces {
    fn resize(&mut self, nx: usize) {
        self.f.iter_mut().flatten().for_each(|v| v.resize(nx, 0.0));
    }
    #[inline(always)]
    fn state(&self, face: usize, i: usize) -> [f64; 4] {
        let f = &self.f[face];
        [f[0][i], f[1][i], f[2][i], f[3][i]]
    }
}

/// Fluxes through a row of faces: mass, normal momentum out of the cell
/// below/left (`lo`) and into the cell above/right (`hi`), tangential momentum.
#[derive(Debug, Clone, Default)]
struct RowFlux {
    mass: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    tang: Vec<f64>,
}

impl RowFlux {
    fn resize(&mut self, n: usize) {
        for v in [&mut self.mass, &mut self.lo, &mut self.hi, &mut self.tang] {
            v.resize(n, 0.0);
        }
    }
    /// Store a flux of the scalar path; `left_open`: the cell below/left of
    /// the face is water (then its side's mass and tangential flux are the
    /// ones a cell reads, else the other side's).
    #[inline(always)]
    fn set(&mut self, i: usize, f: FaceFlux, left_open: bool) {
        let side = if left_open { f.left } else { f.right };
        self.mass[i] = side[0];
        self.lo[i] = f.left[1];
        self.hi[i] = f.right[1];
        self.tang[i] = side[2];
    }
}

/// The scratch rows of one worker thread, kept between stages.
#[derive(Debug, Default)]
struct Scratch {
    /// h, η, u, v [m, m, m/s, m/s] of rows r in slot r % 4.
    prim: [[Vec<f64>; 4]; 4],
    rows: [RowFaces; 3],
    south: RowFlux,
    north: RowFlux,
    xf: RowFlux,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// What the stage writes: `out = base + dt L(inp)`, or with `heun`
/// `out = (base + inp + dt L(inp)) / 2` (h, hu, hv [m, m²/s, m²/s]).
pub(super) struct Stage<'a> {
    pub(super) base: [&'a [f64]; 3],
    pub(super) inp: [&'a [f64]; 3],
    pub(super) dt: f64,
    pub(super) heun: bool,
    pub(super) t: f64,
}

/// What a block of rows reads besides the stage (the same for every block).
struct BlockCtx {
    g: f64,
    inv: f64,
    half: f64,
    q: [f64; 4],
}

impl ShallowWater {
    /// [h, η, u, v] of the cells `pa..=pb` of row `j` of `(h, hu, hv)` into `out`.
    #[inline(always)]
    fn prim_row(&self, inp: [&[f64]; 3], j: usize, (pa, pb): (usize, usize), out: &mut [Vec<f64>; 4]) {
        let dry = self.params.dry_depth;
        let k0 = j * self.nx + pa;
        let len = pb - pa + 1;
        let (h, hu, hv, bed) = (&inp[0][k0..k0 + len], &inp[1][k0..k0 + len], &inp[2][k0..k0 + len], &self.bed[k0..k0 + len]);
        let [ph, pe, pu, pv] = out;
        let (ph, pe, pu, pv) = (&mut ph[pa..=pb], &mut pe[pa..=pb], &mut pu[pa..=pb], &mut pv[pa..=pb]);
        for t in 0..len {
            let d = h[t];
            let r = d.recip();
            let wet = d > dry;
            ph[t] = d;
            pe[t] = d + bed[t];
            pu[t] = if wet { hu[t] * r } else { 0.0 };
            pv[t] = if wet { hv[t] * r } else { 0.0 };
        }
    }

    /// The face states of the cells `fa..=fb` of row `j`, from the primitives
    /// of rows j, j − 1 and j + 1 (`pc`, `ps`, `pn`: the row itself where
    /// there is none), cells `fa − 1 ..= fb + 1` (MUSCL with minmod
    /// slopes of h, η, u, v; the face bed is η − h: Audusse et al. 2004, §4),
    /// flat at first order (`half` = 0). A missing neighbour (a wall, a
    /// building, the domain's edge) reads as the cell itself, so its one-sided
    /// difference and the minmod slope are zero.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn row_faces(&self, [pc, ps, pn]: [[&[f64]; 4]; 3], j: usize, fa: usize, fb: usize, half: f64, out: &mut RowFaces) {
        let (nx, ny) = (self.nx, self.ny);
        let r = j * nx;
        let rs = if j > 0 { r - nx } else { r };
        let rn = if j + 1 < ny { r + nx } else { r };
        let bl = &self.blocked;
        // the cells with both row neighbours inside the domain, then each edge
        // cell, whose missing row neighbour is itself: (first, last, west
        // neighbour is itself, east neighbour is itself)
        let spans = [(fa.max(1), fb.min(nx.saturating_sub(2)), false, false), (0, 0, true, nx == 1), (nx - 1, nx - 1, nx == 1, true)];
        for (n, &(a, b, w_self, e_self)) in spans.iter().enumerate() {
            let wanted = match n {
                0 => a <= b && b + 1 < nx && a > 0,
                1 => fa == 0,
                _ => fb == nx - 1 && nx > 1,
            };
            if !wanted {
                continue;
            }
            let len = b - a + 1;
            let c0 = r + a;
            let w0 = if w_self { c0 } else { c0 - 1 };
            let e0 = if e_self { c0 } else { c0 + 1 };
            let (s0, n0) = (rs + a, rn + a);
            let (bw, be) = (&bl[w0..w0 + len], &bl[e0..e0 + len]);
            let (bs, bn) = (&bl[s0..s0 + len], &bl[n0..n0 + len]);
            // the same cells in the rows' own indices
            let (c1, w1, e1) = (a, w0 - r, e0 - r);
            for q in 0..4 {
                let (pc, pw, pe) = (&pc[q][c1..c1 + len], &pc[q][w1..w1 + len], &pc[q][e1..e1 + len]);
                let (ps, pn) = (&ps[q][a..a + len], &pn[q][a..a + len]);
                let [fw, fe, fs, fn_] = &mut out.f;
                let (fw, fe, fs, fn_) = (&mut fw[q][a..=b], &mut fe[q][a..=b], &mut fs[q][a..=b], &mut fn_[q][a..=b]);
                for t in 0..len {
                    let c = pc[t];
                    let w = if bw[t] { c } else { pw[t] };
                    let e = if be[t] { c } else { pe[t] };
                    let s = if bs[t] { c } else { ps[t] };
                    let n = if bn[t] { c } else { pn[t] };
                    let dx = half * minmod(c - w, e - c);
                    let dy = half * minmod(c - s, n - c);
                    (fw[t], fe[t], fs[t], fn_[t]) = (c - dx, c + dx, c - dy, c + dy);
                }
            }
            // h ≥ 0 at the faces, and the face bed z = η − h
            let [fw, fe, fs, fn_] = &mut out.f;
            for f in [fw, fe, fs, fn_] {
                let [h, z, _, _] = f;
                for (h, z) in h[a..=b].iter_mut().zip(z[a..=b].iter_mut()) {
                    *h = h.max(0.0);
                    *z -= *h;
                }
            }
        }
    }

    /// The value a boundary face of a side carries: an inflow's unit discharge
    /// `q` [m²/s]; a free outflow's bed slope down towards the side [-] at the
    /// edge cell `k` (`step`: the index offset to the cell inside it; `cells`:
    /// the grid's cells along the side's normal), from the two cells' beds (0
    /// with the inner one blocked or uphill of it, or no inner one).
    #[inline]
    fn side_value(&self, bc: &SideBc, q: f64, k: usize, step: isize, cells: usize) -> f64 {
        match bc {
            SideBc::Outflow => {
                // (a grid one cell along the side's normal has no cell inside the edge one)
                let inner = (k as isize + step) as usize;
                if cells < 2 || inner >= self.bed.len() || self.blocked[inner] {
                    0.0
                } else {
                    ((self.bed[inner] - self.bed[k]) / self.cell).max(0.0)
                }
            }
            _ => q,
        }
    }

    /// The flux through a face between the states below/left (`a`) and
    /// above/right (`b`) of it (None: no water cell there; `lo`/`hi`: the side
    /// condition and its value, [`Self::side_value`], when that is the domain's edge).
    #[inline]
    fn face(&self, a: Option<[f64; 4]>, b: Option<[f64; 4]>, lo: (&SideBc, f64), hi: (&SideBc, f64), normal_x: bool, t: f64) -> FaceFlux {
        let g = self.params.gravity;
        let side = |s: [f64; 4]| if normal_x { x_side(s) } else { y_side(s) };
        match (a, b) {
            (Some(l), Some(r)) => face_flux(side(l), side(r), g),
            (Some(l), None) => {
                let s = side(l);
                if let SideBc::Inflow { .. } = hi.0 {
                    return boundary::inflow_flux(hi.1, s.h, -1.0, g);
                }
                let (h, z, un, ut) = boundary::ghost(hi.0, (s.h, s.z, s.un, s.ut), t, g, hi.1, self.params.manning);
                face_flux(s, Side { h, z, un, ut }, g)
            }
            (None, Some(r)) => {
                let s = side(r);
                if let SideBc::Inflow { .. } = lo.0 {
                    return boundary::inflow_flux(lo.1, s.h, 1.0, g);
                }
                let (h, z, un, ut) = boundary::ghost(lo.0, (s.h, s.z, -s.un, s.ut), t, g, lo.1, self.params.manning);
                face_flux(Side { h, z, un: -un, ut }, s, g)
            }
            (None, None) => NONE,
        }
    }

    /// The columns of the block of rows `j0..j1` whose cells this stage can
    /// change, or None when none can (the block is skipped). A cell changes
    /// only when it or a neighbour holds water (a dry cell's face depths are
    /// zero whatever its neighbours: the minmod slope of h next to a dry cell
    /// is zero, and the flux between two zero-depth faces is zero), or when a
    /// side brings water in (an inflow with discharge, a level above the bed
    /// of its edge cells). So: the wet cells of rows `j0 − 2 ..= j1 + 1`,
    /// widened by two columns (one more than the stencil needs), the whole row
    /// on a side that brings water.
    fn window(&self, h: &[f64], j0: usize, j1: usize, q: [f64; 4], t: f64) -> Option<(usize, usize)> {
        let (nx, ny) = (self.nx, self.ny);
        let (mut a, mut b) = (usize::MAX, 0usize);
        for j in j0.saturating_sub(2)..(j1 + 2).min(ny) {
            let row = &h[j * nx..(j + 1) * nx];
            if let Some(i) = row.iter().position(|&d| d > 0.0) {
                a = a.min(i);
                b = b.max(row.iter().rposition(|&d| d > 0.0).unwrap_or(i));
            }
        }
        let quiet = |bc: &SideBc, q: f64, cells: &mut dyn Iterator<Item = usize>| match bc {
            SideBc::Wall | SideBc::Outflow => true,
            SideBc::Inflow { .. } => q <= 0.0,
            SideBc::Level { level } => {
                let eta = level.at(t);
                for k in cells {
                    if !self.blocked[k] && eta > self.bed[k] {
                        return false;
                    }
                }
                true
            }
        };
        let sides = &self.boundaries;
        if (j0 == 0 && !quiet(&sides.south, q[2], &mut (0..nx)))
            || (j1 == ny && !quiet(&sides.north, q[3], &mut (0..nx).map(|i| (ny - 1) * nx + i)))
        {
            return Some((0, nx - 1));
        }
        if !quiet(&sides.west, q[0], &mut (j0..j1).map(|j| j * nx)) {
            a = 0;
        }
        if !quiet(&sides.east, q[1], &mut (j0..j1).map(|j| j * nx + nx - 1)) {
            a = a.min(nx - 1);
            b = nx - 1;
        }
        (a != usize::MAX).then(|| (a.saturating_sub(2), (b + 2).min(nx - 1)))
    }
}

impl ShallowWater {
    /// One stage over the whole grid into `out` (h, hu, hv); returns the volume
    /// rates in and out through the domain's edge [m³/s].
    pub(super) fn stage(&self, st: &Stage, out: [&mut [f64]; 3]) -> (f64, f64) {
        let nx = self.nx;
        let ctx = BlockCtx {
            g: self.params.gravity,
            inv: self.cell.recip(),
            half: if self.params.second_order { 0.5 } else { 0.0 },
            q: self.inflow_unit_discharge(st.t),
        };
        let avx2 = avx2() && !self.baseline_isa;
        let [oh, ou, ov] = out;
        let rates: Vec<(f64, f64)> = oh
            .par_chunks_mut(nx * BLOCK)
            .zip(ou.par_chunks_mut(nx * BLOCK))
            .zip(ov.par_chunks_mut(nx * BLOCK))
            .enumerate()
            .map(|(blk, ((oh, ou), ov))| {
                SCRATCH.with_borrow_mut(|sc| {
                    #[cfg(target_arch = "x86_64")]
                    if avx2 {
                        // SAFETY: the CPU has AVX2 (checked at run time)
                        return unsafe { self.block_avx2(st, &ctx, blk, [oh, ou, ov], sc) };
                    }
                    let _ = avx2;
                    self.block(st, &ctx, blk, [oh, ou, ov], sc)
                })
            })
            .collect();
        rates.iter().fold((0.0, 0.0), |(a, b), &(i, o)| (a + i, b + o))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2(&self, st: &Stage, ctx: &BlockCtx, blk: usize, out: [&mut [f64]; 3], sc: &mut Scratch) -> (f64, f64) {
        self.block(st, ctx, blk, out, sc)
    }

    /// The fluxes through the faces south of row `j` (faces `ia..=ib`),
    /// given the face states of rows j − 1 (`below`) and j (`here`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn y_fluxes(
        &self,
        st: &Stage,
        ctx: &BlockCtx,
        below: &RowFaces,
        here: &RowFaces,
        j: usize,
        (ia, ib): (usize, usize),
        out: &mut RowFlux,
    ) {
        let (nx, ny, g) = (self.nx, self.ny, ctx.g);
        let blocked = &self.blocked;
        if j > 0 && j < ny {
            let len = ib - ia + 1;
            let (bh, bz, bu, bv) = (&below.f[N][0][ia..], &below.f[N][1][ia..], &below.f[N][2][ia..], &below.f[N][3][ia..]);
            let (hh, hz, hu, hv) = (&here.f[S][0][ia..], &here.f[S][1][ia..], &here.f[S][2][ia..], &here.f[S][3][ia..]);
            let (m, lo, hi, tg) = (&mut out.mass[ia..], &mut out.lo[ia..], &mut out.hi[ia..], &mut out.tang[ia..]);
            for t in 0..len {
                [m[t], lo[t], hi[t], tg[t]] = face_flux4([bh[t], bz[t], bv[t], bu[t]], [hh[t], hz[t], hv[t], hu[t]], g);
            }
        }
        let wall = SideBc::Wall;
        for i in ia..=ib {
            let a = j > 0 && !blocked[(j - 1) * nx + i];
            let c = j < ny && !blocked[j * nx + i];
            if !(a && c) {
                let b = &self.boundaries;
                let lo = if j == 0 { (&b.south, self.side_value(&b.south, ctx.q[2], i, nx as isize, ny)) } else { (&wall, 0.0) };
                let hi = if j == ny {
                    (&b.north, self.side_value(&b.north, ctx.q[3], (ny - 1) * nx + i, -(nx as isize), ny))
                } else {
                    (&wall, 0.0)
                };
                let f = self.face(a.then(|| below.state(N, i)), c.then(|| here.state(S, i)), lo, hi, false, st.t);
                out.set(i, f, a);
            }
        }
    }

    /// The rows `blk·BLOCK ..` of the stage into `out` (those rows of h, hu, hv);
    /// returns the volume rates in and out through the domain's edge [m³/s].
    #[inline(always)]
    fn block(&self, st: &Stage, ctx: &BlockCtx, blk: usize, out: [&mut [f64]; 3], sc: &mut Scratch) -> (f64, f64) {
        let (nx, ny) = (self.nx, self.ny);
        let BlockCtx { g, inv, half, q } = *ctx;
        let [qw, qe, _, _] = q;
        let b = &self.boundaries;
        let wall = SideBc::Wall;
        let blocked = &self.blocked;
        let [oh, ou, ov] = out;
        let j0 = blk * BLOCK;
        let j1 = (j0 + BLOCK).min(ny);
        let window = if self.full_sweep { Some((0, nx - 1)) } else { self.window(st.inp[0], j0, j1, q, st.t) };
        let Some((ia, ib)) = window else {
            unchanged(st, j0 * nx, [oh, ou, ov], 0, (j1 - j0) * nx);
            return (0.0, 0.0);
        };
        // the cells whose face states the window's fluxes read
        let (fa, fb) = (ia.saturating_sub(1), (ib + 1).min(nx - 1));
        let (mut inflow, mut outflow) = (0.0, 0.0);
        let mut edge = |m: f64| {
            if m > 0.0 {
                inflow += m * self.cell;
            } else {
                outflow -= m * self.cell;
            }
        };
        let Scratch { prim, rows, south, north, xf } = sc;
        prim.iter_mut().flatten().for_each(|v| v.resize(nx, 0.0));
        rows.iter_mut().for_each(|r| r.resize(nx));
        south.resize(nx);
        north.resize(nx);
        xf.resize(nx + 1);
        // the primitives of rows j0 − 2 ..= j1 + 1, cells fa − 1 ..= fb + 1, each
        // computed once per block in a ring of four rows
        let cells = (fa.saturating_sub(1), (fb + 1).min(nx - 1));
        for r in j0.saturating_sub(2)..(j0 + 2).min(ny) {
            self.prim_row(st.inp, r, cells, &mut prim[r % 4]);
        }
        let around = |j: usize| (j, if j > 0 { j - 1 } else { j }, if j + 1 < ny { j + 1 } else { j });
        let slot = |j: usize| j % 3;
        if j0 > 0 {
            self.row_faces(rows3(prim, around(j0 - 1)), j0 - 1, fa, fb, half, &mut rows[slot(j0 - 1)]);
        }
        self.row_faces(rows3(prim, around(j0)), j0, fa, fb, half, &mut rows[slot(j0)]);
        {
            let below = if j0 > 0 { &rows[slot(j0 - 1)] } else { &rows[slot(j0)] };
            self.y_fluxes(st, ctx, below, &rows[slot(j0)], j0, (ia, ib), south);
        }
        if j0 == 0 {
            south.mass[ia..=ib].iter().for_each(|&m| edge(m));
        }
        for j in j0..j1 {
            if j + 2 < ny {
                self.prim_row(st.inp, j + 2, cells, &mut prim[(j + 2) % 4]);
            }
            if j + 1 < ny {
                self.row_faces(rows3(prim, around(j + 1)), j + 1, fa, fb, half, &mut rows[slot(j + 1)]);
            }
            let here = &rows[slot(j)];
            let above = if j + 1 < ny { &rows[slot(j + 1)] } else { here };
            self.y_fluxes(st, ctx, here, above, j + 1, (ia, ib), north);
            if j + 1 == ny {
                north.mass[ia..=ib].iter().for_each(|&m| edge(-m));
            }
            // the x faces ia..=ib+1 of row j: the interior ones in one pass
            // (faces outside the window are never read)
            let (a, z) = (ia.max(1), (ib + 1).min(nx - 1));
            if a <= z {
                let len = z - a + 1;
                let e = &here.f[E];
                let w = &here.f[W];
                let (lh, lz, lu, lv) = (&e[0][a - 1..], &e[1][a - 1..], &e[2][a - 1..], &e[3][a - 1..]);
                let (rh, rz, ru, rv) = (&w[0][a..], &w[1][a..], &w[2][a..], &w[3][a..]);
                let (m, lo, hi, tg) = (&mut xf.mass[a..], &mut xf.lo[a..], &mut xf.hi[a..], &mut xf.tang[a..]);
                for t in 0..len {
                    [m[t], lo[t], hi[t], tg[t]] = face_flux4([lh[t], lz[t], lu[t], lv[t]], [rh[t], rz[t], ru[t], rv[t]], g);
                }
            }
            for i in ia..=ib + 1 {
                let a = i > 0 && !blocked[j * nx + i - 1];
                let c = i < nx && !blocked[j * nx + i];
                if !(a && c) {
                    let lo = if i == 0 { (&b.west, self.side_value(&b.west, qw, j * nx, 1, nx)) } else { (&wall, 0.0) };
                    let hi = if i == nx { (&b.east, self.side_value(&b.east, qe, j * nx + nx - 1, -1, nx)) } else { (&wall, 0.0) };
                    let f = self.face(a.then(|| here.state(E, i - 1)), c.then(|| here.state(W, i)), lo, hi, true, st.t);
                    xf.set(i, f, a);
                }
            }
            if ia == 0 {
                edge(xf.mass[0]);
            }
            if ib == nx - 1 {
                edge(-xf.mass[nx]);
            }
            let r0 = (j - j0) * nx;
            unchanged(st, j0 * nx, [oh, ou, ov], r0, r0 + ia);
            unchanged(st, j0 * nx, [oh, ou, ov], r0 + ib + 1, r0 + nx);
            // the cell update of the window, in one pass
            let len = ib - ia + 1;
            let k0 = j * nx + ia;
            let (xm, xlo, xhi, xtg) = (&xf.mass[ia..=ib + 1], &xf.lo[ia..=ib + 1], &xf.hi[ia..=ib + 1], &xf.tang[ia..=ib + 1]);
            let (sm, shi, stg) = (&south.mass[ia..=ib], &south.hi[ia..=ib], &south.tang[ia..=ib]);
            let (nm, nlo, ntg) = (&north.mass[ia..=ib], &north.lo[ia..=ib], &north.tang[ia..=ib]);
            let f = &here.f;
            let (hw, he, hs, hn) = (&f[W][0][ia..=ib], &f[E][0][ia..=ib], &f[S][0][ia..=ib], &f[N][0][ia..=ib]);
            let (zw, ze, zs, zn) = (&f[W][1][ia..=ib], &f[E][1][ia..=ib], &f[S][1][ia..=ib], &f[N][1][ia..=ib]);
            let bk = &blocked[k0..k0 + len];
            let base = [&st.base[0][k0..k0 + len], &st.base[1][k0..k0 + len], &st.base[2][k0..k0 + len]];
            let inp = [&st.inp[0][k0..k0 + len], &st.inp[1][k0..k0 + len], &st.inp[2][k0..k0 + len]];
            let (oh, ou, ov) = (&mut oh[r0 + ia..r0 + ia + len], &mut ou[r0 + ia..r0 + ia + len], &mut ov[r0 + ia..r0 + ia + len]);
            let (dt, heun, src) = (st.dt, st.heun, half > 0.0);
            for t in 0..len {
                // x faces carry (mass, x-mom, y-mom), y faces (mass, y-mom, x-mom)
                let d0 = -(xm[t + 1] - xm[t]) * inv - (nm[t] - sm[t]) * inv;
                let mut d1 = -(xlo[t + 1] - xhi[t]) * inv - (ntg[t] - stg[t]) * inv;
                let mut d2 = -(xtg[t + 1] - xtg[t]) * inv - (nlo[t] - shi[t]) * inv;
                if src {
                    // the centred bed source of the second-order scheme (Audusse et al. 2004, eq. 3.11)
                    d1 += 0.5 * g * (hw[t] + he[t]) * (zw[t] - ze[t]) * inv;
                    d2 += 0.5 * g * (hs[t] + hn[t]) * (zs[t] - zn[t]) * inv;
                }
                let (nh, nu, nv) = if heun {
                    (
                        0.5 * (base[0][t] + inp[0][t] + dt * d0),
                        0.5 * (base[1][t] + inp[1][t] + dt * d1),
                        0.5 * (base[2][t] + inp[2][t] + dt * d2),
                    )
                } else {
                    (base[0][t] + dt * d0, base[1][t] + dt * d1, base[2][t] + dt * d2)
                };
                (oh[t], ou[t], ov[t]) = if bk[t] { (0.0, 0.0, 0.0) } else { (nh, nu, nv) };
            }
            std::mem::swap(south, north);
        }
        (inflow, outflow)
    }
}

/// The primitives of rows `(j, j − 1, j + 1)` from the ring (slot r % 4).
#[inline(always)]
fn rows3(prim: &[[Vec<f64>; 4]; 4], (c, s, n): (usize, usize, usize)) -> [[&[f64]; 4]; 3] {
    let row = |r: usize| {
        let p = &prim[r % 4];
        [&p[0][..], &p[1][..], &p[2][..], &p[3][..]]
    };
    [row(c), row(s), row(n)]
}

/// Cells `r0..r1` of a block starting at cell `k0` that no flux reaches
/// (dry among dry, no water coming in): out = in, the same bits the full
/// sweep gives a dry cell.
#[inline(always)]
fn unchanged(st: &Stage, k0: usize, out: [&mut [f64]; 3], r0: usize, r1: usize) {
    let [oh, ou, ov] = out;
    if st.heun {
        for r in r0..r1 {
            oh[r] = 0.5 * (st.base[0][k0 + r] + st.inp[0][k0 + r]);
            ou[r] = 0.5 * (st.base[1][k0 + r] + st.inp[1][k0 + r]);
            ov[r] = 0.5 * (st.base[2][k0 + r] + st.inp[2][k0 + r]);
        }
    } else {
        oh[r0..r1].copy_from_slice(&st.base[0][k0 + r0..k0 + r1]);
        ou[r0..r1].copy_from_slice(&st.base[1][k0 + r0..k0 + r1]);
        ov[r0..r1].copy_from_slice(&st.base[2][k0 + r0..k0 + r1]);
    }
}

/// Whether this CPU runs the AVX2 build of the block (checked once).
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
