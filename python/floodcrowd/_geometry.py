"""Polygon checks used by scenario validation: the core's own
(``geom::polygon``), so Python and the core cannot disagree on what a simple
polygon is (issue 14: one point-in-polygon, one segment test, one ground
height in the core)."""

from __future__ import annotations

from typing import Optional, Sequence

from floodcrowd._floodcrowd import ring_problem as _ring_problem


def ring_problem(ring: Sequence) -> Optional[str]:
    """Why ``ring`` [(x, y) m] is not a simple polygon, or None (the core's check)."""
    try:
        pts = [(float(p[0]), float(p[1])) for p in ring]
    except (TypeError, ValueError, IndexError):
        return "its vertices are not (x, y) pairs of numbers"
    return _ring_problem(pts)
