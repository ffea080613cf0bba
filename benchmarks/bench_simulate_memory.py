"""Peak resident memory of ``frictiondamper simulate``: a 1 s and a 60 s recording of the same tone.

Each run is a fresh interpreter (``resource.getrusage`` ru_maxrss of the child). Streaming synthesis holds one
block at a time, so the 60 s recording (3.1 M samples at 51.2 kHz) should cost no more than the 1 s one plus a few
MB; held whole (float64 signal, noise, phases, mode states) it was ~270 MB more. Prints both peaks and the
difference against the 40 MB the test suite used to assert (a memory figure belongs here, not in a test).

Run: ``.venv/bin/python benchmarks/bench_simulate_memory.py``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

SCENARIO = {
    "name": "tone", "start_time": "2026-01-01T00:00:00Z", "seed": 4, "squeal_threshold": 20.0,
    "rolling_noise": {"rms": 2.0, "corner_frequency": 1500.0}, "sensor_noise_rms": 0.1,
    "modes": [{"name": "a", "harmonics": [0.1]}],
}
BOUND_MB = 40.0


def peak_rss_mb(scenario_file: Path, out: Path) -> float:
    """Peak resident memory [MB] of one `frictiondamper simulate` run in a fresh interpreter."""
    code = ("import resource, sys\nfrom frictiondamper_ros.cli.main import main\n"
            f"assert main(['simulate', {str(scenario_file)!r}, '-o', {str(out)!r}]) == 0\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=True)
    return float(done.stdout.split()[-1])


def main() -> int:
    with tempfile.TemporaryDirectory() as scratch:
        peaks = {}
        for duration in (1.0, 60.0):
            node = {**SCENARIO, "segments": [{"duration": duration,
                                              "modes": {"a": {"frequency": 3000.0, "amplitude": 300.0}}}]}
            path = Path(scratch) / f"{duration:g}.yaml"
            path.write_text(yaml.safe_dump(node))
            peaks[duration] = peak_rss_mb(path, Path(scratch) / f"bag_{duration:g}")
    growth = peaks[60.0] - peaks[1.0]
    print(f"peak RSS: 1 s recording {peaks[1.0]:.1f} MB, 60 s recording {peaks[60.0]:.1f} MB; "
          f"{growth:+.1f} MB for 59 s more ({'within' if growth < BOUND_MB else 'OVER'} {BOUND_MB:g} MB)")
    return 0 if growth < BOUND_MB else 1


if __name__ == "__main__":
    sys.exit(main())
