//! The water column: the one definition of depth and flow that the agents, the
//! hazard detectors and the flood map share (issue 13; docs/agents.md,
//! "What a person feels").
//!
//! Depth at a point is the column integral of the SPH colour field,
//! `D(x, y) = ∫ Σ_j V_j W(x − x_j) dz = Σ_j V_j W₂(r_j)`, where `V_j = d³` is a
//! particle's volume at rest (spacing `d`) and `W₂` is a normalised 2D kernel of
//! the horizontal distance `r_j`: the height the water would have if the column
//! under the point were at rest density. It needs no search for the free
//! surface and counts no particle twice: a lone particle adds its own volume and
//! no more. Particles with fewer than [`crate::sim::SPRAY_NEIGHBOURS`]
//! neighbours (spray, drops) are left out, and so is anything above the height
//! of interest (a person's head).
//!
//! Flow at a point is the Shepard (kernel-normalised) mean velocity of the same
//! particles, `u = Σ_j V_j W₂ v_j / Σ_j V_j W₂`: the depth-averaged velocity that
//! flume criteria (Xia et al. 2014) and hazard ratings (FD2320) are stated in.
//!
//! Over a map cell the same quantities are the cell averages: the volume of the
//! cell's (non-spray) water per unit area, and its mean velocity.

use crate::grid::CellGrid;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// The 2D Wendland C2 kernel of support `h` [m] at horizontal distance² `r2`
/// [m²]: `W₂ = 7/(π h²) (1 − q)⁴ (1 + 4q)`, `q = r/h`, `∫ W₂ dA = 1` [1/m²].
#[inline]
pub fn w2(r2: f32, h: f32) -> f32 {
    let q = r2.sqrt() / h;
    if q >= 1.0 {
        return 0.0;
    }
    let t = 1.0 - q;
    7.0 / (std::f32::consts::PI * h * h) * t * t * t * t * (1.0 + 4.0 * q)
}

/// One column sample: `Σ V W₂` [m] (the depth), `Σ V W₂ v` [m²/s] (depth × flow).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ColumnSum {
    /// Water column height [m].
    pub depth: f32,
    /// Depth-integrated velocity [m²/s].
    pub discharge: Vec3,
}

impl ColumnSum {
    /// The Shepard mean velocity [m/s] (zero when dry).
    pub fn velocity(&self) -> Vec3 {
        if self.depth > 0.0 {
            self.discharge / self.depth
        } else {
            Vec3::ZERO
        }
    }
}

/// Which particles are part of the water: those with at least `min_neighbours`
/// others within `h` [m] (spray and lone drops are not), by a fresh search
/// over `pos` [(N, 3)] (for use outside a step, where the solver's lists are stale).
pub fn water_mask(pos: &[Vec3], h: f32, min_neighbours: usize) -> Vec<bool> {
    if pos.is_empty() {
        return Vec::new();
    }
    let mut grid = CellGrid::new(h);
    let perm = grid.build(pos).to_vec();
    let sorted: Vec<Vec3> = perm.iter().map(|&k| pos[k as usize]).collect();
    let mut out = vec![false; pos.len()];
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let mut n = 0usize;
        grid.for_each_within(&sorted, pos[i], h, |_, _| n += 1);
        *o = n > min_neighbours; // the particle itself is among the n
    });
    out
}

/// Per-cell column averages on a `nx × ny` grid of cells of edge `cell` [m] from
/// `origin` (row-major, x fastest): water depth [m] and mean velocity [m/s],
/// counting only the particles with `keep[k]` (see [`water_mask`]). Returns
/// (depth, velocity, kept count).
///
/// Each particle's volume `d³` is spread over a square one cell wide centred on
/// it (cloud-in-cell: bilinear weights to the four nearest cell centres), so the
/// depth is the cell average of a smoothed column and a particle lattice gives
/// its depth whatever its alignment with the map. Binned to the one cell it is
/// in, a lattice of spacing `cell / 2` whose points sit on cell edges puts one,
/// two or three columns in a cell by rounding (stripes of half and 1.5 times the
/// depth). Weight that would fall beyond the grid's edge stays in the edge cell,
/// so the grid holds all the volume. The velocity is the weighted mean; the
/// count is of the particles inside each cell.
#[allow(clippy::too_many_arguments)]
pub fn cell_columns(
    pos: &[Vec3],
    vel: &[Vec3],
    keep: &[bool],
    d: f32,
    origin: Vec2,
    cell: f32,
    nx: usize,
    ny: usize,
) -> (Vec<f32>, Vec<Vec3>, Vec<u32>) {
    let nc = nx * ny;
    let (mut count, mut wsum, mut vsum) = (vec![0u32; nc], vec![0.0f32; nc], vec![Vec3::ZERO; nc]);
    // the two cells along one axis that share a particle at cell coordinate q,
    // and the first one's weight (an edge cell keeps what lies beyond it)
    let split = |q: f32, n: usize| -> (usize, usize, f32) {
        let s = q - 0.5;
        let i0 = s.floor();
        let f = s - i0;
        let a = (i0.max(0.0) as usize).min(n - 1);
        let b = ((i0 + 1.0).max(0.0) as usize).min(n - 1);
        (a, b, 1.0 - f)
    };
    for k in 0..pos.len() {
        if !keep[k] {
            continue;
        }
        let q = (pos[k].truncate() - origin) / cell;
        if q.x < 0.0 || q.y < 0.0 || q.x > nx as f32 || q.y > ny as f32 {
            continue;
        }
        // a particle on the far edge of the grid belongs to its last cell
        let (i, j) = ((q.x as usize).min(nx - 1), (q.y as usize).min(ny - 1));
        count[j * nx + i] += 1;
        let ((i0, i1, fx), (j0, j1, fy)) = (split(q.x, nx), split(q.y, ny));
        for (c, w) in [
            (j0 * nx + i0, fx * fy),
            (j0 * nx + i1, (1.0 - fx) * fy),
            (j1 * nx + i0, fx * (1.0 - fy)),
            (j1 * nx + i1, (1.0 - fx) * (1.0 - fy)),
        ] {
            wsum[c] += w;
            vsum[c] += w * vel[k];
        }
    }
    let v0 = d * d * d / (cell * cell);
    let depth = wsum.iter().map(|&w| w * v0).collect();
    let velocity = (0..nc).map(|c| if wsum[c] > 0.0 { vsum[c] / wsum[c] } else { Vec3::ZERO }).collect();
    (depth, velocity, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_2d_kernel_is_normalised_and_a_lattice_column_gives_its_depth() {
        let h = 0.2f32;
        // ∫ W₂ 2πr dr = 1
        let n = 4000;
        let s: f32 = (0..n)
            .map(|k| {
                let r = (k as f32 + 0.5) * h / n as f32;
                w2(r * r, h) * std::f32::consts::TAU * r * h / n as f32
            })
            .sum();
        assert!((s - 1.0).abs() < 1e-3, "{s}");
        // a lattice of spacing d, 0.37 m deep (rounded to layers): Σ d³ W₂ = layers · d
        let d = 0.1f32;
        let layers = 4;
        let mut col = ColumnSum::default();
        for i in -5..=5 {
            for j in -5..=5 {
                for _ in 0..layers {
                    let (x, y) = (i as f32 * d + 0.03, j as f32 * d - 0.02);
                    let w = d * d * d * w2(x * x + y * y, h);
                    col.depth += w;
                    col.discharge += Vec3::new(1.5, 0.0, 0.0) * w;
                }
            }
        }
        assert!((col.depth - layers as f32 * d).abs() < 0.02 * layers as f32 * d, "{}", col.depth);
        assert!((col.velocity().x - 1.5).abs() < 1e-5);
    }

    #[test]
    fn spray_is_not_water_and_cells_hold_their_volume() {
        let d = 0.1f32;
        let mut pos = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..3 {
                    pos.push(Vec3::new((i as f32 + 0.5) * d, (j as f32 + 0.5) * d, (k as f32 + 0.5) * d));
                }
            }
        }
        pos.push(Vec3::new(0.5, 0.5, 3.0)); // a drop far above
        let keep = water_mask(&pos, 2.0 * d, 5);
        assert!(keep[..300].iter().all(|&k| k) && !keep[300]);
        let vel = vec![Vec3::X; pos.len()];
        let (depth, v, count) = cell_columns(&pos, &vel, &keep, d, Vec2::ZERO, 0.5, 2, 2);
        assert_eq!(count, vec![75; 4]);
        assert!(depth.iter().all(|&x| (x - 0.3).abs() < 1e-5), "{depth:?}");
        assert!(v.iter().all(|&x| x == Vec3::X));
    }

    #[test]
    fn a_lattice_on_the_cell_edges_gives_its_depth_in_every_cell() {
        // spacing d, map cells 2d, lattice points on the cell edges (up to
        // rounding): binned to one cell this gave 0.5, 1 and 1.5 times the depth
        let d = 0.08f32;
        let (nx, ny, layers) = (12usize, 12usize, 9);
        let mut pos = Vec::new();
        for i in 0..(2 * nx) {
            for j in 0..(2 * ny) {
                for k in 0..layers {
                    pos.push(Vec3::new(1.8 + i as f32 * d, 1.8 + j as f32 * d, -0.7 + k as f32 * d));
                }
            }
        }
        let keep = vec![true; pos.len()];
        let vel = vec![Vec3::X; pos.len()];
        let want = layers as f32 * d;
        // lattice points on the cell edges: every cell inside holds the depth
        let (depth, _, _) = cell_columns(&pos, &vel, &keep, d, Vec2::new(1.8, 1.8), 2.0 * d, nx, ny);
        for i in 1..nx - 1 {
            for j in 1..ny - 1 {
                let x = depth[j * nx + i];
                assert!((x - want).abs() < 1e-3 * want, "cell ({i}, {j}): {x} vs {want}");
            }
        }
        // the lattice's area (d² round each point) covering the grid exactly:
        // every cell, the edge cells (which keep what lies beyond) included
        let (depth, _, _) = cell_columns(&pos, &vel, &keep, d, Vec2::new(1.76, 1.76), 2.0 * d, nx, ny);
        for (c, &x) in depth.iter().enumerate() {
            assert!((x - want).abs() < 1e-3 * want, "cell {c}: {x} vs {want}");
        }
        // and the grid holds all the volume
        let total: f32 = depth.iter().sum::<f32>() * (2.0 * d) * (2.0 * d);
        let vol = pos.len() as f32 * d * d * d;
        assert!((total - vol).abs() < 1e-4 * vol, "{total} vs {vol}");
    }
}
