"""The Python face of a running scene: build it from a scenario, step it, run it
to a time with a progress bar, read the water as numpy arrays."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Union

import numpy as np

from floodcrowd._floodcrowd import World
from floodcrowd.scenario import Scenario, load_scenario


class WaterView:
    """Bulk, read-only views of the water (one native call per array).

    Arrays are in the core's storage order (sorted by grid cell, changing every
    step); ``ids`` gives each row's stable particle id."""

    def __init__(self, world: World):
        self._w = world

    @property
    def positions(self) -> np.ndarray:
        """Positions [m], ``[(N, 3) f32]``."""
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


@dataclass
class Progress:
    """What a progress callback is told after each chunk of steps."""

    time: float
    duration: float
    steps: int
    steps_per_s: float
    particles: int


class Simulation:
    """A scene built from a scenario.

    >>> sim = Simulation.from_scenario("scenarios/dam_break.toml")
    >>> sim.run(until=0.1, progress=False)
    >>> sim.water.positions.shape
    """

    def __init__(self, scenario: Scenario, threads: Optional[int] = None):
        self.scenario = scenario
        self.config = scenario.world_config(threads)
        self.world = World(json.dumps(self.config))
        self.water = WaterView(self.world)

    @classmethod
    def from_scenario(cls, src: Union[str, Path, dict, Scenario], threads: Optional[int] = None) -> "Simulation":
        """From a TOML path, a dict, or a loaded :class:`Scenario`."""
        sc = src if isinstance(src, Scenario) else load_scenario(src)
        return cls(sc, threads)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.world.time

    @property
    def step_count(self) -> int:
        return self.world.step_count

    def step(self, max_dt: Optional[float] = None) -> float:
        """One step; returns its length [s]."""
        return self.world.step(max_dt)

    def run(
        self,
        until: Optional[float] = None,
        *,
        progress: bool = True,
        on_frame: Optional[Callable[["Simulation", int], None]] = None,
        output_rate: Optional[float] = None,
        chunk_steps: int = 20,
        on_progress: Optional[Callable[[Progress], None]] = None,
    ) -> None:
        """Run to ``until`` [s] (default: the scenario's duration).

        ``on_frame(sim, k)`` is called at t = 0 and every ``1 / output_rate`` s
        (default: the scenario's rate); the step is shortened to land on each
        frame time. Native stepping happens in chunks of ``chunk_steps`` with the
        GIL released, so Ctrl-C interrupts between chunks (KeyboardInterrupt)."""
        until = self.scenario.run.duration if until is None else until
        rate = output_rate or self.scenario.run.output_rate
        period = 1.0 / rate
        k = int(round(self.time / period))
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=round(until, 6), unit="sim s", bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]")
            bar.update(round(self.time, 6))
        if on_frame and abs(self.time - k * period) < 1e-9:
            on_frame(self, k)
        t0 = time.perf_counter()
        s0 = self.step_count
        try:
            while self.time < until - 1e-9:
                target = min((k + 1) * period, until)
                while self.time < target - 1e-9:
                    before = self.time
                    self.world.advance_to(target, chunk_steps)
                    wall = time.perf_counter() - t0
                    sps = (self.step_count - s0) / wall if wall > 0 else 0.0
                    if bar is not None:
                        bar.update(self.time - before)
                        bar.set_postfix_str(f"{sps:.0f} steps/s, {self.world.num_particles} particles")
                    if on_progress:
                        on_progress(Progress(self.time, until, self.step_count, sps, self.world.num_particles))
                if abs(self.time - (k + 1) * period) < 1e-9:
                    k += 1
                    if on_frame:
                        on_frame(self, k)
        finally:
            if bar is not None:
                bar.close()

    def budget(self) -> dict:
        """Water budget: initial, emitted, removed_by_sink, removed_open, present."""
        return self.world.budget()

    def timers(self) -> dict:
        """Wall seconds spent in each stage of the step."""
        return self.world.timers()
