"""A stop request that signal handlers can set: :class:`StopFlag`.

Python runs a signal handler in the main thread between two bytecodes, and that includes the bytecodes of a handler
already running, so a handler can be entered again before it returns. A handler must therefore never take a lock:
``threading.Event.set`` takes the event's lock, and deadlocks when a second signal lands while the first handler
holds it, or when the signal lands while the main thread holds it inside ``Event.wait``. A :class:`StopFlag` is a
plain attribute: setting it is atomic under the GIL, from a handler or from any thread, and it is waited for by
polling.
"""

from __future__ import annotations

import time

__all__ = ["StopFlag"]


class StopFlag:
    """Like ``threading.Event`` for a stop request, but without a lock (see the module docstring).

    ``wait`` looks at the flag every :attr:`POLL_SECONDS`, so it notices a request made meanwhile within that time.
    """

    #: Longest sleep of :meth:`wait` between two looks at the flag [s].
    POLL_SECONDS = 0.005

    def __init__(self) -> None:
        self._requested = False

    def set(self) -> None:
        """Request the stop (safe in a signal handler and from any thread)."""
        self._requested = True

    def is_set(self) -> bool:
        """Whether a stop was requested."""
        return self._requested

    def wait(self, timeout: float) -> bool:
        """Sleep until a stop is requested or ``timeout`` seconds have passed; return :meth:`is_set`."""
        deadline = time.monotonic() + timeout
        while not self._requested:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            time.sleep(min(remaining, self.POLL_SECONDS))
        return self._requested
