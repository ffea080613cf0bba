"""The wheel rig's ROS-free core: the coupled wheel + ring in chunks, an actuator, sensor noise, ground truth.

:class:`WheelRig` advances :class:`~frictiondamper_ros.physics.coupled.CoupledSimulator` one chunk of
``chunk_samples`` samples at a time (the sample times are k / sample_rate from the rig's start; chunk k ends at
(k + 1) · chunk_samples / sample_rate) and returns the accelerometer signal (wheel acceleration ü at the ring
[m/s²] plus white Gaussian sensor noise, float32) with the chunk's ground truth: the force the actuator applied
during it, the mean amplitude and frequency of the wheel cycles completed in it, and the ring's true friction
power (friction energy of the chunk / its duration).

Actuator (:class:`Actuator`), advanced once per chunk (the force is constant within a chunk): a first-order lag
of time constant τ towards the command, N ← N + (N_cmd − N)(1 − e^{−Δt/τ}), whose change is limited to
max_rate · Δt, inside [min_force, max_force]. A command that is NaN or infinite is refused (the previous one stays);
one below min_force or above max_force is clamped; both with a warning message for the caller to log.

Parameters: :data:`RIG_PARAMETERS` (the same :class:`~frictiondamper_ros.monitor.parameter_table.ParameterSpec` table as
the monitor's, so the node declares, validates and documents them the same way); :meth:`RigConfig.from_parameters`
checks the whole set, including the coupled model's own rules.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from frictiondamper_ros.monitor.parameter_table import ParameterSpec, Value
from frictiondamper_ros.physics.coupled import (
    CoupledSimulator,
    CoupledSystem,
    SelfExcitation,
    Wheel,
    require_below_nyquist,
)
from frictiondamper_ros.physics.dimensional import Damper

__all__ = ["RIG_NODE_NAME", "RIG_PARAMETERS", "Actuator", "ActuatorConfig", "RigChunk", "RigConfig", "WheelRig"]

RIG_NODE_NAME = "wheel_rig"

RIG_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("sample_rate", 51200.0, "Sample rate of the accelerometer [Hz].", 1000.0, 1.0e6, read_only=True),
    ParameterSpec("chunk_samples", 1024, "Samples per vibration chunk [samples].", 16, 1 << 20, read_only=True),
    ParameterSpec("seed", 0, "Seed of the sensor noise [-].", 0, 2**31 - 1, read_only=True),
    ParameterSpec("initial_amplitude", 1.0e-6, "Wheel displacement amplitude at the start [m] (u = 0, "
                  "du/dt = omega_w X): above the catch amplitude of the initial force, the squeal saturates.",
                  1.0e-12, 1.0e-3, read_only=True),
    ParameterSpec("simulation.steps_per_cycle", 16, "Integration steps per wheel period [-] (16: one per sample "
                  "at 51.2 kHz and 3.2 kHz; amplitude error 1e-4).", 4, 1024, read_only=True),
    ParameterSpec("wheel.modal_mass", 20.0, "Modal mass M of the wheel mode at the ring [kg].", 1.0e-3, 1.0e5),
    ParameterSpec("wheel.natural_frequency", 3200.0, "Natural frequency of the wheel mode [Hz].", 10.0, 1.0e5),
    ParameterSpec("wheel.damping_ratio", 0.001, "Structural damping ratio of the wheel mode [-].", 0.0, 0.5),
    ParameterSpec("excitation.negative_damping_ratio", 0.004,
                  "Van der Pol self-excitation zeta_n [-] (c_n = 2 zeta_n M omega_w).", 0.0, 0.5),
    ParameterSpec("excitation.saturation_velocity", 0.05, "Van der Pol saturation velocity v_s [m/s].",
                  1.0e-6, 100.0),
    ParameterSpec("ring.mass", 2.0, "Modal mass m of the ring damper [kg].", 1.0e-4, 1.0e4),
    ParameterSpec("ring.natural_frequency", 800.0, "Natural frequency of the ring mode [Hz]; 0 for a free ring.",
                  0.0, 1.0e5),
    ParameterSpec("ring.damping_ratio", 0.0, "Viscous damping ratio of the ring [-].", 0.0, 0.99),
    ParameterSpec("ring.static_friction_coefficient", 0.5, "Static friction coefficient mu_s [-].", 1.0e-3, 10.0),
    ParameterSpec("ring.dynamic_friction_coefficient", 0.35,
                  "Dynamic friction coefficient mu_d [-]; must not exceed mu_s.", 1.0e-3, 10.0),
    ParameterSpec("actuator.initial_force", 20.0, "Applied normal force at the start [N].", 0.0, 1.0e7),
    ParameterSpec("actuator.time_constant", 0.05, "First-order lag of the actuator [s]; 0: none.", 0.0, 60.0),
    ParameterSpec("actuator.max_rate", 5000.0, "Largest rate of change of the applied force [N/s].",
                  1.0e-3, 1.0e9),
    ParameterSpec("actuator.min_force", 1.0, "Smallest force the actuator applies [N] (> 0: the ring stays in "
                  "contact).", 1.0e-6, 1.0e7),
    ParameterSpec("actuator.max_force", 5000.0, "Largest force the actuator applies [N].", 1.0e-6, 1.0e7),
    ParameterSpec("noise.sensor_rms", 3.0, "RMS of the accelerometer's white noise [m/s^2].", 0.0, 1.0e6),
    ParameterSpec("realtime.warn_lag_chunks", 5,
                  "Lag behind real time above which the rig warns (WARN on /diagnostics, a log line) [chunks].",
                  1, 100000),
    ParameterSpec("realtime.error_lag_chunks", 25, "Lag behind real time that is an ERROR [chunks].", 1, 100000),
    ParameterSpec("diagnostics_period", 1.0, "Period of the rig's status on /diagnostics [s].", 0.05, 3600.0),
)

RIG_SPECS: dict[str, ParameterSpec] = {spec.name: spec for spec in RIG_PARAMETERS}


@dataclass(frozen=True)
class ActuatorConfig:
    """Actuator limits: lag τ [s], rate [N/s], force range [N]."""

    time_constant: float
    max_rate: float
    min_force: float
    max_force: float


@dataclass(frozen=True)
class RigConfig:
    """Validated rig configuration (see :data:`RIG_PARAMETERS`)."""

    values: tuple[tuple[str, Value], ...]
    system: CoupledSystem
    actuator: ActuatorConfig

    def __getitem__(self, name: str) -> Value:
        return dict(self.values)[name]

    @property
    def sample_rate(self) -> float:
        return float(self["sample_rate"])

    @property
    def chunk_samples(self) -> int:
        return int(self["chunk_samples"])

    @property
    def chunk_duration(self) -> float:
        """[s]"""
        return self.chunk_samples / self.sample_rate

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any] | None = None) -> RigConfig:
        """Build from flat parameter names; missing names take their defaults. ValueError names what is wrong."""
        values = dict(values or {})
        unknown = sorted(set(values) - set(RIG_SPECS))
        if unknown:
            raise ValueError(f"unknown parameter(s): {', '.join(unknown)}")
        p = {name: spec.check(values.get(name, spec.default)) for name, spec in RIG_SPECS.items()}
        if p["ring.dynamic_friction_coefficient"] > p["ring.static_friction_coefficient"]:
            raise ValueError("ring.dynamic_friction_coefficient must not exceed ring.static_friction_coefficient")
        if not p["actuator.min_force"] <= p["actuator.initial_force"] <= p["actuator.max_force"]:
            raise ValueError("actuator.initial_force must be in [actuator.min_force, actuator.max_force]")
        if p["realtime.warn_lag_chunks"] > p["realtime.error_lag_chunks"]:
            raise ValueError("realtime.warn_lag_chunks must not exceed realtime.error_lag_chunks")
        try:
            wheel = Wheel(p["wheel.modal_mass"], p["wheel.natural_frequency"], p["wheel.damping_ratio"])
            require_below_nyquist(wheel, p["sample_rate"])
            excitation = SelfExcitation(p["excitation.negative_damping_ratio"], p["excitation.saturation_velocity"])
            ring = Damper(p["ring.mass"], p["ring.natural_frequency"], p["ring.damping_ratio"],
                          p["ring.static_friction_coefficient"], p["ring.dynamic_friction_coefficient"])
            system = CoupledSystem(wheel, excitation, ring, p["actuator.initial_force"])
        except ValueError as error:
            raise ValueError(f"rig model: {error}") from None
        actuator = ActuatorConfig(p["actuator.time_constant"], p["actuator.max_rate"], p["actuator.min_force"],
                                  p["actuator.max_force"])
        return cls(tuple(p.items()), system, actuator)

    def to_parameters(self) -> dict[str, Value]:
        return dict(self.values)


class Actuator:
    """First-order lag with rate and force limits (module docstring). ``force`` is the applied force [N]."""

    def __init__(self, config: ActuatorConfig, initial_force: float) -> None:
        self.config = config
        self.force = min(config.max_force, max(config.min_force, float(initial_force)))
        self.command = self.force

    def set_command(self, value: float) -> str | None:
        """Take a command [N]; returns a warning when it was refused (non-finite) or clamped, else None."""
        c = self.config
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
            return f"normal-force command {value!r} refused (not a finite number); keeping {self.command:g} N"
        if value < c.min_force or value > c.max_force:
            self.command = min(c.max_force, max(c.min_force, float(value)))
            return (f"normal-force command {value:g} N outside the actuator's [{c.min_force:g}, {c.max_force:g}] N: "
                    f"clamped to {self.command:g} N")
        self.command = float(value)
        return None

    def reconfigure(self, config: ActuatorConfig) -> None:
        self.config = config
        self.command = min(config.max_force, max(config.min_force, self.command))
        self.force = min(config.max_force, max(config.min_force, self.force))

    def advance(self, dt: float) -> float:
        """Move the applied force over dt [s]; returns it [N]."""
        c = self.config
        error = self.command - self.force
        change = error if c.time_constant <= 0.0 else error * -math.expm1(-dt / c.time_constant)
        limit = c.max_rate * dt
        self.force = min(c.max_force, max(c.min_force, self.force + min(limit, max(-limit, change))))
        return self.force


@dataclass(frozen=True, eq=False)
class RigChunk:
    """One chunk and its truth.

    Attributes
    ----------
    index : int
        Chunk number from the rig's start.
    end_time : float
        Time of the chunk's last sample from the rig's start [s].
    acceleration : numpy.ndarray
        Accelerometer samples [m/s², float32] (ü + sensor noise).
    applied_force : float
        Normal force during the chunk [N].
    wheel_amplitude : float
        Mean amplitude of the wheel cycles completed in the chunk [m] (NaN if none).
    frequency : float
        Their mean frequency [Hz] (NaN if none).
    ring_power : float
        Ring friction energy of the chunk / its duration [W].
    """

    index: int
    end_time: float
    acceleration: np.ndarray
    applied_force: float
    wheel_amplitude: float
    frequency: float
    ring_power: float


class WheelRig:
    """The coupled wheel + ring, chunk by chunk, under an actuated normal force (module docstring)."""

    def __init__(self, config: RigConfig) -> None:
        self.config = config
        self._rng = np.random.default_rng(int(config["seed"]))
        self.actuator = Actuator(config.actuator, float(config["actuator.initial_force"]))
        w = config.system.wheel
        self._simulator = CoupledSimulator(config.system, steps_per_cycle=int(config["simulation.steps_per_cycle"]),
                                           wheel_velocity=w.angular_frequency * float(config["initial_amplitude"]))
        self._index = 0

    @property
    def chunks_produced(self) -> int:
        return self._index

    def reconfigure(self, config: RigConfig) -> None:
        """Apply live-changeable parameters: the model (continuing from the current state), actuator, noise."""
        old, self.config = self.config, config
        self.actuator.reconfigure(config.actuator)
        if (old.system.wheel, old.system.excitation, old.system.damper) != (
                config.system.wheel, config.system.excitation, config.system.damper):
            s = self._simulator.state
            self._simulator = CoupledSimulator(config.system, steps_per_cycle=self._simulator.steps_per_cycle,
                                               wheel_displacement=s.wheel_displacement,
                                               wheel_velocity=s.wheel_velocity, ring_displacement=s.ring_displacement,
                                               ring_velocity=s.ring_velocity)

    def next_chunk(self) -> RigChunk:
        """Advance by one chunk (actuator first, then the wheel at the applied force)."""
        c = self.config
        duration = c.chunk_duration
        force = self.actuator.advance(duration)
        sim = self._simulator
        sim.normal_force = force
        start = sim.time
        samples = sim.advance(duration, c.sample_rate)
        noise = float(c["noise.sensor_rms"])
        acceleration = samples.wheel_acceleration + noise * self._rng.standard_normal(c.chunk_samples)
        cycles = [cycle for cycle in sim.cycles[-256:] if cycle.end_time > start]
        amplitude = float(np.mean([cycle.amplitude for cycle in cycles])) if cycles else math.nan
        frequency = 1.0 / float(np.mean([cycle.period for cycle in cycles])) if cycles else math.nan
        self._index += 1
        return RigChunk(self._index - 1, self._index * duration, acceleration.astype(np.float32), force, amplitude,
                        frequency, samples.friction_energy / duration)
