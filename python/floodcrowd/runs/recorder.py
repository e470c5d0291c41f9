"""The recorder: what a run writes into its directory while it goes on
(frames, blocks, hazard fields, checkpoints) and when it ends (merged tables,
summary, status).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path
from typing import Optional

import numpy as np

import floodcrowd
from floodcrowd.errors import stop_deferred
from floodcrowd.runs.layout import RunLayout
from floodcrowd.runs.reader import Run, _read_parts
from floodcrowd.simulation import GONE, Simulation, outcome


def _git_hash() -> Optional[str]:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or None
    except Exception:
        return None


def _write_json(path: Path, obj) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2))
    os.replace(tmp, path)


class RunRecorder:
    """Writes frames and metadata of one run into a run directory."""

    def __init__(self, run_dir: Path, sim: Simulation, resume: Optional[dict] = None):
        """``resume``: the checkpoint record (``checkpoint.json``) of an earlier
        try of this run directory to go on from (see :func:`resume_run`)."""
        self.dir = Path(run_dir)
        self.paths = RunLayout(self.dir)
        self.sim = sim
        self.water = sim.water
        self.has_water = self.water.present
        from floodcrowd.quality import Audit, bounds

        # the particle audit (spray, speed, surface) has no meaning on the shallow water
        self.audit = Audit(bounds(sim.scenario, sim.config)) if self.has_water and self.water.particles else None
        self.water_dir = self.paths.frames_dir(not self.water.particles)
        self.dir.mkdir(parents=True, exist_ok=True)
        if self.has_water:
            self.water_dir.mkdir(exist_ok=True)
        self.index: list[dict] = []
        from floodcrowd.quality import WindowAudit

        wins = self.water.windows()
        self.window_index: list[list[dict]] = [[] for _ in wins]
        self.window_audit = [WindowAudit(w["min"], w["max"], w["spacing"]) for w in wins]
        self.window_cmp: list[list[dict]] = [[] for _ in wins]
        self.agent_rows: list[dict] = []  # the frames of the block being filled
        self.block_frames = int(sim.scenario.run.block_frames)
        self.blocks = 0  # blocks written to agents.parts/
        self.events_written = 0  # events written to events.parts/
        self.frames = 0  # frames written
        self.last_frame = -1
        self.checkpoint_interval = float(sim.scenario.run.checkpoint_interval)
        self.last_checkpoint = sim.time
        self.hazard: Optional[dict] = None
        self.hazard_time: Optional[float] = None  # of the last hazard fields written
        self.t_start = time.time()
        self.wall_before = 0.0  # wall time of earlier tries (a resumed run) [s]
        if resume is not None:
            self._resume(resume)
            return
        self.meta = {
            "floodcrowd_version": floodcrowd.__version__,
            "git_hash": _git_hash(),
            "scenario": sim.scenario.meta.name,
            "scenario_file": str(sim.scenario._source) if sim.scenario._source else None,
            "seed": sim.scenario.run.seed,
            "threads": sim.world.threads,
            "water_model": sim.scenario.water.model if sim.scenario.water is not None else "sph",
            # a scenario read from GIS files: where its (0, 0) is, in which CRS (the exports use it)
            "georeference": None if sim.scenario.gis is None else {"crs": sim.scenario.gis.crs, "origin": list(sim.scenario.gis.origin)},
            "solver": sim.scenario.water_or_default.solver,
            "eos": sim.scenario.water_or_default.eos,
            "water_params": json.loads(sim.world.water_params_json()),
            "support_radius_m": sim.world.support_radius,
            "particle_mass_kg": sim.world.particle_mass,
            "viscosity_pa_s": sim.world.viscosity,
            "boundary_samples": sim.world.num_boundary,
            "status": "running",
            "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        _write_json(self.paths.resolved_scenario, sim.scenario.resolved())
        _write_json(self.paths.world, sim.config)
        _write_json(self.paths.metadata, self.meta)
        nav = sim.world.navmesh()
        if nav is not None:
            v, flat, off = nav
            _write_json(
                self.paths.navmesh,
                {
                    "vertices": v.tolist(),
                    "polygons": [flat[off[i] : off[i + 1]].tolist() for i in range(len(off) - 1)],
                    "paths": [p.tolist() for p in sim.agents.paths],
                },
            )

    def frame(self, sim: Simulation, k: int) -> None:
        """Write output frame ``k``; every ``run.block_frames`` frames, the block
        of trajectories and (every ``run.checkpoint_interval`` s) a checkpoint."""
        if k <= self.last_frame:  # a resumed run's first frame is already written
            return
        with stop_deferred():  # a stop lands between frames, never inside one
            self._frame(sim, k)

    def _frame(self, sim: Simulation, k: int) -> None:
        w = sim.world
        if self.has_water:
            self._water_frame(w, k)
        if w.num_agents:
            self._agent_frame(sim, k)
        self._hazard_fields(sim, k)
        self._window_frames(k)
        self.frames += 1
        self.last_frame = k
        if (k + 1) % self.block_frames == 0:
            self._flush_block()
            if self.checkpoint_interval > 0 and sim.time - self.last_checkpoint >= self.checkpoint_interval - 1e-9:
                self._checkpoint(k)

    def _window_frames(self, k: int) -> None:
        """Each open window's particles (issue 35) as windows/window_K/frame_NNNNN.npz."""
        flood = self.water.flood() if self.window_index else None  # one copy of the flood's state for all windows
        for j in range(len(self.window_index)):
            got = self.water.window_frame(j)
            if got is None:
                continue
            arrays, entry = got
            self.window_audit[j].frame(flood, arrays["positions"], arrays["speed"].astype(np.float32))
            # the window's depth and speed against the flood's where both are valid
            inside = self.sim.world.window_inside(j)
            people = self.sim.agents.positions[inside, :2] if inside.any() else None
            cmp = self.water.window_vs_flood(j, flood, people=people)
            if cmp is not None and len(cmp["sph_depth"]):
                self.window_cmp[j].append(cmp)
            d = self.paths.window_dir(j)
            d.mkdir(parents=True, exist_ok=True)
            np.savez(RunLayout.frame(d, k), **arrays)
            self.window_index[j].append({"frame": k, **entry})
            _write_json(RunLayout.index(d), self.window_index[j])

    def _hazard_fields(self, sim: Simulation, k: int) -> None:
        """The §S7 fields of a refresh not yet written, as hazard_fields/frame_K.npz
        (the fields are copied out of the core only when a refresh is new)."""
        t = sim.world.hazard_time
        if t is None or t == self.hazard_time:
            return
        f = sim.hazard_fields()
        self.paths.hazard_fields_dir.mkdir(exist_ok=True)
        tmp = self.paths.hazard_fields(k).with_suffix(".tmp.npz")
        np.savez(tmp, **{n: np.asarray(v) for n, v in f.items()})
        os.replace(tmp, self.paths.hazard_fields(k))
        self.hazard_time = f["time"]

    def _checkpoint(self, k: int) -> None:
        """The world's state after frame ``k`` and what the recorder needs to go
        on from it: ``checkpoint.bin`` (the core's bytes) and ``checkpoint.json``
        (written last: the record that the pair is whole)."""
        data = self.sim.checkpoint()
        tmp = self.paths.checkpoint_state.with_suffix(".bin.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, self.paths.checkpoint_state)
        if self.hazard is not None:
            tmp = self.paths.checkpoint_hazard.with_suffix(".tmp.npz")
            np.savez(tmp, **self.hazard)
            os.replace(tmp, self.paths.checkpoint_hazard)
        import hashlib

        _write_json(
            self.paths.checkpoint,
            {
                "frame": k,
                "time": self.sim.time,
                "steps": self.sim.step_count,
                "bytes": len(data),
                "sha1": hashlib.sha1(data).hexdigest(),
                "frames": self.frames,
                "water_frames": len(self.index),
                "audit": self.audit.state() if self.audit is not None else None,
                "wall_s": self.wall_before + time.time() - self.t_start,
                "spin_up": self.sim.spin_up_info,
                "hazard_time": self.hazard_time,
            },
        )
        self.last_checkpoint = self.sim.time

    def _resume(self, ck: dict) -> None:
        """Take the run directory back to the checkpoint ``ck`` (frames,
        trajectories and hazard maxima after it are dropped: the resumed run
        writes them again) and mark it running."""
        k = int(ck["frame"])
        self.meta = json.loads(self.paths.metadata.read_text())
        self.meta.setdefault("resumed", []).append({"at_time_s": ck["time"], "at_frame": k, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
        self.meta["status"] = "running"
        self.wall_before = float(ck["wall_s"])
        self.frames, self.last_frame, self.last_checkpoint = int(ck["frames"]), k, float(ck["time"])
        for f in self.paths.hazard_fields_dir.glob("frame_*.npz"):
            if int(f.stem.split("_")[1]) > k:
                f.unlink()
        self.hazard_time = ck.get("hazard_time")
        if self.has_water:
            self.index = [e for e in json.loads((RunLayout.index(self.water_dir)).read_text()) if e["frame"] <= k]
            for f in self.water_dir.glob("frame_*.npz"):
                if int(f.stem.split("_")[1]) > k:
                    f.unlink()
            _write_json(RunLayout.index(self.water_dir), self.index)
            if self.audit is not None:
                self.audit.set_state(ck["audit"])
        # a window's water is not in the checkpoint: it opens again from the
        # flood at the resumed time (docs/windows.md); its frames up to k stay
        for j in range(len(self.window_index)):
            d = self.paths.window_dir(j)
            if RunLayout.index(d).exists():
                self.window_index[j] = [e for e in json.loads(RunLayout.index(d).read_text()) if e["frame"] <= k]
                for f in d.glob("frame_*.npz"):
                    if int(f.stem.split("_")[1]) > k:
                        f.unlink()
        if (self.paths.checkpoint_hazard).exists():
            with np.load(self.paths.checkpoint_hazard) as z:
                self.hazard = {n: z[n] for n in z.files}
                self.hazard["cell"] = float(self.hazard["cell"])
            self._write_hazard()
        if self.sim.world.num_agents:
            run = Run(self.dir)
            df = run.agents()
            for name in ("agents", "events"):
                shutil.rmtree(self.paths.parts(name), ignore_errors=True)
                self.paths.parts(name).mkdir()
            for f in (self.paths.table("agents"), self.paths.table("events"), self.paths.summary):
                f.unlink(missing_ok=True)
            if df is not None and len(df):
                df[df["frame"] <= k].to_parquet(self.paths.parts("agents") / "part-00000.parquet", index=False)
            ev = self.sim.agents.events()
            ev.to_parquet(self.paths.parts("events") / "part-00000.parquet", index=False)
            self.events_written, self.blocks = len(ev), 1
        (self.paths.summary).unlink(missing_ok=True)
        self.sim.spin_up_info = ck.get("spin_up")
        _write_json(self.paths.metadata, self.meta)

    def _water_frame(self, w, k: int) -> None:
        """One frame of the water (water/ or flood/, see the module docs)."""
        grid = self.water.grid()
        if grid is not None and not self.paths.flood_grid.exists():
            np.savez_compressed(self.paths.flood_grid, **grid)
        arrays, entry = self.water.frame(float(self.sim.scenario.agent_model.wet_depth))
        if self.water.particles:
            np.savez(RunLayout.frame(self.water_dir, k), **arrays)
        else:
            tmp = RunLayout.frame(self.water_dir, k).with_suffix(".tmp.npz")
            np.savez_compressed(tmp, **arrays)
            os.replace(tmp, RunLayout.frame(self.water_dir, k))
        self.index.append({"frame": k, **entry})
        if self.audit is not None:
            self.audit.frame(w)
        _write_json(RunLayout.index(self.water_dir), self.index)
        self._hazard(w)

    def _hazard(self, w) -> None:
        """Fold one frame into the per-cell maxima of depth, speed and HR (the
        core's flood map: the agents' depth definition, the scenario's land use)."""
        if self.hazard is None:
            dom = self.sim.scenario.domain
            cell = self.water.map_cell(float(self.sim.scenario.water_or_default.spacing))
            m = w.flood_map(cell)
            z = np.zeros(m["depth"].shape)
            self.hazard = {"origin": np.array(dom.min[:2]), "cell": cell, "max_depth": z.copy(), "max_speed": z.copy(), "max_hr": z.copy()}
        else:
            m = w.flood_map(self.hazard["cell"])
        hz = self.hazard
        np.maximum(hz["max_depth"], m["depth"], out=hz["max_depth"])
        np.maximum(hz["max_speed"], m["speed"], out=hz["max_speed"])
        np.maximum(hz["max_hr"], m["hr"], out=hz["max_hr"])

    def _agent_frame(self, sim: Simulation, k: int) -> None:
        a = sim.agents
        p, v, st = a.positions, a.velocities, a.state_codes
        alive = ~np.isin(st, GONE)  # exited and carried-away agents leave the trajectory
        n = int(alive.sum())
        self.agent_rows.append(
            {
                "id": np.arange(len(a), dtype=np.int64)[alive],
                "frame": np.full(n, k, dtype=np.int64),
                "time": np.full(n, sim.time),
                "x": p[alive, 0],
                "y": p[alive, 1],
                "z": p[alive, 2],
                "vx": v[alive, 0],
                "vy": v[alive, 1],
                "state": st[alive],
                "depth": a.depth[alive],
                "flow_speed": a.flow_speed[alive],
                "hazard": a.hazard[alive],
            }
        )

    def _agent_table(self, rows: list[dict]):
        import pandas as pd

        from floodcrowd.simulation import STATES

        df = pd.DataFrame({k: np.concatenate([r[k] for r in rows]) for k in rows[0]})
        df["state"] = pd.Categorical.from_codes(df["state"].astype(int), categories=list(STATES))
        return df

    def _flush_block(self) -> None:
        """Write the buffered frames (and the events since the last block) as one
        block: each file written whole, then renamed into place."""
        if not self.agent_rows:
            return
        for table in ("agents", "events"):
            self.paths.parts(table).mkdir(exist_ok=True)
        name = f"part-{self.blocks:05d}.parquet"
        ev = self.sim.agents.events(self.events_written)
        tmp = self.paths.parts("events") / (name + ".tmp")
        ev.to_parquet(tmp, index=False)
        os.replace(tmp, self.paths.parts("events") / name)
        tmp = self.paths.parts("agents") / (name + ".tmp")
        self._agent_table(self.agent_rows).to_parquet(tmp, index=False)
        os.replace(tmp, self.paths.parts("agents") / name)
        self.events_written += len(ev)
        self.blocks += 1
        self.agent_rows = []
        if self.hazard is not None:  # the maxima so far, for a run killed before its end
            self._write_hazard()

    def _write_hazard(self) -> None:
        tmp = self.paths.hazard.with_suffix(".tmp.npz")
        np.savez(tmp, **self.hazard)
        os.replace(tmp, self.paths.hazard)

    def _write_agents(self) -> dict:
        """Merge the blocks into agents.parquet and events.parquet (atomically)
        and drop the parts."""
        from floodcrowd.simulation import STATES

        w = self.sim.world
        if not w.num_agents:
            return {}
        self._flush_block()
        parts = self.paths.parts("agents")
        if parts.is_dir():
            tmp = self.paths.table("agents").with_suffix(".parquet.tmp")
            _read_parts(parts).to_parquet(tmp, index=False)
            os.replace(tmp, self.paths.table("agents"))
        tmp = self.paths.table("events").with_suffix(".parquet.tmp")  # every event, from the core (also those after the last block)
        self.sim.agents.events().to_parquet(tmp, index=False)
        os.replace(tmp, self.paths.table("events"))
        for table in ("agents", "events"):
            shutil.rmtree(self.paths.parts(table), ignore_errors=True)
        o = outcome(self.sim)
        return {**o, "by_state": {s: o[s] for s in STATES}, "events": int(w.num_events)}

    def finish(self, status: str, error: Optional[str] = None) -> dict:
        """Write the summary and the final status; returns the summary."""
        w = self.sim.world
        if self.hazard is not None:
            self._write_hazard()
        wall = self.wall_before + time.time() - self.t_start
        summary = {
            "status": status,
            "simulated_time_s": w.time,
            "steps": w.step_count,
            "wall_time_s": wall,
            "steps_per_s": w.step_count / wall if wall > 0 else None,
            "stage_timings_s": w.timers(),
            "particles": w.num_particles,
            "frames": self.frames,
            "water_budget": w.budget(),
            "agents": self._write_agents(),
        }
        if self.audit is not None:
            summary["water_quality"] = self.audit.summary()
        if self.sim.spin_up_info:
            summary["spin_up"] = self.sim.spin_up_info
        warned = self.sim.scenario.warning_summary()
        if warned is not None:
            summary["warnings"] = warned
        zones = self.sim.scenario.safe_zones
        if any(z.building is not None for z in zones):
            # the buildings people shelter in (issue 33): which failed, when and why
            summary["buildings"] = [
                {"zone": k, "name": z.name, "failed_at_s": f[0] if f else None, "cause": f[1] if f else None}
                for k, (z, f) in enumerate(zip(zones, w.safe_zone_failures()))
                if z.building is not None
            ]
        if self.window_index:
            summary["windows"] = []
            causes = self.sim.agents.events()["cause"] if w.num_agents else []
            for j in range(len(self.window_index)):
                ws = self.water.window_summary(j)
                ws["crossings"] = int(sum(f"window {j}:" in c for c in causes))
                ws["water_quality"] = self.window_audit[j].summary()
                ws["vs_flood"] = _vs_flood(self.window_cmp[j])
                summary["windows"].append(ws)
                if ws["opened_at_s"] is not None:
                    self.paths.window_dir(j).mkdir(parents=True, exist_ok=True)
                    np.savez(self.paths.window_dir(j) / "balance.npz", **w.window_balance(j))
        solver = solver_summary(w.solver_stats())
        if solver is not None:
            summary["solver"] = solver
            if "water_quality" in summary:  # the audit says when the solver did not converge
                summary["water_quality"]["dfsph_capped_steps_share"] = solver["capped_steps_share"]
        if error:
            summary["error"] = error
        _write_json(self.paths.summary, summary)
        self.meta.update(
            spin_up=self.sim.spin_up_info,
            status=status,
            finished=time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            wall_time_s=wall,
            stage_timings_s=w.timers(),
            error=error,
        )
        _write_json(self.paths.metadata, self.meta)
        return summary


def _vs_flood(frames: list[dict]) -> Optional[dict]:
    """A window's depth and speed against the flood's over its frames
    (``WaterView.window_vs_flood``): the cells compared, and the median and
    mean of the relative differences (window − flood) / flood."""
    if not frames:
        return None
    cat = {k: np.concatenate([f[k] for f in frames]).astype(float) for k in frames[0]}
    rd = (cat["sph_depth"] - cat["swe_depth"]) / cat["swe_depth"]
    fast = cat["swe_speed"] > 0.05
    rs = (cat["sph_speed"][fast] - cat["swe_speed"][fast]) / cat["swe_speed"][fast]
    return {
        "cells": int(len(rd)),
        "cell_m": 1.0,
        "depth_rel_diff_median": float(np.median(rd)),
        "depth_rel_diff_mean_abs": float(np.mean(np.abs(rd))),
        "speed_rel_diff_median": float(np.median(rs)) if len(rs) else None,
        "speed_rel_diff_mean_abs": float(np.mean(np.abs(rs))) if len(rs) else None,
    }


def solver_summary(stats: dict) -> Optional[dict]:
    """The DFSPH solves over the run (issue 31), or None without any: mean and
    largest iterations, the share of steps whose divergence or density solve
    stopped at ``water.max_iterations`` with its error above the tolerance
    (``capped_steps_share``), and the largest mean compression a density solve
    ended with (``density_error_max``, relative to ρ0)."""
    n = stats["solves"]
    if not n:
        return None
    return {
        "solves": n,
        "divergence_iterations_mean": stats["divergence_iterations_total"] / n,
        "density_iterations_mean": stats["density_iterations_total"] / n,
        "divergence_iterations_max": stats["divergence_iterations_max"],
        "density_iterations_max": stats["density_iterations_max"],
        "capped_steps": stats["capped_steps"],
        "capped_steps_share": stats["capped_steps"] / n,
        "density_error_max": float(stats["density_error_max"]),
    }


def run_to_dir(sim: Simulation, run_dir: Path, progress: bool = True, until: Optional[float] = None) -> dict:
    """Run ``sim`` to its duration, recording into ``run_dir``. Ctrl-C or an
    error keeps what was written and marks the run ``interrupted``/``failed``."""
    return _record(RunRecorder(run_dir, sim), sim, progress, until)


def _record(rec: RunRecorder, sim: Simulation, progress: bool, until: Optional[float]) -> dict:
    try:
        sim.run(until=until, progress=progress, on_frame=rec.frame)
    except KeyboardInterrupt:
        rec.finish("interrupted")
        raise
    except Exception as e:
        rec.finish("failed", error=str(e))
        raise
    return rec.finish("complete")
