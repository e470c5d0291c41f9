"""``floodcrowd report RUN``: figures of a run as PNGs and one self-contained
HTML page (the PNGs embedded), SPEC §S9:

- evacuated fraction against time (safe or exited);
- time-to-safety histogram;
- state timeline (how many agents are in each state at each frame);
- trajectories over the terrain map, coloured by state;
- a map of the highest hazard rating met (agents' HR, binned on a grid);
- water-depth snapshots (the water's volume per map cell, cloud-in-cell, from the frames).
"""

from __future__ import annotations

import base64
import html
import json
import os
from pathlib import Path
from typing import Optional

import numpy as np

from floodcrowd._floodcrowd import depth_map
from floodcrowd.runs import Run, load_run
from floodcrowd.simulation import STATES

STATE_COLORS = {
    "walking": "#2b8cbe",
    "wading": "#41ab5d",
    "unstable": "#fd8d3c",
    "swept": "#e31a1c",
    "safe": "#6a51a3",
    "exited": "#969696",
    "carried_away": "#67000d",
    "casualty": "#000000",
}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _terrain(run: Run):
    """(extent, heights) of the run's terrain, or None for flat ground (from the
    run directory: the grid the run used)."""
    return run.terrain()


def _base_map(ax, run: Run, colorbar: bool = True):
    dom = run.scenario["domain"]
    t = _terrain(run)
    if t is not None:
        ext, h = t
        im = ax.imshow(h, origin="lower", extent=ext, cmap="Greys", alpha=0.6)
        if colorbar:
            ax.figure.colorbar(im, ax=ax, shrink=0.7, label="ground [m]")
    for b in run.scenario.get("buildings", []):
        p = np.asarray(b["polygon"])
        ax.fill(p[:, 0], p[:, 1], color="#555555")
    for z in run.scenario.get("safe_zones", []):
        p = np.asarray(z["polygon"])
        ax.fill(p[:, 0], p[:, 1], facecolor="none", edgecolor="#6a51a3", hatch="//", lw=1.2)
    # the windows of 3D SPH in the flood (issue 35): their boxes, dashed
    world = run.world or {}
    for k, w in enumerate(world.get("windows") or []):
        (x0, y0), (x1, y1) = w["min"], w["max"]
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="#d95f02", lw=1.2, ls="--", zorder=5)
        ax.annotate(f"window {k}", (x0, y1), color="#d95f02", fontsize=7, va="bottom", zorder=5)
    nav = run.scenario.get("navigation")
    if nav:
        p = np.asarray(nav["outer"] + [nav["outer"][0]])
        ax.plot(p[:, 0], p[:, 1], color="k", lw=1)
    ax.set_xlim(dom["min"][0], dom["max"][0])
    ax.set_ylim(dom["min"][1], dom["max"][1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def make_report(run_dir, out: Optional[Path] = None) -> Path:
    """Write the PNGs and ``report.html`` into ``out`` (default ``RUN/report``); returns the HTML path."""
    run = load_run(run_dir)
    out = Path(out) if out else run.paths.report_dir
    out.mkdir(parents=True, exist_ok=True)
    plt = _plt()
    figs: list[tuple[str, Path]] = []
    traj = run.agents()
    events = run.events()
    duration = float(run.summary["simulated_time_s"]) if run.summary else float(run.scenario["run"]["duration"])

    if traj is not None and len(traj):
        n = int(traj["id"].nunique())
        # evacuated: safe, or out on their feet (one carried away by the water is not)
        arrive = events[events["to"].isin(["safe", "exited"])] if events is not None else None
        # evacuated fraction
        fig, ax = plt.subplots(figsize=(6, 3.5))
        t_arr = np.sort(arrive["time"].to_numpy()) if arrive is not None else np.array([])
        ts = np.linspace(0, duration, 400)
        ax.plot(ts, np.searchsorted(t_arr, ts, side="right") / n, color="#6a51a3", label="evacuated")
        warned = (run.summary or {}).get("warnings")
        if warned:  # [warnings]: the share warned over time, and the share acting on it
            w = np.array(warned["warned_share_at"])
            ax.plot(w[:, 0], w[:, 1], color="#e6550d", label="warned")
            ax.axhline(warned["acting"] / max(warned["agents"], 1), color="#e6550d", ls=":", lw=1, label="acting on it")
            ax.legend(fontsize=8, loc="lower right")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("share of the people" if warned else "evacuated fraction (safe or out)")
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        figs.append(("Evacuated fraction", save_figure(fig, out / "evacuated.png")))
        # time to safety
        fig, ax = plt.subplots(figsize=(6, 3.5))
        if len(t_arr):
            ax.hist(t_arr, bins=min(30, max(5, len(t_arr) // 3)), color="#6a51a3")
        ax.set_xlabel("time to safety [s]")
        ax.set_ylabel("agents")
        ax.set_title(f"{len(t_arr)} of {n} reached safety")
        figs.append(("Time to safety", save_figure(fig, out / "time_to_safety.png")))
        # state timeline
        fig, ax = plt.subplots(figsize=(6, 3.5))
        counts = traj.groupby(["time", "state"], observed=False).size().unstack(fill_value=0)
        times = counts.index.to_numpy()
        # gone agents leave the trajectory: those carried away are counted from
        # their events, the rest of the missing ones exited
        gone = n - counts.sum(axis=1).to_numpy()
        t_carried = np.sort(events.loc[events["to"] == "carried_away", "time"].to_numpy()) if events is not None else np.array([])
        carried = np.minimum(np.searchsorted(t_carried, times, side="right"), gone)
        stack = []
        for s in STATES:
            col = counts[s].to_numpy() if s in counts else np.zeros(len(times))
            if s == "exited":
                col = gone - carried
            elif s == "carried_away":
                col = carried
            stack.append(col)
        ax.stackplot(times, *stack, labels=STATES, colors=[STATE_COLORS[s] for s in STATES])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("agents")
        ax.legend(loc="upper right", fontsize=7)
        figs.append(("State timeline", save_figure(fig, out / "states.png")))
        # trajectories
        fig, ax = plt.subplots(figsize=(7, 6))
        _base_map(ax, run)
        for s in STATES:
            d = traj[traj["state"] == s]
            if len(d):
                ax.scatter(d["x"], d["y"], s=1.5, color=STATE_COLORS[s], label=s)
        ax.legend(markerscale=6, fontsize=7, loc="upper right")
        ax.set_title("Trajectories, coloured by state")
        figs.append(("Trajectories", save_figure(fig, out / "trajectories.png")))
        # highest HR met
        fig, ax = plt.subplots(figsize=(7, 6))
        _base_map(ax, run)
        cell = 1.0
        gx = np.floor(traj["x"].to_numpy() / cell).astype(int)
        gy = np.floor(traj["y"].to_numpy() / cell).astype(int)
        hz = traj["hazard"].to_numpy()
        if len(hz) and hz.max() > 0:
            keys = {}
            for a, b, h in zip(gx, gy, hz):
                if h > keys.get((a, b), -1):
                    keys[(a, b)] = h
            xs = np.array([k[0] for k in keys]) * cell + cell / 2
            ys = np.array([k[1] for k in keys]) * cell + cell / 2
            sc = ax.scatter(xs, ys, c=list(keys.values()), s=25, marker="s", cmap="inferno_r", vmin=0, vmax=max(2.5, hz.max()))
            fig.colorbar(sc, ax=ax, shrink=0.7, label="highest HR met (FD2320: >0.75 moderate, >1.25 significant, >2 extreme)")
        ax.set_title("Highest hazard rating met by agents, 1 m cells")
        figs.append(("Highest hazard rating met", save_figure(fig, out / "hazard_map.png")))

    figs.extend(_planner_figures(run, out, plt))
    figs.extend(_flood_maps(run, out, plt))

    # water depth snapshots
    frames = list(_depth_snapshots(run, 3))
    if frames:
        fig, axs = plt.subplots(1, len(frames), figsize=(5 * len(frames), 4.2), squeeze=False, layout="constrained")
        for ax, (t, ext, depth) in zip(axs[0], frames):
            _base_map(ax, run, colorbar=False)
            im = ax.imshow(np.ma.masked_less_equal(depth, 0.0), origin="lower", extent=ext, cmap="Blues", vmin=0, vmax=max(0.1, float(depth.max())))
            ax.set_title(f"water depth, t = {t:.1f} s")
        fig.colorbar(im, ax=axs[0].tolist(), shrink=0.7, label="depth [m]")
        figs.append(("Water depth", save_figure(fig, out / "water_depth.png")))

    return _html(run, figs, out)


def _planner_figures(run: Run, out: Path, plt) -> list[tuple[str, Path]]:
    """Issue 16's planner outputs: evacuation curves and occupancy per safe
    zone against capacity, losses of footing by cause, time at or above each
    FD2320 hazard class (``floodcrowd.planner``)."""
    from floodcrowd.planner import HR_CLASSES, planner_outputs

    p = planner_outputs(run)
    if p is None:
        return []
    figs = []
    if p.zones:
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        ts = np.linspace(0, p.duration, 400)
        occ = p.occupancy(ts)
        shelters = [z for z in p.zones if not z["refuge"]]
        for k, z in enumerate(shelters):
            color = f"C{k % 10}"
            ax.plot(ts, occ[z["name"]], color=color, label=f"{z['name']} ({len(z['arrivals'])} safe)")
            if z["capacity"] < 1_000_000:
                ax.axhline(z["capacity"], color=color, ls="--", lw=0.8)
        refuges = [z for z in p.zones if z["refuge"]]
        if refuges:
            # the refuges together (a town has tens of them), against their summed capacity
            used = sum(len(z["arrivals"]) > 0 for z in refuges)
            cap = sum(z["capacity"] for z in refuges)
            label = f"in {len(refuges)} refuges ({used} used, {sum(len(z['arrivals']) for z in refuges)} went up; {cap} places)"
            ax.plot(ts, p.refuge_occupancy(ts), color="k", label=label)
            # their summed places as a line only where it does not flatten the curves
            top = max([z["capacity"] for z in shelters if z["capacity"] < 1_000_000] + [len(z["arrivals"]) for z in p.zones] + [1])
            if cap <= 3 * top:
                ax.axhline(cap, color="k", ls="--", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("people safe there (dashed: capacity)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        figs.append(("Evacuation curves and shelter occupancy", save_figure(fig, out / "shelters.png")))
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.6))
    causes = p.losses_by_cause
    lost = p.casualties_by_cause or {}
    names = [*causes, *[f"lost: {k}" for k in lost]]
    axs[0].bar(names or ["none"], [*causes.values(), *lost.values()] or [0], color=["#b2182b"] * len(causes) + ["#000000"] * len(lost))
    axs[0].set_ylabel("agents")
    axs[0].tick_params(axis="x", labelsize=7, rotation=15)
    title = f"Losses of footing by cause ({sum(causes.values())} of {p.agents})"
    if lost:
        title += f"; lost where they sheltered: {sum(lost.values())}"
    axs[0].set_title(title, fontsize=9)
    top = max(float(p.time_in_class.to_numpy().max()) if len(p.time_in_class) else 0.0, 1e-9)
    bins = np.linspace(0.0, top, 16)
    data = [p.time_in_class[label].to_numpy() for label, _, _ in HR_CLASSES]
    axs[1].hist(
        [t[t > 0] for t in data],
        bins=bins,
        color=["#fdae61", "#f46d43", "#a50026"],
        label=[f"{bound} ({label}): {int((t > 0).sum())} agents" for (label, _, bound), t in zip(HR_CLASSES, data)],
    )
    axs[1].set_xlabel("time at or above the class [s]")
    axs[1].set_ylabel("agents")
    axs[1].legend(fontsize=7)
    figs.append(("Losses of footing and time in each FD2320 class", save_figure(fig, out / "casualties.png")))
    return figs


def _flood_maps(run: Run, out: Path, plt) -> list[tuple[str, Path]]:
    """The hazard maps a planner reads (issue 16.6): per-cell maxima of depth,
    speed and FD2320 hazard rating over the run, and when the water came
    (the maps `floodcrowd export --geotiff` writes)."""
    from floodcrowd.hazard_maps import arrival_time

    hz = run.hazard()
    if hz is None:
        return []
    ny, nx = hz["max_depth"].shape
    o, c = hz["origin"], float(hz["cell"])
    ext = (float(o[0]), float(o[0]) + nx * c, float(o[1]), float(o[1]) + ny * c)
    arr = arrival_time(run)
    panels = [
        ("max depth [m]", hz["max_depth"], "Blues", ext),
        ("max speed [m/s]", hz["max_speed"], "viridis", ext),
        ("max hazard rating HR [-]", hz["max_hr"], "inferno_r", ext),
    ]
    if arr is not None:
        grid, (ax0, ay0), ac = arr
        aext = (ax0, ax0 + grid.shape[1] * ac, ay0, ay0 + grid.shape[0] * ac)
        panels.append(("arrival of the water [s]", np.ma.masked_invalid(grid), "magma", aext))
    fig, axs = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False, layout="constrained")
    for ax, (label, grid, cmap, e) in zip(axs[0], panels):
        _base_map(ax, run, colorbar=False)
        g = grid if np.ma.isMaskedArray(grid) else np.ma.masked_less_equal(grid, 0.0)
        im = ax.imshow(g, origin="lower", extent=e, cmap=cmap)
        fig.colorbar(im, ax=ax, shrink=0.7, label=label)
        ax.set_title(label.split(" [")[0])
    return [("Hazard maps (GeoTIFF: floodcrowd export --geotiff)", save_figure(fig, out / "flood_maps.png"))]


def _depth_snapshots(run: Run, k: int):
    """Up to ``k`` frames spread over the run: (time [s], extent, depth grid [m])."""
    g = run.flood_grid()
    if g is not None:
        # the shallow-water flood: its own frames
        index = run.frame_index(grid=True)
        if not index:
            return
        ny, nx = g["bed"].shape
        o, c = g["origin"], float(g["cell"])
        ext = (float(o[0]), float(o[0]) + nx * c, float(o[1]), float(o[1]) + ny * c)
        picks = sorted({index[int(i)]["frame"] for i in np.linspace(0, len(index) - 1, k)})
        for f in picks:
            with np.load(run.frame_file(True, f)) as z:
                yield float(z["time"]), ext, np.asarray(z["depth"], dtype=float)
        return
    index = run.frame_index(grid=False)
    if not index:
        return
    wp = run.metadata["water_params"]  # the core's resolved parameters
    d = float(wp["spacing"])
    dom = run.scenario["domain"]
    cell = max(2 * d, 0.1)
    nx = int(np.ceil((dom["max"][0] - dom["min"][0]) / cell))
    ny = int(np.ceil((dom["max"][1] - dom["min"][1]) / cell))
    h = float(wp["support_factor"]) * d
    picks = sorted({index[int(i)]["frame"] for i in np.linspace(0, len(index) - 1, k)})
    for f in picks:
        with np.load(run.frame_file(False, f)) as z:
            p, t = np.ascontiguousarray(z["positions"], dtype=np.float32), float(z["time"])
        # the agents' and the flood map's depth (hazard::column), spray left out
        depth = depth_map(p, d, h, (dom["min"][0], dom["min"][1]), cell, nx, ny)
        yield t, (dom["min"][0], dom["min"][0] + nx * cell, dom["min"][1], dom["min"][1] + ny * cell), depth


def save_figure(fig, path, dpi: int = 110) -> Path:
    """Lay out (unless a layout engine is set), write ``path`` (its folder made
    if needed) and close a matplotlib figure; every plot of the package ends here."""
    import matplotlib.pyplot as plt

    if fig.get_layout_engine() is None:
        fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _html(run: Run, figs: list[tuple[str, Path]], out: Path) -> Path:
    s = run.summary or {}
    a = s.get("agents") or {}
    rows = [
        ("scenario", run.metadata.get("scenario")),
        ("status", run.status),
        ("simulated", f"{s.get('simulated_time_s', 0):.2f} s"),
        ("wall time", f"{s.get('wall_time_s', 0):.1f} s"),
        ("steps", s.get("steps")),
        ("water particles (end)", s.get("particles")),
    ]
    if a:
        rows += (
            [("agents", a["agents"])]
            + [(f"  {k}", v) for k, v in a["by_state"].items() if v]
            + [("events", a["events"]), ("highest HR met", f"{a['max_hazard_met']:.2f}")]
        )
    extra = ""
    video = Path(run.dir) / "video.mp4"
    thumb = _video_thumbnail(video, out)
    if thumb is not None:
        # `floodcrowd video RUN` wrote one: its middle frame, linked to the file
        rel = os.path.relpath(video, out)
        figs = [(f"Video ({rel}, floodcrowd video)", thumb), *figs]
        extra = f"<p><a href='{html.escape(rel)}'>Play the video: {html.escape(rel)}</a></p>"
    return _page(out, f"floodcrowd report: {run.metadata.get('scenario')}", f"Run directory: {run.dir}", rows, figs, extra=extra)


def _video_thumbnail(video: Path, out: Path) -> Optional[Path]:
    """The middle frame of ``video`` as ``out/video_thumbnail.png``, or None without one."""
    if not video.exists():
        return None
    import imageio_ffmpeg
    from PIL import Image

    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    reader.close()
    # the frame at half its length (ffmpeg seeks; the video is never read whole)
    reader = imageio_ffmpeg.read_frames(str(video), input_params=["-ss", f"{0.5 * float(meta.get('duration') or 0.0):.3f}"])
    next(reader)
    frame = next(reader, None)
    reader.close()
    if frame is None:
        return None
    w, h = meta["size"]
    img = np.frombuffer(frame, dtype=np.uint8).reshape(h, w, 3)
    path = out / "video_thumbnail.png"
    Image.fromarray(img).save(path)
    return path


def _page(out: Path, title: str, intro: str, rows: list[tuple], figs: list[tuple[str, Path]], extra: str = "", width: int = 1100) -> Path:
    """Write ``out/report.html``: a title, a line of text, a table of (name,
    value) rows, ``extra`` HTML and the PNG figures embedded (no external
    reference). Returns its path."""
    table = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
    body = "".join(
        f"<h2>{html.escape(t)}</h2><img alt='{html.escape(t)}' src='data:image/png;base64,{base64.b64encode(p.read_bytes()).decode()}'/>" for t, p in figs
    )
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:system-ui,sans-serif;max-width:{width}px;margin:2em auto;color:#222}}
img{{max-width:100%}} th{{text-align:left;padding-right:1em}}</style></head>
<body><h1>{html.escape(title)}</h1><p>{html.escape(intro)}</p>
<table>{table}</table>{extra}{body}</body></html>"""
    path = out / "report.html"
    path.write_text(page)
    return path


# ------------------------------------------------------------------ studies
METRIC_LABELS = {
    "evacuated_fraction": "evacuated fraction",
    "mean_time_to_safety_s": "mean time to safety [s]",
    "lost_footing": "lost footing (toppled or swept)",
}


def make_study_report(study_dir, out: Optional[Path] = None) -> Path:
    """``floodcrowd report STUDY_DIR``: outcome distributions over the members
    and, for each varied parameter, its sensitivity plots (evacuated fraction,
    time to safety, lost footing against the parameter: mean over the members at
    each value with a 95 % confidence band over the replicates and the other
    parameters; for random designs, means in quantile bins). PNGs and one
    self-contained ``report.html`` in ``out`` (default ``STUDY_DIR/report``)."""
    import pandas as pd

    from floodcrowd.sweeps import METRICS
    from floodcrowd.sweeps import mean_ci as _mean_ci

    study_dir = Path(study_dir)
    table = study_dir / "study.parquet"
    if not table.exists():
        raise FileNotFoundError(f"{study_dir}: no study.parquet (not a sweep's output directory)")
    df = pd.read_parquet(table)
    info = json.loads((study_dir / "sweep.json").read_text()) if (study_dir / "sweep.json").exists() else {}
    params = [p for p in info.get("parameters", []) if p in df.columns]
    spec_info = info.get("spec") or {}
    sens_spec = spec_info.get("sensitivity")
    design = sens_spec["method"] if sens_spec else spec_info.get("sweep", {}).get("design", "grid")
    out = Path(out) if out else study_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    plt = _plt()
    figs: list[tuple[str, Path]] = []
    done = df[df["status"] == "complete"]
    if len(done):
        fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.2))
        for ax, k in zip(axes, METRICS):
            v = done[k].astype(float).to_numpy()
            v = v[np.isfinite(v)]
            if len(v):
                ax.hist(v, bins=min(20, max(5, len(v) // 2)), color="#6a51a3", alpha=0.85)
            ax.set_xlabel(METRIC_LABELS[k])
            ax.set_ylabel("members")
        fig.suptitle(f"outcomes over {len(done)} complete members")
        figs.append(("Outcome distributions", save_figure(fig, out / "outcomes.png")))
    for p in params:
        # numbers on a numeric axis; booleans, strings and lists as categories
        is_bool = pd.api.types.is_bool_dtype(done[p]) or done[p].map(lambda v: isinstance(v, bool)).all()
        x_all = pd.to_numeric(done[p], errors="coerce") if not is_bool else pd.Series(np.nan, index=done.index)
        numeric = bool(len(done)) and x_all.notna().all()
        fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.2))
        for ax, k in zip(axes, METRICS):
            y = done[k].astype(float).to_numpy()
            if numeric and design in ("random", "sobol", "morris"):
                x = x_all.to_numpy(dtype=float)
                ax.scatter(x, y, s=12, color="#969696", label="members")
                edges = np.unique(np.quantile(x, np.linspace(0, 1, 6)))
                centres, stats = [], []
                for lo, hi in zip(edges[:-1], edges[1:]):
                    sel = (x >= lo) & (x <= hi)
                    if sel.any():
                        centres.append(float(np.mean(x[sel])))
                        stats.append(_mean_ci(y[sel]))
                xs = np.array(centres)
            else:
                groups = done.groupby(p, sort=True)[k]
                keys = list(groups.groups)
                stats = [_mean_ci(groups.get_group(g).astype(float).to_numpy()) for g in keys]
                xs = np.array(keys, dtype=float) if numeric else np.arange(len(keys))
                if not numeric:
                    ax.set_xticks(xs, [str(g) for g in keys], rotation=30)
                ax.scatter(
                    np.repeat(xs, [len(groups.get_group(g)) for g in keys]),
                    np.concatenate([groups.get_group(g).astype(float).to_numpy() for g in keys]),
                    s=12,
                    color="#969696",
                    label="members",
                )
            if len(stats):
                st = np.array(stats)
                ax.plot(xs, st[:, 0], "o-", color="#2b8cbe", label="mean")
                ax.fill_between(xs, st[:, 1], st[:, 2], color="#2b8cbe", alpha=0.25, label="95% CI")
            ax.set_xlabel(p)
            ax.set_ylabel(METRIC_LABELS[k])
        axes[0].legend(fontsize=8)
        safe = "".join(c if c.isalnum() else "_" for c in p)
        figs.append((f"Sensitivity to {p}", save_figure(fig, out / f"sensitivity_{safe}.png")))
    sens_rows = []
    if (study_dir / "sensitivity.json").exists():
        from floodcrowd.sensitivity import plot as sensitivity_plot
        from floodcrowd.sensitivity import summary_lines

        sens = json.loads((study_dir / "sensitivity.json").read_text())
        png = sensitivity_plot(sens, out / "sensitivity_indices.png")
        if png is not None:
            figs.append((f"Global sensitivity ({sens['method']})", png))
        sens_rows = [(f"sensitivity of {o}", text) for o, text in summary_lines(sens)]
    rows = [
        ("members", len(df)),
        ("complete", len(done)),
        ("failed", int((df["status"] == "failed").sum())),
        ("not run", int((df["status"] == "not run").sum())),
        ("design", design),
        ("varied", ", ".join(params) or "(seeds only)"),
    ]
    for k in METRICS:
        if len(done):
            m, lo, hi = _mean_ci(done[k].astype(float).to_numpy())
            rows.append((METRIC_LABELS[k], f"{m:.3g} (95% CI {lo:.3g} to {hi:.3g})"))
    rows += sens_rows
    # a switch (a parameter with two values): its paired effect by seed on each outcome
    from floodcrowd.sweeps import effect_text, paired_effects

    for e in paired_effects(df, params):
        rows.append((f"effect of {e['key']} on {e['metric']}", effect_text(e)))
    failed = df[df["status"] == "failed"]
    fail_rows = "".join(f"<tr><td>{int(r['member'])}</td><td>{int(r['seed'])}</td><td>{html.escape(str(r['error']))}</td></tr>" for _, r in failed.iterrows())
    fails = f"<h2>Failed members</h2><table><tr><th>member</th><th>seed</th><th>error</th></tr>{fail_rows}</table>" if len(failed) else ""
    name = info.get("spec", {}).get("sweep", {}).get("name") or study_dir.name
    return _page(out, f"floodcrowd study: {name}", f"Study directory: {study_dir}", rows, figs, extra=fails, width=1300)
