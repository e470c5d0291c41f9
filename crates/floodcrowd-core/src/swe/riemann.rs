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

/// The flux through a face with Audusse's hydrostatic reconstruction: the
/// depths re-read over the higher of the two beds, `h* = max(0, h + z − max(zl, zr))`,
/// then HLL, then the corrections `g/2 (h² − h*²)` that keep a lake at rest at
/// rest over any bed.
#[inline(always)]
pub fn face_flux(l: Side, r: Side, g: f64) -> FaceFlux {
    let [mass, lo, hi, tang] = face_flux4([l.h, l.z, l.un, l.ut], [r.h, r.z, r.un, r.ut], g);
    FaceFlux { left: [mass, lo, tang], right: [mass, hi, tang] }
}

/// [`face_flux`] on `[h, z, un, ut]` of both sides, written with selects
/// only (no branch), so that a row of faces vectorises; returns (mass, normal
/// momentum out of the left cell, normal momentum into the right cell,
/// tangential momentum). The same bits as the branchy HLL of Toro 2001
/// with the hydrostatic corrections, for every input (tested).
#[inline(always)]
pub fn face_flux4(l: [f64; 4], r: [f64; 4], g: f64) -> [f64; 4] {
    let [lh, lz, lun, lut] = l;
    let [rh, rz, run, rut] = r;
    let zs = lz.max(rz);
    let hl = (lh + lz - zs).max(0.0);
    let hr = (rh + rz - zs).max(0.0);
    let (cl, cr) = ((g * hl).sqrt(), (g * hr).sqrt());
    let (dl, dr) = (hl <= 0.0, hr <= 0.0);
    // wave speeds: Davis, and the dry-front speeds u ± 2c next to a dry side
    let sl = if dl {
        run - 2.0 * cr
    } else if dr {
        lun - cl
    } else {
        (lun - cl).min(run - cr)
    };
    let sr = if dr {
        lun + 2.0 * cl
    } else if dl {
        run + cr
    } else {
        (lun + cl).max(run + cr)
    };
    let (ql, qr) = (hl * lun, hr * run);
    let (fl, fr) = (ql * lun + 0.5 * g * hl * hl, qr * run + 0.5 * g * hr * hr);
    // (sr > sl whenever a side is wet: the star state is finite wherever it is used)
    let (rd, slsr) = ((sr - sl).recip(), sl * sr);
    let mass_star = (sr * ql - sl * qr + slsr * (hr - hl)) * rd;
    let mom_star = (sr * fl - sl * fr + slsr * (qr - ql)) * rd;
    let both_dry = dl && dr;
    let mass = if both_dry {
        0.0
    } else if sl >= 0.0 {
        ql
    } else if sr <= 0.0 {
        qr
    } else {
        mass_star
    };
    let mom = if both_dry {
        0.0
    } else if sl >= 0.0 {
        fl
    } else if sr <= 0.0 {
        fr
    } else {
        mom_star
    };
    // the tangential momentum is carried by the mass flux (upwind)
    let tang = if both_dry {
        0.0
    } else if mass >= 0.0 {
        mass * lut
    } else {
        mass * rut
    };
    let lo = mom + 0.5 * g * (lh * lh - hl * hl);
    let hi = mom + 0.5 * g * (rh * rh - hr * hr);
    if lh <= 0.0 && rh <= 0.0 {
        [0.0; 4] // dry on both sides
    } else {
        [mass, lo, hi, tang]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The HLL flux between the states `(h, h un, h ut)` on both sides, written
    /// with branches as Toro 2001 states it: the reference [`face_flux4`] is
    /// checked against.
    fn hll(hl: f64, ul: f64, vl: f64, hr: f64, ur: f64, vr: f64, g: f64) -> [f64; 3] {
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
        let (ql, qr) = (hl * ul, hr * ur);
        let fl = [ql, ql * ul + 0.5 * g * hl * hl];
        let fr = [qr, qr * ur + 0.5 * g * hr * hr];
        let (mass, mom) = if sl >= 0.0 {
            (fl[0], fl[1])
        } else if sr <= 0.0 {
            (fr[0], fr[1])
        } else {
            let (r, slsr) = ((sr - sl).recip(), sl * sr);
            ((sr * fl[0] - sl * fr[0] + slsr * (hr - hl)) * r, (sr * fl[1] - sl * fr[1] + slsr * (qr - ql)) * r)
        };
        // the tangential momentum is carried by the mass flux (upwind)
        let tang = if mass >= 0.0 { mass * vl } else { mass * vr };
        [mass, mom, tang]
    }

    #[test]
    fn equal_states_give_the_physical_flux() {
        let (h, u, v, g) = (0.7, 1.3, -0.4, 9.81);
        // a flat bed: the hydrostatic corrections vanish, [mass, mom, mom, tang]
        let [m, lo, hi, t] = face_flux4([h, 0.0, u, v], [h, 0.0, u, v], g);
        assert_eq!(lo, hi);
        let f = [m, lo, t];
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
    fn the_branch_free_flux_is_hll_with_the_hydrostatic_corrections() {
        // a grid of states, dry sides and steps in the bed included: the same bits
        let g = 9.81;
        let vals: [f64; 4] = [0.0, 1e-7, 0.3, 1.7];
        let vel: [f64; 5] = [-3.0, -0.2, 0.0, 0.5, 4.0];
        let mut n = 0;
        for &lh in &vals {
            for &rh in &vals {
                for &dz in &[-0.5f64, 0.0, 0.2] {
                    for &lu in &vel {
                        for &ru in &vel {
                            let (l, r) = ([lh, 0.1, lu, 0.3], [rh, 0.1 + dz, ru, -0.7]);
                            let zs = l[1].max(r[1]);
                            let (hl, hr) = ((l[0] + l[1] - zs).max(0.0), (r[0] + r[1] - zs).max(0.0));
                            let want = if lh <= 0.0 && rh <= 0.0 {
                                [0.0; 4]
                            } else {
                                let f = hll(hl, lu, l[3], hr, ru, r[3], g);
                                [f[0], f[1] + 0.5 * g * (lh * lh - hl * hl), f[1] + 0.5 * g * (rh * rh - hr * hr), f[2]]
                            };
                            let got = face_flux4(l, r, g);
                            assert_eq!(want.map(f64::to_bits), got.map(f64::to_bits), "{l:?} {r:?}");
                            n += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(n, 1200);
    }

    #[test]
    fn next_to_a_dry_bed_the_front_runs_at_u_plus_2c() {
        // still water h against a dry bed: HLL with the left wave at -c and the
        // dry front at u + 2c = 2c (Toro 2001 §10.6) passes the mass flux
        // (s_R q_L - s_L q_R + s_L s_R (h_R - h_L)) / (s_R - s_L) = 2 c h / 3
        // (with the front at u + c it would be c h / 2), and the same water
        // moving at u > 0 fronts at u + 2c
        let g = 9.81;
        for h in [0.1f64, 1.0, 2.5] {
            let c = (g * h).sqrt();
            let f = face_flux4([h, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], g);
            assert!((f[0] - 2.0 * c * h / 3.0).abs() < 1e-12 * c * h, "{h}: {}", f[0]);
            let u = 0.5 * c;
            let (sl, sr) = (u - c, u + 2.0 * c);
            let want = (sr * h * u + sl * sr * (0.0 - h)) / (sr - sl);
            let f = face_flux4([h, 0.0, u, 0.0], [0.0, 0.0, 0.0, 0.0], g);
            assert!((f[0] - want).abs() < 1e-12 * c * h, "{h}: {} against {want}", f[0]);
        }
    }
}
