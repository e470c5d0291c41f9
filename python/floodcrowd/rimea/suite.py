"""The verification as a whole: the test list, running it, its table and its figure."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional

import numpy as np

from floodcrowd.rimea import experiments, guideline
from floodcrowd.rimea.guideline import fd_against_weidmann
from floodcrowd.rimea.scene import TestResult, weidmann

TESTS = [*(getattr(guideline, f"test_{k}") for k in range(1, 16)), experiments.test_doors, experiments.test_counterflow]


def run_all(quick: bool = False, only: Optional[list] = None, progress: Optional[Callable[[TestResult], None]] = None) -> dict:
    """Run the RiMEA tests 1–15, the door flows and the counterflow; the
    summary's ``rimea_pass`` / ``rimea_total`` count the applicable RiMEA tests."""
    results = []
    for f in TESTS:
        key = f.__name__.removeprefix("test_")
        if only and key not in only:
            continue
        try:
            r = f(quick=quick)
        except Exception as e:  # a test that cannot run is a failed test, not a lost suite
            r = TestResult(key, f.__doc__.split(":")[0] if f.__doc__ else key, "", False, {}, f"could not run: {type(e).__name__}: {e}")
        results.append(r)
        if progress:
            progress(r)
        if r.key == "4" and r.values:
            results.append(fd_against_weidmann(r))
            if progress:
                progress(results[-1])
    rimea = [r for r in results if r.key.isdigit() and r.passed is not None]
    by = {r.key: r for r in results}
    out = {
        "guideline": "RiMEA 3.0.0 (2016), tests 1-15",
        "quick": quick,
        "rimea_pass": sum(bool(r.passed) for r in rimea),
        "rimea_total": len(rimea),
        "tests": [r.as_dict() for r in results],
    }
    # a test that could not run has no figures (its verdict says why)
    for key, names in (
        ("4", {"fd_rmse_weidmann": "fd_rmse_weidmann", "speed_at_2_per_m2": "speed_at_2"}),
        ("doors", {"specific_flow_1m": "specific_flow_1m", "specific_flow_2m": "specific_flow_2m"}),
        ("counterflow", {"counterflow_arrived_share": "counterflow_arrived_share", "lane_order": "lane_order"}),
    ):
        r = by.get(key)
        if r is not None and r.values:
            out.update({k: r.values[v] for k, v in names.items() if v in r.values})
    return out


def markdown_table(summary: dict) -> str:
    """The verdicts as a Markdown table (docs/crowd.md)."""
    rows = ["| test | criterion | measured | verdict |", "|---|---|---|---|"]
    for t in summary["tests"]:
        mark = "n/a" if t["passed"] is None else ("**pass**" if t["passed"] else "**FAIL**")
        name = f"{t['key']}. {t['name']}" if t["key"].isdigit() else t["name"]
        rows.append(f"| {name} | {t['criterion']} | {t['verdict']} | {mark} |")
    return "\n".join(rows) + "\n"


def plot(summary: dict, path: Path) -> Path:
    """The fundamental diagram against Weidmann, the door flows against the experiments, and the verdicts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from floodcrowd.report import save_figure

    by = {t["key"]: t for t in summary["tests"]}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    a = axes[0]
    rr = np.linspace(0.3, 5.0, 100)
    a.plot(rr, weidmann(rr), "k-", label="Weidmann (1993)")
    if "4" in by:
        pts = by["4"]["values"]["points"]
        a.plot([p["density"] for p in pts], [p["speed"] for p in pts], "o", color="tab:blue", label="floodcrowd (periodic corridor)")
        a.set_title(f"Fundamental diagram: RMS {by['4']['values']['fd_rmse_weidmann']:.3f} m/s")
    a.set_xlabel("density [P/m²]")
    a.set_ylabel("speed [m/s]")
    a.legend()
    a.grid(alpha=0.3)
    b = axes[1]
    b.axhspan(1.2, 1.9, color="tab:green", alpha=0.15, label="experiments 1.2–1.9 P/(m·s)")
    if "doors" in by:
        rows = by["doors"]["values"]["by_width"]
        b.plot([r["width"] for r in rows], [r["specific_flow"] for r in rows], "o-", label="150 waiting")
        big = by["doors"]["values"]["by_crowd"]
        b.plot([r["width"] for r in big], [r["specific_flow"] for r in big], "s", label="500 waiting")
    b.set_xlabel("door width [m]")
    b.set_ylabel("specific flow [P/(m·s)]")
    b.set_ylim(0, 2.5)
    b.legend()
    b.grid(alpha=0.3)
    b.set_title("Door flows")
    c = axes[2]
    c.axis("off")
    lines = [f"RiMEA 3.0: {summary['rimea_pass']} of {summary['rimea_total']} applicable tests pass"]
    for t in summary["tests"]:
        mark = "n/a " if t["passed"] is None else ("pass" if t["passed"] else "FAIL")
        v = t["verdict"] if len(t["verdict"]) <= 46 else t["verdict"][:45] + "…"  # (the panel's width; rimea.json has it whole)
        lines.append(f"{mark}  {t['key']:>11}  {v}")
    c.text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=7)
    return save_figure(fig, path, dpi=110)
