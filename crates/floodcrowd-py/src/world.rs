//! `World`: the core world, stepped from Python, read as bulk numpy arrays.

use crate::errors::{to_py, ScenarioError};
use floodcrowd_core::sim::{World as CoreWorld, WorldConfig};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A scene (water today) built from a resolved configuration (JSON text).
#[pyclass(name = "World", module = "floodcrowd._floodcrowd")]
pub struct PyWorld {
    inner: CoreWorld,
}

fn vec3_array<'py>(py: Python<'py>, v: &[glam::Vec3]) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: &[f32] = bytemuck::cast_slice(v);
    PyArray1::from_slice(py, flat).reshape([v.len(), 3])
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

    /// Water positions [m], `[(N, 3) f32]`, in storage order (see `ids`).
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.water.pos)
    }

    /// Water velocities [m/s], `[(N, 3) f32]`.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.water.vel)
    }

    /// Water accelerations of the last step [m/s²], `[(N, 3) f32]`.
    fn accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.water.acc)
    }

    /// Densities [kg/m³], `[(N,) f32]`.
    fn densities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.water.rho)
    }

    /// Pressures [Pa], `[(N,) f32]`.
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.water.p)
    }

    /// Stable particle ids, `[(N,) u32]`.
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, &self.inner.water.id)
    }

    /// Boundary sample positions [m], `[(M, 3) f32]`.
    fn boundary_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, &self.inner.boundary.pos)
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> u64 {
        self.inner.step_count
    }

    /// Last time step [s].
    #[getter]
    fn last_dt(&self) -> f32 {
        self.inner.last_dt
    }

    /// Largest water speed at the last step [m/s].
    #[getter]
    fn max_speed(&self) -> f32 {
        self.inner.last_max_speed
    }

    /// Number of water particles.
    #[getter]
    fn num_particles(&self) -> usize {
        self.inner.water.len()
    }

    /// Number of boundary samples.
    #[getter]
    fn num_boundary(&self) -> usize {
        self.inner.boundary.len()
    }

    /// Worker threads.
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }

    /// SPH support radius h [m].
    #[getter]
    fn support_radius(&self) -> f32 {
        self.inner.params.h()
    }

    /// Water particle mass [kg].
    #[getter]
    fn particle_mass(&self) -> f32 {
        self.inner.params.particle_mass()
    }

    /// Dynamic viscosity in use [Pa·s].
    #[getter]
    fn viscosity(&self) -> f32 {
        self.inner.params.mu()
    }

    /// Mean fluid neighbours per particle at the last step.
    #[getter]
    fn mean_neighbors(&self) -> f32 {
        self.inner.mean_neighbors()
    }

    /// The water budget: initial, emitted, removed_by_sink (list), removed_open, present.
    fn budget<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.inner.budget;
        let d = PyDict::new(py);
        d.set_item("initial", b.initial)?;
        d.set_item("emitted", b.emitted)?;
        d.set_item("removed_by_sink", b.removed_by_sink.clone())?;
        d.set_item("removed_open", b.removed_open)?;
        d.set_item("present", self.inner.water.len())?;
        Ok(d)
    }

    /// Accumulated wall time per step stage [s].
    fn timers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, secs) in &self.inner.timers.totals {
            d.set_item(*name, *secs)?;
        }
        Ok(d)
    }

    /// The water parameters as resolved (defaults filled in), as JSON text.
    fn water_params_json(&self) -> String {
        serde_json::to_string(&self.inner.params).unwrap_or_default()
    }

    fn __repr__(&self) -> String {
        format!(
            "World(particles={}, boundary={}, t={:.4} s, steps={})",
            self.inner.water.len(),
            self.inner.boundary.len(),
            self.inner.time,
            self.inner.step_count
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    Ok(())
}
