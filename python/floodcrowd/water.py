"""One view of a world's water, whichever model runs (issue 32): SPH
particles or the shallow-water grid (``[water] model = "swe"`` or
``"file"``). The recorder, the audit and the user's scripts read the water
through it; only it (and the scenario that chooses) asks which model runs.

Particle arrays are in the core's storage order (sorted by grid cell,
changing every step); ``ids`` gives each row's stable particle id. On the
shallow water they are empty and the grid is read with :meth:`WaterView.grid`
and :meth:`WaterView.flood`.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from floodcrowd._floodcrowd import World


def open_water(sim) -> "WaterView":
    """The water of a :class:`floodcrowd.Simulation` just built: for a flood
    read from files (``model = "file"``), its frames read and set on the
    world's grid first (``floodcrowd.flood_file``); raises ``ScenarioError``
    naming the file when they cannot be read."""
    sc = sim.scenario
    if sc.is_flood_file:
        from floodcrowd.flood_file import FloodFileError, install
        from floodcrowd.scenario.locate import _err

        try:
            install(sim)
        except FloodFileError as e:
            raise _err(sc._source, e.field, e.value, f"a readable flood file: {e}") from None
    wt = sc.water
    return WaterView(sim.world, wt.model if wt is not None else "sph", wt is not None and bool(wt.blocks or wt.emitters or wt.inlets))


def describe(sc) -> str:
    """One line on a scenario's water for ``floodcrowd check``."""
    w = sc.water_or_default
    if sc.is_flood_file:
        f, info = sc.file, sc._flood_info  # read by the scenario's checks
        cell = f.cell if f.cell is not None else sc.heightfield()["cell"]
        x0, y0, x1, y1 = info.extent
        water = (
            f"flood read from {f.sww or f'{len(f.frames)} GeoTIFF frames'} ({info.kind}: {len(info.times)} frames, "
            f"t = {info.times[0]:g}..{info.times[-1]:g} s, x {x0:.0f}..{x1:.0f} m, y {y0:.0f}..{y1:.0f} m) on {cell} m cells"
        )
        if info.times[-1] < sc.run.duration:
            water += f"; the file ends at {info.times[-1]:g} s, before the run's {sc.run.duration:g} s: its last frame is held"
        return water
    if sc.is_swe:
        sw = sc.world_config(threads=1)["swe"]
        cell = sw["params"]["cell"] if sw["params"]["cell"] is not None else sc.heightfield()["cell"]
        sides = ", ".join(f"{k} {v['kind']}" for k, v in sw["boundaries"].items())
        wins = "".join(
            f"; window {k} of 3D SPH {x.max[0] - x.min[0]:g} m x {x.max[1] - x.min[1]:g} m at d = {x.spacing:g} m from t = {x.open:g} s"
            for k, x in enumerate(sc.windows)
        )
        return f"shallow water on {cell} m cells ({sides}), {len(w.blocks)} water blocks{wins}"
    return (
        f"{len(w.blocks)} water blocks, {len(w.emitters)} emitters, {len(w.inlets)} inlets, {len(w.outlets)} outlets, "
        f"{len(w.sinks)} sinks, spacing {w.spacing} m"
    )


def on_grid(sc) -> bool:
    """True when the scenario's water is stepped on the shallow-water grid
    (``model = "swe"``): its resolution is the grid's cell, not a particle spacing."""
    return sc.is_swe and not sc.is_flood_file


class WaterView:
    """Bulk, read-only views of the water (one native call per array)."""

    def __init__(self, world: World, model: str = "sph", sources: bool = True):
        """``model``: the scenario's ``[water] model`` ("sph", "swe" or
        "file"); ``sources``: whether an SPH scene has water at all (blocks,
        emitters or inlets)."""
        self._w = world
        self.model = model
        """The water model: "sph" (particles), "swe" (shallow water) or "file" (a flood read from files)."""
        self.particles = model == "sph"
        """True when the water is SPH particles."""
        self.present = not self.particles or sources
        """True when the scene has water to record (particles or a grid)."""

    @property
    def positions(self) -> np.ndarray:
        """Positions [m], ``[(N, 3) f32]`` (empty on the shallow water)."""
        return self._w.positions()

    @property
    def velocities(self) -> np.ndarray:
        """Velocities [m/s], ``[(N, 3) f32]``."""
        return self._w.velocities()

    @property
    def densities(self) -> np.ndarray:
        """Densities [kg/m³], ``[(N,) f32]``."""
        return self._w.densities()

    @property
    def pressures(self) -> np.ndarray:
        """Pressures [Pa], ``[(N,) f32]``."""
        return self._w.pressures()

    @property
    def ids(self) -> np.ndarray:
        """Stable particle ids, ``[(N,) u32]``."""
        return self._w.ids()

    def __len__(self) -> int:
        return self._w.num_particles

    def flood(self) -> Optional[dict]:
        """The shallow-water state (the world's ``swe_state()``: time [s],
        origin (x, y) [m], cell [m], depth [m], u, v [m/s], bed [m], blocked,
        budget), or None for particles."""
        return None if self.particles else self._w.swe_state()

    def grid(self) -> Optional[dict]:
        """What does not change of the flood's grid: origin (x, y) [m], cell
        [m], bed ``[(ny, nx) f32]`` [m], blocked ``[(ny, nx) bool]``; None for
        particles."""
        st = self.flood()
        if st is None:
            return None
        return {"origin": np.array(st["origin"]), "cell": np.float64(st["cell"]), "bed": st["bed"], "blocked": st["blocked"]}

    def frame(self, wet_depth: float) -> tuple[dict, dict]:
        """One output frame of the water: the arrays a frame file holds and
        its index entry. Particles: positions ``[(N,3) f32]`` [m], speed
        ``[(N,) f16]`` [m/s], ids ``[(N,) u32]``, time [s]; entry time,
        particles. Shallow water: depth ``[(ny,nx) f32]`` [m], u, v
        ``[(ny,nx) f16]`` [m/s], time [s]; entry time, wet cells (depth >=
        ``wet_depth`` [m]), volume [m³]."""
        w = self._w
        if self.particles:
            vel = w.velocities()
            arrays = {"positions": w.positions(), "speed": np.linalg.norm(vel, axis=1).astype(np.float16), "ids": w.ids(), "time": np.float64(w.time)}
            return arrays, {"time": w.time, "particles": w.num_particles}
        st = w.swe_state()
        arrays = {"depth": st["depth"], "u": st["u"].astype(np.float16), "v": st["v"].astype(np.float16), "time": np.float64(st["time"])}
        wet = int((st["depth"] >= wet_depth).sum())
        return arrays, {"time": st["time"], "wet_cells": wet, "volume_m3": st["budget"]["volume"]}

    def windows(self) -> list[dict]:
        """The windows of 3D SPH in a shallow-water flood (issue 35; the
        world's ``windows()``): min, max (x, y) [m], spacing [m], opened_at
        [s] (None before it opens), particles, steps, seams."""
        return [] if self.particles else self._w.windows()

    def window_frame(self, k: int) -> Optional[tuple[dict, dict]]:
        """One output frame of window ``k``'s water (as a particle frame:
        positions ``[(N,3) f32]`` [m], speed ``[(N,) f16]`` [m/s], time [s];
        its index entry), or None before it opens."""
        got = self._w.window_water(k)
        if got is None:
            return None
        pos, vel = got
        arrays = {"positions": pos, "speed": np.linalg.norm(vel, axis=1).astype(np.float16), "time": np.float64(self._w.time)}
        return arrays, {"time": self._w.time, "particles": len(pos)}

    def window_vs_flood(self, k: int, flood: dict, cell: float = 1.0, people: Optional[np.ndarray] = None) -> Optional[dict]:
        """Window ``k``'s depth [m] and depth-averaged speed [m/s] on cells of
        ``cell`` [m] against the flood's at the same cell centres (bilinear),
        where both are valid: both at least two spacings deep, more than a
        buffer (h + d) and half a metre from the window's sides, no building
        in the flood's cells round it, no person (``people``: (x, y) [m] of
        those in the window) within 1.5 m; ``flood``: the flood's state now
        (:meth:`flood`). Returns the cells' values
        (``sph_depth``, ``swe_depth``, ``sph_speed``, ``swe_speed``, 1-D) or
        None before it opens."""
        info = self.windows()[k]
        col = self._w.window_columns(k, cell)
        if col is None:
            return None
        st = flood
        ny, nx = col["depth"].shape
        x = info["min"][0] + (np.arange(nx) + 0.5) * cell
        y = info["min"][1] + (np.arange(ny) + 0.5) * cell
        X, Y = np.meshgrid(x, y)
        o, c = st["origin"], st["cell"]
        gy, gx = st["depth"].shape
        fx = np.clip((X - o[0]) / c - 0.5, 0, gx - 1)
        fy = np.clip((Y - o[1]) / c - 0.5, 0, gy - 1)
        i0, j0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
        i1, j1 = np.minimum(i0 + 1, gx - 1), np.minimum(j0 + 1, gy - 1)
        tx, ty = fx - i0, fy - j0
        blocked = st["blocked"][j0, i0] | st["blocked"][j0, i1] | st["blocked"][j1, i0] | st["blocked"][j1, i1]

        def lerp(a):
            return (a[j0, i0] * (1 - tx) + a[j0, i1] * tx) * (1 - ty) + (a[j1, i0] * (1 - tx) + a[j1, i1] * tx) * ty

        h = lerp(st["depth"].astype(float))
        u, v = lerp(st["u"].astype(float)), lerp(st["v"].astype(float))
        d = float(info["spacing"])
        margin = 2 * d + d + 0.5  # the buffer (h = 2 d, plus d) and half a metre
        ok = (col["depth"] >= 2 * d) & (h >= 2 * d) & ~blocked
        (x0, y0), (x1, y1) = info["min"], info["max"]
        ok &= (X - x0 > margin) & (x1 - X > margin) & (Y - y0 > margin) & (y1 - Y > margin)
        if people is not None and len(people):
            near = np.min(np.hypot(X[..., None] - people[:, 0], Y[..., None] - people[:, 1]), axis=-1)
            ok &= near > 1.5
        return {"sph_depth": col["depth"][ok], "swe_depth": h[ok], "sph_speed": col["speed"][ok], "swe_speed": np.hypot(u, v)[ok]}

    def window_summary(self, k: int, events=None) -> dict:
        """Window ``k`` for ``summary.json``: its box, when it opened, its seams,
        and the seams' rates over the second half of its time open: the SPH's
        inflow and outflow [m³/s] against the flood's over the same segments."""
        info = self.windows()[k]
        b = self._w.window_balance(k)
        out = {
            "min": info["min"],
            "max": info["max"],
            "spacing_m": info["spacing"],
            "opened_at_s": info["opened_at"],
            "particles": info["particles"],
            "steps": info["steps"],
            "inlets": sum(s[3] == "inlet" for s in info["seams"]),
            "outlets": sum(s[3] == "outlet" for s in info["seams"]),
        }
        t = b["time"]
        if len(t) > 2 and t[-1] > t[0]:
            k0 = int(np.searchsorted(t, 0.5 * (t[0] + t[-1])))
            k0 = min(k0, len(t) - 2)
            dt = t[-1] - t[k0]
            rate = {n: float((b[n][-1] - b[n][k0]) / dt) for n in ("sph_in", "sph_out", "swe_in", "swe_out")}
            out["rates_m3_per_s"] = {"from_s": float(t[k0]), "to_s": float(t[-1]), **rate}
            out["sph_open_m3"] = float(b["sph_open"][-1])
        return out

    def map_cell(self, spacing: float) -> float:
        """The cell of the hazard maxima [m]: the flood's own cell, or twice
        the particle spacing ``spacing`` [m]."""
        return 2.0 * spacing if self.particles else float(self._w.swe_state()["cell"])
