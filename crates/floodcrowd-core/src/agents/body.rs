//! The body of a person as the water sees it (SPEC §S4): a vertical column of
//! radius `R` and height `H` that water cannot enter, with the volume and the
//! submerged-volume law of Xia et al. 2014 (REFERENCES §1.1) for buoyancy:
//! `V_p = a₂ m + b₂`, `V_f(d) = V_p (a₁ (d/H)² + b₁ d/H)` for `d ≤ H`.
//! (The column is the excluded region for the water; the Xia law is the
//! person's real volume, about 0.066 m³ for 70 kg, a fifth of the column.)

use super::stability::xia2014::XiaCoefficients;
use glam::DVec3;

/// Gravity [m/s²] used by the analytic loads.
pub const G: f64 = 9.81;

/// Body volume [m³] of a person of `mass` [kg] (Xia et al. 2014: `a₂ m + b₂`).
pub fn body_volume(mass: f64) -> f64 {
    let x = XiaCoefficients::default();
    (x.a2 * mass + x.b2).max(1e-3)
}

/// Submerged volume [m³] of a body of `height` [m] and `mass` [kg] standing in
/// water `depth` [m] deep (Xia et al. 2014 law; the whole body above `height`).
pub fn submerged_volume(height: f64, mass: f64, depth: f64) -> f64 {
    if depth <= 0.0 {
        return 0.0;
    }
    let x = XiaCoefficients::default();
    let r = (depth / height).min(1.0);
    body_volume(mass) * (x.a1 * r * r + x.b1 * r)
}

/// Archimedes buoyancy [N] (upward) of that submerged volume in water of density `rho_w` [kg/m³].
pub fn buoyancy(height: f64, mass: f64, depth: f64, rho_w: f64) -> f64 {
    rho_w * G * submerged_volume(height, mass, depth)
}

/// Quadratic drag [N] on a column of `radius` [m] wetted to `depth` [m] (of at
/// most `height`), in a flow `u` relative to a body moving at `v` [m/s]:
/// `½ ρ C_d A_wet |u − v| (u − v)` with the frontal area `A_wet = 2 R min(d, H)`.
/// Horizontal: the vertical components of `u − v` are ignored.
pub fn drag(radius: f64, height: f64, depth: f64, u: DVec3, v: DVec3, rho_w: f64, c_d: f64) -> DVec3 {
    if depth <= 0.0 {
        return DVec3::ZERO;
    }
    let rel = DVec3::new(u.x - v.x, u.y - v.y, 0.0);
    let area = 2.0 * radius * depth.min(height);
    0.5 * rho_w * c_d * area * rel.length() * rel
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn submerged_volume_runs_from_zero_to_the_body_volume() {
        let (h, m) = (1.71, 68.7);
        assert_eq!(submerged_volume(h, m, 0.0), 0.0);
        assert!((submerged_volume(h, m, h) - body_volume(m)).abs() < 1e-12);
        assert!((submerged_volume(h, m, 5.0) - body_volume(m)).abs() < 1e-12);
        // monotone in depth
        let mut last = 0.0;
        for k in 1..=20 {
            let v = submerged_volume(h, m, h * k as f64 / 20.0);
            assert!(v > last);
            last = v;
        }
        // REFERENCES §1.1: about 0.0648 m³ for 68.7 kg
        assert!((body_volume(68.7) - 0.0648).abs() < 5e-4);
    }

    #[test]
    fn drag_points_along_the_relative_flow_and_scales_with_its_square() {
        let (r, h, d) = (0.25, 1.7, 0.5);
        let u = DVec3::new(2.0, 1.0, 0.0);
        let v = DVec3::new(0.5, -0.5, 0.0);
        let f1 = drag(r, h, d, u, v, 1000.0, 1.1);
        let rel = u - v;
        assert!(f1.normalize().dot(rel.normalize()) > 1.0 - 1e-12);
        // doubling the relative velocity quadruples the force
        let f2 = drag(r, h, d, v + 2.0 * rel, v, 1000.0, 1.1);
        assert!((f2.length() / f1.length() - 4.0).abs() < 1e-12);
        // the analytic magnitude
        let want = 0.5 * 1000.0 * 1.1 * (2.0 * r * d) * rel.length_squared();
        assert!((f1.length() - want).abs() < 1e-9 * want);
        assert_eq!(drag(r, h, 0.0, u, v, 1000.0, 1.1), DVec3::ZERO);
    }
}
