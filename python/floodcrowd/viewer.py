"""``floodcrowd view RUN``: serve the web viewer (``viewer_dist``, built from ``viewer/`` into the package) and a run's
data on 127.0.0.1 only, and open a browser unless ``--no-browser``.

Endpoints (all read-only, all from the run directory):

- ``/api/run``: JSON with the frames (index, time [s]), the domain, terrain
  heights, buildings, safe zones, navmesh and planned paths, agent count and
  state names;
- ``/api/water/K``: frame K's water as little-endian float32 ``(x, y, z, speed)``
  per particle [m, m/s] (a flood run: the particles of its windows of 3D SPH,
  issue 35, whose boxes are in ``/api/run`` → ``windows``);
- ``/api/agents/K``: frame K's agents as float32 ``(x, y, z, state)`` per agent
  id (NaN position for an agent not in the frame: exited);
- ``/api/flood/K``: a shallow-water run's frame K as float32 ``(depth [m],
  speed [m/s])`` per cell, row-major from the south-west (the grid, its bed
  and blocked cells, are in ``/api/run`` → ``flood``);
- ``/api/hazard/K``: the same frame's FD2320 hazard class per cell as uint8
  (0 low, 1 danger for some, 2 for most, 3 for all; 255 dry), from the
  core's rating with the scenario's land use (the planner's overlay).
"""

from __future__ import annotations

import functools
import http.server
import json
import threading
import webbrowser
from pathlib import Path
from typing import Optional

import numpy as np

from floodcrowd.runs import load_run
from floodcrowd.simulation import STATES

DIST = Path(__file__).resolve().parent / "viewer_dist"


class RunData:
    """What the viewer asks for, prepared once."""

    def __init__(self, run_dir):
        self.run = load_run(run_dir)
        r = self.run
        self.water_index = r.frame_index(grid=False)
        self.flood_index = r.frame_index(grid=True)
        # the windows of 3D SPH in a flood (issue 35): their boxes, and the frames that have their water
        self.windows = list((r.world or {}).get("windows", []))
        self.window_frames = [r.paths.window_dir(j) for j in range(len(self.windows))]
        traj = r.agents()
        self.n_agents = int(traj["id"].max()) + 1 if traj is not None and len(traj) else 0
        self.agent_frames: dict[int, np.ndarray] = {}
        times: dict[int, float] = {e["frame"]: e["time"] for e in self.water_index + self.flood_index}
        if traj is not None and len(traj):
            codes = traj["state"].cat.codes.to_numpy() if hasattr(traj["state"], "cat") else traj["state"].to_numpy()
            traj = traj.assign(code=codes)
            for f, d in traj.groupby("frame", sort=True):
                a = np.full((self.n_agents, 4), np.nan, dtype=np.float32)
                a[:, 3] = 5
                ids = d["id"].to_numpy()
                a[ids, 0], a[ids, 1], a[ids, 2], a[ids, 3] = d["x"], d["y"], d["z"], d["code"]
                self.agent_frames[int(f)] = a
                times.setdefault(int(f), float(d["time"].iloc[0]))
        self.frames = [{"k": k, "time": times[k]} for k in sorted(times)]
        nav = r.paths.navmesh
        self.nav = json.loads(nav.read_text()) if nav.exists() else None

    def info(self) -> dict:
        from floodcrowd.report import _terrain

        sc = self.run.scenario
        t = _terrain(self.run)
        terrain = None
        if t is not None:
            (x0, x1, y0, y1), h = t
            terrain = {"x0": x0, "x1": x1, "y0": y0, "y1": y1, "nx": h.shape[1], "ny": h.shape[0], "heights": h.astype(float).ravel().round(4).tolist()}
        wp = self.run.metadata.get("water_params", {})
        return {
            "name": self.run.metadata.get("scenario"),
            "status": self.run.status,
            "frames": self.frames,
            "domain": sc["domain"],
            "terrain": terrain,
            "buildings": sc.get("buildings", []),
            "safe_zones": sc.get("safe_zones", []),
            "navmesh": None if self.nav is None else {"vertices": self.nav["vertices"], "polygons": self.nav["polygons"]},
            "paths": None if self.nav is None else self.nav["paths"],
            "n_agents": self.n_agents,
            "states": list(STATES),
            "has_water": bool(self.water_index) or any(d.is_dir() for d in self.window_frames),
            "flood": self._flood_grid(),
            "spacing": self.windows[0]["spacing"] if self.windows else wp.get("spacing"),
            "windows": [{"min": w["min"], "max": w["max"], "spacing": w["spacing"]} for w in self.windows],
            "warned_share_at": (self.run.summary or {}).get("warnings", {}).get("warned_share_at"),
            **self._bodies(),
        }

    def _bodies(self) -> dict:
        """Each agent's radius [m] and height [m] as the run used them."""
        b = self.run.bodies()
        if b is None:
            return {"radius": [], "height": []}
        return {"radius": b["radius"].round(4).tolist(), "height": b["height"].round(4).tolist()}

    def _flood_grid(self) -> Optional[dict]:
        """The shallow-water grid (cell centres from origin + cell/2), or None."""
        g = self.run.flood_grid()
        if g is None:
            return None
        ny, nx = g["bed"].shape
        bed = np.where(g["blocked"], np.nan, g["bed"])
        return {
            "x0": float(g["origin"][0]),
            "y0": float(g["origin"][1]),
            "cell": float(g["cell"]),
            "nx": nx,
            "ny": ny,
            "bed": [None if not np.isfinite(v) else round(float(v), 3) for v in bed.ravel()],
            "wet_depth": float(self.run.scenario["agent_model"]["wet_depth"]),
        }

    def _flood_frame(self, k: int):
        """Frame ``k``'s depth [m] and speed [m/s] per cell, float64, or None without one."""
        f = self.run.frame_file(True, k)
        if not f.exists():
            return None
        with np.load(f) as z:
            return z["depth"].astype(np.float64).ravel(), np.hypot(z["u"].astype(np.float64), z["v"].astype(np.float64)).ravel()

    def flood(self, k: int) -> bytes:
        fr = self._flood_frame(k)
        return b"" if fr is None else np.column_stack(fr).astype("<f4").tobytes()

    def hazard(self, k: int) -> bytes:
        """Frame ``k``'s FD2320 class per cell (module docs)."""
        from floodcrowd._floodcrowd import hazard_classes, hazard_ratings

        fr = self._flood_frame(k)
        if fr is None:
            return b""
        d, s = fr
        land = self.run.scenario["agent_model"]["land_use"]  # resolved: the default is in
        wet = d >= float(self.run.scenario["agent_model"]["wet_depth"])
        code = hazard_classes(hazard_ratings(np.where(wet, d, 0.0), np.where(wet, s, 0.0), land))
        return np.where(wet, code, 255).astype(np.uint8).tobytes()

    def water(self, k: int) -> bytes:
        files = [self.run.frame_file(False, k)] + [self.run.paths.frame(d, k) for d in self.window_frames]
        parts = []
        for f in files:
            if f.exists():
                with np.load(f) as z:
                    parts.append(np.column_stack([z["positions"].astype(np.float32), z["speed"].astype(np.float32)]))
        return b"" if not parts else np.concatenate(parts).astype("<f4").tobytes()

    def agents(self, k: int) -> bytes:
        a = self.agent_frames.get(k)
        return b"" if a is None else a.astype("<f4").tobytes()


class Handler(http.server.SimpleHTTPRequestHandler):
    def __init__(self, *args, data: RunData, **kw):
        self.data = data
        super().__init__(*args, directory=str(DIST), **kw)

    def log_message(self, fmt, *args):  # quiet
        pass

    def _send(self, body: bytes, ctype: str) -> None:
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def do_GET(self):
        path = self.path.split("?")[0]
        try:
            if path == "/api/run":
                return self._send(json.dumps(self.data.info()).encode(), "application/json")
            if path.startswith("/api/water/"):
                return self._send(self.data.water(int(path.rsplit("/", 1)[1])), "application/octet-stream")
            if path.startswith("/api/flood/"):
                return self._send(self.data.flood(int(path.rsplit("/", 1)[1])), "application/octet-stream")
            if path.startswith("/api/hazard/"):
                return self._send(self.data.hazard(int(path.rsplit("/", 1)[1])), "application/octet-stream")
            if path.startswith("/api/agents/"):
                return self._send(self.data.agents(int(path.rsplit("/", 1)[1])), "application/octet-stream")
        except ValueError:
            self.send_error(400, "bad frame number")
            return
        return super().do_GET()


def serve(run_dir, port: int = 8765, open_browser: bool = True, ready: Optional[threading.Event] = None):
    """Serve until interrupted; returns the server (after ``shutdown``)."""
    if not (DIST / "index.html").exists():
        raise FileNotFoundError(f"the viewer is not built ({DIST}/index.html missing): run `make viewer`")
    data = RunData(run_dir)
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", port), functools.partial(Handler, data=data))
    url = f"http://127.0.0.1:{srv.server_address[1]}/"
    srv.url = url  # type: ignore[attr-defined]
    print(f"viewer: {url} (run {data.run.dir}; Ctrl-C to stop)", flush=True)
    if ready is not None:
        ready.server = srv  # type: ignore[attr-defined]
        ready.set()
    if open_browser:
        webbrowser.open(url)
    try:
        srv.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        srv.server_close()
    return srv
