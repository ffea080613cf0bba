"""The live calibration stage (ROS-free): a record after each event, μs tracked across events and followed when it
drops, the calibrated damper only with ``apply``, nothing without a status."""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from types import SimpleNamespace

import numpy as np
import pytest
from calibration_runs import HOP, SIGMA, known, truth_windows

from frictiondamper_ros.monitor.calibration import CalibrationSettings, CalibrationStage


@pytest.fixture(scope="module")
def events():
    """Three squeal events of the same wheel (γ = 1), the ring's μs 0.5, then 0.3 twice (contamination)."""
    return [truth_windows(mu, 1.0, 0.0014, [(0.0, 100.0)], 1.6) for mu in (0.5, 0.3, 0.3)]


#: The stage-level tests' worker: a thread in this process (the monitor's default worker process would cost each
#: stage a Python start-up, and monkeypatch would not reach it); the session test below runs the default.
WORKER = ThreadPoolExecutor(max_workers=1)


def feed(stage: CalibrationStage, truth, start: float, seed: int, quiet: int | None = None) -> list:
    """The event's windows, then enough windows without a tone that its calibration is due."""
    quiet = stage.settings.quiet_windows + math.ceil(stage.settings.delay / HOP) + 1 if quiet is None else quiet
    t, x, f, n = truth
    rng = np.random.default_rng(seed)
    records = []
    for k in range(t.size):
        tone = SimpleNamespace(displacement_amplitude=abs(x[k] + SIGMA * rng.standard_normal()),
                               displacement_amplitude_std=SIGMA, frequency=f[k])
        records.append(stage.observe(round((start + t[k]) * 1e9), tone, n[k]))
    for k in range(quiet):  # the squeal stops: windows without a tone
        records.append(stage.observe(round((start + t[-1] + (k + 1) * HOP) * 1e9), None, n[-1]))
    return [r for r in records if r is not None]


def test_a_drop_in_friction_is_followed_within_two_events(events):
    """μs 0.5 → 0.3 between events: the second event's record already tracks 0.3 (the jump is > 3 σ, so the track
    restarts and says so), the third agrees."""
    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True, apply=True), HOP, WORKER)
    records = [feed(stage, truth, 10.0 * k, k) for k, truth in enumerate(events)]
    assert [len(r) for r in records] == [1, 1, 1]
    first, second, third = (r[0] for r in records)
    assert first.static_friction.value == pytest.approx(0.5, rel=0.02)
    assert second.static_friction.value == pytest.approx(0.3, rel=0.02) and "changed" in second.change
    assert third.static_friction.value == pytest.approx(0.3, rel=0.02) and not third.change
    assert stage.damper.static_friction_coefficient == pytest.approx(0.3, rel=0.02)
    assert stage.damper.dynamic_friction_coefficient == pytest.approx(0.3, rel=0.02)  # γ = 1 configured
    keys = dict(third.key_values())
    assert keys["calibration.applied"] == "true" and keys["calibration.static_friction_status"] == "identified"


def test_without_apply_the_configured_damper_stays(events):
    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True, apply=False), HOP, WORKER)
    (record,) = feed(stage, events[1], 0.0, 1)
    assert record.static_friction.value == pytest.approx(0.3, rel=0.02) and not record.applied
    assert stage.damper is stage.known.ring


def test_disabled_or_quiet_gives_no_record(events):
    off = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=False), HOP, WORKER)
    assert feed(off, events[0], 0.0, 2) == []
    on = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True), HOP, WORKER)
    assert [on.observe(k * 40_000_000, None, 100.0) for k in range(20)] == [None] * 20


def test_an_event_without_onset_uses_the_earlier_zeta_and_says_so(events):
    """The second event cut to its plateau: ζ_n is the first event's, and μs still comes with a status."""
    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True), HOP, WORKER)
    feed(stage, events[0], 0.0, 3)
    t, x, f, n = events[1]
    late = t > 1.0
    (record,) = feed(stage, (t[late], x[late], f[late], n[late]), 10.0, 4)
    assert record.calibration.events[0].negative_damping.status == "not identifiable"
    plateau = record.calibration.events[0].plateaus[0].static_friction
    assert plateau.status == "identified" and "previous event" in plateau.reason
    assert record.negative_damping.value == pytest.approx(0.0014, rel=0.05)


@pytest.mark.parametrize(("changes", "message"), [({"forgetting": 0.0}, "forgetting"), ({"events": 0}, "events")])
def test_settings_are_validated(changes, message):
    with pytest.raises(ValueError, match=message):
        CalibrationSettings(**changes)


def test_settings_are_monitor_parameters():
    from frictiondamper_ros.monitor.config import MonitorConfig

    config = MonitorConfig.from_parameters({"calibration.enabled": True, "calibration.forgetting": 0.5,
                                            "wheel.modal_mass": 30.0})
    assert config.calibration == CalibrationSettings(enabled=True, forgetting=0.5)
    assert config.model.modal_mass == 30.0 and config.to_parameters()["wheel.modal_mass"] == 30.0
    with pytest.raises(ValueError, match=r"calibration\.events"):
        MonitorConfig.from_parameters({"calibration.events": 0})


def test_a_failed_identification_is_a_record_with_its_reason_not_a_crash(events, monkeypatch):
    from frictiondamper_ros.errors import ComputationError
    from frictiondamper_ros.monitor import calibration as module

    def failing(*args, **kwargs):
        raise ComputationError("no convergence")

    monkeypatch.setattr(module, "identify", failing)
    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True, apply=True), HOP, WORKER)
    (record,) = feed(stage, events[0], 0.0, 9)
    assert record.static_friction.status == "not identifiable" and "no convergence" in record.static_friction.reason
    assert stage.damper is stage.known.ring  # nothing applied


def _bag_inputs():
    """bags/calibration's (kind, log time, payload) in log order: ("force", t, N) and ("chunk", t, samples)."""
    from frictiondamper_ros.bag.cdr import decode_float32_multi_array, decode_float64
    from frictiondamper_ros.bag.reader import BagReader

    with BagReader(BAG) as reader:
        items = list(reader.messages(topics=["/vibration", "/damper/applied_normal_force"], deserialize=False))
    return [("force", m.log_time_ns, decode_float64(m.data)) if m.topic != "/vibration"
            else ("chunk", m.log_time_ns, np.array(decode_float32_multi_array(m.data).data)) for m in items]


BAG = __import__("pathlib").Path(__file__).resolve().parents[1] / "bags" / "calibration"


def test_the_session_calibrates_live_and_applies_the_friction_to_the_next_event():
    """bags/calibration twice through one MonitorSession (the monitor at μs 0.5; the rig's is 0.30), 0.5 s of quiet
    plus calibration.delay between: after the first event a ~/calibration record and a calibration status on
    /diagnostics (μs within 3 σ of 0.30); with calibration.apply the second event's windows are evaluated at the
    calibrated μs, and say so."""
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.calibration import monitor_parameters
    from frictiondamper_ros.monitor.session import MonitorSession
    from frictiondamper_ros.monitor.topics import CALIBRATION_TOPIC, DIAGNOSTICS_TOPIC

    values = monitor_parameters(load_parameter_file(BAG / "monitor.yaml"))
    config = MonitorConfig.from_parameters({**values, "calibration.enabled": True, "calibration.apply": True})
    inputs = _bag_inputs()
    session = MonitorSession(config, start_ns=inputs[0][1])
    span = inputs[-1][1] - inputs[0][1] + round((0.5 + config.calibration.delay) * 1e9)
    rng = np.random.default_rng(0)
    steps = []
    for repeat in range(2):
        for kind, stamp, value in inputs:
            if kind == "force":
                session.apply_normal_force(value)
            else:
                steps.append(session.process_chunk(value, stamp + repeat * span))
        end = inputs[-1][1] + repeat * span
        gap = math.ceil((0.5 + config.calibration.delay) / 0.02)  # the event ends, and its calibration is due
        for k in range(1, gap + 1 if repeat == 0 else 1):  # sensor noise only
            steps.append(session.process_chunk((3.0 * rng.standard_normal(1024)).astype(np.float32),
                                               end + k * 20_000_000))
    records = [r for s in steps for r in s.records]
    calibrations = [r for r in records if r.topic == CALIBRATION_TOPIC]
    assert len(calibrations) == 1
    from frictiondamper_ros.bag.cdr import decode_diagnostic_array

    status = decode_diagnostic_array(calibrations[0].payload).statuses[0]
    values = dict(status.values)
    mu, sigma = float(values["calibration.static_friction_coefficient"]), float(
        values["calibration.static_friction_coefficient_std"])
    assert abs(mu - 0.3) <= 3 * sigma and values["calibration.applied"] == "true"
    assert any(r.topic == DIAGNOSTICS_TOPIC and r.payload == calibrations[0].payload for r in records)
    start = inputs[0][1] + span
    second = [o for s in steps for o in s.outcomes if o.result.publishable
              and start + 1_000_000_000 <= o.result.stamp_ns <= start + 2_400_000_000]  # its plateau at 100 N
    assert second
    for outcome in second:  # f_s = μs N / (m ω² X): the force it implies at the calibrated μs is the applied 100 N
        tone, prediction = outcome.result.tone, outcome.result.prediction
        implied = prediction.f_s * 2.0 * (2 * np.pi * tone.frequency) ** 2 * tone.displacement_amplitude / mu
        assert implied == pytest.approx(100.0, rel=1e-3)
    damper = session.pipeline.config.damper
    assert damper.static_friction_coefficient == pytest.approx(mu, rel=1e-4)
    assert ("calibration.applied", "true") in second[-1].key_values


class ImmediateExecutor(Executor):
    """The fastest worker there can be: the job is done before :meth:`submit` returns."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


class GatedExecutor(ThreadPoolExecutor):
    """A worker that starts each job only once :attr:`gate` is set (then sleeps ``lag`` [s]): as slow as a test
    wants, without a clock in the assertion."""

    def __init__(self, lag: float = 0.0, open_gate: bool = True) -> None:
        super().__init__(max_workers=1)
        self.gate, self.lag = threading.Event(), lag
        if open_gate:
            self.gate.set()

    def submit(self, fn, /, *args, **kwargs):
        def job():
            self.gate.wait()
            time.sleep(self.lag)
            return fn(*args, **kwargs)

        return super().submit(job)


def test_the_identification_runs_off_the_window_path_and_is_due_at_a_stream_time(events):
    """The worker blocked: the window that ends the event and every window before event end + delay return at once
    (the identification cannot have run in them); the record comes at the first window ≥ end + delay."""
    executor = GatedExecutor(open_gate=False)
    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True, delay=1.0), HOP, executor)
    t, x, f, n = events[0]
    for k in range(t.size):
        tone = SimpleNamespace(displacement_amplitude=x[k], displacement_amplitude_std=SIGMA, frequency=f[k])
        assert stage.observe(round(t[k] * 1e9), tone, n[k]) is None
    quiet = [round((t[-1] + (k + 1) * HOP) * 1e9) for k in range(5 + 30)]
    end = quiet[4]  # the 5th window without a tone ends the event
    assert [stage.observe(stamp, None, n[-1]) for stamp in quiet[:5]] == [None] * 5 and stage.pending_event == 1
    due = next(stamp for stamp in quiet if stamp >= end + 1_000_000_000)
    assert all(stage.observe(stamp, None, n[-1]) is None for stamp in quiet[5:] if stamp < due)
    assert stage.pending_event == 1 and stage.last_record is None
    executor.gate.set()
    record = stage.observe(due, None, n[-1])
    assert record is not None and record.event == 1 and record.stamp_ns == end and stage.pending_event is None
    assert record.static_friction.value == pytest.approx(0.5, rel=0.02)
    executor.shutdown()


def _session_calibrations(executor) -> tuple[list, list]:
    """bags/calibration, then 3 s of sensor noise, through a MonitorSession with calibration on (μs configured 0.5,
    the rig's 0.30), its identifications on ``executor``: every record and every log event."""
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.calibration import CalibrationWindowStage, monitor_parameters
    from frictiondamper_ros.monitor.session import MonitorSession

    values = monitor_parameters(load_parameter_file(BAG / "monitor.yaml"))
    config = MonitorConfig.from_parameters({**values, "calibration.enabled": True, "calibration.apply": True,
                                            "calibration.delay": 0.5})
    inputs = _bag_inputs()
    session = MonitorSession(config, start_ns=inputs[0][1], calibration=CalibrationWindowStage(config, executor))
    rng = np.random.default_rng(0)
    steps = []
    for kind, stamp, value in inputs:
        if kind == "force":
            session.apply_normal_force(value)
        else:
            steps.append(session.process_chunk(value, stamp))
    for k in range(1, 151):
        steps.append(session.process_chunk((3.0 * rng.standard_normal(1024)).astype(np.float32),
                                           inputs[-1][1] + k * 20_000_000))
    return [r for s in steps for r in s.records], [e for s in steps for e in s.events]


def test_offline_records_are_the_same_whether_the_worker_is_fast_or_slow():
    """The same recording with an instant worker and with one 1.5 s slower than calibration.delay (0.5 s): the same
    records, byte for byte, at the same log times (~/calibration, /diagnostics and every window's calibration.*
    key/values); only the slow run warns that the monitor waited."""
    import logging

    from frictiondamper_ros.monitor.topics import CALIBRATION_TOPIC

    fast_records, fast_events = _session_calibrations(ImmediateExecutor())
    slow = GatedExecutor(lag=1.5)
    slow_records, slow_events = _session_calibrations(slow)
    slow.shutdown()
    assert [r for r in fast_records if r.topic == CALIBRATION_TOPIC]  # the event was calibrated
    assert [(r.topic, r.stamp_ns, r.payload) for r in fast_records] == [
        (r.topic, r.stamp_ns, r.payload) for r in slow_records]
    warnings = [e.message for e in slow_events if e.level == logging.WARNING and "calibration.delay" in e.message]
    assert len(warnings) == 1 and "waited" in warnings[0]
    assert not [e for e in fast_events if "calibration.delay" in e.message]


def test_the_delay_is_validated():
    with pytest.raises(ValueError, match=r"calibration\.delay"):
        CalibrationSettings(delay=-1.0)


def test_a_dead_worker_is_a_record_with_its_reason_not_a_crash(events):
    """The worker process killed mid-identification (BrokenExecutor): the event's record says so, nothing applied."""
    from concurrent.futures import BrokenExecutor

    class Dead(Executor):
        def submit(self, fn, /, *args, **kwargs):
            future = Future()
            future.set_exception(BrokenExecutor("a child process terminated abruptly"))
            return future

    stage = CalibrationStage(known(gamma=1.0), CalibrationSettings(enabled=True, apply=True), HOP, Dead())
    (record,) = feed(stage, events[0], 0.0, 9)
    assert record.static_friction.status == "not identifiable" and "worker failed" in record.static_friction.reason
    assert stage.damper is stage.known.ring
