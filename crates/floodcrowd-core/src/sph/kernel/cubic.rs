//! Cubic spline kernel (Monaghan 1992) with compact support `h`, in the
//! normalisation SPlisHSPlasH uses (Koschier et al. 2019, "Smoothed particle
//! hydrodynamics techniques for the physics based simulation of fluids and
//! solids", Eurographics tutorial, eq. 6): with `q = r / h` and `k = 8 / (π h³)`,
//! `W = k (6q³ − 6q² + 1)` for `q ≤ ½`, `W = 2k (1 − q)³` for `½ < q ≤ 1`.
//! The DFSPH solver uses it for density and gradient alike, so that the
//! density change it predicts is the change of the density it measures.

use super::Kernel;
use std::f32::consts::PI;

/// Cubic spline kernel with precomputed constants.
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline {
    h: f32,
    inv_h: f32,
    k: f32,
    l: f32,
}

impl CubicSpline {
    /// `W` from the squared distance.
    #[inline]
    pub fn w_r2(&self, r2: f32) -> f32 {
        self.w(r2.sqrt())
    }
}

impl Kernel for CubicSpline {
    fn new(h: f32) -> Self {
        CubicSpline { h, inv_h: 1.0 / h, k: 8.0 / (PI * h * h * h), l: 48.0 / (PI * h * h * h) }
    }
    fn support(&self) -> f32 {
        self.h
    }
    #[inline]
    fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q <= 0.5 {
            self.k * (6.0 * q * q * (q - 1.0) + 1.0)
        } else if q < 1.0 {
            let t = 1.0 - q;
            2.0 * self.k * t * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn dw_dr(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q <= 0.5 {
            self.l * self.inv_h * q * (3.0 * q - 2.0)
        } else if q < 1.0 {
            let t = 1.0 - q;
            -self.l * self.inv_h * t * t
        } else {
            0.0
        }
    }
}
