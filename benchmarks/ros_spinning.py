"""A benchmark's own node spun in a background thread, until ``rclpy.try_shutdown()`` ends it."""

from __future__ import annotations

import contextlib
import threading

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def spin_in_background(node) -> tuple[SingleThreadedExecutor, threading.Thread]:
    """Spin ``node`` in a daemon thread; ``rclpy.try_shutdown()`` then ``thread.join()`` stop it."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def spin() -> None:
        with contextlib.suppress(ExternalShutdownException):  # rclpy.try_shutdown() at the end
            executor.spin()

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    return executor, thread
