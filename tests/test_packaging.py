"""The wheel is the product outside the checkout (issue 14): installed into a
fresh venv, in a folder that is not the repository, it lists the built-in
scenarios, runs the demo and serves the viewer (all package data)."""

import json
import os
import subprocess
import sys
import sysconfig
import threading
import time
import urllib.request
from pathlib import Path

import pytest
from conftest import ROOT


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """A venv outside the checkout with the wheel `maturin build` makes
    installed (no deps: those come from the dev venv, read through a .pth line
    that does not process the dev venv's own editable floodcrowd.pth)."""
    tmp = tmp_path_factory.mktemp("wheel")
    maturin = Path(sys.executable).parent / "maturin"
    env = {**os.environ, "VIRTUAL_ENV": str(Path(sys.executable).parents[1])}
    subprocess.run([str(maturin), "build", "--release", "--quiet", "-o", str(tmp / "dist")], cwd=ROOT, env=env, check=True, capture_output=True, timeout=900)
    wheel = next((tmp / "dist").glob("floodcrowd-*.whl"))
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheel)], check=True, timeout=300)
    site = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True, check=True
    ).stdout.strip()
    (Path(site) / "_dev_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp / "elsewhere"
    work.mkdir()
    return venv, work


def _fc(venv, work, *args, timeout=600):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(venv / "bin" / "floodcrowd"), *args], cwd=work, env=env, capture_output=True, text=True, timeout=timeout)


def test_wheel_is_self_contained(fresh):
    venv, work = fresh
    where = subprocess.run(
        [
            str(venv / "bin" / "python"),
            "-c",
            "import floodcrowd, floodcrowd.viewer as v, floodcrowd.scenario as s; print(floodcrowd.__file__); print(v.DIST); print(s.SCENARIO_DIR)",
        ],
        cwd=work,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert all(str(venv) in w for w in where), where  # nothing read from the checkout
    res = _fc(venv, work, "scenarios")
    assert res.returncode == 0, res.stderr
    for name in ("river_crossing", "flood_path_planning", "whirlpool", "level_drop", "short_term_decisions", "dam_break"):
        assert name in res.stdout
    assert _fc(venv, work, "check", "river_crossing").returncode == 0


def test_wheel_runs_the_demo_and_serves_the_viewer(fresh):
    venv, work = fresh
    res = _fc(venv, work, "demo", "-q", timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    run = work / "runs" / "demo" / "river_crossing"
    assert json.loads((run / "summary.json").read_text())["status"] == "complete"
    assert (run / "agents.parquet").exists() and "water validation" in res.stdout
    proc = subprocess.Popen(
        [str(venv / "bin" / "floodcrowd"), "view", str(run), "--port", "0", "--no-browser"],
        cwd=work,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        url = None
        lines = []

        def read():
            for line in proc.stdout:
                lines.append(line)

        threading.Thread(target=read, daemon=True).start()
        deadline = time.time() + 60
        while time.time() < deadline and url is None:
            for line in lines:
                if "http://127.0.0.1:" in line:
                    url = line[line.index("http://") :].split()[0]
            time.sleep(0.2)
        assert url, "".join(lines)
        page = urllib.request.urlopen(url, timeout=10).read().decode()
        assert "<script" in page  # the built viewer, from the package
        meta = json.loads(urllib.request.urlopen(url.split("?")[0].rstrip("/") + "/api/run", timeout=10).read())
        assert meta
    finally:
        proc.terminate()
        proc.wait(timeout=30)
