"""Offline analysis on several processes gives exactly the plain pipeline's results."""

from __future__ import annotations

import gc
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.prefetch import PrefetchingPipeline, collector_paused
from frictiondamper_ros.replay import replay_offline, vibration_chunks

from replay_checks import BAGS, ROOT

BAG = ROOT / "bags" / "curve_squeal"


def messages(bag: Path) -> list[tuple[str, int, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.publish_time_ns, bytes(m.data))
            for m in BagReader(bag).messages(deserialize=False)]


def results(pipeline: MonitorPipeline, delay: float = 0.0) -> list:
    """Everything the results publish (predictions compare by identity, so their numbers are compared)."""
    out = []
    for chunk in vibration_chunks(BAG):
        out += [(r.kind, r.stamp_ns, r.level, r.message, r.key_values()) for r in pipeline.process_chunk(*chunk)]
        time.sleep(delay)
    return out


@pytest.mark.parametrize("name", BAGS)
def test_parallel_offline_replay_writes_the_same_messages(name, tmp_path):
    # Every bundled recording (two_modes_drift has a dropout: a stream restart the workers must follow too).
    one = replay_offline(ROOT / "bags" / name, tmp_path / "one", parallel=False)
    two = replay_offline(ROOT / "bags" / name, tmp_path / "two", parallel=True)
    assert messages(tmp_path / "one") == messages(tmp_path / "two")
    assert one == two


def test_windows_analysed_by_a_worker_are_used_and_identical():
    plain = results(MonitorPipeline(MonitorConfig()))
    # The main process is held back 2 ms per chunk, so the worker (no delay) surely runs ahead and claims windows.
    with PrefetchingPipeline(MonitorConfig(), lambda: vibration_chunks(BAG), parallel=True) as pipeline:
        prefetched = results(pipeline, delay=0.002)
    assert prefetched == plain
    windows = sum(r[0] == "window" for r in plain)
    assert pipeline.windows_from_worker >= windows // 2
    assert pipeline.predictions_from_worker > 0


def test_windows_that_do_not_match_are_computed_by_the_main_process():
    def other_samples():  # the worker sees different samples: every checksum differs
        for data, time_ns, dims, offset in vibration_chunks(BAG):
            yield np.asarray(data) * 2.0, time_ns, dims, offset

    plain = results(MonitorPipeline(MonitorConfig()))
    with PrefetchingPipeline(MonitorConfig(), other_samples, parallel=True) as pipeline:
        prefetched = results(pipeline, delay=0.002)
    assert prefetched == plain
    assert pipeline.windows_from_worker == 0


def test_a_failing_worker_is_reported_and_its_windows_computed(monkeypatch):
    from frictiondamper_ros import prefetch

    class Broken(MonitorPipeline):  # the worker's pipeline only: the main one derives from MonitorPipeline itself
        def analyse_window(self, samples):
            raise RuntimeError("estimator failed")

    monkeypatch.setattr(prefetch, "MonitorPipeline", Broken)
    plain = results(MonitorPipeline(MonitorConfig()))
    with (pytest.warns(RuntimeWarning, match="worker stopped early.*RuntimeError: estimator failed"),
          PrefetchingPipeline(MonitorConfig(), lambda: vibration_chunks(BAG), parallel=True) as pipeline):
        prefetched = results(pipeline)
    assert prefetched == plain
    assert pipeline.windows_from_worker == 0


def test_a_recording_the_worker_cannot_read_ends_it_quietly():
    def broken():
        raise OSError("cannot open the recording")
        yield  # a generator

    plain = results(MonitorPipeline(MonitorConfig()))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning: the main process reads (and would report) the same chunks
        with PrefetchingPipeline(MonitorConfig(), broken, parallel=True) as pipeline:
            prefetched = results(pipeline)
    assert prefetched == plain
    assert pipeline.windows_from_worker == 0


def test_cli_offline_replay_in_one_process_or_two(tmp_path):
    from frictiondamper_ros.cli.main import main

    assert main(["replay", str(BAG), "--offline", "-o", str(tmp_path / "one"), "--single-process", "-q"]) == 0
    assert main(["replay", str(BAG), "--offline", "-o", str(tmp_path / "two"), "-q"]) == 0
    assert messages(tmp_path / "one") == messages(tmp_path / "two")


def test_a_silent_worker_is_given_up(monkeypatch):
    from frictiondamper_ros import prefetch

    monkeypatch.setattr(prefetch, "WORKER_TIMEOUT", 0.5)

    def hanging():
        time.sleep(60)  # a worker stuck before its first window
        yield from vibration_chunks(BAG)

    plain = results(MonitorPipeline(MonitorConfig()))
    start = time.monotonic()
    with (pytest.warns(RuntimeWarning, match="silent for 0.5 s"),
          PrefetchingPipeline(MonitorConfig(), hanging, parallel=True) as pipeline):
        prefetched = results(pipeline)
    assert time.monotonic() - start < 30
    assert prefetched == plain
    assert pipeline.windows_from_worker == 0


@pytest.mark.parametrize("block", [1, 16, 37])
def test_recordings_longer_than_a_block(block, monkeypatch):
    # 149 windows in blocks of `block`: the worker moves on block by block and meets the main process in each.
    from frictiondamper_ros import prefetch

    monkeypatch.setattr(prefetch, "BLOCK", block)
    plain = results(MonitorPipeline(MonitorConfig()))
    with PrefetchingPipeline(MonitorConfig(), lambda: vibration_chunks(BAG), parallel=True) as pipeline:
        prefetched = results(pipeline, delay=0.001)
    assert prefetched == plain
    assert pipeline.windows_from_worker > 0


@pytest.mark.parametrize("parallel", [False, True])
def test_a_replay_leaves_no_reference_cycles(parallel, tmp_path):
    # Offline replay turns the collector's automatic passes off: that is free only while nothing makes cycles.
    bag = ROOT / "bags" / "two_modes_drift"
    replay_offline(bag, tmp_path / "warm", parallel=parallel)  # first use: lazy imports make their own cycles
    gc.collect()
    enabled = gc.isenabled()
    with collector_paused():
        assert not gc.isenabled()
        replay_offline(bag, tmp_path / "out", parallel=parallel)
        assert gc.collect() == 0
    assert gc.isenabled() == enabled
