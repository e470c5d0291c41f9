"""``floodcrowd export RUN --vtk``: ParaView files of a run (SPEC §S9).

Writes ``RUN/vtk/`` (or ``-o DIR``):

- ``water_NNNNN.vtu``: water particles of frame N as vertex cells, with point
  data ``speed`` [m/s] and ``id``;
- ``agents_NNNNN.vtu``: agents at frame N (those still in the world) with
  ``state`` (0 walking … 5 exited, 6 carried_away, 7 casualty, see ``floodcrowd.simulation.STATES``),
  ``velocity`` [m/s], ``depth`` [m], ``flow_speed`` [m/s], ``hazard``, ``id`` and
  the body it ran with, ``radius`` [m] and ``height`` [m] (from ``world.json``);
- ``flood_NNNNN.vtu`` (a shallow-water or file-flood run, issue 34 item 5):
  the wet cells of frame N as quads on the water surface (each node at the
  mean surface of the wet cells round it), with cell data ``depth`` [m],
  ``velocity`` (u, v, 0) [m/s], ``speed`` [m/s] and ``hazard_rating``
  (FD2320 HR, the scenario's land use) — the grid's own cell averages, not
  interpolated;
- ``terrain.vtu``: the ground as quads (or the domain floor when flat);
- ``water.pvd``, ``flood.pvd``, ``agents.pvd``: the time series, for
  ParaView's File → Open (``water.pvd`` only where the run has particles).

The SPH water is written as its particles: the viewer draws its surface in
screen space (``viewer/src/fluid.ts``), so no surface mesh is built at record
time to be written here.

VTK XML UnstructuredGrid, binary arrays inline (base64, UInt32 size header):
readable by ParaView and by ``meshio``.
"""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Optional

import numpy as np

from floodcrowd.runs import Run, load_run

_VTK_TYPES = {
    np.dtype(np.float32): "Float32",
    np.dtype(np.float64): "Float64",
    np.dtype(np.int32): "Int32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.uint8): "UInt8",
    np.dtype(np.uint32): "UInt32",
}


def _b64(a: np.ndarray) -> str:
    raw = np.ascontiguousarray(a).tobytes()
    return base64.b64encode(np.uint32(len(raw)).tobytes() + raw).decode()


def _array(name: str, a: np.ndarray, ncomp: int = 1) -> str:
    a = np.asarray(a)
    if a.dtype == np.float16:
        a = a.astype(np.float32)
    t = _VTK_TYPES[a.dtype]
    return f'<DataArray type="{t}" Name="{name}" NumberOfComponents="{ncomp}" format="binary">{_b64(a)}</DataArray>'


def write_vtu(
    path: Path,
    points: np.ndarray,
    cells: Optional[np.ndarray] = None,
    cell_type: int = 1,
    point_data: Optional[dict] = None,
    cell_data: Optional[dict] = None,
) -> Path:
    """An UnstructuredGrid: ``points [(N, 3)]``; ``cells [(M, k)]`` vertex indices of
    VTK type ``cell_type`` (default one vertex per point); arrays per point and
    per cell (``(N,)`` or ``(N, c)``)."""
    pts = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if cells is None:
        cells = np.arange(len(pts), dtype=np.int64).reshape(-1, 1)
    cells = np.asarray(cells, dtype=np.int64)
    k = cells.shape[1] if cells.size else 1
    offsets = np.arange(1, len(cells) + 1, dtype=np.int64) * k
    types = np.full(len(cells), cell_type, dtype=np.uint8)
    pd = "".join(_array(n, v, v.shape[1] if np.ndim(v) == 2 else 1) for n, v in (point_data or {}).items())
    cd = "".join(_array(n, v, v.shape[1] if np.ndim(v) == 2 else 1) for n, v in (cell_data or {}).items())
    xml = (
        '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">'
        f'<UnstructuredGrid><Piece NumberOfPoints="{len(pts)}" NumberOfCells="{len(cells)}">'
        f"<PointData>{pd}</PointData><CellData>{cd}</CellData>"
        f"<Points>{_array('Points', pts, 3)}</Points>"
        f"<Cells>{_array('connectivity', cells.ravel())}{_array('offsets', offsets)}{_array('types', types)}</Cells>"
        "</Piece></UnstructuredGrid></VTKFile>\n"
    )
    Path(path).write_text(xml)
    return Path(path)


def write_pvd(path: Path, entries: list[tuple[float, str]]) -> Path:
    """A ParaView collection: (time [s], file name relative to the .pvd)."""
    ds = "".join(f'<DataSet timestep="{t:.6g}" group="" part="0" file="{f}"/>' for t, f in entries)
    Path(path).write_text(f'<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1"><Collection>{ds}</Collection></VTKFile>\n')
    return Path(path)


def _terrain_mesh(run: Run):
    from floodcrowd.report import _terrain

    t = _terrain(run)
    dom = run.scenario["domain"]
    if t is None:
        x0, x1, y0, y1 = dom["min"][0], dom["max"][0], dom["min"][1], dom["max"][1]
        h = np.full((2, 2), dom["min"][2])
    else:
        (x0, x1, y0, y1), h = t
    ny, nx = h.shape
    xs, ys = np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)
    X, Y = np.meshgrid(xs, ys)
    pts = np.column_stack([X.ravel(), Y.ravel(), h.ravel()])
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
    a = (j * nx + i).ravel()
    quads = np.column_stack([a, a + 1, a + nx + 1, a + nx])
    return pts, quads, h.ravel()


def _flood_surface(grid: dict, depth: np.ndarray, wet_depth: float):
    """The wet cells of a flood frame as quads: nodes [(ny+1)(nx+1), 3] [m] at
    the mean water surface of the wet cells round each (the bed's mean where
    none is wet), the quads' node indices [(M, 4)] and the wet mask [(ny, nx)]."""
    bed = np.asarray(grid["bed"], dtype=np.float64)
    ny, nx = bed.shape
    (ox, oy), cell = np.asarray(grid["origin"], dtype=float), float(grid["cell"])
    wet = (np.asarray(depth) >= wet_depth) & ~np.asarray(grid["blocked"], dtype=bool)

    def round_nodes(a):
        """Sum of ``a`` [(ny, nx)] over the up to four cells round each node [(ny+1, nx+1)]."""
        p = np.pad(a, 1)
        return p[:-1, :-1] + p[1:, :-1] + p[:-1, 1:] + p[1:, 1:]

    n_wet = round_nodes(wet.astype(float))
    surface = round_nodes(np.where(wet, bed + depth, 0.0))
    ground = round_nodes(bed) / round_nodes(np.ones_like(bed))
    z = np.where(n_wet > 0, surface / np.maximum(n_wet, 1.0), ground)
    X, Y = np.meshgrid(ox + cell * np.arange(nx + 1), oy + cell * np.arange(ny + 1))
    nodes = np.column_stack([X.ravel(), Y.ravel(), z.ravel()])
    j, i = np.nonzero(wet)
    a = j * (nx + 1) + i
    quads = np.column_stack([a, a + 1, a + nx + 2, a + nx + 1])
    return nodes, quads, wet


def _export_flood(run: Run, grid: dict, out: Path) -> list[tuple[float, str]]:
    """``flood_NNNNN.vtu`` for each frame of a grid run (module docs)."""
    from floodcrowd._floodcrowd import hazard_ratings

    am = run.scenario["agent_model"]
    wet_depth, land = float(am["wet_depth"]), am["land_use"]
    entries = []
    for k, (t, depth, u, v) in enumerate(run.flood_frames()):
        depth = np.asarray(depth, dtype=np.float64)
        nodes, quads, wet = _flood_surface(grid, depth, wet_depth)
        d, uu, vv = depth[wet], u[wet].astype(np.float64), v[wet].astype(np.float64)
        speed = np.hypot(uu, vv)
        name = f"flood_{k:05d}.vtu"
        write_vtu(
            out / name,
            nodes,
            quads,
            cell_type=9,
            cell_data={
                "depth": d.astype(np.float32),
                "velocity": np.column_stack([uu, vv, np.zeros_like(uu)]).astype(np.float32),
                "speed": speed.astype(np.float32),
                "hazard_rating": np.asarray(hazard_ratings(d, speed, land), dtype=np.float32),
            },
        )
        entries.append((t, name))
    return entries


def export_vtk(run_dir, out: Optional[Path] = None) -> Path:
    """Write the ParaView files of a run (module docs); returns the output
    directory, in which the ``.pvd`` files written are the run's time series."""
    run = load_run(run_dir)
    out = Path(out) if out else run.paths.vtk_dir
    out.mkdir(parents=True, exist_ok=True)
    pts, quads, z = _terrain_mesh(run)
    write_vtu(out / "terrain.vtu", pts, quads, cell_type=9, point_data={"height": z.astype(np.float32)})
    water = []
    for k, (t, p, speed, ids) in enumerate(run.water_frames()):
        name = f"water_{k:05d}.vtu"
        write_vtu(out / name, p, point_data={"speed": speed.astype(np.float32), "id": ids.astype(np.uint32)})
        water.append((t, name))
    if water:
        write_pvd(out / "water.pvd", water)
    grid = run.flood_grid()
    flood = _export_flood(run, grid, out) if grid is not None else []
    if flood:
        write_pvd(out / "flood.pvd", flood)
    traj = run.agents()
    bodies = run.bodies()
    if traj is not None and len(traj):
        agents = []
        for f, d in traj.groupby("frame", sort=True):
            name = f"agents_{int(f):05d}.vtu"
            vel = np.column_stack([d["vx"], d["vy"], np.zeros(len(d))]).astype(np.float32)
            write_vtu(
                out / name,
                d[["x", "y", "z"]].to_numpy(),
                point_data={
                    "state": d["state"].cat.codes.to_numpy().astype(np.int32) if hasattr(d["state"], "cat") else d["state"].to_numpy().astype(np.int32),
                    "velocity": vel,
                    "depth": d["depth"].to_numpy().astype(np.float32),
                    "flow_speed": d["flow_speed"].to_numpy().astype(np.float32),
                    "hazard": d["hazard"].to_numpy().astype(np.float32),
                    "id": d["id"].to_numpy().astype(np.int32),
                    **(
                        {}
                        if bodies is None
                        else {
                            "radius": bodies["radius"].to_numpy()[d["id"].to_numpy()].astype(np.float32),
                            "height": bodies["height"].to_numpy()[d["id"].to_numpy()].astype(np.float32),
                        }
                    ),
                },
            )
            agents.append((float(d["time"].iloc[0]), name))
        write_pvd(out / "agents.pvd", agents)
    return out
