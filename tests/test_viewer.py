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


def test_viewer_draws_counts_and_scrubs(tmp_path):
    why = _missing()
    assert not why, f"the browser test needs its tools: {why}"
    run_dir = tmp_path / "small"
    run_to_dir(floodcrowd.Simulation.from_scenario(SMALL), run_dir, progress=False)
    ready = threading.Event()
    th = threading.Thread(target=serve, args=(run_dir,), kwargs={"port": 0, "open_browser": False, "ready": ready}, daemon=True)
    th.start()
    assert ready.wait(30)
    srv = ready.server
    art = ROOT / "runs" / "test-artifacts"
    art.mkdir(parents=True, exist_ok=True)
    try:
        res = subprocess.run(["node", "tests/browser.mjs", srv.url, str(art), "3"], cwd=ROOT / "viewer", capture_output=True, text=True, timeout=180)
    finally:
        srv.shutdown()
    out = json.loads(res.stdout.strip().splitlines()[-1]) if res.stdout.strip() else {}
    assert res.returncode == 0, (out, res.stderr[-2000:])
    assert out["agents_shown"] == "3" and out["changed"] and out["colours"][0] > 20
    assert (art / "viewer_frame0.png").stat().st_size > 5000
