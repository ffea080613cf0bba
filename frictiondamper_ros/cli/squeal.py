"""``frictiondamper squeal``: limit cycles of a self-excited wheel mode with a ring damper, and their stability.

Examples
--------
frictiondamper squeal --normal-force 1000
frictiondamper squeal --normal-force 100 --normal-force 1000 --minimum-force 100 --json
"""

from __future__ import annotations

import argparse
import json
import math

from frictiondamper_ros.errors import InputError

#: Option (argparse dest) -> (parameter-file name, built-in default): ``--params-file`` values (a ``/**`` file, such
#: as ``frictiondamper calibrate -o``) stand in for the options not given.
_PARAMETERS = {
    "wheel_mass": ("wheel.modal_mass", 20.0),
    "wheel_frequency": ("wheel.natural_frequency", 3200.0),
    "wheel_damping_ratio": ("wheel.damping_ratio", 0.001),
    "negative_damping_ratio": ("excitation.negative_damping_ratio", 0.004),
    "saturation_velocity": ("excitation.saturation_velocity", 0.05),
    "mass": ("damper.mass", 2.0),
    "natural_frequency": ("damper.natural_frequency", 800.0),
    "damping_ratio": ("damper.damping_ratio", 0.0),
    "friction_coefficient": ("damper.static_friction_coefficient", 0.5),
    "dynamic_friction_coefficient": ("damper.dynamic_friction_coefficient", 0.35),
}


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "squeal", help="does a normal force stop the squeal? limit cycles of the coupled wheel + ring model",
        description="Energy balance E_in = E_wheel + E_ring with the paper's closed forms at the frequency the ring "
        "loads the wheel to: the limit cycles at each normal force (stable / unstable), the residual amplitude from "
        "onset, the largest squeal the force still catches, and (with --minimum-force) whether tracking N_opt(X) "
        "drives the squeal down to that force. Where a limit cycle of the closed form is not within 1 %% of the "
        "coupled simulator, the amplitudes are the simulator's and the output says so (method, reason).")
    wheel = parser.add_argument_group("wheel mode and self-excitation (default: the reference wheel)")
    wheel.add_argument("--wheel-mass", type=float, metavar="KG", help="modal mass M [kg]")
    wheel.add_argument("--wheel-frequency", type=float, metavar="HZ", help="f_w [Hz]")
    wheel.add_argument("--wheel-damping-ratio", type=float, metavar="Z", help="ζ_w [-]")
    wheel.add_argument("--negative-damping-ratio", type=float, metavar="Z",
                       help="van der Pol ζ_n [-] (net negative damping ζ_n − ζ_w)")
    wheel.add_argument("--saturation-velocity", type=float, metavar="M_S", help="v_s [m/s]")
    ring = parser.add_argument_group("ring damper (default: config/squeal_monitor.yaml's ring with ζ = 0)")
    ring.add_argument("--mass", type=float, metavar="KG", help="ring modal mass m [kg]")
    ring.add_argument("--natural-frequency", type=float, metavar="HZ", help="ring f_n [Hz]")
    ring.add_argument("--damping-ratio", type=float, metavar="Z", help="ring ζ [-]")
    ring.add_argument("--friction-coefficient", type=float, metavar="MU", help="μs [-]")
    ring.add_argument("--dynamic-friction-coefficient", type=float, metavar="MU_D", help="μd [-]")
    parser.add_argument("--normal-force", type=float, action="append", required=True, metavar="N",
                        help="normal force [N] (repeatable)")
    parser.add_argument("--minimum-force", type=float, metavar="N", help="actuator's minimum force [N]: check the "
                        "tracking condition m ω e_d,max ≥ π (c_n − c_w)")
    parser.add_argument("--params-file", metavar="YAML", help="a ROS 2 parameter file (e.g. calibrate -o's) whose "
                        "wheel.*, excitation.* and damper.* values stand in for the options not given")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(func=run)
    return parser


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _result(args: argparse.Namespace) -> dict:
    from frictiondamper_ros.physics.coupled import (
        CoupledSystem,
        SelfExcitation,
        Wheel,
        checked_suppression_point,
        free_squeal_amplitude,
        suppression_condition,
    )
    from frictiondamper_ros.physics.dimensional import Damper

    wheel = Wheel(args.wheel_mass, args.wheel_frequency, args.wheel_damping_ratio)
    excitation = SelfExcitation(args.negative_damping_ratio, args.saturation_velocity)
    damper = Damper(args.mass, args.natural_frequency, args.damping_ratio, args.friction_coefficient,
                    args.dynamic_friction_coefficient)
    systems = [CoupledSystem(wheel, excitation, damper, force) for force in args.normal_force]
    points = []
    for system in systems:
        point = checked_suppression_point(system)
        points.append({
            "normal_force": point.normal_force,
            "method": point.method,
            "reason": point.reason,
            "residual_amplitude": _finite(point.residual_amplitude),
            "catch_amplitude": _finite(point.catch_amplitude),
            "saturated_amplitude": point.saturated_amplitude,
            "limit_cycles": [{"amplitude": c.amplitude, "stable": c.stable, "regime": c.regime, "f_s": c.f_s,
                              "frequency": c.frequency, "ring_energy_per_cycle": c.ring_energy_per_cycle,
                              "closed_form_holds": c.closed_form_holds, "reason": c.reason} for c in point.cycles],
        })
    result = {"free_squeal_amplitude": _finite(free_squeal_amplitude(systems[0])), "normal_forces": points}
    if args.minimum_force is not None:
        condition = suppression_condition(systems[0], args.minimum_force, checked=True)
        result["tracking"] = {"holds": condition.holds, "ring_capacity": condition.ring_capacity,
                              "wheel_excess": condition.wheel_excess,
                              "handover_amplitude": condition.handover_amplitude,
                              "final_amplitude": _finite(condition.final_amplitude),
                              "capacity_error": condition.capacity_error, "method": condition.method,
                              "reason": condition.reason}
    return result


def _metres(value: float | None, none: str = "none") -> str:
    """An amplitude [m] as printed: 4 significant digits (the JSON keeps full precision)."""
    return none if value is None else f"{value:.4g} m"


def _print_text(result: dict) -> None:
    print(f"bare-wheel squeal amplitude: {_metres(result['free_squeal_amplitude'])}")
    for point in result["normal_forces"]:
        catch = point["catch_amplitude"]
        catches = "catches squeal of any amplitude" if catch is None else f"catches squeal up to {_metres(catch)}"
        print(f"N = {point['normal_force']:g} N: residual {_metres(point['residual_amplitude'])}, {catches}  "
              f"[{point['method']}]")
        if point["reason"]:
            print(f"  simulated, as the closed form is not within 1 % of it: {point['reason']}")
        for cycle in point["limit_cycles"]:
            kind = "stable" if cycle["stable"] else "unstable"
            note = "" if cycle["closed_form_holds"] else "  (closed form not within 1 %)"
            print(f"  X = {cycle['amplitude']:.4e} m  {kind:8s} {cycle['regime']:10s} f_s = {cycle['f_s']:.3f} "
                  f"f = {cycle['frequency']:.1f} Hz{note}")
    tracking = result.get("tracking")
    if tracking:
        verdict = "holds" if tracking["holds"] else "fails"
        print(f"tracking N_opt(X): π m ω â = {tracking['ring_capacity']:.4g} N s/m vs π (c_n − c_w) = "
              f"{tracking['wheel_excess']:.4g} N s/m: {verdict}; squeal ends at "
              f"{_metres(tracking['final_amplitude'])} [{tracking['method']}]")
        if tracking["reason"]:
            print(f"  simulated, as the closed form is not within 1 % of it: {tracking['reason']}")


def _with_parameter_file(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` with each option not given taken from ``--params-file``, else its built-in default."""
    values = {}
    if args.params_file:
        from frictiondamper_ros.monitor import load_parameter_file

        values = load_parameter_file(args.params_file)
    resolved = dict(vars(args))
    for dest, (name, default) in _PARAMETERS.items():
        if resolved.get(dest) is None:
            value = values.get(name, default)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{args.params_file}: {name} must be a number, got {value!r}")
            resolved[dest] = float(value)
    return argparse.Namespace(**resolved)


def run(args: argparse.Namespace) -> int:
    try:
        result = _result(_with_parameter_file(args))
    except InputError:
        raise
    except ValueError as error:  # a range check of the physics not (yet) an InputError
        raise InputError(str(error)) from None
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        _print_text(result)
    return 0
