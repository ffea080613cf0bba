"""Service calls that survive a lost response (frictiondamper_ros.ros.services).

CI saw a ``get_parameters`` response lost while a freshly started node was discovered (ros2/rmw_fastrtps#842): the
old helper waited 10 s and failed. A lost response cannot be provoked on demand over DDS, so the tests here make
the first response come after the client has given up on it: the server's first callback blocks longer than
``resend_after``. Before the fix the call waited for that first response, so it took the whole block.
"""

from __future__ import annotations

import threading

import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from rcl_interfaces.msg import ParameterValue  # noqa: E402
from rcl_interfaces.srv import GetParameters  # noqa: E402
from rclpy.callback_groups import ReentrantCallbackGroup  # noqa: E402
from rclpy.executors import MultiThreadedExecutor  # noqa: E402

from frictiondamper_ros.ros import services  # noqa: E402
from frictiondamper_ros.ros.executable import BackgroundSpinner, init  # noqa: E402

#: How long the server sits on the first request [s]: far beyond the test's whole timeout.
FIRST_REQUEST_BLOCKS = 30.0


@pytest.fixture
def pair():
    """A client node and a server node in one context, spun by two threads (the server may block one)."""
    context = rclpy.Context()
    init(context=context)
    server = rclpy.create_node("lossy_server", context=context, start_parameter_services=False)
    client_node = rclpy.create_node("patient_client", context=context, start_parameter_services=False)
    executor = MultiThreadedExecutor(num_threads=2, context=context)
    executor.add_node(server)
    executor.add_node(client_node)
    spinner = BackgroundSpinner(executor)
    yield server, client_node
    spinner.stop()
    executor.shutdown(timeout_sec=0)
    client_node.destroy_node()
    server.destroy_node()
    context.try_shutdown()


def _lossy_service(server, release: threading.Event) -> list[int]:
    """A get_parameters-like service that holds the first request until ``release``; returns the request log."""
    requests: list[int] = []

    def answer(request, response):
        requests.append(len(requests))
        if len(requests) == 1:
            release.wait(FIRST_REQUEST_BLOCKS)
        response.values = [ParameterValue(type=3, double_value=float(len(requests))) for _ in request.names]
        return response

    server.create_service(GetParameters, "lossy/get_parameters", answer, callback_group=ReentrantCallbackGroup())
    return requests


def test_a_response_that_does_not_come_is_asked_for_again(pair):
    server, client_node = pair
    release = threading.Event()
    requests = _lossy_service(server, release)
    client = client_node.create_client(GetParameters, "lossy/get_parameters")
    try:
        response = services.call(client, GetParameters.Request(names=["x"]), timeout=10.0, resend_after=0.5)
    finally:
        release.set()
    assert len(requests) >= 2
    assert response.values[0].double_value >= 2.0  # the answer to a resent request, not the held one


def test_a_service_that_never_answers_ends_in_a_timeout_that_names_it(pair):
    server, client_node = pair
    release = threading.Event()
    requests = _lossy_service(server, release)
    client = client_node.create_client(GetParameters, "lossy/get_parameters")
    try:  # no second request within the timeout: the held first one is all there is
        with pytest.raises(services.ServiceTimeoutError, match="lossy/get_parameters did not answer within 1 s"):
            services.call(client, GetParameters.Request(names=["x"]), timeout=1.0, resend_after=5.0)
    finally:
        release.set()
    assert requests == [0]


def test_a_missing_service_ends_in_a_timeout_that_names_it(pair):
    _, client_node = pair
    client = client_node.create_client(GetParameters, "nobody/get_parameters")
    with pytest.raises(services.ServiceTimeoutError, match=r"nobody/get_parameters did not appear within 0\.2 s"):
        services.call(client, GetParameters.Request(names=["x"]), timeout=0.2)
