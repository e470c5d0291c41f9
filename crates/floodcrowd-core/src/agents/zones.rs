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
        let mut inside = false;
        let mut j = v.len() - 1;
        for i in 0..v.len() {
            let (a, b) = (v[i], v[j]);
            if (a[1] > p.y) != (b[1] > p.y) && p.x < (b[0] - a[0]) * (p.y - a[1]) / (b[1] - a[1]) + a[0] {
                inside = !inside;
            }
            j = i;
        }
        inside
    }
}
