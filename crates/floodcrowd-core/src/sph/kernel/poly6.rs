//! Poly6 kernel, Müller et al. 2003 eq. (20); the paper's density kernel (eq. 5):
//! `W(r) = 315 / (64 π h⁹) (h² − r²)³` for `r < h`.

use super::Kernel;
use std::f32::consts::PI;

/// Poly6 kernel with precomputed constants.
#[derive(Debug, Clone, Copy)]
pub struct Poly6 {
    h: f32,
    h2: f32,
    coef: f32,
}

impl Poly6 {
    /// `W` from the squared distance (avoids a square root in density loops).
    #[inline]
    pub fn w_r2(&self, r2: f32) -> f32 {
        if r2 < self.h2 {
            let t = self.h2 - r2;
            self.coef * t * t * t
        } else {
            0.0
        }
    }
}

impl Kernel for Poly6 {
    fn new(h: f32) -> Self {
        Poly6 { h, h2: h * h, coef: 315.0 / (64.0 * PI * h.powi(9)) }
    }
    fn support(&self) -> f32 {
        self.h
    }
    #[inline]
    fn w(&self, r: f32) -> f32 {
        self.w_r2(r * r)
    }
    #[inline]
    fn dw_dr(&self, r: f32) -> f32 {
        if r < self.h {
            let t = self.h2 - r * r;
            -6.0 * self.coef * r * t * t
        } else {
            0.0
        }
    }
}
