"""The named scenarios: each is a SimConfig preset (terrain, gait, motion, length).

Every scenario starts with ``stand_time`` = 2 s of standing still. Layouts are fixed; the rock
field, the slips and (for long_trot) the turns are drawn from the seed.
"""

from __future__ import annotations

import math

import numpy as np

from muse_graph.errors import ConfigError
from muse_graph.simulate.config import (
    GaitConfig,
    MotionConfig,
    SimConfig,
    TerrainConfig,
)

SCENARIOS: dict[str, str] = {
    "static": "300 s standing still on flat ground (attitude, bias and Allan-deviation tests)",
    "flat_trot": "30 s trot at 0.5 m/s on flat ground with three heading turns",
    "stairs_crawl": "60 s crawl at 0.12 m/s up 4 stairs (0.12 m x 0.30 m), over a landing, down 4",
    "rocks_slippery_trot": (
        "60 s trot at 0.3 m/s over a 3 m rock field (bumps 2-8 cm) from ~6 s, then a slippery "
        "sheet from ~16 s where stance feet slide at 0.1-0.5 m/s"
    ),
    "long_trot": "10 min trot at 0.5 m/s on flat ground with random turns (benchmarks, soak tests)",
}

_TROT_MOTION = {"bob_amplitude": 0.005, "roll_amplitude": 0.01, "pitch_amplitude": 0.005}


def scenario_config(name: str, seed: int = 0) -> SimConfig:
    """The preset SimConfig of scenario ``name``. Raises ConfigError for an unknown name."""
    if name == "static":
        return SimConfig(
            duration=300.0,
            gait=GaitConfig(gait="stand"),
            motion=MotionConfig(speed=0.0),
        )
    if name == "flat_trot":
        return SimConfig(
            duration=30.0,
            gait=GaitConfig(gait="trot", cycle_time=0.5, duty_factor=0.6),
            motion=MotionConfig(
                speed=0.5,
                turns=[
                    (7.0, math.pi / 2, 5.0),
                    (15.0, -math.pi / 3, 4.0),
                    (22.0, math.pi / 2, 5.0),
                ],
                **_TROT_MOTION,
            ),
        )
    if name == "stairs_crawl":
        return SimConfig(
            duration=60.0,
            gait=GaitConfig(gait="crawl", cycle_time=2.4, duty_factor=0.8, swing_height=0.06),
            motion=MotionConfig(
                speed=0.12,
                ramp_time=2.0,
                base_height=0.36,
                bob_amplitude=0.002,
                roll_amplitude=0.01,
                pitch_amplitude=0.003,
                sway_amplitude=0.02,
            ),
            terrain=TerrainConfig(stairs_start=0.9),
        )
    if name == "rocks_slippery_trot":
        return SimConfig(
            duration=60.0,
            gait=GaitConfig(gait="trot", cycle_time=0.5, duty_factor=0.6, swing_height=0.1),
            motion=MotionConfig(
                speed=0.3,
                turns=[(12.0, 0.3, 4.0), (24.0, -0.5, 5.0), (38.0, 0.4, 5.0), (50.0, -0.2, 4.0)],
                **_TROT_MOTION,
            ),
            terrain=TerrainConfig(rocks_start=1.3, rocks_length=3.0, slippery_start=4.3),
        )
    if name == "long_trot":
        rng = np.random.default_rng([seed, 7])
        turns: list[tuple[float, float, float]] = []
        t = 6.0
        while t < 600.0:
            dur = float(rng.uniform(3.0, 6.0))
            ang = float(rng.choice([-1.0, 1.0]) * rng.uniform(math.pi / 6, 2 * math.pi / 3))
            turns.append((t, ang, dur))
            t += dur + float(rng.uniform(8.0, 16.0))
        return SimConfig(
            duration=600.0,
            gait=GaitConfig(gait="trot", cycle_time=0.5, duty_factor=0.6),
            motion=MotionConfig(speed=0.5, turns=turns, **_TROT_MOTION),
        )
    raise ConfigError(f"unknown scenario {name!r}; choose one of: {', '.join(SCENARIOS)}")
