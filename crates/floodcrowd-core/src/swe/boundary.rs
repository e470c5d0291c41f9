//! Boundary conditions of the shallow-water grid (issue 16): walls, free
//! outflow, an inflow hydrograph (m³/s over time) and a water-level
//! hydrograph, by ghost states at the boundary faces (Toro 2001, §9.2).

use serde::{Deserialize, Serialize};

/// A time series `(t [s], value)` read by linear interpolation, held constant
/// before its first and after its last point.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Hydrograph(pub Vec<(f64, f64)>);

impl Hydrograph {
    /// The value at `t` [s].
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.0;
        match p.len() {
            0 => 0.0,
            1 => p[0].1,
            _ => {
                if t <= p[0].0 {
                    return p[0].1;
                }
                for w in p.windows(2) {
                    if t <= w[1].0 {
                        let s = (t - w[0].0) / (w[1].0 - w[0].0).max(1e-300);
                        return w[0].1 + s * (w[1].1 - w[0].1);
                    }
                }
                p[p.len() - 1].1
            }
        }
    }
}

/// What one side of the grid is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SideBc {
    /// A reflecting wall.
    Wall,
    /// Free outflow: on a bed sloping down towards the side, subcritical
    /// water leaves at the normal depth of its discharge (Manning, the slope
    /// of the edge cells' beds), else by zero gradient of depth and velocity
    /// ([`outflow_ghost`]).
    Outflow,
    /// Inflow discharge [m³/s] over time, spread evenly over the side's open cells.
    Inflow {
        /// Discharge [m³/s] over time [s].
        discharge: Hydrograph,
    },
    /// Water level (surface elevation) [m] over time, the velocity from inside.
    Level {
        /// Surface elevation [m] over time [s].
        level: Hydrograph,
    },
}

/// The four sides (west x−, east x+, south y−, north y+).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Boundaries {
    /// x = x_min.
    pub west: SideBc,
    /// x = x_max.
    pub east: SideBc,
    /// y = y_min.
    pub south: SideBc,
    /// y = y_max.
    pub north: SideBc,
}

impl Default for Boundaries {
    fn default() -> Self {
        Boundaries { west: SideBc::Wall, east: SideBc::Wall, south: SideBc::Wall, north: SideBc::Wall }
    }
}

/// The ghost state beyond a boundary face, in the face's frame, from the
/// inside face state `(h, z, un, ut)` (`un` pointing out of the domain), at
/// time `t` [s], gravity `g` [m/s²]; a free outflow also takes the bed slope
/// down towards the side `slope` [-] and Manning's `n` ([`outflow_ghost`]).
pub fn ghost(bc: &SideBc, (h, z, un, ut): (f64, f64, f64, f64), t: f64, g: f64, slope: f64, n: f64) -> (f64, f64, f64, f64) {
    match bc {
        SideBc::Wall => (h, z, -un, ut),
        SideBc::Outflow => outflow_ghost(h, z, un, ut, slope, n, g),
        SideBc::Level { level } => {
            // the surface held, the velocity from the outgoing Riemann invariant
            // un + 2c (Toro 2001 §9.2.2), an inflow no faster than critical:
            // both characteristics would enter, and only the level is given
            let hg = (level.at(t) - z).max(0.0);
            let (ci, cg) = ((g * h).sqrt(), (g * hg).sqrt());
            let ug = (un + 2.0 * ci - 2.0 * cg).max(-cg);
            (hg, z, ug, ut)
        }
        // inflow faces take their flux from `inflow_flux`; as a ghost, still water
        SideBc::Inflow { .. } => (h, z, 0.0, ut),
    }
}

/// The ghost state beyond a free-outflow face from the inside face state
/// `(h, z, un, ut)` (`un` out of the domain), the bed slope `slope` [-] down
/// towards the side and Manning's `n` [s/m^(1/3)] (issue 31). Water leaving
/// subcritically on a slope leaves at the normal depth of its unit discharge
/// `q = h un`, `h_n = (q n / √S)^{3/5}`, with the velocity from the
/// outgoing Riemann invariant `un + 2c` (Toro 2001 §9.2.2): a channel fed at
/// its normal discharge keeps its normal depth to the last cell. (By zero
/// gradient alone, the edge cell of a channel on a 0.003 slope dammed the
/// water 1.6-1.8 m deep where the normal depth is 1 m: one characteristic
/// enters a subcritical outflow, and something must be given on it. Keeping
/// the surface's slope in the edge cell instead, by extrapolating η beyond
/// it, drained that cell to a supercritical 0.44-0.62 m on slopes of 0.003
/// and 0.01.) On a
/// flat or reverse bed, without friction, for water entering, or leaving
/// supercritically: zero gradient, as before.
pub fn outflow_ghost(h: f64, z: f64, un: f64, ut: f64, slope: f64, n: f64, g: f64) -> (f64, f64, f64, f64) {
    if slope <= 0.0 || n <= 0.0 || un <= 0.0 || h <= 0.0 {
        return (h, z, un, ut);
    }
    let q = h * un;
    let hn = (q * n / slope.sqrt()).powf(0.6);
    let cn = (g * hn).sqrt();
    // a steep channel (its normal flow supercritical) is driven from upstream alone
    // (decided by the normal flow, not the edge cell's state: near the critical
    // slope a transient at the edge went supercritical and stayed so)
    if q / hn >= cn {
        return (h, z, un, ut);
    }
    let ug = un + 2.0 * (g * h).sqrt() - 2.0 * cn;
    (hn, z, ug.max(0.0), ut)
}

/// The flux through an inflow face, in the face frame (`dir` = +1: the flow
/// enters along +normal, −1: along −normal): exactly the unit discharge
/// `q_in` [m²/s], with its momentum flux `q²/h + g h²/2` at the inside depth
/// `h` [m] (at least the critical depth of `q_in`).
pub fn inflow_flux(q_in: f64, h: f64, dir: f64, g: f64) -> super::riemann::FaceFlux {
    let hc = (q_in * q_in / g).cbrt();
    let hb = h.max(hc);
    let mom = if hb > 0.0 { q_in * q_in / hb } else { 0.0 } + 0.5 * g * h * h;
    let f = [dir * q_in, mom, 0.0];
    super::riemann::FaceFlux { left: f, right: f }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydrographs_interpolate_and_hold() {
        let h = Hydrograph(vec![(0.0, 1.0), (10.0, 3.0)]);
        assert_eq!(h.at(-1.0), 1.0);
        assert_eq!(h.at(5.0), 2.0);
        assert_eq!(h.at(20.0), 3.0);
    }
}
