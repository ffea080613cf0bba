"""Monitor pipeline results that several tests check from different sides (outputs, status)."""

from __future__ import annotations

import numpy as np

from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline


def squeal_results():
    """Windows of a pipeline fed a strong tone (squeal from the second window on) plus one rejected chunk."""
    config = MonitorConfig()
    pipeline = MonitorPipeline(config)
    rate, chunk = config.sample_rate, 1024
    t = np.arange(16 * chunk) / rate
    samples = (300.0 * np.sin(2 * np.pi * 3200.0 * t) + np.random.default_rng(5).normal(0, 1, t.size))
    results = []
    for k in range(16):
        results += pipeline.process_chunk(samples[k * chunk:(k + 1) * chunk].astype(np.float32),
                                          1_700_000_000_000_000_000 + round((k + 1) * chunk / rate * 1e9))
    results += pipeline.process_chunk(np.array([np.nan], dtype=np.float32), 1_700_000_001_000_000_000)
    assert any(r.publishable for r in results) and any(not r.publishable for r in results)
    return results
