//! Viscosity kernel, Müller et al. 2003 eq. (22); the paper's viscosity term (eq. 10):
//! `W(r) = 15 / (2 π h³) (−r³ / (2 h³) + r² / h² + h / (2 r) − 1)`, whose Laplacian
//! `∇²W = 45 / (π h⁶) (h − r)` is positive everywhere inside the support, so the
//! viscous force always damps relative velocity.

use super::Kernel;
use std::f32::consts::PI;

/// Viscosity kernel with precomputed constants.
#[derive(Debug, Clone, Copy)]
pub struct Viscosity {
    h: f32,
    coef: f32,
    lap_coef: f32,
}

impl Viscosity {
    /// `∇²W(r)` [1/m⁵].
    #[inline]
    pub fn laplacian(&self, r: f32) -> f32 {
        if r < self.h {
            self.lap_coef * (self.h - r)
        } else {
            0.0
        }
    }
}

impl Kernel for Viscosity {
    fn new(h: f32) -> Self {
        Viscosity { h, coef: 15.0 / (2.0 * PI * h.powi(3)), lap_coef: 45.0 / (PI * h.powi(6)) }
    }
    fn support(&self) -> f32 {
        self.h
    }
    #[inline]
    fn w(&self, r: f32) -> f32 {
        if r < self.h && r > 0.0 {
            let q = r / self.h;
            self.coef * (-0.5 * q * q * q + q * q + 0.5 / q - 1.0)
        } else {
            0.0
        }
    }
    #[inline]
    fn dw_dr(&self, r: f32) -> f32 {
        if r < self.h && r > 0.0 {
            let q = r / self.h;
            self.coef / self.h * (-1.5 * q * q + 2.0 * q - 0.5 / (q * q))
        } else {
            0.0
        }
    }
}
