"""``frictiondamper optimum``: friction (normal force) of maximum dissipation of the friction damper.

Non-dimensional form::

    frictiondamper optimum [--gamma G] [--ratio R] [--damping-ratio Z] [--json]

Dimensional (SI) form, or with ``--config FILE`` for the damper::

    frictiondamper optimum --mass KG --natural-frequency HZ --damping-ratio Z --friction-coefficient MU
        [--dynamic-friction-coefficient MU_D] --frequency HZ
        (--displacement-amplitude M | --velocity-amplitude M_S | --acceleration-amplitude M_S2) [--json]
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from frictiondamper_ros.cli.evaluate import (
    add_common_arguments,
    damper_and_excitation,
    number,
    print_result,
    reject_derived_flags,
    run_guarded,
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "optimum",
        help="friction / normal force of maximum energy dissipation",
        description="Optimum friction of the damper of López, Busturia & Nijmeijer (2004): closed form where it "
        "lies in continuous sliding (Eqs. 23, 35), numerical otherwise; for mu_d < mu_s both branches of "
        "Appendix A and the conservative design value.",
    )
    add_common_arguments(parser, normal_force=False)
    parser.set_defaults(func=lambda args: run_guarded("optimum", _run, args))


def _branch(branch) -> dict[str, Any] | None:
    if branch is None:
        return None
    return {"friction_opt": branch.friction_opt, "e_d_max": branch.e_d_max, "regime": branch.regime,
            "method": branch.method}


def _optimum_dict(opt) -> dict[str, Any]:
    """JSON-ready fields of a non-dimensional optimum, with both branches where the regime is ambiguous."""
    return {
        "friction_opt": opt.friction_opt,
        "e_d_max": opt.e_d_max,
        "regime": opt.regime,
        "method": opt.method,
        "ambiguous": opt.ambiguous,
        "design_branch": opt.design_branch,
        "sliding_branch": _branch(opt.sliding_branch),
        "stick_slip_branch": _branch(opt.stick_slip_branch),
        "gamma": opt.gamma,
        "r": opt.r,
        "zeta": opt.zeta,
    }


def _dimensional_result(args: argparse.Namespace) -> dict[str, Any]:
    """The optimum of the SI flags' damper at their squeal: the non-dimensional one plus normal force and power."""
    reject_derived_flags(args)
    from frictiondamper_ros.physics.dimensional import optimal

    damper, excitation = damper_and_excitation(args)
    best = optimal(damper, excitation)
    result = _optimum_dict(best.nondimensional)
    result.update({
        "optimal_normal_force": best.optimal_normal_force,
        "max_energy_per_cycle": best.max_energy_per_cycle,
        "max_power": best.max_power,
        "sliding_branch_normal_force": best.sliding_branch_normal_force,
        "sliding_branch_max_power": best.sliding_branch_max_power,
        "frequency": excitation.frequency,
        "displacement_amplitude": excitation.displacement_amplitude,
    })
    return result


def _nondimensional_result(args: argparse.Namespace) -> dict[str, Any]:
    """The optimum at --gamma, --ratio and --damping-ratio."""
    from frictiondamper_ros.physics.optimum import optimal_friction

    gamma = number(args, "gamma", 0.0, 1.0, high_inclusive=True, default=1.0)
    r = number(args, "ratio", 0.0, math.inf, low_inclusive=True, default=0.0)
    zeta = number(args, "damping_ratio", 0.0, 1.0, low_inclusive=True, default=0.0)
    return _optimum_dict(optimal_friction(gamma, r, zeta))


def _table_rows(result: dict[str, Any], dimensional: bool) -> list[tuple[str, Any, str]]:
    """The rows of the table: the optimum, the sliding branch if ambiguous, the SI numbers if dimensional."""
    rows: list[tuple[str, Any, str]] = [
        ("friction_opt", result["friction_opt"], "(f_s = mu_s N / m w0^2 X0)"),
        ("e_d_max", result["e_d_max"], "(E / m w0^2 X0^2)"),
        ("regime", result["regime"], ""), ("method", result["method"], ""),
        ("gamma", result["gamma"], ""), ("r", result["r"], ""), ("zeta", result["zeta"], ""),
        ("ambiguous", result["ambiguous"], ""), ("design_branch", result["design_branch"], ""),
    ]
    if result["ambiguous"]:
        rows += [("sliding branch friction_opt", result["sliding_branch"]["friction_opt"], ""),
                 ("sliding branch e_d_max", result["sliding_branch"]["e_d_max"], "")]
    if dimensional:
        rows += [("optimal_normal_force", result["optimal_normal_force"], "N"),
                 ("max_energy_per_cycle", result["max_energy_per_cycle"], "J"),
                 ("max_power", result["max_power"], "W")]
    return rows


def _run(args: argparse.Namespace) -> int:
    """``frictiondamper optimum``."""
    return print_result(args, _dimensional_result, _nondimensional_result, _table_rows)
