"""Calling a ROS service when the response can be lost in discovery.

Why a request is sent again
---------------------------
A service is a request topic and a response topic. ``Client.wait_for_service`` returns once the *client* has
matched the server, but the server's response writer may not yet have matched the client's response reader. Fast
DDS (rmw_fastrtps, Jazzy) then waits 100 ms for the match and drops the response ("failed to send response
(timeout): client will not receive response", ros2/rmw_fastrtps#842, open); the client waits for ever. It happens
when a process has just started on a loaded machine: CI saw a ``get_parameters`` call to a freshly started
``squeal_monitor`` go unanswered for 10 s. The remedy the DDS-RPC specification leaves to the user is to send an
idempotent request again, which :func:`call` does.
"""

from __future__ import annotations

import time
from typing import Any

from frictiondamper_ros.errors import FrictionDamperError

#: How long a request waits for its response before it is sent again [s].
RESEND_SECONDS = 2.0

#: How often the caller looks at the pending response [s].
POLL_SECONDS = 0.01


class ServiceTimeoutError(FrictionDamperError, TimeoutError):
    """The service did not appear, or did not answer, within the timeout."""


def call(client: Any, request: Any, *, timeout: float, resend_after: float = RESEND_SECONDS) -> Any:
    """Send ``request`` through ``client`` and return the response, sending it again every ``resend_after`` s.

    Parameters
    ----------
    client : rclpy.client.Client
        A client whose node is spun by another thread (this call only waits).
    request :
        The request. It must be idempotent (``get_parameters``, ``set_parameters`` of given values): the server
        may receive it more than once.
    timeout : float
        Longest wait for the service and its response together [s].
    resend_after : float
        Wait for one response before the request is sent again [s].

    Raises
    ------
    ServiceTimeoutError
        If the service did not appear, or no response came, within ``timeout``.
    """
    deadline = time.monotonic() + timeout
    if not client.wait_for_service(timeout_sec=timeout):
        raise ServiceTimeoutError(f"service {client.service_name} did not appear within {timeout:g} s")
    while time.monotonic() < deadline:
        future = client.call_async(request)
        answer_by = min(deadline, time.monotonic() + resend_after)
        while not future.done() and time.monotonic() < answer_by:
            time.sleep(POLL_SECONDS)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    raise ServiceTimeoutError(f"service {client.service_name} did not answer within {timeout:g} s")
