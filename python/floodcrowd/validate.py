"""Validation of the water against published data.

``dam_break``: the Martin & Moyce (1952) collapse of a water column (n² = 2),
run with ``scenarios/dam_break.toml`` and compared on the surge front.

How the front is measured: at each sample time the front is the largest x of
a water particle that has at least ``k`` (default 4) other particles within the
support radius h, i.e. the leading edge of the connected water, not of isolated
spray. It is reported as Z = x / a (x from the wall behind the column) against
T = t √(2 g / a), the paper's variables; the RMS error is taken over the
table's own T values (our curve interpolated there).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Optional

import numpy as np

from floodcrowd.scenario import load_scenario
from floodcrowd.simulation import Simulation

G = 9.81


def martin_moyce_table() -> tuple[np.ndarray, np.ndarray]:
    """(T, Z) of Martin & Moyce 1952, Table 2 (n² = 2), shipped in ``floodcrowd/data``."""
    text = resources.files("floodcrowd").joinpath("data/martin_moyce_1952_front_n2.csv").read_text()
    rows = [r for r in csv.reader(line for line in text.splitlines() if line and not line.startswith("#"))]
    data = np.array([[float(a), float(b)] for a, b in rows[1:]])
    return data[:, 0], data[:, 1]


def front_position(pos: np.ndarray, h: float, k: int = 4) -> float:
    """Largest x [m] of a particle with at least ``k`` neighbours within ``h``."""
    x = pos[:, 0]
    order = np.argsort(-x)
    xmax = x[order[0]]
    near = pos[x > xmax - 6 * h]
    for i in order:
        if x[i] < xmax - 5 * h:
            break
        d2 = ((near - pos[i]) ** 2).sum(axis=1)
        if (d2 < h * h).sum() - 1 >= k:
            return float(x[i])
    # everything near the tip is spray: fall back to the 99.5th percentile
    return float(np.percentile(x, 99.5))


@dataclass
class DamBreakResult:
    a: float
    T: np.ndarray
    Z: np.ndarray
    table_T: np.ndarray
    table_Z: np.ndarray
    rms: float
    particles: int
    spacing: float
    wall_s: float
    steps: int

    def plot(self, path: Path) -> Path:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4.2))
        ax.plot(self.table_T, self.table_Z, "ko", label="Martin & Moyce 1952 (n² = 2)")
        ax.plot(self.T, self.Z, "-", color="tab:blue", label=f"floodcrowd, d = {self.spacing * 1000:.1f} mm, {self.particles} particles")
        ax.set_xlabel("T = t √(2g/a)")
        ax.set_ylabel("Z = x / a")
        ax.set_title(f"Dam-break surge front: RMS error in Z = {self.rms:.3f}")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


def dam_break(scenario: Optional[Path] = None, spacing: Optional[float] = None, k: int = 4,
              samples_per_unit_T: int = 20, progress: bool = False, threads: Optional[int] = None) -> DamBreakResult:
    """Run the dam break and compare its front with Martin & Moyce."""
    import time

    path = Path(scenario) if scenario else Path(__file__).resolve().parents[2] / "scenarios" / "dam_break.toml"
    sc = load_scenario(path)
    if spacing is not None:
        sc.water.spacing = spacing
    block = sc.water.blocks[0]
    a = block.max[0] - block.min[0]
    table_T, table_Z = martin_moyce_table()
    t_scale = math.sqrt(2 * G / a)
    t_end = table_T[-1] / t_scale
    sim = Simulation(sc, threads)
    h = sim.world.support_radius
    n = int(math.ceil(table_T[-1] * samples_per_unit_T))
    Ts, Zs = [0.0], [front_position(sim.water.positions, h, k) / a]
    t0 = time.perf_counter()
    for i in range(1, n + 1):
        t = t_end * i / n
        sim.world.advance_to(t)
        Ts.append(t * t_scale)
        Zs.append(front_position(sim.water.positions, h, k) / a)
    wall = time.perf_counter() - t0
    T, Z = np.array(Ts), np.array(Zs)
    # the initial front is the column's face: start the comparison from the measured Z(0)
    rms = float(np.sqrt(np.mean((np.interp(table_T, T, Z) - table_Z) ** 2)))
    return DamBreakResult(a, T, Z, table_T, table_Z, rms, sim.world.num_particles, sc.water.spacing, wall, sim.step_count)
