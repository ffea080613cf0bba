"""A synthetic fleet archive: many short curve-squeal recordings in ``train/day/wheel`` folders, with ground truth.

For fleet-analysis tests and benchmarks. Recording ``i`` of :func:`write_archive` is the ``curve_squeal``
scenario's shape (rolling, exponential onset, steady squeal with drift and modulation, decay, rolling) stretched
to ``duration``; its squeal frequency and amplitude vary with ``i`` (one in four does not squeal), its seed is
``seed + i``, and its start time moves on by one day per ``wheels_per_day`` recordings.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from frictiondamper_ros.scenario.simulator import synthesize, write_bag
from frictiondamper_ros.scenario.spec import Scenario, parse_scenario

#: Squeal frequencies [Hz] the recordings cycle through (axial wheel modes (0,3) .. (0,6) of a 920 mm wheel).
FREQUENCIES = (2120.0, 3215.0, 4890.0, 6350.0)
_START = 1_772_438_400  # 2026-03-02T08:00:00Z [s]


@dataclass(frozen=True)
class ArchiveRecording:
    """One recording written by :func:`write_archive` and its truth."""

    path: Path
    squeal_frequency: float | None  # Hz; None when it does not squeal
    duration: float  # s


def fleet_scenario(index: int, duration: float = 6.0, seed: int = 0) -> Scenario:
    """The scenario of recording ``index`` of a synthetic archive (see the module docstring)."""
    frequency = FREQUENCIES[index % len(FREQUENCIES)]
    squeals = index % 4 != 3
    amplitude = 300.0 + 100.0 * (index % 5)  # m/s²
    quiet, onset, steady, decay = 0.25 * duration, 0.05 * duration, 0.5 * duration, 0.05 * duration
    segments: list[dict] = [{"duration": quiet}]
    if squeals:
        segments += [
            {"duration": onset, "modes": {"axial": {"frequency": frequency, "amplitude": [5.0, amplitude],
                                                    "growth": "exponential"}}},
            {"duration": steady, "modes": {"axial": {"frequency": [frequency, frequency * 1.008],
                                                     "amplitude": amplitude, "modulation_depth": 0.15,
                                                     "modulation_frequency": 1.3}}},
            {"duration": decay, "modes": {"axial": {"frequency": frequency * 1.008, "amplitude": [amplitude, 2.0],
                                                    "growth": "exponential"}}},
        ]
    segments.append({"duration": duration - sum(segment["duration"] for segment in segments)})
    return parse_scenario({
        "name": f"fleet_{index:05d}", "start_time": _START + 86_400 * (index // 8) + 60 * index, "seed": seed + index,
        "sample_rate": 51200.0, "chunk_samples": 1024, "squeal_threshold": 5.0,
        "rolling_noise": {"rms": 3.0, "corner_frequency": 1500.0, "order": 2}, "sensor_noise_rms": 0.3,
        "modes": [{"name": "axial", "harmonics": [0.12, 0.04]}], "segments": segments,
    }, source=f"fleet recording {index}")


def write_archive(folder: str | os.PathLike[str], count: int, duration: float = 6.0, *, seed: int = 0,
                  wheels_per_day: int = 8) -> list[ArchiveRecording]:
    """Write ``count`` recordings of ``duration`` seconds as bag directories
    ``folder/train<k>/day<d>/wheel<w>``; returns them in index order."""
    written = []
    for index in range(count):
        day, wheel = divmod(index, wheels_per_day)
        path = Path(folder) / f"train{day % 2}" / f"day{day:03d}" / f"wheel{wheel:02d}"
        scenario = fleet_scenario(index, duration, seed)
        write_bag(synthesize(scenario), path)
        squeals = index % 4 != 3
        written.append(ArchiveRecording(path, FREQUENCIES[index % len(FREQUENCIES)] if squeals else None, duration))
    return written
