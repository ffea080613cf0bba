"""`frictiondamper simulate` streams: the same samples as one synthesis, clear exit codes (its bounded memory:
benchmarks/bench_simulate_memory.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import yaml

from frictiondamper_ros.scenario import parse_scenario, simulate, stream_chunks, synthesize, write_bag

from scenario_checks import SMALL, assert_same_recording


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "simulate", *args],
                          capture_output=True, text=True, timeout=300)


def test_blocks_join_into_the_whole_synthesis(tmp_path):
    # Two modes, a dropout, harmonics: block edges fall mid-segment; the samples are equal bit for bit.
    node = {**SMALL, "modes": [{"name": "a", "harmonics": [0.1]}, {"name": "b"}],
            "segments": [*SMALL["segments"], {"duration": 0.05, "dropout": True},
                         {"duration": 0.3, "modes": {"b": {"frequency": [4000.0, 3990.0], "amplitude": 80.0}}}]}
    scenario = parse_scenario(node)
    whole = synthesize(scenario)
    for block_chunks in (1, 7):
        streamed = list(stream_chunks(scenario, block_chunks=block_chunks))
        assert [truth for truth, _ in streamed] == list(whole.chunks)
        assert np.array_equal(np.concatenate([samples for _, samples in streamed]), whole.acceleration)
    simulate(scenario, tmp_path / "streamed")
    write_bag(whole, tmp_path / "whole")
    assert_same_recording(tmp_path / "streamed", tmp_path / "whole")


def test_exit_codes_and_messages(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**SMALL, "sample_rate": 10.0}))
    done = run_cli(str(bad), "-o", str(tmp_path / "bag"))
    assert done.returncode == 2 and "sample_rate must be" in done.stderr and not (tmp_path / "bag").exists()
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(SMALL))
    assert run_cli(str(good), "-o", str(tmp_path / "bag"), "--seed", "-1").returncode == 2
    assert run_cli(str(good), "-o", str(tmp_path / "bag")).returncode == 0
    again = run_cli(str(good), "-o", str(tmp_path / "bag"))
    assert again.returncode == 2 and "a bag already exists there (--overwrite replaces it)" in again.stderr
    assert "overwrite=True" not in again.stderr
    long = tmp_path / "long.yaml"
    long.write_text(yaml.safe_dump({**SMALL, "segments": [{"duration": 3600.0}] * 5}))
    # Said up front; stopped here by an unwritable output (a file where the bag directory should be).
    (tmp_path / "file").write_text("")
    done = run_cli(str(long), "-o", str(tmp_path / "file"))
    assert "18000 s" in done.stderr and "bounded memory" in done.stderr and done.returncode == 2
