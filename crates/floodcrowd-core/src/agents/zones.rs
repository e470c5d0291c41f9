//! Safe zones and their occupants (SPEC §S5.4).

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A safe zone (SPEC §S5.4): a polygon that holds up to `capacity` people.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafeZone {
    /// Footprint (x, y) [m], either orientation.
    pub polygon: Vec<[f64; 2]>,
    /// How many people it holds ("bearing capacity").
    pub capacity: u32,
    /// Name, for events and outputs.
    #[serde(default)]
    pub name: String,
    /// People in it now.
    #[serde(skip)]
    pub occupants: u32,
}

impl SafeZone {
    /// Is `p` inside the footprint (even–odd rule)?
    pub fn contains(&self, p: DVec2) -> bool {
        let v = &self.polygon;
        crate::geom::polygon::point_in_ring(v.len(), |i| DVec2::new(v[i][0], v[i][1]), p)
    }
}
