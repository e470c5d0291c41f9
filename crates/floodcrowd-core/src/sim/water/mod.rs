//! The water of a world behind one interface (issue 32): which model runs is
//! asked here and nowhere else in `sim`.
//!
//! The models are a closed set, so they are an enum, [`WaterModel`]: SPH
//! particles (the 3D water of the street scenes, also "no water": a world
//! with no particle, emitter or inlet) and the shallow-water grid (`[water]
//! model = "swe"`, and `"file"`, whose grid is set from a flood read from
//! files). An enum rather than a trait object because the SPH water is
//! two-way coupled: its stages interleave with the bodies' (contacts,
//! reactions, projection) and read the world's grid, solvers and people, so
//! a trait would have to hand the whole world to every method; what differs
//! between the models is the stage list and a handful of queries, which
//! match on the enum here:
//!
//! - the step: [`World::stages`] (`sph::WCSPH`, `sph::DFSPH`,
//!   `shallow::SWE`, or the people alone);
//! - the routing samples: [`World::with_water_samples`] (particles, or wet
//!   cells);
//! - the flood map's depth and speed: [`World::map_depth_speed`];
//! - where safe people are: [`World::safe_people_are_indoors`];
//! - the checkpoint's flood state: `flood_state`, `set_flood_state`.
//!
//! Sensing and loads, hazard fields and the audit are stages or outputs of
//! each model (`sph.rs`, `shallow.rs`).

pub(in crate::sim) mod shallow;
pub(in crate::sim) mod sph;
pub mod window;

use super::step::{Stage, CROWD};
use super::{World, SPRAY_NEIGHBOURS};
use crate::swe::ShallowWater;
use glam::Vec3;
use rayon::prelude::*;
use shallow::{FloodSeries, FloodState};

/// Which water a world has.
pub(in crate::sim) enum WaterModel {
    /// SPH particles (or none at all).
    Particles,
    /// The shallow-water grid (`[water] model = "swe"` or `"file"`).
    Shallow(Box<Flood>),
}

/// A shallow-water flood: the grid, and for `model = "file"` the frames it is set from.
pub(in crate::sim) struct Flood {
    pub(in crate::sim) grid: ShallowWater,
    /// The frames of a flood read from a file (given by `World::set_flood_series`).
    pub(in crate::sim) series: Option<FloodSeries>,
    /// True for `model = "file"`: the grid is set from `series`, not stepped.
    pub(in crate::sim) external: bool,
    /// Windows of 3D SPH inside the flood (`[[windows]]`, issue 35).
    pub(in crate::sim) windows: Vec<window::Window>,
}

impl WaterModel {
    /// The model for a world built with the shallow-water `grid` (None: particles).
    pub(in crate::sim) fn new(grid: Option<ShallowWater>, external: bool, windows: &[window::WindowConfig]) -> Self {
        match grid {
            Some(grid) => WaterModel::Shallow(Box::new(Flood {
                grid,
                series: None,
                external,
                windows: windows.iter().cloned().enumerate().map(|(k, c)| window::Window::new(k, c)).collect(),
            })),
            None => WaterModel::Particles,
        }
    }
}

impl World {
    /// The shallow-water grid of a `[water] model = "swe"` or `"file"` world (None for SPH).
    pub fn shallow(&self) -> Option<&ShallowWater> {
        match &self.water.model {
            WaterModel::Shallow(f) => Some(&f.grid),
            WaterModel::Particles => None,
        }
    }

    /// The windows of 3D SPH in the flood (none for an SPH world).
    pub fn windows(&self) -> &[window::Window] {
        match &self.water.model {
            WaterModel::Shallow(f) => &f.windows,
            WaterModel::Particles => &[],
        }
    }

    /// The stage list this world steps with (module docs of `sim::step`).
    pub(in crate::sim) fn stages(&self) -> &'static [Stage] {
        match &self.water.model {
            WaterModel::Shallow(_) => shallow::SWE,
            WaterModel::Particles
                if !self.water.particles.is_empty() || !self.sources.emitters.is_empty() || !self.sources.inlets.is_empty() =>
            {
                if self.water.params.solver == crate::sph::params::SolverKind::Dfsph {
                    sph::DFSPH
                } else {
                    sph::WCSPH // also the paper's solver: the same stages, its own equation of state
                }
            }
            WaterModel::Particles => CROWD,
        }
    }

    /// Safe people are indoors in a shelter (the shallow-water town), not
    /// bodies in the open that keep each other apart (the SPH scenes).
    pub(in crate::sim) fn safe_people_are_indoors(&self) -> bool {
        matches!(self.water.model, WaterModel::Shallow(_))
    }

    /// `f(positions [m], velocities [m/s], sample spacing [m])` of the water
    /// samples the routing costs read: the particles, or the centres of the
    /// wet open cells (deeper than `wet_depth` [m]) with their depth-averaged
    /// velocity, each sample wetting one cell.
    pub(in crate::sim) fn with_water_samples<R>(&self, wet_depth: f64, f: impl FnOnce(&[Vec3], &[Vec3], f64) -> R) -> R {
        match &self.water.model {
            WaterModel::Shallow(flood) => {
                let w = &flood.grid;
                let wet: Vec<usize> = (0..w.h.len()).filter(|&k| !w.blocked[k] && w.h[k] >= wet_depth).collect();
                let pos: Vec<Vec3> = wet
                    .iter()
                    .map(|&k| {
                        let c = w.centre(k);
                        Vec3::new(c[0] as f32, c[1] as f32, 0.0)
                    })
                    .collect();
                let vel: Vec<Vec3> = wet.iter().map(|&k| Vec3::new((w.hu[k] / w.h[k]) as f32, (w.hv[k] / w.h[k]) as f32, 0.0)).collect();
                f(&pos, &vel, w.cell)
            }
            WaterModel::Particles => f(&self.water.particles.pos, &self.water.particles.vel, self.water.params.spacing as f64),
        }
    }

    /// Depth [m] and depth-averaged horizontal speed [m/s] on the `nx × ny`
    /// map cells of edge `cell` [m] from the domain's corner (row-major): the
    /// flood's values at the cell centres (bilinear), or the particles'
    /// columns per cell (`hazard::column`, spray left out).
    pub(in crate::sim) fn map_depth_speed(&self, cell: f32, nx: usize, ny: usize) -> (Vec<f32>, Vec<f32>) {
        let b = self.solids.domain.bounds;
        match &self.water.model {
            WaterModel::Shallow(flood) => (0..nx * ny)
                .into_par_iter()
                .map(|k| {
                    let x = b.min.x as f64 + ((k % nx) as f64 + 0.5) * cell as f64;
                    let y = b.min.y as f64 + ((k / nx) as f64 + 0.5) * cell as f64;
                    let (d, u, v) = flood.grid.sample(x, y);
                    (d as f32, u.hypot(v) as f32)
                })
                .unzip(),
            WaterModel::Particles => {
                let w = &self.water.particles;
                let keep = self.exec.pool.install(|| crate::hazard::column::water_mask(&w.pos, self.water.params.h(), SPRAY_NEIGHBOURS));
                let (depth, vel, _) =
                    crate::hazard::column::cell_columns(&w.pos, &w.vel, &keep, self.water.params.spacing, b.min.truncate(), cell, nx, ny);
                (depth, vel.iter().map(|v| v.truncate().length()).collect())
            }
        }
    }

    /// What a checkpoint keeps of the flood (None for particles: they are kept with the world's state).
    pub(in crate::sim) fn flood_state(&self) -> Option<FloodState> {
        match &self.water.model {
            WaterModel::Shallow(f) => Some(FloodState::of(&f.grid)),
            WaterModel::Particles => None,
        }
    }

    /// Put a checkpoint's flood state back (the same configuration: the same model and grid).
    pub(in crate::sim) fn set_flood_state(&mut self, state: Option<FloodState>) {
        if let (WaterModel::Shallow(f), Some(st)) = (&mut self.water.model, state) {
            st.restore(&mut f.grid);
        }
    }
}
