"""Fleet-analysis benchmark: throughput on a local Dask cluster with 1 and 2 workers, and Dask's overhead.

Run: ``.venv/bin/python benchmarks/bench_fleet.py [--recordings 16] [--duration 30] [--repeat 3] [--archive DIR]``

A synthetic archive (:func:`frictiondamper_ros.scenario.fleet.write_archive`, kept in ``--archive`` for reuse) is
analysed four ways:

- ``sequential``: :func:`analyse_recording` on each recording, one after another in one plain process (no Dask,
  no Parquet: the analysis itself);
- ``tasks in-process``: the fleet task (:func:`analyse_for_fleet`: hash, analysis, Parquet) on each recording,
  one after another in that plain process, no Dask;
- ``fleet, 1 worker`` and ``fleet, 2 workers``: :func:`analyse_fleet`, the driver as the CLI runs it (lazy
  submission, summary file), on a loopback LocalCluster started beforehand (its start-up is printed apart).

This machine's speed drifts by 10-30 % over tens of seconds (other VMs on the host: the same 16 tasks in one
process took 12.3-14.5 s in some runs and 17.6-19.3 s a few minutes later), so kinds timed one after the other
over the whole archive, or even over blocks of four recordings, measure the drift as much as Dask (block figures
of one run: the plain analysis slower than the plain tasks, which do more). The overhead is therefore measured in
two parts, each with the drift cancelled:

- **in the worker**: each recording is analysed by the plain task, then by the same task on the 1-worker cluster
  (the order alternating), one at a time, ``--repeat`` times over the archive; the time each task measures inside
  itself (``analysis_s``) is summed per kind. Their ratio is what running inside a Dask worker costs the work.
- **around the task**: a pipelined 1-worker ``analyse_fleet`` of the whole archive (the driver as the CLI runs it:
  lazy submission, transfers, the summary file); its wall time beyond the sum of its tasks' ``analysis_s`` is
  what the scheduler and the driver add.

Dask's overhead is the product of both, less one. The speed-up is the 2-worker against the 1-worker pipelined
``analyse_fleet`` of the whole archive, ``--repeat`` times alternately (both Dask, so the ratio is taken per
pair), the clusters started beforehand (their start-up is printed apart).

The two in-process kinds run in a child process that imports no Dask (a spawned ``ProcessPoolExecutor`` of one,
timed inside it): this process hosts both clusters' schedulers and clients, whose threads would take the GIL from
work run here.

The workers run with :data:`~frictiondamper_ros.analysis.fleet.LOCAL_WORKER_CONFIG` (statistical profiler off,
slower event-loop tick and system monitor): with Dask's defaults the task itself ran 11-12 % slower in the worker
than in this process, its thread losing the GIL to the profiler and the event loop (measured in that constant's
comment). Each cluster analyses one recording before the timing (start_client also imports the pipeline there).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from frictiondamper_ros.analysis import analyse_recording
from frictiondamper_ros.analysis.archive import Recording, find_recordings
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
def _archive(folder: Path, count: int, duration: float) -> list[Recording]:
    marker = folder / f".complete-{count}x{duration:g}"
    if not marker.is_file():
        shutil.rmtree(folder, ignore_errors=True)
        started = time.perf_counter()
        write_archive(folder, count, duration)
        marker.write_text("")
        print(f"archive: {count} x {duration:g} s written in {time.perf_counter() - started:.1f} s to {folder}")
    return find_recordings([folder])


def _fresh_settings(scratch: Path) -> FleetSettings:
    settings = FleetSettings(Path(tempfile.mkdtemp(dir=scratch)), force=True)
    (settings.output / "windows").mkdir()
    return settings


def plain_analysis(recording: Recording) -> float:
    """Run in the plain process: seconds of :func:`analyse_recording` alone (no hash, no Parquet)."""
    started = time.perf_counter()
    analyse_recording(recording.path)
    return time.perf_counter() - started


def _paired(recordings: Sequence[Recording], client, plain: ProcessPoolExecutor, scratch: Path, repeat: int
            ) -> dict[str, float]:
    """Summed in-task seconds of each recording analysed alone, as the plain task, and as the task in the worker,
    one at a time, the order rotated from recording to recording."""
    settings = _fresh_settings(scratch)
    runs = {
        "sequential": lambda r: plain.submit(plain_analysis, r).result(),
        "tasks": lambda r: plain.submit(analyse_for_fleet, r, settings).result()["analysis_s"],
        "worker": lambda r: client.submit(analyse_for_fleet, r, settings, pure=False).result()["analysis_s"],
    }
    kinds = list(runs)
    sums = dict.fromkeys(kinds, 0.0)
    for number in range(repeat * len(recordings)):
        recording = recordings[number % len(recordings)]
        shift = number % len(kinds)
        for kind in kinds[shift:] + kinds[:shift]:
            sums[kind] += runs[kind](recording)
    return sums


def _pipelined(recordings: Sequence[Recording], client, scratch: Path) -> tuple[float, float, float]:
    """(wall s, summed in-task s, recording s) of a forced ``analyse_fleet`` of ``recordings`` on ``client``."""
    started = time.perf_counter()
    run = analyse_fleet(recordings, FleetSettings(Path(tempfile.mkdtemp(dir=scratch)), force=True), client)
    wall = time.perf_counter() - started
    assert run.progress.failed == 0, [row["error"] for row in run.rows if row["error"]]
    return wall, sum(row["analysis_s"] for row in run.rows), run.progress.recording_seconds


def _verdict(value: float, target: float, above: bool) -> str:
    return "met" if (value >= target if above else value <= target) else "not met"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--recordings", type=int, default=16)
    parser.add_argument("--duration", type=float, default=30.0, help="seconds per recording")
    parser.add_argument("--repeat", type=int, default=2, help="passes over the archive of each measurement")
    parser.add_argument("--archive", type=Path, default=Path(tempfile.gettempdir()) / "frictiondamper_bench_fleet")
    args = parser.parse_args()
    recordings = _archive(args.archive, args.recordings, args.duration)
    scratch = Path(tempfile.mkdtemp(prefix="bench_fleet_"))
    plain = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
    clients, startup = {}, {}
    try:
        for workers in (1, 2):
            started = time.perf_counter()
            clients[workers] = start_client(workers=workers)
            clients[workers].wait_for_workers(workers)
            startup[workers] = time.perf_counter() - started
        load = os.getloadavg()
        warm_up = _fresh_settings(scratch)  # first-use costs of the plain process and of each cluster's workers
        plain.submit(analyse_for_fleet, recordings[0], warm_up).result()
        for client in clients.values():
            client.gather(client.map(analyse_for_fleet, recordings[:len(client.nthreads())], settings=warm_up,
                                     pure=False))
        sums = _paired(recordings, clients[1], plain, scratch, args.repeat)
        pipelined = {1: [], 2: []}
        for _ in range(args.repeat):
            for workers in (1, 2):
                pipelined[workers].append(_pipelined(recordings, clients[workers], scratch))
        load_after = os.getloadavg()
    finally:
        plain.shutdown()
        for client in clients.values():
            close_client(client)
        shutil.rmtree(scratch, ignore_errors=True)
    recording_s = pipelined[1][0][2]
    print(f"{len(recordings)} recordings, {recording_s:.0f} recording-s, {args.repeat} passes; {os.cpu_count()} CPUs, "
          f"load average {load[0]:.2f} before, {load_after[0]:.2f} after")
    in_worker = sums["worker"] / sums["tasks"] - 1.0
    print(f"  in the worker: tasks one at a time, summed in-task time: plain analysis {sums['sequential']:.2f} s, "
          f"plain task {sums['tasks']:.2f} s, task in the worker {sums['worker']:.2f} s ({100 * in_worker:+.1f} %)")
    walls = {workers: sum(run[0] for run in runs) for workers, runs in pipelined.items()}
    in_tasks = sum(run[1] for run in pipelined[1])
    around = walls[1] / in_tasks - 1.0
    print(f"  around the task: pipelined 1-worker fleet {walls[1]:.2f} s wall over {in_tasks:.2f} s in its tasks "
          f"({100 * around:+.1f} %)")
    for workers, runs in pipelined.items():
        best = min(run[0] for run in runs)
        print(f"  fleet, {workers} worker{'s' if workers > 1 else ' '}     best {best:6.2f} s  "
              f"{recording_s / best:7.1f} recording-s/s")
    print(f"  cluster start-up     {startup[1]:.2f} s (1 worker), {startup[2]:.2f} s (2 workers), not counted")
    speed_ups = [one[0] / two[0] for one, two in zip(pipelined[1], pipelined[2], strict=True)]
    speed_up = sorted(speed_ups)[len(speed_ups) // 2]
    overhead = (1.0 + in_worker) * (1.0 + around) - 1.0
    print(f"speed-up 2 vs 1 worker: {speed_up:.2f}x (median of the pairs {', '.join(f'{x:.2f}' for x in speed_ups)}; "
          f"target >= {TARGET_SPEED_UP}x: {_verdict(speed_up, TARGET_SPEED_UP, True)})")
    print(f"Dask overhead: {100 * overhead:+.1f} % of the work (in the worker {100 * in_worker:+.1f} %, around the "
          f"task {100 * around:+.1f} %; target <= {100 * TARGET_OVERHEAD:.0f} %: "
          f"{_verdict(overhead, TARGET_OVERHEAD, False)})")
    print(f"results cost (hash + Parquet: plain task vs plain analysis): "
          f"{100 * (sums['tasks'] / sums['sequential'] - 1):+.1f} %")


if __name__ == "__main__":
    main()
