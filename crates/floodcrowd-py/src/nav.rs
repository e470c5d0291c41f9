//! `NavMesh`: the core navigation mesh, queried with bulk numpy arrays.

use crate::errors::FloodcrowdError;
use floodcrowd_core::nav::astar::find_corridor;
use floodcrowd_core::nav::metrics::measure;
use floodcrowd_core::nav::smoothing::Method;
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
    // an eroded mesh has its clearance built in: shrink portals only by what is left
    Ok(Found { points: mesh.path(m, &c, radius), polygons: c.polygons.clone(), partial: c.partial, cost: c.cost })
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

/// An outer ring and hole rings `[(N, 2) f64]` [m] as the mesh builders take them.
#[allow(clippy::type_complexity)]
fn rings(outer: &PyReadonlyArray2<f64>, holes: &[PyReadonlyArray2<f64>]) -> PyResult<(Vec<Vec2>, Vec<Vec<Vec2>>)> {
    let o = points2(outer, "outer")?.iter().map(|p| p.as_vec2()).collect();
    let hs = holes
        .iter()
        .enumerate()
        .map(|(i, h)| Ok(points2(h, &format!("holes[{i}]"))?.iter().map(|p| p.as_vec2()).collect::<Vec<Vec2>>()))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((o, hs))
}

/// The navigation mesh of a walkable area (convex polygons merged from a constrained Delaunay triangulation).
#[pyclass(name = "NavMesh", module = "floodcrowd._floodcrowd")]
pub struct PyNavMesh {
    inner: NavMesh,
}

#[pymethods]
impl PyNavMesh {
    /// Build from an outer ring `[(N, 2) f64]` [m] and hole rings; `merge = False`
    /// keeps the triangles of the constrained Delaunay triangulation as the polygons.
    /// `radius` [m] > 0: the mesh of the area eroded by a body of that radius
    /// (every path keeps at least `radius` from every wall; gaps narrower than
    /// `2 radius` are closed; always merged).
    #[staticmethod]
    #[pyo3(signature = (outer, holes, merge=true, radius=0.0))]
    fn from_polygons(outer: PyReadonlyArray2<f64>, holes: Vec<PyReadonlyArray2<f64>>, merge: bool, radius: f64) -> PyResult<Self> {
        let (o, hs) = rings(&outer, &holes)?;
        let built = if radius == 0.0 { NavMesh::build(&o, &hs, merge) } else { NavMesh::eroded(&o, &hs, radius) };
        built.map(|inner| PyNavMesh { inner }).map_err(|e| NavError::new_err(e.to_string()))
    }

    /// The walkable area `outer` `[(N, 2) f64]` [m] less the union of `holes`
    /// (building footprints, which may touch or overlap each other and the
    /// outer ring), eroded by `radius` [m] (0: not eroded): the mesh the world
    /// builds for its people when the scenario has no `[navigation]`.
    #[staticmethod]
    #[pyo3(signature = (outer, holes, radius=0.0))]
    fn from_area(outer: PyReadonlyArray2<f64>, holes: Vec<PyReadonlyArray2<f64>>, radius: f64) -> PyResult<Self> {
        let (o, hs) = rings(&outer, &holes)?;
        NavMesh::from_area(&o, &hs, radius).map(|inner| PyNavMesh { inner }).map_err(|e| NavError::new_err(e.to_string()))
    }

    /// The body radius the walkable area was eroded by [m] (0: the area itself).
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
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
        let found =
            query(&self.inner, DVec2::new(start.0, start.1), DVec2::new(goal.0, goal.1), m, radius, &f).map_err(NavError::new_err)?;
        to_dict(py, found)
    }

    /// Many queries `[(N, 2) f64]` in parallel (GIL released), returned in bulk:
    /// a dict of `points [(M, 2) f64]` with `point_offsets [(N + 1,) i64]`,
    /// `polygons [(L,) i64]` with `polygon_offsets [(N + 1,) i64]`, `partial [(N,) bool]`,
    /// `cost [(N,) f64]` and `errors` (a dict: query index → message, for queries without a path).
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
    ) -> PyResult<Bound<'py, PyDict>> {
        let (s, g) = (points2(&starts, "starts")?, points2(&goals, "goals")?);
        if s.len() != g.len() {
            return Err(PyValueError::new_err(format!("starts ({}) and goals ({}) differ in length", s.len(), g.len())));
        }
        let (m, f) = (self::method(method)?, filter(&self.inner, costs, passable)?);
        let mesh = &self.inner;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let res: Vec<Result<Found, String>> =
            py.detach(|| pool.install(|| s.par_iter().zip(g.par_iter()).map(|(&a, &b)| query(mesh, a, b, m, radius, &f)).collect()));
        let (mut pts, mut poff, mut polys, mut goff) = (Vec::new(), vec![0i64], Vec::new(), vec![0i64]);
        let (mut partial, mut cost) = (Vec::with_capacity(res.len()), Vec::with_capacity(res.len()));
        let errors = PyDict::new(py);
        for (i, r) in res.into_iter().enumerate() {
            match r {
                Ok(found) => {
                    pts.extend(found.points.iter().flat_map(|p| [p.x, p.y]));
                    polys.extend(found.polygons.iter().map(|&t| t as i64));
                    partial.push(found.partial);
                    cost.push(found.cost);
                }
                Err(e) => {
                    errors.set_item(i, e)?;
                    partial.push(false);
                    cost.push(f64::NAN);
                }
            }
            poff.push((pts.len() / 2) as i64);
            goff.push(polys.len() as i64);
        }
        let d = PyDict::new(py);
        let npts = pts.len() / 2;
        d.set_item("points", PyArray1::from_vec(py, pts).reshape([npts, 2])?)?;
        d.set_item("point_offsets", PyArray1::from_vec(py, poff))?;
        d.set_item("polygons", PyArray1::from_vec(py, polys))?;
        d.set_item("polygon_offsets", PyArray1::from_vec(py, goff))?;
        d.set_item("partial", PyArray1::from_vec(py, partial))?;
        d.set_item("cost", PyArray1::from_vec(py, cost))?;
        d.set_item("errors", errors)?;
        Ok(d)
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

    /// All polygons' vertex indices, counter-clockwise, concatenated `[(L,) i64]`;
    /// polygon `p` is `polygon_vertices[polygon_offsets[p]:polygon_offsets[p + 1]]`.
    #[getter]
    fn polygon_vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.poly_verts.iter().map(|&v| v as i64).collect())
    }

    /// Offsets into `polygon_vertices` and `edge_neighbors` `[(P + 1,) i64]`.
    #[getter]
    fn polygon_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.poly_start.iter().map(|&v| v as i64).collect())
    }

    /// The polygon across each edge (same layout as `polygon_vertices`; edge `e`
    /// runs from vertex slot `e` to the next), −1 at a wall `[(L,) i64]`.
    #[getter]
    fn edge_neighbors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.edge_neighbor.iter().map(|&v| v as i64).collect())
    }

    /// Polygon areas `[(P,) f64]` [m²].
    #[getter]
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.areas.clone())
    }

    /// The constrained Delaunay triangles `[(T, 3) i64]`, counter-clockwise.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let flat: Vec<i64> = self.inner.triangles.iter().flat_map(|t| t.map(|v| v as i64)).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.triangles.len(), 3])
    }

    /// The polygon each triangle belongs to `[(T,) i64]`.
    #[getter]
    fn triangle_polygon<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(py, self.inner.triangle_polygon.iter().map(|&v| v as i64).collect())
    }

    /// Portals (edges shared by two polygons), each once, as segments `[(E, 4) f64]`: x0, y0, x1, y1 [m].
    #[getter]
    fn portals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.inner;
        let mut flat = Vec::new();
        for e in 0..m.edge_neighbor.len() {
            if m.edge_neighbor[e] > m.edge_poly[e] as i32 {
                let (a, b) = m.edge(e);
                flat.extend([a.x, a.y, b.x, b.y]);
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
