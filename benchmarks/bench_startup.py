"""Start-up cost of the command line against a bare interpreter, side by side in one run (issue 24, item 3).

Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeats N]``. Each round runs, in a shuffled order,

- ``python -c pass`` (the baseline: the interpreter and site, nothing of the package),
- ``frictiondamper --version``, ``frictiondamper --help``,
- ``frictiondamper info bags/curve_squeal`` (a bundled bag: its own work is reading the metadata and the index),

each as a fresh process, timed by wall clock from spawn to exit. It prints each command's median, its median
minus the baseline's median and their ratio, and checks the targets: ``--version`` and ``--help`` within 0.15 s of
the baseline, ``info`` within 0.3 s. On this shared 2-core machine single runs are noisy, so the medians of the
interleaved rounds are compared, never one run against another run made at another time.

The ``frictiondamper`` console script next to this interpreter is used when installed (what a user runs), else
``python -m frictiondamper_ros.cli.main``. An installed package has its bytecode compiled (pip and colcon do it), an
editable checkout under ``PYTHONDONTWRITEBYTECODE`` recompiles every module at every start; so the commands run
with bytecode written to a temporary ``PYTHONPYCACHEPREFIX`` (filled by the warm-up round), unless
``--no-bytecode-cache`` asks for the environment as it is.

``--baseline-tree DIR`` adds the same three commands run from another source tree of the package (e.g. an older
commit unpacked by ``git archive``), as ``python -m frictiondamper_ros.cli.main`` with ``PYTHONPATH=DIR``: a before
and after in one run.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "curve_squeal"
#: Allowed start-up beyond the bare interpreter [s] (issue 24).
TARGETS = {"--version": 0.15, "--help": 0.15, "info": 0.30}


def command_line() -> list[str]:
    script = Path(sys.executable).with_name("frictiondamper")
    if script.exists():
        return [str(script)]
    found = shutil.which("frictiondamper")
    return [found] if found else [sys.executable, "-m", "frictiondamper_ros.cli.main"]


def cases(baseline: Path | None = None) -> dict[str, list[str]]:
    cli = command_line()
    table = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "--version": [*cli, "--version"],
        "--help": [*cli, "--help"],
        "info": [*cli, "info", str(BAG)],
    }
    if baseline is not None:  # PYTHONPATH is set for these by run_once
        old = [sys.executable, "-m", "frictiondamper_ros.cli.main"]
        table |= {"baseline --version": [*old, "--version"], "baseline --help": [*old, "--help"],
                  "baseline info": [*old, "info", str(BAG)]}
    return table


def run_once(argv: list[str], env: dict[str, str] | None = None, baseline: Path | None = None) -> float:
    cwd = None
    if baseline is not None and argv[1:3] == ["-m", "frictiondamper_ros.cli.main"]:
        # -m puts the working directory first on sys.path: run there, so that the baseline tree is what imports
        env, cwd = (dict(os.environ) if env is None else env) | {"PYTHONPATH": str(baseline)}, baseline
    start = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env, cwd=cwd)
    return time.perf_counter() - start


def measure(repeats: int, env: dict[str, str] | None = None, baseline: Path | None = None,
            seed: int = 0) -> dict[str, list[float]]:
    """Wall times of every case over ``repeats`` rounds, the order shuffled within each round."""
    table = cases(baseline)
    times: dict[str, list[float]] = {name: [] for name in table}
    order = list(table)
    rng = random.Random(seed)
    for name in order:  # one warm-up each: the first start after an edit also compiles .pyc files
        run_once(table[name], env, baseline)
    for _ in range(repeats):
        rng.shuffle(order)
        for name in order:
            times[name].append(run_once(table[name], env, baseline))
    return times


def report(times: dict[str, list[float]]) -> bool:
    base = statistics.median(times["python -c pass"])
    print(f"{'command':20s} {'median [s]':>10s} {'- pass [s]':>11s} {'ratio':>7s} {'target':>8s}")
    ok = True
    for name, samples in times.items():
        median = statistics.median(samples)
        extra = median - base
        target = TARGETS.get(name)
        verdict = ""
        if target is not None:
            verdict = f"<= {target:.2f}" + (" ok" if extra <= target else " MISSED")
            ok &= extra <= target
        print(f"{name:20s} {median:10.3f} {extra:11.3f} {median / base:7.2f} {verdict:>8s}")
    print(f"({len(times['python -c pass'])} interleaved rounds; commands: {' '.join(command_line())})")
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="interleaved rounds (default 15)")
    parser.add_argument("--no-bytecode-cache", action="store_true",
                        help="run under this environment's bytecode settings (e.g. PYTHONDONTWRITEBYTECODE)")
    parser.add_argument("--baseline-tree", type=Path, metavar="DIR",
                        help="also run the commands from this source tree of the package (before and after)")
    args = parser.parse_args()
    if args.no_bytecode_cache:
        print("bytecode: as this environment has it")
        return 0 if report(measure(args.repeats, baseline=args.baseline_tree)) else 1
    with tempfile.TemporaryDirectory(prefix="bench_startup_pyc_") as cache:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"} | {"PYTHONPYCACHEPREFIX": cache}
        print("bytecode: cached, as in an installed package")
        return 0 if report(measure(args.repeats, env, args.baseline_tree)) else 1


if __name__ == "__main__":
    sys.exit(main())
