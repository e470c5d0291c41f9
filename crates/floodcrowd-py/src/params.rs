//! Bindings of `floodcrowd_core::params`: the declared parameters of the scenario format.

use pyo3::prelude::*;

/// Every declared parameter of the scenario format (core `params`): a list of
/// dicts with table, group, name, kind (float, int, bool, choice, vec2, vec3,
/// time_step), choices, default (a TOML literal; empty when optional), unit,
/// doc, the bounds ge, gt, le, lt (None where unbounded), required, optional,
/// list (the table is an array of tables, e.g. `water.blocks`). The Python
/// scenario models and docs/scenario-format.md's parameter tables are made from it.
#[pyfunction]
fn parameter_schema(py: Python<'_>) -> PyResult<Vec<Bound<'_, pyo3::types::PyDict>>> {
    use floodcrowd_core::sph::sources::{BlockConfig, EmitterConfig, InletConfig, OutletConfig, SinkConfig};
    use floodcrowd_core::{agents::AgentModel, hazard::HazardParams, sph::WaterParams, swe::SweParams};
    let mut out = Vec::new();
    let tables = [
        WaterParams::schema(),
        BlockConfig::schema(),
        EmitterConfig::schema(),
        InletConfig::schema(),
        OutletConfig::schema(),
        SinkConfig::schema(),
        AgentModel::schema(),
        HazardParams::schema(),
        SweParams::schema(),
        floodcrowd_core::sim::water::window::WindowConfig::schema(),
    ];
    for p in tables.into_iter().flatten() {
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
        d.set_item("list", p.list)?;
        out.push(d);
    }
    Ok(out)
}

/// The Akinci rest distance [m] of the water that `water_json` describes (a
/// `[water]` table as JSON text, e.g. `{"spacing": 0.1, "solver": "dfsph"}`):
/// how far from a wall the water's first layer rests (docs/water.md, "Where
/// water is placed").
#[pyfunction]
fn water_rest_distance(water_json: &str) -> PyResult<f32> {
    let p: floodcrowd_core::sph::WaterParams =
        serde_json::from_str(water_json).map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("water parameters: {e}")))?;
    Ok(p.rest_distance())
}

/// Add this module's functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(parameter_schema, m)?)?;
    m.add_function(wrap_pyfunction!(water_rest_distance, m)?)?;
    Ok(())
}
