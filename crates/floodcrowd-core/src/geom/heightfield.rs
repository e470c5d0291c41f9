use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// A terrain given as heights on a regular grid: `heights[iy * nx + ix]` is the
/// ground elevation [m] at `(origin.x + ix * cell, origin.y + iy * cell)`.
/// Between nodes the surface is bilinear; outside the grid the border height is used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Heightfield {
    /// World position of node (0, 0) [m].
    pub origin: Vec2,
    /// Node spacing [m]. [Limit: > 0]
    pub cell: f32,
    /// Number of nodes along x. [Limit: >= 2]
    pub nx: usize,
    /// Number of nodes along y. [Limit: >= 2]
    pub ny: usize,
    /// Row-major heights [m], `nx * ny` values.
    pub heights: Vec<f32>,
}

impl Heightfield {
    /// Checks sizes and values; returns a message naming the problem.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.cell.is_finite() && self.cell > 0.0) {
            return Err(format!("cell size must be a positive number of metres, got {}", self.cell));
        }
        if self.nx < 2 || self.ny < 2 {
            return Err(format!("a heightfield needs at least 2 x 2 nodes, got {} x {}", self.nx, self.ny));
        }
        if self.heights.len() != self.nx * self.ny {
            return Err(format!("expected nx * ny = {} heights, got {}", self.nx * self.ny, self.heights.len()));
        }
        if let Some(i) = self.heights.iter().position(|h| !h.is_finite()) {
            return Err(format!("height {i} is not finite"));
        }
        Ok(())
    }

    #[inline]
    fn node(&self, ix: usize, iy: usize) -> f32 {
        self.heights[iy * self.nx + ix]
    }

    /// Ground height at `(x, y)` [m], bilinear.
    #[inline]
    pub fn height(&self, x: f32, y: f32) -> f32 {
        let gx = ((x - self.origin.x) / self.cell).clamp(0.0, (self.nx - 1) as f32);
        let gy = ((y - self.origin.y) / self.cell).clamp(0.0, (self.ny - 1) as f32);
        let ix = (gx as usize).min(self.nx - 2);
        let iy = (gy as usize).min(self.ny - 2);
        let (fx, fy) = (gx - ix as f32, gy - iy as f32);
        let h00 = self.node(ix, iy);
        let h10 = self.node(ix + 1, iy);
        let h01 = self.node(ix, iy + 1);
        let h11 = self.node(ix + 1, iy + 1);
        (h00 * (1.0 - fx) + h10 * fx) * (1.0 - fy) + (h01 * (1.0 - fx) + h11 * fx) * fy
    }

    /// Upward unit normal of the surface at `(x, y)` (central differences).
    pub fn normal(&self, x: f32, y: f32) -> Vec3 {
        let e = 0.5 * self.cell;
        let dx = (self.height(x + e, y) - self.height(x - e, y)) / (2.0 * e);
        let dy = (self.height(x, y + e) - self.height(x, y - e)) / (2.0 * e);
        Vec3::new(-dx, -dy, 1.0).normalize()
    }

    /// Horizontal extent (min, max) [m].
    pub fn extent(&self) -> (Vec2, Vec2) {
        let size = Vec2::new((self.nx - 1) as f32, (self.ny - 1) as f32) * self.cell;
        (self.origin, self.origin + size)
    }

    /// Lowest and highest node [m].
    pub fn height_range(&self) -> (f32, f32) {
        self.heights.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &h| (lo.min(h), hi.max(h)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_plane_is_exact() {
        // z = 0.5 x + 0.25 y is reproduced exactly by bilinear interpolation
        let (nx, ny, cell) = (5, 4, 2.0);
        let heights = (0..ny).flat_map(|iy| (0..nx).map(move |ix| 0.5 * ix as f32 * cell + 0.25 * iy as f32 * cell)).collect();
        let hf = Heightfield { origin: Vec2::ZERO, cell, nx, ny, heights };
        hf.validate().unwrap();
        for &(x, y) in &[(0.3f32, 0.7f32), (3.9, 5.1), (7.99, 0.01)] {
            assert!((hf.height(x, y) - (0.5 * x + 0.25 * y)).abs() < 1e-5);
        }
        let n = hf.normal(3.0, 3.0);
        assert!((n - Vec3::new(-0.5, -0.25, 1.0).normalize()).length() < 1e-5);
    }
}
