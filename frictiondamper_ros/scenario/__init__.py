"""Squeal scenario simulator: synthetic wheel-vibration recordings with ground truth.

:mod:`.spec` reads the scenario YAML files, :mod:`.simulator` synthesizes the accelerometer signal and the truth
and writes them as a rosbag2 MCAP bag.
"""

from frictiondamper_ros.scenario.simulator import (
    ChunkTruth,
    SimulationSummary,
    Synthesis,
    simulate,
    stream_chunks,
    synthesize,
    write_bag,
)
from frictiondamper_ros.scenario.spec import Scenario, load_scenario, parse_scenario

__all__ = [
    "ChunkTruth",
    "Scenario",
    "SimulationSummary",
    "Synthesis",
    "load_scenario",
    "parse_scenario",
    "simulate",
    "stream_chunks",
    "synthesize",
    "write_bag",
]
