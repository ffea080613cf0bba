"""What the scenario tests share: a small scenario and the comparison of two recordings of one scenario."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagReader

#: A scenario of half a second with one mode: a squeal that grows, then holds while its frequency drifts.
SMALL = {
    "name": "small",
    "start_time": "2026-01-01T00:00:00Z",
    "seed": 4,
    "squeal_threshold": 20.0,
    "rolling_noise": {"rms": 2.0, "corner_frequency": 1500.0},
    "sensor_noise_rms": 0.1,
    "modes": [{"name": "a", "harmonics": [0.1]}],
    "segments": [
        {"duration": 0.1},
        {"duration": 0.2, "modes": {"a": {"frequency": 3000.0, "amplitude": [5.0, 300.0], "growth": "exponential"}}},
        {"duration": 0.2, "modes": {"a": {"frequency": [3000.0, 3010.0], "amplitude": 300.0}}},
    ],
}


def assert_same_recording(a: Path, b: Path) -> None:
    """Two recordings of one scenario hold the same messages: every deterministic byte equal, the samples and the
    truth numbers equal to within what floating point may differ by between machines.

    The samples are sums of vectorised numpy and scipy math (sin, exp, an IIR filter), which is not bit-identical
    across CPUs (SIMD paths): a few float64 ulps, at most one float32 ulp (6e-8 relative) once stored. 1e-6 of the
    recording's peak is ~16 float32 ulps of the peak and still >100x below the sensor noise (0.1-0.3 m/s² RMS),
    so nothing a test or an estimate can see. Bools, times, layouts, metadata and schemas are compared exactly.
    """
    names = (a.name, b.name)
    metadata = [(bag / "metadata.yaml").read_text().replace(f"{bag.name}_0.mcap", "X_0.mcap") for bag in (a, b)]
    assert metadata[0] == metadata[1], names
    ours, theirs = (list(BagReader(bag).messages(deserialize=False)) for bag in (a, b))
    assert [(m.topic, m.type_name, m.log_time_ns, m.publish_time_ns) for m in ours] == [
        (m.topic, m.type_name, m.log_time_ns, m.publish_time_ns) for m in theirs], names
    samples = [[], []]
    for one, other in zip(ours, theirs, strict=True):
        if one.type_name == "std_msgs/msg/Float32MultiArray":
            for side, message in enumerate((one, other)):
                chunk = cdr.decode_float32_multi_array(message.data)
                samples[side].append(chunk.data)
                assert bytes(message.data)[:len(message.data) - chunk.data.nbytes] == bytes(
                    one.data)[:len(one.data) - chunk.data.nbytes]  # encapsulation, layout, padding: exact
        elif one.type_name == "std_msgs/msg/Float64":
            # Truth numbers from the same vectorised math: 1e-12 relative, far from any physical difference.
            x, y = cdr.decode_float64(one.data), cdr.decode_float64(other.data)
            assert (math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, rel=1e-12, abs=1e-300), (one.topic, x, y)
        else:
            assert bytes(one.data) == bytes(other.data), one.topic
    if samples[0]:
        x, y = np.concatenate(samples[0]), np.concatenate(samples[1])
        peak = float(np.max(np.abs(x)))
        assert np.max(np.abs(x.astype(float) - y)) <= 1e-6 * peak, names
