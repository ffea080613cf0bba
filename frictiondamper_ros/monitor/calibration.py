"""Calibration in the monitor: the model parameters it needs beyond the damper's, and what it takes from a config.

The identification itself is :func:`frictiondamper_ros.physics.coupled.identify`. It needs the wheel mode and the
van der Pol saturation velocity, which the monitor's own parameter table does not carry; they are named as the
wheel_rig's (``wheel.*``, ``excitation.saturation_velocity``) so that one parameter file can describe both.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from frictiondamper_ros.monitor.config import MonitorConfig, ParameterSpec
from frictiondamper_ros.physics.coupled import KnownParameters, Wheel

__all__ = ["CALIBRATED_PARAMETERS", "MODEL_PARAMETERS", "known_parameters", "split_model_parameters"]

#: The wheel-side parameters calibration takes as known (defaults: the reference wheel of the coupled model).
MODEL_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("wheel.modal_mass", 20.0, "Modal mass M of the wheel mode at the ring [kg].", 1.0e-3, 1.0e5),
    ParameterSpec("wheel.natural_frequency", 3200.0, "Natural frequency of the wheel mode [Hz].", 10.0, 1.0e5),
    ParameterSpec("wheel.damping_ratio", 0.001, "Structural damping ratio of the wheel mode [-].", 0.0, 0.5),
    ParameterSpec("excitation.saturation_velocity", 0.05, "Van der Pol saturation velocity v_s [m/s].",
                  1.0e-6, 100.0),
)
_MODEL_SPECS = {spec.name: spec for spec in MODEL_PARAMETERS}

#: What a calibration identifies, by the parameter name it is written under.
CALIBRATED_PARAMETERS = ("damper.static_friction_coefficient", "damper.dynamic_friction_coefficient",
                         "excitation.negative_damping_ratio")


def split_model_parameters(values: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the monitor's parameters, the calibration model's, validated and with defaults) from one flat mapping;
    ``excitation.negative_damping_ratio`` (a calibrated value) is dropped from the monitor's."""
    model = {name: spec.check(values.get(name, spec.default)) for name, spec in _MODEL_SPECS.items()}
    monitor = {k: v for k, v in values.items() if k not in _MODEL_SPECS and k != "excitation.negative_damping_ratio"}
    return monitor, model


def known_parameters(config: MonitorConfig, model: Mapping[str, Any]) -> KnownParameters:
    """The configured wheel and ring of a calibration (ValueError names a bad combination)."""
    wheel = Wheel(model["wheel.modal_mass"], model["wheel.natural_frequency"], model["wheel.damping_ratio"])
    return KnownParameters(wheel, model["excitation.saturation_velocity"], config.damper)
