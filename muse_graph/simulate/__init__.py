"""Synthetic quadruped recordings with exact ground truth (issue 3).

``simulate(scenario, duration=..., seed=..., noise=...)`` returns a Recording of one of the
scenarios in :data:`SCENARIOS`; with ``noise=False`` every sensor is ideal, so estimators can be
checked against the exact truth. See data/README.md ("Synthetic recordings") for the models.
"""

from muse_graph.simulate.config import SimConfig, apply_options, option_index
from muse_graph.simulate.core import World, build_world, record, simulate
from muse_graph.simulate.scenarios import SCENARIOS, scenario_config

__all__ = [
    "SCENARIOS",
    "SimConfig",
    "World",
    "apply_options",
    "build_world",
    "option_index",
    "record",
    "scenario_config",
    "simulate",
]
