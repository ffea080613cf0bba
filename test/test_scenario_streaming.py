"""`frictiondamper simulate` streams: bounded memory, the same samples as one synthesis, clear exit codes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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


def peak_rss_mb(scenario_file: Path, out: Path) -> float:
    """Peak resident memory [MB] of one `frictiondamper simulate` run in a fresh interpreter."""
    code = ("import resource, sys\nfrom frictiondamper_ros.cli.main import main\n"
            f"assert main(['simulate', {str(scenario_file)!r}, '-o', {str(out)!r}]) == 0\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    return float(done.stdout.split()[-1])


def test_memory_does_not_grow_with_the_duration(tmp_path):
    short, long = ({**SMALL, "segments": [{"duration": duration, "modes": {"a": {"frequency": 3000.0,
                                                                                 "amplitude": 300.0}}}]}
                   for duration in (1.0, 60.0))
    for name, node in (("short", short), ("long", long)):
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(node))
    baseline = peak_rss_mb(tmp_path / "short.yaml", tmp_path / "short")
    peak = peak_rss_mb(tmp_path / "long.yaml", tmp_path / "long")
    # 60 s is 3.1 M samples: held whole (float64 signal, noise, phases, mode states) that was ~270 MB more.
    assert peak - baseline < 40, (baseline, peak)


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
