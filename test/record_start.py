"""``frictiondamper record`` stopped where it would start its node: what the recorder loads before it records.

:func:`record_until_node` is the code for a fresh interpreter (``python -c``): ``ros_node`` is replaced by a stop, so
no DDS starts and nothing is written. test/test_cli_startup.py checks what it loaded; benchmarks/bench_startup.py
times it and takes its memory.
"""

from __future__ import annotations

__all__ = ["record_until_node"]

_SCRIPT = """
from frictiondamper_ros.ros import executable


class Started(Exception):
    pass


def ros_node(*args, **kwargs):
    raise Started


executable.ros_node = ros_node
from frictiondamper_ros.cli.main import main

try:
    main(["record", "-o", {bag!r}, "/vibration"])
except Started:
    pass
"""


def record_until_node(bag: str) -> str:
    """Python code that runs ``frictiondamper record -o BAG /vibration`` up to its node, ``bag`` never written."""
    return _SCRIPT.format(bag=bag)
