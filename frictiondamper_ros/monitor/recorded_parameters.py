"""The monitor's parameters as a recording carries them, in its bag's ``custom_data`` (ROS-free).

A recording says with which parameters it is to be analysed: the values the monitor started with, and the changes
made while it ran (``ros2 param set control.enabled true`` in the closed loop), each at the log time it took
effect. ``frictiondamper analyse`` uses them by default, so a recording made with control on replays to the
commands the node sent (:mod:`frictiondamper_ros.analysis.recording`).

``custom_data`` maps strings to strings, so both are YAML text under two keys:

``frictiondamper.monitor.parameters``
    A mapping of flat parameter names to values (``sample_rate: 25600.0``); a name left out takes its default.
``frictiondamper.monitor.parameter_changes``
    A list of ``{log_time_ns: int, parameters: {name: value, ...}}`` in log-time order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import yaml

from frictiondamper_ros.monitor.parameter_table import Value

if TYPE_CHECKING:
    from frictiondamper_ros.monitor.config import MonitorConfig

__all__ = ["CHANGES_KEY", "PARAMETERS_KEY", "ParameterChange", "RecordedParameters"]

PARAMETERS_KEY = "frictiondamper.monitor.parameters"
CHANGES_KEY = "frictiondamper.monitor.parameter_changes"


@dataclass(frozen=True)
class ParameterChange:
    """Parameter values set while the monitor ran, in effect from ``log_time_ns`` [ns] of the recording."""

    log_time_ns: int
    values: dict[str, Value]


@dataclass(frozen=True)
class RecordedParameters:
    """The monitor's start-up parameter values (flat names; the rest defaults) and its changes in log-time order."""

    values: dict[str, Value]
    changes: tuple[ParameterChange, ...] = ()

    def config(self) -> MonitorConfig:
        """The start-up configuration (ValueError names what is wrong).

        Validating a whole configuration builds its stages, which needs the physics and the signal processing: they
        load here, when a recording is checked or analysed, not when the recorder that writes one starts.
        """
        from frictiondamper_ros.monitor.config import MonitorConfig

        return MonitorConfig.from_parameters(self.values)

    def custom_data(self) -> dict[str, str]:
        """The ``custom_data`` entries that carry these parameters."""
        entries = {PARAMETERS_KEY: _flow(dict(self.values))}
        if self.changes:
            entries[CHANGES_KEY] = _flow([{"log_time_ns": change.log_time_ns, "parameters": dict(change.values)}
                                          for change in self.changes])
        return entries

    @classmethod
    def from_custom_data(cls, custom_data: Mapping[str, str]) -> RecordedParameters | None:
        """The parameters a bag's ``custom_data`` carries, None when it carries none.

        Raises
        ------
        ValueError
            If an entry is not what the module docstring says, or a value breaks the parameter table's rules.
        """
        if PARAMETERS_KEY not in custom_data:
            return None
        values = _mapping(_load(custom_data[PARAMETERS_KEY], PARAMETERS_KEY), PARAMETERS_KEY)
        changes = []
        for index, entry in enumerate(_load(custom_data.get(CHANGES_KEY, "[]"), CHANGES_KEY) or []):
            where = f"{CHANGES_KEY}[{index}]"
            entry = _mapping(entry, where)
            time_ns = entry.get("log_time_ns")
            if type(time_ns) is not int or time_ns < 0:
                raise ValueError(f"{where}: log_time_ns must be an integer >= 0, got {time_ns!r}")
            changes.append(ParameterChange(time_ns, _mapping(entry.get("parameters"), f"{where}.parameters")))
        if [change.log_time_ns for change in changes] != sorted(change.log_time_ns for change in changes):
            raise ValueError(f"{CHANGES_KEY}: changes are not in log-time order")
        recorded = cls(values, tuple(changes))
        recorded.config()  # the start-up values are a valid configuration
        return recorded


def _flow(document: Any) -> str:
    """YAML on one line (``{sample_rate: 25600.0, hop: 1024}``): readable inside metadata.yaml's own YAML."""
    return yaml.safe_dump(document, default_flow_style=True, sort_keys=False, width=1 << 20).strip()


def _load(text: str, key: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ValueError(f"{key}: not YAML: {' '.join(str(error).split())}") from None


def _mapping(value: Any, where: str) -> dict[str, Value]:
    if not isinstance(value, Mapping) or not all(isinstance(name, str) for name in value):
        raise ValueError(f"{where}: expected a mapping of parameter names to values, got {value!r}")
    return dict(value)
