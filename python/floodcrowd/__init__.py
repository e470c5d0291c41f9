"""floodcrowd: crowd evacuation in flowing floodwater.

Water is 3D SPH (the paper's WCSPH, SPEC §S3) computed by a Rust core; this
package loads scenarios, runs them, writes run directories and validates the
water against published data.

Quick start::

    import floodcrowd
    sim = floodcrowd.Simulation.from_scenario("scenarios/dam_break.toml")
    sim.run(until=0.2)
    x = sim.water.positions          # [(N, 3) f32] in m
"""

from floodcrowd._floodcrowd import World, __version__
from floodcrowd.errors import BlowUpError, FloodcrowdError, ScenarioError, SceneTooLargeError
from floodcrowd.scenario import Scenario, load_scenario
from floodcrowd.simulation import Simulation, WaterView

__all__ = [
    "__version__",
    "World",
    "Simulation",
    "WaterView",
    "Scenario",
    "load_scenario",
    "FloodcrowdError",
    "ScenarioError",
    "BlowUpError",
    "SceneTooLargeError",
]
