"""Start-up cost of the command line against a bare interpreter, side by side in one run (issue 24, item 3).

Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeats N]``. Each round runs, in a shuffled order,

- ``python -c pass`` (the baseline: the interpreter and site, nothing of the package),
- ``frictiondamper --version``, ``frictiondamper --help``,
- ``frictiondamper info bags/curve_squeal`` (a bundled bag: its own work is reading the metadata and the index),
- ``frictiondamper record -o BAG --duration 0.1 /vibration``: rclpy and a node, 0.1 s of recording a topic nobody
  publishes, its parameter probe (no monitor on the graph: run it in a ROS_DOMAIN_ID of your own, with
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), the bag closed and rclpy shut down,
- ``record until node``: the same command in ``python -c``, stopped where it would start its node (what the recorder
  imports before it records, no DDS),

each as a fresh process, timed by wall clock from spawn to exit, its peak resident memory (``ru_maxrss``) taken from
``wait4``: Linux counts it from the fork, so it is never below this script's own peak (printed with the table), and
the commands lighter than that show that floor. It prints each command's median time, that minus the baseline's
median and their ratio, the median peak memory, and checks the targets: ``--version`` and ``--help`` within 0.15 s
of the baseline, ``info`` within 0.3 s. ``record`` has no target: set beside the baseline tree's, its line shows
what the recorder's start-up costs (the rest of the run is the same in both). On this shared 2-core machine single
runs are noisy, so the medians of the interleaved rounds are compared, never one run against another run made at
another time.

The ``frictiondamper`` console script next to this interpreter is used when installed (what a user runs), else
``python -m frictiondamper_ros.cli.main``. An installed package has its bytecode compiled (pip and colcon do it), an
editable checkout under ``PYTHONDONTWRITEBYTECODE`` recompiles every module at every start; so the commands run
with bytecode written to a temporary ``PYTHONPYCACHEPREFIX`` (filled by the warm-up round), unless
``--no-bytecode-cache`` asks for the environment as it is.

``--baseline-tree DIR`` adds the same five commands run from another source tree of the package (e.g. an older
commit unpacked by ``git archive``), as ``python -m frictiondamper_ros.cli.main`` (or ``-c``) with ``PYTHONPATH=DIR``:
a before and after in one run.
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))  # test/record_start.py
from record_start import record_until_node

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "curve_squeal"
#: ``record``'s arguments after ``-o BAG``: a short recording of a topic nobody publishes, replaced at every run.
RECORD = ["--overwrite", "--duration", "0.1", "-q", "/vibration"]
#: Allowed start-up beyond the bare interpreter [s] (issue 24).
TARGETS = {"--version": 0.15, "--help": 0.15, "info": 0.30}


def command_line() -> list[str]:
    script = Path(sys.executable).with_name("frictiondamper")
    if script.exists():
        return [str(script)]
    found = shutil.which("frictiondamper")
    return [found] if found else [sys.executable, "-m", "frictiondamper_ros.cli.main"]


def cases(scratch: Path, baseline: Path | None = None) -> dict[str, list[str]]:
    """Each case's command line; ``record`` writes its bag under ``scratch``."""
    cli = command_line()
    table = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "--version": [*cli, "--version"],
        "--help": [*cli, "--help"],
        "info": [*cli, "info", str(BAG)],
        "record": [*cli, "record", "-o", str(scratch / "record"), *RECORD],
        "record until node": [sys.executable, "-c", record_until_node(str(scratch / "never_written"))],
    }
    if baseline is not None:  # run_once sets PYTHONPATH for these
        old = [sys.executable, "-m", "frictiondamper_ros.cli.main"]
        table |= {"baseline --version": [*old, "--version"], "baseline --help": [*old, "--help"],
                  "baseline info": [*old, "info", str(BAG)],
                  "baseline record": [*old, "record", "-o", str(scratch / "baseline_record"), *RECORD],
                  "baseline record until node": table["record until node"]}
    return table


class Run(NamedTuple):
    """One start of a command: wall time from spawn to exit [s] and peak resident memory [MB]."""

    seconds: float
    peak_rss: float


def run_once(argv: list[str], env: dict[str, str] | None = None, baseline: Path | None = None) -> Run:
    """Run ``argv`` once; from the source tree ``baseline`` when given."""
    cwd = None
    if baseline is not None:
        # -m and -c put the working directory first on sys.path: run there, so that the baseline tree is what imports
        env, cwd = (dict(os.environ) if env is None else env) | {"PYTHONPATH": str(baseline)}, baseline
    start = time.perf_counter()
    child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=cwd)
    _, status, usage = os.wait4(child.pid, 0)  # the child's own rusage, not the sum over all children
    seconds = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise subprocess.CalledProcessError(child.returncode, argv)
    return Run(seconds, usage.ru_maxrss / 1024)  # ru_maxrss is in KiB on Linux


def measure(repeats: int, scratch: Path, env: dict[str, str] | None = None, baseline: Path | None = None,
            seed: int = 0) -> dict[str, list[Run]]:
    """Every case's runs over ``repeats`` rounds, the order shuffled within each round."""
    table = cases(scratch, baseline)
    runs: dict[str, list[Run]] = {name: [] for name in table}
    order = list(table)
    rng = random.Random(seed)
    tree = {name: baseline if name.startswith("baseline ") else None for name in table}
    for name in order:  # one warm-up each: the first start after an edit also compiles .pyc files
        run_once(table[name], env, tree[name])
    for _ in range(repeats):
        rng.shuffle(order)
        for name in order:
            runs[name].append(run_once(table[name], env, tree[name]))
    return runs


def report(runs: dict[str, list[Run]]) -> bool:
    base = statistics.median(run.seconds for run in runs["python -c pass"])
    print(f"{'command':26s} {'median [s]':>10s} {'- pass [s]':>11s} {'ratio':>7s} {'peak RSS [MB]':>14s} "
          f"{'target':>8s}")
    ok = True
    for name, samples in runs.items():
        median = statistics.median(run.seconds for run in samples)
        rss = statistics.median(run.peak_rss for run in samples)
        extra = median - base
        target = TARGETS.get(name)
        verdict = ""
        if target is not None:
            verdict = f"<= {target:.2f}" + (" ok" if extra <= target else " MISSED")
            ok &= extra <= target
        print(f"{name:26s} {median:10.3f} {extra:11.3f} {median / base:7.2f} {rss:14.1f} {verdict:>8s}")
    floor = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"({len(runs['python -c pass'])} interleaved rounds; commands: {' '.join(command_line())}; peak RSS "
          f"counts from the fork: at least this script's {floor:.1f} MB)")
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="interleaved rounds (default 15)")
    parser.add_argument("--no-bytecode-cache", action="store_true",
                        help="run under this environment's bytecode settings (e.g. PYTHONDONTWRITEBYTECODE)")
    parser.add_argument("--baseline-tree", type=Path, metavar="DIR",
                        help="also run the commands from this source tree of the package (before and after)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_startup_") as scratch:
        if args.no_bytecode_cache:
            print("bytecode: as this environment has it")
            return 0 if report(measure(args.repeats, Path(scratch), baseline=args.baseline_tree)) else 1
        cache = Path(scratch) / "pyc"
        env = ({k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
               | {"PYTHONPYCACHEPREFIX": str(cache)})
        print("bytecode: cached, as in an installed package")
        return 0 if report(measure(args.repeats, Path(scratch), env, args.baseline_tree)) else 1


if __name__ == "__main__":
    sys.exit(main())
