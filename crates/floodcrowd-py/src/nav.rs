//! `NavMesh`: the core navigation mesh, queried with bulk numpy arrays.

use crate::errors::FloodcrowdError;
use floodcrowd_core::nav::astar::find_corridor;
use floodcrowd_core::nav::metrics::measure;
use floodcrowd_core::nav::smoothing::{smooth, Method};
use floodcrowd_core::nav::{NavMesh, QueryFilter};
use glam::{DVec2, Vec2, Vec3};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

create_exception!(_floodcrowd, NavError, FloodcrowdError, "A navigation mesh cannot be built, or a path query is invalid.");

fn points2(a: &PyReadonlyArray2<f64>, what: &str) -> PyResult<Vec<DVec2>> {
    let s = a.shape();
    if s[1] != 2 {
        return Err(PyValueError::new_err(format!("{what} must have shape (N, 2), got {s:?}")));
    }
    let v = a.as_array();
    Ok((0..s[0]).map(|i| DVec2::new(v[[i, 0]], v[[i, 1]])).collect())
}

fn filter(mesh: &NavMesh, cost: Option<PyReadonlyArray1<f64>>, passable: Option<PyReadonlyArray1<bool>>) -> PyResult<QueryFilter> {
    let mut f = QueryFilter::uniform(mesh.len());
    if let Some(c) = cost {
        let c = c.as_slice()?;
        if c.len() != mesh.len() {
            return Err(PyValueError::new_err(format!("costs must have one value per polygon ({}), got {}", mesh.len(), c.len())));
        }
        if let Some(bad) = c.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(PyValueError::new_err(format!("costs[{bad}] = {} is invalid: costs must be finite and >= 0", c[bad])));
        }
        f.cost = c.to_vec();
    }
    if let Some(p) = passable {
        let p = p.as_slice()?;
        if p.len() != mesh.len() {
            return Err(PyValueError::new_err(format!("passable must have one value per polygon ({}), got {}", mesh.len(), p.len())));
        }
        f.passable = p.to_vec();
    }
    Ok(f)
}

fn method(m: &str) -> PyResult<Method> {
    m.parse().map_err(PyValueError::new_err)
}

/// One query's result, before conversion.
struct Found {
    points: Vec<DVec2>,
    polygons: Vec<usize>,
    partial: bool,
    cost: f64,
}

fn query(mesh: &NavMesh, s: DVec2, g: DVec2, m: Method, radius: f64, f: &QueryFilter) -> Result<Found, String> {
    let c = find_corridor(mesh, s, g, f).map_err(|e| e.to_string())?;
    Ok(Found { points: smooth(m, &c, radius), polygons: c.triangles.clone(), partial: c.partial, cost: c.cost })
}

fn to_dict<'py>(py: Python<'py>, f: Found) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let flat: Vec<f64> = f.points.iter().flat_map(|p| [p.x, p.y]).collect();
    d.set_item("points", PyArray1::from_vec(py, flat).reshape([f.points.len(), 2])?)?;
    d.set_item("polygons", PyArray1::from_vec(py, f.polygons.iter().map(|&t| t as i64).collect()))?;
    d.set_item("partial", f.partial)?;
    d.set_item("cost", f.cost)?;
    Ok(d)
}

/// The navigation mesh of a walkable area (triangles of a constrained Delaunay triangulation).
#[pyclass(name = "NavMesh", module = "floodcrowd._floodcrowd")]
pub struct PyNavMesh {
    inner: NavMesh,
}

#[pymethods]
impl PyNavMesh {
    /// Build from an outer ring `[(N, 2) f64]` [m] and hole rings.
    #[staticmethod]
    fn from_polygons(outer: PyReadonlyArray2<f64>, holes: Vec<PyReadonlyArray2<f64>>) -> PyResult<Self> {
        let o: Vec<Vec2> = points2(&outer, "outer")?.iter().map(|p| p.as_vec2()).collect();
        let hs = holes
            .iter()
            .enumerate()
            .map(|(i, h)| Ok(points2(h, &format!("holes[{i}]"))?.iter().map(|p| p.as_vec2()).collect::<Vec<Vec2>>()))
            .collect::<PyResult<Vec<_>>>()?;
        NavMesh::from_polygons(&o, &hs).map(|inner| PyNavMesh { inner }).map_err(|e| NavError::new_err(e.to_string()))
    }

    /// Polygon index holding each point `[(N, 2) f64]`, −1 outside: `[(N,) i64]`.
    fn locate<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let pts = points2(&points, "points")?;
        let m = &self.inner;
        let out: Vec<i64> = py.detach(|| pts.par_iter().map(|&p| m.locate(p).map_or(-1, |t| t as i64)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// One path query; returns a dict with points, polygons, partial, cost.
    #[pyo3(signature = (start, goal, method="min_rotation", radius=0.25, costs=None, passable=None))]
    fn find_path<'py>(
        &self,
        py: Python<'py>,
        start: (f64, f64),
        goal: (f64, f64),
        method: &str,
        radius: f64,
        costs: Option<PyReadonlyArray1<f64>>,
        passable: Option<PyReadonlyArray1<bool>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (m, f) = (self::method(method)?, filter(&self.inner, costs, passable)?);
        let found = query(&self.inner, DVec2::new(start.0, start.1), DVec2::new(goal.0, goal.1), m, radius, &f).map_err(NavError::new_err)?;
        to_dict(py, found)
    }

    /// Many queries `[(N, 2) f64]` in parallel (GIL released); a list of dicts
    /// (a query that has no path gives a dict with its `error`).
    #[pyo3(signature = (starts, goals, method="min_rotation", radius=0.25, costs=None, passable=None, threads=0))]
    #[allow(clippy::too_many_arguments)]
    fn find_paths<'py>(
        &self,
        py: Python<'py>,
        starts: PyReadonlyArray2<f64>,
        goals: PyReadonlyArray2<f64>,
        method: &str,
        radius: f64,
        costs: Option<PyReadonlyArray1<f64>>,
        passable: Option<PyReadonlyArray1<bool>>,
        threads: usize,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let (s, g) = (points2(&starts, "starts")?, points2(&goals, "goals")?);
        if s.len() != g.len() {
            return Err(PyValueError::new_err(format!("starts ({}) and goals ({}) differ in length", s.len(), g.len())));
        }
        let (m, f) = (self::method(method)?, filter(&self.inner, costs, passable)?);
        let mesh = &self.inner;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let res: Vec<Result<Found, String>> =
            py.detach(|| pool.install(|| s.par_iter().zip(g.par_iter()).map(|(&a, &b)| query(mesh, a, b, m, radius, &f)).collect()));
        res.into_iter()
            .map(|r| match r {
                Ok(found) => to_dict(py, found),
                Err(e) => {
                    let d = PyDict::new(py);
                    d.set_item("error", e)?;
                    Ok(d)
                }
            })
            .collect()
    }

    /// Metrics of a path `[(K, 2) f64]`: length [m], total_rotation [rad], turns,
    /// max_turn [rad], min_clearance [m].
    fn measure<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyDict>> {
        let pts = points2(&points, "points")?;
        let m = measure(&self.inner, &pts);
        let d = PyDict::new(py);
        d.set_item("length", m.length)?;
        d.set_item("total_rotation", m.total_rotation)?;
        d.set_item("turns", m.turns)?;
        d.set_item("max_turn", m.max_turn)?;
        d.set_item("min_clearance", m.min_clearance)?;
        Ok(d)
    }

    /// Polygon costs of SPEC eq. 14 from agent positions `[(N, 2) f64]` and water
    /// particles `[(M, 3) f32]` (positions [m], velocities [m/s]): `[(P,) f64]`.
    #[pyo3(signature = (agents, water_positions, water_velocities, alpha, beta, wet_cell))]
    fn costs_from_crowd_and_water<'py>(
        &self,
        py: Python<'py>,
        agents: PyReadonlyArray2<f64>,
        water_positions: PyReadonlyArray2<f32>,
        water_velocities: PyReadonlyArray2<f32>,
        alpha: f64,
        beta: f64,
        wet_cell: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = points2(&agents, "agents")?;
        let v3 = |x: &PyReadonlyArray2<f32>, what: &str| -> PyResult<Vec<Vec3>> {
            let s = x.shape();
            if s[1] != 3 {
                return Err(PyValueError::new_err(format!("{what} must have shape (M, 3), got {s:?}")));
            }
            let v = x.as_array();
            Ok((0..s[0]).map(|i| Vec3::new(v[[i, 0]], v[[i, 1]], v[[i, 2]])).collect())
        };
        let (wp, wv) = (v3(&water_positions, "water_positions")?, v3(&water_velocities, "water_velocities")?);
        let f = QueryFilter::from_crowd_and_water(&self.inner, &a, &wp, &wv, alpha, beta, wet_cell);
        Ok(PyArray1::from_vec(py, f.cost))
    }

    /// Vertex positions `[(V, 2) f64]` [m].
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.vertices.iter().flat_map(|p| [p.x, p.y]).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.vertices.len(), 2])
    }

    /// Polygons (triangles) as vertex indices `[(P, 3) i64]`, counter-clockwise.
    #[getter]
    fn polygons<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let flat: Vec<i64> = self.inner.triangles.iter().flat_map(|t| t.map(|v| v as i64)).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.triangles.len(), 3])
    }

    /// Neighbour polygon across each edge, −1 at a wall: `[(P, 3) i64]`.
    #[getter]
    fn neighbors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let flat: Vec<i64> = self.inner.neighbors.iter().flat_map(|t| t.map(|v| v as i64)).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.neighbors.len(), 3])
    }

    /// Portals (edges shared by two polygons) as segments `[(E, 4) f64]`: x0, y0, x1, y1 [m].
    #[getter]
    fn portals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.inner;
        let mut flat = Vec::new();
        for t in 0..m.len() {
            for k in 0..3 {
                let u = m.neighbors[t][k];
                if u > t as i32 {
                    let (a, b) = m.edge(t, k);
                    flat.extend([a.x, a.y, b.x, b.y]);
                }
            }
        }
        let n = flat.len() / 4;
        PyArray1::from_vec(py, flat).reshape([n, 4])
    }

    /// Number of polygons.
    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NavError", m.py().get_type::<NavError>())?;
    m.add_class::<PyNavMesh>()?;
    Ok(())
}
