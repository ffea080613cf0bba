"""The calibration's worker process: identifications off the monitor's window path.

:class:`WorkerProcess` is a :class:`concurrent.futures.Executor` of one child Python started as
``python -c "from frictiondamper_ros.monitor.calibration_worker import main; main()"`` (not ``-m``: the package
imports this module first). Unlike a multiprocessing pool it never re-imports the parent's main script (so a
script without an ``if __name__ == "__main__"`` guard, or a ROS node's entry point, is not run twice), and unlike
a thread it never holds the parent's interpreter lock. Jobs and results cross two pipes as length-prefixed
pickles, in order; a reader thread (blocked in ``read``, so it costs the window path nothing) completes the
futures. A child that dies fails its pending futures with :class:`~concurrent.futures.BrokenExecutor`.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import struct
import subprocess
import sys
import threading
from collections import deque
from concurrent.futures import BrokenExecutor, Executor, Future

__all__ = ["WorkerProcess"]

_LENGTH = struct.Struct("!Q")


def _send(stream, item) -> None:
    data = pickle.dumps(item, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_LENGTH.pack(len(data)) + data)
    stream.flush()


def _receive(stream):
    """The next item, or None at the end of the stream."""
    head = stream.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (size,) = _LENGTH.unpack(head)
    data = stream.read(size)
    return None if len(data) < size else pickle.loads(data)


class WorkerProcess(Executor):
    """One child process running submitted module-level functions in order (module docstring)."""

    def __init__(self) -> None:
        self._process = subprocess.Popen([sys.executable, "-c", f"from {__name__} import main; main()"],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self._pending: deque[Future] = deque()
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, name="calibration-worker-reader", daemon=True)
        self._reader.start()

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        with self._lock:
            try:
                self._pending.append(future)
                _send(self._process.stdin, (fn, args, kwargs))
            except (OSError, ValueError) as error:  # the child is gone, or the executor was shut down
                self._pending.remove(future)
                future.set_exception(BrokenExecutor(f"the calibration worker is gone ({error})"))
        return future

    def _read(self) -> None:
        while (item := _receive(self._process.stdout)) is not None:
            ok, value = item
            with self._lock:
                future = self._pending.popleft()
            future.set_result(value) if ok else future.set_exception(value)
        with self._lock:
            pending, self._pending = list(self._pending), deque()
        for future in pending:
            future.set_exception(BrokenExecutor(f"the calibration worker exited ({self._process.wait()})"))

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        with self._lock, contextlib.suppress(OSError):  # OSError: it has ended already
            self._process.stdin.close()  # the child ends at the end of its input
        if wait:
            self._process.wait()
            self._reader.join()


def main() -> None:
    """The child: jobs from stdin, (ok, result or exception) to stdout, until stdin ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group; the parent ends us
    source, sink = sys.stdin.buffer, os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())  # a stray print goes to stderr, not into the replies
    while (job := _receive(source)) is not None:
        fn, args, kwargs = job
        try:
            reply = (True, fn(*args, **kwargs))
        except Exception as error:  # the parent's future raises it
            reply = (False, error)
        _send(sink, reply)

