"""The closed loop without DDS: what the coupled-wheel result predicts, and the same loop run in one process.

:func:`predict_suppression` integrates the energy balance of :mod:`frictiondamper_ros.physics.coupled.balance`
as a slow flow of the amplitude, per wheel cycle E = ½ M ω² X² changes by the surplus S(X, N):

    d ln X / dt = f_w S(X, N) / (M ω_w² X²),   S = E_in − E_wheel − E_ring(X, N)   (the paper's e_d for E_ring)

with N the rig's actuator (:class:`~frictiondamper_ros.scenario.rig.Actuator`) driven by the monitor's law
(:class:`~frictiondamper_ros.monitor.control.ForceController`), which sees one window per hop, the amplitude at the
window's centre, and squeal while X is above the detection amplitude (:func:`detection_amplitude`). The predicted
suppression time is when X falls below that amplitude, counted from the moment control is enabled.

:func:`run_offline` feeds the rig's chunks through a :class:`~frictiondamper_ros.monitor.session.MonitorSession`
(control included) in one process (the command reaches the actuator one chunk later, as over DDS): a deterministic
twin of the DDS run, for tuning and tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.control import ForceController
from frictiondamper_ros.monitor.session import MonitorSession
from frictiondamper_ros.physics.coupled import energy_surplus
from frictiondamper_ros.physics.dimensional import Excitation, optimal
from frictiondamper_ros.scenario.rig import Actuator, RigConfig, WheelRig
from frictiondamper_ros.signals import ToneEstimator

__all__ = ["ClosedLoopScenario", "ClosedLoopSummary", "OfflineRun", "SuppressionForecast", "analyse_closed_loop",
           "detection_amplitude", "load_closed_loop_scenario", "predict_suppression", "run_offline"]


def detection_amplitude(config: MonitorConfig, frequency: float, noise_rms: float, *, trials: int = 8,
                        seed: int = 7) -> float:
    """Wheel displacement amplitude [m] whose tone in white sensor noise of ``noise_rms`` [m/s²] has the median
    tonality ``config.off_threshold``: below it the monitor's windows count as quiet. Found by bisection on the
    monitor's own estimator (``trials`` noise draws per amplitude, a fixed seed: deterministic)."""
    estimator = ToneEstimator(config.sample_rate, quantity="acceleration", band=config.band,
                              max_tones=config.max_tones, window_size=config.window_size)
    rng = np.random.default_rng(seed)
    t = np.arange(config.window_size) / config.sample_rate
    noises = [noise_rms * rng.standard_normal(t.size) for _ in range(trials)]
    tone = np.sin(2 * np.pi * frequency * t + 0.4)

    def tonality(acceleration_amplitude: float) -> float:
        values = [estimator.analyse(acceleration_amplitude * tone + noise).tonality for noise in noises]
        return float(np.median([v if math.isfinite(v) else -math.inf for v in values]))

    low, high = 1e-3 * max(noise_rms, 1e-9), 100.0 * max(noise_rms, 1e-9)
    for _ in range(40):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if tonality(middle) < config.off_threshold else (low, middle)
    return math.sqrt(low * high) / (2 * np.pi * frequency) ** 2


@dataclass(frozen=True, eq=False)
class SuppressionForecast:
    """The slow flow of :func:`predict_suppression`.

    Attributes
    ----------
    suppression_time : float
        From enabling control to X < detection amplitude [s] (inf if not within the horizon).
    detection_amplitude : float
        [m]
    time, amplitude, applied_force, command : numpy.ndarray
        The flow from enabling control [s, m, N, N].
    """

    suppression_time: float
    detection_amplitude: float
    time: np.ndarray
    amplitude: np.ndarray
    applied_force: np.ndarray
    command: np.ndarray


def predict_suppression(rig: RigConfig, monitor: MonitorConfig, initial_amplitude: float, *,
                        horizon: float = 20.0, step: float = 2.5e-4,
                        detection: float | None = None) -> SuppressionForecast:
    """Energy-balance forecast of the controlled squeal from ``initial_amplitude`` [m] (see the module docstring).

    The actuator starts at ``actuator.initial_force`` with control enabled at t = 0; ``detection`` [m] defaults to
    :func:`detection_amplitude` for the rig's noise.
    """
    system = rig.system
    wheel = system.wheel
    control = replace(monitor.control, enabled=True)
    x_det = detection if detection is not None else detection_amplitude(
        monitor, wheel.natural_frequency, float(rig["noise.sensor_rms"]))
    per_metre = optimal(system.damper, Excitation(wheel.natural_frequency, 1.0)).optimal_normal_force
    actuator = Actuator(rig.actuator, float(rig["actuator.initial_force"]))
    controller = ForceController(control)
    hop, half_window = monitor.hop / monitor.sample_rate, 0.5 * monitor.window_size / monitor.sample_rate
    chunk = rig.chunk_duration
    scale = wheel.natural_frequency / (wheel.modal_mass * wheel.angular_frequency**2)
    times, amplitudes, forces, commands = [0.0], [initial_amplitude], [actuator.force], [actuator.command]
    log_x, t, next_window, next_chunk, suppressed = math.log(initial_amplitude), 0.0, hop, chunk, math.inf
    while t < horizon:
        x = math.exp(log_x)
        log_x += step * scale * energy_surplus(system, x, actuator.force) / (x * x)
        t += step
        times.append(t)
        amplitudes.append(math.exp(log_x))
        if t >= next_window:  # a window ends: the monitor sees the amplitude at its centre
            next_window += hop
            seen = float(np.interp(t - half_window, times, amplitudes))
            squeal = seen >= x_det
            decision = controller.update(round(t * 1e9), per_metre * seen if squeal else None,
                                         "sliding" if squeal else None, actuator.force)
            actuator.set_command(decision.command)
        if t >= next_chunk:  # the actuator moves once per chunk, as on the rig
            next_chunk += chunk
            actuator.advance(chunk)
        forces.append(actuator.force)
        commands.append(actuator.command)
        if amplitudes[-1] < x_det and not math.isfinite(suppressed):
            suppressed = t
        if math.isfinite(suppressed) and t > suppressed + 1.0:
            break
    return SuppressionForecast(suppressed, x_det, np.array(times), np.array(amplitudes), np.array(forces),
                               np.array(commands))


@dataclass(frozen=True, eq=False)
class OfflineRun:
    """Per chunk of :func:`run_offline`: end time [s], true amplitude [m], ring power [W], applied force [N], the
    command in force then [N]; per squeal window: end time [s], predicted power [W] and its σ [W]."""

    time: np.ndarray
    amplitude: np.ndarray
    ring_power: np.ndarray
    applied_force: np.ndarray
    command: np.ndarray
    window_time: np.ndarray
    predicted_power: np.ndarray
    predicted_power_std: np.ndarray


def run_offline(rig: RigConfig, monitor: MonitorConfig, duration: float, enable_at: float) -> OfflineRun:
    """The rig and a monitor session (on the applied force), its control enabled at ``enable_at`` [s]."""
    wheel_rig = WheelRig(rig)
    session = MonitorSession(replace(monitor, control=replace(monitor.control, enabled=False)))
    enabled = False
    rows, windows = [], []
    for _ in range(round(duration / rig.chunk_duration)):
        chunk = wheel_rig.next_chunk()
        stamp_ns = round(chunk.end_time * 1e9)
        session.apply_normal_force(chunk.applied_force)
        rows.append((chunk.end_time, chunk.wheel_amplitude, chunk.ring_power, chunk.applied_force,
                     wheel_rig.actuator.command))
        if not enabled and chunk.end_time >= enable_at:
            session.reconfigure(replace(monitor, control=replace(monitor.control, enabled=True)), stamp_ns)
            enabled = True
        for outcome in session.process_chunk(chunk.acceleration, stamp_ns).outcomes:
            result = outcome.result
            if result.publishable:
                windows.append((result.stamp_ns / 1e9, result.prediction.power, result.uncertainty.power))
            if outcome.control is not None:
                wheel_rig.actuator.set_command(outcome.control.command)
    t, x, p, n, c = (np.array(column) for column in zip(*rows, strict=True))
    wt, wp, ws = (np.array(column) for column in zip(*windows, strict=True)) if windows else (np.array([]),) * 3
    return OfflineRun(t, x, p, n, c, wt, wp, ws)


# -- the recorded closed loop ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ClosedLoopScenario:
    """``bags/closed_loop/scenario.yaml``: the two nodes' parameters (flat ROS names) and the run's phases [s]."""

    name: str
    rig_values: dict
    monitor_values: dict
    establish: float
    after: float

    @property
    def rig(self) -> RigConfig:
        return RigConfig.from_parameters(self.rig_values)

    @property
    def monitor(self) -> MonitorConfig:
        return MonitorConfig.from_parameters(self.monitor_values)


def load_closed_loop_scenario(path) -> ClosedLoopScenario:
    """Read and validate a closed-loop scenario file (ValueError names what is wrong)."""
    from pathlib import Path

    import yaml

    from frictiondamper_ros.monitor.config import flatten_parameters

    document = yaml.safe_load(Path(path).read_text())
    if not isinstance(document, dict):
        raise ValueError(f"{path}: not a closed-loop scenario (expected a mapping)")
    scenario = ClosedLoopScenario(str(document.get("name", Path(path).parent.name)),
                                  flatten_parameters(document.get("rig") or {}),
                                  flatten_parameters(document.get("monitor") or {}),
                                  float(document.get("establish", 1.5)), float(document.get("after", 4.0)))
    scenario.rig, scenario.monitor  # noqa: B018 -- validates both parameter sets
    return scenario


@dataclass(frozen=True, eq=False)
class ClosedLoopSummary:
    """What a closed-loop recording shows (times from enabling control, log times of the recording).

    Attributes
    ----------
    enabled_ns : int
        Log time of the first normal-force command [ns].
    before_amplitude, before_ring_power, before_force : float
        Rig truth, mean over the steady second before enabling [m, W, N].
    before_predicted_power, before_predicted_power_std : float
        The monitor's mean predicted power over the squeal windows of that second and the σ of that mean [W].
    before_power_spread : float
        Window-to-window standard deviation of the predicted power there [W].
    after_amplitude, after_force : float
        Rig truth, mean over the last 0.5 s [m, N].
    suppression_time : float
        From enabling until the rig's wheel amplitude is below ``detection`` for good [s] (inf: never).
    last_squeal_time : float
        From enabling to the last window the monitor called squeal [s] (-inf: none after enabling).
    command_min, command_max : float
        Extremes of the commands [N] (NaN: none).
    commands : int
    time, amplitude, applied_force, ring_power : numpy.ndarray
        Rig truth per chunk, time from enabling [s].
    command_time, command : numpy.ndarray
    window_time, predicted_power : numpy.ndarray
        The monitor's publishable windows.
    """

    enabled_ns: int
    before_amplitude: float
    before_ring_power: float
    before_force: float
    before_predicted_power: float
    before_predicted_power_std: float
    before_power_spread: float
    after_amplitude: float
    after_force: float
    suppression_time: float
    last_squeal_time: float
    command_min: float
    command_max: float
    commands: int
    time: np.ndarray
    amplitude: np.ndarray
    applied_force: np.ndarray
    ring_power: np.ndarray
    command_time: np.ndarray
    command: np.ndarray
    window_time: np.ndarray
    predicted_power: np.ndarray

    def format(self) -> str:
        """The before/after summary printed by ``frictiondamper demo --closed-loop``."""
        return "\n".join([
            f"before control: wheel amplitude {self.before_amplitude * 1e6:.3f} um at {self.before_force:.1f} N; "
            f"ring power {self.before_ring_power:.5g} W (rig), predicted {self.before_predicted_power:.5g} "
            f"+- {self.before_predicted_power_std:.2g} W (monitor, "
            f"{self.before_predicted_power / self.before_ring_power - 1:+.2%})",
            f"after control:  wheel amplitude {self.after_amplitude * 1e9:.2f} nm at {self.after_force:.2f} N",
            f"commands: {self.commands}, {self.command_min:.2f} .. {self.command_max:.2f} N",
            f"time to suppress: {self.suppression_time:.2f} s (rig amplitude below the detection amplitude); "
            f"last squeal window {self.last_squeal_time:.2f} s after enabling",
        ])


def _rig_time(log_ns: np.ndarray, rig_time: np.ndarray | None):
    """Log time [ns] -> the rig's own time [s]: that of the last chunk it had published by then.

    A rig behind real time publishes late chunks late ("time is not stretched"): on log times its squeal would
    last longer than it did. Recordings without ``/rig/time`` (before it existed) keep their log times [s].
    """
    if rig_time is None or rig_time.size == 0:
        return lambda ns: np.asarray(ns, dtype=np.int64) / 1e9

    def convert(ns: np.ndarray) -> np.ndarray:
        index = np.searchsorted(log_ns, np.asarray(ns, dtype=np.int64), side="right") - 1
        return rig_time[np.clip(index, 0, rig_time.size - 1)]

    return convert


def analyse_closed_loop(bag, detection: float, *, steady: float = 1.0) -> ClosedLoopSummary:
    """Read a closed-loop recording (rig truth, commands, the monitor's window records) into a summary."""
    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.reader import BagReader

    def series(reader, topic):
        rows = [(m.log_time_ns, cdr.decode_float64(m.data)) for m in reader.messages(topics=topic,
                                                                                      deserialize=False)]
        return (np.array([r[0] for r in rows], dtype=np.int64), np.array([r[1] for r in rows], dtype=float))

    with BagReader(bag) as reader:
        command_ns, command = series(reader, "/damper/normal_force_command")
        amp_ns, amplitude = series(reader, "/rig/wheel_amplitude")
        _, power = series(reader, "/rig/ring_power")
        _, force = series(reader, "/damper/applied_normal_force")
        rig_clock = series(reader, "/rig/time") if "/rig/time" in reader.topics else None
        windows = []
        for m in reader.messages(topics="/squeal_monitor/windows", deserialize=False):
            status = cdr.decode_diagnostic_array(m.data).statuses[0]
            values = dict(status.values)
            if keys.POWER in values and values.get(keys.SQUEAL) == "true":
                windows.append((m.log_time_ns, float(values[keys.POWER]), float(values[keys.POWER_STD])))
    if command_ns.size == 0:
        raise ValueError(f"{bag}: no normal-force command: control was never enabled")
    n = min(amp_ns.size, power.size, force.size, *(() if rig_clock is None else (rig_clock[0].size,)))
    amp_ns, amplitude, power, force = amp_ns[:n], amplitude[:n], power[:n], force[:n]
    enabled = int(command_ns[0])
    to_time = _rig_time(amp_ns, None if rig_clock is None else rig_clock[1][:n])
    enabled_time = to_time(np.array([enabled]))[0]
    t = to_time(amp_ns) - enabled_time  # chunk k's truth follows its /rig/time: the chunk's own end time
    before = (t > -steady) & (t <= 0.0)
    after = t > t[-1] - 0.5
    w_t = to_time(np.array([w[0] for w in windows], dtype=np.int64)) - enabled_time
    w_p = np.array([w[1] for w in windows])
    w_s = np.array([w[2] for w in windows])
    steady_windows = (w_t > -steady) & (w_t <= 0.0)
    quiet = np.flatnonzero((t > 0) & ~(amplitude < detection))  # NaN (no cycle) counts as not below
    suppression = float(t[quiet[-1] + 1]) if quiet.size and quiet[-1] + 1 < t.size else (
        math.inf if quiet.size else 0.0)
    count = int(np.count_nonzero(steady_windows))
    return ClosedLoopSummary(
        enabled, float(np.nanmean(amplitude[before])), float(np.mean(power[before])), float(np.mean(force[before])),
        float(np.mean(w_p[steady_windows])) if count else math.nan,
        float(np.sqrt(np.sum(w_s[steady_windows] ** 2)) / count) if count else math.nan,
        float(np.std(w_p[steady_windows])) if count else math.nan,
        float(np.nanmean(amplitude[after])), float(np.mean(force[after])), suppression,
        float(w_t[w_t > 0].max()) if np.any(w_t > 0) else -math.inf,
        float(command.min()), float(command.max()), int(command.size),
        t, amplitude, force, power, to_time(command_ns) - enabled_time, command, w_t, w_p)
