//! The collision-free speed model (Tordeux, Chraibi & Seyfried 2016,
//! "Collision-free speed model for pedestrian dynamics", Traffic and Granular
//! Flow '15): the default operational model (issue 30).
//!
//! Each walking agent's direction is its desired direction turned away from
//! the bodies and walls near it,
//! `e_i ∝ e⁰_i + Σ_j a e^{(l_ij − d_ij)/D} n_ij`, `l_ij = R_i + R_j`, then
//! turned along the walls it nears (the share `min(1, a_w e^{(R_i − d_iw)/D_w})`
//! of its part into a wall taken out: sliding, where Tordeux et al. add a
//! repulsion that can turn a walker round at a corner), and its speed is the
//! optimal-velocity function of the spacing to the nearest body ahead along
//! that direction, `V(s)` ([`optimal_speed`]: by default smooth, rising with
//! slope `1/T` from a standstill and meeting the free speed `v_walk` flat at
//! the gap `2 v_walk T`; Tordeux et al.'s `min(v_walk, max(0, s/T))` as
//! `speed_function = "linear"`), `s = d_ij − l_ij` over the bodies `j` in
//! front (`e_i · (x_j − x_i) > 0`) whose centre lies within `l_ij` of the line
//! `x_i + t e_i`: the speed falls with the headway as the fundamental diagram
//! of single-file and 2D crowds does (Seyfried et al. 2005, Weidmann 1993), and
//! a body never walks into the one ahead. `v_walk` is the walking speed in the
//! water (Bernardini et al. 2020, [`super::walking_speed`]); the feet drive the
//! body towards `V(s) e_i` (see [`super::motion::step_agents`]).
//!
//! Added to the published model, each for a failure measured at doors and in
//! counterflow (docs/crowd.md): the paper's local scan on the csm's spacing,
//! priority between two people each in the other's lane, a sidestep, a shared
//! gap and turned shoulders for someone coming the other way, and no turn of
//! more than 90° from the desired direction.
//!
//! Here the result is a direction of length `V(s)/v_walk` (the way the paper's
//! density slowdown shortens it), so the integration stays the one of every
//! model, with the water's loads, the friction cap and the states.

use super::index::AgentIndex;
use super::model::AgentModel;
use super::state::Agents;
use super::walls::Walls;
use crate::geom::plane::{closest_on_segment, segment_distance};
use glam::DVec2;
use rayon::prelude::*;

/// The optimal speed V(s) [m/s] at the gap `s` [m] to the body ahead, for the
/// walking speed `v0` [m/s] and the time gap `t` [s]: `smooth` (the default,
/// `speed_function`), `v0 (x − x²/4)` with `x = s/(v0 t)` up to 2, so that the
/// slope at `s = 0` is `1/t` and the free speed is reached with zero slope at
/// the gap `2 v0 t` (0.86 m at 1.34 m/s and 0.32 s); else Tordeux et al.'s
/// `min(v0, s/t)`. Negative gaps (bodies pressed into each other) stop.
#[inline]
pub fn optimal_speed(s: f64, v0: f64, t: f64, smooth: bool) -> f64 {
    let s = s.max(0.0);
    if !smooth {
        return (s / t).min(v0);
    }
    if v0 <= 0.0 {
        return 0.0;
    }
    let x = (s / (v0 * t)).min(2.0);
    v0 * (x - 0.25 * x * x)
}

/// Apply the collision-free speed model to the desired directions `dirs` of
/// the upright active agents (`dirs[i]` of length ≤ 1; zero: standing), given
/// each agent's walking speed in the water `v_walk[i]` [m/s]. Returns the new
/// directions, of length `|dirs[i]| · V(s_i)/v_walk[i]`, each with the turn of
/// the local scan [rad] (0: none), which the caller keeps in `agents.scan_turn`
/// for the steps until the agent's next `rescan`.
pub fn csm_directions(
    agents: &Agents,
    index: &AgentIndex,
    walls: &Walls,
    m: &AgentModel,
    dirs: &[DVec2],
    v_walk: &[f64],
    rescan: &[bool],
) -> Vec<(DVec2, f64)> {
    let p = &m.operational;
    let r_max = agents.radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max + p.interaction_range;
    let smooth = p.speed_function == "smooth";
    // the local scan's turns, 10° apart up to `scan_angle` (below): per step k, the
    // cosine of 10 k° and the rotations by −10 k° and +10 k°
    let scan = m.density.scan_angle.min(90.0);
    let turns: Vec<(f64, [(f64, DVec2); 2])> = (1..=((scan / 10.0).floor() as i32))
        .map(|k| {
            let a = (10.0 * k as f64).to_radians();
            let rot = |sign: f64| (sign * a, DVec2::from_angle(sign * a));
            (a.cos(), [rot(-1.0), rot(1.0)])
        })
        .collect();
    // one buffer of neighbours per worker thread, reused agent after agent
    (0..agents.len())
        .into_par_iter()
        .map_init(
            || Vec::with_capacity(32),
            |near: &mut Vec<(DVec2, f64, f64)>, i| {
                let e0 = dirs[i];
                if e0 == DVec2::ZERO || !agents.state[i].is_upright() || !agents.state[i].is_active() || !index.has(i) {
                    return (e0, 0.0);
                }
                let len0 = e0.length();
                let xi = agents.pos[i].truncate();
                let ri = agents.radius[i];
                // the direction: away from the bodies near and from the walls
                let want = e0 / len0;
                let mut e = want;
                // is body j coming the other way (its heading more than 120° from the desired direction)?
                let oncoming = |j: usize| agents.heading[j].dot(want) < -0.5;
                // the bodies within reach, as offsets x_j − x_i, their gaps beyond the
                // contact distance and the half-widths of the lanes they block (below);
                // ahead of a conflict (two people each in the other's lane ahead, by the
                // other's heading, both stop for good under V(s)) the one nearer its goal
                // (then the lower index) goes, the other waits: it sees the first, the
                // first does not see it. Measured (issue 30): two people at the corners
                // of a 0.8 m door, each sliding into its middle, stood still for good
                let to_goal = |k: usize| agents.goal[k].map_or(0.0, |g| (g - agents.pos[k].truncate()).length());
                let (gi, hi) = (to_goal(i), agents.heading[i]);
                let v0 = v_walk[i];
                near.clear();
                index.near_agent(i, xi, reach, |j, _| {
                    let dx = agents.offset(xi, j); // x_j − x_i
                    let d = dx.length();
                    let l = ri + agents.radius[j];
                    let against = p.oncoming_range > 0.0 && oncoming(j);
                    if d > 1e-12 {
                        // beyond 12 ranges the repulsion is below 3e-5 of the desired direction
                        if d - l < 12.0 * p.neighbour_range {
                            e += -dx / d * (p.neighbour_repulsion * ((l - d) / p.neighbour_range).exp());
                        }
                        // someone coming the other way in the lane ahead: step aside early,
                        // away from the side they are on (to the right when dead ahead); both
                        // then pass on their own side, and lanes form (measured, issue 30:
                        // with the contact-range repulsion alone, 100 + 100 people in a 4 m
                        // corridor locked head-on and 6 got through in 200 s)
                        let lateral = want.perp_dot(dx); // > 0: j is on the left
                        if against && want.dot(dx) > 0.0 && lateral.abs() < 2.0 * l {
                            let away = -want.perp(); // keep right
                            e += away * (p.neighbour_repulsion * ((l - d) / p.oncoming_range).exp()).min(1.0);
                        }
                    }
                    let hj = agents.heading[j];
                    let mutual = !against && hi.dot(dx) > 0.0 && hj.dot(-dx) > 0.0 && hj.perp_dot(-dx).abs() < l && {
                        let gj = to_goal(j);
                        gi < gj - 1e-9 || (gi <= gj + 1e-9 && i < j)
                    };
                    if !mutual {
                        // someone coming the other way closes the gap too: each takes half of
                        // it; and the two pass with turned shoulders (the lane one coming the
                        // other way blocks is `passing_share` of the contact distance)
                        let (ls, share) = if against { (l + 0.5 * (d - l).max(0.0), p.passing_share) } else { (l, 1.0) };
                        let s = d - ls;
                        // a gap that leaves the free speed never decides V(s)
                        if optimal_speed(s, v0, p.time_gap, smooth) < v0 {
                            near.push((dx, s, l * share));
                        }
                    }
                });
                // the walls turn the direction along them, never back: of the part of e
                // heading into a wall, the share `min(1, a_w e^{(R − d)/D_w})` is taken
                // out (all of it at contact). Measured (issue 30): the wall's repulsion
                // added as a force turned a person at a door's corner round, into the
                // crowd behind, and the 1 m door clogged for good after 8 people
                // a person turns aside from those near, not round: of a direction
                // turned more than 90° from the desired one only the sideways part is
                // kept (Tordeux et al.'s sum can point backwards, and V(s) then walks
                // the person backwards at full speed, away from the body it touches)
                if e.dot(want) < 0.0 {
                    e -= want * e.dot(want);
                }
                let mut e = e.try_normalize().unwrap_or(want);
                walls.near(xi, |a, b| {
                    let c = closest_on_segment(a, b, xi);
                    let dx = xi - c;
                    let d = dx.length();
                    if d > 1e-12 && d - ri < p.interaction_range {
                        let n = dx / d;
                        let inward = e.dot(n);
                        if inward < 0.0 {
                            e -= n * (inward * (p.wall_repulsion * ((ri - d) / p.wall_range).exp()).min(1.0));
                        }
                    }
                });
                let e = e.try_normalize().unwrap_or(e0 / len0);
                // the gap ahead along d (for one coming the other way, the contact
                // distance plus half the gap)
                let spacing = |d: DVec2| {
                    near.iter().fold(
                        f64::INFINITY,
                        |s, &(dx, gap, lc)| {
                            if d.dot(dx) > 0.0 && d.perp_dot(dx).abs() < lc {
                                s.min(gap)
                            } else {
                                s
                            }
                        },
                    )
                };
                let speed = |s: f64| optimal_speed(s, v0, p.time_gap, smooth);
                let (base, mut v) = (e, speed(spacing(e)));
                let mut e = base;
                // blocked ahead: the paper's local scan (Fig. 6, SPEC §S5.5) on the
                // csm's spacing. Directions 10° apart, alternately right and left up to
                // `scan_angle`, are tried; the one that makes the most way towards the
                // desired direction, V(s_d) (d · e⁰), is taken if it makes more than the
                // turned direction does. Measured (issue 30): without it, arches of
                // people that each see another within their lane ahead stood still at
                // 0.8 and 1 m doors for good
                // The scan is redone every reaction time (`rescan`, each person at their
                // own phase); in between the turn it chose is kept while it still makes
                // more way than the turned direction (measured: scanning every step was
                // 40 % of a 1.5 P/m² crowd's step, issue 30)
                let ahead = ri + p.interaction_range;
                let mut turn = 0.0;
                // (one held below half its speed scans every step: a queue at a door moves
                // by the gaps that open and close within a reaction time)
                let now = rescan[i] || v < 0.5 * v0;
                if v < v0 && scan > 0.0 && v0 > 1e-9 && !now && agents.scan_turn[i] != 0.0 {
                    let t = agents.scan_turn[i];
                    let d = DVec2::from_angle(t).rotate(base);
                    let vd = speed(spacing(d));
                    if vd * t.cos() > v * 1.1 + 1e-9 && reaches(walls, xi, d, ri, ahead) {
                        (e, v, turn) = (d, vd, t);
                    }
                } else if v < v0 && scan > 0.0 && v0 > 1e-9 && now {
                    let mut best = v;
                    for &(cos, rots) in &turns {
                        // no direction this far round can make more way than v0 cos(angle)
                        if v0 * cos <= best * 1.1 + 1e-9 {
                            break;
                        }
                        for (t, rot) in rots {
                            let d = rot.rotate(base);
                            let gain = d.dot(base);
                            if gain <= 0.0 {
                                continue;
                            }
                            let vd = speed(spacing(d));
                            if vd * gain > best * 1.1 + 1e-9 && reaches(walls, xi, d, ri, ahead) {
                                best = vd * gain;
                                (e, v, turn) = (d, vd, t);
                            }
                        }
                    }
                }
                let factor = if v0 > 1e-9 { v / v0 } else { 1.0 };
                (e * (len0 * factor), turn)
            },
        )
        .collect()
}

/// Can a body of radius `r` at `x` walk `ahead` [m] along the unit direction
/// `d` without running into a wall?
fn reaches(walls: &Walls, x: DVec2, d: DVec2, r: f64, ahead: f64) -> bool {
    clear_path(walls, x, x + d * ahead, r)
}

/// Can a body of radius `r` walk straight from `x` to `end` without running
/// into a wall? The swept body keeps more than `r − 1 cm` from every wall,
/// from the wall's ends too (a wall corner between the swept disc's sides,
/// which a test of three parallel lines misses: a scan turn walked a person
/// 3 cm into the corner of RiMEA 6, issue 30); a wall the body touches
/// already does not stop it moving along or away from it.
fn clear_path(walls: &Walls, x: DVec2, end: DVec2, r: f64) -> bool {
    let reach = r - 0.01;
    !walls.any_along(x, end, r, |a, b| {
        segment_distance(x, end, a, b) < reach && {
            let c = closest_on_segment(a, b, x);
            (x - c).length() >= reach || (end - x).dot(x - c) < 0.0
        }
    })
}

/// The street's directions into and out of the path's corner `c` (legs
/// `u_in`, `u_out`): where two walls meet within a body or so of `c`, the one
/// nearer `u_in`'s direction and the other (each signed along its leg), so that
/// a walker's lane is measured across the street, not across its own diagonal
/// leg; otherwise the legs' own.
fn street_directions(u_in: DVec2, u_out: DVec2, c: DVec2, r: f64, walls: &Walls) -> (DVec2, DVec2) {
    let mut dirs: Vec<DVec2> = Vec::new();
    walls.in_box(c - DVec2::splat(4.0 * r), c + DVec2::splat(4.0 * r), |a, b| {
        if (closest_on_segment(a, b, c) - c).length() <= 3.0 * r {
            if let Some(w) = (b - a).try_normalize() {
                if dirs.iter().all(|d| d.perp_dot(w).abs() > 0.05) {
                    dirs.push(w);
                }
            }
        }
    });
    if dirs.len() != 2 {
        return (u_in, u_out);
    }
    let (w_in, w_out) = if dirs[0].dot(u_in).abs() >= dirs[1].dot(u_in).abs() { (dirs[0], dirs[1]) } else { (dirs[1], dirs[0]) };
    let sign = |w: DVec2, u: DVec2| if w.dot(u) < 0.0 { -w } else { w };
    (sign(w_in, u_in), sign(w_out, u_out))
}

/// How far ahead a walker looks for a waypoint of its path in reach, and
/// tests its lane's point round a corner [m] (a hall's size: the RiMEA rooms
/// and door queues are within it; a town's streets are not).
pub const LOOK_AHEAD_RANGE: f64 = 30.0;

/// The direction to the furthest of the next `ahead` waypoints of agent `i`'s
/// path that its body can reach in a straight line (the segment there and its
/// two copies a body radius to either side clear of walls) within
/// [`LOOK_AHEAD_RANGE`], or `None` without a path. A person displaced from the path planned at their start heads for
/// where the path goes, not back to the waypoint they have been pushed past
/// (measured, issue 30: people pushed into a door's corner aimed at the
/// waypoints rounding it, into those beside them, and the door clogged).
pub fn look_ahead(agents: &Agents, i: usize, walls: &Walls, ahead: usize) -> Option<DVec2> {
    let (path, k) = (&agents.path[i], agents.next[i]);
    if k >= path.len() {
        return None;
    }
    let x = agents.pos[i].truncate();
    let r = agents.radius[i];
    // (the band of three lines, not `clear_path`, which also stops at a wall's end
    // between the lines: measured with `clear_path` here, the 0.8 m door of the
    // RiMEA door flows passed 1.23 P/(m·s) against 1.35, its longest standstill
    // 7.3 s against 5.0 s; the scan's reach keeps `clear_path`, which keeps a turned
    // body out of a corner)
    // (one walk along the walls for the three lines: those within `r` of the middle one)
    let reach = |w: DVec2| {
        let Some(n) = (w - x).try_normalize() else { return true };
        let side = n.perp() * r;
        let cross = |a: DVec2, b: DVec2, o: DVec2| crate::geom::polygon::segments_intersect_f64(x + o, w + o, a, b);
        !walls.any_along(x, w, r, |a, b| cross(a, b, DVec2::ZERO) || cross(a, b, side) || cross(a, b, -side))
    };
    // a waypoint is tested only within LOOK_AHEAD_RANGE (each test walks the
    // walls along the line; a town's street legs of 100 m made these lines 60 %
    // of a 2,000-person run, issue 31)
    let near = |w: DVec2| (w - x).length() <= LOOK_AHEAD_RANGE;
    let mut j = k;
    for m in k + 1..(k + 1 + ahead).min(path.len()) {
        if near(path[m]) && reach(path[m]) {
            j = m;
        } else {
            break;
        }
    }
    let mut aim = path[j];
    // round a corner of the path a walker keeps the lane it has been pushed
    // into (`corner_lane`): a crowd of 500 all aiming at one 20 m street's
    // inner corner gathered there, and its walk took longer than the outer
    // wall's (RiMEA test 15, issue 30)
    // (the eroded mesh rounds a corner in legs shorter than a metre: the corner
    // is the first of those waypoints, the turn from the leg before to the leg after)
    let short = |m: usize| (path[m + 1] - path[m]).length() <= 1.0;
    let (mut first, mut last) = (j, j);
    while first >= 2 && short(first - 1) {
        first -= 1;
    }
    while last + 1 < path.len() && short(last) {
        last += 1;
    }
    if first >= 1 && last + 1 < path.len() {
        if let Some(p) = corner_lane(path[first - 1], path[first], path[last + 1], x, r, walls) {
            // (beyond the range the lane's point is taken untested, as the next waypoint is)
            if !near(p) || reach(p) {
                aim = p;
            }
        }
    }
    (aim - x).try_normalize()
}

/// The point a walker at `x` (radius `r`) aims at to round the path's corner
/// `c` (from `a`, on to `b`) in its own lane: `c` moved out along the corner's
/// outer bisector by the walker's distance `d` outside the street's line into
/// the corner (the street's directions from the walls there,
/// [`street_directions`]), as far as the walls leave a body room; `None` when
/// the walker is within a body of the line, the path does not turn, or there
/// is no room.
///
/// A walker keeps its distance from the corner it turns round: people round a
/// wide corner side by side on arcs about it rather than all at its inner
/// edge, and cut it (the point at `d` along the bisector, not the parallel
/// path's corner at `d / cos(θ/2)`). RiMEA 3.0 test 15 expects the corner's
/// walk between the inner and the outer walks; aiming all at the inner corner,
/// 500 people in a 20 m street gathered there and took longer than the outer
/// wall's walk (issue 30). A lone walker on its planned leg cuts the corner on
/// the shortest path as before.
fn corner_lane(a: DVec2, c: DVec2, b: DVec2, x: DVec2, r: f64, walls: &Walls) -> Option<DVec2> {
    let (u_in, u_out) = street_directions((c - a).try_normalize()?, (b - c).try_normalize()?, c, r, walls);
    let turn = u_in.perp_dot(u_out);
    if turn.abs() < 0.05 {
        return None; // (less than 3°: no corner)
    }
    // the outer side of a left turn is the right (and the other way round)
    let n_in = -u_in.perp() * turn.signum();
    let n_out = -u_out.perp() * turn.signum();
    let d = (x - c).dot(n_in);
    if d <= r {
        return None;
    }
    let bis = (n_in + n_out).try_normalize()?;
    // as far out as a body fits with a body's width to spare (bisected to 1 %)
    let fits = |off: f64| clear_path(walls, c, c + bis * (off + r), r);
    if fits(d) {
        return Some(c + bis * d);
    }
    let (mut lo, mut hi) = (0.0, d);
    while hi - lo > 0.01 * d {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo > r).then(|| c + bis * lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::crowd::AgentSpec;
    use glam::DVec3;

    fn line(gaps: &[f64]) -> Agents {
        let mut a = Agents::default();
        let mut x = 0.0;
        a.push(&AgentSpec::at([x, 0.0]), 0.0);
        for g in gaps {
            x += 0.5 + g;
            a.push(&AgentSpec::at([x, 0.0]), 0.0);
        }
        a
    }

    /// The directions alone.
    fn first(v: Vec<(DVec2, f64)>) -> Vec<DVec2> {
        v.into_iter().map(|p| p.0).collect()
    }

    /// The model without the paper's local scan (the bare csm), with Tordeux et
    /// al.'s linear optimal speed (the spacing's geometry is what these tests check).
    fn bare() -> AgentModel {
        let mut m = AgentModel::default();
        m.density.scan_angle = 0.0;
        m.operational.speed_function = "linear".to_string();
        m
    }

    #[test]
    fn the_smooth_optimal_speed_rises_with_slope_one_over_t_and_meets_the_free_speed_flat() {
        let (v0, t) = (1.34, 0.32);
        let v = |s: f64| optimal_speed(s, v0, t, true);
        assert_eq!(v(-0.1), 0.0);
        assert_eq!(v(0.0), 0.0);
        // the slope 1/T at a standstill, and three quarters of the free speed at the gap v0 T
        assert!((v(1e-6) / 1e-6 - 1.0 / t).abs() < 1e-4, "{}", v(1e-6) / 1e-6);
        assert!((v(v0 * t) - 0.75 * v0).abs() < 1e-12);
        // the free speed from the gap 2 v0 T (0.8576 m) on, reached without a kink
        assert_eq!(v(2.0 * v0 * t), v0);
        assert_eq!(v(5.0), v0);
        let slope = (v(2.0 * v0 * t) - v(2.0 * v0 * t - 1e-4)) / 1e-4;
        assert!(slope < 1e-3, "{slope}");
        // rising everywhere below it, and never above the linear model's
        let mut last = 0.0;
        for k in 1..171 {
            let s = k as f64 * 0.005;
            assert!(v(s) > last && v(s) <= optimal_speed(s, v0, t, false) + 1e-12, "s {s}");
            last = v(s);
        }
        // a walker who cannot walk does not
        assert_eq!(optimal_speed(0.5, 0.0, t, true), 0.0);
    }

    #[test]
    fn speed_is_the_spacing_over_the_time_gap_up_to_the_free_speed() {
        let m = bare();
        let t = m.operational.time_gap;
        for gap in [0.0, 0.1, 0.3, 0.6, 2.0] {
            let a = line(&[gap]);
            let index = AgentIndex::build(&a, 3.0);
            let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, DVec2::X], &[1.34, 1.34], &[true, true]));
            let want = (gap / t).min(1.34) / 1.34;
            // the leader's repulsion never turns the follower round
            assert!(d[0].x >= 0.0, "gap {gap}: {:?}", d[0]);
            assert!((d[0].length() - want).abs() < 1e-9, "gap {gap}: {} vs {want}", d[0].length());
            // nobody ahead of the leader
            assert!((d[1].length() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_body_beside_the_line_of_walking_does_not_slow_and_one_on_it_does() {
        let m = bare();
        let mut a = Agents::default();
        a.push(&AgentSpec::at([0.0, 0.0]), 0.0);
        a.push(&AgentSpec::at([0.8, 0.6]), 0.0); // centre 0.6 m off the line: more than R_i + R_j
        let index = AgentIndex::build(&a, 3.0);
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, DVec2::ZERO], &[1.34, 1.34], &[true, true]));
        assert!((d[0].length() - 1.0).abs() < 1e-9);
        assert!(d[0].y < 0.0, "turned away from the body: {:?}", d[0]);
        a.pos[1].y = 0.2;
        let index = AgentIndex::build(&a, 3.0);
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, DVec2::ZERO], &[1.34, 1.34], &[true, true]));
        let want = (0.8f64.hypot(0.2) - 0.5) / m.operational.time_gap / 1.34;
        assert!((d[0].length() - want).abs() < 1e-9, "{:?} vs {want}", d[0]);
        // with the local scan, the walker turns to pass it at a speed the spacing allows
        let d = first(csm_directions(
            &a,
            &index,
            &Walls::default(),
            &AgentModel::default(),
            &[DVec2::X, DVec2::ZERO],
            &[1.34, 1.34],
            &[true, true],
        ));
        assert!(d[0].y < -0.1 && d[0].length() > 0.5, "{:?}", d[0]);
    }

    #[test]
    fn of_two_people_each_in_the_others_lane_the_one_nearer_its_goal_goes() {
        let mut m = bare();
        m.operational.neighbour_repulsion = 0.0; // the directions stay the desired ones
                                                 // two paths crossing at 116° (not coming the other way), each in the other's lane
        let h1 = DVec2::new(-0.45, -0.9).normalize();
        let mut a = Agents::default();
        let mut s = AgentSpec::at([0.0, 0.0]);
        s.goal = Some([5.0, 0.0]);
        a.push(&s, 0.0);
        let mut s = AgentSpec::at([0.4, 0.45]);
        let g = DVec2::new(0.4, 0.45) + h1 * 4.5;
        s.goal = Some([g.x, g.y]);
        a.push(&s, 0.0);
        a.heading = vec![DVec2::X, h1];
        let index = AgentIndex::build(&a, 3.0);
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, h1], &[1.34, 1.34], &[true, true]));
        // agent 1 is nearer its goal (4.5 m against 5.0 m): it goes, agent 0 waits for it
        assert!((d[1].length() - 1.0).abs() < 1e-9, "{:?}", d[1]);
        let want = (0.4f64.hypot(0.45) - 0.5) / m.operational.time_gap / 1.34;
        assert!((d[0].length() - want).abs() < 1e-9, "{:?} vs {want}", d[0]);
        // nearer its goal than the other, agent 0 would go
        a.goal[0] = Some(DVec2::new(4.0, 0.0));
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, h1], &[1.34, 1.34], &[true, true]));
        assert!((d[0].length() - 1.0).abs() < 1e-9 && (d[1].length() - want).abs() < 1e-9, "{:?}", d);
    }

    #[test]
    fn people_coming_the_other_way_step_to_their_right_and_share_the_gap() {
        let m = bare();
        let mut a = Agents::default();
        a.push(&AgentSpec::at([0.0, 0.0]), 0.0);
        a.push(&AgentSpec::at([1.5, 0.05]), 0.0);
        a.heading = vec![DVec2::X, -DVec2::X];
        let index = AgentIndex::build(&a, 3.0);
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, -DVec2::X], &[1.34, 1.34], &[true, true]));
        // each turns to its own right (agent 0 to -y, agent 1 to +y) ...
        assert!(d[0].y < -0.1 && d[1].y > 0.1, "{:?}", d);
        // ... and, the other out of its lane narrowed for passing, walks on freely
        let e = d[0].normalize();
        assert!(e.perp_dot(DVec2::new(1.5, 0.05)).abs() >= m.operational.passing_share * 0.5);
        assert!((d[0].length() - 1.0).abs() < 1e-9, "{:?}", d);
        // dead ahead within its lane, it walks at the speed of half the gap
        a.pos[1] = DVec3::new(0.9, 0.0, 0.0);
        let index = AgentIndex::build(&a, 3.0);
        let mut m = bare();
        m.operational.neighbour_repulsion = 0.0; // no turn
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, -DVec2::X], &[1.34, 1.34], &[true, true]));
        assert!((d[0].length() - 0.5 * 0.4 / m.operational.time_gap / 1.34).abs() < 1e-9, "{:?}", d);
    }

    #[test]
    fn the_spacing_is_measured_across_a_periodic_edge() {
        let m = bare();
        let mut a = line(&[]);
        a.push(&AgentSpec::at([9.7, 0.0]), 0.0);
        a.period = [10.0, 0.0];
        // agent 1 at x = 9.7 has agent 0 (x = 0, i.e. 10) 0.3 m ahead: a gap of -0.2 m
        let index = AgentIndex::build(&a, 3.0);
        let d = first(csm_directions(&a, &index, &Walls::default(), &m, &[DVec2::X, DVec2::X], &[1.34, 1.34], &[true, true]));
        assert_eq!(d[1].length(), 0.0);
        assert!((d[0].length() - 1.0).abs() < 1e-9);
    }

    /// A 20 m street turning left at the wall corner (40, 20) (RiMEA 15's shape).
    fn street() -> Walls {
        let (a, b, c, d, e, f) = (
            DVec2::new(0.0, 20.0),
            DVec2::new(40.0, 20.0),
            DVec2::new(40.0, 40.0),
            DVec2::new(0.0, 0.0),
            DVec2::new(60.0, 0.0),
            DVec2::new(60.0, 40.0),
        );
        Walls::new(vec![(a, b), (b, c), (d, e), (e, f)], 2.0)
    }

    #[test]
    fn round_a_corner_a_walker_keeps_its_distance_from_it() {
        let walls = street();
        let (start, corner, goal) = (DVec2::new(5.0, 19.0), DVec2::new(39.7, 19.7), DVec2::new(45.0, 35.0));
        // 8.7 m outside the street's inner line: 8.7 m out along the bisector (1, -1)/√2
        let x = DVec2::new(20.0, 11.0);
        let p = corner_lane(start, corner, goal, x, 0.25, &walls).expect("a lane");
        assert!((p - corner).length() - 8.7 < 1e-9 && (p - corner).length() > 8.69, "{p:?}");
        assert!(((p - corner).normalize() - DVec2::new(1.0, -1.0).normalize()).length() < 1e-9);
        // on the inner line (within a body of it) the walker rounds the corner itself
        assert!(corner_lane(start, corner, goal, DVec2::new(20.0, 19.6), 0.25, &walls).is_none());
        // 19 m out, the lane stops a body short of the outer corner's walls
        let far = corner_lane(start, corner, goal, DVec2::new(20.0, 0.7), 0.25, &walls).expect("a lane");
        assert!(far.x < 60.0 - 0.25 && far.y > 0.25 && (far - corner).length() < 19.0, "{far:?}");
        // a straight path has no corner
        assert!(corner_lane(start, DVec2::new(20.0, 19.0), DVec2::new(30.0, 19.0), x, 0.25, &walls).is_none());
    }
}
