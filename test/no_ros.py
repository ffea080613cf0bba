"""Run the ``frictiondamper`` command as on a machine without ROS, whatever this environment has installed.

The child process cannot import a ROS module (``sys.modules[name] = None`` makes ``import`` raise ImportError), has
no ament index, and its ``sys.prefix/share`` is an empty directory: the pure ``pip install`` a user gets without the
``ros`` extra, so the pure behaviour is tested in the ROS environment too.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

#: Top-level modules a machine without ROS does not have (the ``ros`` extra's packages that the code may import).
ROS_MODULES = ("rclpy", "rcl_interfaces", "std_msgs", "diagnostic_msgs", "builtin_interfaces", "ament_index_python",
               "rosidl_runtime_py", "rosidl_parser", "rpyutils")

_PRELUDE = """\
import os, sys
for name in {modules!r}:
    sys.modules[name] = None
os.environ.pop("AMENT_PREFIX_PATH", None)
sys.prefix = {prefix!r}
from frictiondamper_ros.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def run_without_ros(arguments: list[str], cwd: Path, timeout: float = 180) -> subprocess.CompletedProcess:
    """``frictiondamper ARGUMENTS`` in a child process without ROS (see the module docstring), run in ``cwd``."""
    empty_prefix = cwd / "no_ros_prefix"
    (empty_prefix / "share").mkdir(parents=True, exist_ok=True)
    script = _PRELUDE.format(modules=ROS_MODULES, prefix=str(empty_prefix))
    return subprocess.run([sys.executable, "-c", script, *arguments], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
