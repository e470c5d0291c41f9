"""Small pure-Python polygon checks used by scenario validation (the core checks
the same things again when it builds the world)."""

from __future__ import annotations

from typing import Optional, Sequence


def _orient(p, q, r) -> float:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _on_segment(p, q, r) -> bool:
    return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])


def segments_intersect(a, b, c, d) -> bool:
    """Closed segments a-b and c-d touch or cross."""
    d1, d2, d3, d4 = _orient(c, d, a), _orient(c, d, b), _orient(a, b, c), _orient(a, b, d)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return (d1 == 0 and _on_segment(c, d, a)) or (d2 == 0 and _on_segment(c, d, b)) or (d3 == 0 and _on_segment(a, b, c)) or (d4 == 0 and _on_segment(a, b, d))


def signed_area(ring: Sequence) -> float:
    """Signed area [m²], positive counter-clockwise."""
    n = len(ring)
    return 0.5 * sum(ring[i][0] * ring[(i + 1) % n][1] - ring[(i + 1) % n][0] * ring[i][1] for i in range(n))


def ring_problem(ring: Sequence) -> Optional[str]:
    """Why ``ring`` is not a simple polygon, or None."""
    ring = list(ring)
    if len(ring) > 1 and tuple(ring[0]) == tuple(ring[-1]):
        ring = ring[:-1]
    n = len(ring)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    if abs(signed_area(ring)) < 1e-12:
        return "it has zero area (degenerate)"
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if segments_intersect(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]):
                return f"edges {i} and {j} intersect (it is self-intersecting)"
    return None
