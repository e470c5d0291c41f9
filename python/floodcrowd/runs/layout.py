"""Where everything of a run directory lives: the one place that names its
files (the recorder writes them, :class:`floodcrowd.runs.Run` reads them, and
the report, viewer, exports and studies go through it too).

A run directory::

    metadata.json            status, versions, seed, threads, the core's water parameters
    scenario.resolved.json   the scenario with every default filled in
    world.json               the configuration the core was given
    navmesh.json             the navigation mesh and the first paths
    summary.json             written when the run ends
    agents.parts/, events.parts/   Parquet blocks while running (agents.parquet, events.parquet after)
    water/                   particle frames (SPH): index.json, frame_NNNNN.npz
    flood/                   grid frames (shallow water, file floods): index.json, grid.npz, frame_NNNNN.npz
    windows/window_K/        the particle frames of window K of 3D SPH in the flood (issue 35): index.json, frame_NNNNN.npz, balance.npz
    hazard.npz, hazard_fields/frame_NNNNN.npz   per-cell maxima, the §S7 fields at each refresh
    checkpoint.json, checkpoint.bin, checkpoint_hazard.npz   the last checkpoint
    report/, vtk/, geotiff/  what `floodcrowd report` and `export` write by default
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


def _frame(k: int) -> str:
    return f"frame_{k:05d}.npz"


@dataclass(frozen=True)
class RunLayout:
    """The paths of one run directory ``dir``."""

    dir: Path

    def __post_init__(self):
        object.__setattr__(self, "dir", Path(self.dir))

    # files at the top
    @property
    def metadata(self) -> Path:
        return self.dir / "metadata.json"

    @property
    def resolved_scenario(self) -> Path:
        return self.dir / "scenario.resolved.json"

    @property
    def world(self) -> Path:
        return self.dir / "world.json"

    @property
    def navmesh(self) -> Path:
        return self.dir / "navmesh.json"

    @property
    def summary(self) -> Path:
        return self.dir / "summary.json"

    def table(self, name: str) -> Path:
        """``agents.parquet`` or ``events.parquet`` (a finished run)."""
        return self.dir / f"{name}.parquet"

    def parts(self, name: str) -> Path:
        """``agents.parts/`` or ``events.parts/`` (the blocks of a running run)."""
        return self.dir / f"{name}.parts"

    # frames
    @property
    def particles_dir(self) -> Path:
        return self.dir / "water"

    @property
    def flood_dir(self) -> Path:
        return self.dir / "flood"

    def frames_dir(self, grid: bool) -> Path:
        """Where the water's frames go: ``flood/`` for a grid, ``water/`` for particles."""
        return self.flood_dir if grid else self.particles_dir

    @staticmethod
    def index(frames_dir: Path) -> Path:
        return frames_dir / "index.json"

    @staticmethod
    def frame(frames_dir: Path, k: int) -> Path:
        return frames_dir / _frame(k)

    @property
    def windows_dir(self) -> Path:
        return self.dir / "windows"

    def window_dir(self, k: int) -> Path:
        """Window ``k``'s particle frames (as ``water/``'s) and its seams' ``balance.npz``."""
        return self.windows_dir / f"window_{k}"

    @property
    def flood_grid(self) -> Path:
        return self.flood_dir / "grid.npz"

    # hazard
    @property
    def hazard(self) -> Path:
        return self.dir / "hazard.npz"

    @property
    def hazard_fields_dir(self) -> Path:
        return self.dir / "hazard_fields"

    def hazard_fields(self, k: int) -> Path:
        return self.hazard_fields_dir / _frame(k)

    # checkpoint
    @property
    def checkpoint(self) -> Path:
        return self.dir / "checkpoint.json"

    @property
    def checkpoint_state(self) -> Path:
        return self.dir / "checkpoint.bin"

    @property
    def checkpoint_hazard(self) -> Path:
        return self.dir / "checkpoint_hazard.npz"

    # what the commands write by default
    @property
    def report_dir(self) -> Path:
        return self.dir / "report"

    @property
    def vtk_dir(self) -> Path:
        return self.dir / "vtk"

    @property
    def geotiff_dir(self) -> Path:
        return self.dir / "geotiff"
