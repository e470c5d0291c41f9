//! The face flux: Audusse's hydrostatic reconstruction and the HLL Riemann
//! solver (Audusse, Bouchut, Bristeau, Klein & Perthame 2004, SIAM J. Sci.
//! Comput. 25(6), §2–3; HLL: Harten, Lax & van Leer 1983, with Davis's wave
//! speeds and the dry-bed speeds of Toro 2001, "Shock-capturing methods for
//! free-surface shallow flows", §10.4).

/// One side of a face in the face's frame: depth [m], bed [m], normal and
/// tangential velocity [m/s] (the reconstructed values at the face).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// Depth h [m].
    pub h: f64,
    /// Bed z [m].
    pub z: f64,
    /// Velocity along the face normal (from left to right) [m/s].
    pub un: f64,
    /// Velocity along the face [m/s].
    pub ut: f64,
}

/// Fluxes through one face in the face's frame (mass, normal momentum,
/// tangential momentum) [m²/s, m³/s², m³/s²]: what leaves the left cell and
/// what enters the right one differ by the hydrostatic corrections.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceFlux {
    /// Out of the left cell.
    pub left: [f64; 3],
    /// Into the right cell.
    pub right: [f64; 3],
}

/// HLL flux between the states `(h, h un, h ut)` on both sides.
pub fn hll(hl: f64, ul: f64, vl: f64, hr: f64, ur: f64, vr: f64, g: f64) -> [f64; 3] {
    if hl <= 0.0 && hr <= 0.0 {
        return [0.0; 3];
    }
    let (cl, cr) = ((g * hl).sqrt(), (g * hr).sqrt());
    // wave speeds: Davis, and the dry-front speeds u ± 2c next to a dry side
    let sl = if hl <= 0.0 {
        ur - 2.0 * cr
    } else if hr <= 0.0 {
        ul - cl
    } else {
        (ul - cl).min(ur - cr)
    };
    let sr = if hr <= 0.0 {
        ul + 2.0 * cl
    } else if hl <= 0.0 {
        ur + cr
    } else {
        (ul + cl).max(ur + cr)
    };
    let fl = [hl * ul, hl * ul * ul + 0.5 * g * hl * hl];
    let fr = [hr * ur, hr * ur * ur + 0.5 * g * hr * hr];
    let (mass, mom) = if sl >= 0.0 {
        (fl[0], fl[1])
    } else if sr <= 0.0 {
        (fr[0], fr[1])
    } else {
        let d = sr - sl;
        ((sr * fl[0] - sl * fr[0] + sl * sr * (hr - hl)) / d, (sr * fl[1] - sl * fr[1] + sl * sr * (hr * ur - hl * ul)) / d)
    };
    // the tangential momentum is carried by the mass flux (upwind)
    let tang = if mass >= 0.0 { mass * vl } else { mass * vr };
    [mass, mom, tang]
}

/// The flux through a face with Audusse's hydrostatic reconstruction: the
/// depths re-read over the higher of the two beds, `h* = max(0, h + z − max(zl, zr))`,
/// then HLL, then the corrections `g/2 (h² − h*²)` that keep a lake at rest at
/// rest over any bed.
pub fn face_flux(l: Side, r: Side, g: f64) -> FaceFlux {
    if l.h <= 0.0 && r.h <= 0.0 {
        return FaceFlux { left: [0.0; 3], right: [0.0; 3] }; // dry on both sides
    }
    let zs = l.z.max(r.z);
    let hl = (l.h + l.z - zs).max(0.0);
    let hr = (r.h + r.z - zs).max(0.0);
    let f = hll(hl, l.un, l.ut, hr, r.un, r.ut, g);
    let mut left = f;
    let mut right = f;
    left[1] += 0.5 * g * (l.h * l.h - hl * hl);
    right[1] += 0.5 * g * (r.h * r.h - hr * hr);
    FaceFlux { left, right }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_states_give_the_physical_flux() {
        let (h, u, v, g) = (0.7, 1.3, -0.4, 9.81);
        let f = hll(h, u, v, h, u, v, g);
        assert!((f[0] - h * u).abs() < 1e-12);
        assert!((f[1] - (h * u * u + 0.5 * g * h * h)).abs() < 1e-12);
        assert!((f[2] - h * u * v).abs() < 1e-12);
    }

    #[test]
    fn a_lake_at_rest_over_a_step_has_no_net_force() {
        // still water 1 m deep over a 0.3 m step: the left cell's face momentum
        // flux equals its own hydrostatic pressure, the right one's too
        let g = 9.81;
        let l = Side { h: 1.0, z: 0.0, un: 0.0, ut: 0.0 };
        let r = Side { h: 0.7, z: 0.3, un: 0.0, ut: 0.0 };
        let f = face_flux(l, r, g);
        assert_eq!(f.left[0], 0.0);
        assert!((f.left[1] - 0.5 * g * 1.0).abs() < 1e-12);
        assert!((f.right[1] - 0.5 * g * 0.49).abs() < 1e-12);
        // water against a dry bank higher than its surface: no mass crosses
        let bank = Side { h: 0.0, z: 1.5, un: 0.0, ut: 0.0 };
        let f = face_flux(l, bank, g);
        assert_eq!(f.left[0], 0.0);
        assert!((f.left[1] - 0.5 * g).abs() < 1e-12);
    }

    #[test]
    fn ritter_front_speed_into_a_dry_bed() {
        // a dry right side: the right wave speed is u + 2c, mass flows right
        let f = hll(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.81);
        assert!(f[0] > 0.0 && f[1] > 0.0);
    }
}
