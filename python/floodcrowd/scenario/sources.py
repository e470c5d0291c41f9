"""The water sources of a scenario: blocks, emitters, inlets, outlets, sinks;
the shallow-water sides; a flood read from files.
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import Field, field_validator, model_validator

from floodcrowd.scenario.base import Series, _finite, _Model
from floodcrowd.scenario.declare import _declared_model

# the source lists, declared once in the core (`sph::sources`, issue 32): the
# keys, defaults, bounds, units and docs come from there; the rules between
# fields and against the domain are the core's too (`EmitterConfig::validate`,
# `WorldConfig::validate`), run by `check_geometry` through `check_config`
BlockSpec = _declared_model("water.blocks", "BlockSpec", """``[[water.blocks]]``: a box of water at the start.""")
EmitterSpec = _declared_model(
    "water.emitters", "EmitterSpec", """``[[water.emitters]]``: an inflow patch (exactly one of ``speed`` [m/s] or ``rate`` [m³/s])."""
)
InletSpec = _declared_model(
    "water.inlets",
    "InletSpec",
    """``[[water.inlets]]``: an open-boundary inflow buffer. The box (at least one
    support radius thick along the flow) is filled up to the water level
    ``surface`` [m] with particles moving at ``velocity`` [m/s] (horizontal,
    along x or y); water leaving its downstream face is ordinary water.""",
)
OutletSpec = _declared_model(
    "water.outlets",
    "OutletSpec",
    """``[[water.outlets]]``: an open-boundary outflow buffer. Water in the box
    leaves at the horizontal ``velocity`` [m/s] (along x or y) and is removed at
    its downstream face; with the inlet's speed the level settles at the inlet's depth.""",
)
SinkSpec = _declared_model("water.sinks", "SinkSpec", """``[[water.sinks]]``: particles entering the box are removed and counted.""")
WindowSpec = _declared_model(
    "windows",
    "WindowSpec",
    """``[[windows]]``: a plan rectangle of a shallow-water flood run in 3D SPH
    (issue 35, docs/windows.md): it opens at ``open`` [s] from the flood's
    state, its sides are inlets and outlets that follow the flood, and the
    people in it are bodies in its water.""",
)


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
