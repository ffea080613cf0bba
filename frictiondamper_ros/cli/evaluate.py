"""``frictiondamper evaluate``: regime, dissipation and stability of the friction damper at one operating point.

Non-dimensional form::

    frictiondamper evaluate --friction F [--gamma G] [--ratio R] [--damping-ratio Z] [--json]

Dimensional (SI) form::

    frictiondamper evaluate --mass KG --natural-frequency HZ --damping-ratio Z --friction-coefficient MU
        [--dynamic-friction-coefficient MU_D] --normal-force N --frequency HZ
        (--displacement-amplitude M | --velocity-amplitude M_S | --acceleration-amplitude M_S2) [--json]

``--config FILE`` takes the damper (and normal force) from the squeal_monitor ROS parameter file
(``/**: ros__parameters: damper: {...}``); flags given on the command line override it.
Bad input exits with status 2 and one line on stderr naming the parameter and its valid range.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from typing import Any

from frictiondamper_ros.errors import ComputationError, InputError

#: Damper keys of the ROS parameter file and the flags they fill.
CONFIG_KEYS: dict[str, str] = {
    "mass": "mass",
    "natural_frequency": "natural_frequency",
    "damping_ratio": "damping_ratio",
    "static_friction_coefficient": "friction_coefficient",
    "dynamic_friction_coefficient": "dynamic_friction_coefficient",
    "normal_force": "normal_force",
}
AMPLITUDE_FLAGS = ("displacement_amplitude", "velocity_amplitude", "acceleration_amplitude")
DIMENSIONAL_FLAGS = (
    "mass", "natural_frequency", "friction_coefficient", "dynamic_friction_coefficient", "normal_force",
    "frequency", *AMPLITUDE_FLAGS,
)


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def number(args: argparse.Namespace, name: str, low: float, high: float, *, low_inclusive: bool = False,
           high_inclusive: bool = False, unit: str = "", default: float | None = None) -> float:
    """The float value of ``--name`` in the given interval, else InputError naming the flag and the interval."""
    from frictiondamper_ros.physics.parameters import interval_text, require_in_range

    raw = getattr(args, name, None)
    if raw is None:
        if default is not None:
            return default
        interval = interval_text(low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive, unit=unit)
        raise InputError(f"{flag(name)} is required: a number in {interval}")
    try:
        return require_in_range(flag(name), raw, low, high, low_inclusive=low_inclusive,
                                high_inclusive=high_inclusive, unit=unit)
    except ValueError as error:
        raise InputError(str(error)) from None


def add_common_arguments(parser: argparse.ArgumentParser, *, normal_force: bool) -> None:
    """Flags shared by ``evaluate`` and ``optimum`` (all parsed as strings and validated in :func:`number`)."""
    nd = parser.add_argument_group("non-dimensional damper (López et al. 2004)")
    nd.add_argument("--gamma", metavar="G", help="ratio of dynamic to static friction mu_d/mu_s, in (0, 1] "
                    "(default 1)")
    nd.add_argument("--ratio", metavar="R", help="frequency ratio r = natural/excitation frequency, >= 0 "
                    "(default 0: mass on a moving base)")
    nd.add_argument("--damping-ratio", metavar="Z", help="damping ratio of the damper, in [0, 1) (default 0)")
    si = parser.add_argument_group("dimensional damper and excitation (SI units)")
    si.add_argument("--config", metavar="FILE", help="squeal_monitor ROS parameter YAML with a damper section")
    si.add_argument("--mass", metavar="KG", help="damper modal mass [kg]")
    si.add_argument("--natural-frequency", metavar="HZ", help="damper natural frequency [Hz]")
    si.add_argument("--friction-coefficient", metavar="MU", help="static friction coefficient mu_s")
    si.add_argument("--dynamic-friction-coefficient", metavar="MU_D",
                    help="dynamic friction coefficient mu_d (default mu_s)")
    if normal_force:
        si.add_argument("--normal-force", metavar="N", help="normal (contact) force [N]")
    si.add_argument("--frequency", metavar="HZ", help="excitation (squeal) frequency [Hz]")
    amplitude = si.add_mutually_exclusive_group()
    amplitude.add_argument("--displacement-amplitude", metavar="M", help="wheel displacement amplitude [m]")
    amplitude.add_argument("--velocity-amplitude", metavar="M_S", help="wheel velocity amplitude [m/s]")
    amplitude.add_argument("--acceleration-amplitude", metavar="M_S2", help="wheel acceleration amplitude [m/s^2]")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")


def load_config(args: argparse.Namespace) -> None:
    """Fill unset damper flags from ``--config`` (the node's ROS parameter file, read as the node reads it)."""
    if getattr(args, "config", None) is None:
        return
    from frictiondamper_ros.monitor.config import load_parameter_file

    try:
        values = load_parameter_file(args.config)
    except ValueError as error:
        raise InputError(f"--config cannot be read as a squeal_monitor parameter file: {error}") from None
    if not any(name.startswith("damper.") for name in values):
        raise InputError(f"--config has no damper parameters (/**: ros__parameters: damper: ...): "
                         f"{args.config}")
    for key, name in CONFIG_KEYS.items():
        if f"damper.{key}" in values and getattr(args, name, None) is None and hasattr(args, name):
            setattr(args, name, str(values[f"damper.{key}"]))


def is_dimensional(args: argparse.Namespace) -> bool:
    return getattr(args, "config", None) is not None or any(
        getattr(args, name, None) is not None for name in DIMENSIONAL_FLAGS
    )


def reject_derived_flags(args: argparse.Namespace) -> None:
    """InputError if --gamma or --ratio is given with the SI flags (which determine them)."""
    if args.gamma is not None or args.ratio is not None:
        raise InputError("--gamma and --ratio are derived from the SI flags; give the friction coefficients "
                         "and --natural-frequency instead")


def damper_and_excitation(args: argparse.Namespace):
    """Validated (Damper, Excitation) from the SI flags."""
    from frictiondamper_ros.physics.dimensional import Damper, Excitation

    mass = number(args, "mass", 0.0, math.inf, unit="kg")
    natural = number(args, "natural_frequency", 0.0, math.inf, low_inclusive=True, unit="Hz")
    zeta = number(args, "damping_ratio", 0.0, 1.0, low_inclusive=True)
    mu_s = number(args, "friction_coefficient", 0.0, math.inf)
    mu_d = number(args, "dynamic_friction_coefficient", 0.0, mu_s, high_inclusive=True, default=mu_s)
    frequency = number(args, "frequency", 0.0, math.inf, unit="Hz")
    given = [name for name in AMPLITUDE_FLAGS if getattr(args, name, None) is not None]
    if not given:
        raise InputError("an amplitude is required: --displacement-amplitude M, --velocity-amplitude M_S or "
                         "--acceleration-amplitude M_S2, in (0, inf)")
    name = given[0]
    unit = {"displacement_amplitude": "m", "velocity_amplitude": "m/s", "acceleration_amplitude": "m/s^2"}[name]
    amplitude = number(args, name, 0.0, math.inf, unit=unit)
    damper = Damper(mass, natural, zeta, mu_s, mu_d)
    if name == "displacement_amplitude":
        excitation = Excitation(frequency, amplitude)
    elif name == "velocity_amplitude":
        excitation = Excitation.from_velocity_amplitude(frequency, amplitude)
    else:
        excitation = Excitation.from_acceleration_amplitude(frequency, amplitude)
    return damper, excitation


def complex_list(values) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in values]


def print_table(rows: list[tuple[str, Any, str]]) -> None:
    width = max(len(key) for key, _, _ in rows)
    for key, value, unit in rows:
        if isinstance(value, float):
            text = f"{value:.9g}"
        elif value is None:
            text = "-"
        else:
            text = str(value)
        print(f"{key:<{width}}  {text}{' ' + unit if unit and value is not None else ''}")


def run_guarded(name: str, body: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Run ``body``, its errors as the package's kinds, for :func:`~frictiondamper_ros.cli.main.main` to report
    as one line: bad input (a ValueError) an :class:`InputError`, a model that found no result a
    :class:`ComputationError` saying so."""
    try:
        return body(args)
    except InputError:
        raise
    except (ComputationError, ArithmeticError, RuntimeError) as error:
        raise ComputationError(f"no result: {str(error).splitlines()[0]}") from None
    except ValueError as error:  # a library's range check not (yet) an InputError
        raise InputError(str(error).splitlines()[0]) from None


# --------------------------------------------------------------------------------------------------------------------


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="regime, energy per cycle and stability of the damper at one operating point",
        description="Evaluate the friction damper of López, Busturia & Nijmeijer (2004) at one operating point: "
        "non-dimensional (--friction ...) or in SI units (--mass ... --normal-force ... --frequency ...).",
    )
    parser.add_argument("--friction", metavar="F", help="normalized static friction f_s = mu_s N / (m w0^2 X0), > 0")
    add_common_arguments(parser, normal_force=True)
    parser.set_defaults(func=lambda args: run_guarded("evaluate", _run, args))


def evaluation_dict(evaluation) -> dict[str, Any]:
    """JSON-ready fields of a non-dimensional
    :class:`~frictiondamper_ros.physics.steady_state.evaluation.Evaluation`."""
    out: dict[str, Any] = {
        "regime": evaluation.regime,
        "e_d": evaluation.e_d,
        "friction_threshold": evaluation.friction_threshold,
        "stick_slip_threshold": evaluation.stick_slip_threshold,
        "full_stick_threshold": evaluation.full_stick_threshold,
        "floquet_multipliers": complex_list(evaluation.floquet_multipliers),
        "stable": evaluation.stable,
        "tau1": evaluation.tau1,
        "tau2": evaluation.tau2,
        "switching_instants": list(evaluation.switching_instants),
        "lockups_per_period": evaluation.lockups_per_period,
        "orbit_periods": evaluation.orbit_periods,
        "method": evaluation.method,
        "arrest": evaluation.arrest,
        "f_s": evaluation.point.f_s,
        "gamma": evaluation.point.gamma,
        "r": evaluation.point.r,
        "zeta": evaluation.point.zeta,
    }
    if evaluation.regime == "uncertain":
        out["branches"] = {
            "sliding": evaluation_dict(evaluation.sliding),
            "stick_slip": evaluation_dict(evaluation.stick_slip),
        }
    return out


def _dimensional_result(args: argparse.Namespace) -> dict[str, Any]:
    """The prediction of the SI flags: the evaluation plus energy, power and normal forces in SI units."""
    if args.friction is not None:
        raise InputError("--friction (non-dimensional) cannot be combined with the SI flags")
    reject_derived_flags(args)
    from frictiondamper_ros.physics.dimensional import predict

    damper, excitation = damper_and_excitation(args)
    normal_force = number(args, "normal_force", 0.0, math.inf, unit="N")
    prediction = predict(damper, excitation, normal_force)
    result = evaluation_dict(prediction.evaluation)
    result.update({
        "energy_per_cycle": prediction.energy_per_cycle,
        "power": prediction.power,
        "optimal_normal_force": prediction.optimal_normal_force,
        "max_energy_per_cycle": prediction.max_energy_per_cycle,
        "max_power": prediction.max_power,
        "sliding_onset_normal_force": prediction.sliding_onset_normal_force,
        "full_stick_normal_force": prediction.full_stick_normal_force,
        "normal_force": normal_force,
        "frequency": excitation.frequency,
        "displacement_amplitude": excitation.displacement_amplitude,
    })
    if prediction.sliding_energy_per_cycle is not None:
        result["sliding_energy_per_cycle"] = prediction.sliding_energy_per_cycle
        result["sliding_power"] = prediction.sliding_power
    return result


def _nondimensional_result(args: argparse.Namespace) -> dict[str, Any]:
    """The evaluation at the operating point of --friction, --gamma, --ratio and --damping-ratio."""
    from frictiondamper_ros.physics import OperatingPoint
    from frictiondamper_ros.physics.steady_state import solve_steady_state

    f_s = number(args, "friction", 0.0, math.inf)
    gamma = number(args, "gamma", 0.0, 1.0, high_inclusive=True, default=1.0)
    r = number(args, "ratio", 0.0, math.inf, low_inclusive=True, default=0.0)
    zeta = number(args, "damping_ratio", 0.0, 1.0, low_inclusive=True, default=0.0)
    return evaluation_dict(solve_steady_state(OperatingPoint(f_s, gamma, r, zeta)))


def _table_rows(result: dict[str, Any], dimensional: bool) -> list[tuple[str, Any, str]]:
    """The rows of the table: the evaluation, the SI numbers if dimensional, both branches if uncertain."""
    rows: list[tuple[str, Any, str]] = [
        ("regime", result["regime"], ""),
        ("e_d", result["e_d"], "(E / m w0^2 X0^2)"),
        ("f_s", result["f_s"], ""), ("gamma", result["gamma"], ""), ("r", result["r"], ""),
        ("zeta", result["zeta"], ""),
        ("friction_threshold", result["friction_threshold"], "(onset of continuous sliding)"),
        ("stick_slip_threshold", result["stick_slip_threshold"], ""),
        ("full_stick_threshold", result["full_stick_threshold"], ""),
        ("tau1", result["tau1"], "rad"), ("tau2", result["tau2"], "rad"),
        ("lockups_per_period", result["lockups_per_period"], ""),
        ("floquet_multipliers", ", ".join(f"{complex(a, b):.6g}" for a, b in result["floquet_multipliers"]), ""),
        ("stable", result["stable"], ""), ("method", result["method"], ""),
    ]
    if dimensional:
        rows += [
            ("energy_per_cycle", result["energy_per_cycle"], "J"), ("power", result["power"], "W"),
            ("optimal_normal_force", result["optimal_normal_force"], "N"), ("max_power", result["max_power"], "W"),
            ("sliding_onset_normal_force", result["sliding_onset_normal_force"], "N"),
            ("full_stick_normal_force", result["full_stick_normal_force"], "N"),
        ]
    if "branches" in result:
        rows += [("e_d (sliding branch)", result["branches"]["sliding"]["e_d"], "dynamic arrest"),
                 ("e_d (stick-slip branch)", result["branches"]["stick_slip"]["e_d"], "static arrest")]
    return rows


def print_result(args: argparse.Namespace, dimensional_result: Callable[[argparse.Namespace], dict],
                 nondimensional_result: Callable[[argparse.Namespace], dict],
                 table_rows: Callable[[dict, bool], list]) -> int:
    """``evaluate``'s and ``optimum``'s output: the result, dimensional when the arguments are, as one JSON object
    (``--json``) or as a table."""
    load_config(args)
    dimensional = is_dimensional(args)
    result = dimensional_result(args) if dimensional else nondimensional_result(args)
    if args.json:
        print(json.dumps(result, allow_nan=False))
    else:
        print_table(table_rows(result, dimensional))
    return 0


def _run(args: argparse.Namespace) -> int:
    """``frictiondamper evaluate``."""
    return print_result(args, _dimensional_result, _nondimensional_result, _table_rows)
