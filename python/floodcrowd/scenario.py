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
import tomllib
from pathlib import Path
from typing import Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from floodcrowd import terrain as _terrain
from floodcrowd.errors import ScenarioError

Vec3 = tuple[float, float, float]
Vec2 = tuple[float, float]
FACES = ("x-", "x+", "y-", "y+", "z-", "z+")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=False)


def _finite(v):
    if isinstance(v, (int, float)) and not math.isfinite(v):
        raise ValueError("must be a finite number (got NaN or infinity)")
    if isinstance(v, (tuple, list)):
        for x in v:
            _finite(x)
    return v


class Meta(_Model):
    """``[meta]``: what the scenario is."""

    name: str = "scenario"
    description: str = ""


class RunSettings(_Model):
    """``[run]``: how long, how often to record, seed, threads."""

    duration: float = Field(gt=0, description="simulated time [s]")
    output_rate: float = Field(default=25.0, gt=0, description="frames per simulated second [1/s]")
    seed: int = Field(default=0, ge=0)
    threads: int = Field(default=0, ge=0, description="worker threads; 0 = one per core")


class DomainSpec(_Model):
    """``[domain]``: the simulation box [m] and which faces are walls."""

    min: Vec3
    max: Vec3
    closed: list[Literal["x-", "x+", "y-", "y+", "z-", "z+"]] = list(FACES)

    _fin = field_validator("min", "max")(lambda cls, v: _finite(v))

    @model_validator(mode="after")
    def _extent(self):
        if not all(b > a for a, b in zip(self.min, self.max)):
            raise ValueError(f"max {list(self.max)} must exceed min {list(self.min)} on every axis")
        return self


class TerrainSpec(_Model):
    """``[terrain]``: ``flat`` (the domain floor), ``heightfield`` (a file) or
    ``channel`` (procedural straight channel along x)."""

    kind: Literal["flat", "heightfield", "channel"] = "flat"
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

    @model_validator(mode="after")
    def _needs(self):
        need = {"heightfield": ["file", "cell"], "channel": ["bed_width", "bank_height", "bank_slope_width", "cell"]}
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

    _fin = field_validator("min", "max", "velocity")(lambda cls, v: _finite(v))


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


class SinkSpec(_Model):
    """``[[water.sinks]]``: particles entering the box are removed and counted."""

    min: Vec3
    max: Vec3


class WaterSpec(_Model):
    """``[water]``: the SPH solver (SPEC §S3); names and units as in the core."""

    solver: Literal["paper", "wcsph"] = "wcsph"
    eos: Literal["ideal_gas", "tait"] = "ideal_gas"
    spacing: float = Field(gt=0, description="particle spacing d [m]")
    support_factor: float = Field(default=2.0, ge=1.2, le=4.0)
    rest_density: float = Field(default=1000.0, gt=0)
    stiffness: float = Field(default=1000.0, gt=0, description="k of p = k(ρ−ρ0) [m²/s²]")
    sound_speed: float = Field(default=30.0, gt=0, description="Tait c [m/s]")
    viscosity: Optional[float] = Field(default=None, ge=0, description="μ [Pa·s]")
    viscosity_alpha: float = Field(default=0.025, ge=0)
    boundary_viscosity: float = Field(default=0.0, ge=0)
    clamp_negative_pressure: bool = True
    gravity: Vec3 = (0.0, 0.0, -9.81)
    time_step: Union[Literal["adaptive"], float] = "adaptive"
    cfl: float = Field(default=0.4, gt=0, le=1)
    max_dt: float = Field(default=0.01, gt=0)
    boundary_spacing_factor: float = Field(default=0.7, ge=0.25, le=1.0)
    max_speed: Optional[float] = Field(default=None, gt=0)
    mass: Literal["lattice", "rho0_d3"] = "lattice"
    blocks: list[BlockSpec] = []
    emitters: list[EmitterSpec] = []
    sinks: list[SinkSpec] = []

    _fin = field_validator(
        "spacing", "stiffness", "sound_speed", "viscosity", "gravity", "cfl", "max_dt", "rest_density"
    )(lambda cls, v: _finite(v))

    @field_validator("time_step")
    @classmethod
    def _ts(cls, v):
        if isinstance(v, float) and not (math.isfinite(v) and v > 0):
            raise ValueError("must be \"adaptive\" or a positive fixed step [s]")
        return v


class Scenario(_Model):
    """A whole scenario file."""

    meta: Meta = Meta()
    run: RunSettings
    domain: DomainSpec
    terrain: TerrainSpec = TerrainSpec()
    buildings: list[BuildingSpec] = []
    water: WaterSpec

    # not part of the file: where it came from (for relative paths and messages)
    _source: Optional[Path] = None

    # ------------------------------------------------------------------ resolve
    def heightfield(self) -> Optional[dict]:
        """The terrain as the core's heightfield dict, or None for flat ground."""
        t = self.terrain
        d = self.domain
        if t.kind == "flat":
            return None
        if t.kind == "channel":
            h = _terrain.channel(
                length=d.max[0] - d.min[0],
                width=d.max[1] - d.min[1],
                bed_width=t.bed_width,
                bank_height=t.bank_height,
                bank_slope_width=t.bank_slope_width,
                cell=t.cell,
                origin=(d.min[0], d.min[1]),
                bed_z=t.bed_z,
            )
            origin = (d.min[0], d.min[1])
        else:
            base = self._source.parent if self._source else Path.cwd()
            path = (base / t.file).resolve()
            try:
                h = _terrain.load_heights(path) * t.height_scale + t.height_offset
            except FileNotFoundError:
                raise _err(self._source, "terrain.file", t.file, f"a readable heightfield file (not found: {path})")
            except Exception as e:  # unreadable or malformed: name the file and the reason
                raise _err(self._source, "terrain.file", t.file, f"a readable .npy/.csv/.png height grid ({e})")
            origin = t.origin
        ny, nx = h.shape
        return {"origin": list(origin), "cell": t.cell, "nx": nx, "ny": ny, "heights": h.astype(float).ravel().tolist()}

    def world_config(self, threads: Optional[int] = None) -> dict:
        """The resolved configuration for the core (``floodcrowd._floodcrowd.World``)."""
        w = self.water
        ts = (
            {"mode": "adaptive", "cfl": w.cfl, "max_dt": w.max_dt}
            if w.time_step == "adaptive"
            else {"mode": "fixed", "dt": float(w.time_step)}
        )
        water = {
            "solver": w.solver,
            "eos": w.eos,
            "spacing": w.spacing,
            "support_factor": w.support_factor,
            "rest_density": w.rest_density,
            "stiffness": w.stiffness,
            "sound_speed": w.sound_speed,
            "viscosity": w.viscosity,
            "viscosity_alpha": w.viscosity_alpha,
            "boundary_viscosity": w.boundary_viscosity,
            "clamp_negative_pressure": w.clamp_negative_pressure,
            "gravity": list(w.gravity),
            "time_step": ts,
            "boundary_spacing_factor": w.boundary_spacing_factor,
            "max_speed": w.max_speed,
            "mass": w.mass,
        }
        return {
            "domain": {"bounds": {"min": list(self.domain.min), "max": list(self.domain.max)}, "closed": list(self.domain.closed)},
            "terrain": self.heightfield(),
            "buildings": [{"polygon": [list(p) for p in b.polygon], "z_min": b.z_min, "z_max": b.z_max} for b in self.buildings],
            "water": water,
            "blocks": [b.model_dump(mode="json") for b in w.blocks],
            "emitters": [e.model_dump(mode="json") for e in w.emitters],
            "sinks": [s.model_dump(mode="json") for s in w.sinks],
            "threads": self.run.threads if threads is None else threads,
        }

    def resolved(self) -> dict:
        """The scenario with every default filled in (written to the run directory)."""
        return self.model_dump(mode="json")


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


def _model_at(loc: tuple):
    """The pydantic model class that holds the field at ``loc`` (for suggestions)."""
    model = Scenario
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


def _from_validation_error(e: ValidationError, source, text) -> ScenarioError:
    first = e.errors()[0]
    loc = tuple(first["loc"])
    field = ".".join(f"[{k}]" if isinstance(k, int) else str(k) for k in loc).replace(".[", "[")
    value = first.get("input")
    line = _line_of(text, loc)
    kind = first["type"]
    if kind == "extra_forbidden":
        model = _model_at(loc)
        names = list(model.model_fields) if model else []
        close = difflib.get_close_matches(str(loc[-1]), names, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        expected = f"one of the known keys ({', '.join(names)}){hint}" if names else "a known key"
        err = _err(source, field, "unknown key", expected, line)
        err.args = (f"{source or '<scenario>'}{', line ' + str(line) if line else ''}: unknown key '{field}'{hint} "
                    f"Valid keys here: {', '.join(names)}.",)
        return err
    if kind == "missing":
        err = _err(source, field, None, "a value (this field is required)", line)
        err.args = (f"{source or '<scenario>'}: required field '{field}' is missing.",)
        return err
    if isinstance(value, dict):
        value = "{...}"
    return _err(source, field, value, first["msg"].removeprefix("Value error, "), line)


def load_scenario(src: Union[str, Path, dict]) -> Scenario:
    """Read and validate a scenario from a TOML path or a dict; raise
    :class:`ScenarioError` naming the file, field, value and what is valid."""
    text = None
    source = None
    if isinstance(src, dict):
        data = src
    else:
        source = Path(src)
        try:
            text = source.read_text()
        except OSError as e:
            raise ScenarioError(f"{source}: cannot read the scenario file ({e.strerror}).", file=str(source))
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ScenarioError(f"{source}: not valid TOML: {e}.", file=str(source))
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as e:
        raise _from_validation_error(e, source, text) from None
    sc._source = source.resolve() if source else None
    check_geometry(sc, text)
    return sc


# --------------------------------------------------------------------- geometry
def check_geometry(sc: Scenario, text: Optional[str] = None) -> None:
    """Sanity checks that need the whole scenario (each a clear error)."""
    src = sc._source
    lo, hi = np.array(sc.domain.min), np.array(sc.domain.max)
    for i, b in enumerate(sc.buildings):
        from floodcrowd._geometry import ring_problem

        p = ring_problem(b.polygon)
        if p:
            raise _err(src, f"buildings[{i}].polygon", [list(v) for v in b.polygon], f"a simple polygon ({p})", _line_of(text, ("buildings", "polygon")))
        if b.z_max <= b.z_min:
            raise _err(src, f"buildings[{i}].z_max", b.z_max, f"a height above z_min = {b.z_min}")
    for i, bl in enumerate(sc.water.blocks):
        a, c = np.array(bl.min), np.array(bl.max)
        if not (c > a).all():
            raise _err(src, f"water.blocks[{i}].max", list(bl.max), f"a corner above min {list(bl.min)} on every axis")
        if not ((np.minimum(c, hi) - np.maximum(a, lo)) > 0).all():
            raise _err(src, f"water.blocks[{i}]", f"min {list(bl.min)} max {list(bl.max)}", f"a box overlapping the domain {list(lo)}..{list(hi)}")
    for i, e in enumerate(sc.water.emitters):
        c = np.array(e.center)
        if not ((c >= lo) & (c <= hi)).all():
            raise _err(src, f"water.emitters[{i}].center", list(e.center), f"a point inside the domain {list(lo)}..{list(hi)}", _line_of(text, ("water", "emitters", "center")))
        if np.linalg.norm(e.direction) == 0:
            raise _err(src, f"water.emitters[{i}].direction", list(e.direction), "a non-zero vector")
        if e.width < sc.water.spacing or e.height < sc.water.spacing:
            raise _err(src, f"water.emitters[{i}].width", e.width, f"a patch at least one spacing ({sc.water.spacing} m) wide and high")
    for i, s in enumerate(sc.water.sinks):
        if not (np.array(s.max) > np.array(s.min)).all():
            raise _err(src, f"water.sinks[{i}].max", list(s.max), f"a corner above min {list(s.min)}")
    # memory estimate before anything is allocated: ~200 B per water particle
    d = sc.water.spacing
    n = sum(float(np.prod(np.maximum(np.floor((np.array(b.max) - np.array(b.min)) / d), 0))) for b in sc.water.blocks)
    need = n * 200.0
    avail = _available_memory()
    if avail and need > 0.8 * avail:
        raise _err(
            src,
            "water.spacing",
            d,
            f"a coarser spacing: about {n:.3g} particles would need {need / 2**30:.1f} GiB, more than the "
            f"{avail / 2**30:.1f} GiB available",
            _line_of(text, ("water", "spacing")),
        )
    if sc.terrain.kind == "heightfield":
        sc.heightfield()  # raises a ScenarioError on a missing or unreadable file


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
