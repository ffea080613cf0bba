"""Shared set-up for the subcommands that run an rclpy node (record, replay)."""

from __future__ import annotations

import contextlib
import logging
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any


def configure_logging(quiet: bool = False) -> None:
    """Log ``INFO`` and above (``WARNING`` with ``quiet``) to stderr, once."""
    root = logging.getLogger()
    if not root.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("[%(levelname)s] %(message)s"))
        root.addHandler(handler)
    root.setLevel(logging.WARNING if quiet else logging.INFO)


@contextlib.contextmanager
def ros_node(name: str, on_stop: Callable[[], None]) -> Iterator[tuple[Any, threading.Event]]:
    """Initialise rclpy without its signal handlers, make a node, and turn SIGINT/SIGTERM into ``on_stop()``.

    Yields the node and an event set by the signals. rclpy is shut down on exit.
    """
    from frictiondamper_ros.live_replay import ensure_loopback_domain

    ensure_loopback_domain()  # before rclpy starts: DDS on loopback, a domain of our own, unless the user set them
    import rclpy

    from frictiondamper_ros.ros.executable import init, stop_on_signals

    with stop_on_signals(on_stop) as stop:
        context = rclpy.Context()
        init(context=context)
        node = rclpy.create_node(name, context=context, start_parameter_services=False)
        try:
            yield node, stop
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=context)
