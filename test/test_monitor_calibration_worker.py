"""The calibration's worker process: jobs in order, exceptions carried back, a dead child fails its futures
instead of hanging the monitor, and a main script without a ``__main__`` guard is not run again by it."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from concurrent.futures import BrokenExecutor

import pytest

from frictiondamper_ros.monitor.calibration_worker import WorkerProcess


def test_jobs_come_back_in_order_and_errors_are_raised():
    worker = WorkerProcess()
    futures = [worker.submit(math.sqrt, float(k)) for k in range(5)]
    failing = worker.submit(math.sqrt, -1.0)
    assert [f.result(timeout=30) for f in futures] == [math.sqrt(k) for k in range(5)]
    with pytest.raises(ValueError, match="math domain"):
        failing.result(timeout=30)
    assert worker.submit(os.getpid).result(timeout=30) != os.getpid()  # another process
    worker.shutdown()


def test_a_killed_child_fails_its_futures_and_later_submissions():
    worker = WorkerProcess()
    pid = worker.submit(os.getpid).result(timeout=30)
    import time

    blocked = worker.submit(time.sleep, 30.0)
    os.kill(pid, signal.SIGKILL)
    with pytest.raises(BrokenExecutor):
        blocked.result(timeout=30)
    with pytest.raises(BrokenExecutor):
        worker.submit(os.getpid).result(timeout=30)
    worker.shutdown()


def test_an_unguarded_script_is_not_run_again(tmp_path):
    """A user's script that turns calibration on, without ``if __name__ == "__main__"``: it runs once (a
    multiprocessing spawn pool, the first worker, re-imported the main script in its child: two lines, and a
    RuntimeError in the child)."""
    script = tmp_path / "unguarded.py"
    script.write_text("from frictiondamper_ros.monitor import MonitorConfig\n"
                      "from frictiondamper_ros.monitor.calibration import CalibrationWindowStage\n"
                      "print('ran', flush=True)\n"
                      "CalibrationWindowStage(MonitorConfig.from_parameters({'calibration.enabled': True}))\n"
                      "import time; time.sleep(3.0)\n")  # time for a child to start and import what it imports
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60, check=False)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == ["ran"] and "Error" not in run.stderr
