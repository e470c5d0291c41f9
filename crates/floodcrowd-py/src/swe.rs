//! `ShallowWater`: the core's 2D shallow-water grid (issue 16), driven from
//! Python with whole numpy arrays (depth, discharges, bed: `(ny, nx)` f64).

use crate::errors::{to_py, ScenarioError};
use floodcrowd_core::swe::{Boundaries, Hydrograph, ShallowWater, SweParams};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A shallow-water grid of square cells over a bed.
#[pyclass(name = "ShallowWater", module = "floodcrowd._floodcrowd")]
pub struct PyShallowWater {
    inner: ShallowWater,
}

fn grid<'py>(py: Python<'py>, w: &ShallowWater, v: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_slice(py, v).reshape([w.ny, w.nx])
}

#[pymethods]
impl PyShallowWater {
    /// A dry grid over `bed [(ny, nx) f64]` [m] with cells of `cell` [m] from
    /// `origin` (x, y) [m]; `params_json`: the `[swe]` parameters as JSON
    /// (cfl, max_dt, second_order, manning, dry_depth, gravity); walls all round.
    #[new]
    #[pyo3(signature = (bed, cell, origin=(0.0, 0.0), params_json="{}"))]
    fn new(bed: PyReadonlyArray2<f64>, cell: f64, origin: (f64, f64), params_json: &str) -> PyResult<Self> {
        let params: SweParams =
            serde_json::from_str(params_json).map_err(|e| ScenarioError::new_err(format!("invalid [swe] parameters: {e}")))?;
        let (ny, nx) = (bed.shape()[0], bed.shape()[1]);
        let b = bed.as_array().iter().copied().collect();
        ShallowWater::new(params, nx, ny, cell, [origin.0, origin.1], b).map(|inner| PyShallowWater { inner }).map_err(to_py)
    }

    /// Set the state: depth `h [(ny, nx) f64]` [m] and optionally the unit
    /// discharges `hu`, `hv` [m²/s] (default still water).
    #[pyo3(signature = (h, hu=None, hv=None))]
    fn set_state(
        &mut self,
        h: PyReadonlyArray2<f64>,
        hu: Option<PyReadonlyArray2<f64>>,
        hv: Option<PyReadonlyArray2<f64>>,
    ) -> PyResult<()> {
        let n = self.inner.nx * self.inner.ny;
        let take = |a: &PyReadonlyArray2<f64>, name: &str| -> PyResult<Vec<f64>> {
            let v: Vec<f64> = a.as_array().iter().copied().collect();
            if v.len() != n {
                return Err(ScenarioError::new_err(format!("{name}: {} values, the grid has {n} cells", v.len())));
            }
            if v.iter().any(|x| !x.is_finite()) || (name == "h" && v.iter().any(|&x| x < 0.0)) {
                return Err(ScenarioError::new_err(format!(
                    "{name}: every value must be finite{}",
                    if name == "h" { " and ≥ 0 [m]" } else { "" }
                )));
            }
            Ok(v)
        };
        self.inner.h = take(&h, "h")?;
        self.inner.hu = hu.as_ref().map(|a| take(a, "hu")).transpose()?.unwrap_or_else(|| vec![0.0; n]);
        self.inner.hv = hv.as_ref().map(|a| take(a, "hv")).transpose()?.unwrap_or_else(|| vec![0.0; n]);
        Ok(())
    }

    /// Still water up to the surface `level` [m] wherever the bed is lower.
    fn fill_to_level(&mut self, level: f64) {
        self.inner.fill_to_level(level)
    }

    /// Mark cells as buildings: `blocked [(ny, nx) bool]`.
    fn set_blocked(&mut self, blocked: PyReadonlyArray2<bool>) -> PyResult<()> {
        let v: Vec<bool> = blocked.as_array().iter().copied().collect();
        if v.len() != self.inner.blocked.len() {
            return Err(ScenarioError::new_err("blocked: one flag per cell"));
        }
        self.inner.blocked = v;
        Ok(())
    }

    /// The four sides as JSON: `{"west": {"kind": "wall"}, "east": {"kind":
    /// "outflow"}, "south": {"kind": "inflow", "discharge": [[t, Q], …]},
    /// "north": {"kind": "level", "level": [[t, η], …]}}` ([s], [m³/s], [m]).
    fn set_boundaries(&mut self, json: &str) -> PyResult<()> {
        let b: Boundaries = serde_json::from_str(json).map_err(|e| ScenarioError::new_err(format!("invalid boundaries: {e}")))?;
        self.inner.boundaries = b;
        Ok(())
    }

    /// Rainfall [mm/h] over time [s] as `[(t, rate), …]`.
    fn set_rain(&mut self, series: Vec<(f64, f64)>) {
        self.inner.rain = Hydrograph(series);
    }

    /// Step to `t` [s].
    fn advance_to(&mut self, py: Python<'_>, t: f64) {
        let w = &mut self.inner;
        py.detach(|| w.advance_to(t));
    }

    /// Depth [m], u, v [m/s] at points `[(N, 2) f64]` [m], bilinear: `[(N, 3) f64]`.
    fn sample<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = points.as_array();
        let out: Vec<f64> = p
            .rows()
            .into_iter()
            .flat_map(|r| {
                let (d, u, v) = self.inner.sample(r[0], r[1]);
                [d, u, v]
            })
            .collect();
        PyArray1::from_vec(py, out).reshape([p.nrows(), 3])
    }

    /// Depth [m] `(ny, nx)`.
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, &self.inner, &self.inner.h)
    }
    /// x unit discharge [m²/s] `(ny, nx)`.
    #[getter]
    fn hu<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, &self.inner, &self.inner.hu)
    }
    /// y unit discharge [m²/s] `(ny, nx)`.
    #[getter]
    fn hv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, &self.inner, &self.inner.hv)
    }
    /// Bed elevation [m] `(ny, nx)`.
    #[getter]
    fn bed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, &self.inner, &self.inner.bed)
    }
    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps
    }
    /// Water volume on the grid [m³].
    #[getter]
    fn volume(&self) -> f64 {
        self.inner.volume()
    }
    /// The volume budget [m³]: boundary_in, boundary_out, rain, clipped.
    fn budget(&self) -> (f64, f64, f64, f64) {
        let b = self.inner.budget;
        (b.boundary_in, b.boundary_out, b.rain, b.clipped)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyShallowWater>()
}
