//! PyO3 bindings of floodcrowd-core, imported as `floodcrowd._floodcrowd`.
//! No logic lives here: conversions, bulk numpy arrays, and the error mapping.

mod errors;
mod nav;
mod world;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _floodcrowd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the agent states by code: the one enum of the core, the run directory and Python
    m.add("AGENT_STATES", floodcrowd_core::agents::AgentState::ALL.map(|s| s.name()).to_vec())?;
    errors::register(m)?;
    world::register(m)?;
    nav::register(m)?;
    m.add_function(wrap_pyfunction!(parameter_schema, m)?)?;
    m.add_function(wrap_pyfunction!(body_schema, m)?)?;
    m.add_function(wrap_pyfunction!(estimated_memory, m)?)?;
    m.add_function(wrap_pyfunction!(points_in_ring, m)?)?;
    m.add_function(wrap_pyfunction!(ring_problem, m)?)?;
    m.add_function(wrap_pyfunction!(ground_heights, m)?)?;
    m.add_function(wrap_pyfunction!(xia_incipient, m)?)?;
    m.add_function(wrap_pyfunction!(hazard_rating, m)?)?;
    m.add_function(wrap_pyfunction!(depth_map, m)?)?;
    Ok(())
}

/// Xia et al. 2014 incipient velocities (sliding, toppling) [m/s] of a body of
/// `height` [m] and `mass` [kg] in water `depth` [m] deep (Table 1 coefficients).
#[pyfunction]
fn xia_incipient(height: f64, mass: f64, depth: f64) -> (f64, f64) {
    let i = floodcrowd_core::agents::stability::xia2014::XiaCoefficients::default().incipient(height, mass, depth);
    (i.sliding, i.toppling)
}

/// FD2320 hazard rating `d (v + 0.5) + DF` [-] for depth `depth` [m] and speed
/// `speed` [m/s] with the FD2321 debris factor of `land_use` (`urban`,
/// `woodland`, `pasture`); 0 in dry conditions.
#[pyfunction]
fn hazard_rating(depth: f64, speed: f64, land_use: &str) -> PyResult<f64> {
    use floodcrowd_core::agents::stability::fd2320::{hazard_rating, LandUse};
    let land = match land_use {
        "urban" => LandUse::Urban,
        "woodland" => LandUse::Woodland,
        "pasture" => LandUse::Pasture,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "land_use = {other:?}: use \"urban\", \"woodland\" or \"pasture\""
            )))
        }
    };
    Ok(hazard_rating(depth, speed, land))
}

/// Water depth [m] per cell, `[(ny, nx) f32]`, of the particles `positions`
/// `[(N, 3) f32]` of spacing `spacing` [m] and support radius `h` [m], on
/// `nx × ny` cells of edge `cell` [m] from `origin` (x, y) [m]: the column
/// definition the agents and the flood map use (spray, fewer than 5 neighbours
/// within h, left out), for water frames read back from a run directory.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn depth_map<'py>(
    py: Python<'py>,
    positions: numpy::PyReadonlyArray2<'py, f32>,
    spacing: f32,
    h: f32,
    origin: (f32, f32),
    cell: f32,
    nx: usize,
    ny: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f32>>> {
    use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
    let shape = positions.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!("positions must have shape (N, 3), got {shape:?}")));
    }
    if !(spacing > 0.0 && h > 0.0 && cell > 0.0) || nx == 0 || ny == 0 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "depth_map: spacing {spacing} m, h {h} m, cell {cell} m must be > 0 and nx {nx}, ny {ny} at least 1"
        )));
    }
    let a = positions.as_array();
    let pos: Vec<glam::Vec3> = (0..shape[0]).map(|i| glam::Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]])).collect();
    use floodcrowd_core::hazard::column::{cell_columns, water_mask};
    let keep = water_mask(&pos, h, floodcrowd_core::sim::SPRAY_NEIGHBOURS);
    let vel = vec![glam::Vec3::ZERO; pos.len()];
    let (depth, _, _) = cell_columns(&pos, &vel, &keep, spacing, glam::Vec2::new(origin.0, origin.1), cell, nx, ny);
    PyArray1::from_vec(py, depth).reshape([ny, nx])
}

/// Every declared parameter of the scenario format (core `params`): a list of
/// dicts with table, group, name, kind (float, int, bool, choice, vec3,
/// time_step), choices, default (a TOML literal; empty when optional), unit,
/// doc, the bounds ge, gt, le, lt (None where unbounded), required, optional. The Python scenario models and docs/scenario-format.md's
/// parameter tables are made from it.
#[pyfunction]
fn parameter_schema(py: Python<'_>) -> PyResult<Vec<Bound<'_, pyo3::types::PyDict>>> {
    use floodcrowd_core::{agents::AgentModel, hazard::HazardParams, sph::WaterParams};
    let mut out = Vec::new();
    for p in WaterParams::schema().into_iter().chain(AgentModel::schema()).chain(HazardParams::schema()) {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("table", p.table)?;
        d.set_item("group", p.group)?;
        d.set_item("name", p.name)?;
        d.set_item("kind", p.kind)?;
        d.set_item("choices", p.choices)?;
        d.set_item("default", p.default)?;
        d.set_item("unit", p.unit)?;
        d.set_item("doc", p.doc)?;
        d.set_item("ge", p.ge)?;
        d.set_item("gt", p.gt)?;
        d.set_item("le", p.le)?;
        d.set_item("lt", p.lt)?;
        d.set_item("required", p.required)?;
        d.set_item("optional", p.optional)?;
        out.push(d);
    }
    Ok(out)
}

/// Which of `points` `[(N, 2)] f64` [m] lie inside the ring `[(M, 2)] f64` [m]
/// (even–odd rule, either orientation): `[(N,) bool]`. The core's one
/// point-in-polygon (`geom::polygon::point_in_ring`).
#[pyfunction]
fn points_in_ring<'py>(
    py: Python<'py>,
    ring: numpy::PyReadonlyArray2<'py, f64>,
    points: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
    use glam::DVec2;
    let (r, p) = (ring.as_array(), points.as_array());
    if r.ncols() != 2 || p.ncols() != 2 {
        return Err(pyo3::exceptions::PyValueError::new_err("points_in_ring: ring and points must be (M, 2) and (N, 2) arrays [m]"));
    }
    let v: Vec<DVec2> = r.rows().into_iter().map(|q| DVec2::new(q[0], q[1])).collect();
    let inside: Vec<bool> =
        p.rows().into_iter().map(|q| floodcrowd_core::geom::polygon::point_in_ring(v.len(), |i| v[i], DVec2::new(q[0], q[1]))).collect();
    Ok(numpy::PyArray1::from_vec(py, inside))
}

/// Why the ring `[(M, 2)]` [m] is not a simple polygon (too few vertices, not
/// finite, zero area, self-intersecting), or None: the core's check
/// (`geom::polygon::ring_problem`), a closing repeat of the first vertex dropped.
#[pyfunction]
fn ring_problem(ring: Vec<(f64, f64)>) -> Option<String> {
    let mut v: Vec<glam::Vec2> = ring.iter().map(|&(x, y)| glam::Vec2::new(x as f32, y as f32)).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    floodcrowd_core::geom::polygon::ring_problem(&v)
}

/// Ground heights [m] at `points` `[(N, 2)] f64` [m] of the height grid
/// `heights` `[(ny, nx)] f32` [m] with nodes `cell` [m] apart from `origin`
/// (x0, y0) [m]: bilinear, clamped at the edges (the core's
/// `geom::Heightfield::height`): `[(N,)] f32`.
#[pyfunction]
fn ground_heights<'py>(
    py: Python<'py>,
    origin: (f32, f32),
    cell: f32,
    heights: numpy::PyReadonlyArray2<'py, f32>,
    points: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f32>>> {
    let h = heights.as_array();
    let (ny, nx) = (h.nrows(), h.ncols());
    let hf = floodcrowd_core::geom::Heightfield {
        origin: glam::Vec2::new(origin.0, origin.1),
        cell,
        nx,
        ny,
        heights: h.iter().copied().collect(),
    };
    hf.validate().map_err(pyo3::exceptions::PyValueError::new_err)?;
    let p = points.as_array();
    Ok(numpy::PyArray1::from_vec(py, p.rows().into_iter().map(|q| hf.height(q[0] as f32, q[1] as f32)).collect()))
}

/// The per-agent body values as the core declares them (`agents::state::BODY`):
/// a list of dicts with name, default, lo, hi (valid values in (lo, hi]), unit
/// and doc, in the order radius, height, mass, speed, age.
#[pyfunction]
fn body_schema(py: Python<'_>) -> PyResult<Vec<Bound<'_, pyo3::types::PyDict>>> {
    floodcrowd_core::agents::state::BODY
        .iter()
        .map(|b| {
            let d = pyo3::types::PyDict::new(py);
            d.set_item("name", b.name)?;
            d.set_item("default", b.default)?;
            d.set_item("lo", b.lo)?;
            d.set_item("hi", b.hi)?;
            d.set_item("unit", b.unit)?;
            d.set_item("doc", b.doc)?;
            Ok(d)
        })
        .collect()
}

/// The water particles the blocks `[((x0, y0, z0), (x1, y1, z1))]` [m] hold at
/// `spacing` [m], and the memory they need [bytes] (the core's estimate,
/// `sim::estimated_memory`): `(particles, bytes)`.
/// A block's corners ((x0, y0, z0), (x1, y1, z1)) [m].
type Corners = ((f32, f32, f32), (f32, f32, f32));

#[pyfunction]
fn estimated_memory(blocks: Vec<Corners>, spacing: f32) -> (f64, f64) {
    let v = |(x, y, z): (f32, f32, f32)| glam::Vec3::new(x, y, z);
    floodcrowd_core::sim::estimated_memory(blocks.into_iter().map(|(a, b)| (v(a), v(b))), spacing)
}
