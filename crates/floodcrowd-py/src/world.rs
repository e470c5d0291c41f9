//! `World`: the core world, stepped from Python, read as bulk numpy arrays.

use crate::conv::{dvec3_array, f64_array, vec3_array};
use crate::errors::{to_py, ScenarioError};
use floodcrowd_core::sim::{FloodSeries, World as CoreWorld, WorldConfig};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A scene (water and agents) built from a resolved configuration (JSON text).
#[pyclass(name = "World", module = "floodcrowd._floodcrowd")]
pub struct PyWorld {
    inner: CoreWorld,
}

#[pymethods]
impl PyWorld {
    /// Build from the JSON of a resolved world configuration.
    #[new]
    fn new(py: Python<'_>, config_json: &str) -> PyResult<Self> {
        let cfg: WorldConfig =
            serde_json::from_str(config_json).map_err(|e| ScenarioError::new_err(format!("invalid world configuration: {e}")))?;
        let inner = py.detach(|| CoreWorld::new(cfg)).map_err(to_py)?;
        Ok(PyWorld { inner })
    }

    /// Take one step; returns its length [s]. `max_dt` [s] caps an adaptive step.
    #[pyo3(signature = (max_dt=None))]
    fn step(&mut self, py: Python<'_>, max_dt: Option<f32>) -> PyResult<f32> {
        let w = &mut self.inner;
        py.detach(|| w.step(max_dt)).map_err(to_py)
    }

    /// Step until the simulated time reaches `t_end` [s] (landing on it), or
    /// until `max_steps` steps were taken. Returns the number of steps. The GIL
    /// is released meanwhile.
    #[pyo3(signature = (t_end, max_steps=None))]
    fn advance_to(&mut self, py: Python<'_>, t_end: f64, max_steps: Option<u64>) -> PyResult<u64> {
        let w = &mut self.inner;
        py.detach(|| w.advance_to(t_end, max_steps)).map_err(to_py)
    }

    /// The world's state as bytes (core `sim::checkpoint`): restore it with
    /// `restore` into a world built from the same configuration and thread count.
    fn checkpoint<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.inner.checkpoint())
    }

    /// Restore a `checkpoint` (bytes); the run then continues exactly as the
    /// one that wrote it would have.
    fn restore(&mut self, data: &[u8]) -> PyResult<()> {
        self.inner.restore(data).map_err(to_py)
    }

    /// Water positions [m], `[(N, 3) f32]`, in storage order (see `ids`).
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.particles().pos)
    }

    /// Water velocities [m/s], `[(N, 3) f32]`.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.particles().vel)
    }

    /// Water accelerations of the last step [m/s²], `[(N, 3) f32]`.
    fn accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.particles().acc)
    }

    /// Densities [kg/m³], `[(N,) f32]`.
    fn densities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.particles().rho)
    }

    /// Pressures [Pa], `[(N,) f32]`.
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.particles().p)
    }

    /// Stable particle ids, `[(N,) u32]`.
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, &self.inner.particles().id)
    }

    /// Boundary sample positions [m], `[(M, 3) f32]`.
    fn boundary_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.boundary().pos)
    }

    /// Number of agents (all of them, whatever their state).
    #[getter]
    fn num_agents(&self) -> usize {
        self.inner.agents().len()
    }

    /// Agent foot points [m], `[(A, 3) f64]`, indexed by agent id.
    fn agent_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dvec3_array(py, &self.inner.agents().pos)
    }

    /// Agent velocities [m/s], `[(A, 3) f64]`.
    fn agent_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dvec3_array(py, &self.inner.agents().vel)
    }

    /// Agent states as codes `[(A,) u8]`: 0 walking, 1 wading, 2 unstable, 3 swept, 4 safe, 5 exited, 6 carried_away.
    fn agent_states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        PyArray1::from_vec(py, self.inner.agents().state.iter().map(|&s| s as u8).collect())
    }

    /// Water depth at each agent [m], `[(A,) f64]`, filtered over the reaction
    /// time `agent_model.sensing_time` (what the verdicts use).
    fn agent_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64_array(py, &self.inner.agents().depth)
    }

    /// Depth-averaged water velocity at each agent [m/s], `[(A, 3) f64]`, filtered.
    fn agent_flows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dvec3_array(py, &self.inner.agents().flow)
    }

    /// Depth sensed at each agent in the last step [m], `[(A,) f64]` (unfiltered).
    fn agent_sensed_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64_array(py, &self.inner.agents().sensed_depth)
    }

    /// Flow sensed at each agent in the last step [m/s], `[(A, 3) f64]` (unfiltered).
    fn agent_sensed_flows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dvec3_array(py, &self.inner.agents().sensed_flow)
    }

    /// Flood map of the current state on cells of edge `cell` [m]: dict of
    /// depth [m], speed [m/s] and hr [-], each `[(ny, nx) f32]` from the domain's
    /// south-west corner (the agents' column definition, the scenario's land use).
    fn flood_map<'py>(&self, py: Python<'py>, cell: f32) -> PyResult<Bound<'py, PyDict>> {
        if cell.is_nan() || cell <= 0.0 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!("flood_map: cell = {cell} m, must be > 0")));
        }
        let (nx, ny, depth, speed, hr) = self.inner.flood_map(cell);
        let d = PyDict::new(py);
        d.set_item("depth", PyArray1::from_vec(py, depth).reshape([ny, nx])?)?;
        d.set_item("speed", PyArray1::from_vec(py, speed).reshape([ny, nx])?)?;
        d.set_item("hr", PyArray1::from_vec(py, hr).reshape([ny, nx])?)?;
        Ok(d)
    }

    /// The shallow-water flood of a `[water] model = "swe"` world (None for
    /// SPH): dict of time [s] (the flood's own clock, at most one of its steps
    /// ahead of the world's), origin (x, y) [m], cell [m], steps, and
    /// `[(ny, nx) f32]` grids depth [m], u and v [m/s], bed [m], plus blocked
    /// `[(ny, nx) bool]` and budget (boundary_in, boundary_out, rain, clipped) [m³].
    fn swe_state<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(w) = self.inner.shallow() else { return Ok(None) };
        let dry = w.params.dry_depth;
        let f32s = |v: Vec<f32>| PyArray1::from_vec(py, v).reshape([w.ny, w.nx]);
        let vel = |q: &[f64]| -> Vec<f32> { (0..w.h.len()).map(|k| if w.h[k] > dry { (q[k] / w.h[k]) as f32 } else { 0.0 }).collect() };
        let d = PyDict::new(py);
        d.set_item("time", w.time)?;
        d.set_item("origin", (w.origin[0], w.origin[1]))?;
        d.set_item("cell", w.cell)?;
        d.set_item("steps", w.steps)?;
        d.set_item("depth", f32s(w.h.iter().map(|&h| h as f32).collect())?)?;
        d.set_item("u", f32s(vel(&w.hu))?)?;
        d.set_item("v", f32s(vel(&w.hv))?)?;
        d.set_item("bed", f32s(w.bed.iter().map(|&b| b as f32).collect())?)?;
        d.set_item("blocked", PyArray1::from_slice(py, &w.blocked).reshape([w.ny, w.nx])?)?;
        let b = PyDict::new(py);
        b.set_item("boundary_in", w.budget.boundary_in)?;
        b.set_item("boundary_out", w.budget.boundary_out)?;
        b.set_item("rain", w.budget.rain)?;
        b.set_item("clipped", w.budget.clipped)?;
        b.set_item("volume", w.volume())?;
        d.set_item("budget", b)?;
        Ok(Some(d))
    }

    /// Give a `[water] model = "file"` world its flood: `times` `[(T,) f64]` [s]
    /// on the scenario's clock (increasing), `depth` [m], `u`, `v` [m/s]
    /// `[(T, ny, nx) f32]` on the grid of `swe_state()`; linear in time between
    /// frames, held before the first and after the last.
    fn set_flood_series(
        &mut self,
        py: Python<'_>,
        times: PyReadonlyArray1<'_, f64>,
        depth: PyReadonlyArray3<'_, f32>,
        u: PyReadonlyArray3<'_, f32>,
        v: PyReadonlyArray3<'_, f32>,
    ) -> PyResult<()> {
        if [u.shape(), v.shape()].iter().any(|s| *s != depth.shape()) {
            return Err(ScenarioError::new_err(format!(
                "flood series: u {:?} and v {:?} must have the shape of depth {:?}",
                u.shape(),
                v.shape(),
                depth.shape()
            )));
        }
        if let Some(w) = self.inner.shallow() {
            if depth.shape()[1..] != [w.ny, w.nx] {
                return Err(ScenarioError::new_err(format!(
                    "flood series: frames of {:?} cells, the grid has (ny, nx) = ({}, {})",
                    &depth.shape()[1..],
                    w.ny,
                    w.nx
                )));
            }
        }
        let series = FloodSeries::new(
            times.as_array().to_vec(),
            depth.as_array().iter().copied().collect(),
            u.as_array().iter().copied().collect(),
            v.as_array().iter().copied().collect(),
            depth.shape()[1] * depth.shape()[2],
        )
        .map_err(to_py)?;
        let w = &mut self.inner;
        py.detach(|| w.set_flood_series(series)).map_err(to_py)
    }

    /// Hazard rating HR at each agent [-], `[(A,) f64]`.
    fn agent_hazards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64_array(py, &self.inner.agents().hazard)
    }

    /// Largest HR each agent has met [-], `[(A,) f64]`.
    fn agent_max_hazards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64_array(py, &self.inner.agents().max_hazard)
    }

    /// Hydrodynamic force of the water on each body at the last step [N], `[(A, 3) f64]`.
    fn agent_water_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dvec3_array(py, &self.inner.agents().water_force)
    }

    /// Per-agent constants: dict of `radius` [m], `height` [m], `mass` [kg], `speed` [m/s], `age` [years], `group`.
    fn agent_bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = &self.inner.agents();
        let d = PyDict::new(py);
        d.set_item("radius", f64_array(py, &a.radius))?;
        d.set_item("height", f64_array(py, &a.height))?;
        d.set_item("mass", f64_array(py, &a.mass))?;
        d.set_item("speed", f64_array(py, &a.speed))?;
        d.set_item("age", f64_array(py, &a.age))?;
        d.set_item("group", PyArray1::from_slice(py, &a.group))?;
        Ok(d)
    }

    /// Each agent's current path `[(K, 2) f64]` [m] (a list, empty without a goal).
    fn agent_paths<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        self.inner
            .agents()
            .path
            .iter()
            .map(|p| {
                let flat: Vec<f64> = p.iter().flat_map(|q| [q.x, q.y]).collect();
                PyArray1::from_vec(py, flat).reshape([p.len(), 2])
            })
            .collect()
    }

    /// Events from index `start` on, as a table of columns (a dict of equal-length
    /// columns): time [s] `(E,) f64`, agent `(E,) u32`, x, y, z [m] `(E,) f64`,
    /// from and to `(E,) u8` (state codes, `AGENT_STATES`), cause (list of str),
    /// depth [m] and flow_speed [m/s] `(E,) f64`.
    #[pyo3(signature = (start=0))]
    fn events<'py>(&self, py: Python<'py>, start: usize) -> PyResult<Bound<'py, PyDict>> {
        let ev = &self.inner.events()[start.min(self.inner.events().len())..];
        let col = |f: &dyn Fn(&floodcrowd_core::agents::Event) -> f64| PyArray1::from_vec(py, ev.iter().map(f).collect::<Vec<f64>>());
        let d = PyDict::new(py);
        d.set_item("time", col(&|e| e.time))?;
        d.set_item("agent", PyArray1::from_vec(py, ev.iter().map(|e| e.agent).collect::<Vec<u32>>()))?;
        d.set_item("x", col(&|e| e.position[0]))?;
        d.set_item("y", col(&|e| e.position[1]))?;
        d.set_item("z", col(&|e| e.position[2]))?;
        d.set_item("from", PyArray1::from_vec(py, ev.iter().map(|e| e.from as u8).collect::<Vec<u8>>()))?;
        d.set_item("to", PyArray1::from_vec(py, ev.iter().map(|e| e.to as u8).collect::<Vec<u8>>()))?;
        d.set_item("cause", ev.iter().map(|e| e.cause.as_str()).collect::<Vec<&str>>())?;
        d.set_item("depth", col(&|e| e.depth))?;
        d.set_item("flow_speed", col(&|e| e.flow_speed))?;
        Ok(d)
    }

    /// Simulated time of the latest refresh of the hazard fields [s] (None before
    /// the first): a cheap test for a new refresh, without copying the fields.
    #[getter]
    fn hazard_time(&self) -> Option<f64> {
        self.inner.hazard().as_ref().map(|h| h.time)
    }

    /// The latest hazard fields (SPEC §S7) as a dict of `[(ny, nx)]` arrays —
    /// count, surface [m] (NaN dry), divergence [1/s], whirlpool, drop, and
    /// velocity `[(ny, nx, 3)]` [m/s] — with origin (x, y) [m], cell [m], the
    /// whirlpool test's disappearance points `[(P, 2)]` (x, y) [m] and its
    /// detection radius [m]; None before the first refresh or without water.
    fn hazard_fields<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(f) = &self.inner.hazard() else { return Ok(None) };
        let d = PyDict::new(py);
        let (nx, ny) = (f.nx, f.ny);
        d.set_item("time", f.time)?;
        d.set_item("origin", (f.origin.x, f.origin.y))?;
        d.set_item("cell", f.cell)?;
        d.set_item("whirlpool_point", PyArray1::from_slice(py, &f.whirlpool_point).reshape([ny, nx])?)?;
        d.set_item("count", PyArray1::from_slice(py, &f.count).reshape([ny, nx])?)?;
        d.set_item("surface", PyArray1::from_slice(py, &f.surface).reshape([ny, nx])?)?;
        d.set_item("divergence", PyArray1::from_slice(py, &f.divergence).reshape([ny, nx])?)?;
        d.set_item("depth", PyArray1::from_slice(py, &f.depth).reshape([ny, nx])?)?;
        d.set_item("vorticity", PyArray1::from_slice(py, &f.vorticity).reshape([ny, nx])?)?;
        d.set_item("swirl", PyArray1::from_slice(py, &f.swirl))?;
        d.set_item("whirlpool", PyArray1::from_vec(py, f.whirlpool.clone()).reshape([ny, nx])?)?;
        d.set_item("drop", PyArray1::from_vec(py, f.drop.clone()).reshape([ny, nx])?)?;
        let flat: &[f32] = bytemuck::cast_slice(&f.velocity);
        d.set_item("velocity", PyArray1::from_slice(py, flat).reshape([ny, nx, 3])?)?;
        let pts: &[f32] = bytemuck::cast_slice(&f.points);
        d.set_item("points", PyArray1::from_slice(py, pts).reshape([f.points.len(), 2])?)?;
        d.set_item("detection_radius", f.detection_radius)?;
        Ok(Some(d))
    }

    /// Behaviour state per agent: replans, target (safe-zone index, −1 none),
    /// known (bit mask of safe zones), reacting (0 none, 1 whirlpool, 2 level
    /// drop), density [persons/m²], jammed.
    fn agent_behaviour<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = &self.inner.agents();
        let d = PyDict::new(py);
        d.set_item("replans", PyArray1::from_slice(py, &a.replans))?;
        d.set_item("target", PyArray1::from_vec(py, a.target.iter().map(|t| t.map_or(-1, |k| k as i64)).collect()))?;
        d.set_item("known", PyArray1::from_slice(py, &a.known))?;
        d.set_item("reacting", PyArray1::from_slice(py, &a.reacting))?;
        d.set_item("density", f64_array(py, &a.density))?;
        d.set_item("jammed", PyArray1::from_vec(py, a.jammed.clone()))?;
        Ok(d)
    }

    /// People in each safe zone now `[(Z,) u32]`.
    fn safe_zone_occupants<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_vec(py, self.inner.safe_zones().iter().map(|z| z.occupants).collect())
    }

    /// Each safe zone's building failure: None while it stands, else (time [s], cause).
    fn safe_zone_failures(&self) -> Vec<Option<(f64, String)>> {
        self.inner.safe_zones().iter().map(|z| z.failed.clone()).collect()
    }

    /// Number of events so far.
    #[getter]
    fn num_events(&self) -> usize {
        self.inner.events().len()
    }

    /// Each agent's first loss of stability, or None: dict of time [s], depth [m],
    /// speed [m/s] and the Xia sliding and toppling thresholds of its body there [m/s].
    fn agent_instabilities<'py>(&self, py: Python<'py>) -> PyResult<Vec<Option<Bound<'py, PyDict>>>> {
        self.inner
            .agents()
            .first_instability
            .iter()
            .map(|x| {
                x.map(|f| {
                    let d = PyDict::new(py);
                    d.set_item("time", f.time)?;
                    d.set_item("depth", f.depth)?;
                    d.set_item("speed", f.speed)?;
                    d.set_item("sliding", f.sliding)?;
                    d.set_item("toppling", f.toppling)?;
                    Ok(d)
                })
                .transpose()
            })
            .collect()
    }

    /// When each agent became safe or exited on its feet [s] (NaN while it has not, and for one carried away) `[(A,) f64]`.
    fn agent_arrival_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.agents().arrival_time.iter().map(|t| t.unwrap_or(f64::NAN)).collect())
    }

    /// The agents' navigation mesh (the walkable area itself, `radius = 0`, or
    /// the mesh eroded by the radius [m] of a body class the agents use) as
    /// (vertices `[(V, 2) f64]`, polygon vertex indices flat `[(L,) i64]`,
    /// offsets `[(P + 1,) i64]`), or None without agents or such a class.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (radius=0.0))]
    fn navmesh<'py>(
        &self,
        py: Python<'py>,
        radius: f64,
    ) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>)>> {
        let Some(m) = self.inner.meshes().iter().find(|m| (m.radius - radius).abs() < 1e-9) else { return Ok(None) };
        let flat: Vec<f64> = m.vertices.iter().flat_map(|p| [p.x, p.y]).collect();
        let v = PyArray1::from_vec(py, flat).reshape([m.vertices.len(), 2])?;
        Ok(Some((
            v,
            PyArray1::from_vec(py, m.poly_verts.iter().map(|&x| x as i64).collect()),
            PyArray1::from_vec(py, m.poly_start.iter().map(|&x| x as i64).collect()),
        )))
    }

    /// The body radii [m] of the agents' navigation meshes, `[0, r1, r2, …]`,
    /// and the mesh index each agent plans on `[(N,) i64]`.
    fn navmesh_classes<'py>(&self, py: Python<'py>) -> (Vec<f64>, Bound<'py, PyArray1<i64>>) {
        (
            self.inner.meshes().iter().map(|m| m.radius).collect(),
            PyArray1::from_vec(py, self.inner.agent_mesh().iter().map(|&k| k as i64).collect()),
        )
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.clock().time
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> u64 {
        self.inner.clock().step_count
    }

    /// Last time step [s].
    #[getter]
    fn last_dt(&self) -> f32 {
        self.inner.clock().last_dt
    }

    /// Largest water speed at the last step [m/s].
    #[getter]
    fn max_speed(&self) -> f32 {
        self.inner.clock().last_max_speed
    }

    /// Number of water particles.
    #[getter]
    fn num_particles(&self) -> usize {
        self.inner.particles().len()
    }

    /// Number of boundary samples.
    #[getter]
    fn num_boundary(&self) -> usize {
        self.inner.boundary().len()
    }

    /// Worker threads.
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }

    /// SPH support radius h [m].
    #[getter]
    fn support_radius(&self) -> f32 {
        self.inner.params().h()
    }

    /// Water particle mass [kg].
    #[getter]
    fn particle_mass(&self) -> f32 {
        self.inner.params().particle_mass()
    }

    /// Dynamic viscosity in use [Pa·s].
    #[getter]
    fn viscosity(&self) -> f32 {
        self.inner.params().mu()
    }

    /// Mean fluid neighbours per particle at the last step.
    #[getter]
    fn mean_neighbors(&self) -> f32 {
        self.inner.mean_neighbors()
    }

    /// The water budget: initial, emitted, removed_by_sink (list), removed_open, present.
    fn budget<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.inner.budget();
        let d = PyDict::new(py);
        d.set_item("initial", b.initial)?;
        d.set_item("emitted", b.emitted)?;
        d.set_item("removed_by_sink", b.removed_by_sink.clone())?;
        d.set_item("removed_open", b.removed_open)?;
        d.set_item("removed_by_outlet", b.removed_by_outlet.clone())?;
        d.set_item("removed_by_bodies", b.removed_by_bodies)?;
        d.set_item("present", self.inner.particles().len())?;
        Ok(d)
    }

    /// Run the water alone for `duration` [s] (people taken out), then put the
    /// people back and set the clock to 0. Returns the steps taken.
    fn spin_up(&mut self, py: Python<'_>, duration: f64) -> PyResult<u64> {
        let inner = &mut self.inner;
        py.detach(|| inner.spin_up(duration)).map_err(to_py)
    }

    /// Water-quality audit: dict of max_speed [m/s], above (particles above
    /// `z_surface` [m]), faster (particles faster than `speed_bound` [m/s]),
    /// spray (fewer than 5 neighbours at the last step), n.
    fn water_audit<'py>(&self, py: Python<'py>, z_surface: f32, speed_bound: f32) -> PyResult<Bound<'py, PyDict>> {
        let (v, above, faster, spray, n) = self.inner.water_audit(z_surface, speed_bound);
        let d = PyDict::new(py);
        d.set_item("max_speed", v)?;
        d.set_item("above", above)?;
        d.set_item("faster", faster)?;
        d.set_item("spray", spray)?;
        d.set_item("n", n)?;
        Ok(d)
    }

    /// DFSPH solver statistics: iterations of the last step (divergence,
    /// density), their totals and maxima over the run, the number of solves
    /// (steps), the solves and steps that stopped at the iteration cap with
    /// the error above the tolerance, and the largest mean compression a
    /// density solve ended with [-].
    fn solver_stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.dfsph();
        let d = PyDict::new(py);
        d.set_item("divergence_iterations", s.iterations.0)?;
        d.set_item("density_iterations", s.iterations.1)?;
        d.set_item("divergence_iterations_total", s.totals.0)?;
        d.set_item("density_iterations_total", s.totals.1)?;
        d.set_item("solves", s.totals.2)?;
        d.set_item("divergence_iterations_max", s.record.max_iterations.0)?;
        d.set_item("density_iterations_max", s.record.max_iterations.1)?;
        d.set_item("divergence_capped", s.record.capped.0)?;
        d.set_item("density_capped", s.record.capped.1)?;
        d.set_item("capped_steps", s.record.capped_steps)?;
        d.set_item("density_error_max", s.record.density_error_max)?;
        Ok(d)
    }

    /// Buffer membership of each particle: 0 free water, 1 + k inlet k's buffer.
    fn kinds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        PyArray1::from_slice(py, &self.inner.particles().kind)
    }

    /// Accumulated wall time per step stage [s].
    fn timers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, secs) in &self.inner.timers().totals {
            d.set_item(*name, *secs)?;
        }
        Ok(d)
    }

    /// The water parameters as resolved (defaults filled in), as JSON text.
    fn water_params_json(&self) -> String {
        serde_json::to_string(&self.inner.params()).unwrap_or_default()
    }

    /// The agent model as the core resolved it (the flat `[agent_model]` table), as JSON text.
    fn agent_model_json(&self) -> String {
        serde_json::to_string(&self.inner.agent_model()).unwrap_or_default()
    }

    /// The windows of 3D SPH in the flood (issue 35), a list with one entry
    /// per window: `min`, `max` (x, y) [m], `spacing` [m], `opened_at` (town
    /// time [s] at which its clock was 0, null until it opens), `particles`,
    /// `steps`, `seams` [(side, from [m], to [m], "inlet" or "outlet")].
    fn windows<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .windows()
            .iter()
            .map(|w| {
                let d = PyDict::new(py);
                d.set_item("min", w.config.min.to_vec())?;
                d.set_item("max", w.config.max.to_vec())?;
                d.set_item("spacing", w.config.spacing)?;
                d.set_item("opened_at", w.world.as_ref().map(|_| w.opened))?;
                d.set_item("particles", w.world.as_ref().map_or(0, |s| s.particles().len()))?;
                d.set_item("steps", w.world.as_ref().map_or(0, |s| s.clock().step_count))?;
                d.set_item("seams", w.seams())?;
                Ok(d)
            })
            .collect()
    }

    /// Window `k`'s water: positions [m] and velocities [m/s], `[(N, 3) f32]`
    /// each, or None before it opens.
    #[allow(clippy::type_complexity)]
    fn window_water<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Option<(Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<f32>>)>> {
        let w = self.window(k)?;
        w.world.as_ref().map(|s| Ok((vec3_array(py, &s.particles().pos)?, vec3_array(py, &s.particles().vel)?))).transpose()
    }

    /// Window `k`'s seams since its spin-up (issue 35), a dict of `time` [s] and the
    /// volumes [m³] `sph_in`, `sph_out`, `sph_open` (left by open sides and
    /// the top), `swe_in`, `swe_out` (the flood's `∫ h u·n` over the same
    /// segments) and the window's own `volume`, `[(T,) f64]` each.
    fn window_balance<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.window(k)?.balance;
        let d = PyDict::new(py);
        for (name, v) in [
            ("time", &b.time),
            ("sph_in", &b.sph_in),
            ("sph_out", &b.sph_out),
            ("sph_open", &b.sph_open),
            ("swe_in", &b.swe_in),
            ("swe_out", &b.swe_out),
            ("volume", &b.volume),
        ] {
            d.set_item(name, f64_array(py, v))?;
        }
        Ok(d)
    }

    /// Window `k`'s water on square cells of `cell` [m] from its south-west
    /// corner: dict of depth [m] and speed [m/s] (the depth-averaged
    /// horizontal speed), `[(ny, nx) f32]` each, or None before it opens.
    fn window_columns<'py>(&self, py: Python<'py>, k: usize, cell: f32) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some((nx, ny, depth, speed)) = self.window(k)?.columns(cell) else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("depth", PyArray1::from_vec(py, depth).reshape([ny, nx])?)?;
        d.set_item("speed", PyArray1::from_vec(py, speed).reshape([ny, nx])?)?;
        Ok(Some(d))
    }

    /// Window `k`: which of the town's people are bodies in its water, `[(N,) bool]`.
    fn window_inside<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let w = self.window(k)?;
        let mut v = w.inside.clone();
        v.resize(self.inner.agents().len(), false);
        Ok(PyArray1::from_vec(py, v))
    }

    fn __repr__(&self) -> String {
        format!(
            "World(particles={}, boundary={}, t={:.4} s, steps={})",
            self.inner.particles().len(),
            self.inner.boundary().len(),
            self.inner.clock().time,
            self.inner.clock().step_count
        )
    }
}

impl PyWorld {
    fn window(&self, k: usize) -> PyResult<&floodcrowd_core::sim::water::window::Window> {
        let n = self.inner.windows().len();
        self.inner.windows().get(k).ok_or_else(|| pyo3::exceptions::PyIndexError::new_err(format!("window {k}: the world has {n} windows")))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    Ok(())
}
