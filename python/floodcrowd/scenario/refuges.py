"""Refuges (issue 33 item 1): the upper floors of multi-storey buildings as
safe zones that people reach at a doorstep, that hold a stated number of
people per square metre of floor, and that fail with their building or
when the water rises to the top floor.

The rule (docs/shelters.md): a building with at least ``[refuges]
min_levels`` storeys (its ``levels``, else its height above the ground over
``floor_height``) is a refuge. Its capacity is its footprint area times
``density`` times its upper storeys (``levels - 1``); its people climb as
the water rises and are lost when it reaches the top floor, ``(levels - 1)
* floor_height`` above the lowest ground at its walls; the building fails as
its ``type`` says (Clausen & Clark 1990 for masonry). Who goes up is each
group's ``refuge`` key: by plan, or when no shelter can be reached (the
Life Safety Model's and the vertical-evacuation guidance's "go up when you
cannot get out", Lumbroso et al. 2023; FEMA P-646).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydantic import Field

from floodcrowd.scenario.base import _Model
from floodcrowd.scenario.people import BuildingType, SafeZoneSpec, ZoneBuildingSpec

if TYPE_CHECKING:
    from floodcrowd.scenario.schema import Scenario

#: Persons per m² of refuge floor: 10 ft² (0.93 m²) per person, FEMA 361
#: §8.2's minimum for a short-term (hurricane) refuge, as FEMA 453 §1.7.1.2
#: quotes it; standing adults in a tornado refuge are given 5 ft².
FEMA_DENSITY = 1.0 / (10 * 0.3048**2)


class RefugesSpec(_Model):
    """``[refuges]``: multi-storey buildings as refuges (vertical evacuation, issue 33)."""

    min_levels: int = Field(default=2, ge=2, description="storeys a building needs to be a refuge [-]")
    floor_height: float = Field(default=3.0, gt=0, description="height of a storey [m] (a building's storeys from its height when it has no 'levels')")
    density: float = Field(default=round(FEMA_DENSITY, 3), gt=0, le=6, description="people per m² of refuge floor [P/m²] (FEMA 361 §8.2: 10 ft² a person)")
    type: BuildingType = Field(default="masonry", description="how a building without a 'type' fails ('masonry': Clausen & Clark 1990; 'light': ARR 2019 H5)")
    doorstep: float = Field(default=1.5, gt=0, le=10, description="how far from the wall people stand to enter [m]")


def _levels(sc: "Scenario", b, ground: float, spec: RefugesSpec) -> int:
    if b.levels is not None:
        return b.levels
    return max(1, int(math.floor((b.z_max - ground) / spec.floor_height + 1e-9)))


def _ground(sc: "Scenario", ring) -> float:
    """The lowest ground [m] at the corners of ``ring``."""
    hf = sc.heightfield()
    if hf is None:
        return float(sc.domain.min[2])
    from floodcrowd._floodcrowd import ground_heights

    h = np.asarray(hf["heights"], dtype=np.float32).reshape(hf["ny"], hf["nx"])
    return float(ground_heights((float(hf["origin"][0]), float(hf["origin"][1])), float(hf["cell"]), h, np.asarray(ring, dtype=float)).min())


def _doorstep(poly, near_other, dom, off: float):
    """A 2 m square a person stands in to enter ``poly``: centred ``off`` out
    from the middle of its longest wall that has open ground there (in the
    domain, more than 1 m from the other buildings: ``near_other(point)``), or None."""
    from shapely.geometry import Point, box
    from shapely.geometry.polygon import orient

    ring = np.asarray(orient(poly, 1.0).exterior.coords)[:-1, :2]
    edges = [(ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]
    edges.sort(key=lambda e: -float(np.hypot(*(e[1] - e[0]))))
    inner = dom.buffer(-1.0)
    for a, b in edges:
        d = b - a
        n = np.array([d[1], -d[0]]) / np.hypot(*d)  # outward for a counter-clockwise ring
        c = (a + b) / 2 + n * off
        pt = Point(*c)
        if inner.contains(pt) and not poly.buffer(off - 0.3).contains(pt) and not near_other(pt):
            return box(c[0] - 1.0, c[1] - 1.0, c[0] + 1.0, c[1] + 1.0)
    return None


def add_refuges(sc: "Scenario") -> None:
    """Append a refuge safe zone for each building ``[refuges]`` makes one
    (after the scenario's own and the GIS shelters, so their indices stay)."""
    import shapely
    from shapely.geometry import Polygon, box

    spec = sc.refuges
    dom = box(sc.domain.min[0], sc.domain.min[1], sc.domain.max[0], sc.domain.max[1])
    polys = [Polygon(b.polygon) for b in sc.buildings]
    tree = shapely.STRtree(polys)
    for k, (b, poly) in enumerate(zip(sc.buildings, polys)):
        g = _ground(sc, b.polygon)
        levels = _levels(sc, b, g, spec)
        if levels < spec.min_levels or not poly.is_valid:
            continue

        def near_other(pt, k=k):
            return any(j != k for j in tree.query(pt, predicate="dwithin", distance=1.0))

        step = _doorstep(poly, near_other, dom, spec.doorstep)
        if step is None:
            continue
        cap = int(poly.area * spec.density * (levels - 1))
        if cap < 1:
            continue
        ring = [(float(x), float(y)) for x, y in np.asarray(step.exterior.coords)[:-1, :2]]
        sc.safe_zones.append(
            SafeZoneSpec(
                name=f"refuge {k} ({levels} storeys)",
                polygon=ring,
                capacity=cap,
                refuge=True,
                building=ZoneBuildingSpec(footprint=list(b.polygon), type=b.type or spec.type, floor_height=(levels - 1) * spec.floor_height),
            )
        )
