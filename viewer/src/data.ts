// The run as the viewer receives it from `floodcrowd view` (python/floodcrowd/viewer.py).

export interface Frame { k: number; time: number }
export interface Terrain { x0: number; x1: number; y0: number; y1: number; nx: number; ny: number; heights: number[] }
export interface RunInfo {
  name: string;
  status: string;
  frames: Frame[];
  domain: { min: number[]; max: number[] };
  terrain: Terrain | null;
  buildings: { polygon: number[][]; z_min: number; z_max: number }[];
  /** Safe zones; a refuge (issue 33) is the doorstep of its `building` (the upper floors). */
  safe_zones: { polygon: number[][]; capacity: number; name: string; refuge?: boolean; building?: { footprint: number[][] } | null }[];
  /** [time [s], share of the people warned] over the run (`[warnings]` runs), or null. */
  warned_share_at: number[][] | null;
  navmesh: { vertices: number[][]; polygons: number[][] } | null;
  paths: number[][][] | null;
  n_agents: number;
  states: string[];
  has_water: boolean;
  /** The shallow-water grid of a `model = "swe"` run: cell centres at x0 + (i + ½) cell; bed [m] (null: a building). */
  flood: { x0: number; y0: number; cell: number; nx: number; ny: number; bed: (number | null)[]; wet_depth: number } | null;
  spacing: number | null;
  /** Windows of 3D SPH in a flood run (issue 35): plan boxes (x, y) [m]; their particles come with the water frames. */
  windows?: { min: number[]; max: number[]; spacing: number }[];
  /** Each agent's body radius [m] and height [m], as the run used them (by id). */
  radius: number[];
  height: number[];
}

export async function fetchInfo(): Promise<RunInfo> {
  const r = await fetch("api/run");
  if (!r.ok) throw new Error(`api/run: ${r.status}`);
  return r.json();
}

/** Frame `k` as float32 quadruples: water (x, y, z, speed) or agents (x, y, z, state); flood: (depth, speed) pairs per cell. */
export async function fetchFrame(kind: "water" | "agents" | "flood", k: number): Promise<Float32Array> {
  const r = await fetch(`api/${kind}/${k}`);
  if (!r.ok) throw new Error(`api/${kind}/${k}: ${r.status}`);
  return new Float32Array(await r.arrayBuffer());
}

/** Frame `k`'s FD2320 hazard class per flood cell (0 low … 3 danger for all, 255 dry). */
export async function fetchHazard(k: number): Promise<Uint8Array> {
  const r = await fetch(`api/hazard/${k}`);
  if (!r.ok) throw new Error(`api/hazard/${k}: ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

/** The view a link opens (issue 34): frame, camera position and target [m], overlay. */
export interface ViewState { frame?: number; cam?: number[]; target?: number[]; overlay?: string }

/** The view state in a page's query string (`?frame=12&cam=x,y,z&target=x,y,z&overlay=hazard`). */
export function readView(search: string): ViewState {
  const q = new URLSearchParams(search), out: ViewState = {};
  const nums = (s: string | null) => (s ? s.split(",").map(Number) : undefined);
  const f = q.get("frame");
  if (f !== null && Number.isFinite(Number(f))) out.frame = Number(f);
  const c = nums(q.get("cam")), t = nums(q.get("target"));
  if (c && c.length === 3 && c.every(Number.isFinite)) out.cam = c;
  if (t && t.length === 3 && t.every(Number.isFinite)) out.target = t;
  const o = q.get("overlay");
  if (o) out.overlay = o;
  return out;
}

/** The query string of a view state (positions to the centimetre). */
export function writeView(v: ViewState): string {
  const q = new URLSearchParams();
  if (v.frame !== undefined) q.set("frame", String(v.frame));
  if (v.cam) q.set("cam", v.cam.map((x) => x.toFixed(2)).join(","));
  if (v.target) q.set("target", v.target.map((x) => x.toFixed(2)).join(","));
  if (v.overlay) q.set("overlay", v.overlay);
  return "?" + q.toString();
}

/** Ground height at (x, y) [m] by bilinear interpolation (0 when flat). */
export function groundAt(t: Terrain | null, x: number, y: number, floor: number): number {
  if (!t) return floor;
  const fx = Math.min(Math.max(((x - t.x0) / (t.x1 - t.x0)) * (t.nx - 1), 0), t.nx - 1.0001);
  const fy = Math.min(Math.max(((y - t.y0) / (t.y1 - t.y0)) * (t.ny - 1), 0), t.ny - 1.0001);
  const i = Math.floor(fx), j = Math.floor(fy), u = fx - i, v = fy - j;
  const h = (a: number, b: number) => t.heights[b * t.nx + a];
  return (h(i, j) * (1 - u) + h(i + 1, j) * u) * (1 - v) + (h(i, j + 1) * (1 - u) + h(i + 1, j + 1) * u) * v;
}

/** Twice the signed area of a polygon [m²]. */
function area2(p: number[][]): number {
  let a = 0;
  for (let k = 0; k < p.length; k++) {
    const [x0, y0] = p[k], [x1, y1] = p[(k + 1) % p.length];
    a += x0 * y1 - x1 * y0;
  }
  return a;
}

/** Whether (x, y) lies inside the polygon (even-odd rule). */
export function inside(p: number[][], x: number, y: number): boolean {
  let c = false;
  for (let k = 0, l = p.length - 1; k < p.length; l = k++) {
    const [xk, yk] = p[k], [xl, yl] = p[l];
    if (yk > y !== yl > y && x < ((xl - xk) * (y - yk)) / (yl - yk) + xk) c = !c;
  }
  return c;
}

/** Distance from (x, y) to the polygon (0 inside) [m]. */
function distance(p: number[][], x: number, y: number): number {
  if (inside(p, x, y)) return 0;
  let d = Infinity;
  for (let k = 0; k < p.length; k++) {
    const [ax, ay] = p[k], [bx, by] = p[(k + 1) % p.length];
    const ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
    const t = l2 > 0 ? Math.max(0, Math.min(1, ((x - ax) * ex + (y - ay) * ey) / l2)) : 0;
    d = Math.min(d, Math.hypot(x - ax - t * ex, y - ay - t * ey));
  }
  return d;
}

/** `count` points inside the polygon on a square lattice, as wide as the area allows (row by row). */
function lattice(p: number[][], count: number): [number, number][] {
  const xs = p.map((q) => q[0]), ys = p.map((q) => q[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  let s = Math.sqrt(Math.abs(area2(p)) / 2 / Math.max(count, 1));
  for (let tries = 0; tries < 30; tries++, s *= 0.85) {
    const out: [number, number][] = [];
    for (let y = y0 + s / 2; y < y1 && out.length < count; y += s)
      for (let x = x0 + s / 2; x < x1 && out.length < count; x += s) if (inside(p, x, y)) out.push([x, y]);
    if (out.length >= count) return out;
  }
  return [];
}

/**
 * Where the viewer draws the people in a shelter on a flood run (display
 * only: the run directory keeps where each one entered, at the door). Those
 * safe in the last frame (`a`, quadruples x, y, z, state; safe = 4) are given
 * the places of a lattice over the floor of the zone nearest to them, in id
 * order, so that the picture does not shuffle as others arrive.
 */
export function shelterPlaces(zones: { polygon: number[][] }[], a: Float32Array, n: number): Map<number, [number, number]> {
  const out = new Map<number, [number, number]>();
  if (!zones.length) return out;
  const byZone: number[][] = zones.map(() => []);
  for (let k = 0; k < n; k++) {
    if ((a[4 * k + 3] | 0) !== 4 || Number.isNaN(a[4 * k])) continue;
    let best = 0, bd = Infinity;
    zones.forEach((z, i) => {
      const d = distance(z.polygon, a[4 * k], a[4 * k + 1]);
      if (d < bd) { bd = d; best = i; }
    });
    byZone[best].push(k);
  }
  byZone.forEach((ids, i) => {
    const pts = lattice(zones[i].polygon, ids.length);
    if (pts.length >= ids.length) ids.forEach((k, j) => out.set(k, pts[j]));
  });
  return out;
}

/** The share warned at time `t` [s] from [time, share] points (piecewise linear; null: no warnings). */
export function warnedAt(curve: number[][] | null, t: number): number | null {
  if (!curve || !curve.length) return null;
  if (t <= curve[0][0]) return curve[0][1];
  for (let k = 1; k < curve.length; k++)
    if (t <= curve[k][0]) {
      const [t0, s0] = curve[k - 1], [t1, s1] = curve[k];
      return t1 > t0 ? s0 + ((t - t0) / (t1 - t0)) * (s1 - s0) : s1;
    }
  return curve[curve.length - 1][1];
}

/**
 * The people in each refuge zone in a frame (`a`: quadruples x, y, z, state;
 * safe = 4, casualty = 7): `[safe, lost]` per zone index, for the refuges of
 * `zones` only (the others are left out).
 */
export function refugeCounts(zones: RunInfo["safe_zones"], a: Float32Array, n: number): Map<number, [number, number]> {
  const out = new Map<number, [number, number]>();
  const boxes = zones.map((z) => {
    const xs = z.polygon.map((q) => q[0]), ys = z.polygon.map((q) => q[1]);
    return [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  });
  zones.forEach((z, i) => { if (z.refuge) out.set(i, [0, 0]); });
  if (!out.size) return out;
  for (let k = 0; k < n; k++) {
    const s = a[4 * k + 3] | 0, x = a[4 * k], y = a[4 * k + 1];
    if ((s !== 4 && s !== 7) || Number.isNaN(x)) continue;
    for (const [i, c] of out) {
      const b = boxes[i];
      if (x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3] && inside(zones[i].polygon, x, y)) {
        c[s === 4 ? 0 : 1]++;
        break;
      }
    }
  }
  return out;
}

/**
 * Depth contours of a flood frame by marching squares over the cell centres
 * (issue 34 item 2): line segments [x, y, z, x, y, z, …] [m] where the depth
 * crosses each of `levels` [m], lying on the water surface (bed + depth,
 * interpolated along the cell edge; a dry cell counts as depth 0 on its bed,
 * a building's cell breaks the line). A square with its four corners
 * alternately above and below a level (a saddle) gives two segments, paired
 * round the square's centre value.
 */
export function depthContours(
  fl: { x0: number; y0: number; cell: number; nx: number; ny: number; bed: (number | null)[] },
  depth: (k: number) => number,
  levels: number[],
): Float32Array {
  const out: number[] = [];
  const { nx, ny, cell } = fl;
  const at = (i: number, j: number) => {
    const k = j * nx + i, b = fl.bed[k];
    return b === null ? null : { x: fl.x0 + (i + 0.5) * cell, y: fl.y0 + (j + 0.5) * cell, d: depth(k), z: b + depth(k) };
  };
  for (let j = 0; j < ny - 1; j++)
    for (let i = 0; i < nx - 1; i++) {
      // corners counter-clockwise: (i, j), (i+1, j), (i+1, j+1), (i, j+1)
      const c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
      if (c.some((q) => q === null)) continue;
      const q = c as { x: number; y: number; d: number; z: number }[];
      for (const L of levels) {
        const pts: number[][] = [];
        for (let e = 0; e < 4; e++) {
          const a = q[e], b = q[(e + 1) % 4];
          if ((a.d - L) * (b.d - L) < 0) {
            const t = (L - a.d) / (b.d - a.d);
            pts.push([a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)]);
          }
        }
        if (pts.length === 2) out.push(...pts[0], ...pts[1]);
        else if (pts.length === 4) {
          // a saddle: the centre's mean depth says which corners join
          const centre = (q[0].d + q[1].d + q[2].d + q[3].d) / 4;
          const firstAbove = q[0].d > L;
          // (the centre on c0's side: c0 and c2 joined through it, c1 and c3 cut off alone)
          const pair = (centre > L) === firstAbove ? [[0, 1], [2, 3]] : [[0, 3], [1, 2]];
          for (const [u, v] of pair) out.push(...pts[u], ...pts[v]);
        }
      }
    }
  return new Float32Array(out);
}
