"""Soak of the closed loop: wheel_rig and squeal_monitor (control enabled) for ``--minutes``; RSS, CPU, nothing lost.

Both nodes run as processes with the parameters of bags/closed_loop/scenario.yaml, the monitor's normal-force
control enabled from the start: the rig's squeal is suppressed within seconds and the loop then runs on, the
monitor analysing every window and commanding the rig. Reported (benchmarks/soak_common.py): each node's RSS every
``--interval`` s, flat within 5 MB after the warm-up or not, and its CPU share; the rig's worst lag behind real
time (its /diagnostics); nothing lost: the monitor's last window record counts no chunk lost in a sequence gap
(``lost_chunks``: the rig's publication sequence numbers ran on without a gap from the first chunk the monitor
got) and none was rejected; the counts of chunks published and received are printed beside (each from its node's
periodic status or latest record, so they differ by up to a status period's chunks).

Run: ``nice .venv/bin/python benchmarks/soak_closed_loop.py [--minutes 60] [--interval 30]``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 - os.getpid() % 40))

import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from soak_common import ResourceLog, machine, sample_until, soak_arguments, stop_process

from frictiondamper_ros.scenario.closed_loop import load_closed_loop_scenario

ROOT = Path(__file__).resolve().parents[1]


class Latest:
    """The latest status values per status name (/diagnostics) and of the monitor's window records."""

    def __init__(self) -> None:
        self.values: dict[str, dict[str, str]] = {}
        self._lock = threading.Lock()

    def __call__(self, array: DiagnosticArray) -> None:
        with self._lock:
            for status in array.status:
                self.values[status.name] = {kv.key: kv.value for kv in status.values}

    def get(self, prefix: str) -> dict[str, str]:
        with self._lock:
            return next((v for name, v in self.values.items() if name.startswith(prefix)), {})


def _start(directory: Path) -> list[subprocess.Popen]:
    scenario = load_closed_loop_scenario(ROOT / "bags" / "closed_loop" / "scenario.yaml")
    processes = []
    for module, values in (("squeal_monitor", {**scenario.monitor_values, "control.enabled": True}),
                           ("wheel_rig", scenario.rig_values)):
        path = directory / f"{module}.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": values}}))
        processes.append(subprocess.Popen([sys.executable, "-m", f"frictiondamper_ros.ros.{module}", "--ros-args",
                                           "--params-file", str(path)], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL))
    return processes


def main() -> int:
    parser = soak_arguments(__doc__.splitlines()[0])
    args = parser.parse_args()
    print(f"soak_closed_loop: {args.minutes:g} min; {machine()}")
    rclpy.init()
    node = rclpy.create_node("soak_closed_loop")
    statuses, windows = Latest(), Latest()
    node.create_subscription(DiagnosticArray, "/diagnostics", statuses, 100)
    node.create_subscription(DiagnosticArray, "/squeal_monitor/windows", windows, 1000)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    with tempfile.TemporaryDirectory() as scratch:
        monitor, rig = processes = _start(Path(scratch))
        try:
            time.sleep(5.0)  # both started and discovered; the RSS warm-up covers the rest
            log = ResourceLog({"squeal_monitor": monitor.pid, "wheel_rig": rig.pid}, warm_up=args.warm_up)
            log.header()
            start_published = int(statuses.get("wheel_rig").get("chunks_published", 0))
            start_received = int(windows.get("squeal_monitor").get("chunks_received", 0))

            def alive():
                exited = [p.args[2] for p in processes if p.poll() is not None]
                return f"exited: {exited}" if exited else None

            def row() -> str:
                r, w = statuses.get("wheel_rig"), windows.get("squeal_monitor")
                return (f"rig published {r.get('chunks_published', '-')}, worst lag "
                        f"{r.get('worst_lag_since_start [chunks]', '-')} chunks; monitor received "
                        f"{w.get('chunks_received', '-')}, lost {w.get('lost_chunks', '-')}")

            if not sample_until(log, args.minutes, args.interval, alive, row):
                return 1
            flat = log.summary()
            rig_values = statuses.get("wheel_rig")
            rig.send_signal(signal.SIGINT)
            rig.wait(timeout=30)
            time.sleep(2.0)
            last = windows.get("squeal_monitor")
            published = int(rig_values.get("chunks_published", -1))
            received, lost = int(last.get("chunks_received", 0)), int(last.get("lost_chunks", -1))
            ok = lost == 0 and last.get("rejected_chunks") == "0"
            print(f"from the first sample on: rig published {published - start_published} chunks (its last status), "
                  f"monitor received {received - start_received}; lost in sequence gaps {lost}, rejected "
                  f"{last.get('rejected_chunks')}; rig's worst lag {rig_values.get('worst_lag_since_start [chunks]')}"
                  f" chunks: {'nothing lost' if ok else 'LOST'}")
            return 0 if flat and ok else 1
        finally:
            for process in processes:
                stop_process(process)
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
