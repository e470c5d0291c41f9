"""The water-quality audit of a run (issue 12): is the water the flow the
scenario describes, or is it spraying and racing?

Bounds, from the scenario alone (independent of the solver):

- ``U``: the largest imposed speed: block velocities (with their spin at the
  block's farthest corner), emitter speeds, inlet velocities [m/s];
- ``z_top``: the highest initial water surface: block tops (inside the domain),
  emitter patch tops, inlet levels [m]; ``H = z_top − z_bed`` with ``z_bed`` the
  lowest bed (terrain or domain floor) [m];
- plausible speed bound ``1.5 (U + √(2 g H))`` [m/s]: what water released from
  rest at the highest surface can reach falling to the lowest bed, on top of the
  imposed speed, with 50 % margin;
- plausible surface ``z_top + U² / (2 g) + d`` [m]: the stagnation head of the
  fastest water (what it can run up a body or a wall) plus one particle.

Per frame the audit takes the share of particles above the plausible surface,
faster than the bound, and the share of "spray": particles with fewer than 5
fluid neighbours within the support radius (``floodcrowd_core``'s
``SPRAY_NEIGHBOURS``). ``summary.json["water_quality"]`` keeps the worst of each
over the frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81
SHARE_LIMIT = 0.005
"""Largest share of particles above the plausible surface or faster than the bound in any frame."""


@dataclass
class Bounds:
    speed_scale: float  # U [m/s]
    z_top: float  # highest initial surface [m]
    z_bed: float  # lowest bed [m]
    speed_bound: float  # [m/s]
    surface_bound: float  # [m]


def bounds(scenario, config: dict) -> Bounds:
    """The plausible bounds of a scenario (its resolved world config gives the terrain)."""
    w = scenario.water_or_default
    dom = scenario.domain
    u, tops = 0.0, []
    for b in w.blocks:
        v = float(np.linalg.norm(b.velocity))
        if b.spin:
            c = np.array(b.spin_center)
            corners = [np.array([x, y]) for x in (b.min[0], b.max[0]) for y in (b.min[1], b.max[1])]
            v += abs(b.spin) * max(float(np.linalg.norm(p - c)) for p in corners)
        u = max(u, v)
        tops.append(min(b.max[2], dom.max[2]))
    for e in w.emitters:
        sp = e.speed if e.speed is not None else e.rate / (e.width * e.height)
        u = max(u, float(sp))
        tops.append(e.center[2] + 0.5 * e.height)
    for i in w.inlets:
        u = max(u, float(np.linalg.norm(i.velocity)))
        tops.append(i.surface)
    t = config.get("terrain")
    z_bed = float(np.min(t["heights"])) if t else float(dom.min[2])
    z_top = max(tops) if tops else z_bed
    h = max(z_top - z_bed, 0.0)
    return Bounds(u, z_top, z_bed, 1.5 * (u + math.sqrt(2 * G * h)), z_top + u * u / (2 * G) + w.spacing)


class Audit:
    """Folds frames into the worst shares over a run."""

    def __init__(self, b: Bounds):
        self.b = b
        self.max_speed = 0.0
        self.share_above = 0.0
        self.share_faster = 0.0
        self.share_spray = 0.0
        self.worst_frame_time = None

    def frame(self, world) -> None:
        a = world.water_audit(self.b.surface_bound, self.b.speed_bound)
        n = a["n"]
        if n == 0:
            return
        faster = a["faster"] / n
        self.max_speed = max(self.max_speed, float(a["max_speed"]))
        above = a["above"] / n
        if above + faster > self.share_above + self.share_faster:
            self.worst_frame_time = world.time
        self.share_above = max(self.share_above, above)
        self.share_faster = max(self.share_faster, faster)
        self.share_spray = max(self.share_spray, a["spray"] / n)

    STATE = ("max_speed", "share_above", "share_faster", "share_spray", "worst_frame_time")

    def state(self) -> dict:
        """The worst values so far (for a checkpoint)."""
        return {k: getattr(self, k) for k in self.STATE}

    def set_state(self, s: dict) -> None:
        for k in self.STATE:
            setattr(self, k, s[k])

    def summary(self) -> dict:
        return {
            "max_speed": self.max_speed,
            "speed_bound": self.b.speed_bound,
            "share_faster_than_bound": self.share_faster,
            "surface_bound": self.b.surface_bound,
            "share_above_surface": self.share_above,
            "share_spray": self.share_spray,
            "imposed_speed": self.b.speed_scale,
            "highest_initial_surface": self.b.z_top,
            "lowest_bed": self.b.z_bed,
        }


def describe(q: dict) -> str:
    """One line for the CLI summary."""
    # the verdict of issue 12: no frame with more than 0.5 % of the particles above
    # the plausible surface or faster than the bound
    ok = q["share_above_surface"] <= SHARE_LIMIT and q["share_faster_than_bound"] <= SHARE_LIMIT
    lone = " (a few particles exceed the bound)" if ok and q["max_speed"] > q["speed_bound"] else ""
    return (
        f"water quality: fastest particle {q['max_speed']:.2f} m/s (plausible bound {q['speed_bound']:.2f}); "
        f"worst frame {100 * q['share_above_surface']:.2f} % above the plausible surface z = {q['surface_bound']:.2f} m, "
        f"{100 * q['share_faster_than_bound']:.2f} % faster than the bound; spray {100 * q['share_spray']:.2f} %"
        f" -> {'plausible' if ok else 'SUSPECT (over 0.5 % of the particles in a frame)'}{lone}"
    )


class WindowAudit:
    """The audit of a window of 3D SPH in a flood (issue 35), frame by frame:
    its bounds are those of the module docs with the flood inside the
    window's box at that frame as the imposed water (``U`` its fastest
    depth-averaged speed, ``z_top`` its highest surface, ``z_bed`` the lowest
    bed there). Spray is not counted (the window's neighbour counts are not
    read back)."""

    def __init__(self, box_min, box_max, spacing: float):
        self.lo, self.hi, self.d = np.asarray(box_min, float), np.asarray(box_max, float), float(spacing)
        self.max_speed = 0.0
        self.share_above = 0.0
        self.share_faster = 0.0
        self.speed_bound = math.inf
        self.surface_bound = math.inf

    def frame(self, flood: dict, positions: np.ndarray, speed: np.ndarray) -> None:
        """Fold one frame: the flood's state (``swe_state()``) and the window's particles."""
        if len(positions) == 0:
            return
        ny, nx = flood["depth"].shape
        x = flood["origin"][0] + (np.arange(nx) + 0.5) * flood["cell"]
        y = flood["origin"][1] + (np.arange(ny) + 0.5) * flood["cell"]
        ix = (x > self.lo[0] - flood["cell"]) & (x < self.hi[0] + flood["cell"])
        iy = (y > self.lo[1] - flood["cell"]) & (y < self.hi[1] + flood["cell"])
        sel = np.ix_(iy, ix)
        h, bed = flood["depth"][sel], flood["bed"][sel]
        wet = h > 0
        u = float(np.hypot(flood["u"][sel], flood["v"][sel])[wet].max()) if wet.any() else 0.0
        z_top = float((bed + h)[wet].max()) if wet.any() else float(bed.min())
        z_bed = float(bed.min())
        vb = 1.5 * (u + math.sqrt(2 * G * max(z_top - z_bed, 0.0)))
        zb = z_top + u * u / (2 * G) + self.d
        n = len(positions)
        self.max_speed = max(self.max_speed, float(speed.max()))
        self.share_faster = max(self.share_faster, float((speed > vb).sum()) / n)
        self.share_above = max(self.share_above, float((positions[:, 2] > zb).sum()) / n)
        self.speed_bound, self.surface_bound = min(self.speed_bound, vb), min(self.surface_bound, zb)

    def summary(self) -> dict:
        """The worst frame's shares; the bounds are the tightest met over the frames."""
        ok = self.share_above <= SHARE_LIMIT and self.share_faster <= SHARE_LIMIT
        return {
            "max_speed": self.max_speed,
            "speed_bound": self.speed_bound if math.isfinite(self.speed_bound) else None,
            "share_faster_than_bound": self.share_faster,
            "surface_bound": self.surface_bound if math.isfinite(self.surface_bound) else None,
            "share_above_surface": self.share_above,
            "plausible": ok,
        }
