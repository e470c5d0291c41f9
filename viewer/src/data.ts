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
  safe_zones: { polygon: number[][]; capacity: number; name: string }[];
  navmesh: { vertices: number[][]; polygons: number[][] } | null;
  paths: number[][][] | null;
  n_agents: number;
  states: string[];
  has_water: boolean;
  /** The shallow-water grid of a `model = "swe"` run: cell centres at x0 + (i + ½) cell; bed [m] (null: a building). */
  flood: { x0: number; y0: number; cell: number; nx: number; ny: number; bed: (number | null)[]; wet_depth: number } | null;
  spacing: number | null;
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

/** Ground height at (x, y) [m] by bilinear interpolation (0 when flat). */
export function groundAt(t: Terrain | null, x: number, y: number, floor: number): number {
  if (!t) return floor;
  const fx = Math.min(Math.max(((x - t.x0) / (t.x1 - t.x0)) * (t.nx - 1), 0), t.nx - 1.0001);
  const fy = Math.min(Math.max(((y - t.y0) / (t.y1 - t.y0)) * (t.ny - 1), 0), t.ny - 1.0001);
  const i = Math.floor(fx), j = Math.floor(fy), u = fx - i, v = fy - j;
  const h = (a: number, b: number) => t.heights[b * t.nx + a];
  return (h(i, j) * (1 - u) + h(i + 1, j) * u) * (1 - v) + (h(i, j + 1) * (1 - u) + h(i + 1, j + 1) * u) * v;
}
