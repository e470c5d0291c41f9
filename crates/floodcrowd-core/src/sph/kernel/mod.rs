//! SPH smoothing kernels of Müller, Charypar & Gross 2003 ("Particle-based fluid
//! simulation for interactive applications", SCA 2003), as used by the paper
//! (eq. 5, 8, 10) and SPEC §S3. All kernels vanish for `r >= h`.
//!
//! Kernels are small `Copy` structs with their constants precomputed for one
//! support radius `h`, so the inner loops do no divisions by `h`.

mod cubic;
mod poly6;
mod spiky;
mod viscosity;

pub use cubic::CubicSpline;
pub use poly6::Poly6;
pub use spiky::Spiky;
pub use viscosity::Viscosity;

use glam::Vec3;

/// A radially symmetric smoothing kernel with compact support `h`.
pub trait Kernel: Copy + Send + Sync {
    /// The kernel for support radius `h` [m].
    fn new(h: f32) -> Self;
    /// Support radius [m].
    fn support(&self) -> f32;
    /// `W(r)` [1/m³].
    fn w(&self, r: f32) -> f32;
    /// `dW/dr` [1/m⁴].
    fn dw_dr(&self, r: f32) -> f32;
    /// `∇W(x)` for `x = x_i - x_j` with `|x| = r` [1/m⁴]; zero at `r = 0`.
    #[inline]
    fn grad(&self, x: Vec3, r: f32) -> Vec3 {
        if r > 1e-12 && r < self.support() {
            x * (self.dw_dr(r) / r)
        } else {
            Vec3::ZERO
        }
    }
}

#[cfg(test)]
mod tests {
    //! One generic battery run on every kernel (STYLE.md lesson 11).
    use super::*;

    /// Σ_j W(x_j) V over a cubic lattice of spacing `d` around the origin (offset by `shift`).
    fn lattice_sum<K: Kernel>(k: &K, d: f32, shift: Vec3) -> (f32, Vec3) {
        let n = (k.support() / d).ceil() as i32 + 1;
        let (mut s, mut g) = (0.0f64, Vec3::ZERO);
        for i in -n..=n {
            for j in -n..=n {
                for l in -n..=n {
                    let x = Vec3::new(i as f32, j as f32, l as f32) * d + shift;
                    let r = x.length();
                    s += (k.w(r) * d * d * d) as f64;
                    g += k.grad(x, r) * d * d * d;
                }
            }
        }
        (s as f32, g)
    }

    fn battery<K: Kernel>(name: &str, check_norm: bool) {
        let h = 0.1f32;
        let k = K::new(h);
        // zero at and beyond h
        for f in [1.0f32, 1.0001, 1.5, 10.0] {
            assert_eq!(k.w(h * f), 0.0, "{name}: W({f} h) must be 0");
            assert_eq!(k.grad(Vec3::X * h * f, h * f), Vec3::ZERO, "{name}: ∇W({f} h) must be 0");
        }
        // positive inside
        for f in [0.1f32, 0.5, 0.99] {
            assert!(k.w(h * f) > 0.0, "{name}: W({f} h) must be positive");
        }
        if check_norm {
            // normalisation: Σ W V ≈ 1 within 1% on a lattice (h = 6 d)
            for shift in [Vec3::ZERO, Vec3::new(0.31, 0.17, 0.05) * h / 6.0] {
                let (s, g) = lattice_sum(&k, h / 6.0, shift);
                assert!((s - 1.0).abs() < 0.01, "{name}: lattice sum {s}");
                if shift == Vec3::ZERO {
                    // zero net gradient on a symmetric neighbourhood
                    assert!(g.length() < 1e-4 / h, "{name}: net gradient {g}");
                }
            }
        }
        // radial integral of W is 1 (quadrature, also valid for singular kernels)
        let n = 200_000;
        let dr = h / n as f32;
        let integral: f64 = (0..n)
            .map(|i| {
                let r = (i as f32 + 0.5) * dr;
                (4.0 * std::f32::consts::PI * r * r * k.w(r) * dr) as f64
            })
            .sum();
        assert!((integral - 1.0).abs() < 1e-3, "{name}: ∫W dV = {integral}");
        // dW/dr agrees with a finite difference of W
        for f in [0.2f32, 0.5, 0.8] {
            let r = h * f;
            let e = 1e-4 * h;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            assert!((fd - k.dw_dr(r)).abs() <= 2e-2 * k.dw_dr(r).abs().max(1.0), "{name}: dW/dr {} vs {fd}", k.dw_dr(r));
        }
    }

    #[test]
    fn poly6_properties() {
        battery::<Poly6>("poly6", true);
    }

    #[test]
    fn cubic_spline_properties() {
        battery::<CubicSpline>("cubic", true);
    }

    #[test]
    fn spiky_properties() {
        battery::<Spiky>("spiky", true);
    }

    #[test]
    fn viscosity_properties() {
        // W_visc is singular at r = 0 (the h/2r term), so no lattice sum.
        battery::<Viscosity>("viscosity", false);
        let k = Viscosity::new(0.1);
        assert!((k.laplacian(0.0) - 45.0 / (std::f32::consts::PI * 1e-6) * 0.1).abs() / k.laplacian(0.0) < 1e-5);
        assert_eq!(k.laplacian(0.1), 0.0);
        assert!(k.laplacian(0.05) > 0.0);
    }
}
