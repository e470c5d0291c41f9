//! Small scenes shared by the water tests.
use floodcrowd_core::sim::{World, WorldConfig};
use serde_json::{json, Value};

/// A closed box `[0, size]` with the given water blocks and parameter overrides.
pub fn box_scene(size: [f32; 3], blocks: Value, water: Value) -> Value {
    let mut w = json!({"spacing": 0.02});
    for (k, v) in water.as_object().unwrap() {
        w[k] = v.clone();
    }
    json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": size}, "closed": ["x-", "x+", "y-", "y+", "z-", "z+"]},
        "water": w,
        "blocks": blocks,
    })
}

pub fn world(v: Value) -> World {
    let cfg: WorldConfig = serde_json::from_value(v).expect("valid test config");
    World::new(cfg).expect("world builds")
}

/// The water's positions sorted by particle id.
pub fn positions_by_id(w: &World) -> Vec<[f32; 3]> {
    let mut v: Vec<(u32, [f32; 3])> = w.particles().id.iter().zip(&w.particles().pos).map(|(&i, p)| (i, p.to_array())).collect();
    v.sort_by_key(|e| e.0);
    v.into_iter().map(|e| e.1).collect()
}

/// The `terrain` of a channel `length` × `width` [m] (nodes every `cell` [m])
/// falling eastward on the bed slope that carries `depth` [m] at `speed`
/// [m/s] as its Manning normal flow of `n` [s/m^(1/3)]: S = (U n / h^(2/3))²,
/// 1 m above 0 at its east end.
pub fn manning_channel_terrain(depth: f64, speed: f64, n: f64, length: f64, width: f64, cell: f64) -> Value {
    let slope = (speed * n / depth.powf(2.0 / 3.0)).powi(2);
    let (nx, ny) = ((length / cell).round() as usize + 1, (width / cell).round() as usize + 1);
    let heights: Vec<f64> = (0..nx * ny).map(|k| 1.0 + slope * (length - (k % nx) as f64 * cell)).collect();
    json!({"origin": [0.0, 0.0], "cell": cell, "nx": nx, "ny": ny, "heights": heights})
}
