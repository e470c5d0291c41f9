use floodcrowd_core::sim::{World, WorldConfig};
use serde_json::json;
fn main() {
    let v = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [0.3,0.3,0.5]}, "closed": ["x-", "x+", "y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.015, "solver": "dfsph"},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.3, 0.3]}],
    });
    let cfg: WorldConfig = serde_json::from_value(v).unwrap();
    let mut w = World::new(cfg).unwrap();
    for _ in 0..200 {
        let dt = match w.step(None) { Ok(d) => d, Err(e) => { println!("{e}"); break } };
        let vmax = w.water.vel.iter().map(|v| v.length()).fold(0.0f32, f32::max);
        let rmax = w.water.rho.iter().cloned().fold(0.0f32, f32::max);
        let pmax = w.water.p.iter().cloned().fold(0.0f32, f32::max);
        let (ik,_) = w.water.kappa.iter().enumerate().fold((0,0.0f32),|a,(i,&k)| if k>a.1 {(i,k)} else {a}); let (ir,_) = w.water.rho.iter().enumerate().fold((0,0.0f32),|a,(i,&k)| if k>a.1 {(i,k)} else {a}); println!("  rhomax at {:?} v {:?} kappa {}", w.water.pos[ir], w.water.vel[ir], w.water.kappa[ir]);
        println!("  kmax {} at {:?} kv {}", w.water.kappa[ik], w.water.pos[ik], w.water.kappa_v.iter().cloned().fold(0.0f32,f32::max));
        println!("t {:.4} dt {:.5} it {:?} res {:?} vmax {:.4} rhomax {:.1} pmax {:.0}", w.time, dt, w.dfsph.iterations, w.dfsph.residuals, vmax, rmax, pmax);
    }
}
