"""Test-wide set-up: keep DDS on loopback with a domain of this process's own, before rclpy is imported."""

import importlib.util
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

# The tests send Ctrl-C (SIGINT) to the commands they start, as a terminal does to its foreground job. A suite
# started as a background job without job control (bash's `cmd &` in a script) inherits SIGINT ignored, and an
# ignored signal stays ignored across exec: its children would never see the Ctrl-C. A handler resets on exec.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# A domain per test process so parallel runs (developers, CI) never see each other's topics. Domain IDs 0..101 are
# safe with Fast DDS's default port mapping; 1..100 here.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
# Under pytest-xdist (``-n``) each worker takes the next domain after the run's (gw0 keeps it): workers never see
# each other's nodes either ("another monitor on the domain" is a test case).
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "")
if _WORKER.startswith("gw"):
    os.environ["ROS_DOMAIN_ID"] = str(1 + (int(os.environ["ROS_DOMAIN_ID"]) - 1 + int(_WORKER[2:])) % 100)
os.environ.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "1")

ROOT = Path(__file__).resolve().parents[1]


def pytest_collection_modifyitems(config, items):
    """Without rclpy, the tests marked ``ros`` are skipped saying why (``-m "not ros"`` deselects them instead)."""
    if importlib.util.find_spec("rclpy") is None:
        skip = pytest.mark.skip(reason='needs ROS 2 Jazzy (rclpy): pip install -e ".[ros,test]" or source ROS')
        for item in items:
            if item.get_closest_marker("ros") is not None:
                item.add_marker(skip)


@pytest.fixture(scope="session")
def colcon_install(tmp_path_factory) -> Path:
    """`colcon build` of this package into a temporary workspace, once per session; returns the install prefix."""
    colcon = shutil.which("colcon") or str(Path(sys.prefix) / "bin" / "colcon")
    if not Path(colcon).exists():
        pytest.skip("colcon is part of the test extra")
    workspace = tmp_path_factory.mktemp("colcon")
    subprocess.run(
        [colcon, "--log-base", str(workspace / "log"), "build", "--paths", str(ROOT),
         "--build-base", str(workspace / "build"), "--install-base", str(workspace / "install")],
        cwd=workspace, check=True, capture_output=True, text=True, timeout=300,
    )
    return workspace / "install" / "frictiondamper_ros"


@pytest.fixture(scope="session")
def installed_env(colcon_install) -> dict[str, str]:
    """Environment in which the colcon-installed package shadows the checkout (as `source install/setup.bash`)."""
    site_packages = next((colcon_install / "lib").glob("python3*/site-packages"))
    return {**os.environ, "PYTHONPATH": str(site_packages)}


@pytest.fixture
def ros():
    """A fresh rclpy context with the squeal monitor and a probe: call it to start them spinning in the background
    (ros_harness.running_monitor); rclpy is imported only by the tests that ask for this."""
    from ros_harness import running_monitor

    with running_monitor() as start:
        yield start


@pytest.fixture
def node_processes(monkeypatch):
    """Every process started (subprocess.Popen recorded) during the test; those left running are killed after it."""
    started = []

    class RecordedPopen(subprocess.Popen):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            started.append(self)

    monkeypatch.setattr(subprocess, "Popen", RecordedPopen)
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
            process.wait()


@pytest.fixture
def failing_recorder(monkeypatch) -> list:
    """The bag recorder replaced by one that raises ``RuntimeError("no recorder today")``; returns the nodes it was
    handed (to check their context was shut down)."""
    from frictiondamper_ros.ros import recorder

    nodes = []

    def failing(node, *args, **kwargs):
        nodes.append(node)
        raise RuntimeError("no recorder today")

    monkeypatch.setattr(recorder, "Recorder", failing)
    return nodes
