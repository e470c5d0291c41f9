//! Spiky kernel, Müller et al. 2003 eq. (21); the paper's pressure kernel (eq. 8):
//! `W(r) = 15 / (π h⁶) (h − r)³`, `∇W = −45 / (π h⁶) (h − r)² x / r` for `r < h`.
//! Its gradient does not vanish at the centre, so close particles still repel.

use super::Kernel;
use std::f32::consts::PI;

/// Spiky kernel with precomputed constants.
#[derive(Debug, Clone, Copy)]
pub struct Spiky {
    h: f32,
    coef: f32,
    grad_coef: f32,
}

impl Kernel for Spiky {
    fn new(h: f32) -> Self {
        Spiky { h, coef: 15.0 / (PI * h.powi(6)), grad_coef: -45.0 / (PI * h.powi(6)) }
    }
    fn support(&self) -> f32 {
        self.h
    }
    #[inline]
    fn w(&self, r: f32) -> f32 {
        if r < self.h {
            let t = self.h - r;
            self.coef * t * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn dw_dr(&self, r: f32) -> f32 {
        if r < self.h {
            let t = self.h - r;
            self.grad_coef * t * t
        } else {
            0.0
        }
    }
}
