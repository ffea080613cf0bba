"""The monitor's periodic status, by the ``diagnostic_updater`` convention: one status per period, not per window.

Every window still has its own record (on ``~/windows``); ``/diagnostics`` carries one status per monitor and per
period (1 s by default) that summarises the period: the worst level, the latest tone and damper numbers, how many
windows, and the stream counters. A period in which no chunk arrived is an ERROR "no data for N s": a monitor whose
sensor died says so, instead of falling silent.

:class:`PeriodicStatus` is fed the results as they come and asked for the summary when the period ends, by the node's
timer (wall clock) or by offline analysis (recording clock), so both write the same statuses for the same data.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.pipeline import Counters, Level, MonitorResult


@dataclass(frozen=True)
class PeriodStatus:
    """The summary of one period: level, one-line message and key/values (for a DiagnosticStatus)."""

    stamp_ns: int
    level: Level
    message: str
    values: tuple[tuple[str, str], ...]


@dataclass
class PeriodTally:
    """What one period saw: windows by level, rejected chunks, its worst and its latest publishable result."""

    started_ns: int
    windows: dict[Level, int] = field(default_factory=lambda: dict.fromkeys(Level, 0))
    rejected_chunks: int = 0
    worst: MonitorResult | None = None
    latest_squeal: MonitorResult | None = None

    def add(self, result: MonitorResult) -> None:
        if result.kind == "window":
            self.windows[result.level] += 1
        elif result.kind == "chunk":
            self.rejected_chunks += 1
        if self.worst is None or result.level >= self.worst.level:
            self.worst = result
        if result.publishable:
            self.latest_squeal = result


class PeriodicStatus:
    """Accumulates the results of each period and summarises it (see the module docstring).

    Times are in whichever clock the caller uses (the node's wall clock, or a recording's), in ns.
    """

    def __init__(self, start_ns: int) -> None:
        self._tally = PeriodTally(start_ns)
        self._start_ns = start_ns  # the silence before any data counts from here
        self._last_data_ns: int | None = None
        self._counters: Counters | None = None

    def add(self, result: MonitorResult, now_ns: int) -> None:
        """Count one result (a window, a rejected chunk or a re-evaluation) that arrived at ``now_ns``."""
        self._tally.add(result)
        self._counters = result.counters
        self.note_data(now_ns)

    def note_data(self, now_ns: int) -> None:
        """A chunk arrived at ``now_ns``, whether or not it completed a window."""
        self._last_data_ns = now_ns

    def close_period(self, now_ns: int) -> PeriodStatus:
        """The status of the period that ends at ``now_ns``; the next period starts there."""
        tally, self._tally = self._tally, PeriodTally(now_ns)
        values = [(keys.PERIOD, f"{(now_ns - tally.started_ns) / 1e9:.3g}"),
                  *((f"windows_{level.name.lower()}", str(count)) for level, count in tally.windows.items()),
                  (keys.REJECTED_CHUNKS_IN_PERIOD, str(tally.rejected_chunks))]
        if tally.latest_squeal is not None:
            values += _latest_numbers(tally.latest_squeal)
        if self._counters is not None:
            values += _counter_values(self._counters)
        if tally.worst is None:
            if self._last_data_ns is not None and self._last_data_ns >= tally.started_ns:
                return PeriodStatus(now_ns, Level.OK, "receiving data, no window completed yet", tuple(values))
            since = self._start_ns if self._last_data_ns is None else self._last_data_ns  # the whole silence
            never = " (none since the start)" if self._last_data_ns is None else ""
            return PeriodStatus(now_ns, Level.ERROR, f"no data for {(now_ns - since) / 1e9:.1f} s{never}",
                                tuple(values))
        return PeriodStatus(now_ns, tally.worst.level, _message(tally), tuple(values))


def _message(tally: PeriodTally) -> str:
    counts = f"{sum(tally.windows.values())} windows"
    worst, latest = tally.worst, tally.latest_squeal
    if worst.level == Level.ERROR:
        return f"{worst.message} ({counts}, {tally.windows[Level.ERROR]} rejected)"
    if latest is not None:
        p = latest.prediction
        return (f"squeal {latest.tone.frequency:.1f} Hz, predicted power {p.power:.3g} W ({p.regime}), "
                f"optimal normal force {p.optimal_normal_force:.4g} N ({counts})")
    return f"{worst.message} ({counts})"


def _latest_numbers(result: MonitorResult) -> list[tuple[str, str]]:
    """The numbers of the period's latest publishable window, under the keys the window records use."""
    p, tone = result.prediction, result.tone
    return [(keys.LATEST_SQUEAL_STAMP, f"{result.stamp_ns / 1e9:.9f}"),
            (keys.FREQUENCY, f"{tone.frequency:.9g}"),
            (keys.DISPLACEMENT_AMPLITUDE, f"{tone.displacement_amplitude:.9g}"),
            (keys.REGIME, p.regime),
            (keys.POWER, f"{p.power:.9g}"),
            (keys.OPTIMAL_NORMAL_FORCE, f"{p.optimal_normal_force:.9g}"),
            (keys.MAX_POWER, f"{p.max_power:.9g}")]


def _counter_values(c: Counters) -> list[tuple[str, str]]:
    return [(keys.CHUNKS_RECEIVED, str(c.chunks_received)),
            (keys.DROPPED_CHUNKS, str(c.chunks_rejected + c.chunks_lost)),
            (keys.GAPS, str(c.gaps)),
            (keys.STREAM_RESTARTS, str(c.stream_restarts)),
            (keys.WINDOWS_ANALYSED, str(c.windows_analysed))]
