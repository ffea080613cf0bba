"""Fleet analysis on a local Dask cluster of two worker processes, over an archive the scenario simulator writes.

What the fleet finds must be what analysing each recording alone finds; a corrupt recording is one failed row and
the rest complete; a second run skips everything, ``force`` redoes it; a task whose worker dies is run again, and
one that kills every worker is one failed row; Ctrl-C leaves complete files, listed in the summary, and a rerun
does the rest. Skipped when the fleet extra is absent.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")
psutil = pytest.importorskip("psutil")  # installed with distributed, which needs it

from frictiondamper_ros.analysis import analyse_recording  # noqa: E402
from frictiondamper_ros.analysis.archive import Recording, data_digest, find_recordings  # noqa: E402
from frictiondamper_ros.analysis.fleet import (  # noqa: E402
    TASK_RETRIES,
    FleetSettings,
    analyse_fleet,
    close_client,
    start_client,
)
from frictiondamper_ros.analysis.results import (  # noqa: E402
    SUMMARY_FILE,
    SUMMARY_SCHEMA,
    WINDOW_SCHEMA,
    window_table,
    write_parquet,
)
from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC  # noqa: E402
from frictiondamper_ros.scenario.fleet import write_archive  # noqa: E402

DURATION = 1.5  # s per recording: enough for an onset, a steady squeal and a decay


@pytest.fixture(scope="module")
def archive(tmp_path_factory) -> tuple[Path, list, Path]:
    """Four generated recordings (three squeal), a loose copy of one as a single .mcap, and a truncated file."""
    folder = tmp_path_factory.mktemp("archive")
    truth = write_archive(folder, 4, DURATION)
    source = next(truth[0].path.glob("*.mcap"))
    shutil.copy(source, folder / "loose.mcap")
    broken = folder / "train1" / "broken.mcap"
    broken.parent.mkdir()
    broken.write_bytes(source.read_bytes()[: source.stat().st_size // 3])
    return folder, truth, broken


@pytest.fixture(scope="module")
def client():
    client = start_client(workers=2)
    yield client
    close_client(client)


def test_find_recordings(archive, tmp_path):
    folder, truth, broken = archive
    found = find_recordings([folder])
    assert [r.path for r in found] == [folder / "loose.mcap", *(t.path for t in truth), broken]
    # A glob, a bag named twice and a results folder inside the archive: each recording once, the results never.
    (folder / "results" / "bags" / "old").mkdir(parents=True)
    (folder / "results" / "bags" / "old" / "metadata.yaml").write_text("")
    again = find_recordings([str(folder / "train*"), truth[0].path, folder], exclude=folder / "results")
    assert sorted(r.path for r in again) == sorted(r.path for r in found)
    assert len({r.identifier for r in again}) == len(again)
    shutil.rmtree(folder / "results")
    with pytest.raises(FileNotFoundError, match="nope"):
        find_recordings([folder / "nope*"])


def test_key_follows_the_bytes_not_the_file(archive, tmp_path):
    _, truth, _ = archive
    original = Recording(truth[0].path, "a")
    copy = tmp_path / "copy"
    shutil.copytree(truth[0].path, copy)  # another path, another date, the same bytes
    assert data_digest(Recording(copy, "b")) == data_digest(original)
    mcap = next(copy.glob("*.mcap"))
    data = bytearray(mcap.read_bytes())
    data[len(data) // 2] ^= 1
    mcap.write_bytes(bytes(data))
    assert data_digest(Recording(copy, "b")) != data_digest(original)
    settings = FleetSettings(tmp_path)
    assert settings.key("x") != FleetSettings(tmp_path, topic="/other").key("x")


def _windows(out: Path, row: dict) -> pa.Table:
    return pq.read_table(out / row["windows_file"]).replace_schema_metadata(None)


def test_fleet_equals_one_recording_at_a_time_and_resumes(archive, client, tmp_path):
    folder, truth, broken = archive
    recordings = find_recordings([folder])
    out = tmp_path / "out"
    run = analyse_fleet(recordings, FleetSettings(out, bags=True), client)
    rows = {row["path"]: row for row in run.rows}
    assert len(run.rows) == len(recordings) == 6
    # The corrupt recording is one failed row naming its damage; every other recording completed.
    failed = rows[str(broken)]
    assert failed["status"] == "failed" and "broken.mcap" in failed["error"] and failed["windows_file"] is None
    assert run.progress.failed == 1 and run.progress.analysed == 5
    for recording in recordings:
        if recording.path == broken:
            continue
        row = rows[str(recording.path)]
        alone = analyse_recording(recording.path)
        assert _windows(out, row).equals(window_table(alone.records, recording.name, VIBRATION_TOPIC,
                                                      alone.start_time_ns))
        assert row["windows"] == alone.summary.windows and row["squeal_interval_count"] == len(alone.summary.intervals)
        assert (out / row["output_bag"] / "metadata.yaml").is_file()
    for item in truth:  # the summary finds the squeal where the simulator put it
        row = rows[str(item.path)]
        assert abs(row["duration_s"] - DURATION) < 0.05
        if item.squeal_frequency is None:
            assert row["squeal_fraction"] == 0.0 and row["dominant_frequencies_hz"] == []
        else:
            assert row["squeal_fraction"] > 0.2 and row["optimal_normal_force_median_n"] > 0
            assert abs(row["dominant_frequencies_hz"][0] / item.squeal_frequency - 1) < 0.02
    # The dataset reads without this package: a summary row per recording, the windows as one dataset.
    summary = pq.read_table(out / SUMMARY_FILE)
    assert summary.schema.equals(SUMMARY_SCHEMA) and summary.num_rows == 6
    assert pq.read_table(out / "windows").num_rows == sum(r["windows"] or 0 for r in run.rows)
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]  # no temporary left

    stamps = {p: p.stat().st_mtime_ns for p in (out / "windows").iterdir()}
    # What a run killed while writing leaves (a half-written windows file, a bag being staged) goes with the next.
    (out / "windows" / ".train0-a.parquet.0123456789ab.tmp").write_bytes(b"PAR1")
    (out / "bags" / ".train0-a.0123456789ab.tmp" / "train0-a").mkdir(parents=True)
    again = analyse_fleet(recordings, FleetSettings(out, bags=True), client)
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]
    assert [r["status"] for r in again.rows] == ["failed" if r["status"] == "failed" else "skipped" for r in run.rows]
    assert {p: p.stat().st_mtime_ns for p in (out / "windows").iterdir()} == stamps  # nothing rewritten
    assert [r["windows"] for r in again.rows] == [r["windows"] for r in run.rows]

    forced = analyse_fleet(recordings[:2], FleetSettings(out, force=True), client)
    assert [r["status"] for r in forced.rows] == ["analysed", "analysed"]
    assert pq.read_table(out / SUMMARY_FILE).num_rows == 2  # the summary is the last run's


@pytest.mark.slow
def test_command_line(archive, tmp_path):
    folder, _, _ = archive
    out = tmp_path / "out"
    command = [sys.executable, "-m", "frictiondamper_ros.cli.main", "analyse", str(folder), "-o", str(out),
               "--workers", "2"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1, done.stderr  # one recording failed
    assert "broken.mcap" in done.stderr
    assert "6 recordings: 5 analysed (0 partial), 0 skipped, 0 unanalysable, 1 failed" in done.stdout
    report = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "report", str(out), "--out",
                             str(tmp_path / "report"), "--csv-only"], capture_output=True, text=True, timeout=120)
    assert report.returncode == 0, report.stderr
    assert {p.name for p in (tmp_path / "report").iterdir()} >= {"fleet_occurrence.csv", "fleet_distributions.csv",
                                                                 "fleet_failures.csv"}
    assert "broken.mcap" in (tmp_path / "report" / "fleet_failures.csv").read_text()


def test_without_the_extra_a_clear_message(archive, tmp_path):
    folder, _, _ = archive
    script = ("import sys; sys.modules['distributed'] = None\n"
              "from frictiondamper_ros.cli.main import main\n"
              f"sys.exit(main(['analyse', {str(folder)!r}, '-o', {str(tmp_path / 'out')!r}, '-q']))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "pip install 'frictiondamper_ros[fleet]'" in done.stderr and "distributed" in done.stderr


def test_result_files_are_replaced_whole(tmp_path, monkeypatch):
    path = tmp_path / "t.parquet"
    write_parquet(WINDOW_SCHEMA.empty_table(), path)

    def interrupted_write(table, where, **options):
        Path(where).write_bytes(b"PAR1 half a file")
        raise KeyboardInterrupt

    monkeypatch.setattr(pq, "write_table", interrupted_write)
    with pytest.raises(KeyboardInterrupt):  # an interrupted write leaves the old file whole and no temporary
        write_parquet(SUMMARY_SCHEMA.empty_table(), path)
    monkeypatch.undo()
    assert [p.name for p in tmp_path.iterdir()] == ["t.parquet"] and pq.read_table(path).schema.equals(WINDOW_SCHEMA)


def _dying(recording: Recording, attempts: Path, *, every: bool) -> Recording:
    """``recording``, whose task kills its own worker process (as the OOM killer would) on its first attempt, or on
    every attempt with ``every``; each attempt appends a line to ``attempts``. A local class: the workers receive it
    by value, so the death happens inside the real task, on a worker of the real cluster."""

    class Dying(Recording):
        def data_files(self) -> list[Path]:  # the task's first look at the recording
            first = not attempts.exists()
            with attempts.open("a") as log:
                log.write(f"{os.getpid()}\n")
            if first or every:
                os.kill(os.getpid(), signal.SIGKILL)
            return super().data_files()

    return Dying(recording.path, recording.name)


@contextlib.contextmanager
def _taken(port: int) -> Iterator[None]:
    """Hold ``port`` on loopback for the block (if nothing else already does)."""
    try:
        server = socket.create_server(("127.0.0.1", port))
    except OSError:  # in use already
        yield
        return
    with server:
        yield


@pytest.mark.slow
def test_a_task_whose_worker_dies_is_retried(archive, tmp_path):
    _, truth, _ = archive
    recordings = find_recordings([truth[0].path, truth[1].path])
    attempts = tmp_path / "attempts"
    out = tmp_path / "out"
    # One worker: the second recording would wait on it behind the first, and be lost with it, were it submitted.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with _taken(8787):  # Dask's default dashboard port, as another cluster on this machine holds it
            client = start_client(workers=1)
    try:
        assert not [w for w in caught if "already in use" in str(w.message)], [str(w.message) for w in caught]
        run = analyse_fleet([_dying(recordings[0], attempts, every=False), recordings[1]], FleetSettings(out), client)
        # The first attempt's worker died; the rerun, in the worker process the nanny started, analysed it whole.
        pids = attempts.read_text().split()
        assert len(pids) == 2 and pids[0] != pids[1]
        assert [row["status"] for row in run.rows] == ["analysed", "analysed"] and run.progress.failed == 0
        for recording, row in zip(recordings, run.rows, strict=True):
            alone = analyse_recording(recording.path)
            assert _windows(out, row).equals(window_table(alone.records, recording.name, VIBRATION_TOPIC,
                                                          alone.start_time_ns))
        assert not [p for p in out.rglob("*") if p.name.startswith(".")]

        # A recording that kills every worker it runs on: TASK_RETRIES reruns, then one failed row; the rest done.
        attempts.unlink()
        shutil.rmtree(out)
        run = analyse_fleet([_dying(recordings[0], attempts, every=True), recordings[1]], FleetSettings(out), client)
    finally:
        close_client(client)
    assert len(set(attempts.read_text().split())) == 1 + TASK_RETRIES
    lost, done = run.rows
    assert lost["status"] == "failed" and lost["error"].startswith("worker lost") and lost["windows_file"] is None
    assert done["status"] == "analysed" and run.progress.failed == 1
    assert [p.name for p in (out / "windows").iterdir()] == [Path(done["windows_file"]).name]


@pytest.mark.slow
def test_a_dead_worker_the_scheduler_still_lists_gets_no_task(archive, tmp_path):
    """For a moment after its tasks failed, the scheduler may still list a dead worker, and the driver counted its
    threads as free: under load it sent the innocent recording to the next worker with the killer, and lost it
    with it (3 times: failed). Here every worker ever seen stays listed, and the listing waits for the nanny's new
    worker (the loaded machine's timing, every time); the innocent recording must still be analysed."""
    _, truth, _ = archive
    recordings = find_recordings([truth[0].path, truth[1].path])
    attempts = tmp_path / "attempts"
    client = start_client(workers=1)
    listed: dict[str, int] = {}
    current = client.nthreads

    def every_worker_ever_seen(*args, **kwargs) -> dict[str, int]:
        deadline = time.monotonic() + 30
        while not current(*args, **kwargs) and time.monotonic() < deadline:
            time.sleep(0.05)
        listed.update(current(*args, **kwargs))
        return dict(listed)

    client.nthreads = every_worker_ever_seen
    try:
        run = analyse_fleet([_dying(recordings[0], attempts, every=True), recordings[1]],
                            FleetSettings(tmp_path / "out"), client)
    finally:
        close_client(client)
    lost, done = run.rows
    assert lost["status"] == "failed" and lost["error"].startswith("worker lost")
    assert done["status"] == "analysed", done["error"]


def _run_without_workers(recordings: list[Recording], out: Path):
    """``analyse_fleet`` of ``recordings`` on a one-worker cluster scaled to zero first, in a thread given 60 s (for
    a loaded machine; the hangs these tests reproduce were forever); returns the run, asserting it ended."""
    import threading

    client = start_client(workers=1)
    outcome: dict[str, object] = {}
    try:
        client.cluster.scale(0)
        deadline = time.monotonic() + 30
        while client.nthreads() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not client.nthreads(), "the worker did not go"
        runner = threading.Thread(target=lambda: outcome.update(
            run=analyse_fleet(recordings, FleetSettings(out), client)), daemon=True)
        runner.start()
        runner.join(timeout=60)
        assert not runner.is_alive(), "the run waits without a worker forever"
    finally:
        close_client(client)
    return outcome["run"]


def _assert_no_worker_rows(run, count: int) -> None:
    assert [row["status"] for row in run.rows] == ["failed"] * count and run.progress.failed == count
    assert all(row["error"].startswith("no worker") for row in run.rows), [row["error"] for row in run.rows]


def test_a_cluster_left_without_workers_fails_the_rest_instead_of_waiting_forever(archive, tmp_path, monkeypatch):
    """Every worker gone and none coming back (a nanny that could not restart its worker, a cluster scaled to
    zero): the run waits ``WORKER_WAIT_SECONDS`` for one, then reports each recording not run as failed. It used
    to wait for a worker with no bound."""
    from frictiondamper_ros.analysis import fleet

    _, truth, _ = archive
    monkeypatch.setattr(fleet, "WORKER_WAIT_SECONDS", 1.0)
    run = _run_without_workers(find_recordings([truth[0].path, truth[1].path]), tmp_path / "out")
    _assert_no_worker_rows(run, 2)


@pytest.mark.slow
def test_a_task_sent_to_a_worker_that_is_gone_fails_instead_of_waiting_forever(archive, tmp_path, monkeypatch):
    """Under load the scheduler may list a worker that is gone a moment later (a nanny's restart that failed): a
    task sent then has no worker, and Dask keeps it queued for one forever. The driver waited on it with no bound
    (a loaded run of test_a_task_whose_worker_dies_is_retried hung there for 10 minutes). Now, after
    ``WORKER_WAIT_SECONDS`` without a worker, the tasks in flight and the recordings not run are failed rows. The
    stale listing is the first count of live threads, with the cluster already scaled to zero."""
    from frictiondamper_ros.analysis import fleet

    _, truth, _ = archive
    monkeypatch.setattr(fleet, "WORKER_WAIT_SECONDS", 1.0)
    counts = iter([1])
    real_count = fleet._Dispatch.live_threads
    monkeypatch.setattr(fleet._Dispatch, "live_threads", lambda self: next(counts, None) or real_count(self))
    run = _run_without_workers(find_recordings([truth[0].path, truth[1].path]), tmp_path / "out")
    _assert_no_worker_rows(run, 2)


def _all_exit(processes: list, within: float) -> bool:
    """Whether ``processes`` all end (or are zombies: exited, not yet reaped by whoever inherited them) in time."""
    deadline = time.monotonic() + within
    while any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in processes):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def test_an_interrupted_run_leaves_complete_files_and_resumes(client, tmp_path):
    folder = tmp_path / "archive"
    (source,) = write_archive(folder, 1, 3.0)
    count = 24  # enough work that Ctrl-C comes in the middle of the run (copies: the same bytes analyse alike)
    for copy in range(1, count):
        shutil.copytree(source.path, folder / f"copy{copy:02d}")
    alone = analyse_recording(source.path)
    out = tmp_path / "out"
    # In a session of its own, as a terminal's foreground job: Ctrl-C signals the driver and its workers alike.
    run = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "analyse", str(folder), "-o",
                            str(out), "--workers", "2", "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while not any((out / "windows").glob("*.parquet")):  # the first recordings done, most not
        assert run.poll() is None and time.monotonic() < deadline, run.communicate()
        time.sleep(0.01)
    workers = psutil.Process(run.pid).children(recursive=True)
    os.killpg(run.pid, signal.SIGINT)
    _, stderr = run.communicate(timeout=60)
    # Exit status 130, and no worker died of the signal ("KeyboardInterrupt" tracebacks): the driver stopped them.
    # (Dask's sync() may log a NameError when Ctrl-C comes early in one of its calls: its bug, harmless.)
    assert run.returncode == 130 and "KeyboardInterrupt" not in stderr, stderr
    assert _all_exit(workers, within=10), workers  # its worker processes (and multiprocessing's tracker) too

    assert not [p for p in out.rglob("*") if p.name.startswith(".")]  # no temporary left
    done = sorted(p.name for p in (out / "windows").iterdir())
    assert 0 < len(done) < count
    recordings = find_recordings([folder])
    by_file = {f"{r.identifier}.parquet": r for r in recordings}
    for name in done:  # every file in place is complete and right
        assert pq.read_table(out / "windows" / name).replace_schema_metadata(None).equals(
            window_table(alone.records, by_file[name].name, VIBRATION_TOPIC, alone.start_time_ns))
    if (out / SUMMARY_FILE).exists():  # the summary lists them all, and them only
        listed = pq.read_table(out / SUMMARY_FILE, columns=["windows_file"]).column(0).to_pylist()
        assert sorted(Path(name).name for name in listed) == done

    again = analyse_fleet(recordings, FleetSettings(out), client)
    skipped = sorted(Path(row["windows_file"]).name for row in again.rows if row["status"] == "skipped")
    assert skipped == done and again.progress.analysed == count - len(done) and again.progress.failed == 0
