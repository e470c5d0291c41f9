"""The web viewer in a real browser (issue 5): Playwright (playwright-core, Node)
drives Debian's Chromium headless against `floodcrowd view` on a small run.
Screenshots are kept in runs/test-artifacts/."""

import json
import os
import subprocess
import threading
from pathlib import Path

import floodcrowd
from floodcrowd.runs import run_to_dir
from floodcrowd.viewer import DIST, serve
from test_product import SMALL

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


def _missing() -> str:
    if not Path(CHROMIUM).exists():
        return f"no Chromium at {CHROMIUM} (apt-get install chromium)"
    if not (DIST / "index.html").exists():
        return "the viewer is not built (make viewer)"
    if not (ROOT / "viewer" / "node_modules" / "playwright-core").exists():
        return "playwright-core is not installed (make viewer)"
    return ""


def _browse(run_dir: Path, art: Path, expected: int, before=None, query: str = "") -> dict:
    """Serve `run_dir`, run the browser test against it (screenshots into
    `art`), and return what it printed; `before(url)` runs first, with the
    server up."""
    ready = threading.Event()
    th = threading.Thread(target=serve, args=(run_dir,), kwargs={"port": 0, "open_browser": False, "ready": ready}, daemon=True)
    th.start()
    assert ready.wait(30)
    srv = ready.server
    art.mkdir(parents=True, exist_ok=True)
    try:
        if before is not None:
            before(srv.url)
        args = ["node", "tests/browser.mjs", srv.url, str(art), str(expected)] + ([query] if query else [])
        res = subprocess.run(args, cwd=ROOT / "viewer", capture_output=True, text=True, timeout=180)
    finally:
        srv.shutdown()
    out = json.loads(res.stdout.strip().splitlines()[-1]) if res.stdout.strip() else {}
    assert res.returncode == 0, (out, res.stderr[-2000:])
    return out


def test_viewer_draws_counts_and_scrubs(tmp_path):
    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    run_dir = tmp_path / "small"
    run_to_dir(floodcrowd.Simulation.from_scenario(SMALL), run_dir, progress=False)
    art = ROOT / "runs" / "test-artifacts"
    out = _browse(run_dir, art, 3)
    assert out["agents_shown"] == "3" and out["changed"] and out["colours"][0] > 20
    assert out["surface"] == "true"  # SPH water drawn as a surface (issue 34), the points a toggle away
    assert (art / "viewer_frame0.png").stat().st_size > 5000


def test_viewer_draws_the_shallow_water_flood(tmp_path):
    """A `model = "swe"` run: the flood grid and its frames over the API, and the
    surface drawn (the picture changes as the surge runs down the street)."""
    import urllib.request

    import numpy as np
    from test_swe_world import street

    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    run_dir = tmp_path / "swe"
    sc = floodcrowd.load_scenario(street(tmp_path, duration=4.0))
    run_to_dir(floodcrowd.Simulation(sc, threads=1), run_dir, progress=False)

    def grid_and_frames(url):
        info = json.loads(urllib.request.urlopen(url + "api/run").read())
        fl = info["flood"]
        assert (fl["nx"], fl["ny"], fl["cell"]) == (160, 24, 0.5) and sum(b is None for b in fl["bed"]) == 12 * 8
        raw = urllib.request.urlopen(url + f"api/flood/{info['frames'][-1]['k']}").read()
        cells = np.frombuffer(raw, dtype="<f4").reshape(-1, 2)
        last = list(floodcrowd.load_run(run_dir).flood_frames())[-1]
        np.testing.assert_array_equal(cells[:, 0], last[1].ravel())

    out = _browse(run_dir, ROOT / "runs" / "test-artifacts" / "swe", 12, before=grid_and_frames)
    assert out["changed"] and out["colours"][1] > 20


def test_the_viewer_draws_sheltered_people_on_the_floor_of_their_shelter(tmp_path):
    """On a flood run a shelter is indoors: everyone safe at the end gets a
    place of their own on its floor (the run directory keeps the door)."""
    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    run_dir = tmp_path / "anuga"
    sc = floodcrowd.load_scenario(ROOT / "scenarios" / "anuga_floodplain.toml")
    run_to_dir(floodcrowd.Simulation(sc, threads=1), run_dir, progress=False)
    df = floodcrowd.load_run(run_dir).agents()
    safe = int((df[df["frame"] == df["frame"].max()]["state"] == "safe").sum())
    assert safe >= 10, safe
    out = _browse(run_dir, ROOT / "runs" / "test-artifacts" / "shelter", 40)
    assert out["indoor"] == str(safe), (out["indoor"], safe)


def test_the_town_view_opens_from_a_link_with_its_overlay_refuges_and_labels(tmp_path):
    """Issue 34 item 2 on the refuge scene of tests/test_refuges.py: a link's
    frame and FD2320 overlay open the same view; the hazard classes served
    are the core's of that frame's depth and speed; the people upstairs and
    the shelter's label are those of the frame."""
    import urllib.request

    import numpy as np
    from floodcrowd._floodcrowd import hazard_classes, hazard_ratings
    from test_refuges import _run

    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    _run(tmp_path, count=20)
    run_dir = tmp_path / "run"
    run = floodcrowd.load_run(run_dir)
    frames = list(run.flood_frames())
    k = len(frames) - 1

    def hazard(url):
        raw = np.frombuffer(urllib.request.urlopen(url + f"api/hazard/{k}").read(), dtype=np.uint8)
        _, depth, u, v = frames[k]
        d, s = depth.ravel().astype(float), np.hypot(u, v).ravel().astype(float)
        wet = d >= run.scenario["agent_model"]["wet_depth"]
        want = hazard_classes(hazard_ratings(d[wet], s[wet], run.scenario["agent_model"]["land_use"]))
        assert (raw[~wet] == 255).all() and (raw[wet] == want).all() and wet.any()

    out = _browse(run_dir, ROOT / "runs" / "test-artifacts" / "refuges", 20, before=hazard, query=f"?frame={k}&overlay=hazard")
    q = out["query"]
    assert q["frame"] == str(k) and q["overlay"] == "hazard" and "overlay=hazard" in q["search"] and f"frame={k}" in q["search"], q
    assert q["upstairs"] == "20", q  # all twenty went up the refuge (tests/test_refuges.py)
    # the refuge labelled with its people against its places, the shelter with its (none)
    (ref,) = [z for z in run.scenario["safe_zones"] if z.get("refuge")]
    assert q["labels"] == ["north shelter: 0", f"{ref['name']}: 20 / {ref['capacity']}"], q
    # the depth contours drawn over the hazard overlay: as many segments as
    # contourpy's marching squares give on that frame's depth at 0.5, 1 and 2 m
    # (quads with a building's cell left out, as the viewer leaves them)
    import contourpy

    _, depth, _, _ = frames[k]
    z = np.ma.masked_array(depth.astype(float), mask=run.flood_grid()["blocked"])
    gen = contourpy.contour_generator(z=z, name="serial", corner_mask=False, line_type="Separate")
    want = sum(len(line) - 1 for level in (0.5, 1.0, 2.0) for line in gen.lines(level))
    assert want > 0 and q["contours"] == str(want), (q["contours"], want)


def _shot(run_dir: Path, query: str, png: Path) -> dict:
    """Serve `run_dir` and save the viewer's picture of `query` as `png`; the page's errors come back."""
    ready = threading.Event()
    th = threading.Thread(target=serve, args=(run_dir,), kwargs={"port": 0, "open_browser": False, "ready": ready}, daemon=True)
    th.start()
    assert ready.wait(30)
    png.parent.mkdir(parents=True, exist_ok=True)
    try:
        args = ["node", "tests/screenshot.mjs", ready.server.url, query, str(png)]
        res = subprocess.run(args, cwd=ROOT / "viewer", capture_output=True, text=True, timeout=180)
    finally:
        ready.server.shutdown()
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_the_river_whirlpool_and_town_in_the_viewer(tmp_path):
    """Issue 34: the river crossing, the whirlpool and the town as the viewer
    draws them (in docs/ when FLOODCROWD_DOCS_SCREENSHOTS=1, else in
    runs/test-artifacts/screens/), without a page or console error. Seen from
    above, the river's middle (x 2-22 m, y 4.6-7.4 m) is water in every pixel
    drawn as a surface, where the same frame as points shows the bed between
    them (73 % water pixels, measured)."""
    import numpy as np
    from floodcrowd.video import _camera_query
    from floodcrowd.viewer import RunData
    from PIL import Image

    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    out = ROOT / "docs" if os.environ.get("FLOODCROWD_DOCS_SCREENSHOTS") == "1" else ROOT / "runs" / "test-artifacts" / "screens"
    scenes = {
        "river_crossing": ["water.spacing=0.2", "run.duration=1.0"],
        "whirlpool": ["water.spacing=0.1", "run.duration=2.0"],
        "town": ["swe.cell=10.0", "run.duration=420.0", "run.output_rate=0.1"],
    }
    for name, over in scenes.items():
        run_dir = tmp_path / name
        sc = floodcrowd.load_scenario(ROOT / "scenarios" / f"{name}.toml", overrides=over)
        run_to_dir(floodcrowd.Simulation(sc, threads=2), run_dir, progress=False)
        info = RunData(run_dir).info()
        last = len(info["frames"]) - 1
        overlay = "hazard" if name == "town" else "speed"
        got = _shot(run_dir, f"?frame={last}&overlay={overlay}", out / f"viewer_{name}.png")
        assert got["errors"] == [], (name, got["errors"])
        if name != "river_crossing":
            continue
        # from above (the video's "top" camera: straight down from 1.4 x 24 m over the domain's middle)
        shares = {}
        for mode in ("", "&water=points"):
            png = tmp_path / f"top{mode[7:]}.png"
            got = _shot(run_dir, "?frame=0&overlay=speed" + _camera_query("top", info) + mode, png)
            assert got["errors"] == [], got["errors"]
            a = np.asarray(Image.open(png).convert("RGB")).astype(int)
            lo, hi = info["domain"]["min"], info["domain"]["max"]
            height = lo[2] + 1.4 * max(hi[0] - lo[0], hi[1] - lo[1]) - 0.5  # over the 0.5 m surface
            s = (a.shape[0] / 2) / np.tan(np.radians(22.5)) / height  # [px/m], the viewer's 45° field of view
            cx, cy = a.shape[1] / 2, a.shape[0] / 2
            box = a[int(cy - 1.4 * s) : int(cy + 1.4 * s), int(cx - 10 * s) : int(cx + 10 * s)]
            shares[mode] = float((box[..., 1] > box[..., 0] + 25).mean())  # green over red: the speed colours, not the bed
        assert shares[""] >= 0.97 and shares["&water=points"] < shares[""] - 0.1, shares
