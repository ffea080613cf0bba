"""What every soak script measures: resident memory and CPU share of the processes under test, and the verdict.

A soak samples each process's RSS (``/proc/<pid>/status`` VmRSS) and CPU time (``/proc/<pid>/stat`` utime + stime)
every ``interval`` seconds. Its verdict: RSS flat within :data:`FLAT_MB` after the warm-up (max − min of the samples
from ``warm_up`` seconds on), and the CPU share (CPU seconds / wall seconds, 1.0 = one core) over the run.
"""

from __future__ import annotations

import argparse
import os
import platform
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

#: RSS must stay within this band [MB] after the warm-up (issue 26.3).
FLAT_MB = 5.0
_TICKS = os.sysconf("SC_CLK_TCK")


def rss_mb(pid: int) -> float:
    """Resident set size of a process [MB], from /proc/<pid>/status."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for {pid}")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time a process used so far [s], from /proc/<pid>/stat."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICKS


def machine() -> str:
    """One line: the date (UTC), the machine, its cores and load, the Python."""
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return (f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC, {platform.node()} {platform.machine()}, {os.cpu_count()} "
            f"cores, load {load}, Python {platform.python_version()}, nice {os.nice(0)}")


@dataclass
class ResourceLog:
    """RSS and CPU time of named processes, sampled over a soak (see the module docstring)."""

    pids: dict[str, int]
    warm_up: float = 60.0
    start: float = field(default_factory=time.monotonic)
    times: list[float] = field(default_factory=list)
    rss: dict[str, list[float]] = field(default_factory=dict)
    cpu: dict[str, list[float]] = field(default_factory=dict)

    def sample(self, extra: str = "") -> None:
        """Take one sample of every process and print it as a row (``extra`` appended)."""
        self.times.append(time.monotonic() - self.start)
        for name, pid in self.pids.items():
            self.rss.setdefault(name, []).append(rss_mb(pid))
            self.cpu.setdefault(name, []).append(cpu_seconds(pid))
        columns = "  ".join(f"{self.rss[name][-1]:8.1f} MB" for name in self.pids)
        print(f"{self.times[-1]:7.0f} s  {columns}  {extra}", flush=True)

    def header(self, extra: str = "") -> None:
        print(f"{'t':>9}  " + "  ".join(f"{name[:11]:>11}" for name in self.pids) + f"  {extra}", flush=True)

    def summary(self) -> bool:
        """Print each process's RSS figures and CPU share; True when every RSS stayed flat after the warm-up."""
        flat = True
        warm = [i for i, t in enumerate(self.times) if t >= self.warm_up] or [len(self.times) - 1]
        wall = self.times[-1] - self.times[0]
        for name in self.pids:
            rss, cpu = self.rss[name], self.cpu[name]
            after = [rss[i] for i in warm]
            band = max(after) - min(after)
            share = (cpu[-1] - cpu[0]) / wall if wall > 0 else float("nan")
            flat &= band <= FLAT_MB
            print(f"{name}: RSS start {rss[0]:.1f} MB, after warm-up ({self.warm_up:g} s) {after[0]:.1f} MB, end "
                  f"{rss[-1]:.1f} MB, max {max(rss):.1f} MB; band after warm-up {band:.1f} MB "
                  f"({'flat' if band <= FLAT_MB else 'NOT flat'} within {FLAT_MB:g} MB); CPU share {share:.1%} "
                  f"of one core over {wall:.0f} s")
        return flat


def sample_until(log: ResourceLog, minutes: float, interval: float, alive, extra=lambda: "") -> bool:
    """Sample ``log`` every ``interval`` s for ``minutes``; False (with a message) as soon as ``alive()`` is not."""
    log.sample(extra())
    deadline = log.start + minutes * 60.0
    next_sample = log.start + interval
    while next_sample <= deadline + 1e-6:
        time.sleep(max(0.0, next_sample - time.monotonic()))
        problem = alive()
        if problem:
            print(problem, file=sys.stderr)
            return False
        log.sample(extra())
        next_sample += interval
    return True


def stop_process(process: subprocess.Popen, how: int = signal.SIGINT, timeout: float = 20.0) -> None:
    """Stop a process under test: ``how`` (SIGINT lets a node finish its outputs), then kill it after ``timeout``."""
    if process.poll() is not None:
        return
    process.send_signal(how)
    try:
        process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()


def soak_arguments(description: str) -> argparse.ArgumentParser:
    """The options every soak takes: its length, the RSS sampling interval and the warm-up before RSS must stay
    flat (:class:`ResourceLog`); a script adds its own."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--interval", type=float, default=30.0, help="seconds between RSS samples")
    parser.add_argument("--warm-up", type=float, default=60.0, help="seconds before RSS must stay flat")
    return parser
