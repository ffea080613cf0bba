"""The ROS-free monitor session: every stage per chunk, records and log events, the calibration slot, its clock."""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.config import resolve_changes
from frictiondamper_ros.monitor.recorded_parameters import ParameterChange, RecordedParameters
from frictiondamper_ros.monitor.session import MonitorSession, WindowContext
from frictiondamper_ros.monitor.topics import (
    DIAGNOSTICS_TOPIC,
    GROWTH_RATE_TOPIC,
    NORMAL_FORCE_COMMAND_TOPIC,
    POWER_TOPIC,
    WINDOWS_TOPIC,
)

FS = 51200.0
CHUNK = 1024
T0 = 1_700_000_000_000_000_000
CONTROL = {"control.enabled": True, "control.min_force": 5.0, "control.max_rate": 2000.0}


def chunks(seconds: float, amplitude: float, seed: int, start_ns: int = T0):
    """(samples, end time [ns]) of consecutive chunks of a 3150 Hz tone (amplitude 0: noise only)."""
    rng = np.random.default_rng(seed)
    n = round(seconds * FS / CHUNK) * CHUNK
    t = np.arange(n) / FS
    signal = (amplitude * np.sin(2 * np.pi * 3150.0 * t) + 2.0 * rng.standard_normal(n)).astype(np.float32)
    for start in range(0, n, CHUNK):
        yield signal[start:start + CHUNK], start_ns + round((start + CHUNK) / FS * 1e9)


def run(session, *pieces):
    steps = []
    for piece in pieces:
        for samples, end_ns in piece:
            steps.append(session.advance(end_ns))
            steps.append(session.process_chunk(samples, end_ns))
    return steps


def test_one_session_runs_every_stage_and_returns_stamped_records():
    session = MonitorSession(MonitorConfig.from_parameters(CONTROL), start_ns=T0)
    session.apply_normal_force(20.0)
    steps = run(session, chunks(1.0, 400.0, 1), chunks(1.0, 0.0, 2, T0 + 1_000_000_000))
    records = [record for step in steps for record in step.records]
    topics = [record.topic for record in records]
    windows = [outcome for step in steps for outcome in step.outcomes]
    assert topics.count(WINDOWS_TOPIC) == len(windows) > 40
    assert topics.count(NORMAL_FORCE_COMMAND_TOPIC) == len(windows)  # control after every analysed window
    assert 0 < topics.count(GROWTH_RATE_TOPIC) < topics.count(POWER_TOPIC)  # from the second squeal window on
    assert topics.count(DIAGNOSTICS_TOPIC) == 2  # two periods of 1 s ended by the last chunk (at 2 s)
    # Each window's record comes after its numbers and carries the stamp of the window's end.
    for record in records:
        if record.topic == WINDOWS_TOPIC:
            assert cdr.decode_diagnostic_array(record.payload).stamp_ns == record.stamp_ns
    commands = [cdr.decode_float64(r.payload) for r in records if r.topic == NORMAL_FORCE_COMMAND_TOPIC]
    assert commands[0] == 20.0 and max(commands) > 20.0 and commands[-1] < max(commands)  # raised, relaxed
    actions = [dict(outcome.key_values)["control.action"] for outcome in windows]
    assert actions[-1] == "relax" and "track" in actions


def test_the_closed_loop_story_is_logged_once_each_at_info():
    session = MonitorSession(MonitorConfig.from_parameters(CONTROL), start_ns=T0)
    session.apply_normal_force(20.0)
    steps = run(session, chunks(1.0, 400.0, 1), chunks(1.0, 0.0, 2, T0 + 1_000_000_000))
    told = [event.message for step in steps for event in step.events if event.level == logging.INFO]
    assert [message.split(":")[0].split(" after")[0] for message in told] == [
        "squeal detected", "normal-force command raised", "squeal suppressed"], told


def test_control_enabled_by_a_parameter_change_is_reported_and_acts_from_the_next_window():
    session = MonitorSession(MonitorConfig.from_parameters({"damper.normal_force": 20.0}), start_ns=T0)
    steps = run(session, chunks(0.5, 400.0, 1))
    assert not any(r.topic == NORMAL_FORCE_COMMAND_TOPIC for step in steps for r in step.records)
    change = session.reconfigure(MonitorConfig.from_parameters({"damper.normal_force": 20.0, **CONTROL}), T0 + 1)
    assert [event.message.split(" (")[0] for event in change.events] == ["normal-force control enabled"]
    steps = run(session, chunks(0.2, 400.0, 3, T0 + 500_000_000))
    assert any(r.topic == NORMAL_FORCE_COMMAND_TOPIC for step in steps for r in step.records)


class Recorder:
    """A stage in the calibration slot that notes what it sees and adds a key to the record."""

    def __init__(self) -> None:
        self.seen: list[tuple[bool, bool]] = []

    def process(self, context: WindowContext) -> None:
        self.seen.append((context.growth is not None, context.control is not None))
        context.key_values.append(("calibration.test", "1"))

    def reconfigure(self, before, config, now_ns) -> list:
        return []


def test_the_calibration_stage_runs_between_growth_and_control():
    stage = Recorder()
    session = MonitorSession(MonitorConfig.from_parameters(CONTROL), start_ns=T0, calibration=stage)
    steps = run(session, chunks(0.5, 400.0, 1))
    assert any(growth for growth, _ in stage.seen) and not any(control for _, control in stage.seen)
    keys = [key for key, _ in next(o for step in steps for o in step.outcomes if o.growth is not None).key_values]
    assert keys.index("growth_rate [1/s]") < keys.index("calibration.test") < keys.index("control.action")


def test_the_periodic_status_follows_the_sessions_clock():
    session = MonitorSession(MonitorConfig(), start_ns=T0)
    step = session.advance(T0 + 2_500_000_000)
    assert [record.stamp_ns for record in step.records] == [T0 + 1_000_000_000, T0 + 2_000_000_000]
    assert not session.advance(T0 + 2_900_000_000).records
    jumped = session.advance(T0 + 3600 * 1_000_000_000)  # a clock that jumps an hour: one period up to it
    assert [record.stamp_ns for record in jumped.records] == [T0 + 3600 * 1_000_000_000]


def test_a_single_value_rule_is_refused_at_once_not_held():
    decision = resolve_changes(MonitorConfig().to_parameters(), {}, {"damper.mass": 0.0})
    assert decision.refused.startswith("damper.mass must be in (0, ") and not decision.held


def test_recorded_parameters_round_trip_and_are_validated():
    recorded = RecordedParameters({"sample_rate": 25600.0}, (ParameterChange(5, {"control.enabled": True}),))
    assert RecordedParameters.from_custom_data(recorded.custom_data()) == recorded
    assert RecordedParameters.from_custom_data({}) is None
    bad = dataclasses.replace(recorded, values={"sample_rate": 10.0}).custom_data()
    with pytest.raises(ValueError, match="sample_rate must be in"):
        RecordedParameters.from_custom_data(bad)


def test_a_clock_that_goes_back_restarts_the_period_schedule_without_a_status():
    session = MonitorSession(MonitorConfig(), start_ns=T0)
    assert not session.advance(T0 - 5_000_000_000).records  # a bag played again from its start
    assert [r.stamp_ns for r in session.advance(T0 - 3_500_000_000).records] == [T0 - 4_000_000_000]


def test_the_record_keys_are_spelled_once():
    # The keys the monitor writes are defined in monitor/record_keys.py; the node, offline analysis, reports and
    # fleet code read them from there. A chart's axis label that reads like a key ("power [W]") is not one.
    import re
    from pathlib import Path

    from frictiondamper_ros.monitor import record_keys

    package = Path(record_keys.__file__).parents[1]
    labels = {"charts/design_map.py", "charts/closed_loop.py", "charts/suppression.py", "cli/curves.py",
              "ros/wheel_rig.py"}
    spelled = {value for name, value in vars(record_keys).items() if name.isupper() and " [" in value}
    found = {}
    for path in package.rglob("*.py"):
        relative = path.relative_to(package).as_posix()
        if relative == "monitor/record_keys.py" or relative in labels:
            continue
        text = path.read_text(encoding="utf-8")
        hits = [key for key in spelled if re.search(rf'"(mode\d\.)?{re.escape(key)}"', text)]
        if hits:
            found[relative] = hits
    assert not found, found
