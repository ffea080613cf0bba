"""Offline analysis on two processes, with exactly the results of one pipeline.

The main process runs the monitor pipeline over a recording, forwards. A worker process (forked, so it shares the
loaded code) ingests the same chunks with a pipeline of its own — which windows a stream yields depends on its
chunks alone, never on their analysis — and analyses windows from the other end: the windows are taken in blocks of
:data:`BLOCK` (a recording shorter than that is one block), and in each block the main process takes windows from
the front while the worker takes them from the back, until the two meet; then the worker goes on with the back of
the next block. So neither waits for the other except where they meet, and the work splits itself however fast each
runs (the main process also writes the outputs). For each window with a tone the worker also predicts the damper for
the dominant tone, ahead of the squeal decision, which only the main pipeline makes.

The main pipeline takes a window's analysis from the worker only if the window's samples match (a checksum), and a
prediction only for the very tone it was made for; everything else it computes itself. Both stages are pure
functions (of a window's samples, and of a tone and the configuration), so the output is the same as the plain
pipeline's, byte for byte (``test_prefetch.py`` checks that on every bundled recording).
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import multiprocessing.connection
import os
import warnings
import zlib
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection
from types import TracebackType

import numpy as np

from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.layout import Dimension
from frictiondamper_ros.physics.dimensional import DamperPrediction, PredictionUncertainty
from frictiondamper_ros.signals import Tone, ToneAnalysis

#: One chunk as :meth:`MonitorPipeline.process_chunk` takes it: (samples, time [ns], layout dims, data offset).
Chunk = tuple[np.ndarray, int, tuple[Dimension, ...], int]
Prediction = tuple[DamperPrediction, PredictionUncertainty]


def cpus_available() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0))


#: Windows between two collections of the youngest generation while :func:`collector_paused` is in force.
COLLECT_EVERY = 1024


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """Turn the cyclic garbage collector's automatic passes off (a forked worker inherits that).

    The pipeline makes no reference cycles (``test_prefetch.py`` checks that a replay leaves none), so reference
    counting frees everything and the passes, every 700 allocations, only cost time: 3–6 % of an offline replay of
    two_modes_drift in two interleaved A/B runs (in two processes a pass also writes to the shared pages of the
    objects it visits). Both processes still collect the youngest generation every :data:`COLLECT_EVERY` windows,
    so that a cycle would not pile up.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _collect_young(window: int) -> None:
    """Every :data:`COLLECT_EVERY` windows, collect the youngest generation if :func:`collector_paused` is on."""
    if window % COLLECT_EVERY == 0 and not gc.isenabled():
        gc.collect(0)


def _checksum(samples: np.ndarray) -> int:
    """A cheap fingerprint of a window: CRC-32 of every 16th sample (any misalignment changes all of them)."""
    return zlib.crc32(np.ascontiguousarray(samples[::16]))


#: Seconds the main process waits for an awaited worker message before giving the worker up.
WORKER_TIMEOUT = 10.0
#: Windows per block. Small blocks keep both processes busy to the end: once they meet in a block, the worker goes
#: on to the back of the next while the main process writes the outputs of the rest of this one (16: ~5 % faster
#: than one block for the whole recording, ``benchmarks/bench_replay.py``). The worker holds one block of windows.
BLOCK = 16
# Shared state: main's next window, the worker's block, its lowest claimed window, and the batches it has sent.
_FRONT, _BLOCK, _BACK, _SENT = 0, 1, 2, 3
_NONE = 1 << 62  # _BACK before the worker has claimed a window of its block; _FRONT once the main process stops


def _work(config: MonitorConfig, chunks: Callable[[], Iterable[Chunk]], state, lock, connection: Connection) -> None:
    """Worker: from the back of each block, claim a window the main process has not reached, analyse it (and
    predict for its tone); where the two meet, send the block's results in one message and go on to the next block.

    The main process needs none of a block's results before the last one analysed (the lowest window claimed), so
    one message per block costs it no waiting, and one pickle of several results, which shares their class
    references and field names, is cheaper than one per window.

    The last message is None, or the text of the error that stopped the worker early. An error of ``chunks`` itself
    (e.g. a damaged recording) just ends the worker's stream: the main process meets it too and reports it.
    """
    last = None
    try:
        pipeline = MonitorPipeline(config)
        stream = iter(chunks())
        pending: list[np.ndarray] = []  # windows from number `first` on
        first = 0
        exhausted = False
        while state[_FRONT] < _NONE:
            while len(pending) < BLOCK and not exhausted:
                try:
                    data, time_ns, dims, data_offset = next(stream)
                except Exception:  # the end, or a damaged recording the main process reads and reports itself
                    exhausted = True
                    break
                pending += [window.samples for window in pipeline.ingest(data, time_ns, dims, data_offset).windows]
            batch = []
            for offset in range(min(len(pending), BLOCK) - 1, -1, -1):
                number = first + offset
                with lock:
                    if number < state[_FRONT]:  # the main process has it: they met
                        break
                    state[_BACK] = number
                samples = pending[offset]
                analysis = pipeline.analyse_window(samples)
                prediction = None
                if analysis.valid and analysis.tones:
                    try:
                        prediction = pipeline.predict_tone(analysis.tones[0])
                    except (ValueError, ArithmeticError):
                        prediction = None  # the main pipeline reports it, computing it itself
                batch.append((number, _checksum(samples), analysis, prediction))
                _collect_young(number)
            if batch:
                connection.send(batch)
            with lock:
                state[_BLOCK], state[_BACK] = first // BLOCK + 1, _NONE
                state[_SENT] += bool(batch)
            del pending[:BLOCK]
            first += BLOCK
            if exhausted and not pending:
                break
    except Exception as error:  # the main process computes whatever the worker did not deliver, and warns
        last = f"{type(error).__name__}: {error}"
    finally:
        try:
            connection.send(last)
        finally:
            connection.close()


class PrefetchingPipeline(MonitorPipeline):
    """A :class:`MonitorPipeline` that takes window analyses and predictions from a worker process when they match.

    Parameters
    ----------
    config : MonitorConfig
    chunks : callable
        Returns a fresh iterable of the very chunks that will be fed to :meth:`process_chunk`, in order (the worker
        calls it to read the recording itself).
    parallel : bool
        Start the worker (False: a plain pipeline).

    Use as a context manager; the worker starts on entry and is joined on exit.
    """

    def __init__(self, config: MonitorConfig, chunks: Callable[[], Iterable[Chunk]], parallel: bool = True) -> None:
        super().__init__(config)
        self._chunks = chunks
        self._parallel = bool(parallel)
        self._process: multiprocessing.process.BaseProcess | None = None
        self._connections: list[Connection] = []
        self._ready: dict[int, tuple[int, ToneAnalysis, Prediction | None]] = {}
        self._window = -1
        self._received = 0  # batches received
        self._state = self._lock = None
        self._speculated: tuple[Tone, Prediction] | None = None
        self._valid = True
        self._frozen = False
        self.windows_from_worker = 0
        self.predictions_from_worker = 0

    def __enter__(self) -> PrefetchingPipeline:
        if self._parallel:
            context = multiprocessing.get_context("fork")  # the child reuses the loaded modules
            # Keep the garbage collector off the objects both processes share while the worker runs: collecting
            # them writes to every page they are on, which copy-on-write then copies in both processes.
            gc.freeze()
            self._frozen = True
            try:
                self._lock = context.Lock()
                self._state = context.RawArray("q", [0, 0, _NONE, 0])
                receiver, sender = context.Pipe(duplex=False)
                self._process = context.Process(target=_work, daemon=True, name="frictiondamper-prefetch",
                                                args=(self.config, self._chunks, self._state, self._lock, sender))
                self._process.start()
            except OSError as error:  # no process to be had (limits): one process does it all
                warnings.warn(f"offline analysis worker not started ({error}); analysing in one process",
                              RuntimeWarning, stacklevel=2)
                self._state = self._process = None
                gc.unfreeze()
                self._frozen = False
                return self
            sender.close()
            self._connections.append(receiver)
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self._stop_worker()
        while self._connections:
            self._drain(wait=True)
        if self._process is not None:
            self._process.join(timeout=10)
            if self._process.is_alive():
                self._process.kill()
                self._process.join()
            self._process = None
        if self._frozen:
            gc.unfreeze()
            self._frozen = False

    def _stop_worker(self) -> None:
        if self._state is not None:
            with self._lock:
                self._state[_FRONT] = _NONE  # every window is the main process's: the worker stops at its next

    def _drain(self, wait: bool = False) -> None:
        """Move whatever the worker has sent into ``_ready`` (if ``wait``, wait until something arrives).

        A worker silent for :data:`WORKER_TIMEOUT` while awaited is given up (killed; the main process computes).
        """
        if not wait and self._state[_SENT] == self._received:  # nothing new: no system call
            return
        if wait:
            ready = multiprocessing.connection.wait(self._connections, WORKER_TIMEOUT)
            if not ready:
                warnings.warn(f"offline analysis worker silent for {WORKER_TIMEOUT:g} s: given up, the main "
                              "process computes its windows", RuntimeWarning, stacklevel=2)
                self._abandon()
                return
        else:
            ready = list(self._connections)
        for connection in ready:
            while connection.poll():
                try:
                    message = connection.recv()
                except (EOFError, OSError) as error:
                    message = f"lost: {error!r}"
                if message is None or isinstance(message, str):  # the worker is done
                    if message is not None:
                        warnings.warn(f"offline analysis worker stopped early ({message}); the main process "
                                      "computes its windows", RuntimeWarning, stacklevel=2)
                    self._connections.remove(connection)
                    connection.close()
                    break
                self._received += 1
                for number, checksum, analysis, prediction in message:
                    self._ready[number] = (checksum, analysis, prediction)

    def _abandon(self) -> None:
        self._stop_worker()
        for connection in self._connections:
            connection.close()
        self._connections.clear()
        if self._process is not None and self._process.is_alive():
            self._process.kill()

    def reconfigure(self, config: MonitorConfig):
        """As :meth:`MonitorPipeline.reconfigure`; the worker's results (made for the old one) are no longer used."""
        self._valid = False
        self._stop_worker()
        return super().reconfigure(config)

    def _worker_has(self, number: int) -> bool:
        """True if the worker has claimed window ``number``; otherwise the main process claims it."""
        block = number // BLOCK
        with self._lock:
            state = self._state
            if state[_BLOCK] > block or (state[_BLOCK] == block and number >= state[_BACK]):
                return True
            state[_FRONT] = number + 1
            return False

    def analyse_window(self, samples: np.ndarray) -> ToneAnalysis:
        self._window += 1
        self._speculated = None
        number = self._window
        _collect_young(number)
        if self._connections:
            self._drain()  # also when the window is the main process's: a full pipe would stall the worker
            if self._valid and self._worker_has(number):
                while number not in self._ready and self._connections:  # claimed and not sent yet: wait for it
                    self._drain(wait=True)
        ready = self._ready.pop(number, None)
        if ready is not None and self._valid and ready[0] == _checksum(samples):
            _, analysis, prediction = ready
            self.windows_from_worker += 1
            if prediction is not None:
                self._speculated = (analysis.tones[0], prediction)
            return analysis
        return super().analyse_window(samples)

    def predict_tone(self, tone: Tone) -> Prediction:
        speculated, self._speculated = self._speculated, None
        if speculated is not None and speculated[0] is tone and self._valid:
            self.predictions_from_worker += 1
            return speculated[1]
        return super().predict_tone(tone)
