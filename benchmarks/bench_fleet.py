"""Fleet-analysis benchmark: throughput on a local Dask cluster with 1 and 2 workers, and Dask's overhead.

Run: ``.venv/bin/python benchmarks/bench_fleet.py [--recordings 16] [--duration 30] [--archive DIR]``

A synthetic archive (:func:`frictiondamper_ros.scenario.fleet.write_archive`, kept in ``--archive`` for reuse) is
analysed three ways, each from scratch:

- ``sequential``: :func:`analyse_recording` on each recording, one after another in this process, no Dask, no
  Parquet (the analysis itself);
- ``tasks in-process``: the fleet task (:func:`analyse_for_fleet`: hash, analysis, Parquet) on each recording in
  this process, no Dask;
- ``fleet, 1 worker`` and ``fleet, 2 workers``: :func:`analyse_fleet` on a loopback LocalCluster (``force``, a new
  results directory), i.e. hashing, analysis and Parquet output per recording, the cluster already started (its
  start-up is printed apart).

Each is timed ``--repeat`` times (best kept), the sequential pass after one warm-up analysis (so that it does
not pay the process's first-use costs the workers pay before their first timed task no more than it does).
Throughput is recording-seconds per wall-second. Targets: 2 workers >= 1.8x one worker (on 2 free CPUs), and
Dask's overhead (1-worker fleet against the tasks in-process) <= 5 % of the work; the cost of the results
(hash and Parquet: tasks in-process against sequential) is printed apart, and the whole of both. The machine
is shared: the load average is printed with the figures; compare runs made under the same load.

The workers run with :data:`~frictiondamper_ros.analysis.fleet.LOCAL_WORKER_CONFIG` (statistical profiler off,
slower event-loop tick and system monitor): with Dask's defaults the task itself ran 11-12 % slower in the worker
than in this process, its thread losing the GIL to the profiler and the event loop (measured in that constant's
comment). A worker's first task is not colder than the others in practice (start_client imports the pipeline
there first; per-task times of a fresh worker's first and later passes differ by the noise only).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from frictiondamper_ros.analysis import analyse_recording
from frictiondamper_ros.analysis.archive import find_recordings
from frictiondamper_ros.analysis.fleet import (
    FleetSettings,
    analyse_fleet,
    analyse_for_fleet,
    close_client,
    start_client,
)
from frictiondamper_ros.scenario.fleet import write_archive

TARGET_SPEED_UP = 1.8
TARGET_OVERHEAD = 0.05


def _archive(folder: Path, count: int, duration: float) -> list:
    marker = folder / f".complete-{count}x{duration:g}"
    if not marker.is_file():
        shutil.rmtree(folder, ignore_errors=True)
        started = time.perf_counter()
        write_archive(folder, count, duration)
        marker.write_text("")
        print(f"archive: {count} x {duration:g} s written in {time.perf_counter() - started:.1f} s to {folder}")
    return find_recordings([folder])


def _fleet(recordings: list, workers: int, scratch: Path) -> tuple[float, float, float]:
    """(wall s, recording s, cluster start-up s) of one forced fleet run with ``workers`` workers."""
    started = time.perf_counter()
    client = start_client(workers=workers)
    client.wait_for_workers(workers)
    startup = time.perf_counter() - started
    try:
        out = Path(tempfile.mkdtemp(dir=scratch))
        run = analyse_fleet(recordings, FleetSettings(out, force=True), client)
    finally:
        close_client(client)
    assert run.progress.failed == 0, [row["error"] for row in run.rows if row["error"]]
    return run.wall_s, run.progress.recording_seconds, startup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--recordings", type=int, default=16)
    parser.add_argument("--duration", type=float, default=30.0, help="seconds per recording")
    parser.add_argument("--repeat", type=int, default=2, help="timings of each kind, best kept")
    parser.add_argument("--archive", type=Path, default=Path(tempfile.gettempdir()) / "frictiondamper_bench_fleet")
    args = parser.parse_args()
    recordings = _archive(args.archive, args.recordings, args.duration)
    scratch = Path(tempfile.mkdtemp(prefix="bench_fleet_"))
    try:
        load = os.getloadavg()
        analyse_recording(recordings[0].path)  # warm-up
        timings: dict[str, list] = {"sequential": [], "tasks": [], "one": [], "two": []}
        for _ in range(args.repeat):
            started = time.perf_counter()
            recording_s = 0.0
            for recording in recordings:
                analysis = analyse_recording(recording.path)
                recording_s += (analysis.end_time_ns - analysis.start_time_ns) / 1e9
            timings["sequential"].append(time.perf_counter() - started)
            settings = FleetSettings(Path(tempfile.mkdtemp(dir=scratch)), force=True)
            (settings.output / "windows").mkdir()
            started = time.perf_counter()
            for recording in recordings:
                assert analyse_for_fleet(recording, settings)["status"] == "analysed"
            timings["tasks"].append(time.perf_counter() - started)
            timings["one"].append(_fleet(recordings, 1, scratch))
            timings["two"].append(_fleet(recordings, 2, scratch))
        load_after = os.getloadavg()
        sequential, tasks = min(timings["sequential"]), min(timings["tasks"])
        one, one_s, startup_one = min(timings["one"])
        two, two_s, startup_two = min(timings["two"])
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    assert abs(one_s - recording_s) < 1e-6 and abs(two_s - recording_s) < 1e-6
    print(f"{len(recordings)} recordings, {recording_s:.0f} recording-s, best of {args.repeat}; "
          f"{os.cpu_count()} CPUs, load average "
          f"{load[0]:.2f} before, {load_after[0]:.2f} after")
    for label, wall in (("sequential, no Dask", sequential), ("tasks in-process", tasks), ("fleet, 1 worker", one),
                        ("fleet, 2 workers", two)):
        print(f"  {label:20s} {wall:7.2f} s  {recording_s / wall:8.1f} recording-s/s")
    print(f"  cluster start-up     {startup_one:.2f} s (1 worker), {startup_two:.2f} s (2 workers), not counted above")
    speed_up, overhead = one / two, (one - tasks) / tasks
    print(f"speed-up 2 vs 1 worker: {speed_up:.2f}x (target >= {TARGET_SPEED_UP}x: "
          f"{'met' if speed_up >= TARGET_SPEED_UP else 'not met'})")
    print(f"Dask overhead (1 worker vs tasks in-process): {100 * overhead:+.1f} % of the work (target <= "
          f"{100 * TARGET_OVERHEAD:.0f} %: {'met' if overhead <= TARGET_OVERHEAD else 'not met'})")
    print(f"results cost (hash + Parquet: tasks in-process vs sequential): {100 * (tasks / sequential - 1):+.1f} %; "
          f"whole fleet (1 worker vs sequential): {100 * (one / sequential - 1):+.1f} %")


if __name__ == "__main__":
    main()
