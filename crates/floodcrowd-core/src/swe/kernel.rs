//! The fused stage kernel (issue 16): reconstruction, face fluxes and the
//! cell update row by row in blocks of rows, so that no face array is ever
//! written to memory. Each block sweeps its rows upward, computing the face
//! states of one row ahead and carrying the flux through the face between two
//! rows from one row to the next; only the first row of a block computes its
//! south face again (the same inputs, so the same bits, as the block below).

use super::boundary::{self, SideBc};
use super::reconstruct::slope;
use super::riemann::{face_flux, FaceFlux, Side};
use super::ShallowWater;
use rayon::prelude::*;

/// Face states of one cell: [h, z, u, v] at its west, east, south and north faces.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Faces {
    pub(super) w: [f64; 4],
    pub(super) e: [f64; 4],
    pub(super) s: [f64; 4],
    pub(super) n: [f64; 4],
}

const NONE: FaceFlux = FaceFlux { left: [0.0; 3], right: [0.0; 3] };
/// Rows per task.
const BLOCK: usize = 8;

/// What the stage writes: `out = base + dt L(inp)`, or with `heun`
/// `out = (base + inp + dt L(inp)) / 2`.
pub(super) struct Stage<'a> {
    pub(super) prim: &'a [[f64; 4]],
    pub(super) base: [&'a [f64]; 3],
    pub(super) inp: [&'a [f64]; 3],
    pub(super) dt: f64,
    pub(super) heun: bool,
    pub(super) t: f64,
}

impl ShallowWater {
    /// [h, η, u, v] of every cell of `(h, hu, hv)` into `prim`.
    pub(super) fn primitives(&self, h: &[f64], hu: &[f64], hv: &[f64], prim: &mut Vec<[f64; 4]>) {
        let dry = self.params.dry_depth;
        prim.resize(h.len(), [0.0; 4]);
        prim.par_iter_mut().enumerate().for_each(|(k, p)| {
            let d = h[k];
            let (u, v) = if d > dry { (hu[k] / d, hv[k] / d) } else { (0.0, 0.0) };
            *p = [d, d + self.bed[k], u, v];
        });
    }

    /// The face states of cell `k` (MUSCL with minmod slopes of h, η, u, v;
    /// the face bed is η − h: Audusse et al. 2004), flat at first order.
    #[inline]
    fn cell_faces(&self, prim: &[[f64; 4]], k: usize) -> Faces {
        let (nx, ny) = (self.nx, self.ny);
        let (i, j) = (k % nx, k / nx);
        let p = prim[k];
        let blocked = &self.blocked;
        let w = (i > 0 && !blocked[k - 1]).then(|| prim[k - 1]);
        let e = (i + 1 < nx && !blocked[k + 1]).then(|| prim[k + 1]);
        let s = (j > 0 && !blocked[k - nx]).then(|| prim[k - nx]);
        let n = (j + 1 < ny && !blocked[k + nx]).then(|| prim[k + nx]);
        let dry = |q: Option<[f64; 4]>| q.is_none_or(|q| q[0] <= 0.0);
        if !self.params.second_order || (p[0] <= 0.0 && dry(w) && dry(e) && dry(s) && dry(n)) {
            // first order, or dry among dry (no flux can cross any of its faces)
            let f = [p[0], p[1] - p[0], p[2], p[3]];
            return Faces { w: f, e: f, s: f, n: f };
        }
        let mut sx = [0.0; 4];
        let mut sy = [0.0; 4];
        for c in 0..4 {
            sx[c] = slope(w.map(|q| q[c]), p[c], e.map(|q| q[c]));
            sy[c] = slope(s.map(|q| q[c]), p[c], n.map(|q| q[c]));
        }
        let face = |d: &[f64; 4], sign: f64| {
            let h = (p[0] + sign * 0.5 * d[0]).max(0.0);
            let eta = p[1] + sign * 0.5 * d[1];
            [h, eta - h, p[2] + sign * 0.5 * d[2], p[3] + sign * 0.5 * d[3]]
        };
        Faces { w: face(&sx, -1.0), e: face(&sx, 1.0), s: face(&sy, -1.0), n: face(&sy, 1.0) }
    }

    /// The flux through a face between the states below/left (`a`) and
    /// above/right (`b`) of it (None: no water cell there; `lo`/`hi`: the side
    /// condition and inflow unit discharge when that is the domain's edge).
    #[inline]
    fn face(&self, a: Option<[f64; 4]>, b: Option<[f64; 4]>, lo: (&SideBc, f64), hi: (&SideBc, f64), normal_x: bool, t: f64) -> FaceFlux {
        let g = self.params.gravity;
        let side = |s: [f64; 4]| {
            if normal_x {
                Side { h: s[0], z: s[1], un: s[2], ut: s[3] }
            } else {
                Side { h: s[0], z: s[1], un: s[3], ut: s[2] }
            }
        };
        match (a, b) {
            (Some(l), Some(r)) => face_flux(side(l), side(r), g),
            (Some(l), None) => {
                let s = side(l);
                if let SideBc::Inflow { .. } = hi.0 {
                    return boundary::inflow_flux(hi.1, s.h, -1.0, g);
                }
                let (h, z, un, ut) = boundary::ghost(hi.0, s.h, s.z, s.un, s.ut, t, g);
                face_flux(s, Side { h, z, un, ut }, g)
            }
            (None, Some(r)) => {
                let s = side(r);
                if let SideBc::Inflow { .. } = lo.0 {
                    return boundary::inflow_flux(lo.1, s.h, 1.0, g);
                }
                let (h, z, un, ut) = boundary::ghost(lo.0, s.h, s.z, -s.un, s.ut, t, g);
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
    fn window(&self, prim: &[[f64; 4]], j0: usize, j1: usize, q: [f64; 4], t: f64) -> Option<(usize, usize)> {
        let (nx, ny) = (self.nx, self.ny);
        let (mut a, mut b) = (usize::MAX, 0usize);
        for j in j0.saturating_sub(2)..(j1 + 2).min(ny) {
            let row = &prim[j * nx..(j + 1) * nx];
            if let Some(i) = row.iter().position(|p| p[0] > 0.0) {
                a = a.min(i);
                b = b.max(row.iter().rposition(|p| p[0] > 0.0).unwrap_or(i));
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

    /// One stage over the whole grid into `out` (h, hu, hv); returns the volume
    /// rates in and out through the domain's edge [m³/s].
    pub(super) fn stage(&self, st: &Stage, out: [&mut [f64]; 3]) -> (f64, f64) {
        let (nx, ny) = (self.nx, self.ny);
        let g = self.params.gravity;
        let inv = self.cell.recip();
        let second = self.params.second_order;
        let b = &self.boundaries;
        let [qw, qe, qs, qn] = self.inflow_unit_discharge(st.t);
        let wall = SideBc::Wall;
        let prim = st.prim;
        let open = |k: usize| !self.blocked[k];
        let [oh, ou, ov] = out;
        let rates: Vec<(f64, f64)> = oh
            .par_chunks_mut(nx * BLOCK)
            .zip(ou.par_chunks_mut(nx * BLOCK))
            .zip(ov.par_chunks_mut(nx * BLOCK))
            .enumerate()
            .map(|(blk, ((oh, ou), ov))| {
                let j0 = blk * BLOCK;
                let j1 = (j0 + BLOCK).min(ny);
                // dry among dry with no water coming in: no flux, out = in (the
                // same bits the full sweep gives a dry cell)
                let unchanged = |oh: &mut [f64], ou: &mut [f64], ov: &mut [f64], r: usize| {
                    let k = j0 * nx + r;
                    if st.heun {
                        oh[r] = 0.5 * (st.base[0][k] + st.inp[0][k]);
                        ou[r] = 0.5 * (st.base[1][k] + st.inp[1][k]);
                        ov[r] = 0.5 * (st.base[2][k] + st.inp[2][k]);
                    } else {
                        (oh[r], ou[r], ov[r]) = (st.base[0][k], st.base[1][k], st.base[2][k]);
                    }
                };
                let window = if self.full_sweep { Some((0, nx - 1)) } else { self.window(prim, j0, j1, [qw, qe, qs, qn], st.t) };
                let Some((ia, ib)) = window else {
                    for r in 0..(j1 - j0) * nx {
                        unchanged(oh, ou, ov, r);
                    }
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
                let row_faces = |j: usize| -> Vec<Faces> {
                    let mut v = vec![Faces::default(); nx];
                    for (i, f) in v.iter_mut().enumerate().take(fb + 1).skip(fa) {
                        *f = self.cell_faces(prim, j * nx + i);
                    }
                    v
                };
                // the flux through the faces south of row j, given the face states of rows j − 1 and j
                let y_fluxes = |below: Option<&[Faces]>, here: Option<&[Faces]>, j: usize| -> Vec<FaceFlux> {
                    let mut v = vec![NONE; nx];
                    for (i, f) in v.iter_mut().enumerate().take(ib + 1).skip(ia) {
                        *f = {
                            let a = (j > 0 && open((j - 1) * nx + i)).then(|| below.unwrap()[i].n);
                            let c = (j < ny && open(j * nx + i)).then(|| here.unwrap()[i].s);
                            let lo = if j == 0 { (&b.south, qs) } else { (&wall, 0.0) };
                            let hi = if j == ny { (&b.north, qn) } else { (&wall, 0.0) };
                            self.face(a, c, lo, hi, false, st.t)
                        };
                    }
                    v
                };
                let mut below: Option<Vec<Faces>> = (j0 > 0).then(|| row_faces(j0 - 1));
                let mut here = row_faces(j0);
                let mut south = y_fluxes(below.as_deref(), Some(&here), j0);
                if j0 == 0 {
                    south.iter().for_each(|f| edge(f.right[0]));
                }
                let mut xf = vec![NONE; nx + 1];
                for j in j0..j1 {
                    let above = (j + 1 < ny).then(|| row_faces(j + 1));
                    let north = y_fluxes(Some(&here), above.as_deref(), j + 1);
                    if j + 1 == ny {
                        north.iter().for_each(|f| edge(-f.left[0]));
                    }
                    // (faces outside the window stay NONE for the whole block)
                    for (i, x) in xf.iter_mut().enumerate().take(ib + 2).skip(ia) {
                        let a = (i > 0 && open(j * nx + i - 1)).then(|| here[i - 1].e);
                        let c = (i < nx && open(j * nx + i)).then(|| here[i].w);
                        let lo = if i == 0 { (&b.west, qw) } else { (&wall, 0.0) };
                        let hi = if i == nx { (&b.east, qe) } else { (&wall, 0.0) };
                        *x = self.face(a, c, lo, hi, true, st.t);
                    }
                    edge(xf[0].right[0]);
                    edge(-xf[nx].left[0]);
                    for i in (0..ia).chain(ib + 1..nx) {
                        unchanged(oh, ou, ov, (j - j0) * nx + i);
                    }
                    for i in ia..ib + 1 {
                        let k = j * nx + i;
                        let r = (j - j0) * nx + i;
                        if !open(k) {
                            oh[r] = 0.0;
                            ou[r] = 0.0;
                            ov[r] = 0.0;
                            continue;
                        }
                        let (west, east, s, n) = (xf[i].right, xf[i + 1].left, south[i].right, north[i].left);
                        // x faces carry (mass, x-mom, y-mom), y faces (mass, y-mom, x-mom)
                        let mut d = [
                            -(east[0] - west[0]) * inv - (n[0] - s[0]) * inv,
                            -(east[1] - west[1]) * inv - (n[2] - s[2]) * inv,
                            -(east[2] - west[2]) * inv - (n[1] - s[1]) * inv,
                        ];
                        if second {
                            // the centred bed source of the second-order scheme (Audusse et al. 2004, eq. 3.11)
                            let c = &here[i];
                            d[1] += 0.5 * g * (c.w[0] + c.e[0]) * (c.w[1] - c.e[1]) * inv;
                            d[2] += 0.5 * g * (c.s[0] + c.n[0]) * (c.s[1] - c.n[1]) * inv;
                        }
                        let dt = st.dt;
                        let (bh, bu, bv) = (st.base[0][k], st.base[1][k], st.base[2][k]);
                        if st.heun {
                            oh[r] = 0.5 * (bh + st.inp[0][k] + dt * d[0]);
                            ou[r] = 0.5 * (bu + st.inp[1][k] + dt * d[1]);
                            ov[r] = 0.5 * (bv + st.inp[2][k] + dt * d[2]);
                        } else {
                            oh[r] = bh + dt * d[0];
                            ou[r] = bu + dt * d[1];
                            ov[r] = bv + dt * d[2];
                        }
                    }
                    south = north;
                    below = Some(std::mem::replace(&mut here, above.unwrap_or_default()));
                }
                let _ = below;
                (inflow, outflow)
            })
            .collect();
        rates.iter().fold((0.0, 0.0), |(a, b), &(i, o)| (a + i, b + o))
    }
}
