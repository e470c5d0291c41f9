// floodcrowd web viewer: terrain, water particles coloured by speed (or the
// shallow-water flood as a surface over the terrain), agents as
// capsules coloured by state, safe zones, navmesh and paths (toggles), a
// timeline with play/pause and speed, a legend and live counts per frame.

import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { FluidSurface } from "./fluid";
import { depthContours, fetchFrame, fetchHazard, fetchInfo, groundAt, inside, readView, refugeCounts, shelterPlaces, warnedAt, writeView } from "./data";

const STATE_COLORS: Record<string, number> = {
  walking: 0x2b8cbe, wading: 0x41ab5d, unstable: 0xfd8d3c, swept: 0xe31a1c, safe: 0x6a51a3, exited: 0x969696, carried_away: 0x67000d, casualty: 0x000000,
};
const SPEED_MAX = 5.0; // m/s at the top of the water colour scale

function speedColor(s: number, out: THREE.Color): THREE.Color {
  // light blue (still) → teal → green (fast)
  const t = Math.min(Math.max(s / SPEED_MAX, 0), 1);
  return out.setHSL(0.58 - 0.25 * t, 0.85, 0.65 - 0.3 * t);
}

// the same scale as a 256-entry lookup table (r, g, b), for 100k particles a frame
const LUT = new Float32Array(256 * 3);
{
  const c = new THREE.Color();
  for (let i = 0; i < 256; i++) {
    speedColor((i / 255) * SPEED_MAX, c);
    LUT[3 * i] = c.r; LUT[3 * i + 1] = c.g; LUT[3 * i + 2] = c.b;
  }
}

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** FD2320 classes (low, danger for some, most, all) as the report's maps draw them. */
const HAZARD_COLORS = [0x9ecae1, 0xfdae61, 0xf46d43, 0xa50026];
/** Water depth [m] at the top of the depth overlay's scale. */
const DEPTH_MAX = 2.0;

/** Depths [m] drawn as contour lines over the depth and hazard overlays: knee
 * deep (where FD2320 starts counting debris), waist deep, over a head. */
const CONTOUR_LEVELS = [0.5, 1.0, 2.0];

/** Building colours: as built, a full refuge, a refuge whose people were lost. */
const BUILDING = 0x9a9a9a, FULL = 0x2166ac, LOST = 0x1a1a1a;

async function main() {
  const info = await fetchInfo();
  document.title = `floodcrowd: ${info.name}`;
  $("title").textContent = `${info.name} (${info.status})`;
  const floor = info.domain.min[2];

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight);
  $("view").appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x10151c);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.2);
  sun.position.set(0.3, -0.5, 1);
  scene.add(sun);

  const [x0, y0] = info.domain.min, [x1, y1] = info.domain.max;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, span = Math.max(x1 - x0, y1 - y0);
  // the near plane grows with the scene: at 0.05 m a 1 km town's depth buffer
  // cannot tell a surface 1 m below the ground from the ground
  const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, Math.max(0.05, span * 5e-4), span * 20);
  camera.up.set(0, 0, 1);
  // the view a link gives (frame, camera, overlay), else the default
  const view = readView(window.location.search);
  camera.position.set(...((view.cam ?? [cx, cy - span * 0.9, floor + span * 0.7]) as [number, number, number]));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(...((view.target ?? [cx, cy, floor]) as [number, number, number]));
  controls.update();
  // render on demand: after a camera move, a new frame or a toggle (a GPU-less
  // machine would otherwise spend all its time redrawing the same picture)
  let dirty = true;
  const requestRender = () => { dirty = true; };
  controls.addEventListener("change", requestRender);

  // terrain
  const t = info.terrain;
  const tg = new THREE.BufferGeometry();
  {
    const nx = t ? t.nx : 2, ny = t ? t.ny : 2;
    const pos = new Float32Array(nx * ny * 3);
    for (let j = 0; j < ny; j++)
      for (let i = 0; i < nx; i++) {
        const x = t ? t.x0 + ((t.x1 - t.x0) * i) / (nx - 1) : i ? x1 : x0;
        const y = t ? t.y0 + ((t.y1 - t.y0) * j) / (ny - 1) : j ? y1 : y0;
        const o = (j * nx + i) * 3;
        pos[o] = x; pos[o + 1] = y; pos[o + 2] = t ? t.heights[j * nx + i] : floor;
      }
    const idx: number[] = [];
    for (let j = 0; j < ny - 1; j++)
      for (let i = 0; i < nx - 1; i++) {
        const a = j * nx + i;
        idx.push(a, a + 1, a + nx + 1, a, a + nx + 1, a + nx);
      }
    tg.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    tg.setIndex(idx);
    tg.computeVertexNormals();
  }
  scene.add(new THREE.Mesh(tg, new THREE.MeshLambertMaterial({ color: 0x8c7b62, side: THREE.DoubleSide })));

  // buildings; a refuge's building (issue 33) keeps its material, to be
  // coloured by how full its upper floors are
  const byFootprint = new Map<string, THREE.MeshLambertMaterial>();
  for (const b of info.buildings) {
    const shape = new THREE.Shape(b.polygon.map(([x, y]) => new THREE.Vector2(x, y)));
    const g = new THREE.ExtrudeGeometry(shape, { depth: b.z_max - b.z_min, bevelEnabled: false });
    g.translate(0, 0, b.z_min);
    const mat = new THREE.MeshLambertMaterial({ color: BUILDING });
    byFootprint.set(JSON.stringify(b.polygon), mat);
    scene.add(new THREE.Mesh(g, mat));
  }
  const refugeMats = new Map<number, THREE.MeshLambertMaterial>();
  info.safe_zones.forEach((z, i) => {
    const m = z.refuge && z.building ? byFootprint.get(JSON.stringify(z.building.footprint)) : undefined;
    if (m) refugeMats.set(i, m);
  });
  // safe zones (a refuge's doorstep is not drawn: its building is)
  for (const z of info.safe_zones) {
    if (z.refuge) continue;
    const pts = z.polygon.map(([x, y]) => new THREE.Vector3(x, y, groundAt(t, x, y, floor) + 0.03));
    pts.push(pts[0].clone());
    scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: STATE_COLORS.safe })));
    const shape = new THREE.Shape(z.polygon.map(([x, y]) => new THREE.Vector2(x, y)));
    const m = new THREE.Mesh(new THREE.ShapeGeometry(shape), new THREE.MeshBasicMaterial({ color: STATE_COLORS.safe, transparent: true, opacity: 0.25 }));
    m.position.z = groundAt(t, z.polygon[0][0], z.polygon[0][1], floor) + 0.02;
    scene.add(m);
  }
  // navmesh and paths (toggles)
  const navGroup = new THREE.Group(), pathGroup = new THREE.Group();
  navGroup.visible = false; pathGroup.visible = false;
  if (info.navmesh) {
    const v = info.navmesh.vertices, seg: number[] = [];
    for (const poly of info.navmesh.polygons)
      for (let k = 0; k < poly.length; k++) {
        const a = v[poly[k]], b = v[poly[(k + 1) % poly.length]];
        seg.push(a[0], a[1], groundAt(t, a[0], a[1], floor) + 0.05, b[0], b[1], groundAt(t, b[0], b[1], floor) + 0.05);
      }
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(seg, 3));
    navGroup.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xcfcfc8, transparent: true, opacity: 0.5 })));
  }
  for (const p of info.paths ?? []) {
    if (p.length < 2) continue;
    const pts = p.map(([x, y]) => new THREE.Vector3(x, y, groundAt(t, x, y, floor) + 0.08));
    pathGroup.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0xffd54f })));
  }
  scene.add(navGroup, pathGroup);

  // water: one Points object with capacity for the largest frame seen
  let cap = 1 << 16;
  const wgeo = new THREE.BufferGeometry();
  let wpos = new Float32Array(cap * 3), wcol = new Float32Array(cap * 3);
  wgeo.setAttribute("position", new THREE.BufferAttribute(wpos, 3));
  wgeo.setAttribute("color", new THREE.BufferAttribute(wcol, 3));
  const water = new THREE.Points(wgeo, new THREE.PointsMaterial({ size: (info.spacing ?? 0.1) * 1.2, vertexColors: true, sizeAttenuation: true }));
  water.frustumCulled = false;
  scene.add(water);
  // the SPH water as a surface (screen-space fluid rendering, fluid.ts), the points a toggle away
  const surface = info.has_water ? new FluidSurface(0.75 * (info.spacing ?? 0.1), window.innerWidth, window.innerHeight, SPEED_MAX) : null;
  const pointsBox = $<HTMLInputElement>("toggle-points");
  pointsBox.checked = !surface || new URLSearchParams(window.location.search).get("water") === "points";
  document.body.dataset.surface = String(!!surface && !pointsBox.checked);

  // the shallow-water flood: a surface through the cell centres at bed + depth,
  // coloured by speed; dry cells and buildings sink below the ground
  const fl = info.flood;
  const fgeo = new THREE.BufferGeometry();
  let fpos = new Float32Array(0), fcol = new Float32Array(0);
  if (fl) {
    fpos = new Float32Array(fl.nx * fl.ny * 3);
    fcol = new Float32Array(fl.nx * fl.ny * 3);
    for (let j = 0; j < fl.ny; j++)
      for (let i = 0; i < fl.nx; i++) {
        const o = (j * fl.nx + i) * 3;
        fpos[o] = fl.x0 + (i + 0.5) * fl.cell; fpos[o + 1] = fl.y0 + (j + 0.5) * fl.cell; fpos[o + 2] = floor - 1;
      }
    const idx: number[] = [];
    for (let j = 0; j < fl.ny - 1; j++)
      for (let i = 0; i < fl.nx - 1; i++) {
        const a = j * fl.nx + i;
        idx.push(a, a + 1, a + fl.nx + 1, a, a + fl.nx + 1, a + fl.nx);
      }
    fgeo.setAttribute("position", new THREE.BufferAttribute(fpos, 3));
    fgeo.setAttribute("color", new THREE.BufferAttribute(fcol, 3));
    fgeo.setIndex(idx);
  }
  const flood = new THREE.Mesh(fgeo, new THREE.MeshLambertMaterial({ vertexColors: true, transparent: true, opacity: 0.8, side: THREE.DoubleSide }));
  flood.frustumCulled = false;
  flood.visible = !!fl;
  scene.add(flood);
  // depth contours over the flood (depth and hazard overlays), a little above its surface
  const cgeo = new THREE.BufferGeometry();
  const contours = new THREE.LineSegments(cgeo, new THREE.LineBasicMaterial({ color: 0x08306b }));
  contours.frustumCulled = false;
  contours.position.z = 0.1;
  scene.add(contours);

  // agents: instanced capsules, z-up
  const n = info.n_agents;
  // one capsule of the mean body, scaled per agent to its own radius and height
  const mean = (v: number[], d: number) => (v.length ? v.reduce((s, x) => s + x, 0) / v.length : d);
  const r0 = mean(info.radius, 0.25), h0 = Math.max(mean(info.height, 1.7), 2 * r0 + 1e-3);
  const capsule = new THREE.CapsuleGeometry(r0, h0 - 2 * r0, 4, 12);
  capsule.rotateX(Math.PI / 2);
  capsule.translate(0, 0, h0 / 2);
  const bodyScale = (k: number, m: THREE.Matrix4) => {
    const s = (info.radius[k] ?? r0) / r0;
    return m.makeScale(s, s, (info.height[k] ?? h0) / h0);
  };
  const s4 = new THREE.Matrix4(), z4 = new THREE.Matrix4();
  // bodies drawn larger when seen from afar: 1x within 120 m, at most 10x
  const peopleZoom = () => Math.min(10, Math.max(1, camera.position.distanceTo(controls.target) / 120));
  const agents = new THREE.InstancedMesh(capsule, new THREE.MeshLambertMaterial(), Math.max(n, 1));
  agents.count = n;
  agents.frustumCulled = false;
  scene.add(agents);

  // legend
  $("legend").innerHTML = info.states.map((s) => `<span class="sw" style="background:#${STATE_COLORS[s].toString(16).padStart(6, "0")}"></span>${s}`).join(" ");
  const c = new THREE.Color();
  const sw = (hex: string, label: string) => `<span class="sw" style="background:#${hex}"></span>${label}`;
  const contourNote = ` · lines: ${CONTOUR_LEVELS.join(", ")} m deep`;
  const legendFor = (ov: string) => {
    if (fl && ov === "hazard")
      return "FD2320: " + ["low", "danger for some", "for most", "for all"].map((l, i) => sw(HAZARD_COLORS[i].toString(16).padStart(6, "0"), l)).join(" ") + contourNote;
    if (fl && ov === "depth")
      return "depth: " + [0, 0.5, 1, 1.5, 2].map((d) => sw(c.setHSL(0.6, 0.8, 0.75 - 0.5 * Math.min(1, d / DEPTH_MAX)).getHexString(), String(d))).join(" ") + " m" + contourNote;
    return "water speed: " + [0, 1.25, 2.5, 3.75, 5].map((s) => sw(speedColor(s, c).getHexString(), String(s))).join(" ") + " m/s";
  };
  $("speed-legend").innerHTML = legendFor("speed");

  // on a flood run a shelter is indoors: its people are drawn spread over its
  // floor, each at a fixed place (display only; see data.ts `shelterPlaces`)
  // (those safe upstairs in a refuge are not in a shelter: left out here)
  const shelters = info.safe_zones.filter((z) => !z.refuge);
  let indoor = new Map<number, [number, number]>();
  if (fl && n && info.frames.length) {
    const lastA = (await fetchFrame("agents", info.frames[info.frames.length - 1].k)).slice();
    const refugeZones = info.safe_zones.filter((z) => z.refuge);
    for (let k = 0; k < n; k++)
      if ((lastA[4 * k + 3] | 0) === 4 && refugeZones.some((z) => inside(z.polygon, lastA[4 * k], lastA[4 * k + 1]))) lastA[4 * k + 3] = -1;
    indoor = shelterPlaces(shelters, lastA, n);
  }
  document.body.dataset.indoor = String(indoor.size);

  // shelters labelled with their people against their capacity (HTML over the canvas)
  const shelterIdx = info.safe_zones.map((z, i) => [z, i] as const).filter(([z]) => !z.refuge);
  const labels = shelterIdx.map(([z]) => {
    const el = document.createElement("div");
    el.className = "label";
    el.textContent = z.name;
    $("labels").appendChild(el);
    const xs = z.polygon.map((q) => q[0]), ys = z.polygon.map((q) => q[1]);
    const px = xs.reduce((s, x) => s + x, 0) / xs.length, py = ys.reduce((s, y) => s + y, 0) / ys.length;
    return { el, at: new THREE.Vector3(px, py, groundAt(t, px, py, floor) + 3) };
  });
  // refuges labelled while anyone is up there (or was lost there): their people against their places
  const refugeLabels = new Map<number, { el: HTMLDivElement; at: THREE.Vector3 }>();
  info.safe_zones.forEach((z, i) => {
    if (!z.refuge) return;
    const el = document.createElement("div");
    el.className = "label refuge";
    el.style.display = "none";
    $("labels").appendChild(el);
    const ring = z.building?.footprint ?? z.polygon;
    const px = ring.reduce((s, q) => s + q[0], 0) / ring.length, py = ring.reduce((s, q) => s + q[1], 0) / ring.length;
    refugeLabels.set(i, { el, at: new THREE.Vector3(px, py, groundAt(t, px, py, floor) + 12) });
  });
  let refugeOcc = new Map<number, [number, number]>();
  let shelterOcc: number[] = shelterIdx.map(() => 0);
  // the people safe in each shelter in a frame: those `shelterPlaces` put there, or inside its polygon
  const shelterCounts = (a: Float32Array) => {
    const c = shelterIdx.map(() => 0);
    for (let k = 0; k < n; k++) {
      if ((a[4 * k + 3] | 0) !== 4) continue;
      const p = indoor.get(k) ?? [a[4 * k], a[4 * k + 1]];
      const j = shelterIdx.findIndex(([z]) => inside(z.polygon, p[0], p[1]));
      if (j >= 0) c[j]++;
    }
    return c;
  };
  const placeLabels = () => {
    camera.updateMatrixWorld(); // (projected before the render that would update it)
    const v = new THREE.Vector3();
    labels.forEach((l, j) => {
      v.copy(l.at).project(camera);
      const on = v.z < 1 && Math.abs(v.x) < 1.1 && Math.abs(v.y) < 1.1;
      l.el.style.display = on ? "block" : "none";
      l.el.style.left = `${((v.x + 1) / 2) * window.innerWidth}px`;
      l.el.style.top = `${((1 - v.y) / 2) * window.innerHeight}px`;
      const z = shelterIdx[j][0];
      l.el.textContent = `${z.name}: ${shelterOcc[j]}${z.capacity < 1_000_000 ? ` / ${z.capacity}` : ""}`;
    });
    for (const [i, l] of refugeLabels) {
      const [safe, lost] = refugeOcc.get(i) ?? [0, 0];
      v.copy(l.at).project(camera);
      const on = (safe > 0 || lost > 0) && v.z < 1 && Math.abs(v.x) < 1.1 && Math.abs(v.y) < 1.1;
      l.el.style.display = on ? "block" : "none";
      if (!on) continue;
      l.el.style.left = `${((v.x + 1) / 2) * window.innerWidth}px`;
      l.el.style.top = `${((1 - v.y) / 2) * window.innerHeight}px`;
      const z = info.safe_zones[i];
      l.el.textContent = lost > 0 ? `${z.name}: ${lost} lost` : `${z.name}: ${safe} / ${z.capacity}`;
    }
  };
  const overlay = $<HTMLSelectElement>("overlay");
  if (view.overlay && Array.from(overlay.options).some((o) => o.value === view.overlay)) overlay.value = view.overlay;
  overlay.onchange = () => void show(shown);
  let lastZoom = 1;
  controls.addEventListener("end", () => {
    // bodies drawn at the new scale, and the link kept up to date
    if (Math.abs(peopleZoom() - lastZoom) > 0.2 * lastZoom) { lastZoom = peopleZoom(); void show(shown); }
    else history.replaceState(null, "", writeView({ frame: shown, cam: camera.position.toArray(), target: controls.target.toArray(), overlay: overlay.value }));
  });
  controls.addEventListener("change", placeLabels);

  const scrub = $<HTMLInputElement>("scrub");
  scrub.max = String(Math.max(info.frames.length - 1, 0));
  const m4 = new THREE.Matrix4(), col = new THREE.Color();
  let shown = -1, loading = false;

  async function show(i: number) {
    if (loading || !info.frames.length) return;
    loading = true;
    const tShow = performance.now();
    const f = info.frames[i];
    const ov = overlay.value;
    $("speed-legend").innerHTML = legendFor(ov);
    const [w, a, fd, hz] = await Promise.all([
      info.has_water ? fetchFrame("water", f.k) : Promise.resolve(new Float32Array(0)),
      n ? fetchFrame("agents", f.k) : Promise.resolve(new Float32Array(0)),
      fl ? fetchFrame("flood", f.k) : Promise.resolve(new Float32Array(0)),
      fl && ov === "hazard" ? fetchHazard(f.k) : Promise.resolve(new Uint8Array(0)),
    ]);
    let wet = 0;
    // inside a window of 3D SPH that has water this frame, the SPH is drawn, not the flood (issue 35)
    const boxes = w.length > 0 ? info.windows ?? [] : [];
    const inWindow = (x: number, y: number) => boxes.some((b) => x > b.min[0] && x < b.max[0] && y > b.min[1] && y < b.max[1]);
    if (fl && fd.length === 2 * fl.nx * fl.ny) {
      for (let k = 0; k < fl.nx * fl.ny; k++) {
        const b = fl.bed[k], d = fd[2 * k];
        const isWet = b !== null && d >= fl.wet_depth;
        if (isWet) wet++;
        // (in a window the flood is lowered under the SPH water, not sunk: a sunk
        // cell pulled the flood's surface down over a whole cell round the box)
        const under = boxes.length > 0 && inWindow(fpos[3 * k], fpos[3 * k + 1]) ? 0.25 : 1.0;
        // a thin film or a building: well below the ground, out of sight
        fpos[3 * k + 2] = isWet ? (b as number) + under * d : (b ?? floor) - Math.max(1.0, fl.cell);
        if (ov === "hazard" && hz.length === fl.nx * fl.ny) {
          col.setHex(HAZARD_COLORS[Math.min(hz[k], 3)]);
          fcol[3 * k] = col.r; fcol[3 * k + 1] = col.g; fcol[3 * k + 2] = col.b;
        } else if (ov === "depth") {
          // light (shallow) to dark blue (DEPTH_MAX and deeper)
          col.setHSL(0.6, 0.8, 0.75 - 0.5 * Math.min(1, d / DEPTH_MAX));
          fcol[3 * k] = col.r; fcol[3 * k + 1] = col.g; fcol[3 * k + 2] = col.b;
        } else {
          const li = 3 * Math.min(255, Math.max(0, (fd[2 * k + 1] * (255 / SPEED_MAX)) | 0));
          fcol[3 * k] = LUT[li]; fcol[3 * k + 1] = LUT[li + 1]; fcol[3 * k + 2] = LUT[li + 2];
        }
      }
      fgeo.attributes.position.needsUpdate = true;
      fgeo.attributes.color.needsUpdate = true;
      fgeo.computeVertexNormals();
    }
    const lines = fl && fd.length === 2 * fl.nx * fl.ny && (ov === "depth" || ov === "hazard") ? depthContours(fl, (k) => fd[2 * k], CONTOUR_LEVELS) : new Float32Array(0);
    cgeo.setAttribute("position", new THREE.BufferAttribute(lines, 3));
    contours.visible = lines.length > 0 && flood.visible;
    document.body.dataset.contours = String(lines.length / 6);
    const np = w.length / 4;
    if (np > cap) {
      cap = 1 << Math.ceil(Math.log2(np));
      wpos = new Float32Array(cap * 3); wcol = new Float32Array(cap * 3);
      wgeo.setAttribute("position", new THREE.BufferAttribute(wpos, 3));
      wgeo.setAttribute("color", new THREE.BufferAttribute(wcol, 3));
    }
    for (let k = 0; k < np; k++) {
      wpos[3 * k] = w[4 * k]; wpos[3 * k + 1] = w[4 * k + 1]; wpos[3 * k + 2] = w[4 * k + 2];
      const li = 3 * Math.min(255, Math.max(0, (w[4 * k + 3] * (255 / SPEED_MAX)) | 0));
      wcol[3 * k] = LUT[li]; wcol[3 * k + 1] = LUT[li + 1]; wcol[3 * k + 2] = LUT[li + 2];
    }
    wgeo.setDrawRange(0, np);
    if (surface) { surface.setParticles(w); surface.tintSpeed = ov === "speed"; }
    wgeo.attributes.position.needsUpdate = true;
    wgeo.attributes.color.needsUpdate = true;
    const counts = new Array(info.states.length).fill(0);
    let present = 0;
    // at town scale a body is drawn larger, with the distance (peopleZoom)
    const zoom = peopleZoom();
    z4.makeScale(zoom, zoom, zoom);
    // refuges: the building's colour from empty (grey) to full (blue), black once lost
    const occ = refugeMats.size ? refugeCounts(info.safe_zones, a, n) : new Map<number, [number, number]>();
    refugeOcc = occ;
    const refugeOf = (x: number, y: number) => info.safe_zones.some((z) => z.refuge && inside(z.polygon, x, y));
    let upstairs = 0;
    for (const [i, [safe, lost]] of occ) {
      upstairs += safe;
      const mat = refugeMats.get(i);
      if (!mat) continue;
      if (lost > 0) mat.color.setHex(LOST);
      // (anyone there shows at once: a quarter of the way to full blue, then with the share of its places taken)
      else mat.color.setHex(BUILDING).lerp(col.setHex(FULL), safe > 0 ? 0.25 + 0.75 * Math.min(1, safe / Math.max(1, info.safe_zones[i].capacity)) : 0);
    }
    for (let k = 0; k < n; k++) {
      const s = a[4 * k + 3] | 0;
      counts[s]++;
      // upstairs in a refuge, or lost there: inside the building, not drawn
      const inRefuge = (s === 4 || s === 7) && refugeMats.size > 0 && refugeOf(a[4 * k], a[4 * k + 1]);
      const gone = s === 5 || Number.isNaN(a[4 * k]);
      if (!gone) present++;
      const hidden = gone || inRefuge;
      const place = s === 4 ? indoor.get(k) : undefined;
      if (place) m4.makeTranslation(place[0], place[1], groundAt(t, place[0], place[1], floor));
      else m4.makeTranslation(hidden ? 0 : a[4 * k], hidden ? 0 : a[4 * k + 1], hidden ? -1e6 : a[4 * k + 2]);
      if (s === 2 || s === 3) m4.multiply(new THREE.Matrix4().makeRotationY(Math.PI / 2)); // fallen: lying
      m4.multiply(bodyScale(k, s4));
      if (zoom > 1) m4.multiply(z4);
      agents.setMatrixAt(k, m4);
      agents.setColorAt(k, col.setHex(STATE_COLORS[info.states[s]] ?? 0xffffff));
    }
    agents.instanceMatrix.needsUpdate = true;
    if (agents.instanceColor) agents.instanceColor.needsUpdate = true;
    $("count-agents").textContent = String(n);
    $("count-safe").textContent = String(counts[4]);
    $("count-unstable").textContent = String(counts[2]);
    $("count-swept").textContent = String(counts[3]);
    $("count-water").textContent = fl ? `${wet} wet cells` + (np ? `, ${np} particles in windows` : "") : String(np);
    const warned = warnedAt(info.warned_share_at, f.time);
    $("count-warned").textContent = warned === null ? "–" : `${(100 * warned).toFixed(0)} %`;
    $("count-refuges").textContent = String(upstairs);
    $("count-lost").textContent = String(counts[7] ?? 0);
    document.body.dataset.upstairs = String(upstairs);
    shelterOcc = shelterCounts(a);
    placeLabels();
    history.replaceState(null, "", writeView({ frame: i, cam: camera.position.toArray(), target: controls.target.toArray(), overlay: ov }));
    $("frame-label").textContent = `frame ${i} · t = ${f.time.toFixed(2)} s`;
    document.body.dataset.frame = String(i);
    document.body.dataset.loadMs = (performance.now() - tShow).toFixed(1);
    requestRender();
    document.body.dataset.present = String(present);
    shown = i;
    loading = false;
  }

  $<HTMLInputElement>("toggle-water").onchange = (e) => {
    const on = (e.target as HTMLInputElement).checked;
    water.visible = on;
    flood.visible = on && !!fl;
    contours.visible = flood.visible && (cgeo.getAttribute("position")?.count ?? 0) > 0;
    requestRender();
  };
  pointsBox.onchange = () => { document.body.dataset.surface = String(!!surface && !pointsBox.checked); requestRender(); };
  $<HTMLInputElement>("toggle-navmesh").onchange = (e) => { navGroup.visible = (e.target as HTMLInputElement).checked; requestRender(); };
  $<HTMLInputElement>("toggle-paths").onchange = (e) => { pathGroup.visible = (e.target as HTMLInputElement).checked; requestRender(); };
  scrub.oninput = () => void show(Number(scrub.value));
  let playing = false, clock = 0;
  $("play").onclick = () => {
    playing = !playing;
    $("play").textContent = playing ? "pause" : "play";
  };
  window.addEventListener("resize", () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    requestRender();
  });

  const first = Math.min(Math.max(view.frame ?? 0, 0), Math.max(info.frames.length - 1, 0));
  scrub.value = String(first);
  await show(first);
  document.body.dataset.ready = "1";
  let last = performance.now();
  renderer.setAnimationLoop((now) => {
    const dt = (now - last) / 1000;
    last = now;
    if (playing && info.frames.length > 1 && !loading) {
      clock += dt * Number($<HTMLSelectElement>("speed").value);
      const t0 = info.frames[shown].time;
      let i = shown;
      while (i + 1 < info.frames.length && info.frames[i + 1].time <= t0 + clock) i++;
      if (i !== shown) {
        clock -= info.frames[i].time - t0;
        scrub.value = String(i);
        void show(i);
      } else if (shown === info.frames.length - 1) {
        playing = false;
        $("play").textContent = "play";
      }
    }
    controls.update();
    if (dirty) {
      dirty = false;
      const tr = performance.now();
      if (surface && water.visible && !pointsBox.checked) {
        water.visible = false;
        surface.render(renderer, scene, camera);
        water.visible = true;
      } else renderer.render(scene, camera);
      document.body.dataset.renderMs = (performance.now() - tr).toFixed(1);
      document.body.dataset.rendered = String(shown);
    }
  });
}

main().catch((e) => {
  document.body.dataset.error = String(e);
  document.body.insertAdjacentHTML("beforeend", `<pre style="color:#f88;position:absolute;top:40%;left:10px">${String(e)}</pre>`);
});
