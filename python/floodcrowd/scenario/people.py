"""The people of a scenario: value distributions, the body values the core
declares, agent groups, control groups, safe zones, stairs.
"""

from __future__ import annotations

from typing import Literal, Optional, Union

import numpy as np
from pydantic import Field, ValidationError, field_validator, model_validator

from floodcrowd.scenario.base import Vec2, _finite, _Model


class Dist(_Model):
    """A seeded distribution of a per-agent value: ``normal`` (mean, sd,
    truncated to [min, max]), ``uniform`` (min, max) or ``lognormal`` (median,
    sigma of the logarithm, truncated to [min, max]: how evacuation studies
    fit pre-movement times)."""

    distribution: Literal["normal", "uniform", "lognormal"]
    mean: Optional[float] = None
    sd: Optional[float] = Field(default=None, ge=0)
    median: Optional[float] = Field(default=None, gt=0)
    sigma: Optional[float] = Field(default=None, ge=0, description="standard deviation of ln(value)")
    min: Optional[float] = None
    max: Optional[float] = None

    @model_validator(mode="after")
    def _needs(self):
        if self.distribution == "normal" and (self.mean is None or self.sd is None):
            raise ValueError("a normal distribution needs 'mean' and 'sd'")
        if self.distribution == "uniform" and (self.min is None or self.max is None):
            raise ValueError("a uniform distribution needs 'min' and 'max'")
        if self.distribution == "lognormal" and (self.median is None or self.sigma is None):
            raise ValueError("a lognormal distribution needs 'median' and 'sigma'")
        if self.min is not None and self.max is not None and self.max < self.min:
            raise ValueError(f"max = {self.max} is below min = {self.min}")
        if self.distribution == "normal" and self.min is not None and self.max is not None and self.mean is not None and not self.min <= self.mean <= self.max:
            raise ValueError(f"mean = {self.mean} outside [min, max] = [{self.min}, {self.max}]")
        return self

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        lo = -np.inf if self.min is None else self.min
        hi = np.inf if self.max is None else self.max
        if self.distribution == "uniform":
            return rng.uniform(lo, hi, n)
        if self.distribution == "lognormal":
            draw = lambda k: self.median * np.exp(self.sigma * rng.normal(0.0, 1.0, k))  # noqa: E731
        else:
            draw = lambda k: rng.normal(self.mean, self.sd, k)  # noqa: E731
        out = draw(n)
        # redraw values outside [min, max] (a truncated distribution), a bounded number of times
        for _ in range(100):
            bad = (out < lo) | (out > hi)
            if not bad.any():
                break
            out[bad] = draw(int(bad.sum()))
        return np.clip(out, lo, hi)


Value = Union[float, Dist]


def _body_values() -> dict:
    from floodcrowd._floodcrowd import body_schema

    return {b["name"]: b for b in body_schema()}


_BODY = _body_values()


"""The per-agent body values as the core declares them: default, range (lo, hi], unit, doc."""


def _body_doc(name: str) -> str:
    b = _BODY[name]
    return f"{b['doc']} [{b['unit']}], in ({b['lo']:g}, {b['hi']:g}]"


class AgentGroup(_Model):
    """``[[agents]]``: a group of people. Either ``count`` agents placed at
    random in the ``spawn`` polygon (at least ``min_distance`` apart and
    ``wall_distance`` from its edges), or explicit ``positions``. Body values
    are numbers or seeded distributions (see :class:`Dist`)."""

    name: str = ""
    count: Optional[int] = Field(default=None, ge=1)
    spawn: Optional[list[Vec2]] = Field(default=None, min_length=3, description="polygon (x, y) [m]")
    positions: Optional[list[Vec2]] = None
    goal: Optional[Vec2] = Field(default=None, description="(x, y) [m]")
    goal_line: Optional[tuple[Vec2, Vec2]] = Field(default=None, description="each agent heads for the point of this segment nearest its start [m]")
    exits: Optional[list[Vec2]] = Field(
        default=None,
        min_length=2,
        description="exits (x, y) [m] to choose among by the expected time to leave (walking, or the queue ahead over the exit's "
        "observed flow if longer; issue 30), instead of one 'goal'",
    )
    direction: Optional[Vec2] = Field(default=None, description="without a goal: walk on in this direction (x, y) for ever (a periodic corridor's walkers)")
    arrival: Literal["safe", "exit"] = "safe"
    seek_safety: bool = Field(default=False, description="choose a safe zone by sight (SPEC §S5.4) instead of a fixed goal")
    known_zones: list[int] = Field(default=[], description="safe zones (indices) known from the start")
    refuge: Literal["fallback", "plan", "never"] = Field(
        default="fallback",
        description="when to go up a refuge ([refuges], issue 33) rather than to a shelter: 'fallback' when no shelter it knows can be "
        "reached, 'plan' the nearest of the shelters it knows and the refuges, 'never'",
    )
    # the body values and their ranges are the core's (agents::state::BODY)
    radius: Value = Field(default=_BODY["radius"]["default"], description=_body_doc("radius"))
    height: Value = Field(default=_BODY["height"]["default"], description=_body_doc("height"))
    mass: Value = Field(default=_BODY["mass"]["default"], description=_body_doc("mass"))
    speed: Value = Field(default=_BODY["speed"]["default"], description=_body_doc("speed"))
    age: Value = Field(default=_BODY["age"]["default"], description=_body_doc("age"))
    min_distance: float = Field(default=0.6, gt=0, description="between spawned agents [m]")
    wall_distance: float = Field(default=0.3, ge=0, description="from the spawn polygon's edges [m]")
    warning_time: float = Field(default=0.0, ge=0, description="when the group is warned [s]")
    premovement: Value = Field(default=0.0, description="delay between the warning and setting off [s]: a number or a distribution (e.g. lognormal)")
    household_size: Value = Field(
        default=1.0,
        description="people per household [-]: a number or a distribution, rounded to whole people ≥ 1; a household's members "
        "are spawned next to one another, set off together (at the latest of their pre-movement delays), go for one target "
        "and walk at the pace of the slowest (issue 16); 1 = everyone on their own",
    )

    _fin = field_validator("spawn", "positions", "goal", "goal_line", "exits")(lambda cls, v: _finite(v) if v is not None else v)

    @field_validator("radius", "height", "mass", "speed", "age", "premovement", "household_size", mode="before")
    @classmethod
    def _dist(cls, v):
        # a table is a distribution: validate it as one, so that its own fault
        # (min > max, sd < 0, a missing mean) is the message, not the union's
        if isinstance(v, dict):
            try:
                return Dist.model_validate(v)
            except ValidationError as e:
                first = e.errors()[0]
                where = ".".join(str(k) for k in first["loc"])
                what = first["msg"].removeprefix("Value error, ")
                raise ValueError(f"a valid distribution ({where + ' = ' + repr(first.get('input')) + ': ' if where else ''}{what})") from None
        return v

    @model_validator(mode="after")
    def _where(self):
        if (self.positions is None) == (self.spawn is None):
            raise ValueError("give either 'spawn' (a polygon, with 'count') or 'positions'")
        if self.spawn is not None and self.count is None:
            raise ValueError("a 'spawn' polygon needs a 'count'")
        if self.positions is not None and self.count is not None and self.count != len(self.positions):
            raise ValueError(f"'count' = {self.count} but {len(self.positions)} positions are given")
        if self.goal is not None and self.goal_line is not None:
            raise ValueError("give either 'goal' or 'goal_line', not both")
        if self.exits is not None and (self.goal is not None or self.goal_line is not None or self.seek_safety):
            raise ValueError("give 'exits' only to a group without 'goal', 'goal_line' or 'seek_safety'")
        if self.direction is not None and (self.goal is not None or self.goal_line is not None or self.seek_safety):
            raise ValueError("give 'direction' only to a group without 'goal', 'goal_line' or 'seek_safety'")
        if self.direction is not None and not (self.direction[0] ** 2 + self.direction[1] ** 2) > 0:
            raise ValueError(f"direction {list(self.direction)} must be a non-zero vector (x, y)")
        return self

    def goals(self, pos: np.ndarray) -> list:
        """Each agent's goal (x, y) [m] or None."""
        if self.goal is not None:
            return [list(map(float, self.goal))] * len(pos)
        if self.goal_line is not None:
            a, b = np.asarray(self.goal_line[0], float), np.asarray(self.goal_line[1], float)
            ab = b - a
            t = np.clip(((pos - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
            return [list(map(float, a + ab * tk)) for tk in t]
        return [None] * len(pos)


class ControlSpec(_Model):
    """``[control]``: the same scenario with a behaviour switched off, for ``floodcrowd study``."""

    description: str = ""
    set: list[str] = Field(min_length=1, description="overrides, as --set KEY=VALUE")
    count_beyond_x: Optional[float] = Field(default=None, description="also count the agents that got beyond this x [m] (e.g. over a drop)")
    region: Optional[Literal["whirlpool"]] = Field(
        default=None,
        description="count who leaves the whirlpool area the detector finds (its centre and DetectionR, from the behaviour-on run's hazard fields), and when",
    )
    region_center: Optional[Vec2] = Field(default=None, description="with region_radius: a fixed hazard region (x, y) [m]; count who leaves it and when")
    region_radius: Optional[float] = Field(default=None, gt=0, description="radius of the fixed hazard region [m]")

    @model_validator(mode="after")
    def _region(self):
        if (self.region_center is None) != (self.region_radius is None):
            raise ValueError("give both 'region_center' [m] and 'region_radius' [m], or neither")
        if self.region is not None and self.region_center is not None:
            raise ValueError("give either 'region' (the detected whirlpool area) or 'region_center' with 'region_radius', not both")
        return self


# the collapse criteria of a building type (depth x speed [m²/s], least speed
# [m/s]) at its walls: masonry, concrete and brick houses fail at h·v >= 7 m²/s
# with v >= 2 m/s (Clausen & Clark 1990, the criterion the Life Safety Model's
# sudden collapse and most dam-break studies use); light (timber-framed,
# lightweight) buildings at h·v >= 1 m²/s, the lower bound of the Australian
# class H5, "buildings need special engineering design" (ARR 2019 / AIDR 2017,
# NSW FB03 Figure 1; ../shared/REFERENCES.md §1.4), at any speed; "never": a
# building that stands whatever the flood (docs/shelters.md)
BuildingType = Literal["masonry", "light", "never"]
BUILDING_TYPES: dict[str, Optional[tuple[float, float]]] = {"masonry": (7.0, 2.0), "light": (1.0, 0.0), "never": None}


class ZoneBuildingSpec(_Model):
    """``building`` of a ``[[safe_zones]]`` item (issue 33): the building its
    people shelter in, which fails, and they with it, when the flood at its
    walls exceeds its type's criterion (or ``collapse_dv``/``collapse_speed``)."""

    footprint: list[Vec2] = Field(min_length=3, description="the building's footprint (x, y) [m]")
    type: BuildingType = Field(
        default="masonry", description="'masonry': fails at h·v >= 7 m²/s, v >= 2 m/s (Clausen & Clark 1990); 'light': at h·v >= 1 m²/s (ARR 2019 H5); 'never'"
    )
    collapse_dv: Optional[float] = Field(default=None, gt=0, description="depth × speed at the walls at which it fails [m²/s] (overrides the type's)")
    collapse_speed: Optional[float] = Field(default=None, ge=0, description="least flow speed at the walls for a failure [m/s] (overrides the type's)")
    floor_height: Optional[float] = Field(
        default=None, ge=0, description="its people's floor above the lowest ground at its walls [m]: they are lost when the water rises to it"
    )

    _fin = field_validator("footprint", "collapse_dv", "collapse_speed", "floor_height")(lambda cls, v: _finite(v))

    def core(self) -> dict:
        """The building as the core's ``ZoneBuilding``."""
        dv, v = BUILDING_TYPES[self.type] or (None, 0.0)
        return {
            "footprint": [list(p) for p in self.footprint],
            "collapse_dv": self.collapse_dv if self.collapse_dv is not None else dv,
            "collapse_speed": self.collapse_speed if self.collapse_speed is not None else v,
            "floor_height": self.floor_height,
        }


class SafeZoneSpec(_Model):
    """``[[safe_zones]]``: a place people are safe in, holding ``capacity`` of
    them; with ``building``, indoors in a building that can fail."""

    name: str = ""
    polygon: list[Vec2] = Field(min_length=3, description="(x, y) [m]")
    capacity: int = Field(default=1_000_000, ge=1, description="people it holds")
    building: Optional[ZoneBuildingSpec] = Field(default=None, description="the building its people shelter in (issue 33)")
    refuge: bool = Field(
        default=False,
        description="a refuge (the upper floors of its building, issue 33): known to all, taken by those who cannot reach a "
        "shelter (or plan to go up), entered only by those heading there",
    )

    _fin = field_validator("polygon")(lambda cls, v: _finite(v))

    def core(self) -> dict:
        """The zone as the core's ``SafeZone``."""
        out = {"polygon": [list(p) for p in self.polygon], "capacity": self.capacity, "name": self.name}
        if self.building is not None:
            out["building"] = self.building.core()
        if self.refuge:
            out["refuge"] = True
        return out


class StairsSpec(_Model):
    """``[[stairs]]``: a flight of stairs (issue 30). On it people walk, along the
    incline, at ``speed_up`` or ``speed_down`` times their free speed (defaults
    from Fruin 1971: about 0.5–0.7 m/s up, 0.6–0.8 m/s down for a free speed of
    1.3 m/s); the horizontal speed is that times the cosine of the pitch
    (``rise`` over the polygon's extent along ``up``). Routes count a flight
    as that much longer."""

    polygon: list[Vec2] = Field(min_length=3, description="plan outline (x, y) [m]")
    up: Vec2 = Field(description="direction (x, y) in which the flight rises")
    rise: float = Field(default=0.0, ge=0, description="height the flight gains along 'up' [m] (0: the shares apply to the horizontal speed)")
    speed_up: float = Field(default=0.5, gt=0, le=1, description="speed up the flight along the incline, as a share of the free speed [-]")
    speed_down: float = Field(default=0.6, gt=0, le=1, description="speed down the flight along the incline, as a share of the free speed [-]")

    _fin = field_validator("polygon", "up")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _up(self):
        if not (self.up[0] ** 2 + self.up[1] ** 2) > 0:
            raise ValueError(f"up {list(self.up)} must be a non-zero direction (x, y)")
        return self
