"""A run stopped half-way keeps what it wrote: SIGINT, SIGTERM and SIGHUP mark
it interrupted and exit non-zero; a run killed outright (SIGKILL) keeps every
block of trajectories it wrote, and `load_run` says it is incomplete."""

import json
import signal
import subprocess
import sys
import time

import floodcrowd
import numpy as np
import pytest
from floodcrowd.runs import IncompleteRunWarning, load_water_frames

SCENE = (
    "[run]\nduration = 30.0\noutput_rate = 50.0\nblock_frames = 5\n"
    "[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [0.6, 0.1, 0.4]\n"
    "[water]\nspacing = 0.01\nstiffness = 2500.0\n"
    "[[water.blocks]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.1, 0.3]\n"
    "[[agents]]\npositions = [[0.45, 0.05]]\nradius = 0.04\nheight = 0.3\nmass = 2.0\n"
)


def _foreground():
    """The signal dispositions of a run started from an interactive shell: a
    suite run in the background (`make test &`, `nohup`) starts its children
    with SIGINT and SIGHUP ignored, which a run rightly keeps."""
    for s in (signal.SIGINT, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)


def _start(tmp_path):
    scen = tmp_path / "long.toml"
    scen.write_text(SCENE)
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "floodcrowd.cli", "run", str(scen), "-o", str(out), "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_foreground,
    )
    return proc, out


def _wait(proc, ready, what):
    deadline = time.time() + 120
    while time.time() < deadline:
        if ready():
            return
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before {what}: {proc.communicate()}")
        time.sleep(0.2)
    proc.kill()
    raise AssertionError(f"the run wrote no {what}")


def _frames_written(out):
    index = out / "water" / "index.json"
    try:
        return len(json.loads(index.read_text() or "[]")) if index.exists() else 0
    except json.JSONDecodeError:
        return 0


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)], ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_stop_signal_leaves_a_loadable_run_marked_interrupted(tmp_path, sig, status):
    proc, out = _start(tmp_path)
    _wait(proc, lambda: _frames_written(out) >= 12, "frames")
    t_sig = time.time()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert time.time() - t_sig < 20, "exits within seconds of the signal"
    assert proc.returncode == status, err
    assert "Traceback" not in err and "interrupted" in err
    meta = json.loads((out / "metadata.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    assert meta["status"] == summary["status"] == "interrupted"
    assert 0 < summary["simulated_time_s"] < 30.0
    frames = list(load_water_frames(out))
    assert len(frames) >= 12
    times = [f[0] for f in frames]
    assert np.all(np.diff(times) > 0)
    assert all(np.isfinite(f[1]).all() for f in frames)
    # the whole directory loads, with the agents written up to the interruption
    with pytest.warns(IncompleteRunWarning):
        run = floodcrowd.load_run(out)
    assert run.status == "interrupted" and run.incomplete
    traj = run.agents()
    assert traj["frame"].nunique() >= 12 and traj["time"].max() <= summary["simulated_time_s"] + 1e-9
    # every frame up to the stop, the last partial block included
    assert traj["frame"].max() == len(frames) - 1
    assert not (out / "agents.parts").exists()
    td = run.to_pedpy()
    assert len(td.data) == len(traj)


def test_sigkill_keeps_every_block_written(tmp_path):
    proc, out = _start(tmp_path)
    parts = out / "agents.parts"
    _wait(proc, lambda: parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 3, "blocks")
    proc.kill()
    proc.communicate(timeout=30)
    n_parts = len(list(parts.glob("part-*.parquet")))
    with pytest.warns(IncompleteRunWarning, match="incomplete"):
        run = floodcrowd.load_run(out)
    assert run.status == "running" and run.incomplete and run.summary is None
    traj = run.agents()
    # whole blocks of 5 frames, in order, from frame 0
    frames = np.sort(traj["frame"].unique())
    assert len(frames) == 5 * n_parts and np.array_equal(frames, np.arange(5 * n_parts))
    assert np.isfinite(traj[["x", "y"]].to_numpy()).all()
    assert run.events() is not None


# the resume check at d = 0.02 m (750 particles): bit-identity does not depend
# on the resolution, and at 0.01 m the three runs took 114 s of the suite
RESUME_SCENE = (
    SCENE.replace("duration = 30.0", "duration = 1.2")
    .replace("block_frames = 5", "block_frames = 5\ncheckpoint_interval = 0.3")
    .replace("spacing = 0.01", "spacing = 0.02")
)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    """The uninterrupted run, once for the tests below."""
    tmp_path = tmp_path_factory.mktemp("full")
    scen = tmp_path / "full.toml"
    scen.write_text(RESUME_SCENE)
    out = tmp_path / "full"
    res = subprocess.run(
        [sys.executable, "-m", "floodcrowd.cli", "run", str(scen), "-o", str(out), "-q", "--threads", "2"], capture_output=True, text=True, timeout=600
    )
    assert res.returncode == 0, res.stderr
    return out


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_resume_gives_the_uninterrupted_run(tmp_path, full_run, sig):
    full = full_run
    scen = tmp_path / "cut.toml"
    scen.write_text(RESUME_SCENE)
    out = tmp_path / "cut"
    proc = subprocess.Popen(
        [sys.executable, "-m", "floodcrowd.cli", "run", str(scen), "-o", str(out), "-q", "--threads", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait(proc, lambda: (out / "checkpoint.json").exists(), "checkpoint")
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    ck = json.loads((out / "checkpoint.json").read_text())
    assert 0 < ck["time"] < 1.2
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "run", "--resume", str(out), "-q"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    a, b = floodcrowd.load_run(full), floodcrowd.load_run(out)  # complete: no warning
    assert b.complete and b.metadata["resumed"][0]["at_frame"] == ck["frame"]
    ta, tb = a.agents(), b.agents()
    assert len(ta) == len(tb) and ta["frame"].max() == tb["frame"].max() == 60
    # bit-identical trajectories, before and after the resume point
    for col in ("frame", "id", "time", "x", "y", "z", "vx", "vy", "depth", "flow_speed", "hazard"):
        assert np.array_equal(ta[col].to_numpy(), tb[col].to_numpy()), col
    assert (ta["state"] == tb["state"]).all()
    fa, fb = list(a.water_frames()), list(b.water_frames())
    assert len(fa) == len(fb) == 61
    for (t1, p1, _, i1), (t2, p2, _, i2) in zip(fa, fb):
        assert t1 == t2 and np.array_equal(i1, i2) and np.array_equal(p1, p2)
    assert a.summary["water_budget"] == b.summary["water_budget"]
    assert np.array_equal(a.hazard()["max_hr"], b.hazard()["max_hr"])


def test_resume_refuses_what_it_cannot_continue(full_run):
    full = full_run
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "run", "--resume", str(full)], capture_output=True, text=True)
    assert res.returncode == 2 and "complete" in res.stderr and "Traceback" not in res.stderr


def test_a_run_started_with_sighup_ignored_outlives_its_terminal(tmp_path):
    """`nohup floodcrowd run ...`: SIGHUP stays ignored (the run goes on);
    SIGTERM still stops it, marked interrupted."""
    scen = tmp_path / "long.toml"
    scen.write_text(SCENE)
    out = tmp_path / "run"

    def nohup():
        signal.signal(signal.SIGHUP, signal.SIG_IGN)

    proc = subprocess.Popen(
        [sys.executable, "-m", "floodcrowd.cli", "run", str(scen), "-o", str(out), "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=nohup,
    )
    _wait(proc, lambda: _frames_written(out) >= 5, "frames")
    proc.send_signal(signal.SIGHUP)
    time.sleep(2.0)
    assert proc.poll() is None, "SIGHUP stopped a run started with it ignored"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert json.loads((out / "metadata.json").read_text())["status"] == "interrupted"
