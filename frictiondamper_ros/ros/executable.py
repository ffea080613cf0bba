"""Start-up, spinning and shutdown shared by every rclpy executable of the package.

Why the package handles SIGINT and SIGTERM itself
-------------------------------------------------
rclpy's own handlers (Jazzy, rclpy 7.1) wake a background thread that first triggers the executors' signal guard
conditions and then calls ``rcl_shutdown()`` on every context, without the contexts' ``on_shutdown`` callbacks that
would wake an executor. An executor that wakes up on the guard condition *before* the context is shut down sees a
context that is still valid, finds nothing to do and waits again, with no timeout under ``rclpy.spin``; the
shutdown then never wakes it. SIGINT still ends such a process, because rclpy chains it to Python's handler, which
raises ``KeyboardInterrupt`` in the main thread; SIGTERM has no Python handler to chain to and hangs (issue 19:
4 of 8 bare rclpy nodes, 2 of 12 ``squeal_monitor`` runs). A second SIGINT during clean-up (``ros2 launch``
forwards one after the terminal's) raised ``KeyboardInterrupt`` inside ``destroy_node``.

So rclpy is initialised with ``SignalHandlerOptions.NO``; SIGINT and SIGTERM only set a
:class:`~frictiondamper_ros.ros.stop_flag.StopFlag` (:func:`stop_on_signals`), and :func:`spin_until` waits at most
:data:`POLL_SECONDS` at a time, so it notices the request, or a context shut down behind its back, within that
bound. No exception is ever raised from a signal, so the shutdown path cannot be interrupted by a second one, and
no lock is ever taken in a handler, so a signal landing in a handler cannot deadlock it (a ``threading.Event`` did,
under a SIGINT every 5 ms).
"""

from __future__ import annotations

import contextlib
import itertools
import re
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import rclpy
import yaml
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from frictiondamper_ros.ros.environment import ensure_loopback_domain
from frictiondamper_ros.ros.stop_flag import StopFlag

#: Longest wait of the executor before it looks at the stop event again [s]: the shutdown latency it adds.
POLL_SECONDS = 0.1

#: Signals that ask an executable to stop.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def stop_on_signals(on_stop: Callable[[], None] | None = None, *, ignore_after: bool = False
                    ) -> Iterator[StopFlag]:
    """Turn SIGINT and SIGTERM into a stop request (and a call of ``on_stop``) for the duration of the block.

    The handlers only set the flag and call ``on_stop``: they never raise, so a signal arriving during clean-up
    is harmless. ``on_stop`` must take no lock either: it may be entered again before it returns. On exit the
    previous handlers are restored, or, with ``ignore_after``, both signals are ignored from then on: an executable
    that is ending must not die of a late signal while the interpreter finalizes, and Python resets the handlers it
    installed to the default (terminate) there, but leaves an ignored signal ignored.
    Must be entered from the main thread.
    """
    stop = StopFlag()

    def handler(_signum: int, _frame: object) -> None:
        stop.set()
        if on_stop is not None:
            on_stop()

    previous = {signum: signal.signal(signum, handler) for signum in STOP_SIGNALS}
    try:
        yield stop
    finally:
        for signum, old in previous.items():
            signal.signal(signum, signal.SIG_IGN if ignore_after else old)


def init(args: Sequence[str] | None = None, context: rclpy.context.Context | None = None) -> None:
    """``rclpy.init`` without rclpy's signal handlers (see the module docstring)."""
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)


def spin_until(executor: Executor, stop: StopFlag) -> None:
    """Spin ``executor`` until ``stop`` is set or its context is shut down, waiting at most ``POLL_SECONDS``."""
    try:
        while not stop.is_set() and executor.context.ok():
            executor.spin_once(timeout_sec=POLL_SECONDS)
    except ExternalShutdownException:  # the context was shut down while the executor waited
        pass


@contextlib.contextmanager
def ros_node(name: str, on_stop: Callable[[], None]) -> Iterator[tuple[Node, StopFlag]]:
    """Initialise rclpy without its signal handlers, make a node, and turn SIGINT/SIGTERM into ``on_stop()``.

    For the command line's DDS subcommands (play, record). Yields the node and the flag the signals set;
    rclpy is shut down on exit. DDS stays on loopback unless the environment says otherwise
    (:func:`~frictiondamper_ros.ros.environment.ensure_loopback_domain`).
    """
    ensure_loopback_domain()
    with stop_on_signals(on_stop) as stop:
        context = rclpy.Context()
        init(context=context)
        node = rclpy.create_node(name, context=context, start_parameter_services=False)
        try:
            yield node, stop
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=context)


def driver_node(name: str, teardown: contextlib.ExitStack) -> tuple[Node, SingleThreadedExecutor]:
    """A node in a context of its own, added to an executor, for the tools that drive other processes (live replay,
    the closed loop); ``teardown`` shuts the executor down, then destroys the node and shuts the context down."""
    context = rclpy.Context()
    rclpy.init(context=context)
    teardown.callback(rclpy.try_shutdown, context=context)
    node = rclpy.create_node(name, context=context, start_parameter_services=False)
    teardown.callback(node.destroy_node)
    executor = SingleThreadedExecutor(context=context)
    teardown.callback(executor.shutdown, timeout_sec=0)
    executor.add_node(node)
    return node, executor


class BackgroundSpinner:
    """Spins ``executor`` in a daemon thread (:func:`spin_until`) until :meth:`stop`: for the tools that drive other
    processes (live replay, the closed loop) while their own node records."""

    def __init__(self, executor: Executor) -> None:
        self._stop = StopFlag()
        self._thread = threading.Thread(target=spin_until, args=(executor, self._stop), daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop spinning and wait for the thread (at most one poll interval)."""
        self._stop.set()
        self._thread.join()


def check_parameter_files(arguments: Sequence[str]) -> list[str]:
    """The ``--params-file`` files of a command line's ROS arguments; ValueError for one that is not a ROS 2
    parameter file (a mapping of node names to ``ros__parameters``), naming it.

    rcl loads any YAML document without a word ("hello world" sets nothing), and rclpy has no public API listing the
    files it loaded, so the files of the command line are checked here, before rcl reads them.
    """
    ros_arguments, in_ros_arguments = [], False
    for argument in arguments:
        if argument in ("--ros-args", "--"):
            in_ros_arguments = argument == "--ros-args"
        elif in_ros_arguments:
            ros_arguments.append(argument)
    files = [path for flag, path in itertools.pairwise(ros_arguments) if flag == "--params-file"]
    for path in files:
        try:
            document = yaml.safe_load(Path(path).read_text())
        except OSError as error:
            raise ValueError(f"parameter file {path}: {error.strerror}") from None
        except yaml.YAMLError as error:
            raise ValueError(f"parameter file {path}: not YAML: {' '.join(str(error).split())}") from None
        if not isinstance(document, dict) or not document or not all(
                isinstance(section, dict) and isinstance(section.get("ros__parameters"), dict)
                for section in document.values()):
            raise ValueError(f"{path} is not a ROS 2 parameter file (expected node names, each with "
                             f"ros__parameters)")
    return files


def _rcl_message(error: Exception) -> str:
    """rcl's error text on one line, without its source locations (", at src/rcl/arguments.c:415")."""
    return re.sub(r",? at [^,]*\.c:\d+", "", " ".join(str(error).split()))


def run_node(make_node: Callable[[], Node], name: str, args: Sequence[str] | None = None) -> int:
    """The ``main()`` of a node executable: init, make the node, spin until SIGINT/SIGTERM, clean up.

    Returns 0 on a clean shutdown and 2 when ``make_node`` rejects its parameters with ``ValueError`` or one of
    rclpy's parameter exceptions (the message is printed on one line, prefixed with ``name``). Only the making of
    the node counts: an error while it runs is never taken for a bad parameter file.
    """
    with stop_on_signals(ignore_after=True) as stop:
        try:
            files = check_parameter_files(sys.argv if args is None else args)
            init(args)
        except (ValueError, RuntimeError) as error:  # rcl's RCLError (a RuntimeError): a file it cannot parse
            print(f"{name}: cannot start: {_rcl_message(error)}", file=sys.stderr)
            return 2
        node = None
        executor = SingleThreadedExecutor()
        try:
            try:
                node = make_node()
            except (ValueError, ParameterException) as error:  # a bad parameter
                where = f", parameter files: {', '.join(files)}" if files else ""
                print(f"{name}: {' '.join(str(error).split())} (at start-up{where})", file=sys.stderr)
                return 2
            executor.add_node(node)
            spin_until(executor, stop)
        finally:
            executor.shutdown()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    return 0
