//! Per-polygon cost and passability, kept outside the immutable mesh (Recast's
//! `dtQueryFilter`; STYLE.md lesson 13).

use super::NavMesh;
use glam::{DVec2, Vec3};

/// Cost and passable flag per navmesh polygon.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QueryFilter {
    /// `Cost(pln_i)` of eq. 14 [-] (≥ 0): the path effort is `∫ (1 + cost) dl`.
    pub cost: Vec<f64>,
    /// `false` excludes the polygon from every path.
    pub passable: Vec<bool>,
}

impl QueryFilter {
    /// Zero cost everywhere, everything passable.
    pub fn uniform(n: usize) -> Self {
        QueryFilter { cost: vec![0.0; n], passable: vec![true; n] }
    }

    /// SPEC eq. 14: `Cost = α · (agents per m² in the polygon) + β · (mean water
    /// speed over the polygon × its wet fraction)`. The wet fraction is the share
    /// of the polygon's area covered by water columns, counted on a grid of cell
    /// `wet_cell` [m] (the water particle spacing): each occupied cell wets `wet_cell²`.
    pub fn from_crowd_and_water(
        mesh: &NavMesh,
        agents: &[DVec2],
        water_pos: &[Vec3],
        water_vel: &[Vec3],
        alpha: f64,
        beta: f64,
        wet_cell: f64,
    ) -> Self {
        let n = mesh.len();
        let mut count = vec![0usize; n];
        for &a in agents {
            if let Some(t) = mesh.locate(a) {
                count[t] += 1;
            }
        }
        let mut speed_sum = vec![0.0f64; n];
        let mut wet_n = vec![0usize; n];
        let mut cells: Vec<Vec<(i64, i64)>> = vec![Vec::new(); n];
        for (x, v) in water_pos.iter().zip(water_vel) {
            let p = DVec2::new(x.x as f64, x.y as f64);
            if let Some(t) = mesh.locate(p) {
                speed_sum[t] += (v.x as f64).hypot(v.y as f64);
                wet_n[t] += 1;
                cells[t].push(((p.x / wet_cell).floor() as i64, (p.y / wet_cell).floor() as i64));
            }
        }
        let cost = (0..n)
            .map(|t| {
                let area = mesh.areas[t].max(1e-12);
                let crowd = count[t] as f64 / area;
                let water = if wet_n[t] == 0 {
                    0.0
                } else {
                    let mut cs = std::mem::take(&mut cells[t]);
                    cs.sort_unstable();
                    cs.dedup();
                    let wet = (cs.len() as f64 * wet_cell * wet_cell / area).min(1.0);
                    speed_sum[t] / wet_n[t] as f64 * wet
                };
                alpha * crowd + beta * water
            })
            .collect();
        QueryFilter { cost, passable: vec![true; n] }
    }
}
