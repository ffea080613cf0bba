"""A node's parameter table as Markdown, for the documentation (docs/parameters.md, written by
docs/update_parameter_tables.py and checked against the code by test/test_docs.py).

Any :class:`~frictiondamper_ros.monitor.parameter_table.ParameterSpec` table renders: the monitor's
(:data:`~frictiondamper_ros.monitor.parameter_table.PARAMETERS`) and the wheel rig's (``scenario.rig.RIG_PARAMETERS``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from frictiondamper_ros.monitor.parameter_table import ParameterSpec

__all__ = ["ROS_TYPES", "markdown_table", "replace_between_markers"]

#: The ROS parameter type of each Python type of a default.
ROS_TYPES = {bool: "bool", int: "integer", float: "double", str: "string"}


def _number(value: float) -> str:
    """Exact, as a YAML file would hold it: integers in full, floats as Python writes them (``51200.0``)."""
    if isinstance(value, float) and math.isinf(value):
        return "∞" if value > 0 else "−∞"
    return repr(value)


def _allowed(spec: ParameterSpec) -> str:
    if spec.choices:
        return ", ".join(f"`{choice}`" for choice in spec.choices)
    if spec.minimum is None and spec.maximum is None:
        return ""
    kind = int if spec.kind is int else float  # a range of an integer parameter in integers
    low = "−∞" if spec.minimum is None else _number(kind(spec.minimum))
    high = "∞" if spec.maximum is None else _number(kind(spec.maximum))
    return f"{'(' if spec.above_minimum else '['}{low}, {high}{')' if spec.below_maximum else ']'}"


def _default(spec: ParameterSpec) -> str:
    if isinstance(spec.default, bool):
        return f"`{str(spec.default).lower()}`"
    if isinstance(spec.default, str):
        return f'`"{spec.default}"`'
    return f"`{_number(spec.default)}`"


def markdown_table(specs: Iterable[ParameterSpec]) -> str:
    """One row per parameter: name, ROS type, default, allowed values, whether it can change while the node runs,
    and the description (which names the unit in brackets)."""
    rows = ["| parameter | type | default | allowed | live | description |", "| --- | --- | --- | --- | --- | --- |"]
    for spec in specs:
        description = spec.description.replace("|", "\\|")
        rows.append(f"| `{spec.name}` | {ROS_TYPES[spec.kind]} | {_default(spec)} | {_allowed(spec)} | "
                    f"{'no' if spec.read_only else 'yes'} | {description} |")
    return "\n".join(rows) + "\n"


def replace_between_markers(text: str, name: str, content: str) -> str:
    """``text`` with what lies between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` replaced by ``content``.

    Raises ValueError when the markers are missing or out of order (a document that lost them is not rewritten).
    """
    begin, end = f"<!-- BEGIN {name} -->\n", f"<!-- END {name} -->"
    start, stop = text.find(begin), text.find(end)
    if start < 0 or stop < start:
        raise ValueError(f"no '{begin.strip()}' ... '{end}' section")
    return text[:start + len(begin)] + content + text[stop:]
