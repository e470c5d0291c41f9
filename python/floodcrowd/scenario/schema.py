"""The scenario file format: the root ``Scenario`` model and its tables (run,
domain, terrain, buildings, GIS, navigation), resolved into the JSON
configuration the core builds a world from.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal, Optional

import numpy as np
from pydantic import Field, field_validator, model_validator

from floodcrowd import terrain as _terrain
from floodcrowd.errors import ScenarioError
from floodcrowd.scenario.base import FACES, Vec2, Vec3, _finite, _Model
from floodcrowd.scenario.declared import AgentModelSpec, HazardSpec, SweSpec, WaterSpec
from floodcrowd.scenario.files import safe_name
from floodcrowd.scenario.locate import _err, core_error
from floodcrowd.scenario.people import _BODY, AgentGroup, BuildingType, ControlSpec, Dist, SafeZoneSpec, StairsSpec
from floodcrowd.scenario.refuges import RefugesSpec
from floodcrowd.scenario.sources import FileSpec, WindowSpec, _SweSources, _WaterSources
from floodcrowd.scenario.spawn import _households, _spawn
from floodcrowd.scenario.warning import NEVER, WarningsSpec, departures, door_to_door_times, warned_times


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
    """``[[buildings]]``: a footprint polygon [m] extruded from z_min to z_max [m];
    ``levels`` and ``type`` are read by ``[refuges]`` (issue 33)."""

    polygon: list[Vec2] = Field(min_length=3)
    z_min: float = 0.0
    z_max: float
    levels: Optional[int] = Field(default=None, ge=1, description="storeys (default: its height above the ground over [refuges] floor_height)")
    type: Optional[BuildingType] = Field(default=None, description="how it fails in a flood (default: [refuges] type)")

    _fin = field_validator("polygon")(lambda cls, v: _finite(v))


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
    levels_field: Optional[str] = Field(default=None, description="attribute with each building's storeys (default: none, from its height)")
    type_field: Optional[str] = Field(default=None, description="attribute with each building's type, 'masonry', 'light' or 'never' (default: none)")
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
    warnings: Optional[WarningsSpec] = Field(default=None, description="warnings that spread (sirens, broadcast) and compliance (issue 33)")
    refuges: Optional[RefugesSpec] = Field(default=None, description="multi-storey buildings as refuges (vertical evacuation, issue 33)")
    windows: list[WindowSpec] = Field(default=[], description="windows of 3D SPH inside a shallow-water flood (issue 35)")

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
    _text: Optional[str] = None
    # what check_geometry read of a [file] flood (floodcrowd.flood_file.FileInfo), for `floodcrowd check`
    _flood_info: Optional[object] = None
    # each agent's warning time [s] and whether it acts on it, when [warnings] is given (filled by expand_agents)
    _warned: Optional[tuple] = None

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
            raise core_error(e, self._source, self._text) from None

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

    def sources_config(self) -> dict:
        """The part of :meth:`world_config` that the water's sources are
        checked against (the domain, the water's parameters and its source
        lists), made without reading the terrain or placing the people."""
        w = self.water_or_default
        # the declared keys as they are (the core's WaterParams reads the same flat table)
        water = {k: (list(v) if isinstance(v, tuple) else v) for k, v in w.model_dump(exclude=set(_WaterSources.model_fields)).items()}
        return {
            "domain": {
                "bounds": {"min": list(self.domain.min), "max": list(self.domain.max)},
                "closed": list(self.domain.closed),
                "periodic": ["x" in self.domain.periodic, "y" in self.domain.periodic],
            },
            "water": water,
            "blocks": [b.model_dump(mode="json") for b in w.blocks],
            "emitters": [e.model_dump(mode="json") for e in w.emitters],
            "sinks": [s.model_dump(mode="json") for s in w.sinks],
            "inlets": [x.model_dump(mode="json") for x in w.inlets],
            "outlets": [x.model_dump(mode="json") for x in w.outlets],
        }

    def world_config(self, threads: Optional[int] = None) -> dict:
        """The resolved configuration for the core (``floodcrowd._floodcrowd.World``)."""
        sources = self.sources_config()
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
            **sources,
            "terrain": self.heightfield(),
            "buildings": [{"polygon": [list(p) for p in b.polygon], "z_min": b.z_min, "z_max": b.z_max} for b in self.buildings],
            "threads": self.run.threads if threads is None else threads,
            "agents": self.expand_agents(),
            "agent_model": self.agent_model.model_dump(mode="json"),
            "navigation": None
            if self.navigation is None
            else {"outer": [list(p) for p in self.navigation.outer], "holes": [[list(p) for p in h] for h in self.navigation.holes]},
            "seed": self.run.seed,
            "safe_zones": [z.core() for z in self.safe_zones],
            "hazard": self.hazard.model_dump(mode="json"),
            "stairs": [st.model_dump(mode="json") for st in self.stairs],
            "swe": swe,
            "windows": [w.model_dump(mode="json") for w in self.windows],
        }

    def expand_agents(self) -> list[dict]:
        """Every agent of every group, with its sampled body (seeded by
        ``run.seed`` and the group's index, so adding a group leaves the others unchanged)."""
        out = []
        next_household = 0
        all_warned: list[np.ndarray] = []
        all_acts: list[np.ndarray] = []
        drawn = [self._draw_group(gi, g) for gi, g in enumerate(self.agents)]
        # door-to-door teams visit the households of all groups in one order (issue 33)
        doors = self._door_times(drawn) if self.warnings is not None and self.warnings.door_to_door else None
        for gi, (g, (pos, body, goals, delay, house)) in enumerate(zip(self.agents, drawn)):
            n = len(pos)
            if self.warnings is None:
                leave = g.warning_time + delay
                for m in house:
                    leave[m] = g.warning_time + delay[m].max()
            else:
                # their own stream: a scenario without [warnings] draws what it drew before
                wrng = np.random.default_rng([self.run.seed, gi, 33])
                own = g.warning_time if "warning_time" in g.model_fields_set else None
                warned = warned_times(self.warnings, pos, own, wrng)
                if doors is not None:
                    for m, t_door in zip(house, doors[gi]):
                        warned[m] = np.minimum(warned[m], t_door)
                leave, acts = departures(self.warnings, warned, delay, house, wrng)
                all_warned.append(warned)
                all_acts.append(acts)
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
                        **({} if g.refuge == "fallback" else {"refuge": g.refuge}),
                    }
                )
        if self.warnings is not None:
            self._warned = (np.concatenate(all_warned) if all_warned else np.zeros(0), np.concatenate(all_acts) if all_acts else np.zeros(0, bool))
        return out

    def _draw_group(self, gi: int, g: AgentGroup) -> tuple:
        """Group ``gi``'s people: positions ``[(n, 2)]`` [m], body values, goals,
        pre-movement delays [s] and households (lists of indices), drawn from
        its own stream (``run.seed``, ``gi``) in this order, so that a later
        draw leaves the earlier ones as they were."""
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
        return pos, body, goals, delay, house

    def _door_times(self, drawn: list) -> list[list[float]]:
        """When the door-to-door teams reach each household of each group [s]
        (``warning.door_to_door_times``), on the walkable area the world's
        people walk on (``sim/build.rs`` :: ``build_agents``): ``[navigation]``
        as given, else the domain less the buildings."""
        from floodcrowd._floodcrowd import NavMesh

        arr = lambda ring: np.asarray(ring, dtype=float)  # noqa: E731
        if self.navigation is not None:
            mesh = NavMesh.from_polygons(arr(self.navigation.outer), [arr(h) for h in self.navigation.holes])
        else:
            d = self.domain
            outer = [(d.min[0], d.min[1]), (d.max[0], d.min[1]), (d.max[0], d.max[1]), (d.min[0], d.max[1])]
            mesh = NavMesh.from_area(arr(outer), [arr(b.polygon) for b in self.buildings])
        homes = np.array([pos[m].mean(axis=0) for pos, _, _, _, house in drawn for m in house]).reshape(-1, 2)
        times = door_to_door_times(self.warnings.door_to_door, homes, mesh)
        out, k = [], 0
        for _, _, _, _, house in drawn:
            out.append(list(times[k : k + len(house)]))
            k += len(house)
        return out

    def warning_summary(self, times: Optional[list[float]] = None) -> Optional[dict]:
        """What the warnings did (``[warnings]`` only, after the agents were
        expanded): people warned and acting, and the share warned at each of
        ``times`` [s] (default 101 times over the run)."""
        if self._warned is None:
            return None
        warned, acts = self._warned
        n = max(len(warned), 1)
        ts = times if times is not None else list(np.linspace(0.0, self.run.duration, 101))
        return {
            "agents": len(warned),
            "warned": int((warned < NEVER).sum()),
            "acting": int(acts.sum()),
            "warned_share_at": [[float(t), float((warned <= t).sum() / n)] for t in ts],
        }

    def resolved(self) -> dict:
        """The scenario with every default filled in (written to the run
        directory); the ``[gis]`` layers' buildings and zones are in
        ``buildings`` and ``safe_zones`` already, so ``gis`` is left out (read
        again, it would add them twice)."""
        return self.model_dump(mode="json", exclude={"gis"})
