"""Scenario files (TOML) and their validation.

A scenario is read from a TOML file or a dict, validated by pydantic models
(unknown keys are errors, with the closest valid key suggested), checked for
geometry that cannot work, and resolved into the JSON configuration the Rust
core builds a world from. Every error names the file, the field (dotted path),
the value, what would be valid, and the line where it can be found.

The full format is documented in ``docs/scenario-format.md``.
"""

from __future__ import annotations

import difflib
import json
import math
import re
from pathlib import Path
from typing import Literal, Optional, Union

import numpy as np
import tomllib
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from floodcrowd import terrain as _terrain
from floodcrowd.errors import ScenarioError

Vec3 = tuple[float, float, float]
Vec2 = tuple[float, float]

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
"""The built-in scenarios (`floodcrowd scenarios` lists them)."""


def scenario_path(name_or_path: Union[str, Path], base: Optional[Path] = None) -> Path:
    """The file of a scenario given as a path (relative to ``base`` when that
    is given) or as a built-in name (``river_crossing``). The path may not
    exist: loading it then says so."""
    p = Path(name_or_path)
    if base is not None and not p.is_absolute():
        p = base / p
    if p.exists() or p.suffix:
        return p
    builtin = SCENARIO_DIR / f"{name_or_path}.toml"
    return builtin if builtin.exists() else p


FACES = ("x-", "x+", "y-", "y+", "z-", "z+")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=False)


SAFE_NAME = re.compile(r"^\w[\w.-]{0,99}$")
"""A name that can be a file name in any folder: letters, digits, ``_``, ``-``
and ``.`` (not first), at most 100 characters, no ``..``."""


def safe_name(v: str) -> str:
    """``v`` if it is a safe file name (see :data:`SAFE_NAME`), else a ValueError
    saying what would be valid (run and study directories are made from it)."""
    if not SAFE_NAME.match(v) or ".." in v:
        raise ValueError(
            "a plain file name (letters, digits, '_', '-', '.'; no '/', no '..', not absolute, "
            "at most 100 characters): run and study directories are named after it"
        )
    return v


def read_toml_text(path: Path, what: str = "scenario") -> str:
    """The text of a TOML file as UTF-8 (a UTF-8 byte-order mark is dropped);
    a :class:`ScenarioError` naming the file when it cannot be read or is not
    UTF-8 (TOML files are UTF-8 by definition)."""
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read the {what} file ({e.strerror}).", file=str(path)) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        kind = "it starts with a UTF-16 byte-order mark" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else f"byte {e.start} is not UTF-8"
        raise ScenarioError(f"{path}: not a UTF-8 text file ({kind}); TOML files must be UTF-8: save the {what} as UTF-8.", file=str(path)) from None


def _finite(v):
    if isinstance(v, (int, float)) and not math.isfinite(v):
        raise ValueError("must be a finite number (got NaN or infinity)")
    if isinstance(v, (tuple, list)):
        for x in v:
            _finite(x)
    return v


class Meta(_Model):
    """``[meta]``: what the scenario is."""

    name: str = Field(default="scenario", description="names the run directory (runs/NAME): a plain file name")
    description: str = ""

    _safe = field_validator("name")(lambda cls, v: safe_name(v))


class RunSettings(_Model):
    """``[run]``: how long, how often to record, seed, threads."""

    duration: float = Field(gt=0, description="simulated time [s]")
    output_rate: float = Field(default=25.0, gt=0, description="frames per simulated second [1/s]")
    seed: int = Field(default=0, ge=0, le=2**64 - 1, description="random seed (0 to 2^64 - 1)")
    threads: int = Field(default=0, ge=0, le=4096, description="worker threads; 0 = one per core")
    spin_up: float = Field(default=0.0, ge=0, description="the water runs this long alone before the people are placed and the clock starts [s]")
    block_frames: int = Field(
        default=25,
        ge=1,
        le=100_000,
        description="frames per block of trajectories written while the run goes on (a run killed outright loses at most one block)",
    )
    checkpoint_interval: float = Field(
        default=10.0,
        ge=0,
        description="a checkpoint of the world after the first block that ends this long after the last one [s] of simulated time, "
        "for `floodcrowd run --resume`; 0 = none",
    )

    _fin_ck = field_validator("checkpoint_interval")(lambda cls, v: _finite(v))

    _fin_spin = field_validator("spin_up", "duration")(lambda cls, v: _finite(v))


class DomainSpec(_Model):
    """``[domain]``: the simulation box [m] and which faces are walls."""

    min: Vec3
    max: Vec3
    closed: list[Literal["x-", "x+", "y-", "y+", "z-", "z+"]] = list(FACES)
    periodic: list[Literal["x", "y"]] = Field(
        default=[],
        description="axes along which a crowd-only scenario is periodic (issue 30): people leaving by one side walk in by "
        "the other and feel those across it; for holding a density, e.g. the fundamental diagram in a corridor",
    )

    _fin = field_validator("min", "max")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _extent(self):
        if not all(b > a for a, b in zip(self.min, self.max)):
            raise ValueError(f"max {list(self.max)} must exceed min {list(self.min)} on every axis")
        return self


class TerrainSpec(_Model):
    """``[terrain]``: ``flat`` (the domain floor), ``heightfield`` (a file),
    ``channel`` (procedural straight channel along x) or ``basin`` (procedural
    round hollow with a drain at its centre)."""

    kind: Literal["flat", "heightfield", "channel", "basin"] = "flat"
    # heightfield
    file: Optional[str] = None
    origin: Vec2 = (0.0, 0.0)
    cell: Optional[float] = Field(default=None, gt=0, description="node spacing [m]")
    height_scale: float = Field(default=1.0, description="multiplies the file's values [m per unit]")
    height_offset: float = 0.0
    # channel
    bed_width: Optional[float] = Field(default=None, gt=0)
    bank_height: Optional[float] = Field(default=None, gt=0)
    bank_slope_width: Optional[float] = Field(default=None, ge=0)
    bed_z: float = 0.0
    step_x: Optional[float] = Field(default=None, description="channel: the bed drops from this x on [m]")
    step_height: float = Field(default=0.0, ge=0, description="channel: by this much [m]")
    # basin
    center: Optional[Vec2] = Field(default=None, description="basin: centre (x, y) [m]")
    radius: Optional[float] = Field(default=None, gt=0, description="basin: radius of the rim [m]")
    depth: Optional[float] = Field(default=None, gt=0, description="basin: depth of the centre below the rim [m]")
    flat_radius: float = Field(default=0.0, ge=0, description="basin: radius of the flat bottom round the centre [m]")

    @model_validator(mode="after")
    def _needs(self):
        need = {
            "heightfield": ["file"] + ([] if str(self.file or "").lower().endswith((".tif", ".tiff")) else ["cell"]),
            "channel": ["bed_width", "bank_height", "bank_slope_width", "cell"],
            "basin": ["center", "radius", "depth", "cell"],
        }
        for f in need.get(self.kind, []):
            if getattr(self, f) is None:
                raise ValueError(f"terrain kind '{self.kind}' needs '{f}'")
        return self


class BuildingSpec(_Model):
    """``[[buildings]]``: a footprint polygon [m] extruded from z_min to z_max [m]."""

    polygon: list[Vec2] = Field(min_length=3)
    z_min: float = 0.0
    z_max: float

    _fin = field_validator("polygon")(lambda cls, v: _finite(v))


class BlockSpec(_Model):
    """``[[water.blocks]]``: a box of water at the start."""

    min: Vec3
    max: Vec3
    velocity: Vec3 = (0.0, 0.0, 0.0)
    spin: float = Field(default=0.0, description="solid-body rotation about a vertical axis, added to velocity [rad/s, counter-clockwise]")
    spin_center: Vec2 = (0.0, 0.0)

    _fin = field_validator("min", "max", "velocity", "spin_center")(lambda cls, v: _finite(v))


class EmitterSpec(_Model):
    """``[[water.emitters]]``: an inflow patch (speed [m/s] or rate [m³/s])."""

    center: Vec3
    direction: Vec3
    width: float = Field(gt=0)
    height: float = Field(gt=0)
    speed: Optional[float] = Field(default=None, gt=0)
    rate: Optional[float] = Field(default=None, gt=0)
    start: float = Field(default=0.0, ge=0)
    stop: Optional[float] = None

    _fin = field_validator("center", "direction")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _one(self):
        if (self.speed is None) == (self.rate is None):
            raise ValueError("give exactly one of 'speed' [m/s] or 'rate' [m³/s]")
        return self


class InletSpec(_Model):
    """``[[water.inlets]]``: an open-boundary inflow buffer. The box (at least one
    support radius thick along the flow) is filled up to the water level
    ``surface`` [m] with particles moving at ``velocity`` [m/s] (horizontal,
    along x or y); water leaving its downstream face is ordinary water."""

    min: Vec3
    max: Vec3
    velocity: Vec3
    surface: float = Field(description="imposed water level (absolute z) [m]")
    start: float = Field(default=0.0, ge=0, description="the inflow starts (the buffer fills) at this time [s]")

    _fin = field_validator("min", "max", "velocity", "surface", "start")(lambda cls, v: _finite(v))


class OutletSpec(_Model):
    """``[[water.outlets]]``: an open-boundary outflow buffer. Water in the box
    leaves at the horizontal ``velocity`` [m/s] (along x or y) and is removed at
    its downstream face; with the inlet's speed the level settles at the inlet's depth."""

    min: Vec3
    max: Vec3
    velocity: Vec3

    _fin = field_validator("min", "max", "velocity")(lambda cls, v: _finite(v))


class SinkSpec(_Model):
    """``[[water.sinks]]``: particles entering the box are removed and counted."""

    min: Vec3
    max: Vec3


class _WaterSources(_Model):
    """The lists of ``[water]`` (blocks, emitters, sinks, inlets, outlets) and
    its model; its parameters are declared in the core (``WaterParams``) and
    added by :func:`_declared_model`."""

    model: Literal["sph", "swe", "file"] = Field(
        default="sph",
        description="'sph': 3D SPH, two-way with the bodies (the street); 'swe': the 2D shallow-water flood of [swe], one-way (the town); "
        "'file': a flood read from [file] (an ANUGA .sww or GeoTIFF frames), one-way",
    )
    blocks: list[BlockSpec] = []
    emitters: list[EmitterSpec] = []
    sinks: list[SinkSpec] = []
    inlets: list[InletSpec] = []
    outlets: list[OutletSpec] = []


Series = list[tuple[float, float]]


def _check_series(name: str, series: Series, nonnegative_unit: Optional[str]) -> None:
    """A [[time [s], value], …] series in increasing time, its values ≥ 0 when
    ``nonnegative_unit`` names their unit."""
    if any(b[0] <= a[0] for a, b in zip(series, series[1:])):
        raise ValueError(f"'{name}' must be in increasing time")
    if nonnegative_unit is not None and any(v < 0 for _, v in series):
        raise ValueError(f"'{name}' must be ≥ 0 [{nonnegative_unit}]")


class SideSpec(_Model):
    """``[swe.west]``, ``[swe.east]``, ``[swe.south]``, ``[swe.north]``: one side
    of the shallow-water grid: ``wall`` (reflecting), ``outflow`` (free: subcritical
    water on a bed sloping down to the side leaves at the normal depth of its
    discharge, Manning with the edge cells' slope; else zero gradient),
    ``inflow`` (``discharge`` [[t [s], Q [m³/s]], …] spread over the side's open
    cells) or ``level`` (``level`` [[t [s], surface [m]], …])."""

    kind: Literal["wall", "outflow", "inflow", "level"] = "wall"
    discharge: Optional[Series] = Field(default=None, description="inflow: [[time [s], discharge [m³/s]], …], linear between")
    level: Optional[Series] = Field(default=None, description="level: [[time [s], water surface [m]], …], linear between")

    _fin = field_validator("discharge", "level")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _needs(self):
        need = {"inflow": "discharge", "level": "level"}.get(self.kind)
        for f in ("discharge", "level"):
            if f == need and not getattr(self, f):
                raise ValueError(f"a side of kind '{self.kind}' needs '{f}' = [[time [s], value], …]")
            if f != need and getattr(self, f) is not None:
                raise ValueError(f"'{f}' belongs to a side of kind '{'inflow' if f == 'discharge' else 'level'}', not '{self.kind}'")
        if need:
            _check_series(need, getattr(self, need), "m³/s (an inflow)" if need == "discharge" else None)
        return self

    def core(self) -> dict:
        """The side as the core's ``SideBc``."""
        out: dict = {"kind": self.kind}
        if self.kind in ("inflow", "level"):
            key = "discharge" if self.kind == "inflow" else "level"
            out[key] = [list(p) for p in getattr(self, key)]
        return out


class _SweSources(_Model):
    """The sides and the rain of ``[swe]``; its parameters are declared in the
    core (``SweParams``) and added by :func:`_declared_model`."""

    west: SideSpec = SideSpec()
    east: SideSpec = SideSpec()
    south: SideSpec = SideSpec()
    north: SideSpec = SideSpec()
    rain: Series = Field(default=[], description="rainfall [[time [s], intensity [mm/h]], …] over the open cells")

    _fin = field_validator("rain")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _rain(self):
        _check_series("rain", self.rain, "mm/h")
        return self


class RasterFrameSpec(_Model):
    """``[[file.frames]]``: one moment of a flood given as GeoTIFF rasters in
    the scenario's CRS (placed by their transform minus ``[gis] origin``)."""

    time: float = Field(description="the frame's time [s] on the file's clock")
    depth: str = Field(description="GeoTIFF of the water depth [m] (no-data: dry)")
    u: Optional[str] = Field(default=None, description="GeoTIFF of the velocity along x [m/s] (default: still water)")
    v: Optional[str] = Field(default=None, description="GeoTIFF of the velocity along y [m/s]")

    _fin = field_validator("time")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _both(self):
        if (self.u is None) != (self.v is None):
            raise ValueError("give both 'u' and 'v' velocity rasters [m/s], or neither (still water)")
        return self


class FileSpec(_Model):
    """``[file]``: the flood of ``[water] model = "file"``, read from another
    model's results: an ANUGA ``.sww`` file (``sww``) or GeoTIFF frames
    (``[[file.frames]]``), resampled onto square cells of ``cell`` over the
    domain, linear in time between frames (``floodcrowd.flood_file``)."""

    sww: Optional[str] = Field(default=None, description="an ANUGA .sww result (netCDF 3) in the scenario's CRS")
    frames: list[RasterFrameSpec] = Field(default=[], description="GeoTIFF frames of depth [m] and velocity [m/s]")
    cell: Optional[float] = Field(default=None, gt=0, description="edge of the people's flood grid [m] (default: the terrain's node spacing)")
    start: float = Field(default=0.0, description="the file's time at the scenario's t = 0 [s]")

    _fin = field_validator("start")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _one(self):
        if (self.sww is None) == (not self.frames):
            raise ValueError("give either 'sww' (an ANUGA result) or [[file.frames]] (GeoTIFF rasters), one of the two")
        times = [f.time for f in self.frames]
        if len(set(times)) != len(times):
            raise ValueError(f"[[file.frames]] times must differ, got {sorted(times)}")
        return self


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


def _declared_model(table: str, name: str, doc: str, base: Optional[type] = None) -> type:
    """The pydantic model of a parameter table declared once in the core
    (``floodcrowd-core/src/params.rs``, exported by ``parameter_schema()``): the
    defaults, bounds, choices and docs of its fields come from there, so they
    cannot disagree with the core's own (issue 14)."""
    from typing import Annotated

    from pydantic import create_model

    from floodcrowd._floodcrowd import parameter_schema

    fields = {}
    validators = {}
    for p in parameter_schema():
        if p["table"] != table:
            continue
        bounds = {k: p[k] for k in ("ge", "gt", "le", "lt")}
        unit = "" if p["unit"] == "-" else f" [{p['unit']}]"
        desc = p["doc"] + unit
        kind = p["kind"]
        if p["required"]:
            default = ...
        elif p["optional"]:
            default = None
        else:
            default = tomllib.loads(f"v = {p['default']}")["v"]
        if kind == "time_step":  # a name or a number: the bounds are the number's
            typ = Union[Literal[tuple(p["choices"])], Annotated[float, Field(allow_inf_nan=False, **bounds)]]
            fields[p["name"]] = (typ, Field(default=default, description=desc))
            continue
        if kind == "vec3":
            typ, extra = Vec3, {}
            default = tuple(default)
            validators[p["name"]] = p["name"]
            bounds = {}
        elif kind == "float":
            typ, extra = float, {"allow_inf_nan": False}
        else:
            typ, extra = ({"int": int, "bool": bool}.get(kind) or Literal[tuple(p["choices"])]), {}
        if p["optional"]:
            typ = Optional[typ]
        fields[p["name"]] = (typ, Field(default=default, description=desc, **bounds, **extra))
    fields_v = {f"_fin_{k}": field_validator(k)(lambda cls, v: _finite(v)) for k in validators}
    model = create_model(name, __base__=base or _Model, __validators__=fields_v, **fields)
    model.__doc__ = doc
    return model


WaterSpec = _declared_model(
    "water",
    "WaterSpec",
    """``[water]``: the SPH solver (SPEC §S3), its parameters declared in the core
    (``WaterParams``), and the sources (blocks, emitters, sinks, inlets, outlets).""",
    base=_WaterSources,
)

AgentModelSpec = _declared_model(
    "agent_model",
    "AgentModelSpec",
    """``[agent_model]``: the parameters shared by all agents, declared in the core
    (``AgentModel``: body, social force, perception, density, routing, hazard
    response; see docs/agents.md).""",
)

SweSpec = _declared_model(
    "swe",
    "SweSpec",
    """``[swe]``: the 2D shallow-water flood of ``[water] model = "swe"`` (issue 16):
    the solver's parameters, declared in the core (``SweParams``), the four
    sides and the rain.""",
    base=_SweSources,
)

HazardSpec = _declared_model(
    "hazard", "HazardSpec", """``[hazard]``: map cell and detector thresholds (SPEC §S7 names), declared in the core (``HazardParams``)."""
)


def parameter_tables_markdown() -> str:
    """docs/scenario-format.md's tables of the declared parameters, made from
    the core's declarations (a test keeps the docs equal to this)."""
    from floodcrowd._floodcrowd import parameter_schema

    def bounds(p):
        b = [f"{op} {p[k]:g}" for k, op in (("ge", "≥"), ("gt", ">"), ("le", "≤"), ("lt", "<")) if p[k] is not None]
        if p["kind"] == "choice":
            b = [" / ".join(f"`{c}`" for c in p["choices"])]
        if p["kind"] == "time_step":
            b = [" / ".join(f"`{c}`" for c in p["choices"]) + " or a number " + ", ".join(b)]
        if p["kind"] == "vec3":
            b = ["3 finite numbers"]
        return ", ".join(b)

    def default(p):
        return "required" if p["required"] else ("derived" if p["optional"] else f"`{p['default']}`")

    out = []
    rows = parameter_schema()
    for table in dict.fromkeys(p["table"] for p in rows):
        out.append(f"`[{table}]`\n")
        out.append("| group | key | default | unit | valid | meaning |")
        out.append("|---|---|---|---|---|---|")
        for p in rows:
            if p["table"] == table:
                out.append(f"| {p['group'] or '-'} | `{p['name']}` | {default(p)} | {p['unit']} | {bounds(p)} | {p['doc']} |")
        out.append("")
    out.append("`[[agents]]` body values (a number or a distribution per group; the core's `agents::state::BODY`)\n")
    out.append("| key | default | unit | valid | meaning |")
    out.append("|---|---|---|---|---|")
    for b in _BODY.values():
        out.append(f"| `{b['name']}` | `{b['default']:g}` | {b['unit']} | > {b['lo']:g}, ≤ {b['hi']:g} | {b['doc']} |")
    out.append("")
    return "\n".join(out).rstrip() + "\n"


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


class SafeZoneSpec(_Model):
    """``[[safe_zones]]``: a place people are safe in, holding ``capacity`` of them."""

    name: str = ""
    polygon: list[Vec2] = Field(min_length=3, description="(x, y) [m]")
    capacity: int = Field(default=1_000_000, ge=1, description="people it holds")

    _fin = field_validator("polygon")(lambda cls, v: _finite(v))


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


class GisSpec(_Model):
    """``[gis]``: buildings and safe zones from GIS files (GeoJSON, GeoPackage,
    Shapefile; issue 16), reprojected to the scenario's metric CRS, the point
    ``origin`` of that CRS being the scenario's (0, 0). They are added to
    ``[[buildings]]`` and ``[[safe_zones]]`` when the scenario is read."""

    crs: Optional[str] = Field(default=None, description="the metric CRS of the scenario, e.g. 'EPSG:32633' (default: the layers' own, if projected)")
    origin: Vec2 = Field(default=(0.0, 0.0), description="the point of that CRS that is the scenario's (0, 0) [m]")
    buildings: Optional[str] = Field(default=None, description="polygon layer file of building footprints")
    buildings_layer: Optional[str] = None
    height_field: str = Field(default="height", description="attribute with each building's height [m]")
    building_height: float = Field(default=10.0, gt=0, description="height of buildings without one [m]")
    safe_zones: Optional[str] = Field(default=None, description="polygon layer file of safe zones (shelters)")
    safe_zones_layer: Optional[str] = None
    capacity_field: str = Field(default="capacity", description="attribute with each zone's capacity [people]")
    name_field: str = "name"
    spawns: Optional[str] = Field(default=None, description="polygon layer file of spawn areas: one [[agents]] group per feature")
    spawns_layer: Optional[str] = None
    people_field: str = Field(default="people", description="attribute with the number of people of each spawn area")
    group: dict = Field(
        default={},
        description="the [[agents]] keys every spawn area's group takes (body values, warning_time, premovement, known_zones, …; not spawn or count)",
    )

    @field_validator("crs")
    @classmethod
    def _known_crs(cls, v):
        """A CRS pyproj knows and measures in metres (an unknown one ended `check` in pyproj's traceback, issue 31)."""
        if v is None:
            return v
        from pyproj import CRS
        from pyproj.exceptions import CRSError

        try:
            crs = CRS.from_user_input(v)
        except CRSError:
            raise ValueError("a metric CRS that pyproj knows (e.g. 'EPSG:32633'); pyproj knows none by this name") from None
        unit = crs.axis_info[0].unit_name if crs.axis_info else ""
        if crs.is_geographic or unit not in ("metre", "meter"):
            raise ValueError(f"a metric CRS, projected in metres (e.g. the UTM zone's EPSG code), not {crs.name} ({unit or 'no unit'})")
        return v


class NavigationSpec(_Model):
    """``[navigation]``: the walkable area (default: the domain's footprint minus the buildings)."""

    outer: list[Vec2] = Field(min_length=3)
    holes: list[list[Vec2]] = []


class Scenario(_Model):
    """A whole scenario file."""

    meta: Meta = Meta()
    run: RunSettings
    domain: DomainSpec
    terrain: TerrainSpec = TerrainSpec()
    buildings: list[BuildingSpec] = []
    water: Optional[WaterSpec] = None
    agents: list[AgentGroup] = []
    agent_model: AgentModelSpec = AgentModelSpec()
    navigation: Optional[NavigationSpec] = None
    safe_zones: list[SafeZoneSpec] = []
    stairs: list[StairsSpec] = []
    hazard: HazardSpec = Field(default_factory=lambda: HazardSpec())
    control: Optional["ControlSpec"] = None
    gis: Optional[GisSpec] = None
    swe: Optional[SweSpec] = None
    file: Optional[FileSpec] = None

    @property
    def is_swe(self) -> bool:
        """True when the water is a 2D flood on a grid: the shallow water
        computed (``model = "swe"``) or read from a file (``model = "file"``)."""
        return self.water is not None and self.water.model in ("swe", "file")

    @property
    def is_flood_file(self) -> bool:
        """True when the flood is read from ``[file]``."""
        return self.water is not None and self.water.model == "file"

    # not part of the file: where it came from (for relative paths and messages)
    _source: Optional[Path] = None
    # what check_geometry read of a [file] flood (floodcrowd.flood_file.FileInfo), for `floodcrowd check`
    _flood_info: Optional[object] = None

    # ------------------------------------------------------------------ resolve
    @property
    def water_or_default(self) -> "WaterSpec":
        """The ``[water]`` table, or the solver defaults when the scenario has no water."""
        return self.water if self.water is not None else WaterSpec(spacing=0.1)

    def check_world(self, threads: Optional[int] = 1) -> None:
        """Build the core's world from this scenario once, as a run would, so that
        what only the geometry can tell (an emitter patch mostly inside the
        terrain, an inlet holding no water, an agent outside the walkable area)
        is a :class:`ScenarioError` naming the file and the field."""
        import json as _json

        from floodcrowd._floodcrowd import ScenarioError as _Native
        from floodcrowd._floodcrowd import World

        try:
            World(_json.dumps(self.world_config(threads)))
        except ScenarioError:
            raise
        except _Native as e:
            where = f"{self._source}" if self._source else "<scenario>"
            raise ScenarioError(f"{where}: {e}", file=str(self._source) if self._source else None) from None

    def heightfield(self) -> Optional[dict]:
        """The terrain as the core's heightfield dict, or None for flat ground."""
        t = self.terrain
        d = self.domain
        if t.kind == "flat":
            return None
        if t.kind in ("channel", "basin"):
            # procedural: one grid over the domain's footprint
            origin, cell = (d.min[0], d.min[1]), t.cell
            grid = dict(length=d.max[0] - d.min[0], width=d.max[1] - d.min[1], cell=t.cell, origin=origin)
            if t.kind == "channel":
                h = _terrain.channel(
                    **grid,
                    bed_width=t.bed_width,
                    bank_height=t.bank_height,
                    bank_slope_width=t.bank_slope_width,
                    bed_z=t.bed_z,
                    step_x=t.step_x,
                    step_height=t.step_height,
                )
            else:
                h = _terrain.basin(**grid, center=t.center, radius=t.radius, depth=t.depth, flat_radius=t.flat_radius, rim_z=t.bed_z)
        else:
            base = self._source.parent if self._source else Path.cwd()
            path = (base / t.file).resolve()
            try:
                h = _terrain.load_heights(path) * t.height_scale + t.height_offset
            except FileNotFoundError:
                raise _err(self._source, "terrain.file", t.file, f"a readable heightfield file (not found: {path})") from None
            except Exception as e:  # unreadable or malformed: name the file and the reason
                raise _err(self._source, "terrain.file", t.file, f"a readable .npy/.csv/.png height grid ({e})") from None
            origin, cell = t.origin, t.cell
            if path.suffix.lower() in (".tif", ".tiff") and t.cell is None:
                geo = _terrain.geotiff_transform(path)
                if geo is None:
                    raise _err(self._source, "terrain.cell", None, "a node spacing [m]: the GeoTIFF has no pixel-scale/tie-point tags")
                origin, cell = geo
                if self.gis is not None:
                    # a GeoTIFF DEM in the scenario's CRS, placed as the [gis] layers are
                    origin = (origin[0] - self.gis.origin[0], origin[1] - self.gis.origin[1])
        ny, nx = h.shape
        return {"origin": list(origin), "cell": cell, "nx": nx, "ny": ny, "heights": h.astype(float).ravel().tolist()}

    def world_config(self, threads: Optional[int] = None) -> dict:
        """The resolved configuration for the core (``floodcrowd._floodcrowd.World``)."""
        w = self.water_or_default
        # the declared keys as they are (the core's WaterParams reads the same flat table)
        water = {k: (list(v) if isinstance(v, tuple) else v) for k, v in w.model_dump(exclude=set(_WaterSources.model_fields)).items()}
        swe = None
        if self.is_flood_file:
            swe = {"params": {"cell": self.file.cell if self.file is not None else None}, "external": True}
        elif self.is_swe:
            sw = self.swe if self.swe is not None else SweSpec()
            swe = {
                "params": sw.model_dump(mode="json", exclude=set(_SweSources.model_fields)),
                "boundaries": {side: getattr(sw, side).core() for side in ("west", "east", "south", "north")},
                "rain": [list(p) for p in sw.rain],
            }
        return {
            "domain": {
                "bounds": {"min": list(self.domain.min), "max": list(self.domain.max)},
                "closed": list(self.domain.closed),
                "periodic": ["x" in self.domain.periodic, "y" in self.domain.periodic],
            },
            "terrain": self.heightfield(),
            "buildings": [{"polygon": [list(p) for p in b.polygon], "z_min": b.z_min, "z_max": b.z_max} for b in self.buildings],
            "water": water,
            "blocks": [b.model_dump(mode="json") for b in w.blocks],
            "emitters": [e.model_dump(mode="json") for e in w.emitters],
            "sinks": [s.model_dump(mode="json") for s in w.sinks],
            "inlets": [x.model_dump(mode="json") for x in w.inlets],
            "outlets": [x.model_dump(mode="json") for x in w.outlets],
            "threads": self.run.threads if threads is None else threads,
            "agents": self.expand_agents(),
            "agent_model": self.agent_model.model_dump(mode="json"),
            "navigation": None
            if self.navigation is None
            else {"outer": [list(p) for p in self.navigation.outer], "holes": [[list(p) for p in h] for h in self.navigation.holes]},
            "seed": self.run.seed,
            "safe_zones": [{"polygon": [list(p) for p in z.polygon], "capacity": z.capacity, "name": z.name} for z in self.safe_zones],
            "hazard": self.hazard.model_dump(mode="json"),
            "stairs": [st.model_dump(mode="json") for st in self.stairs],
            "swe": swe,
        }

    def expand_agents(self) -> list[dict]:
        """Every agent of every group, with its sampled body (seeded by
        ``run.seed`` and the group's index, so adding a group leaves the others unchanged)."""
        out = []
        next_household = 0
        for gi, g in enumerate(self.agents):
            rng = np.random.default_rng([self.run.seed, gi])
            if g.positions is not None:
                pos = np.asarray(g.positions, dtype=float).reshape(-1, 2)
            else:
                holes = [b.polygon for b in self.buildings] + (list(self.navigation.holes) if self.navigation else [])
                pos = _spawn(g.spawn, g.count, g.min_distance, g.wall_distance, rng, self._source, f"agents[{gi}]", holes)
            n = len(pos)

            def values(v):
                return v.sample(rng, n) if isinstance(v, Dist) else np.full(n, float(v))

            body = {k: values(getattr(g, k)) for k in ("radius", "height", "mass", "speed", "age")}
            for k, b in _BODY.items():
                lo, hi = b["lo"], b["hi"]
                bad = (body[k] <= lo) | (body[k] > hi)
                if bad.any():
                    raise _err(self._source, f"agents[{gi}].{k}", float(body[k][bad][0]), f"values in ({lo}, {hi}] (bound the distribution with min/max)")
            goals = g.goals(pos)
            # drawn after the body values, so a delay leaves the bodies as they were
            delay = values(g.premovement)
            if (delay < 0).any() or not np.isfinite(delay).all():
                raise _err(
                    self._source,
                    f"agents[{gi}].premovement",
                    float(delay[(delay < 0) | ~np.isfinite(delay)][0]),
                    "delays ≥ 0 [s] (bound the distribution with min = 0)",
                )
            # households, drawn after the delays (so a household size leaves bodies and delays as they were)
            house = _households(g, pos, values, self._source, f"agents[{gi}].household_size")
            leave = g.warning_time + delay
            for m in house:
                leave[m] = g.warning_time + delay[m].max()
            ids = np.full(n, -1)
            if any(len(m) > 1 for m in house):
                for h, m in enumerate(house):
                    ids[m] = next_household + h
                next_household += len(house)
            for k in range(n):
                out.append(
                    {
                        "position": [float(pos[k, 0]), float(pos[k, 1])],
                        "goal": goals[k],
                        **{key: float(body[key][k]) for key in body},
                        "group": gi,
                        "arrival": g.arrival,
                        "seek_safety": g.seek_safety,
                        "known_zones": list(g.known_zones),
                        "departure": float(leave[k]),
                        "household": None if ids[k] < 0 else int(ids[k]),
                        "direction": None if g.direction is None else [float(g.direction[0]), float(g.direction[1])],
                        "exits": [[float(e[0]), float(e[1])] for e in g.exits or []],
                    }
                )
        return out

    def resolved(self) -> dict:
        """The scenario with every default filled in (written to the run
        directory); the ``[gis]`` layers' buildings and zones are in
        ``buildings`` and ``safe_zones`` already, so ``gis`` is left out (read
        again, it would add them twice)."""
        return self.model_dump(mode="json", exclude={"gis"})


def _households(g, pos: np.ndarray, values, source, field: str) -> list[np.ndarray]:
    """The group's households as arrays of member indices: sizes drawn from
    ``household_size`` (rounded, ≥ 1) until they hold everyone (the last one
    cut to fit), each made of the lowest-index person not yet housed and the
    nearest others not yet housed (people spawned next to one another)."""
    n = len(pos)
    if not isinstance(g.household_size, Dist) and float(g.household_size) == 1.0:
        return [np.array([k]) for k in range(n)]
    raw = values(g.household_size)
    if not np.isfinite(raw).all() or (raw < 0.5).any():
        bad = raw[~np.isfinite(raw) | (raw < 0.5)][0]
        raise _err(source, field, float(bad), "sizes ≥ 1 person (bound the distribution with min = 1)")
    sizes = np.maximum(np.rint(raw), 1).astype(int)
    free = np.ones(n, dtype=bool)
    out = []
    for size in sizes:
        if not free.any():
            break
        first = int(np.argmax(free))
        d = np.linalg.norm(pos - pos[first], axis=1)
        d[~free] = np.inf
        d[first] = -1.0  # the first member itself
        m = np.argsort(d, kind="stable")[: min(size, int(free.sum()))]
        free[m] = False
        out.append(np.sort(m))
    return out


def _spawn(poly, count, min_d, wall_d, rng, source, field, holes=()) -> np.ndarray:
    """``count`` points uniform in ``poly``, ``min_d`` apart and ``wall_d`` from its
    edges (random sequential addition, like JuPedSim's ``distribute_by_number``).
    Candidates come in seeded batches; a hash grid of cell ``min_d`` checks spacing."""
    from floodcrowd._floodcrowd import points_in_ring  # the core's point-in-polygon

    ring = np.asarray(poly, dtype=float)
    hole_rings = [np.asarray(h, dtype=float) for h in holes]  # buildings: no one spawns in them
    lo, hi = ring.min(0), ring.max(0)
    a, b = ring, np.roll(ring, -1, axis=0)
    ab = b - a
    area = 0.5 * abs(float(np.dot(ring[:, 0], np.roll(ring[:, 1], -1)) - np.dot(ring[:, 1], np.roll(ring[:, 0], -1))))
    perimeter = float(np.linalg.norm(ab, axis=1).sum())
    usable = max(area - perimeter * wall_d, 0.0)
    # random sequential addition jams at about 55% cover of disks of diameter min_d
    fits = int(0.5 * usable / (np.pi * min_d * min_d / 4.0))
    if count > max(fits, 1):
        raise _err(
            source,
            f"{field}.count",
            count,
            f"at most about {fits} agents: the spawn polygon has {usable:.1f} m² usable for agents "
            f"{min_d} m apart and {wall_d} m from its edges (enlarge it or lower min_distance)",
        )

    def edge_dist(r, p):  # distance of the points p (M, 2) to the edges of the ring r (K, 2)
        ra, rab = r, np.roll(r, -1, axis=0) - r
        t = np.clip(np.einsum("mkd,kd->mk", p[:, None, :] - ra[None], rab) / np.maximum((rab * rab).sum(1), 1e-300), 0, 1)
        c = ra[None] + rab[None] * t[..., None]
        return np.linalg.norm(c - p[:, None, :], axis=2).min(1)

    pts: list[tuple[float, float]] = []
    cells: dict[tuple[int, int], list[int]] = {}
    drawn = 0
    while len(pts) < count:
        if drawn > 400 * count + 20000:
            raise _err(
                source,
                f"{field}.count",
                count,
                f"fewer agents: only {len(pts)} could be placed {min_d} m apart and {wall_d} m from the edges of the spawn polygon",
            )
        cand = rng.uniform(lo, hi, size=(1024, 2))
        drawn += len(cand)
        cand = cand[points_in_ring(ring, cand)]
        for hr in hole_rings:  # outside every hole and wall_d from its edges
            if len(cand):
                cand = cand[~points_in_ring(hr, cand) & (edge_dist(hr, cand) >= wall_d)]
        if wall_d > 0 and len(cand):
            cand = cand[edge_dist(ring, cand) >= wall_d]
        for p in cand:
            cx, cy = int(np.floor(p[0] / min_d)), int(np.floor(p[1] / min_d))
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for j in cells.get((cx + dx, cy + dy), ()):
                        if (pts[j][0] - p[0]) ** 2 + (pts[j][1] - p[1]) ** 2 < min_d * min_d:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                cells.setdefault((cx, cy), []).append(len(pts))
                pts.append((float(p[0]), float(p[1])))
                if len(pts) == count:
                    break
    return np.asarray(pts).reshape(-1, 2)


# ---------------------------------------------------------------------- loading
def _line_of(text: Optional[str], loc: tuple) -> Optional[int]:
    """Best-effort line number of a field in TOML text: the first line that
    assigns the last key of ``loc`` after the table that holds it."""
    if not text:
        return None
    keys = [k for k in loc if isinstance(k, str)]
    if not keys:
        return None
    lines = text.splitlines()
    start = 0
    for k in keys[:-1]:
        pat = re.compile(r"^\s*\[{1,2}\s*([\w.]*\.)?" + re.escape(k) + r"\s*\]{1,2}")
        for i in range(start, len(lines)):
            if pat.match(lines[i]):
                start = i
                break
    pat = re.compile(r"^\s*" + re.escape(keys[-1]) + r"\s*=")
    for i in range(start, len(lines)):
        if pat.match(lines[i]):
            return i + 1
    pat = re.compile(r"^\s*\[{1,2}\s*([\w.]*\.)?" + re.escape(keys[-1]) + r"\s*\]{1,2}")
    for i in range(len(lines)):
        if pat.match(lines[i]):
            return i + 1
    return None


def _err(source, field, value, expected, line=None) -> ScenarioError:
    where = f"{source}" if source else "<scenario>"
    if line:
        where += f", line {line}"
    msg = f"{where}: field '{field}' = {value!r} is invalid: expected {expected}."
    return ScenarioError(msg, file=str(source) if source else None, field=field, value=value, expected=expected, line=line)


def _model_at(loc: tuple, root=None):
    """The pydantic model class under ``root`` (default: the scenario) that holds
    the field at ``loc`` (for suggestions)."""
    model = root or Scenario
    for k in loc[:-1]:
        if isinstance(k, int):
            continue
        f = model.model_fields.get(k)
        if f is None:
            return None
        ann = f.annotation
        args = getattr(ann, "__args__", ())
        cand = [ann, *args]
        nxt = None
        for c in cand:
            if isinstance(c, type) and issubclass(c, BaseModel):
                nxt = c
            for a in getattr(c, "__args__", ()):
                if isinstance(a, type) and issubclass(a, BaseModel):
                    nxt = a
        if nxt is None:
            return None
        model = nxt
    return model


def validation_error(e: ValidationError, source, text, root=None) -> ScenarioError:
    """The first error of pydantic's ``e`` as a :class:`ScenarioError` naming the
    file ``source``, the line in ``text``, the field, the value and what is
    valid (with a close-match suggestion for unknown keys of the model ``root``,
    default the scenario)."""
    first = e.errors()[0]
    loc = tuple(first["loc"])
    field = ".".join(f"[{k}]" if isinstance(k, int) else str(k) for k in loc).replace(".[", "[") or "(top level)"
    value = first.get("input")
    line = _line_of(text, loc)
    kind = first["type"]
    if kind == "extra_forbidden":
        model = _model_at(loc, root)
        names = list(model.model_fields) if model else []
        close = difflib.get_close_matches(str(loc[-1]), names, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        expected = f"one of the known keys ({', '.join(names)}){hint}" if names else "a known key"
        err = _err(source, field, "unknown key", expected, line)
        err.args = (f"{source or '<scenario>'}{', line ' + str(line) if line else ''}: unknown key '{field}'{hint} Valid keys here: {', '.join(names)}.",)
        return err
    if kind == "missing":
        err = _err(source, field, None, "a value (this field is required)", line)
        err.args = (f"{source or '<scenario>'}: required field '{field}' is missing.",)
        return err
    if isinstance(value, dict):
        value = "{...}"
    return _err(source, field, value, first["msg"].removeprefix("Value error, ").removeprefix("Input should be "), line)


def apply_override(data: dict, assignment: str, source=None) -> None:
    """Apply ``key.path[0].name=value`` (value in TOML syntax, or a bare string) to ``data``."""
    key, sep, raw = assignment.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set {assignment!r}: expected key=value, e.g. agents[0].count=100", file=str(source) if source else None)
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    parts = [p for p in re.split(r"\.|(\[\d+\])", key.strip()) if p]
    node = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        m = re.fullmatch(r"\[(\d+)\]", part)
        if m:
            k = int(m.group(1))
            if not isinstance(node, list) or k >= len(node):
                raise ScenarioError(f"--set {assignment!r}: '{key}' has no element [{k}]", file=str(source) if source else None, field=key)
            if last:
                node[k] = value
            else:
                node = node[k]
        else:
            if not isinstance(node, dict):
                raise ScenarioError(f"--set {assignment!r}: '{part}' is not a table in '{key}'", file=str(source) if source else None, field=key)
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})


def load_scenario(src: Union[str, Path, dict], overrides: Optional[list[str]] = None) -> Scenario:
    """Read and validate a scenario from a TOML path or a dict, after applying
    ``overrides`` (``key=value`` strings, as ``floodcrowd run --set``); raise
    :class:`ScenarioError` naming the file, field, value and what is valid."""
    if isinstance(src, dict):
        return _validate(src, overrides, None, None)
    source = Path(src)
    return loads_scenario(read_toml_text(source), overrides, source)


def loads_scenario(text: str, overrides: Optional[list[str]] = None, source: Optional[Union[str, Path]] = None) -> Scenario:
    """As :func:`load_scenario`, from the TOML ``text`` of the file ``source``
    (named in messages; files the scenario names by relative path, such as a
    heightfield, are looked up beside it). ``source`` itself is not read: a
    sweep ships the text to workers that may not see the file."""
    source = Path(source) if source is not None else None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{source or 'scenario'}: not valid TOML: {e}.", file=str(source) if source else None) from None
    return _validate(data, overrides, source, text)


def _validate(data: dict, overrides: Optional[list[str]], source: Optional[Path], text: Optional[str]) -> Scenario:
    if overrides:
        import copy

        data = copy.deepcopy(data)
        for o in overrides:
            apply_override(data, o, source)
    w = data.get("water") if isinstance(data, dict) else None
    if isinstance(w, dict) and w.get("model") in ("swe", "file") and "spacing" not in w:
        # the particle spacing is not used by a flood on a grid
        data = {**data, "water": {**w, "spacing": 0.1}}
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as e:
        raise validation_error(e, source, text) from None
    sc._source = source.resolve() if source else None
    if sc.gis is not None:
        _apply_gis(sc)
    check_geometry(sc, text)
    return sc


def _apply_gis(sc: Scenario) -> None:
    """Add the ``[gis]`` layers' buildings and safe zones to the scenario
    (buildings stand on the ground at their lowest corner)."""
    from floodcrowd._floodcrowd import ground_heights
    from floodcrowd.gis import read_polygons

    g = sc.gis
    base = sc._source.parent if sc._source else Path.cwd()
    hf = sc.heightfield()

    def ground(ring) -> float:
        if hf is None:
            return float(sc.domain.min[2])
        h = np.asarray(hf["heights"], dtype=np.float32).reshape(hf["ny"], hf["nx"])
        return float(ground_heights((float(hf["origin"][0]), float(hf["origin"][1])), float(hf["cell"]), h, np.asarray(ring, dtype=float)).min())

    import shapely
    from shapely.geometry import Polygon, box

    dom = box(sc.domain.min[0], sc.domain.min[1], sc.domain.max[0], sc.domain.max[1])

    def number(v) -> Optional[float]:
        try:
            x = float(v)
        except (TypeError, ValueError):
            return None
        return x if np.isfinite(x) else None

    try:
        if g.buildings:
            # footprints that touch or overlap (terraced houses) become one building, as
            # tall as its tallest part; what lies outside the domain is cut off
            parts = []
            for ring, attrs in read_polygons(base / g.buildings, g.buildings_layer, [g.height_field], g.crs, g.origin, f"gis.buildings = '{g.buildings}'"):
                h = number(attrs.get(g.height_field))
                parts.append((Polygon(ring), h if h is not None and h > 0 else g.building_height))
            merged = shapely.union_all([p for p, _ in parts]).intersection(dom) if parts else None
            for m in getattr(merged, "geoms", [merged]) if merged is not None and not merged.is_empty else []:
                if m.geom_type != "Polygon" or m.area <= 0:
                    continue
                height = max(h for p, h in parts if p.intersects(m))
                ring = [(float(x), float(y)) for x, y in np.asarray(m.exterior.coords)[:-1, :2]]
                z0 = ground(ring)
                sc.buildings.append(BuildingSpec(polygon=ring, z_min=z0 - 1.0, z_max=z0 + height))
        if g.safe_zones:
            layer = read_polygons(
                base / g.safe_zones, g.safe_zones_layer, [g.capacity_field, g.name_field], g.crs, g.origin, f"gis.safe_zones = '{g.safe_zones}'"
            )
            for k, (ring, attrs) in enumerate(layer):
                cap, name = number(attrs.get(g.capacity_field)), attrs.get(g.name_field)
                if cap is not None and cap < 1:
                    raise ValueError(
                        f"gis.safe_zones = '{g.safe_zones}': feature {k} has {g.capacity_field} = {cap}; a capacity ≥ 1 person (leave it empty for no limit)"
                    )
                zone = Polygon(ring).intersection(dom)
                if zone.is_empty or zone.geom_type != "Polygon":
                    raise ValueError(f"gis.safe_zones = '{g.safe_zones}': feature {k} lies outside the domain (or is cut in pieces by its edge)")
                ring = [(float(x), float(y)) for x, y in np.asarray(zone.exterior.coords)[:-1, :2]]
                sc.safe_zones.append(
                    SafeZoneSpec(polygon=ring, capacity=int(cap) if cap is not None else 1_000_000, name=str(name) if name else f"shelter {k}")
                )
        if g.spawns:
            bad = {"spawn", "count", "positions"} & set(g.group)
            if bad:
                raise ValueError(f"gis.group: '{sorted(bad)[0]}' comes from each feature of gis.spawns = '{g.spawns}', not from gis.group")
            layer = read_polygons(base / g.spawns, g.spawns_layer, [g.people_field], g.crs, g.origin, f"gis.spawns = '{g.spawns}'")
            for k, (ring, attrs) in enumerate(layer):
                people = number(attrs.get(g.people_field))
                if people is None or people < 1 or people != int(people):
                    raise ValueError(f"gis.spawns = '{g.spawns}': feature {k} has {g.people_field} = {attrs.get(g.people_field)}; a whole number ≥ 1 of people")
                area = Polygon(ring).intersection(dom)
                if area.is_empty or area.geom_type != "Polygon":
                    raise ValueError(f"gis.spawns = '{g.spawns}': feature {k} lies outside the domain (or is cut in pieces by its edge)")
                spawn = [(float(x), float(y)) for x, y in np.asarray(area.exterior.coords)[:-1, :2]]
                try:
                    sc.agents.append(AgentGroup.model_validate({**g.group, "spawn": spawn, "count": int(people)}))
                except ValidationError as e:
                    first = e.errors()[0]
                    where = ".".join(str(x) for x in first["loc"])
                    raise ValueError(f"gis.group.{where}: {first['msg']} (got {first.get('input')!r})") from None
    except ValueError as e:
        raise ScenarioError(f"{sc._source or '<scenario>'}: {e}", file=str(sc._source) if sc._source else None) from None


def _check_flood_file(sc: Scenario, text: Optional[str]) -> None:
    """``[water] model = "file"``: a [file] table, no water of its own, a file
    that reads and overlaps the domain."""
    from floodcrowd.flood_file import FloodFileError, file_info

    src = sc._source
    if sc.file is None:
        raise _err(src, "file", None, 'a [file] table with sww = "….sww" or [[file.frames]] (the flood of water.model = "file")')
    _refuse_sources(sc, text, ("blocks", "emitters", "sinks", "inlets", "outlets"), 'none with water.model = "file": all the water comes from the file')
    if sc.file.cell is None and sc.terrain.kind == "flat":
        raise _err(src, "file.cell", None, "a cell edge > 0 [m] for the people's flood grid: flat ground has no raster to take it from")
    try:
        info = file_info(sc)
    except FloodFileError as e:
        key = e.field.split(".")[1].split("[")[0] if "." in e.field else "file"
        raise _err(src, e.field, e.value, f"a readable flood file: {e}", _line_of(text, ("file", key))) from None
    x0, y0, x1, y1 = info.extent
    d0, d1 = sc.domain.min, sc.domain.max
    if x1 <= d0[0] or x0 >= d1[0] or y1 <= d0[1] or y0 >= d1[1]:
        raise _err(
            src,
            "file.sww" if sc.file.sww else "file.frames",
            f"extent x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f} m",
            f"a flood over the domain x {d0[0]}..{d1[0]}, y {d0[1]}..{d1[1]} m (check [gis] origin and the file's CRS)",
        )
    sc._flood_info = info


def _refuse_sources(sc: Scenario, text: Optional[str], names: tuple, expected: str) -> None:
    """The first of the ``[water]`` lists ``names`` that is not empty, as an error (``expected``: why none)."""
    for name in names:
        if getattr(sc.water, name):
            raise _err(sc._source, f"water.{name}", f"{len(getattr(sc.water, name))} given", expected, _line_of(text, ("water", name)))


# --------------------------------------------------------------------- geometry
def check_geometry(sc: Scenario, text: Optional[str] = None) -> None:
    """Sanity checks that need the whole scenario (each a clear error)."""
    src = sc._source
    model = sc.water.model if sc.water is not None else "sph"
    if sc.domain.periodic:
        w = sc.water
        wet = w is not None and (w.model != "sph" or w.blocks or w.emitters or w.inlets)
        if wet or sc.terrain.kind != "flat":
            raise _err(
                src,
                "domain.periodic",
                list(sc.domain.periodic),
                "periodic sides only in a crowd-only scenario on flat ground (no water, no terrain)",
                _line_of(text, ("domain", "periodic")),
            )
    if sc.swe is not None and model != "swe":
        raise _err(src, "water.model", model, '"swe" with a [swe] table (a shallow-water flood), or no [swe] table', _line_of(text, ("swe",)))
    if sc.file is not None and model != "file":
        raise _err(src, "water.model", model, '"file" with a [file] table (a flood read from a file), or no [file] table', _line_of(text, ("file",)))
    if model == "file":
        _check_flood_file(sc, text)
    if model == "swe":
        _refuse_sources(
            sc,
            text,
            ("emitters", "sinks", "inlets", "outlets"),
            'none with water.model = "swe": the shallow-water flood enters and leaves through the [swe] sides (inflow, level, outflow) and the rain',
        )
        # an open side of the flood on a face the domain closes: the water would leave where people meet a wall
        # (accepted and run without a word before, issue 31)
        if sc.swe is not None:
            for side, face in (("west", "x-"), ("east", "x+"), ("south", "y-"), ("north", "y+")):
                kind = getattr(sc.swe, side).kind
                if kind != "wall" and face in sc.domain.closed:
                    raise _err(
                        src,
                        f"swe.{side}.kind",
                        kind,
                        f"'wall' on the face {face} that domain.closed lists, or take {face!r} out of domain.closed "
                        f"(an open side of the flood is an open face of the domain)",
                        _line_of(text, ("swe", side)),
                    )
    lo, hi = np.array(sc.domain.min), np.array(sc.domain.max)
    for i, b in enumerate(sc.buildings):
        from floodcrowd._geometry import ring_problem

        p = ring_problem(b.polygon)
        if p:
            raise _err(src, f"buildings[{i}].polygon", [list(v) for v in b.polygon], f"a simple polygon ({p})", _line_of(text, ("buildings", "polygon")))
        if b.z_max <= b.z_min:
            raise _err(src, f"buildings[{i}].z_max", b.z_max, f"a height above z_min = {b.z_min}")
    water = sc.water_or_default
    for i, bl in enumerate(water.blocks):
        a, c = np.array(bl.min), np.array(bl.max)
        if not (c > a).all():
            raise _err(src, f"water.blocks[{i}].max", list(bl.max), f"a corner above min {list(bl.min)} on every axis")
        if not ((np.minimum(c, hi) - np.maximum(a, lo)) > 0).all():
            raise _err(src, f"water.blocks[{i}]", f"min {list(bl.min)} max {list(bl.max)}", f"a box overlapping the domain {list(lo)}..{list(hi)}")
    for i, e in enumerate(water.emitters):
        c = np.array(e.center)
        if not ((c >= lo) & (c <= hi)).all():
            raise _err(
                src,
                f"water.emitters[{i}].center",
                list(e.center),
                f"a point inside the domain {list(lo)}..{list(hi)}",
                _line_of(text, ("water", "emitters", "center")),
            )
        if np.linalg.norm(e.direction) == 0:
            raise _err(src, f"water.emitters[{i}].direction", list(e.direction), "a non-zero vector")
        if e.width < water.spacing or e.height < water.spacing:
            raise _err(src, f"water.emitters[{i}].width", e.width, f"a patch at least one spacing ({water.spacing} m) wide and high")
    for i, s in enumerate(water.sinks):
        if not (np.array(s.max) > np.array(s.min)).all():
            raise _err(src, f"water.sinks[{i}].max", list(s.max), f"a corner above min {list(s.min)}")
    # memory estimate before anything is allocated (the core's own estimate)
    from floodcrowd._floodcrowd import estimated_memory

    d = water.spacing
    n, need = estimated_memory([(tuple(b.min), tuple(b.max)) for b in water.blocks], d)
    avail = _available_memory()
    if avail and need > 0.8 * avail:
        raise _err(
            src,
            "water.spacing",
            d,
            f"a coarser spacing: about {n:.3g} particles would need {need / 2**30:.1f} GiB, more than the {avail / 2**30:.1f} GiB available",
            _line_of(text, ("water", "spacing")),
        )
    if sc.terrain.kind == "heightfield":
        sc.heightfield()  # raises a ScenarioError on a missing or unreadable file
    from floodcrowd._geometry import ring_problem

    for i, g in enumerate(sc.agents):
        if g.spawn is not None:
            p = ring_problem(g.spawn)
            if p:
                raise _err(src, f"agents[{i}].spawn", [list(v) for v in g.spawn], f"a simple polygon ({p})", _line_of(text, ("agents", "spawn")))
    for i, z in enumerate(sc.safe_zones):
        p = ring_problem(z.polygon)
        if p:
            raise _err(src, f"safe_zones[{i}].polygon", [list(v) for v in z.polygon], f"a simple polygon ({p})", _line_of(text, ("safe_zones", "polygon")))
        zz = np.asarray(z.polygon, dtype=float)
        if (zz < lo[:2]).any() or (zz > hi[:2]).any():
            raise _err(
                src,
                f"safe_zones[{i}].polygon",
                [list(v) for v in z.polygon],
                f"a polygon inside the domain's footprint x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]} [m]",
                _line_of(text, ("safe_zones", "polygon")),
            )
    if sc.agents and sc.buildings:
        from floodcrowd._floodcrowd import points_in_ring

        feet = [np.asarray(b.polygon, dtype=float) for b in sc.buildings]
        for gi, g in enumerate(sc.agents):
            # a spawn area may reach into buildings (its people start between them)
            pts = g.positions if g.positions is not None else []
            for k, q in enumerate(pts):
                for bi, foot in enumerate(feet):
                    if points_in_ring(foot, np.asarray([q], dtype=float))[0]:
                        what = f"agents[{gi}].positions[{k}]" if g.positions is not None else f"agents[{gi}].spawn[{k}]"
                        raise _err(
                            src,
                            what,
                            list(q),
                            f"a point outside every building (it lies inside buildings[{bi}])",
                            _line_of(text, ("agents", "positions" if g.positions is not None else "spawn")),
                        )
    if sc.navigation is not None:
        p = ring_problem(sc.navigation.outer)
        if p:
            raise _err(src, "navigation.outer", [list(v) for v in sc.navigation.outer], f"a simple polygon ({p})", _line_of(text, ("navigation", "outer")))
    h = sc.hazard
    if h.divergence_low >= h.divergence_high:
        raise _err(
            src,
            "hazard.divergence_low",
            h.divergence_low,
            f"a value below hazard.divergence_high = {h.divergence_high} [1/s] (the window DivergenceL < ∇·v < DivergenceH)",
            _line_of(text, ("hazard", "divergence_low")),
        )
    _check_places(sc, text)


def _check_places(sc: Scenario, text: Optional[str]) -> None:
    """Every place a scenario names lies where people can be: navigation holes
    inside the outer ring; spawn areas, positions and goals inside the walkable
    area (the navigation area, or the domain's footprint, minus the buildings);
    safe zones on walkable ground and reachable on foot from the agents; known
    zones that exist. Geometry by shapely (SPEC §S5: the walkable area is the
    navigation mesh's domain)."""
    import shapely
    from shapely.geometry import Point, Polygon, box

    src = sc._source
    lo, hi = sc.domain.min, sc.domain.max
    if sc.navigation is not None:
        outer = Polygon(sc.navigation.outer)
        area = outer
        for i, hole in enumerate(sc.navigation.holes):
            hp = Polygon(hole) if len(hole) >= 3 else None
            if hp is None or not hp.is_valid or not outer.contains(hp):
                raise _err(
                    src,
                    f"navigation.holes[{i}]",
                    [list(v) for v in hole],
                    "a simple polygon of at least 3 points inside navigation.outer",
                    _line_of(text, ("navigation", "holes")),
                )
            area = area.difference(hp)
    else:
        area = box(lo[0], lo[1], hi[0], hi[1])
    blds = [Polygon(b.polygon) for b in sc.buildings]
    walk = area.difference(shapely.union_all(blds)) if blds else area
    parts = list(getattr(walk, "geoms", [walk]))

    def where(q) -> Optional[str]:
        """Why the point q is not walkable, or None."""
        pt = Point(q)
        for bi, bp in enumerate(blds):
            if bp.contains(pt):
                return f"it lies inside buildings[{bi}]"
        if not (lo[0] <= q[0] <= hi[0] and lo[1] <= q[1] <= hi[1]):
            return f"it lies outside the domain's footprint x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]} [m]"
        if walk.distance(pt) > 1e-9:
            return "it lies outside the navigation area"
        return None

    starts = []  # (group, the walkable part its people start in)
    for gi, g in enumerate(sc.agents):
        if g.spawn is not None:
            sp = Polygon(g.spawn)
            for k, q in enumerate(g.spawn):
                if not (lo[0] <= q[0] <= hi[0] and lo[1] <= q[1] <= hi[1]):
                    raise _err(
                        src,
                        f"agents[{gi}].spawn[{k}]",
                        list(q),
                        f"a point inside the domain's footprint x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]} [m]",
                        _line_of(text, ("agents", "spawn")),
                    )
            if sp.intersection(walk).area < 1e-6 * max(sp.area, 1e-12):
                raise _err(
                    src,
                    f"agents[{gi}].spawn",
                    [list(v) for v in g.spawn],
                    "a polygon that overlaps the walkable area (it lies inside buildings or navigation holes)",
                    _line_of(text, ("agents", "spawn")),
                )
            starts += [(gi, j) for j, pp in enumerate(parts) if pp.intersection(sp).area > 0]
        else:
            for k, q in enumerate(g.positions or []):
                why = where(q)
                if why:
                    raise _err(src, f"agents[{gi}].positions[{k}]", list(q), f"a point on the walkable area ({why})", _line_of(text, ("agents", "positions")))
                starts += [(gi, j) for j, pp in enumerate(parts) if pp.distance(Point(q)) <= 1e-9]
        goals = [("goal", g.goal)] if g.goal is not None else []
        if g.goal_line is not None:
            goals += [(f"goal_line[{k}]", q) for k, q in enumerate(g.goal_line)]
        goals += [(f"exits[{k}]", q) for k, q in enumerate(g.exits or [])]
        for name, q in goals:
            why = where(q)
            if why:
                raise _err(src, f"agents[{gi}].{name}", list(q), f"a point on the walkable area ({why})", _line_of(text, ("agents", name.split("[")[0])))
        for k, z in enumerate(g.known_zones):
            if not 0 <= z < len(sc.safe_zones):
                raise _err(
                    src,
                    f"agents[{gi}].known_zones[{k}]",
                    z,
                    f"the index of a safe zone (0..{len(sc.safe_zones) - 1})" if sc.safe_zones else "an index of a safe zone (the scenario has none)",
                    _line_of(text, ("agents", "known_zones")),
                )
    reached = {j for _, j in starts}
    for i, z in enumerate(sc.safe_zones):
        zp = Polygon(z.polygon)
        on = [j for j, pp in enumerate(parts) if pp.intersection(zp).area > 1e-6 * zp.area]
        if not on:
            bi = next((bi for bi, bp in enumerate(blds) if bp.intersection(zp).area > 0.5 * zp.area), None)
            why = f"it lies inside buildings[{bi}]" if bi is not None else "it has no walkable ground"
            raise _err(
                src,
                f"safe_zones[{i}].polygon",
                [list(v) for v in z.polygon],
                f"a polygon with walkable ground in it ({why})",
                _line_of(text, ("safe_zones", "polygon")),
            )
        if sc.agents and not reached.intersection(on):
            raise _err(
                src,
                f"safe_zones[{i}].polygon",
                [list(v) for v in z.polygon],
                "a zone reachable on foot from the agents (the walkable ground it lies on is cut off from every agent's start "
                "by buildings or navigation holes)",
                _line_of(text, ("safe_zones", "polygon")),
            )


def _available_memory() -> Optional[float]:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def scenario_json(sc: Scenario, threads: Optional[int] = None) -> str:
    """``world_config`` as JSON text."""
    return json.dumps(sc.world_config(threads))
