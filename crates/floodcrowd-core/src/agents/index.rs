//! The per-step neighbour index of the active agents (one list per agent,
//! shared by every query of the step).

use super::state::{AgentState, Agents};
use crate::grid::CellGrid;
use glam::{DVec2, Vec3};
use rayon::prelude::*;

/// The active agents on the cell grid (SPEC §S2's one grid, over the x–y
/// positions), for every neighbour query of one step.
pub struct AgentIndex {
    /// Active agent indices, in the order `flat` holds them.
    pub active: Vec<usize>,
    flat: Vec<Vec3>,
    sorted: Vec<Vec3>,
    perm: Vec<u32>,
    /// Where each agent sits in `active` (`u32::MAX` when inactive).
    slot: Vec<u32>,
    grid: CellGrid,
    /// Each active agent's neighbours within the cell size, found once per build
    /// (`lists[start[s]..start[s + 1]]` for the agent sorted `s`-th, `s =
    /// rank[k]` for the agent in slot `k`: agent index and squared distance
    /// [m²], in the order a grid query visits them), so that the
    /// step's several queries round an agent (density, local scan, forces) scan a
    /// short list instead of nine cells each.
    start: Vec<u32>,
    lists: Vec<(u32, f32)>,
    /// The sorted position of the agent in each slot.
    rank: Vec<u32>,
    /// The crowd's period along x and y [m] (0: not periodic) and the periodic
    /// box's lower corner: a query near one side also visits the images of the
    /// agents near the other (issue 30).
    period: [f32; 2],
    origin: [f32; 2],
}

impl AgentIndex {
    /// Index the active agents with cells of `radius` [m] (the largest query radius).
    pub fn build(agents: &Agents, radius: f64) -> AgentIndex {
        Self::build_of(agents, radius, |s| s.is_active())
    }

    /// Index the agents whose state passes `keep`.
    pub fn build_of(agents: &Agents, radius: f64, keep: impl Fn(AgentState) -> bool) -> AgentIndex {
        let mut index = Self::bare(agents, radius, keep);
        index.build_lists();
        index
    }

    /// Index the agents whose state passes `keep`, without the neighbour lists
    /// (for a single query per agent, where building them would double the
    /// grid scans: [`Self::near_agent`] then queries the grid).
    pub fn bare(agents: &Agents, radius: f64, keep: impl Fn(AgentState) -> bool) -> AgentIndex {
        let active: Vec<usize> = (0..agents.len()).filter(|&i| keep(agents.state[i])).collect();
        let flat: Vec<Vec3> = active.iter().map(|&i| Vec3::new(agents.pos[i].x as f32, agents.pos[i].y as f32, 0.0)).collect();
        let mut grid = CellGrid::new(radius.max(1e-3) as f32);
        let perm = grid.build(&flat).to_vec();
        let sorted = perm.iter().map(|&k| flat[k as usize]).collect();
        let mut slot = vec![u32::MAX; agents.len()];
        for (k, &i) in active.iter().enumerate() {
            slot[i] = k as u32;
        }
        let period = [agents.period[0] as f32, agents.period[1] as f32];
        let origin = [agents.period_origin[0] as f32, agents.period_origin[1] as f32];
        AgentIndex { active, flat, sorted, perm, slot, grid, start: Vec::new(), lists: Vec::new(), rank: Vec::new(), period, origin }
    }

    /// Query the grid at `q` and, in a periodic crowd, at the images of `q`
    /// within `r` [m] of a periodic side (shifted by a period, so the squared
    /// distances are those to the nearest image; a period is longer than 2 r).
    fn for_each_image(&self, q: Vec3, r: f32, mut f: impl FnMut(usize, f32)) {
        self.grid.for_each_within(&self.sorted, q, r, &mut f);
        if self.period == [0.0, 0.0] {
            return;
        }
        let shifts = |k: usize| -> [f32; 3] {
            let (l, o) = (self.period[k], self.origin[k]);
            let v = if k == 0 { q.x } else { q.y };
            if l <= 0.0 {
                [0.0, f32::NAN, f32::NAN]
            } else if v - o < r {
                [0.0, l, f32::NAN]
            } else if o + l - v < r {
                [0.0, -l, f32::NAN]
            } else {
                [0.0, f32::NAN, f32::NAN]
            }
        };
        for sx in shifts(0) {
            for sy in shifts(1) {
                if sx.is_nan() || sy.is_nan() || (sx == 0.0 && sy == 0.0) {
                    continue;
                }
                self.grid.for_each_within(&self.sorted, q + Vec3::new(sx, sy, 0.0), r, &mut f);
            }
        }
    }

    /// The neighbour lists of every active agent (in parallel, by chunks of the
    /// agents in cell order, the rows round a cell found once for all of its
    /// agents; at 10,000 agents building the lists is about a sixth of the
    /// crowd step, measured).
    fn build_lists(&mut self) {
        const CHUNK: usize = 256;
        let r = self.grid.cell_size();
        let n = self.active.len();
        // the agent index of each sorted position
        let agent: Vec<u32> = self.perm.iter().map(|&k| self.active[k as usize] as u32).collect();
        let periodic = self.period != [0.0, 0.0];
        // per chunk of sorted positions: the list length of each agent, and the lists back to back
        type Chunk = (Vec<u32>, Vec<(u32, f32)>);
        let chunks: Vec<Chunk> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut counts, mut items) = (Vec::with_capacity(CHUNK), Vec::with_capacity(CHUNK * 16));
                let mut rows = (usize::MAX, [(0u32, 0u32); 9]);
                for s in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let before = items.len();
                    let q = self.sorted[s];
                    let me = agent[s];
                    let mut visit = |t: usize, d2: f32| {
                        let j = agent[t];
                        if j != me {
                            items.push((j, d2));
                        }
                    };
                    if periodic {
                        self.for_each_image(q, r, visit);
                    } else {
                        // the scan of `CellGrid::for_each_within`, on the rows of s's cell
                        let cell = self.grid.particle_cell(s);
                        if rows.0 != cell {
                            rows = (cell, self.grid.rows_around_cell(cell));
                        }
                        let r2 = r * r;
                        for &(a, b) in &rows.1 {
                            for t in a as usize..b as usize {
                                let d2 = (self.sorted[t] - q).length_squared();
                                if d2 < r2 {
                                    visit(t, d2);
                                }
                            }
                        }
                    }
                    counts.push((items.len() - before) as u32);
                }
                (counts, items)
            })
            .collect();
        self.start.clear();
        self.start.reserve(n + 1);
        self.start.push(0);
        self.lists.clear();
        for (counts, items) in chunks {
            for c in counts {
                let last = *self.start.last().unwrap();
                self.start.push(last + c);
            }
            self.lists.extend(items);
        }
        self.rank = vec![0; n];
        for (s, &k) in self.perm.iter().enumerate() {
            self.rank[k as usize] = s as u32;
        }
    }

    /// Visit every other active agent closer than `r` [m] (at most the cell size)
    /// to agent `i` standing at `p` (its position when the index was built), with
    /// its squared distance: the same agents, in the same order, as
    /// `near(p, r, i, f)`, from `i`'s list when `i` is indexed.
    pub fn near_agent(&self, i: usize, p: DVec2, r: f64, mut f: impl FnMut(usize, f64)) {
        let k = self.slot[i];
        if k == u32::MAX || self.start.is_empty() {
            return self.near(p, r, i, f);
        }
        let r = (r as f32).min(self.grid.cell_size());
        let r2 = r * r;
        let s = self.rank[k as usize] as usize;
        let (a, b) = (self.start[s] as usize, self.start[s + 1] as usize);
        for &(j, d2) in &self.lists[a..b] {
            if d2 < r2 {
                f(j as usize, d2 as f64);
            }
        }
    }

    /// Visit every other active agent closer than `r` [m] (at most the cell size) to
    /// point `p` (x, y), with its squared distance; `skip` is left out.
    pub fn near(&self, p: DVec2, r: f64, skip: usize, mut f: impl FnMut(usize, f64)) {
        let q = Vec3::new(p.x as f32, p.y as f32, 0.0);
        let r = (r as f32).min(self.grid.cell_size());
        self.for_each_image(q, r, |s, d2| {
            let j = self.active[self.perm[s] as usize];
            if j != skip {
                f(j, d2 as f64);
            }
        });
    }

    /// Is agent `i` indexed (active)?
    pub fn has(&self, i: usize) -> bool {
        self.slot[i] != u32::MAX
    }

    /// Agent `i`'s indexed position (x, y).
    pub fn position(&self, i: usize) -> DVec2 {
        let v = self.flat[self.slot[i] as usize];
        DVec2::new(v.x as f64, v.y as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::crowd::AgentSpec;
    use rand::{RngExt, SeedableRng};

    /// Agents scattered over a 12 m × 9 m box (a few in one spot, some inactive).
    fn crowd(seed: u64) -> Agents {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut a = Agents::default();
        for k in 0..400 {
            let p = if k % 50 == 0 { [3.0, 3.0] } else { [rng.random_range(0.0..12.0), rng.random_range(0.0..9.0)] };
            a.push(&AgentSpec::at(p), 0.0);
        }
        for i in (0..a.len()).step_by(7) {
            a.state[i] = AgentState::Safe;
        }
        a
    }

    /// What `near` visits from agent `i`'s indexed position.
    fn by_grid(index: &AgentIndex, i: usize, r: f64) -> Vec<(usize, f64)> {
        let mut v = Vec::new();
        index.near(index.position(i), r, i, |j, d2| v.push((j, d2)));
        v
    }

    #[test]
    fn each_agents_list_holds_what_a_grid_query_visits_in_its_order() {
        for periodic in [false, true] {
            let mut a = crowd(3);
            if periodic {
                a.period = [12.0, 0.0];
                a.period_origin = [0.0, 0.0];
            }
            let index = AgentIndex::build(&a, 1.7);
            let mut listed = 0;
            for i in 0..a.len() {
                if !a.state[i].is_active() {
                    assert!(!index.has(i));
                    continue;
                }
                for r in [0.6, 1.7] {
                    let mut got = Vec::new();
                    index.near_agent(i, index.position(i), r, |j, d2| got.push((j, d2)));
                    let want = by_grid(&index, i, r);
                    assert_eq!(got, want, "agent {i}, radius {r}, periodic {periodic}");
                    assert!(got.iter().all(|&(j, _)| j != i && a.state[j].is_active()));
                    listed += got.len();
                }
            }
            assert!(listed > 1000, "{listed}");
        }
    }
}
