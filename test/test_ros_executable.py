"""Signals and spinning of the package's executables (frictiondamper_ros.ros.executable), in this process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from frictiondamper_ros.ros.executable import POLL_SECONDS, init, spin_until, stop_on_signals  # noqa: E402
from frictiondamper_ros.ros.stop_flag import StopFlag  # noqa: E402


@pytest.fixture
def executor():
    context = rclpy.Context()
    init(context=context)
    node = rclpy.create_node("spin_probe", context=context, start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield executor
    executor.shutdown()
    node.destroy_node()
    context.try_shutdown()


def _spin_in_thread(executor, stop: StopFlag) -> threading.Thread:
    thread = threading.Thread(target=spin_until, args=(executor, stop), daemon=True)
    thread.start()
    time.sleep(5 * POLL_SECONDS)  # the executor is inside its wait now
    assert thread.is_alive()
    return thread


def test_spin_ends_when_the_context_is_shut_down_behind_its_back(executor):
    """What rclpy's signal thread does on SIGTERM: rcl_shutdown() with no on_shutdown callback to wake the executor.

    ``rclpy.spin`` waits forever here (it has no timeout); ``spin_until`` notices within its poll interval. The
    join allows 20 poll intervals: a loaded CI machine can delay the thread that much, a hang is forever.
    """
    thread = _spin_in_thread(executor, StopFlag())
    executor.context.handle.shutdown()  # rcl_shutdown only, as rclpy::shutdown_contexts() does
    thread.join(timeout=20 * POLL_SECONDS)
    assert not thread.is_alive(), "spin did not notice the shut-down context"


def test_spin_ends_when_stop_is_set(executor):
    stop = StopFlag()
    thread = _spin_in_thread(executor, stop)
    stop.set()
    thread.join(timeout=20 * POLL_SECONDS)
    assert not thread.is_alive()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signals_set_the_event_and_never_raise(signum):
    calls = []
    before = signal.getsignal(signum)
    with stop_on_signals(lambda: calls.append(1)) as stop:
        os.kill(os.getpid(), signum)
        os.kill(os.getpid(), signum)  # a second one during "clean-up" is just as harmless
        time.sleep(0.05)  # Python runs the handler at its next bytecode in the main thread
        assert stop.is_set()
    assert calls == [1, 1]
    assert signal.getsignal(signum) is before


#: A process that waits on its stop request while another thread sends it SIGINT after SIGINT, as fast as it can.
_SIGNAL_STORM = textwrap.dedent("""
    import os, signal, threading
    from frictiondamper_ros.ros.executable import stop_on_signals

    def storm():
        for _ in range(20_000):
            os.kill(os.getpid(), signal.SIGINT)

    with stop_on_signals(ignore_after=True) as stop:
        sender = threading.Thread(target=storm, daemon=True)
        sender.start()
        while sender.is_alive():
            stop.wait(0.0001)
    assert stop.is_set()
""")


def test_a_storm_of_signals_never_deadlocks_the_handler():
    """Python runs a signal handler between two bytecodes of the main thread, those of a running handler included.

    A handler that takes a lock (``threading.Event.set`` does) deadlocks when the next signal lands while it holds
    it, or while the main thread holds it in ``Event.wait``: CI saw a node, sent SIGINT every 5 ms, hang in
    ``stop.set()`` nested in ``stop.set()`` until it was killed. 20 000 signals hung 5 of 5 runs before the fix.
    The 60 s bound is for a loaded machine (the storm takes about a second); a deadlock is forever.
    """
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    process = subprocess.Popen([sys.executable, "-c", _SIGNAL_STORM], env=env, stderr=subprocess.PIPE, text=True)
    try:
        _, stderr = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()  # SIGTERM would only reach the deadlocked handler
        process.communicate()
        pytest.fail("the signal handler deadlocked")
    assert process.returncode == 0, stderr


def test_init_installs_no_rclpy_signal_handlers(executor):
    from rclpy.signals import SignalHandlerOptions, get_current_signal_handlers_options

    assert get_current_signal_handlers_options() == SignalHandlerOptions.NO


def test_an_ending_executable_ignores_further_stop_signals():
    """After run_node's clean-up, a late SIGINT must not kill the process while the interpreter finalizes."""
    before = {signum: signal.getsignal(signum) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        with stop_on_signals(ignore_after=True):
            pass
        assert all(signal.getsignal(signum) is signal.SIG_IGN for signum in before)
    finally:
        for signum, handler in before.items():
            signal.signal(signum, handler)
