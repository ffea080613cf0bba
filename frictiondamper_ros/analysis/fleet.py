"""Fleet analysis: many recordings on a Dask cluster, one task per recording, results as a Parquet dataset.

:func:`analyse_fleet` (the driver) submits :func:`analyse_for_fleet` (the task) once per recording to a
``dask.distributed`` cluster: by default a :class:`~distributed.LocalCluster` of single-threaded worker processes
on loopback, one per available CPU, or an existing scheduler whose workers have this package installed and see the
recordings and the results directory at the same paths. The task is :func:`analyse_recording`, unchanged, in the
worker's process (parallelism is across recordings, never inside one); its window rows go straight to that
recording's Parquet file, and only the one-row summary travels back to the driver.

- **Lazy submission**: at most ``2 × worker threads`` tasks are in flight (``1 ×`` once a worker has died, see
  below); each finished one is replaced from the list (:class:`distributed.as_completed`), so a hundred thousand
  recordings never sit in the scheduler at once.
- **Resumable**: a recording whose windows file holds the same analysis key (:func:`archive.analysis_key`) is
  skipped, its stored summary reused; ``force`` redoes it.
- **Fault-tolerant**: a recording that cannot be read is one ``failed`` summary row with its error; a task whose
  worker dies is run again (:data:`TASK_RETRIES` times) and then reported as failed; the batch goes on either way.
  The driver does these reruns, not the scheduler: Dask counts a worker's death against every task assigned to it,
  the ones merely waiting there included, and reruns them at once on the workers left, behind their tasks. So the
  local cluster's scheduler reruns nothing (``allowed-failures`` 0: a death fails its tasks at once), and once a
  worker has died the driver submits a task only to a free thread, never counting a dead worker's threads (the
  scheduler may list it for a moment after its tasks failed): the first death may cost the task waiting
  behind the one that killed the worker a rerun, but a recording that kills every worker it runs on fails alone.
  On a scheduler of your own, its ``allowed-failures`` reruns come before the driver's. When every worker has died,
  the driver waits :data:`WORKER_WAIT_SECONDS` for one to join, then reports the recordings not run as failed.
- **Atomic**: every file is written under a hidden name and renamed, so an interruption leaves complete files only.
  On Ctrl-C the local cluster's workers let the driver stop them (they ignore SIGINT, which a terminal sends the
  whole process group), and the summary, written after, lists every recording whose windows file is in place.

Requires the ``fleet`` extra (``dask[distributed]``, ``pyarrow``, ``tqdm``).
"""

from __future__ import annotations

import importlib.util
import logging
import os
import shutil
import signal
import time
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import dask.config
from distributed import Client, Future, KilledWorker, LocalCluster, as_completed

from frictiondamper_ros import __version__
from frictiondamper_ros.analysis.archive import Recording, analysis_key, data_digest
from frictiondamper_ros.analysis.recording import analyse_recording, recorded_parameter_entries
from frictiondamper_ros.analysis.results import (
    BAGS_FOLDER,
    SUMMARY_FILE,
    WINDOWS_FOLDER,
    failure_row,
    stored_summary,
    summary_row,
    summary_table,
    temporary_sibling,
    window_table,
    write_parquet,
    write_windows,
)
from frictiondamper_ros.errors import FrictionDamperError
from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

#: Tasks in flight per worker thread: one waiting behind each running one, so that no worker waits for the driver
#: between two tasks (~10 ms a task on loopback). Once a worker has died, 1: none waits where it could be lost.
IN_FLIGHT_PER_THREAD = 2
#: Dask settings of the local cluster's workers, against the per-task slowdown they caused: each worker runs its
#: task on a thread of its own while its event loop and the statistical profiler wake other threads that take
#: the GIL from it. Measured on 8 of the benchmark's recordings, 1 worker, per-task time summed inside the worker
#: (the in-process tasks: 5.0-5.1 s): defaults 6.3-6.8 s wall, ~2,500 voluntary context switches; profiler off
#: 5.6-5.7 s, ~1,350; and the event-loop tick (its blocked-loop watchdog, every 20 ms by default) and the system
#: monitor (dashboard's CPU/memory sampling, every 0.5 s) slowed down: 5.2-5.5 s, ~470. The profiler only feeds
#: the dashboard's profile page; nothing of the fleet uses any of them. The memory monitors (the worker's spill
#: and pause thresholds, the nanny's terminate one; every 100 ms by default) check every second: a task holds one
#: recording's arrays, which do not grow past a limit within a second. bench_fleet's in-worker cost, paired runs:
#: +2.7, +3.0, +4.5 % at 100 ms, +0.3, +2.0 % at 1 s (the runs' noise is about ±2 %).
LOCAL_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.worker.preload": [__name__],  # dask_setup below
}
#: Dask settings of the local cluster's scheduler: a task whose worker dies fails at once, the driver reruns it.
LOCAL_SCHEDULER_CONFIG = {"distributed.scheduler.allowed-failures": 0}
#: Times the driver reruns a task whose worker died before the recording counts as failed.
TASK_RETRIES = 2
#: Longest wait for a worker when every worker has died [s] (a nanny restarts a local one in a few seconds); then
#: the recordings not run are failed rows, and a rerun does them.
WORKER_WAIT_SECONDS = 120.0


@dataclass(frozen=True)
class FleetSettings:
    """What every task of one fleet run shares.

    Attributes
    ----------
    output : Path
        The results directory (absolute: workers write there).
    config : MonitorConfig or None
        The start-up configuration; None: each recording's own monitor parameters (its ``custom_data``), else the
        defaults.
    topic : str
        The vibration topic.
    recover : bool
        Analyse the intact part of damaged recordings.
    bags : bool
        Also write each recording's output bag under ``output/bags``.
    force : bool
        Redo recordings already analysed with the same key.
    """

    output: Path
    config: MonitorConfig | None = None
    topic: str = VIBRATION_TOPIC
    recover: bool = False
    bags: bool = False
    force: bool = False

    def key(self, data: str, recorded: dict[str, str] | None = None) -> str:
        """The analysis key of a recording whose data digest is ``data`` and whose recorded monitor parameters
        (``custom_data`` entries) are ``recorded``."""
        parameters = self.config.to_parameters() if self.config is not None else {"recorded": recorded or {}}
        return analysis_key(data, parameters, {"topic": self.topic, "recover": self.recover})


def _replace_directory(source: Path, target: Path) -> None:
    """Move the complete directory ``source`` to ``target``, replacing an older one there."""
    if target.exists():
        old = temporary_sibling(target)
        target.rename(old)
        source.rename(target)
        shutil.rmtree(old, ignore_errors=True)
    else:
        source.rename(target)


def dask_setup(worker: Any) -> None:
    """Preload of the local cluster's workers: they ignore Ctrl-C, which is the driver's to handle. Ctrl-C in a
    terminal signals the whole process group; a worker would die of it at once, its task abandoned (a hidden
    temporary left behind) and a traceback printed, where the driver, stopping its workers through their nannies,
    lets a running task finish first."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _windows_name(recording: Recording) -> str:
    """Where the recording's windows go, relative to the results directory."""
    return f"{WINDOWS_FOLDER}/{recording.identifier}.parquet"


def analyse_for_fleet(recording: Recording, settings: FleetSettings) -> dict[str, Any]:
    """The task: analyse one recording into ``settings.output`` unless already done, and return its summary row.

    Never raises for a bad recording: any error while reading or analysing it becomes a ``failed`` row (and
    removes an older windows file of the same recording, which would otherwise outlive its recording's data).
    """
    start = time.perf_counter()
    windows_name = _windows_name(recording)
    windows_path = settings.output / windows_name
    bag_name = f"{BAGS_FOLDER}/{recording.identifier}" if settings.bags else None
    bag_path = settings.output / bag_name if bag_name else None
    identity = {"recording": recording.name, "path": str(recording.path)}
    key = None
    staging = temporary_sibling(bag_path) if bag_path is not None else None  # the bag is written in there first
    try:
        key = settings.key(data_digest(recording), recorded_parameter_entries(recording.path))
        if not settings.force:
            stored = stored_summary(windows_path, key)
            if stored is not None and (bag_path is None or (bag_path / "metadata.yaml").is_file()):
                status = "skipped" if stored["status"] == "analysed" else stored["status"]  # unanalysable stays
                return {**stored, "path": str(recording.path), "status": status}  # its windows' recording
        temporary_bag = staging / bag_path.name if staging is not None else None  # its files named as the bag's
        analysis = analyse_recording(recording.path, settings.config, output=temporary_bag, topic=settings.topic,
                                     recover=settings.recover)
        windows = window_table(analysis.records, recording.name, settings.topic, analysis.start_time_ns or 0)
        row = summary_row(**identity, key=key, summary=analysis.summary, windows=windows,
                          start_time_ns=analysis.start_time_ns, end_time_ns=analysis.end_time_ns,
                          windows_file=windows_name, output_bag=bag_name, analysis_s=time.perf_counter() - start,
                          version=__version__, salvage=None if analysis.salvage is None else str(analysis.salvage))
        if temporary_bag is not None:
            _replace_directory(temporary_bag, bag_path)
        write_windows(windows_path, windows, key, row)  # last: its presence says the recording is done
        return row
    except Exception as error:  # one recording's failure, whatever it is, is reported in its row, not raised
        windows_path.unlink(missing_ok=True)
        return failure_row(**identity, error=failure_text(error), key=key,
                           analysis_s=time.perf_counter() - start, version=__version__)
    finally:
        if staging is not None and staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


def failure_text(error: BaseException) -> str:
    """A failed recording's error: the message of one of the package's errors, which says what is wrong; the type
    as well for anything else (a bug, or a library's error the package does not translate yet)."""
    if isinstance(error, FrictionDamperError):
        return str(error) or type(error).__name__
    return f"{type(error).__name__}: {error}"


@dataclass
class FleetProgress:
    """Running totals of a fleet run, handed to the progress callback after each recording."""

    total: int
    done: int = 0
    analysed: int = 0
    skipped: int = 0
    failed: int = 0
    unanalysable: int = 0  # read, but no window could be analysed
    partial: int = 0  # of the analysed: only their intact part (damaged, with recover)
    recording_seconds: float = 0.0  # of the recordings analysed (not skipped) so far
    started: float = field(default_factory=time.perf_counter)

    @property
    def throughput(self) -> float:
        """Recording-seconds analysed per wall-clock second since the start."""
        elapsed = time.perf_counter() - self.started
        return self.recording_seconds / elapsed if elapsed > 0 else 0.0

    def count(self, row: dict[str, Any]) -> None:
        self.done += 1
        if row["status"] == "failed":
            self.failed += 1
        elif row["status"] == "skipped":
            self.skipped += 1
        elif row["status"] == "unanalysable":
            self.unanalysable += 1
        else:
            self.analysed += 1
            self.partial += bool(row.get("partial"))
            self.recording_seconds += row.get("duration_s") or 0.0


@dataclass(frozen=True)
class FleetRun:
    """What :func:`analyse_fleet` did.

    Attributes
    ----------
    rows : list of dict
        The summary rows, in the recordings' order (only those finished when interrupted).
    progress : FleetProgress
        The totals.
    wall_s : float
        Wall-clock time of the run, cluster start-up included [s].
    summary_path : Path
        ``recordings.parquet``.
    """

    rows: list[dict[str, Any]]
    progress: FleetProgress
    wall_s: float
    summary_path: Path


def available_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the platform has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _dashboard_served() -> bool:
    """Whether this machine can serve Dask's dashboard (it needs bokeh, which Dask imports itself)."""
    return importlib.util.find_spec("bokeh") is not None


def dashboard_link(client: Client) -> str | None:
    """The address of the cluster's dashboard, None when it has none."""
    if client.cluster is not None and not _dashboard_served():
        return None
    return client.dashboard_link if "dashboard" in client.scheduler_info().get("services", {}) else None


class WorkerMismatchError(FrictionDamperError, RuntimeError):
    """A worker of the cluster runs another version of this package than the driver."""


def _worker_version() -> str:
    """Run on each worker at start: import the task's modules (so the first task does not pay for it) and
    return the package version found there."""
    import frictiondamper_ros.analysis.fleet  # noqa: F401  (this module, its task and the pipeline below it)

    return __version__


def start_client(*, workers: int | None = None, scheduler: str | None = None) -> Client:
    """A client of ``scheduler``, or of a new loopback :class:`LocalCluster` of ``workers`` single-threaded worker
    processes (default one per available CPU), its workers warmed up. The caller closes it (:func:`close_client`).

    Raises
    ------
    WorkerMismatchError
        If a worker has another version of this package (its results would not match their keys).
    """
    if scheduler is not None:
        client = Client(scheduler)
    else:
        # Loopback only, on any free port: without bokeh the scheduler still serves its health and metrics routes,
        # and Dask's default (port 8787) collides with any other cluster on this machine.
        dashboard = "127.0.0.1:0"
        # The scheduler reads its settings at start; the nannies keep theirs and hand them to every worker they start.
        with dask.config.set({**LOCAL_SCHEDULER_CONFIG, **LOCAL_WORKER_CONFIG}):
            cluster = LocalCluster(n_workers=workers or available_cpus(), threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=dashboard, silence_logs=logging.ERROR)
        client = Client(cluster)
    versions = client.run(_worker_version)
    others = {worker: version for worker, version in versions.items() if version != __version__}
    if others:
        close_client(client)
        raise WorkerMismatchError(f"workers run frictiondamper_ros {sorted(set(others.values()))}, this driver "
                                  f"{__version__}: {', '.join(sorted(others))}")
    return client


def close_client(client: Client) -> None:
    """Close a client from :func:`start_client`, and its local cluster if it made one."""
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


def _prepare_output(settings: FleetSettings) -> None:
    """Create the results folders, and remove the temporaries a run killed while writing left in them (hidden
    ``*.tmp`` names: no reader of the dataset sees them). One run at a time may use a results directory."""
    folders = [settings.output, settings.output / WINDOWS_FOLDER]
    if settings.bags:
        folders.append(settings.output / BAGS_FOLDER)
    for folder in folders:
        folder.mkdir(parents=True, exist_ok=True)
        for stale in folder.glob(".*.tmp"):
            if stale.is_dir():
                shutil.rmtree(stale, ignore_errors=True)
            else:
                stale.unlink(missing_ok=True)


def _stored_rows(recordings: Sequence[Recording], indices: set[int], output: Path) -> dict[int, dict[str, Any]]:
    """The stored summary rows of those ``recordings`` (by index) whose windows file is in place."""
    rows = {}
    for index in indices:
        stored = stored_summary(output / _windows_name(recordings[index]), None)
        if stored is not None:
            rows[index] = {**stored, "path": str(recordings[index].path)}
    return rows


class _Dispatch:
    """The tasks of one fleet run: which recordings wait, which are in flight, and the reruns of lost ones."""

    def __init__(self, recordings: Sequence[Recording], settings: FleetSettings, client: Client) -> None:
        self.recordings, self.settings, self.client = recordings, settings, client
        self.in_flight: dict[Future, int] = {}  # task -> index into recordings
        self.to_run = deque(range(len(recordings)))  # a lost task's index goes back to the front
        self.lost: Counter[int] = Counter()  # recording index -> its tasks lost with their worker so far
        self.dead: set[str] = set()  # addresses of the workers that died (the scheduler may list one a while)
        self.per_thread = IN_FLIGHT_PER_THREAD
        self.finished = as_completed()

    def live_threads(self) -> int:
        """Threads of the workers there now, not counting those known dead."""
        return sum(n for address, n in self.client.nthreads().items() if address not in self.dead)

    def submit(self) -> None:
        """Fill the workers there now up to ``per_thread`` tasks per thread."""
        threads = self.live_threads()
        for _ in range(min(len(self.to_run), self.per_thread * threads - len(self.in_flight))):
            index = self.to_run.popleft()
            recording = self.recordings[index]
            future = self.client.submit(analyse_for_fleet, recording, self.settings, pure=False,
                                        key=f"analyse-{recording.identifier}-{os.urandom(4).hex()}")
            self.in_flight[future] = index
            self.finished.add(future)

    def results(self) -> Iterator[tuple[int, dict[str, Any]]]:
        """(recording index, summary row) as each recording ends, a task lost with its worker rerun first."""
        while True:
            self.submit()
            if not self.in_flight:
                if not self.to_run:
                    return
                if not self._wait_for_a_worker():  # every worker died, and none came back
                    yield from self._not_run_rows()
                    return
                continue
            future = self._next_finished()
            if future is None:  # no worker for WORKER_WAIT_SECONDS: the tasks in flight would wait forever
                yield from self._not_run_rows()
                return
            index = self.in_flight.pop(future)
            try:
                row = future.result()
            except Exception as error:  # the task itself never raises: this is its worker dying, or the cluster
                if isinstance(error, KilledWorker):
                    self.dead.add(getattr(error.last_worker, "address", ""))
                    if self._rerun(index):
                        continue
                row = self._failure(index, f"worker lost ({type(error).__name__}: {error})")
            finally:
                future.release()
            yield index, row

    def _wait_for_a_worker(self) -> bool:
        """Wait until a worker has joined (the nannies start new ones), at most :data:`WORKER_WAIT_SECONDS`.

        A joined worker counts whatever its status, so tasks go to one that is still starting (Dask's
        ``wait_for_workers`` waits for a running one, and has no bound by default)."""
        deadline = time.monotonic() + WORKER_WAIT_SECONDS
        while not self.live_threads():
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.1)
        return True

    def _next_finished(self) -> Future | None:
        """The next task to end, or None once no worker has been there for :data:`WORKER_WAIT_SECONDS`.

        Dask keeps a task whose worker went, before it started, queued until a worker joins, with no bound: one
        sent to a worker listed a moment before it went (a nanny's failed restart, under load) never ends."""
        deadline = None
        while not self.finished.has_ready():
            if self.live_threads():
                deadline = None
            elif deadline is None:
                deadline = time.monotonic() + WORKER_WAIT_SECONDS
            elif time.monotonic() >= deadline:
                return None
            time.sleep(0.1)
        return next(self.finished)

    def _not_run_rows(self) -> Iterator[tuple[int, dict[str, Any]]]:
        """A failed row for each recording in flight without a worker or still waiting to run."""
        self.client.cancel(list(self.in_flight))
        self.to_run.extendleft(reversed(list(self.in_flight.values())))
        self.in_flight.clear()
        while self.to_run:
            index = self.to_run.popleft()
            yield index, self._failure(index, f"no worker: every worker died and none joined within "
                                              f"{WORKER_WAIT_SECONDS:g} s")

    def _failure(self, index: int, error: str) -> dict[str, Any]:
        """The summary row of a recording that the driver, not its task, reports as failed."""
        recording = self.recordings[index]
        return failure_row(recording=recording.name, path=str(recording.path), version=__version__, error=error)

    def _rerun(self, index: int) -> bool:
        """Queue a task lost with its worker again, unless it was lost ``TASK_RETRIES`` times already."""
        self.per_thread = 1  # a worker may die again: from now on no task waits behind its running one
        if self.lost[index] >= TASK_RETRIES:
            return False
        self.lost[index] += 1
        self.to_run.appendleft(index)
        return True

    def stop(self) -> set[int]:
        """Cancel the tasks in flight and stop a local cluster's workers (a running task finishes first, so no
        file comes after); return the indices of the recordings begun and not reported back."""
        self.client.cancel(list(self.in_flight))
        if self.client.cluster is not None:
            self.client.cluster.close()
        return set(range(len(self.recordings))) - set(self.to_run)


def analyse_fleet(recordings: Sequence[Recording], settings: FleetSettings, client: Client, *,
                  on_progress: Callable[[FleetProgress, dict[str, Any]], None] | None = None) -> FleetRun:
    """Analyse ``recordings`` on ``client``'s cluster into ``settings.output``; write ``recordings.parquet``.

    Raises
    ------
    KeyboardInterrupt
        After cancelling the tasks in flight and writing the summary of the recordings finished so far (the
        files already in place are complete; the rest are redone by the next run). A cancelled task still runs
        on: a local cluster (``client.cluster``) is closed first, which lets a running task finish (for a few
        seconds), so that the summary lists every recording whose windows file is in place; on a cluster of your
        own, the tasks running go on, and may write files the summary does not list (the next run skips them).
    """
    started = time.perf_counter()
    _prepare_output(settings)
    progress = FleetProgress(total=len(recordings))
    rows: dict[int, dict[str, Any]] = {}
    dispatch = _Dispatch(recordings, settings, client)
    try:
        for index, row in dispatch.results():
            rows[index] = row
            progress.count(row)
            if on_progress is not None:
                on_progress(progress, row)
    except KeyboardInterrupt:
        # A task done (its file written) but not reported back, or finishing as its worker stopped: listed too.
        rows.update(_stored_rows(recordings, dispatch.stop() - rows.keys(), settings.output))
        raise
    finally:
        ordered = [rows[index] for index in sorted(rows)]
        summary_path = write_parquet(summary_table(ordered), settings.output / SUMMARY_FILE)
    return FleetRun(ordered, progress, time.perf_counter() - started, summary_path)
