"""Writes tests/data/anuga_dam.sww, the small ANUGA result that
tests/test_flood_file.py reads (run once with ANUGA 4.1.0, e.g. the venv of
benchmarks/swe_vs_anuga.py: benchmarks/.venv-anuga/bin/python tests/data/make_anuga_sww.py).

A 200 m x 100 m floodplain sloping gently east, a 1 m reservoir on its west
quarter released at t = 0, reflective walls, Manning 0.03; 60 s stored every
10 s. Coordinates are offset by (xllcorner, yllcorner) = (1000, 2000) so that
the reader's georeference is tested too."""

from pathlib import Path

import anuga
import numpy as np

here = Path(__file__).parent
domain = anuga.rectangular_cross_domain(20, 10, len1=200.0, len2=100.0, origin=(0.0, 0.0))
domain.set_name("anuga_dam")
domain.set_datadir(str(here))
domain.geo_reference = anuga.Geo_reference(zone=-1, xllcorner=1000.0, yllcorner=2000.0)
domain.set_quantity("elevation", lambda x, y: -0.001 * x)
domain.set_quantity("friction", 0.03)
domain.set_quantity("stage", lambda x, y: np.where(x < 50.0, 1.0, -0.001 * x))
wall = anuga.Reflective_boundary(domain)
domain.set_boundary({"left": wall, "right": wall, "top": wall, "bottom": wall})
for _ in domain.evolve(yieldstep=10.0, finaltime=60.0):
    pass
